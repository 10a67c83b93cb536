/*
 * process.h — the combined pass (src/process/): the Oxford Foot Model and
 * Plug-in Gait's lower body on the same trial, as a lab processes a
 * session: one static calibration holding both models' values, and each
 * walking trial processed by both in one pass, written to one C3D and one
 * CSV (the OFM's channels first, then PiG's).
 *
 * Which models run: the settings' PiG mode (ofm_settings.pig_mode, --pig):
 *   off   the OFM alone: every output byte for byte what it was before
 *         Plug-in Gait existed;
 *   auto  (unset) the OFM, and PiG when the trial has its markers and its
 *         subject values can be found (else a note says why not);
 *   on    both; PiG's missing markers or values are errors;
 *   only  PiG alone (no OFM calibration needed).
 * The OFM's channels are bitwise the same whether PiG runs or not.
 *
 * Settings: `over` is what the OFM gets (as ofm_process_dynamic() takes
 * it); `pig_over` the caller's own settings for Plug-in Gait (the command
 * line's, a binding's options: its mode and values over the calibration's
 * or the trial's), NULL to take only the mode from over (a caller that
 * merged the trial's PROCESSING into over: its stored values must not
 * override a calibration's).
 *
 * Owns: what it returns (an ofm_calib, an ofm_outputs, an ofm_quality),
 * freed by their own _free().
 */
#ifndef OFM_PROCESS_H
#define OFM_PROCESS_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/quality.h"
#include "ofm/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a run did, for the caller to tell the user. */
typedef struct ofm_process_info {
    char warning[512];        /* the OFM's: "" or one line, a foot skipped */
    int ofm;                  /* 1 when the OFM ran */
    int pig;                  /* 1 when Plug-in Gait ran */
    ofm_pig_values pig_values; /* the values it ran with (pig 1) */
    char pig_note[640];       /* PiG's marker diameter and where it came
                                 from, the progression rule; or why PiG
                                 did not run (auto); "" when off */
    int kinetics;             /* 1 when PiG's kinetics ran (ofm/kinetics.h) */
    char kinetics_note[256];  /* the force plates of each foot and how they
                                 were decided; or why kinetics did not run
                                 (auto); "" when off */
} ofm_process_info;

/* Flags of the calls below. */
enum {
    OFM_SESSION_CONSUME = 1, /* c's samples may be freed once read (the
                                caller frees c next: a smaller peak) */
    OFM_SESSION_THREADS = 2  /* Plug-in Gait beside the OFM in a second
                                thread (the same bytes; for a single job,
                                not for a batch whose jobs fill the cores) */
};

/* A helper thread for the Plug-in Gait jobs of one caller thread
 * (OFM_SESSION_THREADS): start it first, before the trials are read, so
 * that its start-up (a millisecond or more on a small virtual machine) is
 * hidden behind the reading; it stays awake a few milliseconds between
 * jobs, then sleeps (never a busy processor for long). A job it has not
 * taken when the caller needs the result is run by the caller: the bytes
 * are the same whoever runs it. For one job (`ofm process`), not for a
 * batch whose jobs already fill the cores. NULL when no thread could be
 * started, or the process may run on one processor only (a helper would
 * only take turns with the caller): the calls below then run everything
 * on the caller's thread. */
typedef struct ofm_worker ofm_worker;
ofm_worker *ofm_worker_start(void);
void ofm_worker_stop(ofm_worker *w); /* NULL does nothing */
/* As ofm_worker_stop, without waiting for the thread to end (it frees
 * itself as it does): for a program about to exit, 0.1-0.2 ms sooner. */
void ofm_worker_release(ofm_worker *w);

/* How the calls below run. */
typedef struct ofm_session_opts {
    unsigned flags;     /* OFM_SESSION_* */
    ofm_worker *worker; /* with OFM_SESSION_THREADS: PiG's jobs go to it
                           (one caller thread only); NULL: the call starts
                           a helper of its own for its jobs */
} ofm_session_opts;

/* Calibrate on the static trial c (already read): the OFM, as
 * ofm_run_static_c3d() does, unless PiG is "only", and Plug-in Gait as the
 * PiG mode of over says, its values in (*out)->pig. flags: OFM_SESSION_*.
 * info may be NULL. Errors name the file (name). */
int ofm_calibrate_session_c3d(ofm_c3d *c, unsigned flags, const char *name,
                              const ofm_settings *over, ofm_calib **out,
                              ofm_process_info *info, ofm_error *err);
