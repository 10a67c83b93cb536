/*
 * ofm_dynamic.c — OFM v1.0 on a walking trial (ofm_process_dynamic),
 * following the dynamic branch of Vicon's BodyBuilder model:
 *
 *   Plug-in Gait pelvis, hip/knee/ankle joint centres, femur, tibia and
 *   foot (pig.c); REPLACE4 and the technical frames; the calibration points
 *   carried by their technical frames; midMAL, PROT; the forefoot plantar
 *   plane (D1M0, D5M0, P5M) with TOE0, P1M0, PROXFF; the anatomical frames
 *   of ofm_v10_anatomical; the laboratory frame; the angles of
 *   ofm_v10_angles, the modeled markers of ofm_v10_markers and the arch
 *   height index.
 */
#include "ofm/archive.h"

#include "model/gapfill.h"
#include "model/lab.h"
#include "model/model_priv.h"
#include "model/ofm_dynamic.h"
#include "model/pig.h"
#include "model/quality_priv.h"
#include "model/reruns.h"
#include "model/segments.h"
#include "model/v11.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct dyn_ctx {
    ofm_pts p;
    ofm_segs s;
    ofm_settings set;
    const ofm_calib *cal;
    int side_ok[2];
    geom_frame lab;
    int have_lab;
    int legacy;   /* Vicon's older plug-in's rules (archive.h) */
    ofm_outputs *out;
} dyn_ctx;

/* ---- outputs ----------------------------------------------------------- */

static double *new_channel(dyn_ctx *c, const char *name, ofm_output_kind k,
                           ofm_error *err)
{
    return ofm_outputs_add(c->out, name, k, err);
}

/* ---- virtual markers of the dynamic trial ----------------------------- */

/* Calibration points moved by their technical frames. */
static int carry_locals(dyn_ctx *c, int side, ofm_error *err)
{
    for (size_t k = 0; k < ofm_v10_nlocals; k++) {
        const ofm_localdef *d = &ofm_v10_locals[k];
        const ofm_local_point *lp = ofm_calib_point(c->cal, side, d->name);
        const geom_frame *f = ofm_segs_side(&c->s, side, d->frame);
        if (!lp && !d->needed)
            continue; /* no output uses it (Vicon's older plug-in did not
                       * store RD5Mlat) */
        if (!lp)
            return ofm_error_set(err, OFM_EMODEL,
                                 "calibration lacks %c%s: run the static "
                                 "trial again",
                                 side ? 'R' : 'L', d->name);
        if (!f)
            continue;
        double *x = ofm_pts_add_side(&c->p, side, d->name, err);
        if (!x)
            return err ? err->code : OFM_ENOMEM;
        for (size_t i = 0; i < c->p.nframes; i++)
            geom_to_global(x + 3 * i, &f[i], lp->xyz);
    }
    return OFM_OK;
}

static int tibia_points(dyn_ctx *c, int side, ofm_error *err)
{
    double *mid = ofm_pts_add_side(&c->p, side, "midMAL", err);
    double *prot = ofm_pts_add_side(&c->p, side, "PROT", err);
    if (!mid || !prot)
        return err ? err->code : OFM_ENOMEM;
    const double *mma = ofm_pts_side(&c->p, side, "MMA");
    const double *ank = ofm_pts_side(&c->p, side, "ANK");
    const double *hfb = ofm_pts_side(&c->p, side, "HFB");
    const double *tub = ofm_pts_side(&c->p, side, "TUB");
    for (size_t i = 0; i < c->p.nframes; i++) {
        v3_mid(mid + 3 * i, mma + 3 * i, ank + 3 * i);
        /* PROT: TUB projected on the frontal plane (MMA, ANK, HFB) */
        geom_project_plane(prot + 3 * i, tub + 3 * i, mma + 3 * i, ank + 3 * i,
                           hfb + 3 * i);
    }
    return OFM_OK;
}

/* TOE0, P1M0 (projections on the plantar plane D1M0, D5M0, P5M), PROXFF
 * and the arch height index. */
