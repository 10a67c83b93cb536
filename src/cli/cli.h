/*
 * cli.h — the `ofm` command line: one function per sub-command.
 *
 * Each cmd_* receives argv with argv[0] = the sub-command name and returns
 * the process exit status: 0, or one of the OFM_E* codes of ofm/error.h.
 * Errors are printed as one line "ofm <cmd>: <message>" on stderr.
 */
#ifndef OFM_CLI_H
#define OFM_CLI_H

#include "ofm/error.h" /* OFM_PRINTF_LIKE */

int cmd_c3d(int argc, char **argv);       /* cli_c3d.c */
int cmd_static(int argc, char **argv);    /* cli_model.c */
int cmd_dynamic(int argc, char **argv);   /* cli_model.c */
int cmd_process(int argc, char **argv);   /* cli_model.c */
int cmd_compare(int argc, char **argv);   /* cli_compare.c */
int cmd_demo(int argc, char **argv);      /* cli_demo.c */
int cmd_validate(int argc, char **argv);  /* cli_validate.c */
int cmd_plot(int argc, char **argv);      /* cli_plot.c */
int cmd_batch(int argc, char **argv);     /* cli_batch.c */
int cmd_events(int argc, char **argv);    /* cli_events.c */

/* Print "ofm <cmd>: <msg>\n" to stderr and return code. */
int cli_fail(const char *cmd, int code, const char *fmt, ...) OFM_PRINTF_LIKE(3, 4);

/* 1 when argv[i] is -h or --help. */
int cli_is_help(const char *arg);

#endif
