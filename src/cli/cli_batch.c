/* cli_batch.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_batch(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("batch", OFM_EUSAGE, "not implemented yet");
}

