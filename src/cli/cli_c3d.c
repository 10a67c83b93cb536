/* cli_c3d.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_c3d(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("c3d", OFM_EUSAGE, "not implemented yet");
}

