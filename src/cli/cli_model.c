/* cli_model.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_static(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("static", OFM_EUSAGE, "not implemented yet");
}

int cmd_dynamic(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("dynamic", OFM_EUSAGE, "not implemented yet");
}

int cmd_process(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("process", OFM_EUSAGE, "not implemented yet");
}

