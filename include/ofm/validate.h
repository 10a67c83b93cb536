/*
 * validate.h — what `ofm validate` (and a binding's validate) needs beside
 * the models: which folders and files of a validation tree are subjects
 * or processed trials, and Plug-in Gait's angle channels compared with a
 * Vicon-processed reference, with the marker-diameter rule of
 * ofm_pig_reference_check() deciding which rows are judged.
 *
 * Two layouts (docs/workflow.md, "Validation against Vicon"):
 *   subject folders  one folder per subject holding static.c3d,
 *                    dynamic.c3d and Vicon's dynamic_processed.c3d
 *                    (openOFM's Data_Validate), or one such folder;
 *   an archive       a folder of C3D walking trials Vicon processed, each
 *                    carrying its outputs and the values it ran with in
 *                    PROCESSING (no static trial), or one such file.
 *
 * Owns: the arrays ofm_validate_list() returns (ofm_validate_list_free);
 * everything else is plain values in the caller's structs (one subject's
 * outputs and reference only when ofm_validate_subject() is asked for
 * them: the caller frees them).
 */
#ifndef OFM_VALIDATE_H
#define OFM_VALIDATE_H

#include <stddef.h>

#include "ofm/archive.h"
#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the folders and files ---------------------------------------------- */

/* The three trials of a subject folder, in this order; the other files
 * there (static_processed.c3d, parameters.txt, ...) are not read. */
extern const char *const ofm_validate_trial_names[3];

/* One subject folder or one processed trial. */
typedef struct ofm_validate_entry {
    char name[256];          /* the folder's or file's name */
    char path[4096];         /* its path (root/name, or root itself) */
    int rc;                  /* OFM_OK, or why it cannot be one (OFM_EIO:
                                unreadable, a dangling link, a trial of the
                                three missing or not a file) */
    char error[4400];        /* the message when rc */
    int ignored;             /* a folder holding none of the three trial
                                names: not a subject, left out (note says
                                so); rc OFM_OK */
} ofm_validate_entry;

/* 1 when path is an archive: a C3D file, or a folder of C3D files
 * holding none of the three trial names (neither itself nor in a folder
 * of it); 0 otherwise (the subject layout, or a path that does not
 * exist: ofm_validate_list() reports it). */
int ofm_validate_is_archive(const char *path);

/* The entries of root, sorted by name; *out malloc'd, *n of them.
 * archive 0: root is one subject when it holds any of the three trial
 * names, else each folder in it is one (hidden entries, files and the
 * folder skip, may be NULL, left out; a folder holding none of the names
 * is an entry with ignored 1). Entries that cannot be examined, dangling
 * links and folders lacking a trial are entries with rc set: nothing is
 * left out silently. OFM_EIO when root is missing or unreadable or holds
 * no subject, OFM_EUSAGE when it is not a folder.
 * archive 1: root itself when it is a file, else its .c3d files (hidden
 * ones left out); an empty list is OFM_OK (the caller says no trial). */
int ofm_validate_list(const char *root, int archive, const char *skip,
                      ofm_validate_entry **out, size_t *n, ofm_error *err);
/* Release a list ofm_validate_list() made (NULL is fine): free(), for a
 * binding that cannot call the C library's free. */
void ofm_validate_list_free(ofm_validate_entry *list);

/* ---- Plug-in Gait against the reference --------------------------------- */

/* One angle channel: openofm's against the reference's, per component
 * over the frames both are valid (ofm_diff_series). A scalar
 * (AbsAnkleAngle) has one component, d[0]. */
typedef struct ofm_validate_row {
    char name[40];           /* "RKneeAngles" */
    int scalar;
    int pig;                 /* a Plug-in Gait channel */
    int computed;            /* 0: the reference has it, openofm did not */
    int judged;              /* 0: its difference is the marker diameter's
                                (check OFM_PIG_REF_DIAMETER): shown, not held
                                to thresholds */
    ofm_diff d[3];
} ofm_validate_row;

/* Channel name of ours (may be NULL: nothing computed) against ref's
 * into r, scalar: one component (Vicon stores a scalar in z, others in x:
 * compared in d[0]). Returns 0 when ref does not hold it (r untouched),
 * 1 when r is filled (computed 0 when ours lacks it). */
int ofm_validate_compare_channel(const ofm_outputs *ours, const ofm_c3d *ref,
                                 const char *name, int scalar, ofm_validate_row *r);

/* Every PiG angle channel the reference holds, right before left, in
 * ofm_pig_angle_name() order. */
typedef struct ofm_validate_pig {
    int ran;                 /* Plug-in Gait ran (values below) */
    ofm_pig_values values;
    size_t nrows;
    ofm_validate_row rows[2 * OFM_PIG_NANGLES];
    int check;               /* OFM_PIG_REF_*, when nrows */
    double worst;            /* largest |difference| over the rows (deg) */
    char note[700];          /* one line: the diameter used, the verdict */
} ofm_validate_pig;

