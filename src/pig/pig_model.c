/*
 * pig_model.c — Plug-in Gait's lower body, one frame at a time (see
 * pig_frames.h): the pelvis, Davis hip joint centres, the knee and ankle
 * joint centres by the chord with thigh/shank rotation and AnkleAbAdd, the
 * femur, the two tibiae, the uncorrected and corrected foot; and the
 * progression frame.
 *
 * Every step is docs/model-pig.md's; no libm trigonometry (the angles'
 * cosines and sines are taken once, in pig_params_make, by detmath).
 */
#include "pig/pig_frames.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const NAMES[PIG_NMARKERS] = {
    "LASI", "RASI", "LPSI", "RPSI", "SACR",
    "LTHI", "LKNE", "LTIB", "LANK", "LHEE", "LTOE",
    "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE"};

const char *pig_marker_name(int k)
{
    return k >= 0 && k < PIG_NMARKERS ? NAMES[k] : NULL;
}

/* The marker's sample, or NULL when absent or missing in this frame. */
static const double *valid(const pig_frame_in *in, int k)
{
    const double *p = in->m[k];
    return p && !v3_isnan(p) ? p : NULL;
}

static void frame_nan(geom_frame *f)
{
    geom_frame_nan(f);
}

/* A frame from its origin and its x and z axes (unit, orthogonal): y = z x x. */
static void frame_xz(geom_frame *f, const double o[3], const double x[3],
                     const double z[3])
{
    v3_copy(f->o, o);
    v3_copy(f->ax[0], x);
    v3_copy(f->ax[2], z);
    v3_cross(f->ax[1], z, x);
}

/* ---- pelvis and hips ---------------------------------------------------- */

static void pelvis(const pig_params *pp, const pig_frame_in *in, pig_frame_out *o)
{
    const double *la = valid(in, PIG_LASI), *ra = valid(in, PIG_RASI);
    const double *sa = valid(in, PIG_SACR), *lp = valid(in, PIG_LPSI),
                 *rp = valid(in, PIG_RPSI);
    double back[3], org[3], y[3], x[3], z[3], d[3];
    frame_nan(&o->pelvis);
    v3_nan(o->hjc[0]);
    v3_nan(o->hjc[1]);
    if (!la || !ra)
        return;
    if (pp->use_sacr) {
        if (!sa)
            return;
        v3_copy(back, sa);
    } else {
        if (!lp || !rp)
            return;
        v3_mid(back, lp, rp);
    }
    v3_mid(org, la, ra);
    v3_sub(d, la, ra);
    v3_unit(y, d);
    v3_sub(d, org, back);
    v3_axpy(d, d, -v3_dot(d, y), y); /* the part normal to y */
    v3_unit(x, d);
    v3_cross(z, x, y);
    if (v3_isnan(x) || v3_isnan(y))
        return;
    v3_copy(o->pelvis.o, org);
    v3_copy(o->pelvis.ax[0], x);
    v3_copy(o->pelvis.ax[1], y);
    v3_copy(o->pelvis.ax[2], z);
    for (int s = 0; s < 2; s++)
        geom_to_global(o->hjc[s], &o->pelvis, pp->hjc[s]);
}

/* ---- the chord ---------------------------------------------------------- */

/* The joint centre C with |C - J| = d and a right angle J-C-P (C on the
 * circle of diameter JP), placed so that, looking along C -> P, the wand W
 * appears turned by the signed angle phi (cosine cp, sine sp; right-handed
 * about C -> P) from the direction C -> J. phi = 0 is the plain chord: C in
 * the plane (J, P, W), on the side of the line J-P away from W.
 *
 * With u = unit(P - J), L = |P - J|, m = sqrt(L^2 - d^2), w = W - J split
 * into w_u = w.u and its part q e1 normal to u, e2 = u x e1, the circle is
 * C = J + (d^2/L) u + (d m/L) (x e1 - y e2), x^2 + y^2 = 1, and the
 * condition is linear in (x, y): q cp y - (m/L) q sp x = sp d (w_u/L - 1);
 * of its two solutions the one with W on the side phi names. */