static int forefoot_points(dyn_ctx *c, int side, ofm_error *err)
{
    ofm_pts *p = &c->p;
    int floor = c->set.use_floor_ff[side];
    double *d5m0 = ofm_pts_side(p, side, "D5M0");
    if (!floor) { /* D5M0 = D5M: the local copy is only for UseFloorFF */
        const double *d5m = ofm_pts_side(p, side, "D5M");
        if (d5m0 && d5m)
            memcpy(d5m0, d5m, p->nframes * 3 * sizeof *d5m0);
    }
    double *toe0 = ofm_pts_add_side(p, side, "TOE0", err);
    double *p1m0 = ofm_pts_add_side(p, side, "P1M0", err);
    double *prox = ofm_pts_add_side(p, side, "PROXFF", err);
    double *p1lat = ofm_pts_add_side(p, side, "P1M0lat", err);
    /* kept as points; emitted after the angles (emit_points) */
    double *ahi = ofm_pts_add_side(p, side, "ArchHeightIndex", err);
    double *ah = ofm_pts_add_side(p, side, "ArchHeight", err);
    if (!toe0 || !p1m0 || !prox || !p1lat || !ahi || !ah)
        return err ? err->code : OFM_ENOMEM;
    const double *d1m0 = ofm_pts_side(p, side, "D1M0");
    d5m0 = ofm_pts_side(p, side, "D5M0");
    const double *p5m = ofm_pts_side(p, side, "P5M");
    const double *p1m = ofm_pts_side(p, side, "P1M");
    const double *toe = ofm_pts_side(p, side, "TOE");
    const double *d1lat = ofm_pts_side(p, side, "D1Mlat");
    const double *p1mlat = ofm_pts_side(p, side, "P1Mlat");
    double r = c->set.marker_diameter / 2;
    double fl = c->cal->foot_length[side];
    if (!(r > 0))
        return ofm_error_set(err, OFM_EMODEL,
                             "MarkerDiameter is %s: set "
                             "PROCESSING:MarkerDiameter in the C3D, "
                             "subject_params.MarkerDiameter in --settings, or "
                             "--set MarkerDiameter=MM",
                             isnan(r) ? "missing" : "not a positive length");
    for (size_t i = 0; i < p->nframes; i++) {
        const double *a = d1m0 + 3 * i, *b = d5m0 + 3 * i, *q = p5m + 3 * i;
        geom_project_plane(toe0 + 3 * i, toe + 3 * i, a, b, q);
        geom_project_plane(p1m0 + 3 * i, p1m + 3 * i, a, b, q);
        /* PROXFF on P1M0 -> P5M, one marker radius short of the middle */
        double d = v3_dist(p1m0 + 3 * i, q), w[3];
        v3_sub(w, q, p1m0 + 3 * i);
        v3_axpy(prox + 3 * i, p1m0 + 3 * i, (d - r) / (2 * d), w);
        /* arch: P1M above the lateral plantar plane (D1Mlat, D5M0, P5M),
         * as BodyBuilder builds it; the same in v1.1, which changes nothing
         * of the arch (D5M0 is D5M dropped to P5M's height with UseFloorFF,
         * docs/model-v1.1.md) */
        geom_project_plane(p1lat + 3 * i, p1mlat + 3 * i, d1lat + 3 * i, b, q);
        double h = v3_dist(p1lat + 3 * i, p1m + 3 * i) / fl * 100;
        v3_set(ahi + 3 * i, 0, 0, h); /* in Z, as Vicon stores it */
        v3_set(ah + 3 * i, 0, 0, h);
        if (isnan(h)) {
            v3_nan(ahi + 3 * i);
            v3_nan(ah + 3 * i);
        }
    }
    return OFM_OK;
}

/* ---- angles and markers ------------------------------------------------ */

/* The frames of a named segment (all frames), or NULL when absent;
 * *step is 0 for the laboratory frame (one frame for the whole trial). */
static const geom_frame *frames_of(const dyn_ctx *c, int side,
                                   const char *name, size_t *step)
{
    *step = 1;
    if (strcmp(name, "@LAB") == 0) {
        const geom_frame *f = ofm_segs_side(&c->s, side, "@LAB");
        if (f) /* the older plug-in's, frame by frame (vicon_lab) */
            return f;
        *step = 0;
        return c->have_lab ? &c->lab : NULL;
    }
    return ofm_segs_side(&c->s, side, name);
}

/* The yxz angles (a, b, c) and (a + 180, 180 - b, c + 180) are the same
 * rotation. BodyBuilder continues on the one nearer the previous frame's
 * (MODEL_NOTES §8.4: after a gap, or where the walking direction flips in a
 * turn; near gimbal lock the middle angle passes 90 degrees): nearer as the
 * largest change of the three angles, each unwrapped to prev's. That is
 * the rule that gives Vicon's choice in all 35,153 frames of the shared
 * older-plug-in walks where the two differ least (the sum of squares
 * misses 4, also the first and third angles alone miss 3). raw becomes the
 * chosen one; nothing changes where prev is unknown. */
static void nearest_solution(double raw[3], const double prev[3])
{
    if (v3_isnan(prev))
        return;
    double alt[3] = {raw[0] + 180, 180 - raw[1], raw[2] + 180}, d[2];
    double *v[2] = {raw, alt};
    for (int k = 0; k < 2; k++) {
        d[k] = 0;
        for (int j = 0; j < 3; j++) {
            v[k][j] = geom_unwrap_deg(v[k][j], prev[j]);
            if (fabs(v[k][j] - prev[j]) > d[k])
                d[k] = fabs(v[k][j] - prev[j]);
        }
    }
    if (d[1] < d[0])
        v3_copy(raw, alt);
}

static int eval_angle(dyn_ctx *c, int side, const ofm_angledef *d,
                      double prev[3], ofm_error *err)
{
    char name[40];
    size_t ps, cs;
    const geom_frame *pf = frames_of(c, side, ofm_v11_parent(d, &c->set), &ps);
    const geom_frame *cf = frames_of(c, side, d->child, &cs);
    if (!pf || !cf)
        return OFM_OK; /* a segment of this side is absent */
    double *x = new_channel(c, ofm_side_name(name, sizeof name, side, d->name),
                            OFM_OUT_ANGLE, err);
    if (!x)
        return err ? err->code : OFM_ENOMEM;
    int left = side == OFM_LEFT && d->name[0] != '@';
    double torsion = (d->flags & OFM_ANG_TORSION) ? c->set.tibial_torsion[side]
                                                  : 0;
    enum { CH = 64 }; /* frames decomposed together (ofm_v11_raw_angles_n) */
    double chunk[CH][3];
    for (size_t i = 0; i < c->p.nframes; i++) {
        if (i % CH == 0) {
            size_t n = c->p.nframes - i < CH ? c->p.nframes - i : CH;
            ofm_v11_raw_angles_n(chunk, d, &pf[i * ps], ps, &cf[i * cs], cs, n);
        }
        double *raw = chunk[i % CH];
        if (v3_isnan(raw))
            continue;
        /* BodyBuilder keeps the angles continuous over the trial (prev
         * carries over from the previous block); with the older plug-in's
         * rules on the nearer of the two equivalent solutions */
        if (c->legacy)
            nearest_solution(raw, prev);
        raw[0] = geom_unwrap_deg(raw[0], prev[0]);
        raw[2] = geom_unwrap_deg(raw[2], prev[2]);
        v3_copy(prev, raw);
        if (d->flags & OFM_ANG_WRAP360) {
            if (raw[2] > 360)
                raw[2] -= 360;
            else if (raw[2] < -360)
                raw[2] += 360;
        }
        for (int k = 0; k < 3; k++) {
            double v = raw[d->src[k]] * d->sign[k];
            if (left)
                v *= d->lsign[k];
            x[3 * i + k] = v + d->offset[k];
        }
        x[3 * i + 2] -= torsion;
    }
    return OFM_OK;
}

