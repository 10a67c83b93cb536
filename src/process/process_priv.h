/*
 * process_priv.h — what the files of src/process/ share: which models a
 * trial gets and with which Plug-in Gait values.
 *
 * Owns: nothing.
 */
#ifndef OFM_PROCESS_PRIV_H
#define OFM_PROCESS_PRIV_H

#include "ofm/process.h"

/* The PiG mode of over (unset: auto). */
int process_pig_mode(const ofm_settings *over);

/* 1 when the OFM runs on a walking trial with calibration cal: the mode
 * is not "only" and cal holds an OFM calibration (a foot). */
int process_ofm_runs(int mode, const ofm_calib *cal);

/* Whether Plug-in Gait runs on trial c (static_trial: the static one) and
 * with which values: the calibration's PiG values (cal may be NULL) with
 * over's on top, else c's PROCESSING with over's on top. *run = 1 and *v
 * filled, or *run = 0 with info->pig_note saying why (auto, off). Returns
 * 0, or an OFM_EMODEL error (mode on/only) naming what is missing. */
int process_pig_plan(const ofm_c3d *c, const char *source, const ofm_calib *cal,
                     const ofm_settings *over, int static_trial, int *run,
                     ofm_pig_values *v, ofm_process_info *info, ofm_error *err);

/* The note of a PiG run: the diameter and its source, the progression. */
void process_pig_note(ofm_process_info *info, const ofm_pig_values *v,
                      const char *progression);

/* Append src's channels to dst (moved: src is freed). 0, or OFM_ENOMEM
 * (src freed, dst unchanged). */
int process_merge_outputs(ofm_outputs *dst, ofm_outputs *src, ofm_error *err);

/* The OFM alone (capi.c): the static calibration as ofm_run_static_c3d()
 * did before Plug-in Gait (owned: c or NULL, its samples freed once read),
 * and a whole walking trial as ofm_run_dynamic_c3d() did. */
int process_ofm_static(const ofm_c3d *c, ofm_c3d *owned, const char *name,
                       const ofm_settings *over, ofm_calib **out, ofm_error *err);
int process_ofm_dynamic(const ofm_c3d *c, const char *name, const ofm_calib *cal,
                        const ofm_settings *over, ofm_outputs **out, ofm_error *err);

/* The data quality of outputs o's channels (a new one; NULL with err set
 * when out of memory). */
ofm_quality *process_quality_count(const ofm_outputs *o, ofm_error *err);
/* One quality of the OFM's (oq: its channels and markers) and PiG's (pq:
 * its channels), both consumed: the OFM's channels, PiG's, the OFM's
 * markers; a frame valid where a channel of either model is. Either may
 * be NULL (the other is returned); NULL with err set when out of memory
 * (both freed). */
ofm_quality *process_quality_join(ofm_quality *oq, ofm_quality *pq, ofm_error *err);

#endif
