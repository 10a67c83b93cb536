/* capi.c — pipeline helpers and flat accessors for bindings (capi.h).
 * The pipeline runs the session's models (ofm/process.h): the OFM and, as
 * the settings' PiG mode says, Plug-in Gait. */
#include "ofm/capi.h"
#include "ofm/process.h"
#include "process/process_priv.h"

#include "model/model_priv.h"
#include "util/paths.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- pipeline --------------------------------------------------------- */

int process_ofm_static(const ofm_c3d *c, ofm_c3d *owned, const char *name,
                       const ofm_settings *over, ofm_calib **out, ofm_error *err)
{
    *out = NULL;
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_settings_from_c3d(c, &s); /* an absent PROCESSING group is fine */
    if (over)
        ofm_settings_merge(&s, over);
    /* Vicon's older plug-in (ofm/archive.h): its options' values checked;
     * its one UseFloorFF; its rules when its options show and no plug-in is
     * given (the calibration then carries Plugin for the walking trials) */
    int rc = ofm_plugin_check_c3d(c, name, err);
    if (rc != OFM_OK)
        return rc;
    ofm_plugin_settings_from_c3d(c, &s);
    if (s.plugin != OFM_PLUGIN_2020 && s.plugin != OFM_PLUGIN_LEGACY &&
        s.version != OFM_V1_1 && ofm_plugin_of_c3d(c, NULL, 0) == OFM_PLUGIN_LEGACY)
        s.plugin = OFM_PLUGIN_LEGACY;
    /* errors name the file */
    rc = owned ? ofm_calibrate_c3d_consume(owned, name, &s, out, err)
               : ofm_calibrate_c3d(c, name, &s, out, err);
    if (rc != OFM_OK)
        return rc;
    /* the subject values every walking trial will need: missing ones fail
     * here, naming the static trial, not later at each walking trial */
    if ((rc = ofm_settings_check_subject(&(*out)->settings, err)) != 0) {
        ofm_calib_free(*out);
        *out = NULL;
        if (name && err && err->code != OFM_OK)
            ofm_error_prefix(err, "%s: ", name);
    }
    return rc;
}

int ofm_run_static_c3d(const ofm_c3d *c, const char *name,
                       const ofm_settings *over, ofm_calib **out,
                       ofm_error *err)
{
    /* consume 0: c is only read */
    return ofm_calibrate_session_c3d((ofm_c3d *)c, 0, name, over, out, NULL, err);
}

int ofm_run_static_c3d_consume(ofm_c3d *c, const char *name,
                               const ofm_settings *over, ofm_calib **out,
                               ofm_error *err)
{
    return ofm_calibrate_session_c3d(c, OFM_SESSION_CONSUME, name, over, out, NULL, err);
}

int ofm_run_static(const char *path, const ofm_settings *over,
                   ofm_calib **out, ofm_error *err)
{
    ofm_c3d *c = NULL;
    *out = NULL;
    int rc = ofm_trial_c3d_read(path, over, &c, NULL, 0, err);
    if (rc != OFM_OK)
        return rc;
    rc = ofm_run_static_c3d_consume(c, path, over, out, err);
    ofm_c3d_free(c);
    return rc;
}

int ofm_calib_check_overrides(const ofm_calib *cal, const ofm_settings *over, char *warning,
                              size_t warning_size, ofm_error *err)
{
    if (warning && warning_size)
        warning[0] = '\0';
    if (!cal)
        return ofm_error_set(err, OFM_EUSAGE, "no calibration");
    if (!over)
        return OFM_OK;
    const char *have_v = cal->version == OFM_V1_1 ? "1.1" : "1.0";
    const char *want_v = over->version == OFM_V1_1 ? "1.1" : "1.0";
    if (over->version && over->version != cal->version)
        return ofm_error_set(err, OFM_EUSAGE,
                             "model %s differs from the calibration's %s; recalibrate "
                             "with model %s (ofm static --model %s)",
                             want_v, have_v, want_v, want_v);
    static const char *const fixed[] = {"LHindFootFlat", "RHindFootFlat", "LUseFloorFF",
                                        "RUseFloorFF", "LXRayOffset", "RXRayOffset"};
    size_t len = 0, nfixed = 0;
    for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
        double want, have;
        if (ofm_settings_get(over, fixed[i], &want) != 0)
            continue;
        if (ofm_settings_get(&cal->settings, fixed[i], &have) == 0 && have == want)
            continue;
        nfixed++;
        if (warning && len < warning_size) {
            int w = snprintf(warning + len, warning_size - len, "%s%s", len ? ", " : "",
                             fixed[i]);
            len += w > 0 ? (size_t)w : 0;
        }
    }
    if (nfixed && warning && len < warning_size)
        snprintf(warning + len, warning_size - len,
                 " %s fixed by the calibration (kept as it has %s); recalibrate to change %s",
                 nfixed > 1 ? "are" : "is", nfixed > 1 ? "them" : "it",
                 nfixed > 1 ? "them" : "it");
    return OFM_OK;
}

