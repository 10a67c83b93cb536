/* cli_compare.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_compare(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("compare", OFM_EUSAGE, "not implemented yet");
}

