/*
 * ofm_static.c — static calibration (ofm_calibrate) of OFM v1.0, following
 * the static branch of Vicon's BodyBuilder model:
 *
 *   REPLACE4 and the technical frames (ofm_v10_prepare); the PCA-heel
 *   plane projection of P5M gives HFplantar (HindFootFlat: at HE0's
 *   height; XRayOffset: turned about the static hindfoot's y axis);
 *   UseFloorFF puts D1M and D5M at P5M's height; DISTFF = (D1M + D5M)/2;
 *   every calibration point (ofm_v10_locals) is averaged in its technical
 *   frame over the frames where it exists; FootLength = mean |HEE - TOE|.
 */
#include "model/gapfill.h"
#include "model/model_priv.h"
#include "model/pig.h"
#include "model/segments.h"
#include "model/v11.h"

#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

void ofm_resolve_settings(ofm_settings *out, const ofm_settings *s)
{
    if (s)
        *out = *s;
    else
        ofm_settings_init(out);
    if (out->version != OFM_V1_1)
        out->version = OFM_V1_0;
    int v11 = out->version == OFM_V1_1;
    if (out->replace4 < 0)
        out->replace4 = !v11;
    if (out->single_tibia < 0)
        out->single_tibia = v11;
    if (out->new_hindfoot_flat < 0)
        out->new_hindfoot_flat = v11;
    if (out->new_hallux < 0)
        out->new_hallux = v11;
    for (int i = 0; i < 2; i++) {
        if (out->hindfoot_flat[i] < 0)
            out->hindfoot_flat[i] = 0;
        if (out->use_floor_ff[i] < 0)
            out->use_floor_ff[i] = 0;
        double *deg[] = {&out->thigh_rotation[i], &out->shank_rotation[i],
                         &out->tibial_torsion[i], &out->xray_offset[i],
                         &out->static_plantflex[i], &out->static_rotoff[i]};
        for (size_t k = 0; k < sizeof deg / sizeof deg[0]; k++)
            if (isnan(*deg[k]))
                *deg[k] = 0;
    }
    if (out->gap_fill < 0) /* docs/robustness.md: measured, then chosen */
        out->gap_fill = OFM_GAP_FILL_NONE;
    /* Plug-in Gait's own values are not the OFM's: its calibration (and
     * so its file and PROCESSING) does not carry them */
    out->pig_mode = -1;
    out->kinetics_mode = -1;
    out->force_plates[0] = '\0';
    out->pig_marker_diameter = NAN;
    out->bodymass = out->height = NAN;
    for (int i = 0; i < 2; i++) {
        out->ankle_abadd[i] = out->sole_delta[i] = NAN;
        out->flat_foot[i] = -1;
    }
    out->angle_deg = 0;
}

/* HFplantar of one side in the static trial. */
static int static_hfplantar(ofm_pts *p, int side, const ofm_settings *s,
                            ofm_error *err)
{
    double *hf = ofm_pts_add_side(p, side, "HFplantar", err);
    if (!hf)
        return err ? err->code : OFM_ENOMEM;
    const double *p5m = ofm_pts_side(p, side, "P5M");
    const double *he0 = ofm_pts_side(p, side, "HE0");
    const double *pca = ofm_pts_side(p, side, "PCA");
    const double *mid = ofm_pts_side(p, side, "midCAL");
    const double *toe = ofm_pts_side(p, side, "TOE");
    double xray = s->xray_offset[side];
    const geom_turn turn = geom_turn_of(xray); /* once, not per frame */
    const geom_order zyx = geom_order_parse("zyx");
    for (size_t i = 0; i < p->nframes; i++) {
        double *h = hf + 3 * i;
        /* projection of P5M on the plane (HE0, PCA, midpoint STL/LCA) */
        geom_project_plane(h, p5m + 3 * i, he0 + 3 * i, pca + 3 * i,
                           mid + 3 * i);
        if (s->hindfoot_flat[side] && s->new_hindfoot_flat)
            ofm_v11_flat_hfplantar(h, he0 + 3 * i, pca + 3 * i, mid + 3 * i);
        else if (s->hindfoot_flat[side])
            h[2] = he0[3 * i + 2];
        if (xray != 0) {
            geom_frame f;
            double a[3], b[3], l[3];
            v3_sub(a, h, he0 + 3 * i);
            v3_sub(b, toe + 3 * i, he0 + 3 * i);
            if (geom_frame_build_ord(&f, he0 + 3 * i, a, b, &zyx) != 0) {
                v3_nan(h);
                continue;
            }
            geom_to_local(l, &f, h);
            geom_frame_turn(&f, 1, &turn);
            geom_to_global(h, &f, l);
        }
    }
    return OFM_OK;
}

