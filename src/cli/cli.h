/*
 * cli.h — the `ofm` command line: one function per sub-command.
 *
 * Each cmd_* receives argv with argv[0] = the sub-command name and returns
 * the process exit status: 0, or one of the OFM_E* codes of ofm/error.h.
 * Errors are printed as one line "ofm <cmd>: <message>" on stderr.
 */
#ifndef OFM_CLI_H
#define OFM_CLI_H

#include <stddef.h>
#include <stdio.h>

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
int cmd_cycles(int argc, char **argv);    /* cli_cycles.c */
int cmd_norms(int argc, char **argv);     /* cli_norms.c */
int cmd_report(int argc, char **argv);    /* cli_report.c */

/* Print "ofm <cmd>: <msg>\n" to stderr and return code. */
int cli_fail(const char *cmd, int code, const char *fmt, ...) OFM_PRINTF_LIKE(3, 4);

/* fprintf(stderr, fmt, ...) with control characters of the text escaped
 * (newlines kept), for warnings and notes that quote the user's files. */
int cli_eprintf(const char *fmt, ...) OFM_PRINTF_LIKE(1, 2);

/* 1 when argv[i] is -h or --help. */
int cli_is_help(const char *arg);

/* The gait cycles (ofm/cycles.h) of processed trials, means computed,
 * named as ofm_cycles_add_files() names them; folder (may be NULL)
 * receives the folder holding them all. NULL after printing "ofm <cmd>:
 * ..." with *rc the exit status (cli_cycles.c). */
struct ofm_cycles;
struct ofm_cycles *cli_load_cycles(const char *cmd, char **files, int nfiles,
                                   size_t npoints, char *folder, size_t folder_size,
                                   int *rc);
/* The report of the given processed trials to out (cli_report.c); norms
 * may be NULL. Returns the exit status after printing any error. */
int cli_write_report(const char *cmd, char **files, int nfiles,
                     const char *out, const char *norms, const char *title,
                     int allow_mismatch, size_t npoints);
/* --points N: 0, or prints the error and returns OFM_EUSAGE. */
int cli_parse_points(const char *cmd, const char *arg, size_t *out);

/* ofm validate on processed walking trials without static trials
 * (cli_validate_archive.c; ofm_validate_is_archive says which mode): the
 * check itself, printing the report and returning the exit status. */
struct ofm_settings;
int cli_validate_archive(const char *path, const struct ofm_settings *over,
                         int json, double max_nrmse, double max_diff);
/* "note: LABEL: ..." on f when processed trial c (path names it) holds a
 * heel of 2 or more runs of Vicon's older pipeline, or of no run count
 * (its HE1 against its HEE: ofm_reruns_of_c3d); nothing otherwise. */
struct ofm_c3d;
void cli_reruns_note(FILE *f, const char *label, const struct ofm_c3d *c,
                     const char *path);

#endif
