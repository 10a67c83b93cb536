/* cli_demo.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_demo(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("demo", OFM_EUSAGE, "not implemented yet");
}

