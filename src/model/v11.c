/*
 * v11.c — OFM version 1.1 ("as described", openOFM paper section 3.2) and
 * the v1.1 changes one at a time on v1.0 (see v11.h). Version 1.1 runs
 * through the v1.0 pipeline of ofm_static.c / ofm_dynamic.c with REPLACE4
 * off, no Plug-in Gait, and the tables and hooks below; docs/model-v1.1.md
 * derives every row from the paper's Tables 5-7 and the openOFM code.
 */
#include "model/v11.h"
#include "util/detmath.h"

#include <math.h>
#include <string.h>

/* ---- frames --------------------------------------------------------------
 * [origin, line from -> to, plane from -> to (right side), order] in the
 * BodyBuilder semantics of geom_frame_build (second axis = unit(b x
 * first)). Left sides reverse the plane vector where `mirror` is set. */

/* Table 5/6, v1.1: a1 = j (tibia), i (hindfoot), i (forefoot), j (hallux) */
static const ofm_segdef v11_segs[] = {
    /* y to the knee, x = (MMA - ANK) x y: anterior; z lateral (right) */
    {"Tibia", "TJA", "TJA", "TJK", "ANK", "MMA", "yxz", 1},
    /* x to HFplantar, z = x x (PCA - HEE): right, y up */
    {"HindFoot", "HE0", "HE0", "HFplantar", "PCA", "HE0", "xzy", 0},
    /* x proxFF -> projTOE, y = (D5M0 - D1M0) x x: up (right side) */
    {"ForeFoot", "TOE0", "PROXFF", "TOE0", "D1M0", "D5M0", "xyz", 1},
};
/* whole foot (openOFM's WFTBA; not in the paper): openOFM builds it with
 * create_lcs(HEE, TOE - HEE, TIB2, 'xzy') where TIB2 is the point 1 mm up
 * the tibia's y axis from AnkleJC — a position used as a vector, so the
 * frame's z is unit(x x TIB2) and depends on where the lab origin is
 * (docs/model-v1.1.md). Reproduced for agreement, with the plane vector
 * LabOrigin -> TIB2 reversed for BodyBuilder's (plane x first). */
static const ofm_segdef v11_wholefoot = {"WholeFoot", "HE0", "HE0", "TOE",
                                         "TIB2", "@LabOrigin", "xzy", 0};
/* hallux long axis y; x = (forefoot z) x y (new) or (D5M0 - D1M0) x y */
static const ofm_segdef v11_hallux_new = {"Hallux", "D1M0", "D1M0", "HLX",
                                          "D1M0", "HXref", "yxz", 0};
static const ofm_segdef v11_hallux_old = {"Hallux", "D1M0", "D1M0", "HLX",
                                          "D1M0", "D5M0", "yxz", 1};
/* the same changes in v1.0's axis labels */
static const ofm_segdef v10_single_tibia = {"TibiaLab", "TJA", "TJA", "TJK",
                                            "ANK", "MMA", "zxy", 1};
static const ofm_segdef v10_hallux_new = {"Hallux", "D1M0", "D1M0", "HLX",
                                          "D1M0", "HXref", "zxy", 0};

/* ---- angles --------------------------------------------------------------
 * v1.1 raw = Cardan angles of P^T C: zyx (about the parent's z = medio-
 * lateral, the floating axis, the child's x = long axis of the foot
 * segment); TIBA zxy of the lab (x forward, y up, z right). Output signs
 * follow openOFM v1.1: left coronal and transverse negated; TIBA X is the
 * forward inclination; the hallux's coronal (Z) is 0 with the new hallux.
 */
