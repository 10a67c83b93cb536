/*
 * cli_common.h — pieces every model command shares: the settings flags
 * (parsed the same way by static, dynamic, process, validate and batch) and
 * output-path safety.
 *
 * Owns nothing: flags are parsed into a caller's ofm_settings. Settings
 * precedence (docs/settings.md): C3D PROCESSING < --subject FILE.mp <
 * --settings FILE < flags; the caller merges its C3D values under the
 * result of cli_parse().
 */
#ifndef OFM_CLI_COMMON_H
#define OFM_CLI_COMMON_H

#include <stddef.h>
#include <stdio.h>

#include "cli/cli_opt.h"
#include "ofm/error.h"
#include "ofm/gait.h"
#include "ofm/model.h"

/* The settings flags every model command accepts (static, dynamic,
 * process, validate, batch), parsed by cli_parse() when a command's
 * cli_cmd.settings is set; their ids are CLI_SETTINGS_ID and up:
 *   --settings FILE, --subject FILE.mp, --model 1.0|1.1 (alias --version
 *   1.0|1.1), --set NAME=VALUE, --hindfoot-flat L|R|both|none,
 *   --use-floor-ff L|R|both|none, --marker-diameter MM, --no-replace4,
 *   --replace4, --single-tibia, --new-hindfoot-flat, --new-hallux,
 *   --gap-fill. */
#define CLI_SETTINGS_ID 0x1000
extern const cli_opt cli_settings_opts[];
extern const size_t cli_settings_nopts;

/* The three command-line sources, kept apart until every flag is read so
 * that precedence does not depend on their order on the command line. */
typedef struct cli_settings_state {
    ofm_settings flags;   /* --model, --set, --marker-diameter ... */
    ofm_settings files;   /* --settings FILE, merged in order, later winning */
    ofm_settings subject; /* --subject FILE.mp, later winning */
} cli_settings_state;

void cli_settings_state_init(cli_settings_state *st);

/* One settings flag (id from cli_settings_opts, name as typed, value NULL
 * for a switch). *file is set to the file a --settings or --subject flag
 * read. 0, or OFM_EUSAGE / the file's error with err saying which. */
int cli_settings_option(cli_settings_state *st, const char *cmd, int id,
                        const char *name, const char *value, const char **file,
                        ofm_error *err);

/* out = subject file < settings files < flags (docs/settings.md). */
void cli_settings_resolve(const cli_settings_state *st, ofm_settings *out);

/* Settings for processing the walking trial c with calibration cal: the
 * walking trial's PROCESSING only fills values the calibration lacks (a
 * subject value missing from the static trial), then the command line's
 * `over` (settings file < flags) wins. Pass *out to ofm_process_dynamic(). */
void cli_dynamic_settings(const ofm_c3d *c, const ofm_calib *cal,
                          const ofm_settings *over, ofm_settings *out);

/* A number for a table: "-" when not finite, "0" for zero, scientific
 * notation (1.234e-05) below 0.01 in magnitude so that small differences
 * do not print as 0.000000, else fixed with `decimals` decimals. Returns
 * buf (at least CLI_NUM_SIZE bytes). */
#define CLI_NUM_SIZE 40
const char *cli_fmt_num(char *buf, double x, int decimals);

/* mkdir -p path, recording in *made how many folders of path (itself and
 * its parents) did not exist before, so that a failed run can take back
 * exactly those with cli_unmake_dirs(). 0, or -1 with errno. */
int cli_make_dirs(const char *path, int *made);

/* Remove the folders cli_make_dirs() created for path: empty folders
 * under path (depth first), then path and its made - 1 created parents.
 * Only empty folders are removed (rmdir), never a file. */
void cli_unmake_dirs(const char *path, int made);

/* The "settings options:" block of a --help text. */
void cli_settings_usage(FILE *f);

/* 1 when paths a and b name the same file: the same device and inode for
 * existing files (hard links and symlinks included), else the same
 * canonical folder and base name. */
int cli_same_file(const char *a, const char *b);

/* Refuse outputs that would overwrite an input or each other, or whose
 * folder does not exist or cannot be written (OFM_EIO). NULL and "-"
 * (standard output) entries are skipped. Prints "ofm <cmd>: refusing to write OUT: it is the same file
 * as input IN" and returns OFM_EUSAGE, or returns 0. */
int cli_check_outputs(const char *cmd, const char *const *outs, size_t nouts,
                      const char *const *ins, size_t nins);

/* Read a calibration from our text file or from a C3D holding one in
 * PROCESSING (ofm_calib_to_c3d or Vicon's plug-in), told apart by content. */
int cli_read_calib(const char *path, ofm_calib **out, ofm_error *err);

/* Set the walking trial c's events for its output as --events says
 * (ofm_events_prepare) and put into msg what the user should hear ("" when
 * the trial's own events were kept as they are): e.g. "no events in the
 * trial: detected 12 (4 from force plates, 8 from markers)". Returns 0 or
 * an OFM_E* code with err set. */
int cli_trial_events(ofm_c3d *c, ofm_events_mode mode, char *msg, size_t msgsize,
                     size_t *ndetected, ofm_error *err);

/* Parse --events VALUE into *mode; 0, or OFM_EUSAGE after printing. */
int cli_events_option(const char *cmd, const char *name, const char *value,
                      ofm_events_mode *mode);

/* Print the warnings a trial's data quality calls for (ofm_quality_warning)
 * as "ofm <cmd>: warning: <path>: ..." on stderr; q may be NULL. replace4:
 * 1 when REPLACE4 ran (v1.0). */
void cli_quality_warnings(const char *cmd, const char *path,
                          const ofm_quality *q, int replace4);

#endif