static int eval_marker(dyn_ctx *c, int side, const ofm_markerdef *d,
                       ofm_error *err)
{
    char name[40];
    const double *p = ofm_pts_side(&c->p, side, d->point);
    const geom_frame *f = d->segment ? ofm_segs_side(&c->s, side, d->segment)
                                     : NULL;
    if (!p || (d->segment && !f))
        return OFM_OK;
    double *x = new_channel(c, ofm_side_name(name, sizeof name, side, d->name),
                            OFM_OUT_MARKER, err);
    if (!x)
        return err ? err->code : OFM_ENOMEM;
    for (size_t i = 0; i < c->p.nframes; i++) {
        if (f)
            v3_axpy(x + 3 * i, p + 3 * i, d->scale, f[i].ax[d->axis]);
        else
            v3_copy(x + 3 * i, p + 3 * i);
    }
    return OFM_OK;
}

/* A per-side point trajectory (e.g. the arch height index, value in X) as
 * output channels, left then right, where it exists. */
static int emit_points(dyn_ctx *c, const char *name, const char *as,
                       ofm_output_kind kind, ofm_error *err)
{
    for (int side = 0; side < 2; side++) {
        char full[40];
        const double *x = ofm_pts_side(&c->p, side, name);
        if (!x)
            continue;
        double *o = new_channel(c, ofm_side_name(full, sizeof full, side, as),
                                kind, err);
        if (!o)
            return err ? err->code : OFM_ENOMEM;
        memcpy(o, x, c->p.nframes * 3 * sizeof *o);
    }
    return OFM_OK;
}

/* ---- the pipeline of one block ---------------------------------------- */

/* Where a stream's frames come from: an in-memory trial, a C3D file or a
 * reader (the first that is set). */
typedef struct stream_src {
    const ofm_trial *whole;
    const ofm_c3d *c3d;
    const char *c3d_source;
    ofm_trial_read_fn read;
    void *read_ctx;
} stream_src;

/* Frames [f0, f0 + n) of a C3D file or reader as a new trial. */
static int src_read(const stream_src *src, size_t f0, size_t n,
                    ofm_trial **t, ofm_error *err)
{
    int rc = src->c3d ? ofm_trial_from_c3d_frames(src->c3d, src->c3d_source,
                                                  f0, n, t, err)
                      : src->read(src->read_ctx, f0, n, t, err);
    if (rc == OFM_OK && (!*t || (*t)->nframes != n))
        rc = ofm_error_set(err, OFM_EUSAGE,
                           "stream: the reader gave %zu frames for %zu",
                           *t ? (*t)->nframes : 0, n);
    return rc;
}

struct ofm_stream {
    dyn_ctx c;                   /* the block being processed */
    stream_src src;
    ofm_trial *filled;           /* GapFill's copy of the whole trial, owned */
    ofm_r4_keep *keep;           /* GapFill = auto's refused gaps (trial
                                    indices): REPLACE4 leaves them missing;
                                    owned */
    size_t nkeep;
    size_t nframes, block, next;
    double rate;
    long first_frame;
    ofm_lab_mode lab_mode;
    /* whole-trial quantities from the first pass (have_pass), else taken
     * from the single block that is the whole trial */
    int have_pass;
    ofm_r4_side r4[2];
    /* Vicon's plug-in whose rules apply (archive.h); with the older one,
     * the heel clusters of the whole trial (first pass), the run counts
     * their HE1 shows, and the runs rebuilt (model/reruns.h) */
    ofm_plugin plugin;
    char plugin_why[200];
    ofm_heel_hist heel[2];
    ofm_reruns found;
    int runs[2];
    /* angle continuity across blocks: per angle-table row, per side */
    size_t nangles;
    double (*prev)[2][3];
    char missing[2][512];
    char warning[512];
    char note[512];              /* the older plug-in's rules (rules_note) */
    char said[512];              /* warning; note (cut to fit) */
    /* data quality (ofm/quality.h): channels counted block by block, the
     * markers' entries (outliers, REPLACE4, GapFill) beside them; merged
     * into `quality` after the last block */
    ofm_quality *qc, *qm, *quality;
};

/* Markers of frames [f0, f0 + n) into the block's point storage. */
static int load_block(ofm_stream *st, size_t f0, size_t n, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    ofm_pts_free(&c->p);
    ofm_segs_free(&c->s);
    ofm_pts_init(&c->p, n);
    ofm_segs_init(&c->s, n);
    const ofm_trial *t = st->filled ? st->filled : st->src.whole;
    if (t)
        return ofm_pts_load_frames(&c->p, t, f0, err);
    if (st->src.c3d) /* straight from the C3D's samples */
        return ofm_pts_load_c3d(&c->p, st->src.c3d, st->src.c3d_source, f0,
                                err);
    ofm_trial *b = NULL;
    int rc = src_read(&st->src, f0, n, &b, err);
    if (rc == OFM_OK)
        rc = ofm_pts_load_frames(&c->p, b, 0, err);
    ofm_trial_free(b);
    return rc;
}