#define L23 {1, -1, -1}
const ofm_angledef ofm_v11_angles[] = {
    {"TIBA", "@LAB", "Tibia", {0, 1, 2}, {-1, 1, 1}, L23, {0, 0, 0},
     OFM_ANG_ZXY | OFM_ANG_LAB11},
    {"HFTBA", "Tibia", "HindFoot", {0, 1, 2}, {1, 1, 1}, L23, {0, 0, 0}, OFM_ANG_ZYX},
    {"FFTBA", "Tibia", "ForeFoot", {0, 1, 2}, {1, 1, 1}, L23, {0, 0, 0}, OFM_ANG_ZYX},
    {"FFHFA", "HindFoot", "ForeFoot", {0, 1, 2}, {1, 1, 1}, L23, {0, 0, 0}, OFM_ANG_ZYX},
    {"HXFFA", "ForeFoot", "Hallux", {0, 1, 2}, {1, 1, -1}, {1, -1, -1}, {0, 0, 0},
     OFM_ANG_ZYX | OFM_ANG_HALLUX11},
    /* openOFM flips no WFTBA component on the left, and its arcsines fold
     * the angles into [-90, 90] (this frame does turn past 90) */
    {"WFTBA", "Tibia", "WholeFoot", {0, 1, 2}, {1, 1, 1}, {1, 1, 1}, {0, 0, 0},
     OFM_ANG_ZYX | OFM_ANG_FOLD90},
};
#undef L23
const size_t ofm_v11_nangles = sizeof ofm_v11_angles / sizeof ofm_v11_angles[0];

/* modeled markers: origins and 50 mm along each v1.1 axis */
const ofm_markerdef ofm_v11_markers[] = {
    {"AJC", "TJA", NULL, 0, 0},
    {"TIB0", "TJA", NULL, 0, 0},
    {"TIB1", "TJA", "Tibia", 0, 50},
    {"TIB2", "TJA", "Tibia", 1, 50},
    {"TIB3", "TJA", "Tibia", 2, 50},
    {"HDF0", "HE0", NULL, 0, 0},
    {"HDF1", "HE0", "HindFoot", 0, 50},
    {"HDF2", "HE0", "HindFoot", 1, 50},
    {"HDF3", "HE0", "HindFoot", 2, 50},
    {"FOF0", "TOE0", NULL, 0, 0},
    {"FOF1", "TOE0", "ForeFoot", 0, 50},
    {"FOF2", "TOE0", "ForeFoot", 1, 50},
    {"FOF3", "TOE0", "ForeFoot", 2, 50},
    {"PROXFF", "PROXFF", NULL, 0, 0},
    {"D1M0", "D1M0", NULL, 0, 0},
    {"HLX0", "D1M0", NULL, 0, 0},
    {"HLX1", "D1M0", "Hallux", 0, 50},
    {"HLX2", "D1M0", "Hallux", 1, 50},
    {"HLX3", "D1M0", "Hallux", 2, 50},
};
const size_t ofm_v11_nmarkers = sizeof ofm_v11_markers / sizeof ofm_v11_markers[0];

/* ---- static --------------------------------------------------------- */

void ofm_v11_flat_hfplantar(double out[3], const double he0[3],
                            const double pca[3], const double midcal[3])
{
    double a[3], b[3], n[3];
    v3_sub(a, midcal, he0);
    v3_unit(a, a);
    v3_sub(b, pca, he0);
    v3_cross(n, b, a);
    v3_unit(n, n);
    /* n x Z: horizontal, in the mid-sagittal plane, pointing forwards
     * (PCA is above HEE, midCAL in front of it, for either foot) */
    v3_set(out, he0[0] + n[1], he0[1] - n[0], he0[2]);
    if (v3_isnan(n))
        v3_nan(out);
}

/* ---- dynamic -------------------------------------------------------- */

/* dst = the trial's marker `given` when single_tibia and it exists, else
 * `fallback`; frame by frame, no mixing of the two. */
static int tibia_end(ofm_pts *p, int side, const char *dst, const char *given,
                     const char *fallback, int single, ofm_error *err)
{
    const double *src = single ? ofm_pts_side(p, side, given) : NULL;
    if (!src)
        src = ofm_pts_side(p, side, fallback);
    if (!src)
        return OFM_OK; /* no tibia on this side: the rows are skipped */
    double *x = ofm_pts_add_side(p, side, dst, err);
    if (!x)
        return err ? err->code : OFM_ENOMEM;
    src = single ? ofm_pts_side(p, side, given) : NULL;
    if (!src)
        src = ofm_pts_side(p, side, fallback);
    memcpy(x, src, p->nframes * 3 * sizeof *x);
    return OFM_OK;
}

