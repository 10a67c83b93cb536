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
#include "model/gapfill.h"
#include "model/model_priv.h"
#include "model/ofm_dynamic.h"
#include "model/pig.h"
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
    const double *arch = ofm_pts_side(p, side, ofm_v11_arch_point(&c->set));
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
        /* arch: P1M above the lateral plantar plane (D1Mlat, D5M0, P5M) */
        geom_project_plane(p1lat + 3 * i, p1mlat + 3 * i, d1lat + 3 * i,
                           arch ? arch + 3 * i : b, q);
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

/* ---- laboratory frame ------------------------------------------------- */

/* Mean horizontal direction of b - a over frames where both exist. */
static int mean_dir(const double *a, const double *b, size_t n, double d[3])
{
    size_t k = 0;
    v3_set(d, 0, 0, 0);
    for (size_t i = 0; a && b && i < n; i++) {
        double v[3];
        v3_sub(v, b + 3 * i, a + 3 * i);
        v[2] = 0;
        v3_unit(v, v);
        if (v3_isnan(v))
            continue;
        v3_add(d, d, v);
        k++;
    }
    if (!k || v3_norm(d) < 1e-9)
        return -1;
    v3_unit(d, d);
    return 0;
}

/* Horizontal direction from the first to the last sample of a, when it
 * moves at least a stride (300 mm) over the trial. */
static int progression(const double *a, size_t n, double d[3])
{
    size_t i = 0, j = n;
    while (a && i < n && v3_isnan(a + 3 * i))
        i++;
    while (a && j > i && v3_isnan(a + 3 * (j - 1)))
        j--;
    if (!a || j <= i + 1)
        return -1;
    v3_sub(d, a + 3 * (j - 1), a + 3 * i);
    d[2] = 0;
    if (!(v3_norm(d) >= 300))
        return -1;
    v3_unit(d, d);
    return 0;
}

