/*
 * process_pig.c — which models a trial gets, the static calibration of a
 * session (the OFM's and Plug-in Gait's), and both models on a whole trial
 * (see ofm/process.h).
 */
#include "process/process_priv.h"

#include "ofm/capi.h"
#include "model/quality_priv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int process_pig_mode(const ofm_settings *over)
{
    int m = over ? over->pig_mode : -1;
    return m >= OFM_PIG_OFF && m <= OFM_PIG_AUTO ? m : OFM_PIG_AUTO;
}

int process_ofm_runs(int mode, const ofm_calib *cal)
{
    return mode != OFM_PIG_ONLY && cal && (cal->side_present[0] || cal->side_present[1]);
}

static void info_init(ofm_process_info *info)
{
    if (info)
        memset(info, 0, sizeof *info);
}

void process_pig_note(ofm_process_info *info, const ofm_pig_values *v,
                      const char *progression)
{
    if (!info)
        return;
    char d[400];
    ofm_pig_describe(v, d, sizeof d);
    snprintf(info->pig_note, sizeof info->pig_note, "Plug-in Gait: %s%s%s", d,
             progression && *progression ? "; progression " : "",
             progression ? progression : "");
}

/* PiG cannot run: an error for on / only, else a note. */
static int cannot(int mode, ofm_process_info *info, int *run, ofm_error *err,
                  const char *why)
{
    *run = 0;
    if (mode == OFM_PIG_ON || mode == OFM_PIG_ONLY)
        return ofm_error_set(err, OFM_EMODEL, "%s (--pig %s)", why,
                             ofm_pig_mode_name(mode));
    if (info)
        snprintf(info->pig_note, sizeof info->pig_note, "Plug-in Gait not run: %.560s", why);
    return OFM_OK;
}

static int pig_plan(const ofm_c3d *c, const char *source, const ofm_calib *cal,
                    const ofm_settings *vals, int mode, int static_trial, int *run,
                    ofm_pig_values *v, ofm_process_info *info, ofm_error *err)
{
    *run = 0;
    if (mode == OFM_PIG_OFF)
        return OFM_OK;
    int pelvis = 0;
    unsigned legs = ofm_pig_c3d_legs(c, static_trial, &pelvis);
    if (!pelvis)
        return cannot(mode, info, run, err,
                      "Plug-in Gait: the trial lacks the pelvis markers (LASI, "
                      "RASI and SACR or LPSI and RPSI)");
    ofm_pig_calib pc;
    if (!static_trial && ofm_pig_calib_get(cal, &pc) == 0) {
        *v = pc.v;
        ofm_pig_values_override(v, vals);
    } else {
        ofm_error e;
        ofm_error_clear(&e);
        if (ofm_pig_values_resolve(c, source, vals, legs, v, &e) != OFM_OK)
            return cannot(mode, info, run, err, e.msg);
    }
    *run = 1;
    return OFM_OK;
}

int process_pig_plan(const ofm_c3d *c, const char *source, const ofm_calib *cal,
                     const ofm_settings *over, int static_trial, int *run,
                     ofm_pig_values *v, ofm_process_info *info, ofm_error *err)
{
    return pig_plan(c, source, cal, over, process_pig_mode(over), static_trial, run, v,
                    info, err);
}

int process_merge_outputs(ofm_outputs *dst, ofm_outputs *src, ofm_error *err)
{
    if (!src)
        return OFM_OK;
    if (src->nchannels) {
        ofm_channel *ch = realloc(dst->channels,
                                  (dst->nchannels + src->nchannels) * sizeof *ch);
        if (!ch) {
            ofm_outputs_free(src);
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        }
        dst->channels = ch;
        memcpy(ch + dst->nchannels, src->channels, src->nchannels * sizeof *ch);
        dst->nchannels += src->nchannels;
        free(src->channels); /* the arrays are dst's now */
        src->channels = NULL;
        src->nchannels = 0;
    }
    ofm_outputs_free(src);
    return OFM_OK;
}

int process_quality_markers(ofm_quality *all, ofm_quality *q, ofm_error *err)
{
    if (!q)
        return OFM_OK;
    all->outlier_mm = q->outlier_mm;
    all->outlier_tibia_mm = q->outlier_tibia_mm;
    /* the OFM's channel entries: all counted them again */
    size_t k = 0;
    for (size_t i = 0; i < q->nentries; i++)
        if (q->entries[i].kind == OFM_QUALITY_INVALID)
            free(q->entries[i].ranges);
        else
            q->entries[k++] = q->entries[i];
    q->nentries = k;
    return ofm_quality_append(all, q, err); /* frees q */
}

