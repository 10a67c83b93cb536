/* cli_validate.c — placeholder until the command is written. */
#include "cli/cli.h"
#include "ofm/error.h"

int cmd_validate(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return cli_fail("validate", OFM_EUSAGE, "not implemented yet");
}