/* Which feet the trial's markers (by label) and the calibration allow. */
static int check_sides(ofm_stream *st, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    for (int side = 0; side < 2; side++) {
        st->missing[side][0] = '\0';
        c->side_ok[side] =
            ofm_side_has(&c->p, side, ofm_v10_dynamic_markers,
                         st->missing[side], sizeof st->missing[side]) &&
            c->cal->side_present[side];
        if (!c->cal->side_present[side] && !st->missing[side][0])
            snprintf(st->missing[side], sizeof st->missing[side],
                     "a static calibration");
    }
    if (!c->side_ok[0] && !c->side_ok[1])
        return ofm_error_set(err, OFM_EMODEL,
                             "walking trial: neither foot can be processed; "
                             "left lacks %s; right lacks %s",
                             st->missing[0], st->missing[1]);
    for (int side = 0; side < 2; side++)
        if (!c->side_ok[side])
            snprintf(st->warning, sizeof st->warning,
                     "walking trial: %s foot skipped, it lacks %.440s",
                     side == OFM_LEFT ? "left" : "right", st->missing[side]);
    return OFM_OK;
}

/* Plug-in Gait pelvis and hips (v1.0; *pp receives the Plug-in Gait
 * parameters the legs need too) or the v1.1 pelvis points. */
static int pelvis(dyn_ctx *c, ofm_pig_params *pp, ofm_error *err)
{
    int rc;
    if (c->set.version == OFM_V1_1) /* v1.1 uses no Plug-in Gait */
        return ofm_v11_pelvis_points(&c->p, err);
    if ((rc = ofm_pig_params_from_settings(pp, &c->set, err)))
        return rc;
    return ofm_pig_pelvis(&c->p, &c->s, pp, err);
}

/* REPLACE4 and the technical frames, noting in q the marker samples
 * REPLACE4 rebuilt (frame0: the block's first C3D frame). */
static int prepare_side(dyn_ctx *c, int side, const ofm_r4_side *r4,
                        const ofm_r4_keep *keep, size_t nkeep, size_t from,
                        ofm_quality *q, long frame0, ofm_error *err)
{
    unsigned char *mask = NULL;
    if (c->set.replace4 && !(mask = ofm_qmask_replace4(&c->p, side)))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    int rc = ofm_v10_prepare_keep(&c->p, &c->s, side, c->set.replace4, r4, keep,
                                  nkeep, from, err);
    if (rc == OFM_OK && mask)
        rc = ofm_qmask_replace4_done(q, mask, &c->p, side, frame0, err);
    free(mask);
    return rc;
}

static int foot_side(dyn_ctx *c, int side, const ofm_r4_side *r4,
                     const ofm_r4_keep *keep, size_t nkeep, size_t from,
                     ofm_quality *q, long frame0, ofm_error *err)
{
    int rc;
    if ((rc = prepare_side(c, side, r4, keep, nkeep, from, q, frame0, err)) ||
        (rc = carry_locals(c, side, err)) ||
        (rc = tibia_points(c, side, err)) ||
        (rc = ofm_v11_tibia_points(&c->p, side, &c->set, err)) ||
        (rc = forefoot_points(c, side, err)))
        return rc;
    return ofm_v11_anatomical(&c->p, &c->s, side, &c->set, err);
}

static int eval_outputs(ofm_stream *st, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    int rc;
    size_t nang, nmk;
    const ofm_angledef *ang = ofm_v11_angle_table(&c->set, &nang);
    const ofm_markerdef *mk = ofm_v11_marker_table(&c->set, &nmk);
    for (size_t k = 0; k < nang && k < st->nangles; k++) {
        const ofm_angledef *d = &ang[k];
        for (int side = 0; side < (d->name[0] == '@' ? 1 : 2); side++)
            if ((rc = eval_angle(c, side, d, st->prev[k][side], err)))
                return rc;
    }
    if ((rc = emit_points(c, "ArchHeightIndex", "ArchHeightIndex",
                          OFM_OUT_SCALAR, err)))
        return rc;
    for (size_t k = 0; k < nmk; k++)
        for (int side = 0; side < 2; side++)
            if ((rc = eval_marker(c, side, &mk[k], err)))
                return rc;
    /* the older plug-in writes its heel as HE1 (model/reruns.h): ours, so
     * that HE1 shows the runs this output rebuilt */
    if (c->legacy && c->set.replace4 &&
        (rc = emit_points(c, "HE0", "HE1", OFM_OUT_MARKER, err)))
        return rc;
    return emit_points(c, "ArchHeight", "ArchHeight", OFM_OUT_MARKER, err);
}

/* The older plug-in's laboratory frame, chosen in each frame as
 * BodyBuilder's model does: x along +Y when PEL0 is ahead of SACR in Y,
 * else -Y (X with TravelDirectionX); none in a frame without both. A trial
 * without pelvis markers keeps the trial's frame (ofm_lab_frame). */
