/*
 * pig.c — Plug-in Gait joint centres and frames (see pig.h). Every formula
 * follows the BodyBuilder model Vicon's OFM plug-in runs; trigonometry is
 * in degrees there and so here.
 */
#include "model/pig.h"
#include "util/detmath.h"

#include <math.h>
#include <stdio.h>

static int need(double v, const char *name, ofm_error *err)
{
    if (isnan(v))
        return ofm_error_set(err, OFM_EMODEL,
                             "%s is missing: set PROCESSING:%s in the C3D, "
                             "subject_params.%s in --settings, or --set "
                             "%s=VALUE",
                             name, name, name, name);
    /* every value needed here is a length: 0 or less is impossible */
    if (!(v > 0))
        return ofm_error_set(err, OFM_EMODEL,
                             "%s is %g, not a positive length: set "
                             "PROCESSING:%s in the C3D, subject_params.%s in "
                             "--settings, or --set %s=VALUE",
                             name, v, name, name, name);
    return OFM_OK;
}

/* The refusal of value v of name, which is not `what`. */
static int impossible(ofm_error *err, const char *name, double v, const char *what)
{
    return ofm_error_set(err, OFM_EMODEL,
                         "%s is %g, not %s: set PROCESSING:%s in the C3D, subject_params.%s "
                         "in --settings, or --set %s=VALUE",
                         name, v, what, name, name, name);
}

int ofm_check_lengths(const ofm_settings *s, ofm_error *err)
{
    /* the rule is the settings readers' (ofm_settings_impossible), and
     * the angles' (ofm_settings_impossible_angle) */
    double v;
    const char *name = ofm_settings_impossible(s, &v);
    if (name)
        return impossible(err, name, v, "a length in mm (0 to 5000)");
    name = ofm_settings_impossible_angle(s, &v);
    if (name)
        return impossible(err, name, v, "an angle (-360 to 360, in degrees or radians as given)");
    return OFM_OK;
}

int ofm_settings_check_subject(const ofm_settings *s, ofm_error *err)
{
    ofm_pig_params p;
    return ofm_pig_params_from_settings(&p, s, err);
}

static double or0(double v)
{
    return isnan(v) ? 0.0 : v;
}

int ofm_pig_params_from_settings(ofm_pig_params *p, const ofm_settings *s,
                                 ofm_error *err)
{
    int rc;
    if ((rc = need(s->marker_diameter, "MarkerDiameter", err)) ||
        (rc = need(s->leg_length[0], "LLegLength", err)) ||
        (rc = need(s->leg_length[1], "RLegLength", err)) ||
        (rc = need(s->knee_width[0], "LKneeWidth", err)) ||
        (rc = need(s->knee_width[1], "RKneeWidth", err)) ||
        (rc = need(s->ankle_width[0], "LAnkleWidth", err)) ||
        (rc = need(s->ankle_width[1], "RAnkleWidth", err)))
        return rc;
    p->marker_diameter = s->marker_diameter;
    p->inter_asis = s->inter_asis_distance;
    /* one leg length for both sides, as the openOFM anchor does (the
     * BodyBuilder file hard-codes it; Plug-in Gait uses the mean) */
    p->leg_length = (s->leg_length[0] + s->leg_length[1]) / 2;
    double l = or0(s->asis_troch_distance[0]), r = or0(s->asis_troch_distance[1]);
    if (l + r == 0) {
        p->asis_troc[0] = p->asis_troc[1] = 0.1288 * p->leg_length - 48.56;
    } else {
        p->asis_troc[0] = l;
        p->asis_troc[1] = r;
    }
    p->knee_offset =
        (s->marker_diameter + (s->knee_width[0] + s->knee_width[1]) / 2) / 2;
    p->ankle_offset =
        (s->marker_diameter + (s->ankle_width[0] + s->ankle_width[1]) / 2) / 2;
    for (int i = 0; i < 2; i++) {
        p->thigh_rotation[i] = or0(s->thigh_rotation[i]);
        p->shank_rotation[i] = or0(s->shank_rotation[i]);
        /* Vicon's Plug-in Gait stores its static offsets in radians */
        p->static_plantflex[i] = or0(s->static_plantflex[i]) * GEOM_DEG;
        p->static_rotoff[i] = or0(s->static_rotoff[i]) * GEOM_DEG;
    }
    return OFM_OK;
}