static void chord(double C[3], const double J[3], const double P[3],
                  const double W[3], double d, double cp, double sp)
{
    double u[3], w[3], e1[3], e2[3];
    v3_sub(u, P, J);
    double L = v3_norm(u);
    v3_nan(C);
    if (!(L > d) || !(d > 0))
        return; /* no right angle possible */
    v3_scale(u, u, 1.0 / L);
    v3_sub(w, W, J);
    double wu = v3_dot(w, u);
    v3_axpy(e1, w, -wu, u);
    double q = v3_norm(e1);
    if (!(q > 0))
        return; /* the wand on the joint line: no plane */
    v3_scale(e1, e1, 1.0 / q);
    v3_cross(e2, u, e1);
    double m = sqrt((L - d) * (L + d));
    double x, y;
    if (sp == 0) {
        x = -1;
        y = 0;
    } else {
        double A = q * cp, B = -(m / L) * q * sp, K = sp * d * (wu / L - 1);
        double R2 = A * A + B * B, h2 = 1 - K * K / R2;
        if (!(h2 >= 0))
            return; /* no such turn of the wand */
        double h = sqrt(h2 * R2) / R2; /* sqrt(1 - K^2/R^2) / R */
        double x0 = K * B / R2, y0 = K * A / R2;
        /* the two solutions; keep the one with W at +phi, not phi + 180 */
        double xa = x0 + h * A, ya = y0 - h * B;
        double side = cp * (d - (d / L) * wu - (m / L) * q * xa) - sp * q * ya;
        if (side > 0) {
            x = xa;
            y = ya;
        } else {
            x = x0 - h * A;
            y = y0 + h * B;
        }
    }
    double a = d * d / L, r = d * m / L;
    for (int k = 0; k < 3; k++)
        C[k] = J[k] + a * u[k] + r * (x * e1[k] - y * e2[k]);
}

/* ---- legs ---------------------------------------------------------------- */

static void leg_nan(pig_frame_out *o, int s)
{
    v3_nan(o->kjc[s]);
    v3_nan(o->ajc[s]);
    frame_nan(&o->femur[s]);
    frame_nan(&o->tib_dist[s]);
    frame_nan(&o->tib_prox[s]);
    frame_nan(&o->foot_unc[s]);
    frame_nan(&o->foot[s]);
}

/* x of a leg segment: the normal of the plane of its axis z and the
 * lateral marker line v (from the proximal joint or the joint centre to
 * the lateral marker), pointing forward on both sides. */
static void leg_x(double x[3], const double z[3], const double v[3], int right)
{
    double t[3];
    if (right)
        v3_cross(t, z, v);
    else
        v3_cross(t, v, z);
    v3_unit(x, t);
}

/* The uncorrected foot: origin TOE, z = unit(AJC - TOE), x = unit(y_tib x z). */
static int foot_uncorrected(geom_frame *f, const double ajc[3], const double toe[3],
                            const double ytib[3])
{
    double z[3], x[3], d[3];
    v3_sub(d, ajc, toe);
    v3_unit(z, d);
    v3_cross(d, ytib, z);
    v3_unit(x, d);
    if (v3_isnan(x) || v3_isnan(z)) {
        frame_nan(f);
        return -1;
    }
    frame_xz(f, toe, x, z);
    return 0;
}

/* The static trial's corrected foot: z = unit(HEE - TOE) (flat foot: the
 * heel at the toe's height + SoleDelta), x = unit(y_tib x z). */
static void foot_static(geom_frame *f, const double hee[3], const double toe[3],
                        const double ytib[3], int flat, double sole_delta)
{
    double z[3], x[3], d[3], h[3];
    v3_copy(h, hee);
    if (flat)
        h[2] = toe[2] + sole_delta;
    v3_sub(d, h, toe);
    v3_unit(z, d);
    v3_cross(d, ytib, z);
    v3_unit(x, d);
    if (v3_isnan(x) || v3_isnan(z)) {
        frame_nan(f);
        return;
    }
    frame_xz(f, toe, x, z);
}

/* The dynamic trial's corrected foot: the uncorrected foot turned about its
 * y by StaticPlantFlex, then about the new x by StaticRotOff (- on the
 * right). */