ofm_quality *process_quality_combine(const ofm_outputs *o, ofm_quality *q)
{
    ofm_error err;
    ofm_quality *all = ofm_quality_new(o->nframes, o->first_frame);
    if (!all || ofm_quality_count_block(all, o, &err) != OFM_OK) {
        ofm_quality_free(all);
        ofm_quality_free(q);
        return NULL;
    }
    if (process_quality_markers(all, q, &err) != OFM_OK) {
        ofm_quality_free(all);
        return NULL;
    }
    return all;
}

/* ---- PROCESSING ------------------------------------------------------------ */

typedef struct pnum {
    char name[64];
    float v;
} pnum;

/* The one-float parameters of c's PROCESSING (*out malloc'd; 0 or -1). */
static int processing_floats(const ofm_c3d *c, pnum **out, size_t *n)
{
    const ofm_c3d_group *g = ofm_c3d_find_group(c, "PROCESSING");
    *out = NULL;
    *n = 0;
    if (!g || !g->nparams)
        return 0;
    pnum *a = malloc(g->nparams * sizeof *a);
    if (!a)
        return -1;
    for (size_t i = 0; i < g->nparams; i++) {
        const ofm_c3d_param *p = &g->params[i];
        if (!p->name || p->type != OFM_C3D_FLOAT || p->count != 1 ||
            strlen(p->name) + 4 > sizeof a->name)
            continue;
        snprintf(a[*n].name, sizeof a->name, "%s", p->name);
        a[*n].v = ((const float *)p->data)[0];
        (*n)++;
    }
    *out = a;
    return 0;
}

int ofm_session_to_c3d(const ofm_calib *cal, const ofm_pig_values *pv, ofm_c3d *c,
                       ofm_error *err)
{
    int rc = OFM_OK;
    int ofm = cal && (cal->side_present[0] || cal->side_present[1]);
    if (ofm && (rc = ofm_calib_to_c3d(cal, c, err)))
        return rc;
    if (!pv)
        return OFM_OK;
    pnum *before = NULL;
    size_t nb = 0;
    if (ofm && processing_floats(c, &before, &nb) != 0)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    rc = ofm_pig_values_to_c3d(pv, c, err);
    /* a value of the OFM's that PiG's (same name) replaced: kept as
     * OFM<name>, which ofm_calib_from_c3d() reads back */
    for (size_t i = 0; rc == OFM_OK && i < nb; i++) {
        const ofm_c3d_param *p = ofm_c3d_find_param(c, "PROCESSING", before[i].name);
        float now;
        if (!p || p->type != OFM_C3D_FLOAT || p->count != 1)
            continue;
        memcpy(&now, p->data, sizeof now);
        if (memcmp(&now, &before[i].v, sizeof now) == 0)
            continue;
        char name[80];
        static const int one[1] = {1};
        snprintf(name, sizeof name, "OFM%s", before[i].name);
        rc = ofm_c3d_set_param(c, "PROCESSING", name, NULL, OFM_C3D_FLOAT, 1, one,
                               &before[i].v, err);
    }
    free(before);
    return rc;
}

int ofm_session_calib_from_c3d(const ofm_c3d *c, const char *source,
                               ofm_calib **out, ofm_error *err)
{
    int rc = ofm_calib_from_c3d(c, source, out, err);
    double x;
    if (rc || (ofm_c3d_param_number(c, "PROCESSING", "LLegLength", 0, &x) != 0 &&
               ofm_c3d_param_number(c, "PROCESSING", "RLegLength", 0, &x) != 0))
        return rc;
    ofm_pig_calib pc;
    memset(&pc, 0, sizeof pc);
    if (ofm_pig_values_resolve(c, source, NULL, 0, &pc.v, NULL) != OFM_OK)
        return OFM_OK; /* no usable PiG values: the OFM's calibration alone */
    for (int s = 0; s < 2; s++) {
        char n[32];
        snprintf(n, sizeof n, "%cStaticPlantFlex", s ? 'R' : 'L');
        pc.side_present[s] = ofm_c3d_param_number(c, "PROCESSING", n, 0, &x) == 0;
    }
    if ((rc = ofm_pig_calib_put(&pc, *out, err))) {
        ofm_calib_free(*out);
        *out = NULL;
    }
    return rc;
}

/* ---- the static trial ------------------------------------------------------ */

