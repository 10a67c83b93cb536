/* cli_plot.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_plot(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("plot", OFM_EUSAGE, "not implemented yet");
}