static void foot_offsets(geom_frame *f, const geom_frame *u, const pig_params *pp,
                         int s)
{
    double cb = pp->plantflex_c[s], sb = pp->plantflex_s[s];
    double ca = pp->rotoff_c[s], sa = pp->rotoff_s[s];
    double x1[3], z1[3];
    const double *x = u->ax[0], *y = u->ax[1], *z = u->ax[2];
    v3_copy(f->o, u->o);
    for (int k = 0; k < 3; k++) {
        x1[k] = cb * x[k] + sb * z[k];
        z1[k] = -sb * x[k] + cb * z[k];
    }
    for (int k = 0; k < 3; k++) {
        f->ax[0][k] = x1[k];
        f->ax[1][k] = ca * y[k] - sa * z1[k];
        f->ax[2][k] = sa * y[k] + ca * z1[k];
    }
}

/* A leg in four steps, each of which needs the one before: 0 when the
 * next step can follow, -1 when the leg stops there (what is left stays
 * NaN, as leg_nan set it). The knee joint centre: */
static int leg_knee(const pig_params *pp, const pig_frame_in *in, int s, pig_frame_out *o)
{
    int b = PIG_LEG(s);
    const double *thi = valid(in, b + PIG_THI), *kne = valid(in, b + PIG_KNE);
    const double *hjc = o->hjc[s];
    leg_nan(o, s);
    if (v3_isnan(hjc) || !thi || !kne)
        return -1;
    chord(o->kjc[s], kne, hjc, thi, pp->knee_offset[s], pp->thigh_c[s],
          pp->thigh_s[s]);
    return v3_isnan(o->kjc[s]) ? -1 : 0;
}

/* The femur (the static offsets need none: static_foot 2). */
static int leg_femur(const pig_frame_in *in, int s, int static_foot, pig_frame_out *o)
{
    if (static_foot == 2)
        return 0;
    const double *kne = in->m[PIG_LEG(s) + PIG_KNE]; /* valid: leg_knee */
    const double *hjc = o->hjc[s], *kjc = o->kjc[s];
    double z[3], x[3], d[3];
    v3_sub(d, hjc, kjc);
    v3_unit(z, d);
    v3_sub(d, kne, hjc);
    leg_x(x, z, d, s == 1);
    if (v3_isnan(x) || v3_isnan(z))
        return -1;
    frame_xz(&o->femur[s], kjc, x, z);
    return 0;
}

/* The ankle joint centre and the two tibiae. */
static int leg_tibia(const pig_params *pp, const pig_frame_in *in, int s, pig_frame_out *o)
{
    int b = PIG_LEG(s);
    const double *tib = valid(in, b + PIG_TIB), *ank = valid(in, b + PIG_ANK);
    const double *kjc = o->kjc[s];
    double z[3], x[3], d[3];
    if (!tib || !ank)
        return -1;
    double *ajc = o->ajc[s];
    chord(ajc, ank, kjc, tib, pp->ankle_offset[s], pp->shank_c[s], pp->shank_s[s]);
    if (v3_isnan(ajc))
        return -1;
    if (pp->abadd_s[s] != 0) {
        /* AnkleAbAdd: the AJC turned about the line through ANK normal
         * to the plane (KJC, AJC, ANK), right-handed about
         * n = unit((KJC - AJC) x (ANK - AJC)); |AJC - ANK| kept */
        double a[3], c[3], n[3], v[3], nv[3];
        v3_sub(a, kjc, ajc);
        v3_sub(c, ank, ajc);
        v3_cross(d, a, c);
        v3_unit(n, d);
        v3_sub(v, ajc, ank);
        v3_cross(nv, n, v);
        for (int k = 0; k < 3; k++)
            ajc[k] = ank[k] + pp->abadd_c[s] * v[k] + pp->abadd_s[s] * nv[k];
        if (v3_isnan(ajc))
            return -1;
    }
    v3_sub(d, kjc, ajc);
    v3_unit(z, d);
    v3_sub(d, ank, ajc);
    leg_x(x, z, d, s == 1);
    if (v3_isnan(x) || v3_isnan(z)) {
        v3_nan(ajc);
        return -1;
    }
    geom_frame *td = &o->tib_dist[s], *tp = &o->tib_prox[s];
    frame_xz(td, ajc, x, z);
    /* the proximal tibia: turned about z by the torsion */
    double ct = pp->torsion_c[s], st = pp->torsion_s[s];
    v3_copy(tp->o, ajc);
    v3_copy(tp->ax[2], td->ax[2]);
    for (int k = 0; k < 3; k++) {
        tp->ax[0][k] = ct * td->ax[0][k] + st * td->ax[1][k];
        tp->ax[1][k] = -st * td->ax[0][k] + ct * td->ax[1][k];
    }
    return 0;
}