static int vicon_lab(ofm_stream *st, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    const double *pel = ofm_pts_get(&c->p, "PEL0");
    const double *sac = ofm_pts_get(&c->p, "PiGSACR");
    if (!pel || !sac)
        return OFM_OK;
    geom_frame *f = ofm_segs_add_side(&c->s, 0, "@LAB", err);
    if (!f)
        return err ? err->code : OFM_ENOMEM;
    pel = ofm_pts_get(&c->p, "PEL0");
    sac = ofm_pts_get(&c->p, "PiGSACR");
    int ax = c->set.travel_direction_x == 1 ? 0 : 1;
    const double o[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    for (size_t i = 0; i < c->p.nframes; i++) {
        double a = pel[3 * i + ax], b = sac[3 * i + ax], d[3] = {0, 0, 0};
        if (isnan(a) || isnan(b))
            continue;
        d[ax] = a > b ? 1 : -1;
        geom_frame_build(&f[i], o, d, up, "xyz");
    }
    return OFM_OK;
}

/* st->said = "warning; note", cut to its size. */
static void join_said(ofm_stream *st)
{
    size_t n = 0, size = sizeof st->said;
    const char *part[3] = {st->warning, st->warning[0] && st->note[0] ? "; " : "",
                           st->note};
    for (int k = 0; k < 3; k++)
        for (const char *q = part[k]; *q && n + 1 < size; q++)
            st->said[n++] = *q;
    st->said[n] = '\0';
}

/* The model on frames [f0, f0 + n) into a new c->out. */
static int run_block(ofm_stream *st, size_t f0, size_t n, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    int rc;
    ofm_outputs_free(c->out);
    c->out = ofm_outputs_new(n, st->rate, st->first_frame + (long)f0,
                             c->set.version);
    if (!c->out)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    if ((rc = load_block(st, f0, n, err)) || (rc = check_sides(st, err)))
        return rc;
    if (!st->have_pass) { /* the whole trial: its outliers, raw markers */
        ofm_qpairs qp;
        if ((rc = ofm_qpairs_init(&qp, n, c->out->first_frame, err)))
            return rc;
        ofm_qpairs_add(&qp, &c->p);
        rc = ofm_qpairs_finish(&qp, st->qm, err);
        ofm_qpairs_free(&qp);
        if (rc)
            return rc;
    }
    join_said(st);
    memcpy(c->out->warning, st->said, sizeof st->said);
    /* Plug-in Gait on the raw markers first, as in BodyBuilder */
    ofm_pig_params pp;
    if ((rc = pelvis(c, &pp, err)))
        return rc;
    if (!st->have_pass) { /* this block is the whole trial */
        ofm_lab_acc lab;
        ofm_lab_init(&lab);
        ofm_lab_accumulate(&lab, &c->p);
        c->have_lab = ofm_lab_frame(&lab, st->lab_mode,
                                    c->set.travel_direction_x, &c->lab) == 0;
    }
    if (c->legacy && (rc = vicon_lab(st, err)))
        return rc;
    for (int side = 0; c->set.version != OFM_V1_1 && side < 2; side++)
        if ((rc = ofm_pig_leg(&c->p, &c->s, side, &pp, err)))
            return rc;
    for (int side = 0; side < 2; side++)
        if (c->side_ok[side] &&
            (rc = foot_side(c, side, st->have_pass ? &st->r4[side] : NULL, st->keep,
                            st->nkeep, f0, st->qm, c->out->first_frame, err)))
            return rc;
    return eval_outputs(st, err);
}

/* ---- the stream -------------------------------------------------------- */

/* The older plug-in's heel for each foot: the run count its HE1 shows
 * (reported, and used with ViconReruns auto), then the averages of the
 * runs to rebuild (one unless asked: the model as it should be). */
static int heel_runs(ofm_stream *st, ofm_error *err)
{
    int rc = OFM_OK;
    for (int side = 0; rc == OFM_OK && side < 2; side++) {
        ofm_heel_hist *h = &st->heel[side];
        if (!st->c.side_ok[side])
            continue;
        st->found.compared[side] = h->have_raw && h->have_he1;
        rc = ofm_heel_detect(h, &st->found.k[side], &st->found.best[side],
                             &st->found.dev[side], err);
        int want = st->c.set.vicon_reruns;
        st->runs[side] = want < 0 ? 1 : want == 0 ? (st->found.k[side]
                                                         ? st->found.k[side]
                                                         : 1)
                                                  : want;
        st->r4[side].heel_passes = st->runs[side];
        if (rc == OFM_OK)
            rc = ofm_heel_passes(h, st->runs[side], st->r4[side].heel, NULL,
                                 err);
        ofm_heel_hist_free(h); /* not needed any more */
    }
    return rc;
}

/* The first pass over a trial of several blocks: REPLACE4's averages over
 * the whole trial, the walking direction and the cluster distances of the
 * outlier test, gathered in frame order so they come out bitwise as on the
 * whole trial at once. */
static int first_pass_blocks(ofm_stream *st, ofm_r4_sums sums[2][3],
                             ofm_lab_acc *lab, ofm_qpairs *qp, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    ofm_pig_params pp;
    int rc;
    for (size_t f0 = 0; f0 < st->nframes; f0 += st->block) {
        size_t n = st->nframes - f0 < st->block ? st->nframes - f0 : st->block;
        int last = f0 + n == st->nframes;
        if ((rc = load_block(st, f0, n, err)) ||
            (rc = check_sides(st, err)))
            return rc;
        ofm_qpairs_add(qp, &c->p); /* the raw markers */
        if ((rc = pelvis(c, &pp, err)))
            return rc;
        ofm_lab_accumulate(lab, &c->p);
        /* the older plug-in's averages are over every frame */
        size_t navg = c->legacy ? n : ofm_replace4_navg(n, last, st->nframes);
        for (int side = 0; c->set.replace4 && side < 2; side++)
            if (c->side_ok[side] &&
                ((rc = ofm_v10_replace4_sums(&c->p, side, sums[side], navg,
                                             c->legacy, err)) ||
                 (c->legacy &&
                  (rc = ofm_heel_hist_add(&st->heel[side], &c->p, side, err)))))
                return rc;
    }
    return OFM_OK;
}

static int first_pass(ofm_stream *st, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    ofm_r4_sums sums[2][3];
    ofm_lab_acc lab;
    ofm_qpairs qp;
    int rc;
    memset(sums, 0, sizeof sums);
    ofm_lab_init(&lab);
    if ((rc = ofm_qpairs_init(&qp, st->nframes, st->first_frame, err)))
        return rc;
    rc = first_pass_blocks(st, sums, &lab, &qp, err);
    if (rc == OFM_OK) /* the outliers against the whole trial's medians */
        rc = ofm_qpairs_finish(&qp, st->qm, err);
    ofm_qpairs_free(&qp);
    if (rc)
        return rc;
    for (int side = 0; side < 2; side++)
        for (int k = 0; k < 3; k++)
            ofm_replace4_averages(&sums[side][k], st->r4[side].avg[k]);
    c->have_lab = ofm_lab_frame(&lab, st->lab_mode, c->set.travel_direction_x,
                                &c->lab) == 0;
    st->have_pass = 1;
    return c->legacy && c->set.replace4 ? heel_runs(st, err) : OFM_OK;
}

/* Subject values: the calibration's, overridden where given; the options
 * that shaped the calibration stay as they were. */
static void dynamic_settings(ofm_settings *out, const ofm_calib *cal,
                             const ofm_settings *overrides)
{
    ofm_settings s = cal->settings;
    if (overrides)
        ofm_settings_merge(&s, overrides);
    for (int i = 0; i < 2; i++) {
        s.hindfoot_flat[i] = cal->settings.hindfoot_flat[i];
        s.use_floor_ff[i] = cal->settings.use_floor_ff[i];
        s.xray_offset[i] = cal->settings.xray_offset[i];
    }
    s.version = cal->version;
    ofm_resolve_settings(out, &s);
}

void ofm_stream_close(ofm_stream *st)
{
    if (!st)
        return;
    ofm_pts_free(&st->c.p);
    ofm_segs_free(&st->c.s);
    ofm_outputs_free(st->c.out);
    ofm_trial_free(st->filled);
    free(st->keep);
    ofm_quality_free(st->qc);
    ofm_quality_free(st->qm);
    ofm_quality_free(st->quality);
    ofm_heel_hist_free(&st->heel[0]);
    ofm_heel_hist_free(&st->heel[1]);
    free(st->prev);
    free(st);
}

/* The gaps GapFill = auto left missing, for REPLACE4 to leave missing too
 * (a gap it cannot fill well stays invalid: never a guess). Frames are
 * the trial's indices here; each block takes its own (run_block). */
static int keep_refused(ofm_stream *st, const ofm_gap_report *rep, long first_frame,
                        ofm_error *err)
{
    if (!rep->ngaps)
        return OFM_OK;
    if (!(st->keep = malloc(rep->ngaps * sizeof *st->keep)))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t i = 0; i < rep->ngaps; i++) {
        const ofm_gap_record *g = &rep->gaps[i];
        if (g->filled || g->first < first_frame || g->last < g->first)
            continue;
        snprintf(st->keep[st->nkeep].marker, sizeof st->keep[0].marker, "%s", g->marker);
        st->keep[st->nkeep].f0 = (size_t)(g->first - first_frame);
        st->keep[st->nkeep].f1 = (size_t)(g->last - first_frame);
        st->nkeep++;
    }
    return OFM_OK;
}

