/*
 * detect.c — foot strike and foot off of a walking trial
 * (ofm_events_detect, include/ofm/gait.h; docs/gait.md): the markers'
 * events (detect_kin.c), the force plates' (src/forceplate/), and auto's
 * merging of the two.
 *
 * Owns: the working lists of one detection (freed before it returns).
 *
 * Times are seconds from the capture start: sample index i of the trial is
 * at (first_frame - 1 + i) / rate.
 */
#include "ofm/gait.h"
#include "ofm/forceplate.h"
#include "gait/detect_priv.h"
#include "util/detmath.h"
#include "util/select.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MATCH_S 0.15          /* plate and kinematic events of one contact */

/* The longest marker gap bridged for detection (det_prepare_markers): a
 * contact's landing takes about 0.1 s; across longer gaps the curve
 * would guess it (measured, docs/gait.md: bridging 0.2-0.3 s gaps finds
 * more events but places them worse and adds extra ones). */
#define DET_BRIDGE_S 0.1

/* Marker noise (SD, mm, det_prepare_markers) above which the markers are
 * smoothed for detection, and the low-pass's cut-off. The 33 shared
 * trials measure 0.003-0.055 mm (filtered or clean data); white noise of
 * 1 mm added to them gave 1.9 % extra events and lost 0.8 % of the lab's,
 * which a 15 Hz zero-phase low-pass takes back (docs/gait.md); at 0.5 mm
 * the filter's own smearing of the landing costs more than the noise. */
#define DET_NOISE_MM 0.6
#define DET_SMOOTH_HZ 15.0

/* A marker sample whose distance from its neighbours' mean would need an
 * acceleration above this (mm/s^2: 50 g; 25 mm at 100 Hz) is a ghost or
 * a swap, dropped (and bridged) for detection. The feet and pelvis of the
 * 33 shared trials reach 5 mm at 100 Hz (100 m/s^2) but for three
 * artefacts, of 17, 19 and 221 mm (docs/gait.md). */
#define DET_SPIKE_ACC 500000.0

/* ---- force plates ------------------------------------------------------ */

/* The stances of the plates as events into out: a foot strike where the
 * foot lands alone and wholly on the plates (ofm_fp_stance.strike_clean),
 * a foot off where it stood so through the contact (clean); *nplates gets
 * the plates of FORCE_PLATFORM. At the load's threshold crossings,
 * interpolated between analog samples (labs store events at point frames,
 * some at the frame the crossing falls in, others at the next: the
 * crossing lies between them). */
static int force_events(const ofm_c3d *c, const det_markers *m, det_cands *out,
                        size_t *nplates, ofm_error *err)
{
    *nplates = 0;
    ofm_plates ps;
    ofm_fp_contact *ct = NULL;
    ofm_fp_stance *st = NULL;
    size_t nct = 0, nst = 0;
    int rc = ofm_plates_read(c, &ps, err);
    if (rc)
        return rc;
    ps.point_mm = 1.0; /* the samples detection reads are in mm (det_to_mm) */
    *nplates = ps.n;
    ofm_fp_foot feet[2];
    for (int s = 0; s < 2; s++) {
        const det_foot *f = &m->foot[s];
        memset(&feet[s], 0, sizeof feet[s]);
        feet[s].heel = f->nheel ? f->heel[0] : -1;
        feet[s].toe = f->ntoe ? f->toe[0] : -1;
        if (f->ankle >= 0 && f->ankle != feet[s].heel)
            feet[s].other[feet[s].nother++] = f->ankle;
        for (size_t i = 0; i < f->nother && feet[s].nother < OFM_FP_FOOT_MARKERS; i++)
            if (f->other[i] != feet[s].toe)
                feet[s].other[feet[s].nother++] = f->other[i];
    }
    if ((rc = ofm_fp_contacts(c, &ps, NULL, &ct, &nct, err)) ||
        (rc = ofm_fp_stances(c, &ps, ct, nct, feet, &st, &nst, err)))
        goto done;
    for (size_t i = 0; i < nst && rc == 0; i++) {
        if (st[i].strike_clean) {
            det_cand cd = {st[i].t_on, st[i].side, 0, 1, 0, -1, NAN, NAN};
            rc = det_cands_push(out, cd, err);
        }
        if (rc == 0 && st[i].clean && !st[i].ends_loaded) {
            det_cand cd = {st[i].t_off, st[i].side, 1, 1, 0, -1, NAN, NAN};
            rc = det_cands_push(out, cd, err);
        }
    }
done:
    free(ct);
    free(st);
    ofm_plates_free(&ps);
    return rc;
}

/* ---- assembling -------------------------------------------------------- */

