/*
 * cli_common.h — pieces every model command shares: the settings flags
 * (parsed the same way by static, dynamic, process, validate and batch) and
 * output-path safety.
 *
 * Owns nothing: flags are parsed into a caller's ofm_settings. Settings
 * precedence (docs/settings.md): C3D PROCESSING < --settings FILE < flags;
 * the caller merges its C3D values under the result of cli_settings_end().
 */
#ifndef OFM_CLI_COMMON_H
#define OFM_CLI_COMMON_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "ofm/error.h"
#include "ofm/model.h"

/* Start parsing: over becomes all unset. */
void cli_settings_begin(ofm_settings *over);

/* Try argv[*i] as a settings flag (both "--flag VALUE" and "--flag=VALUE"):
 *   --settings FILE, --version 1.0|1.1, --set NAME=VALUE,
 *   --hindfoot-flat L|R|both|none, --use-floor-ff L|R|both|none,
 *   --marker-diameter MM, --no-replace4, --replace4, --single-tibia,
 *   --new-hindfoot-flat, --new-hallux, --gap-fill.
 * Returns 1 when consumed (*i then indexes its last word), 0 when argv[*i]
 * is not a settings flag, -1 on a bad value or missing argument (err says
 * which; code OFM_EUSAGE, or the settings file's error). A settings file is
 * read when its flag is met and only fills what the flags (before or after
 * it) leave unset; with several files the first one given wins. */
int cli_settings_arg(int argc, char **argv, int *i, ofm_settings *over,
                     ofm_error *err);

/* Finish parsing (checks that need every flag). 0 or OFM_EUSAGE. */
int cli_settings_end(ofm_settings *over, ofm_error *err);

/* Settings for processing the walking trial c with calibration cal: the
 * walking trial's PROCESSING only fills values the calibration lacks (a
 * subject value missing from the static trial), then the command line's
 * `over` (settings file < flags) wins. Pass *out to ofm_process_dynamic(). */
void cli_dynamic_settings(const ofm_c3d *c, const ofm_calib *cal,
                          const ofm_settings *over, ofm_settings *out);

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

/* Print the warnings a trial's data quality calls for (ofm_quality_warning)
 * as "ofm <cmd>: warning: <path>: ..." on stderr; q may be NULL. replace4:
 * 1 when REPLACE4 ran (v1.0), -1 when unknown (then taken as on). */
void cli_quality_warnings(const char *cmd, const char *path,
                          const ofm_quality *q, int replace4);

/* Hold SIGINT, SIGTERM and SIGHUP while an output is written and renamed
 * into place, so an interrupted run leaves neither a partial output nor a
 * stray temporary file: the signal takes effect at cli_signals_release().
 * Single-threaded commands only. */
typedef struct cli_signals {
    sigset_t saved; /* the mask before cli_signals_hold() */
} cli_signals;
void cli_signals_hold(cli_signals *s);
void cli_signals_release(const cli_signals *s);

#endif