/* GapFill = auto (model/gapfill.h) on the whole trial: a filled copy of
 * the caller's trial or the one read here, with its records in the
 * quality; none when no marker it fills has a gap. */
static int gap_fill_auto(ofm_stream *st, const stream_src *src,
                         size_t nframes, ofm_error *err)
{
    ofm_trial *t = NULL;
    int rc = OFM_OK;
    if (src->whole) {
        if (!ofm_gapfill_needed(src->whole))
            return OFM_OK; /* a complete trial: no work, no copy */
        if (!(t = ofm_gapfill_dup(src->whole, err)))
            return err && err->code ? err->code : OFM_ENOMEM;
    } else if ((rc = src_read(src, 0, nframes, &t, err)) != OFM_OK) {
        return rc;
    }
    ofm_gap_report rep;
    long k = ofm_gapfill_auto(t, NULL, &rep, err);
    if (k < 0)
        rc = err && err->code ? err->code : OFM_ENOMEM;
    else
        rc = ofm_quality_add_gaps(st->qm, &rep, err);
    if (rc == OFM_OK)
        rc = keep_refused(st, &rep, t->first_frame, err);
    ofm_gap_report_free(&rep);
    st->filled = t;
    return rc;
}

/* GapFill (model/gapfill.h) works on the whole trial: fill a copy of the
 * caller's trial, or the one read here in place, noting which samples the
 * fill supplied. */
static int gap_fill_trial(ofm_stream *st, const stream_src *src,
                          size_t nframes, int mode, ofm_error *err)
{
    if (mode == OFM_GAP_FILL_AUTO)
        return gap_fill_auto(st, src, nframes, err);
    int rc = OFM_OK;
    unsigned char *mask = NULL;
    if (src->whole) { /* the caller's: fill a copy */
        if (!(mask = ofm_qmask_trial(src->whole)))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        if (!(st->filled = ofm_gapfill_copy(src->whole, NULL,
                                            OFM_GAPFILL_DEFAULT, err)))
            rc = err && err->code ? err->code : OFM_ENOMEM;
    } else if ((rc = src_read(src, 0, nframes, &st->filled, err)) == OFM_OK) {
        if (!(mask = ofm_qmask_trial(st->filled)))
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
        else if (ofm_gapfill_trial(st->filled, NULL, OFM_GAPFILL_DEFAULT,
                                   err) < 0) /* ours: fill in place */
            rc = err && err->code ? err->code : OFM_ENOMEM;
    }
    if (rc == OFM_OK)
        rc = ofm_qmask_trial_done(st->qm, mask, st->filled, err);
    free(mask);
    return rc;
}