int ofm_calibrate_session_c3d(ofm_c3d *c, int consume, const char *name,
                              const ofm_settings *over, ofm_calib **out,
                              ofm_process_info *info, ofm_error *err)
{
    *out = NULL;
    info_init(info);
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "no static trial");
    int mode = process_pig_mode(over), run = 0, rc;
    ofm_pig_values v;
    ofm_pig_calib pc;
    /* Plug-in Gait first: the OFM may free the samples once read */
    if ((rc = pig_plan(c, name, NULL, over, mode, 1, &run, &v, info, err)))
        goto named;
    if (run) {
        ofm_error e;
        ofm_error_clear(&e);
        if (ofm_pig_calibrate_c3d(c, name, &v, &pc, &e) != OFM_OK) {
            if ((rc = cannot(mode, info, &run, err, e.msg)))
                goto named;
        }
    }
    if (mode == OFM_PIG_ONLY) {
        if (!(*out = ofm_calib_new()))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        ofm_settings_from_c3d(c, &(*out)->settings);
        if (over)
            ofm_settings_merge(&(*out)->settings, over);
        (*out)->side_present[0] = (*out)->side_present[1] = 0;
    } else {
        rc = process_ofm_static(c, consume ? c : NULL, name, over, out, err);
        if (rc)
            return rc; /* named already */
        if (info) {
            info->ofm = 1;
            snprintf(info->warning, sizeof info->warning, "%s", (*out)->warning);
        }
    }
    if (run) {
        if ((rc = ofm_pig_calib_put(&pc, *out, err))) {
            ofm_calib_free(*out);
            *out = NULL;
            return rc;
        }
        if (info) {
            info->pig = 1;
            info->pig_values = pc.v;
            process_pig_note(info, &pc.v, NULL);
        }
    }
    return OFM_OK;
named:
    if (name && err && !strstr(err->msg, name))
        ofm_error_prefix(err, "%s: ", name);
    return rc;
}

/* ---- a whole trial ------------------------------------------------------------ */

int ofm_process_trial_c3d(const ofm_c3d *c, const char *name, const ofm_calib *cal,
                          const ofm_settings *over, const ofm_settings *pig_over,
                          int static_trial, ofm_outputs **out, ofm_process_info *info,
                          ofm_error *err)
{
    *out = NULL;
    info_init(info);
    if (!c || !cal)
        return ofm_error_set(err, OFM_EUSAGE, "no trial or calibration");
    int mode = process_pig_mode(pig_over ? pig_over : over), run = 0, rc;
    ofm_pig_values v;
    ofm_outputs *o = NULL, *p = NULL;
    if ((rc = pig_plan(c, name, cal, pig_over, mode, static_trial, &run, &v, info, err)))
        goto named;
    if (static_trial && run) { /* the static trial's values are the calibration's */
        ofm_pig_calib pc;
        if (ofm_pig_calib_get(cal, &pc) == 0) {
            v = pc.v;
            ofm_pig_values_override(&v, pig_over);
        } else if ((rc = cannot(mode, info, &run, err,
                                "Plug-in Gait: the calibration has no PiG values"))) {
            goto named;
        }
    }
    if (process_ofm_runs(mode, cal)) {
        if ((rc = process_ofm_dynamic(c, name, cal, over, &o, err)))
            return rc; /* named already */
        if (info) {
            info->ofm = 1;
            snprintf(info->warning, sizeof info->warning, "%s", o->warning);
        }
    }
    if (run) {
        ofm_trial *t = NULL;
        if ((rc = ofm_trial_from_c3d(c, name, &t, err)) == OFM_OK)
            rc = ofm_pig_process(t, &v, static_trial, &p, err);
        ofm_trial_free(t);
        if (rc && mode == OFM_PIG_AUTO && o) { /* the OFM's outputs stand */
            cannot(mode, info, &run, NULL, err->msg);
            rc = OFM_OK;
        } else if (rc) {
            ofm_outputs_free(o);
            goto named;
        }
        if (run && info) {
            info->pig = 1;
            info->pig_values = v;
            process_pig_note(info, &v, NULL);
        }
    }
    if (!o) {
        o = p;
        p = NULL;
        if (!o) {
            rc = ofm_error_set(err, OFM_EMODEL, "neither the OFM nor Plug-in Gait ran");
            goto named;
        }
    }
    if (run) { /* the quality of every channel */
        ofm_quality *q = o->quality;
        o->quality = NULL;
        if ((rc = process_merge_outputs(o, p, err)) ||
            !(o->quality = process_quality_combine(o, q))) {
            ofm_outputs_free(o);
            return rc ? rc : ofm_error_set(err, OFM_ENOMEM, "out of memory");
        }
    }
    *out = o;
    return OFM_OK;
named:
    if (name && err && !strstr(err->msg, name))
        ofm_error_prefix(err, "%s: ", name);
    return rc;
}