/* Compare ours (PiG's outputs beside any others; may be NULL when PiG did
 * not run: ran 0) with reference ref: fills out (rows, worst, check,
 * note). A diameter the user gave (v->marker_diameter_from
 * OFM_PIG_MD_SETTING) is always judged; a row at float level stays judged.
 * Nothing to free. */
void ofm_validate_pig_compare(const ofm_outputs *ours, int ran,
                              const ofm_pig_values *v, const ofm_c3d *ref,
                              ofm_validate_pig *out);

/* 1 when c holds any of PiG's angle channels (L/R PelvisAngles ...
 * AbsAnkleAngle): Vicon's Plug-in Gait ran on it. */
int ofm_validate_has_pig(const ofm_c3d *c);

/* Plug-in Gait on a Vicon-processed walking trial c alone, as Nexus
 * reprocesses it (`ofm dynamic T --pig only`): from the subject values and
 * static offsets its PROCESSING stores, with over's PiG settings (may be
 * NULL: --pig-marker-diameter ...) over them; then compared with the
 * channels c holds (ofm_validate_pig_compare). When PiG cannot run (its
 * values or markers are missing), out->ran is 0 and the note says why:
 * that is not an error. Errors: memory only. source names c. */
int ofm_validate_pig_stored(const ofm_c3d *c, const char *source,
                            const ofm_settings *over, ofm_validate_pig *out,
                            ofm_error *err);

/* "agrees", "marker diameter", "differs", "static offsets": the
 * verdict OFM_PIG_REF_* check names in reports ("" when out of range). */
const char *ofm_validate_pig_check_name(int check);

/* ---- one subject folder --------------------------------------------------- */

/* The OFM channels compared, in report order, each right then left; the
 * last three only when the reference has them. ArchHeightIndex is a
 * scalar (one component). */
#define OFM_VALIDATE_NCHANNELS 8
extern const char *const ofm_validate_channels[OFM_VALIDATE_NCHANNELS];
#define OFM_VALIDATE_MAX_ROWS ((OFM_VALIDATE_NCHANNELS + OFM_PIG_NANGLES) * 2)

/* A component whose reference does not vary has no NRMSE (range 0); it
 * is judged by its RMSE instead: above this (deg, or index points) it
 * counts as exceeding a NRMSE threshold. */
#define OFM_VALIDATE_CONSTANT_REF_RMSE 1e-3

/* One subject compared with Vicon: plain values, nothing to free. */
typedef struct ofm_validate_result {
    size_t nframes;          /* frames of openofm's outputs */
    size_t nrows;            /* the OFM's rows, then PiG's (npig) */
    ofm_validate_row rows[OFM_VALIDATE_MAX_ROWS];
    size_t ncompared;        /* rows with >= 1 component compared */
    size_t frames_compared;  /* most frames any component was compared over */
    double mean_nrmse;       /* over the finite NRMSEs of judged rows; NaN:
                                none */
    int worst;               /* row of the largest judged NRMSE, -1: none */
    int worst_comp;          /* its component */
    int pig;                 /* Plug-in Gait ran (pig_values: its values) */
    ofm_pig_values pig_values;
    size_t npig;             /* PiG rows (the channels the reference has) */
    ofm_validate_pig pv;     /* their comparison: check, worst, note (its
                                rows are rows[nrows - npig ...]) */
    char warning[512];       /* "" or openofm's line: a foot was skipped */
} ofm_validate_result;

/* What validating refuses: a model version other than 1.0 (Vicon's
 * plug-in is v1.0) and PiG mode only (the OFM is what is validated):
 * OFM_EUSAGE. over may be NULL (OFM_OK). */
int ofm_validate_check_settings(const ofm_settings *over, ofm_error *err);

/* One subject folder dir (static.c3d, dynamic.c3d, dynamic_processed.c3d):
 * the static trial calibrated and the walking trial processed as `ofm
 * process` runs them with over (the settings file < the command line's
 * options; may be NULL; run as v1.0, Vicon's), then every OFM
 * channel the reference holds compared (ofm_validate_compare_channel) and,
 * unless over's PiG mode is off, PiG's (ofm_validate_pig_compare: the
 * marker-diameter rule decides which rows are judged). Returns OFM_OK with
 * out filled, or an error with err naming the file: the settings refused
 * (ofm_validate_check_settings), a trial unreadable or failing, and
 * OFM_EMODEL when nothing was compared (no OFM channel in common, or no
 * frame where both are valid: out is filled then too). ours and reference
 * (each may be NULL) receive openofm's outputs and the reference read
 * when the result is OFM_OK (the caller frees them: ofm_outputs_free,
 * ofm_c3d_free), NULL otherwise. */