static int lab_frame(dyn_ctx *c, ofm_lab_mode mode)
{
    double d[3], o[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    const ofm_pts *p = &c->p;
    int ok = mean_dir(ofm_pts_get(p, "PiGSACR"), ofm_pts_get(p, "PEL0"),
                      p->nframes, d) == 0;
    /* no pelvis: the heels' progression, else the feet's pointing (toe-out
     * makes that a poor heading, so it is only used to pick an axis) */
    for (int side = 0; !ok && side < 2; side++)
        ok = progression(ofm_pts_side(p, side, "HEE"), p->nframes, d) == 0;
    for (int side = 0; !ok && side < 2; side++) {
        ok = mean_dir(ofm_pts_side(p, side, "HEE"),
                      ofm_pts_side(p, side, "TOE"), p->nframes, d) == 0;
        if (ok && mode == OFM_LAB_AUTO)
            mode = OFM_LAB_AXIS;
    }
    if (!ok)
        return -1;
    if (mode == OFM_LAB_AUTO) {
        /* off-axis angle of the walking direction, 0..45 degrees */
        double ax = fabs(d[0]), ay = fabs(d[1]);
        double off = atan2(ax < ay ? ax : ay, ax < ay ? ay : ax) * GEOM_DEG;
        mode = off <= OFM_LAB_SNAP_DEG ? OFM_LAB_AXIS : OFM_LAB_FREE;
    }
    if (mode == OFM_LAB_AXIS) {
        /* Vicon: x along +-Y, or +-X with TravelDirectionX; the data
         * decide which axis (a hint only when it is a tie) and the sign */
        int use_x = fabs(d[0]) > fabs(d[1]) ||
                    (fabs(d[0]) == fabs(d[1]) && c->set.travel_direction_x == 1);
        if (use_x)
            v3_set(d, d[0] > 0 ? 1 : -1, 0, 0);
        else
            v3_set(d, 0, d[1] > 0 ? 1 : -1, 0);
    }
    geom_frame_build(&c->lab, o, d, up, "xyz");
    c->have_lab = 1;
    return 0;
}

/* ---- angles and markers ------------------------------------------------ */

/* The frames of a named segment (all frames), or NULL when absent;
 * *step is 0 for the laboratory frame (one frame for the whole trial). */
static const geom_frame *frames_of(const dyn_ctx *c, int side,
                                   const char *name, size_t *step)
{
    *step = 1;
    if (strcmp(name, "@LAB") == 0) {
        *step = 0;
        return c->have_lab ? &c->lab : NULL;
    }
    return ofm_segs_side(&c->s, side, name);
}

static int eval_angle(dyn_ctx *c, int side, const ofm_angledef *d,
                      ofm_error *err)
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
    double prev[3] = {NAN, NAN, NAN};
    for (size_t i = 0; i < c->p.nframes; i++) {
        double raw[3];
        ofm_v11_raw_angles(raw, d, &pf[i * ps], &cf[i * cs]);
        if (v3_isnan(raw))
            continue;
        /* BodyBuilder keeps the angles continuous over the trial */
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
static int emit_points(dyn_ctx *c, const char *name, ofm_output_kind kind,
                       ofm_error *err)
{
    for (int side = 0; side < 2; side++) {
        char full[40];
        const double *x = ofm_pts_side(&c->p, side, name);
        if (!x)
            continue;
        double *o = new_channel(c, ofm_side_name(full, sizeof full, side, name),
                                kind, err);
        if (!o)
            return err ? err->code : OFM_ENOMEM;
        memcpy(o, x, c->p.nframes * 3 * sizeof *o);
    }
    return OFM_OK;
}

/* ---- the pipeline ------------------------------------------------------ */

static int foot_side(dyn_ctx *c, int side, ofm_error *err)
{
    int rc;
    if ((rc = ofm_v10_prepare(&c->p, &c->s, side, c->set.replace4, err)) ||
        (rc = carry_locals(c, side, err)) ||
        (rc = tibia_points(c, side, err)) ||
        (rc = ofm_v11_tibia_points(&c->p, side, &c->set, err)) ||
        (rc = forefoot_points(c, side, err)))
        return rc;
    return ofm_v11_anatomical(&c->p, &c->s, side, &c->set, err);
}

static int run_v10(dyn_ctx *c, const ofm_trial *dyn,
                   const ofm_process_opts *opts, ofm_error *err)
{
    int rc;
    char missing[2][512] = {"", ""};
    if ((rc = ofm_pts_load_trial(&c->p, dyn, err)))
        return rc;
    for (int side = 0; side < 2; side++) {
        c->side_ok[side] =
            ofm_side_has(&c->p, side, ofm_v10_dynamic_markers, missing[side],
                         sizeof missing[side]) &&
            c->cal->side_present[side];
        if (!c->cal->side_present[side] && !missing[side][0])
            snprintf(missing[side], sizeof missing[side],
                     "a static calibration");
    }
    if (!c->side_ok[0] && !c->side_ok[1])
        return ofm_error_set(err, OFM_EMODEL,
                             "walking trial: neither foot can be processed; "
                             "left lacks %s; right lacks %s",
                             missing[0], missing[1]);
    for (int side = 0; side < 2; side++)
        if (!c->side_ok[side])
            snprintf(c->out->warning, sizeof c->out->warning,
                     "walking trial: %s foot skipped, it lacks %.440s",
                     side == OFM_LEFT ? "left" : "right", missing[side]);
    /* Plug-in Gait on the raw markers first, as in BodyBuilder */
    ofm_pig_params pp;
    if (c->set.version == OFM_V1_1) { /* v1.1 uses no Plug-in Gait */
        if ((rc = ofm_v11_pelvis_points(&c->p, err)))
            return rc;
    } else if ((rc = ofm_pig_params_from_settings(&pp, &c->set, err)) ||
               (rc = ofm_pig_pelvis(&c->p, &c->s, &pp, err)))
        return rc;
    for (int side = 0; c->set.version != OFM_V1_1 && side < 2; side++)
        if ((rc = ofm_pig_leg(&c->p, &c->s, side, &pp, err)))
            return rc;
    for (int side = 0; side < 2; side++)
        if (c->side_ok[side] && (rc = foot_side(c, side, err)))
            return rc;
    lab_frame(c, opts ? opts->lab_mode : OFM_LAB_AUTO);
    size_t nang, nmk;
    const ofm_angledef *ang = ofm_v11_angle_table(&c->set, &nang);
    const ofm_markerdef *mk = ofm_v11_marker_table(&c->set, &nmk);
    for (size_t k = 0; k < nang; k++) {
        const ofm_angledef *d = &ang[k];
        if (d->name[0] == '@') {
            if ((rc = eval_angle(c, 0, d, err)))
                return rc;
            continue;
        }
        for (int side = 0; side < 2; side++)
            if ((rc = eval_angle(c, side, d, err)))
                return rc;
    }
    if ((rc = emit_points(c, "ArchHeightIndex", OFM_OUT_SCALAR, err)))
        return rc;
    for (size_t k = 0; k < nmk; k++)
        for (int side = 0; side < 2; side++)
            if ((rc = eval_marker(c, side, &mk[k], err)))
                return rc;
    return emit_points(c, "ArchHeight", OFM_OUT_MARKER, err);
}

int ofm_process_dynamic_ex(const ofm_trial *dyn, const ofm_calib *cal,
                           const ofm_settings *overrides,
                           const ofm_process_opts *opts, ofm_outputs **out,
                           ofm_error *err)
{
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_process_dynamic: no output");
    *out = NULL;
    if (!dyn || !cal)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ofm_process_dynamic: no trial or calibration");
    if (dyn->nframes == 0)
        return ofm_error_set(err, OFM_EMODEL, "walking trial has no frames");
    /* GapFill (model/gapfill.h): fill cluster gaps by a rigid fit, then run
     * on the filled copy with the fill switched off */
    int gap_fill = overrides && overrides->gap_fill >= 0
                       ? overrides->gap_fill
                       : cal->settings.gap_fill;
    if (gap_fill == 1) {
        ofm_trial *filled =
            ofm_gapfill_copy(dyn, NULL, OFM_GAPFILL_DEFAULT, err);
        if (!filled)
            return err ? err->code : OFM_ENOMEM;
        ofm_settings o;
        if (overrides)
            o = *overrides;
        else
            ofm_settings_init(&o);
        o.gap_fill = 0;
        int rc = ofm_process_dynamic_ex(filled, cal, &o, opts, out, err);
        ofm_trial_free(filled);
        return rc;
    }
    dyn_ctx c;
    memset(&c, 0, sizeof c);
    /* subject values: the calibration's, overridden where given; the
     * options that shaped the calibration stay as they were */
    ofm_settings s = cal->settings;
    if (overrides)
        ofm_settings_merge(&s, overrides);
    for (int i = 0; i < 2; i++) {
        s.hindfoot_flat[i] = cal->settings.hindfoot_flat[i];
        s.use_floor_ff[i] = cal->settings.use_floor_ff[i];
        s.xray_offset[i] = cal->settings.xray_offset[i];
    }
    s.version = cal->version;
    ofm_resolve_settings(&c.set, &s);
    c.cal = cal;
    c.out = ofm_outputs_new(dyn->nframes, dyn->rate, dyn->first_frame,
                            c.set.version);
    if (!c.out)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    ofm_pts_init(&c.p, dyn->nframes);
    ofm_segs_init(&c.s, dyn->nframes);
    int rc = run_v10(&c, dyn, opts, err);
    ofm_pts_free(&c.p);
    ofm_segs_free(&c.s);
    if (rc) {
        ofm_outputs_free(c.out);
        return rc;
    }
    *out = c.out;
    return OFM_OK;
}

int ofm_process_dynamic(const ofm_trial *dyn, const ofm_calib *cal,
                        const ofm_settings *overrides, ofm_outputs **out,
                        ofm_error *err)
{
    return ofm_process_dynamic_ex(dyn, cal, overrides, NULL, out, err);
}