/* The same with opts (NULL: no flags, no worker) for flags. */
int ofm_calibrate_session_c3d_opts(ofm_c3d *c, const ofm_session_opts *opts,
                                   const char *name, const ofm_settings *over,
                                   ofm_calib **out, ofm_process_info *info,
                                   ofm_error *err);

/* The session's values into c's PROCESSING group, as the outputs carry
 * them: the OFM's calibration (ofm_calib_to_c3d, when cal holds one), then
 * Plug-in Gait's values pv (ofm_pig_values_to_c3d; pv may be NULL) by
 * Vicon's names. Where a PiG value replaces the OFM's of the same name
 * (the static offsets PiG computes, ...) the OFM's is kept as OFM<name>,
 * so that ofm_calib_from_c3d() gives the OFM its own calibration back. */
int ofm_session_to_c3d(const ofm_calib *cal, const ofm_pig_values *pv, ofm_c3d *c,
                       ofm_error *err);

/* A calibration read from a C3D (ofm_calib_from_c3d): the OFM's, and
 * Plug-in Gait's values from the same PROCESSING group (as Vicon's
 * dynamic pipeline takes them from the static's) when it holds them
 * (L/RLegLength). */
int ofm_session_calib_from_c3d(const ofm_c3d *c, const char *source,
                               ofm_calib **out, ofm_error *err);

/* Both models on the whole trial c, their outputs in one ofm_outputs (the
 * OFM's channels first, with its data quality; then PiG's). static_trial:
 * the trial is the static one (PiG's static foot; the OFM's outputs over
 * the standing frames). info may be NULL. */
int ofm_process_trial_c3d(const ofm_c3d *c, const char *name, const ofm_calib *cal,
                          const ofm_settings *over, const ofm_settings *pig_over,
                          int static_trial,
                          ofm_outputs **out, ofm_process_info *info,
                          ofm_error *err);

/* The whole walking-trial job in blocks (ofm_stream, ofm_pig_stream):
 * process the trial of C3D file c with the models the PiG mode picks and
 * write out_c3d (c with the output channels, the OFM's calibration and
 * PiG's values in PROCESSING: byte for byte what ofm_outputs_to_c3d() +
 * ofm_calib_to_c3d() + ofm_pig_values_to_c3d() + ofm_c3d_write() give)
 * and/or out_csv (as ofm_outputs_write_csv()), each through a temporary
 * file, holding one block of outputs at a time. Either output may be NULL.
 * c's parameters are updated as those calls would update them; its
 * samples are not touched. source names c in messages; block 0 as for
 * ofm_stream_open(); with more than one block, each is written by a second
 * thread while the next is computed (the bytes are those of one thread).
 * out_c3d also gets the trial's OFM_QUALITY group (ofm_quality_to_c3d,
 * every output channel); a trial none of whose output frames is valid is
 * an OFM_EMODEL error and writes nothing. *quality (may be NULL) receives
 * the whole trial's data quality (the caller frees it; set also when
 * processing failed once the models had run); info may be NULL. flags:
 * OFM_SESSION_THREADS (each block's Plug-in Gait in a second thread while
 * the OFM computes it). */
int ofm_process_c3d(ofm_c3d *c, const char *source, const ofm_calib *cal,
                    const ofm_settings *over, const ofm_settings *pig_over,
                    const char *out_c3d,
                    const char *out_csv, size_t block, unsigned flags,
                    ofm_process_info *info, ofm_quality **quality, ofm_error *err);
/* The same with opts (NULL: no flags, no worker) for flags. */
int ofm_process_c3d_opts(ofm_c3d *c, const char *source, const ofm_calib *cal,
                         const ofm_settings *over, const ofm_settings *pig_over,
                         const char *out_c3d, const char *out_csv, size_t block,
                         const ofm_session_opts *opts, ofm_process_info *info,
                         ofm_quality **quality, ofm_error *err);

/* ofm_process_c3d() (pig_over NULL) with the OFM's warning line only
 * (warning may be NULL: warning_size bytes). */
int ofm_process_c3d_files(ofm_c3d *c, const char *source, const ofm_calib *cal,
                          const ofm_settings *overrides, const char *out_c3d,
                          const char *out_csv, size_t block, char *warning,
                          size_t warning_size, ofm_error *err);
int ofm_process_c3d_files_q(ofm_c3d *c, const char *source,
                            const ofm_calib *cal, const ofm_settings *overrides,
                            const char *out_c3d, const char *out_csv,
                            size_t block, char *warning, size_t warning_size,
                            ofm_quality **quality, ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