/* D1M0, D5M0 (UseFloorFF: at P5M's height) and DISTFF. */
static int static_forefoot(ofm_pts *p, int side, const ofm_settings *s,
                           ofm_error *err)
{
    double *d1 = ofm_pts_add_side(p, side, "D1M0", err);
    double *d5 = ofm_pts_add_side(p, side, "D5M0", err);
    double *dist = ofm_pts_add_side(p, side, "DISTFF", err);
    if (!d1 || !d5 || !dist)
        return err ? err->code : OFM_ENOMEM;
    const double *d1m = ofm_pts_side(p, side, "D1M");
    const double *d5m = ofm_pts_side(p, side, "D5M");
    const double *p5m = ofm_pts_side(p, side, "P5M");
    for (size_t i = 0; i < p->nframes; i++) {
        v3_copy(d1 + 3 * i, d1m + 3 * i);
        v3_copy(d5 + 3 * i, d5m + 3 * i);
        if (s->use_floor_ff[side]) {
            d1[3 * i + 2] = p5m[3 * i + 2];
            d5[3 * i + 2] = p5m[3 * i + 2];
        }
        v3_mid(dist + 3 * i, d1m + 3 * i, d5m + 3 * i);
    }
    return OFM_OK;
}

/* Vicon's older plug-in's REPLACE4 (Plugin legacy): the averages over
 * every frame, the heel from the raw HEE, smoothed once (one run). */
static int legacy_averages(ofm_pts *p, int side, ofm_r4_side *r4,
                           ofm_error *err)
{
    ofm_r4_sums sums[3];
    memset(sums, 0, sizeof sums);
    memset(r4, 0, sizeof *r4);
    int rc = ofm_v10_replace4_sums(p, side, sums, p->nframes, 1, err);
    for (int c = 0; rc == OFM_OK && c < 3; c++)
        ofm_replace4_averages(&sums[c], r4->avg[c]);
    memcpy(r4->heel[0], r4->avg[1], sizeof r4->heel[0]);
    r4->heel_passes = 1;
    return rc;
}