/* One foot cannot strike (or leave the floor) twice within 0.25 s: of two
 * such events of one side and kind (several plates under one foot, a
 * mutilated trial) the plate's is kept, else the first. */
#define MIN_SAME_S 0.25
static void drop_close(ofm_events *e, ofm_detect_info *info)
{
    size_t k = 0;
    for (size_t i = 0; i < e->n; i++) {
        ofm_event *v = &e->ev[i];
        long prev = -1;
        for (size_t j = k; j-- > 0;) {
            const ofm_event *w = &e->ev[j];
            if (v->time - w->time > MIN_SAME_S)
                break;
            if (w->context == v->context && ofm_event_kind_of(w) == ofm_event_kind_of(v)) {
                prev = (long)j;
                break;
            }
        }
        if (prev < 0) {
            e->ev[k++] = *v;
            continue;
        }
        ofm_event *w = &e->ev[prev];
        if (v->source == OFM_SOURCE_FORCE && w->source != OFM_SOURCE_FORCE) {
            /* the plate's replaces the earlier marker event: keep order */
            for (size_t j = (size_t)prev; j + 1 < k; j++)
                e->ev[j] = e->ev[j + 1];
            e->ev[k - 1] = *v;
        }
    }
    e->n = k;
    info->nforce = info->nkinematic = 0;
    for (size_t i = 0; i < k; i++) {
        info->nforce += e->ev[i].source == OFM_SOURCE_FORCE;
        info->nkinematic += e->ev[i].source == OFM_SOURCE_KINEMATIC;
    }
}


/* Pelvis reference valid at frame f? */
static int pelvis_valid(const ofm_c3d *c, const det_markers *m, long f)
{
    if (f < 0 || f >= (long)c->nframes)
        return 0;
    for (size_t r = 0; r < m->nrefs; r++)
        if (det_valid(c, (size_t)f, m->refs[r].a) &&
            (m->refs[r].b < 0 || det_valid(c, (size_t)f, m->refs[r].b)))
            return 1;
    return 0;
}

/* auto: pair plate and kinematic events of one contact; the plate event
 * replaces the kinematic one. What the pairs teach (the plate minus the
 * markers' time, a subject's or lab's bias) moves the other kinematic
 * events of that kind, but only where it is likely to hold: the median
 * of the pairs of that kind (foot off: of both feet, the toe marker's lead
 * over the load's end is the marker's and the shoe's, and one plate per
 * foot is common; foot strike: of that foot only, as a foot lands onto a
 * plate otherwise than beside it and one side otherwise than the other:
 * on sample_09 the two plate strikes taught both feet a 25 ms shift the
 * other strikes did not have) walked in the
 * same way (heading within TEACH_HEADING, walking speed within TEACH_SPEED
 * of the event's: a turn or a change of pace is not the straight walk over
 * the plates), when there are at least TEACH_MIN of them, they agree
 * (within TEACH_SPREAD of their median), their median is a bias, not
 * another event (at most TEACH_MAX), and it is larger than the pairs'
 * own spread (max - min: a smaller shift is not shown by them; labs'
 * conventions differ by that much). Otherwise the event stays where the
 * markers put it. */
#define TEACH_HEADING 0.5     /* rad (29 deg) */
#define TEACH_SPEED 0.25      /* relative */
#define TEACH_SPREAD 0.02     /* s */
#define TEACH_MAX 0.05        /* s */
#define TEACH_MIN 2           /* pairs: one step is no bias */

typedef struct pair {
    double dt, heading, speed;
    int side, kind;
} pair;

static int walked_alike(const pair *p, const det_cand *k)
{
    if (isnan(p->heading) || isnan(k->heading) || !(p->speed > 0) || !(k->speed > 0))
        return 0;
    double d = dm_atan2(dm_sin(k->heading - p->heading), dm_cos(k->heading - p->heading));
    return fabs(d) <= TEACH_HEADING && fabs(k->speed - p->speed) <= TEACH_SPEED * p->speed;
}

/* The shift for kinematic event k from the pairs, or 0. */
static double taught(const pair *pr, size_t np, const det_cand *k)
{
    double v[64];
    size_t n = 0;
    for (size_t i = 0; i < np && n < 64; i++)
        if (pr[i].kind == k->kind && (k->kind == 1 || pr[i].side == k->side) &&
            walked_alike(&pr[i], k))
            v[n++] = pr[i].dt;
    if (n < (size_t)TEACH_MIN)
        return 0.0;
    double lo = v[0], hi = v[0];
    for (size_t i = 1; i < n; i++) {
        lo = v[i] < lo ? v[i] : lo;
        hi = v[i] > hi ? v[i] : hi;
    }
    double med = ofm_median_d(v, n);
    for (size_t i = 0; i < n; i++)
        if (fabs(v[i] - med) > TEACH_SPREAD)
            return 0.0;
    return fabs(med) <= TEACH_MAX && fabs(med) >= hi - lo ? med : 0.0;
}

