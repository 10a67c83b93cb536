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
 * everything else is plain values in the caller's structs.
 */
#ifndef OFM_VALIDATE_H
#define OFM_VALIDATE_H

#include <stddef.h>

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

#ifdef __cplusplus
}
#endif
#endif
