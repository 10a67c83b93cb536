/*
 * process_pig.c — which models a trial gets, the static calibration of a
 * session (the OFM's and Plug-in Gait's), and both models on a whole trial
 * (see ofm/process.h).
 */
#include "process/process_priv.h"

#include "ofm/capi.h"
#include "model/quality_priv.h"
#include "platform/platform.h"
#include "platform/worker.h"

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
    /* a value the caller gave that no subject has is refused in every
     * mode (the trial's own values decide below whether auto runs) */
    double x;
    const char *what = NULL;
    const char *bad = vals ? ofm_settings_impossible_value(vals, &x, &what) : NULL;
    if (bad)
        return ofm_error_set(err, OFM_EMODEL, "%s: %s is %g, not %s: set it with --set "
                             "%s=VALUE, or in the --settings or --subject file",
                             source ? source : "trial", bad, x, what, bad);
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

/* Per frame of q, 1 where every channel entry (INVALID) of q is invalid:
 * the entries' ranges summed in a difference array. nch: their number. */
static void all_invalid(const ofm_quality *q, int *cnt, size_t n, long first)
{
    size_t nch = 0;
    memset(cnt, 0, (n + 1) * sizeof *cnt);
    for (size_t i = 0; i < q->nentries; i++) {
        const ofm_quality_entry *e = &q->entries[i];
        if (e->kind != OFM_QUALITY_INVALID)
            continue;
        nch++;
        for (size_t r = 0; r < e->nranges; r++) {
            long a = e->ranges[r].first - first, b = e->ranges[r].last - first + 1;
            if (a < 0 || b > (long)n || a >= b)
                continue;
            cnt[a]++;
            cnt[b]--;
        }
    }
    int run = 0;
    for (size_t f = 0; f < n; f++) {
        run += cnt[f];
        cnt[f] = (size_t)run == nch;
    }
}

ofm_quality *process_quality_join(ofm_quality *oq, ofm_quality *pq, ofm_error *err)
{
    if (!oq)
        return pq;
    if (!pq)
        return oq;
    size_t n = oq->nframes;
    int *a = malloc((n + 1) * sizeof *a), *b = malloc((n + 1) * sizeof *b);
    ofm_quality_entry *e = malloc((oq->nentries + pq->nentries + 1) * sizeof *e);
    if (!a || !b || !e) {
        free(a);
        free(b);
        free(e);
        ofm_quality_free(oq);
        ofm_quality_free(pq);
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
        return NULL;
    }
    /* a frame is valid when a channel of either model is */
    all_invalid(oq, a, n, oq->first_frame);
    all_invalid(pq, b, n, oq->first_frame);
    size_t valid = 0;
    for (size_t f = 0; f < n; f++)
        valid += !(a[f] && b[f]);
    free(a);
    free(b);
    /* the OFM's channels, PiG's, then the OFM's markers */
    size_t k = 0;
    for (size_t i = 0; i < oq->nentries; i++)
        if (oq->entries[i].kind == OFM_QUALITY_INVALID)
            e[k++] = oq->entries[i];
    for (size_t i = 0; i < pq->nentries; i++)
        e[k++] = pq->entries[i];
    for (size_t i = 0; i < oq->nentries; i++)
        if (oq->entries[i].kind != OFM_QUALITY_INVALID)
            e[k++] = oq->entries[i];
    free(oq->entries);
    oq->entries = e;
    oq->nentries = k;
    oq->valid_frames = valid;
    pq->nentries = 0; /* its ranges are oq's now */
    ofm_quality_free(pq);
    return oq;
}

ofm_quality *process_quality_count(const ofm_outputs *o, ofm_error *err)
{
    ofm_quality *q = ofm_quality_new(o->nframes, o->first_frame);
    if (!q) {
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
        return NULL;
    }
    if (ofm_quality_count_block(q, o, err) != OFM_OK) {
        ofm_quality_free(q);
        return NULL;
    }
    return q;
}

/* ---- PROCESSING ------------------------------------------------------------ */

