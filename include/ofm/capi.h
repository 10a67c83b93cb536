/*
 * capi.h — the whole pipeline in two calls, and flat accessors for
 * language bindings (the Python package uses ctypes on these).
 *
 * Owns nothing new: every object is an ofm_c3d, ofm_settings, ofm_calib or
 * ofm_outputs of c3d.h / model.h, freed by its own _free() (settings made by
 * ofm_capi_settings_new() by ofm_capi_settings_free()). Strings and arrays
 * returned by accessors point into the object and live as long as it.
 * Accessors given an out-of-range index return 0 / NULL / -1.
 *
 * Settings precedence in ofm_run_static(): the static file's C3D PROCESSING
 * group, then `over` (the caller merges settings file < command line into
 * it); ofm_run_dynamic() passes `over` to ofm_process_dynamic().
 */
#ifndef OFM_CAPI_H
#define OFM_CAPI_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- pipeline --------------------------------------------------------- */

/* Calibrate on a static trial already read; name is used in messages. */
int ofm_run_static_c3d(const ofm_c3d *c, const char *name,
                       const ofm_settings *over, ofm_calib **out,
                       ofm_error *err);
/* The same for a caller that frees c next: c's point samples are freed
 * (c->points set NULL) as soon as the markers are taken from them, which
 * lowers the run's peak memory; c keeps its parameters and labels. */
int ofm_run_static_c3d_consume(ofm_c3d *c, const char *name,
                               const ofm_settings *over, ofm_calib **out,
                               ofm_error *err);
/* Read path and calibrate. */
int ofm_run_static(const char *path, const ofm_settings *over,
                   ofm_calib **out, ofm_error *err);
/* The options a calibration fixes (docs/settings.md), against the
 * overrides a walking trial is to be processed with, as `ofm dynamic`
 * checks them: a model version other than the calibration's is refused
 * (OFM_EUSAGE: recalibrate with it); L/RHindFootFlat, L/RUseFloorFF and
 * L/RXRayOffset other than the calibration's stay the calibration's, and
 * warning (warning_size bytes, may be NULL) says so, one line ("" when
 * none). over may be NULL. ofm_run_dynamic*() call it. */
int ofm_calib_check_overrides(const ofm_calib *cal, const ofm_settings *over, char *warning,
                              size_t warning_size, ofm_error *err);
/* Process a walking trial already read. The overrides are checked first
 * (ofm_calib_check_overrides; its warning leads the outputs' warning).
 * cal may be NULL only with over's pig_mode OFM_PIG_ONLY: Plug-in Gait
 * alone from the trial's own values, as `ofm dynamic TRIAL --pig only`
 * (ofm_run_dynamic and ofm_run_dynamic_files alike). */
int ofm_run_dynamic_c3d(const ofm_c3d *c, const char *name,
                        const ofm_calib *cal, const ofm_settings *over,
                        ofm_outputs **out, ofm_error *err);
int ofm_run_dynamic(const char *path, const ofm_calib *cal,
                    const ofm_settings *over, ofm_outputs **out,
                    ofm_error *err);
/* The settings a walking trial c is processed with after calibration
 * cal, as `ofm process` and `ofm dynamic` take them: c's PROCESSING only
 * fills values the calibration lacks (a subject value missing from the
 * static trial), then over (settings file < options; may be NULL) wins.
 * c and cal may be NULL. */
void ofm_dynamic_settings(const ofm_c3d *c, const ofm_calib *cal,
                          const ofm_settings *over, ofm_settings *out);
/* Read a walking trial and write its outputs to out_c3d and/or out_csv in
 * blocks (ofm_process_c3d_files: memory does not grow with the outputs).
 * An output that is the input file itself is refused (OFM_EUSAGE).
 * warning: NULL or warning_size bytes for the skipped-foot line. */
int ofm_run_dynamic_files(const char *path, const ofm_calib *cal,
                          const ofm_settings *over, const char *out_c3d,
                          const char *out_csv, char *warning,
                          size_t warning_size, ofm_error *err);

/* ---- settings --------------------------------------------------------- */

