/*
 * archive.h — trials from labs' archives, processed by one of Vicon's OFM
 * plug-ins: which plug-in made a file, how many times Vicon's older
 * pipeline ran on it, and the check of openofm's outputs against the
 * ones the file stores (what `ofm validate` runs on a folder of processed
 * trials). docs/model-v1.0.md, "Vicon's plug-in versions", says what is
 * reproduced and how it was checked.
 *
 * Owns: nothing beyond the caller's structs (plain values) and the
 * ofm_archive_trial arrays ofm_archive_trial_free() releases.
 */
#ifndef OFM_ARCHIVE_H
#define OFM_ARCHIVE_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- which plug-in ------------------------------------------------------ */

/* OFM_PLUGIN_LEGACY when c's PROCESSING shows the older plug-in (one of
 * its options HindFootDefn, UseSTAL, HalluxUsed, ProxFFfactor or the
 * one-for-both-sides UseFloorFF; or a side whose %-calibration has no
 * %<side>D5Mlat, which that plug-in did not store for the right foot), else
 * OFM_PLUGIN_2020. why (may be NULL) receives the reason, "" for 2020. */
ofm_plugin ofm_plugin_of_c3d(const ofm_c3d *c, char *why, size_t size);
/* The same for a calibration (its values and points, as
 * ofm_calib_from_c3d() read them). */
ofm_plugin ofm_plugin_of_calib(const ofm_calib *cal, char *why, size_t size);

/* The older plug-in's options in c's PROCESSING that ask for formulas
 * openofm does not implement: OFM_EMODEL naming the option and its value
 * (HindFootDefn other than 1, UseSTAL other than 1, HalluxUsed other than
 * 0, ProxFFfactor other than 2, UseFloorFF against L/RUseFloorFF); 0
 * when every value there means the 2020 formulas. source names c. */
int ofm_plugin_check_c3d(const ofm_c3d *c, const char *source, ofm_error *err);

/* The plug-in whose rules apply: s->plugin when 2020 or legacy; for auto
 * (or unset) legacy when the calibration (may be NULL) or the trial (may
 * be NULL) shows the older plug-in, else 2020. why (may be NULL) says what
 * decided. Version 1.1 is openofm's, not Vicon's: OFM_PLUGIN_2020. */
ofm_plugin ofm_plugin_choose(const ofm_settings *s, const ofm_calib *cal,
                             const ofm_c3d *trial, char *why, size_t size);

/* "2020" or "legacy". */
const char *ofm_plugin_name(ofm_plugin p);

/* ---- Vicon's re-runs ---------------------------------------------------- */

/* How many times the older pipeline ran on a processed trial, per side,
 * from its stored HE1 (each run smoothed the heel once more). */
typedef struct ofm_reruns {
    int compared[2];   /* 1: the trial has HEE and HE1 for that side */
    int k[2];          /* runs whose heel HE1 is (within 1e-3 mm); 0 none */
    int best[2];       /* the closest run count (when none fits) */
    double dev[2];     /* mm: HE1's largest distance from run k (or best) */
} ofm_reruns;

/* The runs of trial c (source names it in messages). 0, or an error
 * (memory, a bad file). */
int ofm_reruns_of_c3d(const ofm_c3d *c, const char *source, ofm_reruns *out,
                      ofm_error *err);

/* One line for people: "Vicon's older plug-in ran 3 times on this trial
 * (left, from its HE1), 2 times (right)", "no run count fits the right
 * HE1 (closest 2, 0.31 mm off)", or "" when nothing was compared. */
void ofm_reruns_describe(const ofm_reruns *r, char *buf, size_t size);

/* ---- a processed trial checked against openofm ------------------------- */

/* One output channel of the file against openofm's: per component over
 * the frames where both are valid (frame 0 of a foot whose heel is
 * rebuilt from 2 or more runs left out: what Vicon did there is not
 * known, so it is reported apart). A scalar (ArchHeightIndex) has one
 * component, d[0]. */
typedef struct ofm_archive_channel {
    char name[40];           /* "RHFTBA" */
    int scalar;
    int computed;            /* 0: the file has it, openofm did not make it */
    ofm_diff d[3];
    double frame0_max;       /* largest |difference| at frame 0 when it was
                              * left out, else NaN */
    size_t only_file;        /* frames valid in the file only */
    size_t only_ours;        /* frames valid in openofm's output only */
} ofm_archive_channel;

/* What ofm_archive_check() found for one trial. */
typedef struct ofm_archive_trial {
    size_t nframes;
    long first_frame;
    ofm_plugin plugin;       /* the rules applied */
    char plugin_why[200];    /* why ("" for 2020 by default) */
    ofm_reruns found;        /* the runs the file's HE1 shows, per foot */
    int runs[2];             /* the runs rebuilt, per foot (1 = the model) */
    char warning[512];       /* the model's warning line ("" none) */
    size_t nchannels;
    ofm_archive_channel *channels; /* malloc'd, owned */
} ofm_archive_trial;

/* The OFM channels checked (L and R each), NULL-terminated: TIBA, HFTFL,
 * HFTBA, FFTBA, FFHFA, HXFFA, FETBA, ArchHeightIndex. */
extern const char *const ofm_archive_channels[];

/* 1 when c holds OFM outputs (any of ofm_archive_channels on either
 * side): a processed walking trial to check; 0 otherwise. */
int ofm_archive_is_trial(const ofm_c3d *c);

/* Process walking trial c with the calibration its own PROCESSING holds
 * (ofm_calib_from_c3d: Vicon's plug-in stores it there) and over (may be
 * NULL: settings options, Plugin, ViconReruns; the file's PROCESSING
 * under the calibration under over, as ofm dynamic), then compare every
 * channel of ofm_archive_channels the file holds with openofm's. out is
 * the caller's (ofm_archive_trial_free releases its array). Errors as
 * ofm_calib_from_c3d() and ofm_process_dynamic() give them, naming source;
 * OFM_EMODEL when the file holds none of the channels or none shares a
 * frame with openofm's. */
int ofm_archive_check(const ofm_c3d *c, const char *source,
                      const ofm_settings *over, ofm_archive_trial *out,
                      ofm_error *err);
void ofm_archive_trial_free(ofm_archive_trial *t);

/* One line on the hindfoot for people, "" when there is nothing to say:
 * the file's heel is that of k >= 2 runs (or of no run count), so its
 * hindfoot channels differ from the model's by Vicon's defect, or the
 * runs were rebuilt to match it. */
void ofm_archive_hindfoot_note(const ofm_archive_trial *t, char *buf,
                               size_t size);

#ifdef __cplusplus
}
#endif
#endif