int ofm_v11_tibia_points(ofm_pts *p, int side, const ofm_settings *s,
                         ofm_error *err)
{
    int rc;
    if ((rc = tibia_end(p, side, "TJA", "AnkleJC", "midMAL", s->single_tibia, err)) ||
        (rc = tibia_end(p, side, "TJK", "KneeJC", "PROT", s->single_tibia, err)))
        return rc;
    return OFM_OK;
}

int ofm_v11_pelvis_points(ofm_pts *p, ofm_error *err)
{
    const double *la = ofm_pts_get(p, "LASI"), *ra = ofm_pts_get(p, "RASI");
    const double *lp = ofm_pts_get(p, "LPSI"), *rp = ofm_pts_get(p, "RPSI");
    const double *sa = ofm_pts_get(p, "SACR");
    if (!la || !ra || (!sa && (!lp || !rp)) || ofm_pts_get(p, "PEL0"))
        return OFM_OK;
    double *pel0 = ofm_pts_add(p, "PEL0", err);
    double *sacr = pel0 ? ofm_pts_add(p, "PiGSACR", err) : NULL;
    if (!pel0 || !sacr)
        return err ? err->code : OFM_ENOMEM;
    la = ofm_pts_get(p, "LASI");
    ra = ofm_pts_get(p, "RASI");
    lp = ofm_pts_get(p, "LPSI");
    rp = ofm_pts_get(p, "RPSI");
    sa = ofm_pts_get(p, "SACR");
    for (size_t i = 0; i < p->nframes; i++) {
        v3_mid(pel0 + 3 * i, la + 3 * i, ra + 3 * i);
        if (lp && rp && !v3_isnan(lp + 3 * i) && !v3_isnan(rp + 3 * i))
            v3_mid(sacr + 3 * i, lp + 3 * i, rp + 3 * i);
        else if (sa)
            v3_copy(sacr + 3 * i, sa + 3 * i);
    }
    return OFM_OK;
}

/* HXref = D1M0 + axis `axis` of the forefoot frame: the hallux plane
 * vector of the new hallux definition. */
static int hallux_ref(ofm_pts *p, ofm_segs *s, int side, int axis,
                      ofm_error *err)
{
    const geom_frame *ff = ofm_segs_side(s, side, "ForeFoot");
    const double *d1 = ofm_pts_side(p, side, "D1M0");
    if (!ff || !d1)
        return OFM_OK;
    double *x = ofm_pts_add_side(p, side, "HXref", err);
    if (!x)
        return err ? err->code : OFM_ENOMEM;
    d1 = ofm_pts_side(p, side, "D1M0");
    for (size_t i = 0; i < p->nframes; i++)
        v3_add(x + 3 * i, d1 + 3 * i, ff[i].ax[axis]);
    return OFM_OK;
}

/* TIB2 = TJA + y(Tibia) and the lab origin, for openOFM's whole foot. */
static int wholefoot_points(ofm_pts *p, ofm_segs *s, int side, ofm_error *err)
{
    const geom_frame *tb = ofm_segs_side(s, side, "Tibia");
    if (!tb || !ofm_pts_side(p, side, "TJA"))
        return OFM_OK;
    double *t2 = ofm_pts_add_side(p, side, "TIB2", err);
    if (!t2)
        return err ? err->code : OFM_ENOMEM;
    const double *tja = ofm_pts_side(p, side, "TJA");
    for (size_t i = 0; i < p->nframes; i++)
        v3_add(t2 + 3 * i, tja + 3 * i, tb[i].ax[1]);
    if (!ofm_pts_get(p, "LabOrigin")) {
        double *o = ofm_pts_add(p, "LabOrigin", err);
        if (!o)
            return err ? err->code : OFM_ENOMEM;
        for (size_t i = 0; i < 3 * p->nframes; i++)
            o[i] = 0;
    }
    return OFM_OK;
}