int ofm_session_to_c3d(const ofm_calib *cal, const ofm_pig_values *pv, ofm_c3d *c,
                       ofm_error *err)
{
    int rc = OFM_OK;
    int ofm = cal && (cal->side_present[0] || cal->side_present[1]);
    if (ofm && (rc = ofm_calib_to_c3d(cal, c, err)))
        return rc;
    if (!pv)
        return OFM_OK;
    const char *names[OFM_PIG_NPROCESSING];
    float values[OFM_PIG_NPROCESSING], before[OFM_PIG_NPROCESSING];
    int had[OFM_PIG_NPROCESSING];
    size_t n = ofm_pig_processing(pv, ofm_c3d_angles_in_degrees(c), names, values);
    /* the OFM's values of the same names, before PiG's replace them */
    for (size_t i = 0; i < n; i++) {
        const ofm_c3d_param *p = ofm_c3d_find_param(c, "PROCESSING", names[i]);
        had[i] = ofm && p && p->type == OFM_C3D_FLOAT && p->count == 1;
        if (had[i])
            memcpy(&before[i], p->data, sizeof before[i]);
    }
    if ((rc = ofm_pig_values_to_c3d(pv, c, err)))
        return rc;
    /* a value of the OFM's that PiG's replaced: kept as OFM<name>, which
     * ofm_calib_from_c3d() reads back */
    char keep[OFM_PIG_NPROCESSING][48];
    const char *kn[OFM_PIG_NPROCESSING];
    float kv[OFM_PIG_NPROCESSING];
    size_t nk = 0;
    for (size_t i = 0; i < n; i++) {
        if (!had[i] || memcmp(&before[i], &values[i], sizeof values[i]) == 0)
            continue;
        snprintf(keep[nk], sizeof keep[nk], "OFM%s", names[i]);
        kn[nk] = keep[nk];
        kv[nk++] = before[i];
    }
    return nk ? ofm_c3d_set_float_list(c, "PROCESSING", nk, kn, kv, err) : OFM_OK;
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

/* ---- the helper thread ----------------------------------------------------- */

/* The helper's first work, while the calling thread reads the trials:
 * the heap's first huge pages faulted in, where the calling thread would
 * otherwise clear each when it first allocates there (a Default pair with
 * PiG uses 2.7 MiB of heap: the second page's clear was 0.09-0.26 ms of
 * ofm process's wall time; docs/performance.md). Nothing where the heap
 * has no advised span. */
#define PROCESS_PREFAULT_BYTES ((size_t)4 << 20)
static void prefault(void *arg)
{
    (void)arg;
    plat_heap_prefault(PROCESS_PREFAULT_BYTES);
    /* and the C library's allocator state of this thread made now: glibc
     * makes a thread's heap arena at its first malloc or free (the CSV's
     * fclose on this thread), 0.2-0.3 ms of system calls and faults then */
    free(malloc(1));
}

/* A helper thread (first: its work before any job, or NULL), or NULL
 * where the process may use one processor only: a helper would only take
 * turns with the caller. */
static plat_worker *helper_start(void (*first)(void *))
{
    return plat_ncpu() < 2 ? NULL : plat_worker_start_first(PROCESS_WORKER_SPIN_S, first, NULL);
}

ofm_worker *ofm_worker_start(void)
{
    ofm_worker *w = malloc(sizeof *w);
    if (w && !(w->w = helper_start(prefault))) {
        free(w);
        w = NULL;
    }
    return w;
}

void ofm_worker_stop(ofm_worker *w)
{
    if (w) {
        plat_worker_stop(w->w);
        free(w);
    }
}

void ofm_worker_release(ofm_worker *w)
{
    if (w) {
        plat_worker_release(w->w);
        free(w);
    }
}

plat_worker *process_worker(const ofm_session_opts *opts, int want, plat_worker **own)
{
    *own = NULL;
    if (!want || !opts || !(opts->flags & OFM_SESSION_THREADS)) {
        if (opts && opts->worker)
            plat_worker_rest(opts->worker->w); /* no job of PiG's here */
        return NULL;
    }
    if (opts->worker)
        return opts->worker->w;
    return *own = helper_start(NULL);
}

/* ---- the static trial ------------------------------------------------------ */

/* Plug-in Gait's static calibration, run in a second thread beside the
 * OFM's: from its own copy of c's samples (work, made on the calling
 * thread, so that the OFM may free c's as soon as it has read them: the
 * static file's samples are the largest block of a short command's heap),
 * or, when that copy could not be made, straight from c's (only read, by
 * both: the OFM then frees them only once this thread is joined). */
typedef struct pig_cal_job {
    ofm_pig_cal_work *work; /* made on the calling thread, or NULL */
    const ofm_c3d *c;
    const char *name;
    const ofm_pig_values *v;
    ofm_pig_calib *pc;
    ofm_error err;
    int rc;
} pig_cal_job;

static void pig_cal_run(void *arg)
{
    pig_cal_job *j = arg;
    ofm_error_clear(&j->err);
    j->rc = j->work ? ofm_pig_cal_run(j->work, j->v, j->pc, &j->err)
                    : ofm_pig_calibrate_c3d(j->c, j->name, j->v, j->pc, &j->err);
}

int ofm_calibrate_session_c3d(ofm_c3d *c, unsigned flags, const char *name,
                              const ofm_settings *over, ofm_calib **out,
                              ofm_process_info *info, ofm_error *err)
{
    ofm_session_opts o = {flags, NULL};
    return ofm_calibrate_session_c3d_opts(c, &o, name, over, out, info, err);
}

int ofm_calibrate_session_c3d_opts(ofm_c3d *c, const ofm_session_opts *opts,
                                   const char *name, const ofm_settings *over,
                                   ofm_calib **out, ofm_process_info *info,
                                   ofm_error *err)
{
    *out = NULL;
    info_init(info);
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "no static trial");
    unsigned flags = opts ? opts->flags : 0;
    int mode = process_pig_mode(over), run = 0, rc, posted = 0;
    ofm_pig_values v;
    ofm_pig_calib pc;
    pig_cal_job job;
    plat_worker *wk = NULL, *own = NULL;
    memset(&job, 0, sizeof job);
    /* Plug-in Gait first: the OFM may free the samples once read */
    if ((rc = pig_plan(c, name, NULL, over, mode, 1, &run, &v, info, err)))
        goto named;
    job.c = c;
    job.name = name;
    job.v = &v;
    job.pc = &pc;
    if ((wk = process_worker(opts, run && mode != OFM_PIG_ONLY, &own))) {
        /* its buffers from this thread's heap (a second thread's first
         * malloc takes a fresh arena, every page a fault); a failure here
         * leaves ofm_pig_calibrate_c3d to make and report its own */
        ofm_error ignored;
        if (ofm_pig_cal_prepare(c, name, &job.work, &ignored) != OFM_OK)
            job.work = NULL;
        posted = plat_worker_submit(wk, pig_cal_run, &job) == 0;
    }
    if (run && !posted)
        pig_cal_run(&job); /* here, before the OFM */
    if (mode == OFM_PIG_ONLY) {
        if (!(*out = ofm_calib_new()))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        ofm_settings_from_c3d(c, &(*out)->settings);
        if (over)
            ofm_settings_merge(&(*out)->settings, over);
        (*out)->settings.pig_mode = -1; /* not fixed by the calibration */
        (*out)->side_present[0] = (*out)->side_present[1] = 0;
    } else {
        /* the samples are freed by the OFM once read, unless PiG's thread
         * still reads them (it has no copy of its own): then here, after it */
        ofm_c3d *owned = (flags & OFM_SESSION_CONSUME) ? c : NULL;
        int shared = posted && !job.work;
        rc = process_ofm_static(c, shared ? NULL : owned, name, over, out, err);
        if (posted) {
            plat_worker_wait(wk); /* run here if the helper has not taken it */
            if (owned && shared) {
                free(owned->points);
                owned->points = NULL;
            }
        }
        ofm_pig_cal_free(job.work); /* done with, thread or not */
        job.work = NULL;
        plat_worker_stop(own);
        own = NULL;
        if (rc)
            return rc; /* named already */
        if (info) {
            info->ofm = 1;
            snprintf(info->warning, sizeof info->warning, "%s", (*out)->warning);
        }
    }
    if (run && job.rc != OFM_OK && (rc = cannot(mode, info, &run, err, job.err.msg))) {
        ofm_calib_free(*out);
        *out = NULL;
        goto named;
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
    int mode = process_pig_mode(pig_over ? pig_over : over), run = 0, rc;
    /* Plug-in Gait alone runs from the trial's own values: no calibration */
    if (!c || (!cal && mode != OFM_PIG_ONLY))
        return ofm_error_set(err, OFM_EUSAGE, "no trial or calibration");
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
    ofm_kinetics_info ki; /* PiG's kinetics after its kinematics */
    memset(&ki, 0, sizeof ki);
    if (run && !static_trial && p &&
        (rc = process_kinetics_trial(c, name, pig_over ? pig_over : over, &v, p, &ki, err))) {
        ofm_outputs_free(o);
        ofm_outputs_free(p);
        goto named;
    }
    if (info) {
        info->kinetics = ki.ran;
        snprintf(info->kinetics_note, sizeof info->kinetics_note, "%s", ki.note);
    }
    if (!o) {
        o = p;
        p = NULL;
        if (!o) {
            rc = ofm_error_set(err, OFM_EMODEL, "neither the OFM nor Plug-in Gait ran");
            goto named;
        }
    }
    if (run) { /* the quality of every channel: the OFM's, then PiG's */
        ofm_quality *q = o->quality, *pq = process_quality_count(p ? p : o, err);
        o->quality = NULL;
        if (!pq || (rc = process_merge_outputs(o, p, err)) ||
            !(o->quality = process_quality_join(q, pq, err))) {
            if (!pq)
                ofm_quality_free(q);
            ofm_outputs_free(o);
            return rc ? rc : OFM_ENOMEM;
        }
        process_kinetics_quality(o->quality, &ki);
    }
    *out = o;
    return OFM_OK;
named:
    if (name && err && !strstr(err->msg, name))
        ofm_error_prefix(err, "%s: ", name);
    return rc;
}