static void auto_merge(const ofm_c3d *c, const det_markers *m, det_cands *frc, det_cands *kin,
                       ofm_detect_info *info)
{
    double rate = c->point_rate, t0 = (double)(c->first_frame - 1) / rate;
    pair pr[64];
    size_t np = 0;
    double sum[2] = {0, 0};
    size_t cnt[2] = {0, 0};
    for (size_t i = 0; i < frc->n; i++) {
        det_cand *f = &frc->v[i];
        det_cand *best = NULL;
        for (size_t j = 0; j < kin->n; j++) {
            det_cand *k = &kin->v[j];
            if (k->side == f->side && k->kind == f->kind && fabs(k->t - f->t) <= MATCH_S &&
                (!best || fabs(k->t - f->t) < fabs(best->t - f->t)))
                best = k;
        }
        if (!best)
            continue;
        best->matched = 1;
        if (np < 64)
            pr[np++] = (pair){f->t - best->t, best->heading, best->speed, f->side, f->kind};
        sum[f->kind] += f->t - best->t;
        cnt[f->kind]++;
    }
    for (int kind = 0; kind < 2; kind++)
        info->offset[kind] = cnt[kind] ? sum[kind] / (double)cnt[kind] : 0.0;
    double shift[OFM_EVENTS_MAX];
    size_t ns = kin->n < OFM_EVENTS_MAX ? kin->n : OFM_EVENTS_MAX;
    for (size_t j = 0; j < ns; j++)
        shift[j] = kin->v[j].matched ? 0.0 : taught(pr, np, &kin->v[j]);
    for (size_t j = 0; j < ns; j++) {
        det_cand *k = &kin->v[j];
        if (shift[j] == 0.0)
            continue;
        /* shifted only where the markers still exist */
        long f = lround((k->t + shift[j] - t0) * rate);
        if (f >= 0 && det_valid(c, (size_t)f, k->marker) && pelvis_valid(c, m, f))
            k->t += shift[j];
    }
}

/* A foot strike the markers place between frames (sample position fi)
 * is put at the first frame at which the foot is down: labs mark events
 * at frames, a contact at the frame where it is first seen. (Plate events
 * keep their crossing between samples: labs differ there, some marking
 * the frame the crossing falls in, others the next.) A position within
 * FRAME_EPS of a frame is that frame. */
#define FRAME_EPS 1e-6

static double first_frame_down(double fi)
{
    return ceil(fi - FRAME_EPS);
}