static int calibrate_side(ofm_pts *p, ofm_segs *sg, int side,
                          const ofm_settings *s, ofm_calib *cal,
                          ofm_error *err)
{
    int rc;
    ofm_r4_side r4;
    int legacy = s->plugin == OFM_PLUGIN_LEGACY && s->replace4;
    if (legacy && (rc = legacy_averages(p, side, &r4, err)))
        return rc;
    if ((rc = ofm_v10_prepare(p, sg, side, s->replace4, legacy ? &r4 : NULL,
                              err)) ||
        (rc = static_hfplantar(p, side, s, err)) ||
        (rc = static_forefoot(p, side, s, err)))
        return rc;
    for (size_t k = 0; k < ofm_v10_nlocals; k++) {
        const ofm_localdef *d = &ofm_v10_locals[k];
        const double *x = ofm_pts_side(p, side, d->point);
        const geom_frame *f = ofm_segs_side(sg, side, d->frame);
        double sum[3] = {0, 0, 0}, l[3];
        size_t n = 0;
        for (size_t i = 0; x && f && i < p->nframes; i++) {
            geom_to_local(l, &f[i], x + 3 * i);
            if (v3_isnan(l))
                continue;
            v3_add(sum, sum, l);
            n++;
        }
        if (n == 0)
            return ofm_error_set(err, OFM_EMODEL,
                                 "static trial: %c%s cannot be located in its "
                                 "%s frame in any frame",
                                 side ? 'R' : 'L', d->name, d->frame);
        v3_scale(l, sum, 1.0 / (double)n);
        if ((rc = ofm_calib_set_point(cal, side, d->name, d->segment, l, err)))
            return rc;
    }
    /* FootLength: raw HEE to (REPLACE4'd) TOE, averaged */
    const double *hee = ofm_pts_side(p, side, "HEE");
    const double *toe = ofm_pts_side(p, side, "TOE");
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < p->nframes; i++) {
        double d = v3_dist(hee + 3 * i, toe + 3 * i);
        if (!isnan(d)) {
            sum += d;
            n++;
        }
    }
    cal->foot_length[side] = n ? sum / (double)n : NAN;
    if (!(cal->foot_length[side] > 0))
        return ofm_error_set(err, OFM_EMODEL,
                             "static trial: %cHEE and %cTOE never both present, "
                             "foot length unknown",
                             side ? 'R' : 'L', side ? 'R' : 'L');
    char name[32];
    snprintf(name, sizeof name, "%cFootLength", side ? 'R' : 'L');
    return ofm_calib_set_value(cal, name, cal->foot_length[side], err);
}

/* The calibration from the static trial's markers p (the caller's; the
 * virtual points made on the way are added to it). */
static int calibrate_v10(ofm_pts *p, const ofm_settings *s, ofm_calib *cal,
                         ofm_error *err)
{
    ofm_segs sg;
    int rc = OFM_OK, present = 0;
    char missing[2][512] = {"", ""};
    ofm_segs_init(&sg, p->nframes);
    for (int side = 0; side < 2; side++) {
        if (!ofm_side_has(p, side, ofm_v10_static_markers, missing[side],
                          sizeof missing[side]) ||
            !ofm_side_seen(p, side, ofm_v10_static_markers, missing[side],
                           sizeof missing[side]))
            continue; /* that side is not in this trial */
        if ((rc = calibrate_side(p, &sg, side, s, cal, err)))
            goto done;
        cal->side_present[side] = 1;
        present++;
    }
    if (!present)
        rc = ofm_error_set(err, OFM_EMODEL,
                           "static trial: neither foot can be calibrated; "
                           "left lacks %s; right lacks %s",
                           missing[0], missing[1]);
    for (int side = 0; !rc && side < 2; side++)
        if (!cal->side_present[side])
            snprintf(cal->warning, sizeof cal->warning,
                     "static trial: %s foot skipped, it lacks %.440s",
                     side == OFM_LEFT ? "left" : "right", missing[side]);
    /* the Plug-in Gait static offsets travel with the calibration */
    static const char *const offs[] = {"StaticPlantFlex", "StaticRotOff"};
    for (int side = 0; !rc && side < 2; side++)
        for (int k = 0; !rc && k < 2; k++) {
            char name[48];
            double v = k ? s->static_rotoff[side] : s->static_plantflex[side];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', offs[k]);
            rc = ofm_calib_set_value(cal, name, v, err);
        }
done:
    ofm_segs_free(&sg);
    return rc;
}

/* The calibration of the static trial stat, or (stat NULL) of the markers
 * already loaded in pts. */