/* Which Vicon plug-in's rules apply (Plugin, else the calibration's
 * parameters: the same for a trial in memory and one read from a C3D, so
 * both give the same outputs), and the run counts they allow. */
static int choose_rules(ofm_stream *st, ofm_error *err)
{
    dyn_ctx *c = &st->c;
    st->plugin = ofm_plugin_choose(&c->set, c->cal, NULL, st->plugin_why,
                                   sizeof st->plugin_why);
    c->legacy = c->set.version != OFM_V1_1 && st->plugin == OFM_PLUGIN_LEGACY;
    if (!c->legacy && c->set.vicon_reruns > 1)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ViconReruns %d: only Vicon's older OFM plug-in "
                             "smoothed the heel again on each run, and this "
                             "trial follows %s (set Plugin=legacy to rebuild "
                             "an archive of the older one)", c->set.vicon_reruns,
                             c->set.version == OFM_V1_1 ? "version 1.1"
                                                        : "the 2020 plug-in");
    if (c->legacy && !c->set.replace4 && c->set.vicon_reruns > 1)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ViconReruns %d needs REPLACE4 (the runs smooth "
                             "the heel with it)", c->set.vicon_reruns);
    return OFM_OK;
}

/* What the older plug-in's rules did, for stderr (after the foot warning):
 * the plug-in, why, and the heel runs per foot. */
static void rules_note(ofm_stream *st)
{
    char *w = st->note;
    size_t len = 0, size = sizeof st->note;
    int n = snprintf(w, size, "Vicon's older OFM plug-in's rules (%s): "
                     "REPLACE4 over every frame, the laboratory frame from "
                     "PEL0 vs SACR in each frame", st->plugin_why);
    for (int side = 0; n >= 0 && (size_t)n < size - len && side < 2; side++) {
        len += (size_t)n;
        n = 0;
        if (!st->c.side_ok[side] || !st->c.set.replace4)
            continue;
        const char *sn = side ? "right" : "left";
        const ofm_reruns *f = &st->found;
        char seen[96] = "";
        if (f->k[side])
            snprintf(seen, sizeof seen, "its HE1 shows %d", f->k[side]);
        else if (f->compared[side])
            snprintf(seen, sizeof seen, "no run count fits its HE1 (closest "
                     "%d, %.2g mm off)", f->best[side], f->dev[side]);
        else
            snprintf(seen, sizeof seen, "no HE1 to tell");
        n = snprintf(w + len, size - len, "; %s heel as after %d run%s of "
                     "Vicon's pipeline (%s)", sn, st->runs[side],
                     st->runs[side] == 1 ? "" : "s", seen);
    }
}

static int stream_open(const stream_src *src, size_t nframes, double rate,
                       long first_frame, const ofm_calib *cal,
                       const ofm_settings *overrides,
                       const ofm_process_opts *opts, size_t block,
                       ofm_stream **out, ofm_error *err)
{
    *out = NULL;
    if (!cal)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ofm_process_dynamic: no trial or calibration");
    if (nframes == 0)
        return ofm_error_set(err, OFM_EMODEL, "walking trial has no frames");
    ofm_stream *st = calloc(1, sizeof *st);
    if (!st)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    st->src = *src;
    st->nframes = nframes;
    /* by default a trial of up to 4,096 frames is one block (one pass of
     * the model); a longer one goes in blocks of 1,024, the C3D writer's
     * (c3d_write.c): less fresh memory than 4,096 (a 10,000-frame walk:
     * 17 MB at the peak instead of 33), and the writer writes one block
     * while the next is computed */
    st->block = block ? block : nframes <= 4096 ? 4096 : 1024;
    st->rate = rate;
    st->first_frame = first_frame;
    st->lab_mode = opts ? opts->lab_mode : OFM_LAB_AUTO;
    st->c.cal = cal;
    dynamic_settings(&st->c.set, cal, overrides);
    ofm_heel_hist_init(&st->heel[0]);
    ofm_heel_hist_init(&st->heel[1]);
    st->found.dev[0] = st->found.dev[1] = NAN;
    ofm_pts_init(&st->c.p, 0);
    ofm_segs_init(&st->c.s, 0);
    (void)ofm_v11_angle_table(&st->c.set, &st->nangles);
    st->prev = malloc((st->nangles ? st->nangles : 1) * sizeof *st->prev);
    st->qc = ofm_quality_new(nframes, first_frame);
    st->qm = ofm_quality_new(nframes, first_frame);
    int rc = OFM_OK;
    if (!st->prev || !st->qc || !st->qm)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t k = 0; rc == OFM_OK && k < st->nangles; k++)
        for (int side = 0; side < 2; side++)
            v3_nan(st->prev[k][side]);
    /* GapFill first, then the model on the filled trial (REPLACE4 then
     * finds no gap it could fill) */
    int gap_fill = overrides && overrides->gap_fill >= 0
                       ? overrides->gap_fill
                       : cal->settings.gap_fill;
    if (rc == OFM_OK)
        rc = choose_rules(st, err);
    if (rc == OFM_OK && gap_fill > OFM_GAP_FILL_NONE)
        rc = gap_fill_trial(st, src, nframes, gap_fill, err);
    /* the older plug-in's heel needs the whole trial's first */
    if (rc == OFM_OK && (nframes > st->block || st->c.legacy))
        rc = first_pass(st, err);
    if (rc == OFM_OK && st->c.legacy)
        rules_note(st);
    if (rc != OFM_OK) {
        ofm_stream_close(st);
        return rc;
    }
    *out = st;
    return OFM_OK;
}