int ofm_validate_subject(const char *dir, const ofm_settings *over,
                         ofm_validate_result *out, ofm_outputs **ours,
                         ofm_c3d **reference, ofm_error *err);

/* ---- one processed trial of an archive ------------------------------------ */

/* One Vicon-processed walking trial checked without its static trial. */
typedef struct ofm_validate_trial {
    int ignored;             /* neither the OFM's nor PiG's outputs (or only
                                PiG's with its mode off): not a processed
                                walking trial, nothing compared */
    ofm_archive_trial t;     /* the OFM's (nchannels 0: none in the file);
                                its array freed by ofm_validate_trial_free */
    ofm_validate_pig pig;    /* PiG's (nrows 0: none, or PiG off) */
} ofm_validate_trial;

/* The trial C3D file path read and checked: the OFM's outputs as its own
 * PROCESSING calibrates them (ofm_archive_check), PiG's from the values it
 * stores (ofm_validate_pig_stored) unless over's PiG mode is off; over
 * may be NULL. Returns OFM_OK with out filled (ignored 1 when the file has
 * no output to compare), or an error naming the file (unreadable, the OFM
 * failing, PiG's rows alone with PiG not run or no frame in common:
 * OFM_EMODEL); out is to be freed (ofm_validate_trial_free) either way. */
int ofm_validate_trial_check(const char *path, const ofm_settings *over,
                             ofm_validate_trial *out, ofm_error *err);
void ofm_validate_trial_free(ofm_validate_trial *t);

/* ---- flat accessors for language bindings (Python ctypes) -------------- */

/* ofm_validate_subject(dir, over) into a new result (free it with
 * ofm_capi_validate_free()); NULL with err set when it fails. */
ofm_validate_result *ofm_capi_validate_subject(const char *dir, const ofm_settings *over,
                                               ofm_error *err);
size_t ofm_capi_validate_nrows(const ofm_validate_result *v);
/* Row i's fields (name pointing into v; d its three components, d[0]
 * alone for a scalar); each pointer may be NULL; 0, or -1 when i is out
 * of range. */
int ofm_capi_validate_row(const ofm_validate_result *v, size_t i, const char **name,
                          int *scalar, int *pig, int *computed, int *judged,
                          const ofm_diff **d);
/* The counts, the mean NRMSE and the worst row (-1: none) and component. */
int ofm_capi_validate_summary(const ofm_validate_result *v, size_t *nframes,
                              size_t *ncompared, size_t *frames_compared,
                              double *mean_nrmse, long *worst_row, int *worst_comp);
/* The subject's Plug-in Gait comparison (ran 0 and no rows: PiG off). */
const ofm_validate_pig *ofm_capi_validate_subject_pig(const ofm_validate_result *v);
/* A PiG comparison's (a subject's or a trial's): ran, the marker diameter
 * it ran with and where from (ofm_pig_md_from_name), the rows, their
 * verdict (ofm_validate_pig_check_name), largest |difference| and note
 * (strings pointing into p or static); 0, or -1 for NULL. */
int ofm_capi_validate_pig(const ofm_validate_pig *p, int *ran, double *marker_diameter,
                          const char **diameter_from, size_t *nrows, const char **check,
                          double *worst, const char **note);
/* Its row i, as ofm_capi_validate_row(). */
int ofm_capi_validate_pig_row(const ofm_validate_pig *p, size_t i, const char **name,
                              int *scalar, int *computed, int *judged, const ofm_diff **d);
/* openofm's warning: "" or one line (a foot skipped, why). */
const char *ofm_capi_validate_warning(const ofm_validate_result *v);
void ofm_capi_validate_free(ofm_validate_result *v);

/* ofm_validate_trial_check(path, over) into a new result (free it with
 * ofm_capi_validate_trial_free()); NULL with err set when it fails. */
ofm_validate_trial *ofm_capi_validate_trial(const char *path, const ofm_settings *over,
                                            ofm_error *err);
/* ignored, frames, the Vicon plug-in whose rules applied (NULL when the
 * file has no OFM output) and why, the OFM channels; 0, or -1 for NULL. */
int ofm_capi_validate_trial_info(const ofm_validate_trial *t, int *ignored, size_t *nframes,
                                 const char **plugin, const char **plugin_why,
                                 size_t *nchannels);
/* OFM channel i (name pointing into t; d its components); 0 or -1. */
int ofm_capi_validate_trial_channel(const ofm_validate_trial *t, size_t i, const char **name,
                                    int *scalar, int *computed, const ofm_diff **d);
/* The trial's PiG comparison (ofm_capi_validate_pig, _pig_row). */
const ofm_validate_pig *ofm_capi_validate_trial_pig(const ofm_validate_trial *t);
void ofm_capi_validate_trial_free(ofm_validate_trial *t);

#ifdef __cplusplus
}
#endif
#endif
