/*
 * cli_opt.h — option parsing for every `ofm` command: one getopt_long loop
 * over the command's own table of options (kept in its cli_*.c file) plus,
 * for the model commands, the settings flags of cli_common.c, so that all
 * commands follow the same GNU conventions:
 *
 *   --opt VALUE and --opt=VALUE; -o VALUE and -oVALUE; bundled short flags
 *   (-qn); "--" ends the options; options and operands in any order; an
 *   unambiguous prefix of a long name (--out for --output);
 *   -h/--help prints the command's help; --version alone prints the
 *   program's version, --version followed by a value that looks like a
 *   version (1.0, 1.1, both) is an alias of the command's --model option.
 *
 * Adding an option to a command: add a row {name, short, CLI_FLAG or
 * CLI_VALUE, ID} to its table and a case for ID in its on_option handler;
 * list it in the command's --help text and in docs/ofm.1.
 *
 * Owns nothing; values handed to the handlers point into argv.
 */
#ifndef OFM_CLI_OPT_H
#define OFM_CLI_OPT_H

#include <stddef.h>
#include <stdio.h>

#include "ofm/model.h"

/* CLI_OPTIONAL: a long option whose value, when given, follows '='
 * (--gap-fill, --gap-fill=rigid); the handler gets NULL without one. */
typedef enum { CLI_FLAG = 0, CLI_VALUE = 1, CLI_OPTIONAL = 2 } cli_arg;

/* One option of a command's table. */
typedef struct cli_opt {
    const char *name; /* long name without "--", or NULL for a short one only */
    char short_name;  /* 'o' for -o, or 0 */
    cli_arg arg;      /* CLI_VALUE: takes a value (never empty) */
    int id;           /* 1 .. 0xfff, handed to on_option */
} cli_opt;

#define CLI_MAX_INPUTS 16

typedef struct cli_cmd {
    const char *name;       /* for messages: "static", "c3d info" */
    const cli_opt *opts;    /* the command's table */
    size_t nopts;
    /* non-NULL: the settings flags (cli_common.h) are accepted too, and
     * resolved into *settings (flags > settings files > subject file). */
    ofm_settings *settings;
    void (*usage)(FILE *f); /* the --help text */
    /* One option: name as typed ("-o", "--output"), value NULL for a flag.
     * Returns 0, or an exit status after printing the message. */
    int (*on_option)(void *ctx, int id, const char *name, const char *value);
    /* One operand, in order. 0, or an exit status after printing. */
    int (*on_operand)(void *ctx, const char *arg);
    void *ctx;
    /* filled by cli_parse(): the files the settings flags read (--settings,
     * --subject), so that the command can refuse to overwrite them */
    const char *inputs[CLI_MAX_INPUTS];
    size_t ninputs;
} cli_cmd;

/* Parse argv[1..argc) (argv[0] is the command's name; argv is permuted as
 * GNU getopt does). Returns -1 when the command should go on, 0 when help
 * or the version was printed, else the exit status (OFM_EUSAGE, or a
 * settings file's error) with its one-line message printed. */
int cli_parse(cli_cmd *c, int argc, char **argv);

/* Print "ofm VERSION" on stdout. */
void cli_print_version(void);


#endif