ofm_settings *ofm_capi_settings_new(void);   /* all unset; NULL on OOM */
void ofm_capi_settings_free(ofm_settings *s);
void ofm_capi_settings_set_version(ofm_settings *s, int version); /* 10/11 */

/* ---- C3D accessors ------------------------------------------------------ */

size_t ofm_capi_c3d_nframes(const ofm_c3d *c);
size_t ofm_capi_c3d_npoints(const ofm_c3d *c);
long ofm_capi_c3d_first_frame(const ofm_c3d *c);
double ofm_capi_c3d_point_rate(const ofm_c3d *c);
const char *ofm_capi_c3d_point_label(const ofm_c3d *c, size_t i);
const char *ofm_capi_c3d_point_desc(const ofm_c3d *c, size_t i);
/* Fill out[nframes*npoints*3] (frame-major) with x, y, z; NaN = invalid. */
void ofm_capi_c3d_points(const ofm_c3d *c, double *out);
/* Fill out[nframes*npoints] with residuals (negative = invalid). */
void ofm_capi_c3d_residuals(const ofm_c3d *c, double *out);
size_t ofm_capi_c3d_nanalog(const ofm_c3d *c);
size_t ofm_capi_c3d_analog_per_frame(const ofm_c3d *c);
double ofm_capi_c3d_analog_rate(const ofm_c3d *c);
const char *ofm_capi_c3d_analog_label(const ofm_c3d *c, size_t i);
/* nframes*analog_per_frame*nanalog scaled samples, or NULL when none. */
const double *ofm_capi_c3d_analog(const ofm_c3d *c);

size_t ofm_capi_c3d_ngroups(const ofm_c3d *c);
const char *ofm_capi_c3d_group_name(const ofm_c3d *c, size_t g);
size_t ofm_capi_c3d_nparams(const ofm_c3d *c, size_t g);
const char *ofm_capi_c3d_param_name(const ofm_c3d *c, size_t g, size_t i);
int ofm_capi_c3d_param_type(const ofm_c3d *c, size_t g, size_t i);
int ofm_capi_c3d_param_ndim(const ofm_c3d *c, size_t g, size_t i);
int ofm_capi_c3d_param_dim(const ofm_c3d *c, size_t g, size_t i, int k);
const void *ofm_capi_c3d_param_data(const ofm_c3d *c, size_t g, size_t i);

/* ---- calibration and output accessors --------------------------------- */

int ofm_capi_calib_version(const ofm_calib *cal);
int ofm_capi_calib_side_present(const ofm_calib *cal, int side);
double ofm_capi_calib_foot_length(const ofm_calib *cal, int side);
size_t ofm_capi_calib_npoints(const ofm_calib *cal);
/* Point i: name, side, segment and xyz[3] copied out; 0 or -1. */
int ofm_capi_calib_point(const ofm_calib *cal, size_t i, const char **name,
                         int *side, const char **segment, double *xyz);
size_t ofm_capi_calib_nvalues(const ofm_calib *cal);
int ofm_capi_calib_value(const ofm_calib *cal, size_t i, const char **name,
                         double *value);
/* ofm_calib.warning: "" or one line (a foot skipped, why); NULL for NULL. */
const char *ofm_capi_calib_warning(const ofm_calib *cal);

size_t ofm_capi_outputs_nframes(const ofm_outputs *o);
long ofm_capi_outputs_first_frame(const ofm_outputs *o);
double ofm_capi_outputs_rate(const ofm_outputs *o);
int ofm_capi_outputs_version(const ofm_outputs *o);
size_t ofm_capi_outputs_nchannels(const ofm_outputs *o);
const char *ofm_capi_outputs_name(const ofm_outputs *o, size_t i);
int ofm_capi_outputs_kind(const ofm_outputs *o, size_t i);
const double *ofm_capi_outputs_data(const ofm_outputs *o, size_t i);
/* ofm_outputs.warning: "" or one line (a foot skipped, why); NULL for NULL. */
const char *ofm_capi_outputs_warning(const ofm_outputs *o);

#ifdef __cplusplus
}
#endif
#endif