int ofm_pig_pelvis(ofm_pts *pts, ofm_segs *segs, const ofm_pig_params *pp,
                   ofm_error *err)
{
    const double *lasi = ofm_pts_get(pts, "LASI");
    const double *rasi = ofm_pts_get(pts, "RASI");
    const double *lpsi = ofm_pts_get(pts, "LPSI");
    const double *rpsi = ofm_pts_get(pts, "RPSI");
    const double *sacr0 = ofm_pts_get(pts, "SACR");
    if (!lasi || !rasi || (!sacr0 && (!lpsi || !rpsi)))
        return OFM_OK;
    size_t n = pts->nframes;
    /* copy SACR first: ofm_pts_add would reset an existing trajectory */
    double *pel0 = ofm_pts_add(pts, "PEL0", err);
    double *sacr = ofm_pts_add(pts, "PiGSACR", err);
    double *hjc[2] = {ofm_pts_add(pts, "LHJC", err),
                      ofm_pts_add(pts, "RHJC", err)};
    geom_frame *pel = ofm_segs_add_side(segs, 0, "@Pelvis", err);
    if (!pel0 || !sacr || !hjc[0] || !hjc[1] || !pel)
        return err ? err->code : OFM_ENOMEM;
    lasi = ofm_pts_get(pts, "LASI");
    rasi = ofm_pts_get(pts, "RASI");
    lpsi = ofm_pts_get(pts, "LPSI");
    rpsi = ofm_pts_get(pts, "RPSI");
    sacr0 = ofm_pts_get(pts, "SACR");

    double C = pp->leg_length * 0.115 - 15.3;
    double mm = pp->marker_diameter / 2;
    double cb = dm_cos(18 * GEOM_RAD), sb = dm_sin(18 * GEOM_RAD);
    double ct = dm_cos(28.4 * GEOM_RAD), st = dm_sin(28.4 * GEOM_RAD);
    const geom_order yzx = geom_order_parse("yzx");
    for (size_t i = 0; i < n; i++) {
        double *s = sacr + 3 * i, a[3], b[3];
        /* SACR = (LPSI + RPSI)/2 ? SACR */
        if (lpsi && rpsi && !v3_isnan(lpsi + 3 * i) && !v3_isnan(rpsi + 3 * i))
            v3_mid(s, lpsi + 3 * i, rpsi + 3 * i);
        else if (sacr0)
            v3_copy(s, sacr0 + 3 * i);
        v3_mid(pel0 + 3 * i, lasi + 3 * i, rasi + 3 * i);
        v3_sub(a, lasi + 3 * i, rasi + 3 * i);
        v3_sub(b, pel0 + 3 * i, s);
        geom_frame_build_ord(&pel[i], pel0 + 3 * i, a, b, &yzx);
        double aa = (pp->inter_asis > 0 ? pp->inter_asis
                                        : v3_dist(lasi + 3 * i, rasi + 3 * i)) / 2;
        for (int side = 0; side < 2; side++) {
            /* Davis et al.: y is +aa - C sin(theta) on the left, mirrored */
            double sy = side == OFM_LEFT ? 1 : -1;
            double l[3] = {C * ct * sb - (pp->asis_troc[side] + mm) * cb,
                           sy * (aa - C * st),
                           -C * ct * cb - (pp->asis_troc[side] + mm) * sb};
            geom_to_global(hjc[side] + 3 * i, &pel[i], l);
        }
    }
    return OFM_OK;
}

double ofm_pig_wand_rotation(const double jc[3], const double m[3],
                             const double w[3], double offset, double psi)
{
    geom_frame t;
    double a[3], b[3], l[3];
    if (psi == 0)
        return 0;
    v3_sub(a, m, jc);
    v3_sub(b, w, m);
    static const geom_order zxy = {{2, 0, 1}, 1};
    if (geom_frame_build_ord(&t, jc, a, b, &zxy) != 0)
        return NAN;
    geom_to_local(l, &t, w);
    double wy = l[1], wz = l[2];
    double thi = dm_asin(offset / v3_dist(jc, m));
    double ps = psi * GEOM_RAD;
    /* each sine and cosine once (the functions are pure: the same bits) */
    double sps = dm_sin(ps), cps = dm_cos(ps), sth = dm_sin(thi), cth = dm_cos(thi);
    double qa = wy * wy;
    double qb = 2 * cps * sps * sth * wy * wz;
    double qc = sps * sps * (sth * sth * wz * wz - cth * cth * wy * wy);
    double disc = sqrt(qb * qb - 4 * qa * qc);
    double tp = dm_asin((-qb + disc) / (2 * qa)) * GEOM_DEG;
    double tm = dm_asin((-qb - disc) / (2 * qa)) * GEOM_DEG;
    /* the solution with the sign opposite to psi, negated */
    return (tp * psi > 0) ? -tm : -tp;
}

/* Rotate a wand marker about the line of a frame: local coordinates in
 * [o, j - o, (w - o) * sgn, zxy], frame turned about z by rot, back. */