int ofm_v11_anatomical(ofm_pts *p, ofm_segs *s, int side,
                       const ofm_settings *set, ofm_error *err)
{
    int rc;
    if (set->version == OFM_V1_1) {
        if ((rc = ofm_build_segments(p, s, side, v11_segs,
                                     sizeof v11_segs / sizeof v11_segs[0], err)))
            return rc;
        if ((rc = wholefoot_points(p, s, side, err)) ||
            (rc = ofm_build_segments(p, s, side, &v11_wholefoot, 1, err)))
            return rc;
        if (!set->new_hallux)
            return ofm_build_segments(p, s, side, &v11_hallux_old, 1, err);
        if ((rc = hallux_ref(p, s, side, 2, err)))
            return rc;
        return ofm_build_segments(p, s, side, &v11_hallux_new, 1, err);
    }
    for (size_t k = 0; k < ofm_v10_nanatomical; k++) {
        const ofm_segdef *d = &ofm_v10_anatomical[k];
        if (set->single_tibia && strcmp(d->name, "TibiaLab") == 0)
            d = &v10_single_tibia;
        if (set->new_hallux && strcmp(d->name, "Hallux") == 0) {
            /* v1.0 forefoot y is its medio-lateral axis */
            if ((rc = hallux_ref(p, s, side, 1, err)))
                return rc;
            d = &v10_hallux_new;
        }
        if ((rc = ofm_build_segments(p, s, side, d, 1, err)))
            return rc;
    }
    return OFM_OK;
}

const ofm_angledef *ofm_v11_angle_table(const ofm_settings *s, size_t *n)
{
    if (s->version == OFM_V1_1) {
        *n = ofm_v11_nangles;
        return ofm_v11_angles;
    }
    *n = ofm_v10_nangles;
    return ofm_v10_angles;
}

const ofm_markerdef *ofm_v11_marker_table(const ofm_settings *s, size_t *n)
{
    if (s->version == OFM_V1_1) {
        *n = ofm_v11_nmarkers;
        return ofm_v11_markers;
    }
    *n = ofm_v10_nmarkers;
    return ofm_v10_markers;
}

const char *ofm_v11_parent(const ofm_angledef *d, const ofm_settings *s)
{
    if (s->version != OFM_V1_1 && s->single_tibia == 1 &&
        strcmp(d->parent, "Tibia") == 0 &&
        (strcmp(d->name, "HFTBA") == 0 || strcmp(d->name, "FFTBA") == 0))
        return "TibiaLab";
    return d->parent;
}

void ofm_v11_raw_angles(double out[3], const ofm_angledef *d,
                        const geom_frame *p, const geom_frame *c)
{
    if (!(d->flags & (OFM_ANG_ZYX | OFM_ANG_ZXY))) {
        ofm_bb_angles(out, p, c);
        return;
    }
    geom_frame pp = *p, cc = *c;
    if (d->flags & OFM_ANG_LAB11) {
        /* v1.0 lab (x forward, y left, z up) -> (x forward, y up, z right) */
        v3_copy(pp.ax[1], p->ax[2]);
        v3_scale(pp.ax[2], p->ax[1], -1);
    }
    if (d->flags & OFM_ANG_HALLUX11) {
        /* hallux (x up, y along the hallux, z) -> (y, x, -z): the identity
         * relative to the forefoot in neutral, still right-handed */
        v3_copy(cc.ax[0], c->ax[1]);
        v3_copy(cc.ax[1], c->ax[0]);
        v3_scale(cc.ax[2], c->ax[2], -1);
    }
    double m[3][3];
    geom_relative(m, &pp, &cc);
    geom_cardan(out, m, (d->flags & OFM_ANG_ZYX) ? "zyx" : "zxy");
    if (d->flags & OFM_ANG_FOLD90)
        for (int k = 0; k < 3; k++)
            out[k] = dm_asin(dm_sin(out[k] * GEOM_RAD)) * GEOM_DEG;
}

void ofm_v11_raw_angles_n(double (*out)[3], const ofm_angledef *d,
                          const geom_frame *p, size_t ps, const geom_frame *c,
                          size_t cs, size_t n)
{
    if (!(d->flags & (OFM_ANG_ZYX | OFM_ANG_ZXY))) {
        geom_bb_angles_n(out, p, ps, c, cs, n); /* = ofm_bb_angles */
        return;
    }
    for (size_t i = 0; i < n; i++)
        ofm_v11_raw_angles(out[i], d, &p[i * ps], &c[i * cs]);
}