static int calibrate(const ofm_trial *stat, ofm_pts *pts, const ofm_settings *s,
                     ofm_calib **out, ofm_error *err)
{
    ofm_settings rs;
    if (stat && s && s->gap_fill == OFM_GAP_FILL_RIGID) {
        /* GapFill = rigid (model/gapfill.h): calibrate on a filled copy;
         * the calibration keeps it for the walking trials. (GapFill = auto
         * leaves the static alone: its averages use the frames where their
         * inputs exist.) */
        ofm_trial *filled =
            ofm_gapfill_copy(stat, NULL, OFM_GAPFILL_DEFAULT, err);
        if (!filled)
            return err ? err->code : OFM_ENOMEM;
        ofm_settings t = *s;
        t.gap_fill = 0;
        int rc = ofm_calibrate(filled, &t, out, err);
        ofm_trial_free(filled);
        if (rc == OFM_OK)
            (*out)->settings.gap_fill = OFM_GAP_FILL_RIGID;
        return rc;
    }
    ofm_resolve_settings(&rs, s);
    int rc = ofm_check_lengths(&rs, err);
    if (rc)
        return rc;
    ofm_calib *cal = ofm_calib_new();
    if (!cal)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    cal->version = rs.version;
    cal->settings = rs;
    cal->side_present[0] = cal->side_present[1] = 0;
    if (stat) {
        ofm_pts p;
        ofm_pts_init(&p, stat->nframes);
        rc = ofm_pts_load_trial(&p, stat, err);
        if (rc == OFM_OK)
            rc = calibrate_v10(&p, &rs, cal, err);
        ofm_pts_free(&p);
    } else {
        rc = calibrate_v10(pts, &rs, cal, err);
    }
    if (rc) {
        ofm_calib_free(cal);
        return rc;
    }
    *out = cal;
    return OFM_OK;
}

int ofm_calibrate(const ofm_trial *stat, const ofm_settings *s,
                  ofm_calib **out, ofm_error *err)
{
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_calibrate: no output");
    *out = NULL;
    if (!stat || stat->nframes == 0)
        return ofm_error_set(err, OFM_EMODEL, "static trial has no frames");
    int rc = ofm_trial_check_z_up(stat, err);
    return rc ? rc : calibrate(stat, NULL, s, out, err);
}

/* c's samples, no longer needed, given back when the caller owns c. */
static void drop_samples(ofm_c3d *owned)
{
    if (owned) {
        free(owned->points);
        owned->points = NULL;
    }
}

/* ofm_calibrate_c3d(), freeing owned's samples (owned is c or NULL) once
 * the markers are out of them. */
static int calibrate_c3d(const ofm_c3d *c, ofm_c3d *owned, const char *name,
                         const ofm_settings *s, ofm_calib **out, ofm_error *err)
{
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_calibrate: no output");
    *out = NULL;
    int rc;
    if (c && (rc = ofm_c3d_check_z_up(c, name, err)) != OFM_OK)
        return rc;
    if (c && s && s->gap_fill == OFM_GAP_FILL_RIGID) { /* on a trial */
        ofm_trial *t = NULL;
        if ((rc = ofm_trial_from_c3d(c, name, &t, err)) != OFM_OK)
            return rc;
        drop_samples(owned);
        rc = ofm_calibrate(t, s, out, err);
        ofm_trial_free(t);
    } else {
        /* the markers straight from the C3D's samples: the values
         * ofm_trial_from_c3d gives, bit for bit, without the trial */
        ofm_pts p;
        ofm_pts_init(&p, c ? c->nframes : 0);
        if ((rc = ofm_pts_load_c3d(&p, c, name, 0, err)) != OFM_OK)
            return rc; /* names the file already */
        drop_samples(owned);
        if (p.nframes == 0)
            rc = ofm_error_set(err, OFM_EMODEL, "static trial has no frames");
        else
            rc = calibrate(NULL, &p, s, out, err);
        ofm_pts_free(&p);
    }
    if (rc != OFM_OK && name && err && err->code != OFM_OK)
        ofm_error_prefix(err, "%s: ", name);
    return rc;
}

int ofm_calibrate_c3d(const ofm_c3d *c, const char *name, const ofm_settings *s,
                      ofm_calib **out, ofm_error *err)
{
    return calibrate_c3d(c, NULL, name, s, out, err);
}

int ofm_calibrate_c3d_consume(ofm_c3d *c, const char *name, const ofm_settings *s,
                              ofm_calib **out, ofm_error *err)
{
    return calibrate_c3d(c, c, name, s, out, err);
}