int ofm_stream_open(ofm_trial_read_fn read, void *ctx, size_t nframes,
                    double rate, long first_frame, const ofm_calib *cal,
                    const ofm_settings *overrides, size_t block,
                    ofm_stream **out, ofm_error *err)
{
    if (!out || !read)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_stream_open: no reader");
    stream_src src = {NULL, NULL, NULL, read, ctx};
    return stream_open(&src, nframes, rate, first_frame, cal, overrides, NULL,
                       block, out, err);
}

int ofm_stream_open_c3d(const ofm_c3d *c, const char *source,
                        const ofm_calib *cal, const ofm_settings *overrides,
                        size_t block, ofm_stream **out, ofm_error *err)
{
    if (!out || !c)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_stream_open_c3d: no file");
    /* the file's own errors (POINT:UNITS) before the model's */
    ofm_trial *t = NULL;
    int rc = ofm_trial_from_c3d_frames(c, source, 0, 0, &t, err);
    ofm_trial_free(t);
    if (rc || (rc = ofm_c3d_check_z_up(c, source, err)) != OFM_OK)
        return rc;
    stream_src src = {NULL, c, source, NULL, NULL};
    return stream_open(&src, c->nframes, c->point_rate, c->first_frame, cal,
                       overrides, NULL, block, out, err);
}

int ofm_stream_next(ofm_stream *st, const ofm_outputs **block, ofm_error *err)
{
    if (!block)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_stream_next: no output");
    *block = NULL;
    if (!st || st->next >= st->nframes)
        return OFM_OK;
    size_t n = st->nframes - st->next < st->block ? st->nframes - st->next
                                                  : st->block;
    int rc = run_block(st, st->next, n, err);
    if (rc == OFM_OK)
        rc = ofm_quality_count_block(st->qc, st->c.out, err);
    if (rc)
        return rc;
    st->next += n;
    if (st->next == st->nframes) { /* the trial's quality is complete */
        rc = ofm_quality_append(st->qc, st->qm, err);
        st->qm = NULL;
        if (rc)
            return rc;
        st->quality = st->qc;
        st->qc = NULL;
    }
    *block = st->c.out;
    return OFM_OK;
}

const char *ofm_stream_warning(const ofm_stream *st)
{
    return st ? st->said : "";
}

void ofm_stream_rules(const ofm_stream *st, ofm_plugin *plugin, char *why,
                      size_t why_size, ofm_reruns *found, int runs[2])
{
    if (plugin)
        *plugin = st->c.legacy ? OFM_PLUGIN_LEGACY : OFM_PLUGIN_2020;
    if (why && why_size)
        snprintf(why, why_size, "%s", st->c.legacy ? st->plugin_why : "");
    if (found)
        *found = st->found;
    for (int side = 0; runs && side < 2; side++)
        runs[side] = st->c.legacy && st->runs[side] > 0 ? st->runs[side] : 1;
}

int ofm_stream_rules_to_c3d(const ofm_stream *st, ofm_c3d *c, ofm_error *err)
{
    if (!st || !st->c.legacy)
        return OFM_OK; /* the 2020 plug-in: nothing more (files as before) */
    const char *names[4] = {"OFMPlugin", "OFMViconReruns", "OFMLViconRuns",
                            "OFMRViconRuns"};
    float v[4] = {OFM_PLUGIN_LEGACY,
                  st->c.set.vicon_reruns < 0 ? 1.0f
                                             : (float)st->c.set.vicon_reruns,
                  (float)st->runs[0], (float)st->runs[1]};
    return ofm_c3d_set_float_list(c, "PROCESSING", 4, names, v, err);
}

const ofm_quality *ofm_stream_quality(const ofm_stream *st)
{
    return st ? st->quality : NULL;
}

ofm_quality *ofm_stream_take_quality(ofm_stream *st)
{
    ofm_quality *q = st ? st->quality : NULL;
    if (st)
        st->quality = NULL;
    return q;
}

/* ---- the whole trial at once ------------------------------------------ */

int ofm_process_dynamic_ex(const ofm_trial *dyn, const ofm_calib *cal,
                           const ofm_settings *overrides,
                           const ofm_process_opts *opts, ofm_outputs **out,
                           ofm_error *err)
{
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_process_dynamic: no output");
    *out = NULL;
    if (!dyn)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ofm_process_dynamic: no trial or calibration");
    /* one block: the whole trial, with no first pass and no copy */
    ofm_stream *st = NULL;
    const ofm_outputs *o = NULL;
    stream_src src = {dyn, NULL, NULL, NULL, NULL};
    int rc = ofm_trial_check_z_up(dyn, err);
    if (rc == OFM_OK)
        rc = stream_open(&src, dyn->nframes, dyn->rate, dyn->first_frame, cal, overrides, opts,
                         dyn->nframes, &st, err);
    if (rc == OFM_OK)
        rc = ofm_stream_next(st, &o, err);
    if (rc == OFM_OK) {
        *out = st->c.out;
        st->c.out = NULL; /* the caller's now, and so is the quality */
        (*out)->quality = ofm_stream_take_quality(st);
    }
    ofm_stream_close(st);
    return rc;
}

int ofm_process_dynamic(const ofm_trial *dyn, const ofm_calib *cal,
                        const ofm_settings *overrides, ofm_outputs **out,
                        ofm_error *err)
{
    return ofm_process_dynamic_ex(dyn, cal, overrides, NULL, out, err);
}