static void rotate_wand(double out[3], const double o[3], const double j[3],
                        const double w[3], int mirror_plane, double rot)
{
    geom_frame f;
    double a[3], b[3], l[3];
    v3_sub(a, j, o);
    if (mirror_plane)
        v3_sub(b, o, w);
    else
        v3_sub(b, w, o);
    static const geom_order zxy = {{2, 0, 1}, 1};
    if (geom_frame_build_ord(&f, o, a, b, &zxy) != 0) {
        v3_nan(out);
        return;
    }
    geom_to_local(l, &f, w);
    if (rot != 0)
        geom_frame_rotate(&f, 2, rot);
    geom_to_global(out, &f, l);
}

int ofm_pig_leg(ofm_pts *pts, ofm_segs *segs, int side,
                const ofm_pig_params *pp, ofm_error *err)
{
    if (!ofm_pts_side(pts, side, "HJC") || !ofm_pts_side(pts, side, "KNE") ||
        !ofm_pts_side(pts, side, "THI") || !ofm_pts_side(pts, side, "ANK") ||
        !ofm_pts_side(pts, side, "TIB"))
        return OFM_OK;
    double *thr = ofm_pts_add_side(pts, side, "THR", err);
    double *kjc = ofm_pts_add_side(pts, side, "KJC", err);
    double *tir = ofm_pts_add_side(pts, side, "TIR", err);
    double *ajc = ofm_pts_add_side(pts, side, "PiGAJC", err);
    geom_frame *fem = ofm_segs_add_side(segs, side, "Femur", err);
    geom_frame *tib = ofm_segs_add_side(segs, side, "Tibia", err);
    if (!thr || !kjc || !tir || !ajc || !fem || !tib)
        return err ? err->code : OFM_ENOMEM;
    const double *hjc = ofm_pts_side(pts, side, "HJC");
    const double *kne = ofm_pts_side(pts, side, "KNE");
    const double *thi = ofm_pts_side(pts, side, "THI");
    const double *ank = ofm_pts_side(pts, side, "ANK");
    const double *tibm = ofm_pts_side(pts, side, "TIB");
    const double *toe = ofm_pts_side(pts, side, "TOE");
    geom_frame *foot = NULL;
    if (toe && !(foot = ofm_segs_add_side(segs, side, "Foot", err)))
        return err ? err->code : OFM_ENOMEM;
    int right = side == OFM_RIGHT;
    double sgn = right ? 1 : -1;
    const geom_order zxy = geom_order_parse("zxy"), zyx = geom_order_parse("zyx");
    /* the foot's static offsets: cosine and sine once, not per frame */
    const geom_turn plantflex = geom_turn_of(-pp->static_plantflex[side]),
                    rotoff = geom_turn_of(sgn * pp->static_rotoff[side]);
    for (size_t i = 0; i < pts->nframes; i++) {
        const double *H = hjc + 3 * i, *K = kne + 3 * i, *T = thi + 3 * i;
        const double *A = ank + 3 * i, *B = tibm + 3 * i;
        double *R = thr + 3 * i, *KJ = kjc + 3 * i, *TR = tir + 3 * i;
        double *AJ = ajc + 3 * i, a[3], b[3];
        /* femur: thigh wand rotated about KNE-HJC (right frame uses
         * KNE-THI, left THI-KNE; the rotation is mirrored too) */
        double frot = ofm_pig_wand_rotation(H, K, T, pp->knee_offset,
                                            pp->thigh_rotation[side]);
        rotate_wand(R, K, H, T, right, sgn * frot);
        geom_chord(KJ, pp->knee_offset, K, H, R);
        v3_sub(a, H, KJ);
        if (right)
            v3_sub(b, KJ, R);
        else
            v3_sub(b, R, KJ);
        geom_frame_build_ord(&fem[i], KJ, a, b, &zxy);
        /* tibia: the shank frame uses TIB-ANK on both sides */
        double trot = ofm_pig_wand_rotation(KJ, A, B, pp->ankle_offset,
                                            pp->shank_rotation[side]);
        rotate_wand(TR, A, KJ, B, 0, sgn * trot);
        geom_chord(AJ, pp->ankle_offset, A, KJ, TR);
        v3_sub(a, KJ, AJ);
        if (right)
            v3_sub(b, AJ, TR);
        else
            v3_sub(b, TR, AJ);
        geom_frame_build_ord(&tib[i], AJ, a, b, &zxy);
        if (foot) {
            /* Foot = [AJC, AJC-TOE, AJC-KJC, zyx] + static offsets */
            geom_frame *f = &foot[i];
            v3_sub(a, AJ, toe + 3 * i);
            v3_sub(b, AJ, KJ);
            if (geom_frame_build_ord(f, AJ, a, b, &zyx) == 0) {
                geom_frame_turn(f, 1, &plantflex);
                geom_frame_turn(f, 0, &rotoff);
            }
        }
    }
    return OFM_OK;
}
