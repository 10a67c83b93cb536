/*
 * process_priv.h — what the files of src/process/ share: which models a
 * trial gets and with which Plug-in Gait values.
 *
 * Owns: nothing.
 */
#ifndef OFM_PROCESS_PRIV_H
#define OFM_PROCESS_PRIV_H

#include "ofm/kinetics.h"
#include "ofm/process.h"

struct plat_worker;

/* ofm_worker (ofm/process.h): the platform's helper thread (worker.h). */
struct ofm_worker {
    struct plat_worker *w;
};

/* How long a session's helper spins between jobs before it sleeps: about
 * the time from PiG's static calibration to the walking trial's first
 * block in `ofm process` (the OFM's calibration, the trial read). */
#define PROCESS_WORKER_SPIN_S 0.004

/* The helper thread that runs opts' jobs: opts' worker, or (with
 * OFM_SESSION_THREADS and want) one started for this call (*own, stopped
 * by the caller with plat_worker_stop); NULL: run on this thread, and
 * opts' worker, if any, is told to rest (no job of PiG's comes here). */
struct plat_worker *process_worker(const ofm_session_opts *opts, int want,
                                   struct plat_worker **own);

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

/* ---- kinetics (process_kinetics.c) ------------------------------------- */

/* The Kinetics mode of over (unset: auto). */
int process_kinetics_mode(const ofm_settings *over);

/* Kinetics of trial c as over's Kinetics and ForcePlates say, once PiG's
 * stream pig (NULL: PiG does not run) is open with values pv: *kin the
 * whole trial's channels (NULL when they do not run: ki->note says why;
 * the caller frees it), ki what was done. 0, or an error (on: what is
 * missing; a bad ForcePlates, OFM_EUSAGE). */
int process_kinetics_open(const ofm_c3d *c, const char *source, const ofm_settings *over,
                          ofm_pig_stream *pig, const ofm_pig_values *pv, ofm_outputs **kin,
                          ofm_kinetics_info *ki, ofm_error *err);

/* kin's channels (kin may be NULL: none) from frame f0 on into dst
 * (kin->nchannels entries: the sample arrays kin's). */
void process_kinetics_block(const ofm_outputs *kin, size_t f0, ofm_channel *dst);

/* The whole-trial pass (ofm_process_trial_c3d): kinetics of trial c as
 * over says, from a PiG stream of its own with values pv, appended to
 * PiG's outputs p; ki what was done. 0, or an error as
 * process_kinetics_open's. */
int process_kinetics_trial(const ofm_c3d *c, const char *source, const ofm_settings *over,
                           const ofm_pig_values *pv, ofm_outputs *p, ofm_kinetics_info *ki,
                           ofm_error *err);

/* The plate assignment into the data quality (when kinetics ran). */
void process_kinetics_quality(ofm_quality *q, const ofm_kinetics_info *ki);

#endif