/* "a; b" into w (size bytes) from the overrides' line a and w's own b. */
static void lead_warning(char *w, size_t size, const char *a)
{
    size_t la = strlen(a), lw = strlen(w), sep = lw ? 2 : 0;
    if (!la || !size)
        return;
    if (la + sep >= size) /* no room for the old text: a alone */
        la = size - 1, sep = 0, lw = 0;
    if (la + sep + lw >= size)
        lw = size - 1 - la - sep;
    memmove(w + la + sep, w, lw);
    memcpy(w, a, la);
    if (sep)
        memcpy(w + la, "; ", 2);
    w[la + sep + lw] = '\0';
}

int ofm_run_dynamic_c3d(const ofm_c3d *c, const char *name,
                        const ofm_calib *cal, const ofm_settings *over,
                        ofm_outputs **out, ofm_error *err)
{
    return ofm_process_trial_c3d(c, name, cal, over, over, 0, out, NULL, err);
}

int process_ofm_dynamic(const ofm_c3d *c, const char *name, const ofm_calib *cal,
                        const ofm_settings *over, ofm_outputs **out, ofm_error *err)
{
    *out = NULL;
    char fixed[512];
    int rc = ofm_calib_check_overrides(cal, over, fixed, sizeof fixed, err);
    if (rc != OFM_OK)
        return rc;
    ofm_trial *t = NULL;
    rc = ofm_trial_from_c3d(c, name, &t, err);
    if (rc != OFM_OK)
        return rc;
    rc = ofm_process_dynamic(t, cal, over, out, err);
    ofm_trial_free(t);
    if (rc != OFM_OK && name && err && err->code != OFM_OK)
        ofm_error_prefix(err, "%s: ", name);
    if (rc == OFM_OK)
        lead_warning((*out)->warning, sizeof (*out)->warning, fixed);
    return rc;
}

int ofm_run_dynamic(const char *path, const ofm_calib *cal,
                    const ofm_settings *over, ofm_outputs **out,
                    ofm_error *err)
{
    ofm_c3d *c = NULL;
    *out = NULL;
    int rc = ofm_trial_c3d_read(path, over, &c, NULL, 0, err);
    if (rc != OFM_OK)
        return rc;
    rc = ofm_run_dynamic_c3d(c, path, cal, over, out, err);
    ofm_c3d_free(c);
    return rc;
}

void ofm_dynamic_settings(const ofm_c3d *c, const ofm_calib *cal,
                          const ofm_settings *over, ofm_settings *out)
{
    ofm_settings_init(out);
    if (c)
        ofm_settings_from_c3d(c, out);
    if (cal)
        ofm_settings_merge(out, &cal->settings);
    if (over)
        ofm_settings_merge(out, over);
}