/* The feet. */
static void leg_foot(const pig_params *pp, const pig_frame_in *in, int s,
                     int static_foot, pig_frame_out *o)
{
    int b = PIG_LEG(s);
    const double *hee = valid(in, b + PIG_HEE), *toe = valid(in, b + PIG_TOE);
    if (!toe)
        return;
    if (foot_uncorrected(&o->foot_unc[s], o->ajc[s], toe, o->tib_prox[s].ax[1]) != 0)
        return;
    if (static_foot) {
        if (hee)
            foot_static(&o->foot[s], hee, toe, o->tib_prox[s].ax[1], pp->flat_foot[s],
                        pp->sole_delta[s]);
    } else {
        foot_offsets(&o->foot[s], &o->foot_unc[s], pp, s);
    }
}

/* Each step over up to PIG_FRAMES_AT_ONCE frames before the next: the
 * frames' steps are independent, so the processor overlaps their chains of
 * square roots and divisions; every frame's operations are the same, in
 * the same order, as one frame at a time. */
void pig_frames_compute(const pig_params *pp, const pig_frame_in *in, size_t n,
                        int static_foot, pig_frame_out *out)
{
    for (size_t i0 = 0; i0 < n; i0 += PIG_FRAMES_AT_ONCE) {
        size_t m = n - i0 < PIG_FRAMES_AT_ONCE ? n - i0 : PIG_FRAMES_AT_ONCE;
        const pig_frame_in *fi = in + i0;
        pig_frame_out *fo = out + i0;
        unsigned char go[PIG_FRAMES_AT_ONCE];
        for (size_t i = 0; i < m; i++)
            pelvis(pp, &fi[i], &fo[i]);
        for (int s = 0; s < 2; s++) {
            for (size_t i = 0; i < m; i++)
                go[i] = leg_knee(pp, &fi[i], s, &fo[i]) == 0;
            for (size_t i = 0; i < m; i++)
                if (go[i])
                    go[i] = leg_femur(&fi[i], s, static_foot, &fo[i]) == 0;
            for (size_t i = 0; i < m; i++)
                if (go[i])
                    go[i] = leg_tibia(pp, &fi[i], s, &fo[i]) == 0;
            for (size_t i = 0; i < m; i++)
                if (go[i])
                    leg_foot(pp, &fi[i], s, static_foot, &fo[i]);
        }
    }
}

int pig_block_init(pig_block *b, size_t n)
{
    size_t m = n ? n : 1;
    memset(b, 0, sizeof *b);
    int ok = (b->pelvis = malloc(m * sizeof *b->pelvis)) != NULL;
    for (int s = 0; s < 2 && ok; s++) {
        geom_frame **fr[5] = {&b->femur[s], &b->tib_dist[s], &b->tib_prox[s],
                              &b->foot_unc[s], &b->foot[s]};
        double **pt[3] = {&b->hjc[s], &b->kjc[s], &b->ajc[s]};
        for (int k = 0; k < 5 && ok; k++)
            ok = (*fr[k] = malloc(m * sizeof **fr[k])) != NULL;
        for (int k = 0; k < 3 && ok; k++)
            ok = (*pt[k] = malloc(m * 3 * sizeof **pt[k])) != NULL;
    }
    if (!ok) {
        pig_block_free(b);
        return -1;
    }
    b->n = b->cap = n;
    return 0;
}

void pig_block_free(pig_block *b)
{
    if (!b)
        return;
    free(b->pelvis);
    for (int s = 0; s < 2; s++) {
        free(b->femur[s]);
        free(b->tib_dist[s]);
        free(b->tib_prox[s]);
        free(b->foot_unc[s]);
        free(b->foot[s]);
        free(b->hjc[s]);
        free(b->kjc[s]);
        free(b->ajc[s]);
    }
    memset(b, 0, sizeof *b);
}