int ofm_events_detect(const ofm_c3d *c, ofm_detect_method method,
                      ofm_events *out, ofm_detect_info *info_out, ofm_error *err)
{
    ofm_detect_info info_local, *info = info_out ? info_out : &info_local;
    memset(info, 0, sizeof *info);
    ofm_events_init(out);
    /* Gait is captured at tens to a few thousand frames per second; a rate
     * outside [1, 100000] Hz is a damaged header, and event times made from
     * it would not fit EVENT:TIMES (float seconds). */
    if (!(c->point_rate >= 1.0 && c->point_rate <= 100000.0))
        return ofm_error_set(err, OFM_EFORMAT,
                             "POINT:RATE is %g Hz, not a capture rate (1 to 100000 Hz)",
                             c->point_rate);
    double rate = c->point_rate;
    double t0 = (double)(c->first_frame - 1) / rate;
    /* detection's lengths are mm: a trial in m or cm is read from a copy
     * scaled to mm (and a marker exactly at the origin is a gap:
     * det_find_markers, det_prepare_markers) */
    double mm;
    int urc = ofm_c3d_point_mm(c, &mm, err);
    if (urc)
        return urc;
    /* the trial as detection reads it: c's samples, or once a working copy
     * is made (prep), the copy's */
    float *prep = NULL;
    ofm_c3d pc = *c;
    c = &pc;
    if (det_to_mm(c, mm, &prep, err))
        return OFM_ENOMEM;
    if (prep)
        pc.points = prep;
    det_markers mk;
    det_find_markers(c, &mk);
    /* the markers as detection reads them: one-frame spikes dropped,
     * short gaps bridged (a foot strike a few frames of a hidden heel
     * would hide is still seen), and smoothed where they are far noisier
     * than a lab's */
    double noise = 0.0;
    if (det_prepare_markers(c, &mk, DET_SPIKE_ACC, DET_BRIDGE_S, DET_NOISE_MM, &prep, &noise,
                            err) ||
        (noise > DET_NOISE_MM && det_smooth(c, &mk, DET_SMOOTH_HZ, &prep, err))) {
        free(prep);
        return OFM_ENOMEM;
    }
    if (prep)
        pc.points = prep;

    det_cands kin = {0, 0, NULL}, frc = {0, 0, NULL};
    int rc = -1, sides = 0;
    int refine = method != OFM_DETECT_ZENI;
    if (method == OFM_DETECT_ZENI)
        method = OFM_DETECT_KINEMATIC;
    ofm_error kerr; /* why the markers gave no steps, for auto's message */
    ofm_error_clear(&kerr);
    if (method != OFM_DETECT_FORCE) {
        int krc = det_kinematic(c, &mk, refine, &kin, &sides, info->note, sizeof info->note,
                                &kerr);
        if (krc && (method == OFM_DETECT_KINEMATIC || krc == OFM_ENOMEM)) {
            if (err)
                *err = kerr;
            rc = krc;
            goto done;
        }
        size_t len = strlen(info->note);
        if (noise > DET_NOISE_MM && len + 1 < sizeof info->note)
            snprintf(info->note + len, sizeof info->note - len,
                     "%smarkers smoothed at %g Hz (noise %.1f mm)", len ? "; " : "",
                     DET_SMOOTH_HZ, noise);
        if (!krc && !sides)
            ofm_error_set(&kerr, OFM_EMODEL, "no heel (HEE/CAL/ANK...) or toe (TOE/MT2/HLX...) "
                                             "marker moves relative to the pelvis: no steps to "
                                             "detect");
        if (!krc && !sides && method == OFM_DETECT_KINEMATIC) {
            if (err)
                *err = kerr;
            rc = OFM_EMODEL;
            goto done;
        }
    }

    if (method != OFM_DETECT_KINEMATIC) {
        rc = force_events(c, &mk, &frc, &info->nplates, err);
        if (rc)
            goto done;
        if (info->nplates == 0 && method == OFM_DETECT_FORCE) {
            rc = ofm_error_set(err, OFM_EMODEL,
                               "no force plates (FORCE_PLATFORM:USED) for force events");
            goto done;
        }
    }

    if (method == OFM_DETECT_AUTO && !sides && info->nplates == 0) {
        /* the markers' own reason (none found, or none moves), and no plates */
        rc = ofm_error_set(err, OFM_EMODEL, "nothing to detect events from: %s; and no force plates",
                           kerr.msg[0] ? kerr.msg
                                       : "no pelvis (sacrum, PSIs or ASIs) with heel or toe markers");
        goto done;
    }

    if (method == OFM_DETECT_AUTO && frc.n && kin.n)
        auto_merge(c, &mk, &frc, &kin, info);

    /* the output: plate events, then kinematic events not replaced */
    for (int pass = 0; pass < 2; pass++) {
        det_cands *l = pass == 0 ? &frc : &kin;
        for (size_t i = 0; i < l->n; i++) {
            const det_cand *cd = &l->v[i];
            if (pass == 1 && cd->matched)
                continue;
            if (pass == 1 && method == OFM_DETECT_AUTO) {
                /* a kinematic event close to a plate event of that foot and
                 * kind that was not paired is a duplicate */
                int dup = 0;
                for (size_t j = 0; j < frc.n && !dup; j++)
                    dup = frc.v[j].side == cd->side && frc.v[j].kind == cd->kind &&
                          fabs(frc.v[j].t - cd->t) <= MATCH_S;
                if (dup)
                    continue;
            }
            /* inside the frames where the markers exist: the trial's */
            double fi = (cd->t - t0) * rate;
            if (fi < 0.0)
                fi = 0.0;
            if (fi > (double)c->nframes - 1)
                continue;
            double t = cd->t;
            if (pass == 1 && refine && cd->kind == 0)
                t = t0 + first_frame_down(fi) / rate;
            ofm_event e = ofm_event_make(cd->side == DET_LEFT ? OFM_CONTEXT_LEFT : OFM_CONTEXT_RIGHT,
                                         cd->kind == 0 ? OFM_EVENT_FOOT_STRIKE : OFM_EVENT_FOOT_OFF,
                                         t, rate,
                                         cd->force ? OFM_SOURCE_FORCE : OFM_SOURCE_KINEMATIC);
            if (e.frame < c->first_frame)
                e.frame = c->first_frame;
            if (e.frame > c->first_frame + (long)c->nframes - 1)
                e.frame = c->first_frame + (long)c->nframes - 1;
            rc = ofm_events_add(out, &e, err);
            if (rc)
                goto done;
        }
    }
    ofm_events_sort(out);
    drop_close(out, info);
    rc = 0;
done:
    det_cands_free(&kin);
    det_cands_free(&frc);
    free(prep);
    return rc;
}