/* 1 when out names the same file as in (a link or another spelling). */
int ofm_run_dynamic_files(const char *path, const ofm_calib *cal,
                          const ofm_settings *over, const char *out_c3d,
                          const char *out_csv, char *warning,
                          size_t warning_size, ofm_error *err)
{
    if (warning && warning_size)
        warning[0] = '\0';
    if (!path)
        return ofm_error_set(err, OFM_EUSAGE, "no walking trial");
    if (ofm_same_path(path, out_c3d) || ofm_same_path(path, out_csv))
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s: refusing to write over the input",
                             ofm_same_path(path, out_c3d) ? out_c3d : out_csv);
    char fixed[512] = "";
    /* without a calibration only Plug-in Gait alone (from the trial's own
     * values, as `ofm dynamic TRIAL --pig only`) */
    int rc = cal || !over || over->pig_mode != OFM_PIG_ONLY
                 ? ofm_calib_check_overrides(cal, over, fixed, sizeof fixed, err)
                 : OFM_OK;
    if (rc != OFM_OK)
        return rc;
    ofm_c3d *c = NULL;
    rc = ofm_trial_c3d_read(path, over, &c, NULL, 0, err);
    if (rc != OFM_OK)
        return rc;
    ofm_process_info info;
    rc = ofm_process_c3d(c, path, cal, over, over, out_c3d, out_csv, 0, 0, &info, NULL,
                         err);
    if (warning && warning_size)
        snprintf(warning, warning_size, "%s", info.warning);
    ofm_c3d_free(c);
    if (rc == OFM_OK && warning)
        lead_warning(warning, warning_size, fixed);
    return rc;
}

/* ---- settings --------------------------------------------------------- */

ofm_settings *ofm_capi_settings_new(void)
{
    ofm_settings *s = malloc(sizeof *s);
    if (s)
        ofm_settings_init(s);
    return s;
}

void ofm_capi_settings_free(ofm_settings *s)
{
    free(s);
}

void ofm_capi_settings_set_version(ofm_settings *s, int version)
{
    if (s)
        s->version = version == 11 ? OFM_V1_1 : OFM_V1_0;
}

/* ---- C3D accessors ---------------------------------------------------- */

size_t ofm_capi_c3d_nframes(const ofm_c3d *c) { return c ? c->nframes : 0; }
size_t ofm_capi_c3d_npoints(const ofm_c3d *c) { return c ? c->npoints : 0; }
long ofm_capi_c3d_first_frame(const ofm_c3d *c) { return c ? c->first_frame : 0; }
double ofm_capi_c3d_point_rate(const ofm_c3d *c) { return c ? c->point_rate : 0.0; }

const char *ofm_capi_c3d_point_label(const ofm_c3d *c, size_t i)
{
    return c && i < c->npoints && c->point_labels ? c->point_labels[i] : NULL;
}

const char *ofm_capi_c3d_point_desc(const ofm_c3d *c, size_t i)
{
    return c && i < c->npoints && c->point_descs ? c->point_descs[i] : NULL;
}

void ofm_capi_c3d_points(const ofm_c3d *c, double *out)
{
    if (!c || !out)
        return;
    for (size_t f = 0; f < c->nframes; f++)
        for (size_t p = 0; p < c->npoints; p++) {
            const float *s = ofm_c3d_sample(c, f, p);
            double *o = out + (f * c->npoints + p) * 3;
            int ok = ofm_c3d_sample_valid(s);
            for (int k = 0; k < 3; k++)
                o[k] = ok ? (double)s[k] : NAN;
        }
}

void ofm_capi_c3d_residuals(const ofm_c3d *c, double *out)
{
    if (!c || !out)
        return;
    for (size_t f = 0; f < c->nframes; f++)
        for (size_t p = 0; p < c->npoints; p++)
            out[f * c->npoints + p] = ofm_c3d_sample(c, f, p)[3];
}

size_t ofm_capi_c3d_nanalog(const ofm_c3d *c) { return c ? c->nanalog : 0; }
size_t ofm_capi_c3d_analog_per_frame(const ofm_c3d *c)
{
    return c ? c->analog_per_frame : 0;
}
double ofm_capi_c3d_analog_rate(const ofm_c3d *c) { return c ? c->analog_rate : 0.0; }

const char *ofm_capi_c3d_analog_label(const ofm_c3d *c, size_t i)
{
    return c && i < c->nanalog && c->analog_labels ? c->analog_labels[i] : NULL;
}

const double *ofm_capi_c3d_analog(const ofm_c3d *c)
{
    return c && c->nanalog && c->analog_per_frame ? c->analog : NULL;
}

size_t ofm_capi_c3d_ngroups(const ofm_c3d *c) { return c ? c->ngroups : 0; }

const char *ofm_capi_c3d_group_name(const ofm_c3d *c, size_t g)
{
    return c && g < c->ngroups ? c->groups[g].name : NULL;
}