void pig_block_put(pig_block *b, size_t i, const pig_frame_out *o)
{
    b->pelvis[i] = o->pelvis;
    for (int s = 0; s < 2; s++) {
        b->femur[s][i] = o->femur[s];
        b->tib_dist[s][i] = o->tib_dist[s];
        b->tib_prox[s][i] = o->tib_prox[s];
        b->foot_unc[s][i] = o->foot_unc[s];
        b->foot[s][i] = o->foot[s];
        v3_copy(b->hjc[s] + 3 * i, o->hjc[s]);
        v3_copy(b->kjc[s] + 3 * i, o->kjc[s]);
        v3_copy(b->ajc[s] + 3 * i, o->ajc[s]);
    }
}

void pig_frame_matrix(const geom_frame *f, double R[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[i][j] = f->ax[j][i];
}

/* ---- the progression frame ---------------------------------------------- */

void pig_prog_init(pig_prog_acc *a, size_t nframes)
{
    memset(a, 0, sizeof *a);
    a->nframes = nframes;
    /* the middle tenth: frames [0.45 n, 0.55 n), at least one */
    a->mid0 = nframes * 45 / 100;
    a->mid1 = (nframes * 55 + 99) / 100;
    if (a->mid1 <= a->mid0)
        a->mid1 = a->mid0 + 1;
}

void pig_prog_add(pig_prog_acc *a, size_t i, const pig_frame_in *in)
{
    const double *la = valid(in, PIG_LASI), *ra = valid(in, PIG_RASI);
    const double *sa = valid(in, PIG_SACR), *lp = valid(in, PIG_LPSI),
                 *rp = valid(in, PIG_RPSI);
    if (la) {
        if (!a->have_first) {
            v3_copy(a->first, la);
            a->have_first = 1;
        }
        v3_copy(a->last, la);
    }
    if (sa)
        a->any_sacr = 1;
    if (!la || !ra)
        return;
    double mid[3], back[3];
    v3_mid(mid, la, ra);
    int mid_frame = i >= a->mid0 && i < a->mid1;
    for (int k = 0; k < 2; k++) {
        if (k == 0 ? !sa : (!lp || !rp))
            continue;
        if (k == 0)
            v3_copy(back, sa);
        else
            v3_mid(back, lp, rp);
        double fx = mid[0] - back[0], fy = mid[1] - back[1];
        a->facing_all[k][0] += fx;
        a->facing_all[k][1] += fy;
        a->nfacing_all[k]++;
        if (mid_frame) {
            a->facing_mid[k][0] += fx;
            a->facing_mid[k][1] += fy;
            a->nfacing_mid[k]++;
        }
    }
}

int pig_prog_use_sacr(const pig_prog_acc *a)
{
    return a->any_sacr;
}

int pig_progression(const pig_prog_acc *a, geom_frame *lab, const char **how)
{
    double dx = 0, dy = 0;
    const char *h = NULL;
    geom_frame_nan(lab);
    if (how)
        *how = NULL;
    double moved = 0;
    if (a->have_first) {
        dx = a->last[0] - a->first[0];
        dy = a->last[1] - a->first[1];
        double dz = a->last[2] - a->first[2];
        moved = sqrt(dx * dx + dy * dy + dz * dz);
    }
    if (moved > 800.0) {
        h = "travel";
    } else {
        int k = a->any_sacr ? 0 : 1;
        if (a->nfacing_mid[k]) {
            dx = a->facing_mid[k][0];
            dy = a->facing_mid[k][1];
        } else if (a->nfacing_all[k]) {
            dx = a->facing_all[k][0];
            dy = a->facing_all[k][1];
        } else {
            return -1;
        }
        h = "facing";
    }
    if (!(fabs(dx) > 0 || fabs(dy) > 0))
        return -1;
    double x[3] = {0, 0, 0}, z[3] = {0, 0, 1};
    if (fabs(dx) >= fabs(dy))
        x[0] = dx > 0 ? 1 : -1;
    else
        x[1] = dy > 0 ? 1 : -1;
    double o[3] = {0, 0, 0};
    frame_xz(lab, o, x, z);
    if (how)
        *how = h;
    return 0;
}