size_t ofm_capi_c3d_nparams(const ofm_c3d *c, size_t g)
{
    return c && g < c->ngroups ? c->groups[g].nparams : 0;
}

static const ofm_c3d_param *param_at(const ofm_c3d *c, size_t g, size_t i)
{
    if (!c || g >= c->ngroups || i >= c->groups[g].nparams)
        return NULL;
    return &c->groups[g].params[i];
}

const char *ofm_capi_c3d_param_name(const ofm_c3d *c, size_t g, size_t i)
{
    const ofm_c3d_param *p = param_at(c, g, i);
    return p ? p->name : NULL;
}

int ofm_capi_c3d_param_type(const ofm_c3d *c, size_t g, size_t i)
{
    const ofm_c3d_param *p = param_at(c, g, i);
    return p ? (int)p->type : 0;
}

int ofm_capi_c3d_param_ndim(const ofm_c3d *c, size_t g, size_t i)
{
    const ofm_c3d_param *p = param_at(c, g, i);
    return p ? p->ndim : -1;
}

int ofm_capi_c3d_param_dim(const ofm_c3d *c, size_t g, size_t i, int k)
{
    const ofm_c3d_param *p = param_at(c, g, i);
    return p && k >= 0 && k < p->ndim && k < 7 ? p->dims[k] : -1;
}

const void *ofm_capi_c3d_param_data(const ofm_c3d *c, size_t g, size_t i)
{
    const ofm_c3d_param *p = param_at(c, g, i);
    return p ? p->data : NULL;
}

/* ---- calibration and outputs ------------------------------------------ */

int ofm_capi_calib_version(const ofm_calib *cal)
{
    return cal ? (int)cal->version : 0;
}

int ofm_capi_calib_side_present(const ofm_calib *cal, int side)
{
    return cal && (side == 0 || side == 1) ? cal->side_present[side] : 0;
}

double ofm_capi_calib_foot_length(const ofm_calib *cal, int side)
{
    return cal && (side == 0 || side == 1) ? cal->foot_length[side] : NAN;
}

size_t ofm_capi_calib_npoints(const ofm_calib *cal)
{
    return cal ? cal->npoints : 0;
}

int ofm_capi_calib_point(const ofm_calib *cal, size_t i, const char **name,
                         int *side, const char **segment, double *xyz)
{
    if (!cal || i >= cal->npoints)
        return -1;
    const ofm_local_point *p = &cal->points[i];
    *name = p->name;
    *side = p->side;
    *segment = p->segment;
    for (int k = 0; k < 3; k++)
        xyz[k] = p->xyz[k];
    return 0;
}

size_t ofm_capi_calib_nvalues(const ofm_calib *cal)
{
    return cal ? cal->nvalues : 0;
}

int ofm_capi_calib_value(const ofm_calib *cal, size_t i, const char **name,
                         double *value)
{
    if (!cal || i >= cal->nvalues)
        return -1;
    *name = cal->values[i].name;
    *value = cal->values[i].value;
    return 0;
}

const char *ofm_capi_calib_warning(const ofm_calib *cal)
{
    return cal ? cal->warning : NULL;
}

size_t ofm_capi_outputs_nframes(const ofm_outputs *o) { return o ? o->nframes : 0; }
long ofm_capi_outputs_first_frame(const ofm_outputs *o) { return o ? o->first_frame : 0; }
double ofm_capi_outputs_rate(const ofm_outputs *o) { return o ? o->rate : 0.0; }
int ofm_capi_outputs_version(const ofm_outputs *o) { return o ? (int)o->version : 0; }
size_t ofm_capi_outputs_nchannels(const ofm_outputs *o) { return o ? o->nchannels : 0; }

const char *ofm_capi_outputs_name(const ofm_outputs *o, size_t i)
{
    return o && i < o->nchannels ? o->channels[i].name : NULL;
}

int ofm_capi_outputs_kind(const ofm_outputs *o, size_t i)
{
    return o && i < o->nchannels ? (int)o->channels[i].kind : 0;
}

const double *ofm_capi_outputs_data(const ofm_outputs *o, size_t i)
{
    return o && i < o->nchannels ? o->channels[i].xyz : NULL;
}

const char *ofm_capi_outputs_warning(const ofm_outputs *o)
{
    return o ? o->warning : NULL;
}
