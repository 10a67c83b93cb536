/*
 * pig_outputs.c — Plug-in Gait's output channels from the segments of a
 * block (see pig_priv.h): the angles with Vicon's sign table and the bones.
 *
 * Angles: (a, b, c) = Cardan YXZ of the distal frame in the proximal one
 * (geom_bb_angles, BodyBuilder's -<P, D, yxz>), degrees, then
 *   PelvisAngles       LAB -> pelvis       L ( a,  b, -c)  R ( a, -b,  c)
 *   HipAngles          pelvis -> femur     L (-a, -b, -c)  R (-a,  b,  c)
 *   KneeAngles         femur -> tib_prox   L ( a, -b, -c)  R ( a,  b,  c)
 *   AnkleAngles        tib_dist -> foot    L (-a-90, -c, -b)  R (-a-90, c, b)
 *   FootProgressAngles LAB -> foot         L ( a,  c, -b)  R ( a, -c,  b)
 *   AbsAnkleAngle      90 - angle(z_tib, -z_foot), 0, 0
 * Bones: O, and O + len times the x, y, z axes (A, L, P) of the pelvis
 * (O mid-HJC, len |LHJC - RHJC|), femur (O = KJC, len |HJC - KJC|),
 * proximal tibia (O = AJC, len |KJC - AJC| - KneeWidth/5), foot (len the
 * trial's foot length, O fixed in the foot's axes from the AJC) and toe
 * (O = FOO - len/3 z, len/3), as Vicon writes them.
 */
#include "pig/pig_priv.h"

#include "util/detmath.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The foot bone's origin from the AJC, in units of the foot length along
 * the corrected foot's x, y (left: +, right: -) and z axes: Vicon's, read
 * off its outputs (the mean over 6,957 frames of 16 trials of 5 labs, the
 * same in every one to 2e-8; the rule behind it is not known). */
#define FOOT_OX (-0.06508877)
#define FOOT_OY 0.06508877
#define FOOT_OZ (-0.71005921)

enum { A_PELVIS, A_HIP, A_KNEE, A_ANKLE, A_PROGRESS, A_ABSANKLE, NANGLES };
static const char *const ANGLE_NAME[NANGLES] = {
    "PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles",
    "FootProgressAngles", "AbsAnkleAngle"};
enum { B_PEL, B_FE, B_TI, B_FO, B_TO, NBONES };
static const char *const BONE_NAME[NBONES] = {"PEL", "FE", "TI", "FO", "TO"};
static const char BONE_AXIS[4] = {'O', 'A', 'L', 'P'};

/* Whether angle k of side s can be made. */
static int has_angle(const pig_outset *os, int k, int s)
{
    switch (k) {
    case A_PELVIS: return os->pelvis && os->lab;
    case A_HIP: return os->leg[s];
    case A_KNEE: return os->tibia[s];
    case A_ANKLE: return os->foot[s];
    case A_PROGRESS: return os->foot[s] && os->lab;
    case A_ABSANKLE: return os->foot[s];
    }
    return 0;
}

static int has_bone(const pig_outset *os, int k, int s)
{
    switch (k) {
    case B_PEL: return os->pelvis;
    case B_FE: return os->leg[s];
    case B_TI: return os->tibia[s];
    case B_FO:
    case B_TO: return os->foot[s] && !isnan(os->foot_len[s]); /* a heel gives it */
    }
    return 0;
}

int pig_outset_make(pig_outset *os, const int present[PIG_NMARKERS],
                    int have_lab, int static_trial)
{
    memset(os, 0, sizeof *os);
    os->static_trial = static_trial;
    os->lab = have_lab;
    os->pelvis = present[PIG_LASI] && present[PIG_RASI] &&
                 (present[PIG_SACR] || (present[PIG_LPSI] && present[PIG_RPSI]));
    int any = os->pelvis;
    for (int s = 0; s < 2; s++) {
        int b = PIG_LEG(s);
        os->leg[s] = os->pelvis && present[b + PIG_THI] && present[b + PIG_KNE];
        os->tibia[s] = os->leg[s] && present[b + PIG_TIB] && present[b + PIG_ANK];
        os->foot[s] = os->tibia[s] && present[b + PIG_TOE] &&
                      (!static_trial || present[b + PIG_HEE]);
        os->foot_len[s] = NAN;
    }
    return any ? 0 : -1;
}

/* name = side letter (s < 0: none), base, axis letter (0: none); base is
 * one of this file's names, so it fits. */
static const char *channel_name(char name[32], int s, const char *base, char axis)
{
    size_t n = 0, len = strlen(base);
    if (s >= 0)
        name[n++] = s ? 'R' : 'L';
    memcpy(name + n, base, len);
    n += len;
    if (axis)
        name[n++] = axis;
    name[n] = '\0';
    return name;
}

int pig_outputs_declare(const pig_outset *os, ofm_outputs *o, ofm_error *err)
{
    char name[32];
    for (int k = 0; k < NANGLES; k++)
        for (int s = 0; s < 2; s++) {
            if (!has_angle(os, k, s))
                continue;
            if (!ofm_outputs_add(o, channel_name(name, s, ANGLE_NAME[k], 0), OFM_OUT_ANGLE,
                                 err))
                return err ? err->code : OFM_ENOMEM;
        }
    for (int k = 0; k < NBONES; k++)
        for (int s = 0; s < (k == B_PEL ? 1 : 2); s++) {
            if (!has_bone(os, k, s))
                continue;
            for (int a = 0; a < 4; a++)
                if (!ofm_outputs_add(o, channel_name(name, k == B_PEL ? -1 : s, BONE_NAME[k],
                                                     BONE_AXIS[a]),
                                     OFM_OUT_BONE, err))
                    return err ? err->code : OFM_ENOMEM;
        }
    return OFM_OK;
}

/* Cardan YXZ (deg) of d[i] in p[i * ps] (ps 0: one frame for all), for
 * the n frames of a block; NaN where either is invalid. With
 * M = P^T D = Ry(a) Rx(b) Rz(c): a = atan2(M02, M22), b = atan2(-M12,
 * sqrt(M02^2 + M22^2)) (= asin(-M12), cos b >= 0), c = atan2(M10, M11):
 * every arcus tangent of a chunk at once (dm_atan2_n). */
static void cardan_n(double (*abc)[3], const geom_frame *p, size_t ps,
                     const geom_frame *d, size_t n)
{
    enum { CH = 64 };
    for (size_t i0 = 0; i0 < n; i0 += CH) {
        size_t len = n - i0 < CH ? n - i0 : CH;
        double ya[CH], xa[CH], yb[CH], xb[CH], yc[CH], xc[CH];
        for (size_t f = 0; f < len; f++) {
            const geom_frame *P = &p[(i0 + f) * ps], *D = &d[i0 + f];
            double m02 = v3_dot(P->ax[0], D->ax[2]), m22 = v3_dot(P->ax[2], D->ax[2]);
            ya[f] = m02;
            xa[f] = m22;
            yb[f] = -v3_dot(P->ax[1], D->ax[2]);
            xb[f] = sqrt(m02 * m02 + m22 * m22);
            yc[f] = v3_dot(P->ax[1], D->ax[0]);
            xc[f] = v3_dot(P->ax[1], D->ax[1]);
        }
        dm_atan2_n(ya, ya, xa, len);
        dm_atan2_n(yb, yb, xb, len);
        dm_atan2_n(yc, yc, xc, len);
        for (size_t f = 0; f < len; f++) {
            double *o = abc[i0 + f];
            o[0] = ya[f] * GEOM_DEG;
            o[1] = yb[f] * GEOM_DEG;
            o[2] = yc[f] * GEOM_DEG;
            if (isnan(o[0]) || isnan(o[1]) || isnan(o[2]))
                v3_nan(o);
        }
    }
}

/* The sign table: out = (sx * a[ix] + ox, sy * a[iy], sz * a[iz]). */
typedef struct sign {
    int ix, iy, iz;
    double sx, sy, sz, ox;
} sign;

static void apply(double *out, const double (*abc)[3], size_t n, const sign *g)
{
    for (size_t i = 0; i < n; i++, out += 3) {
        out[0] = g->sx * abc[i][g->ix] + g->ox;
        out[1] = g->sy * abc[i][g->iy];
        out[2] = g->sz * abc[i][g->iz];
    }
}

/* Vicon's signs, [angle][side] (docs/model-pig.md). */
static const sign SIGNS[NANGLES][2] = {
    /* PelvisAngles: L (a, b, -c), R (a, -b, c) */
    {{0, 1, 2, 1, 1, -1, 0}, {0, 1, 2, 1, -1, 1, 0}},
    /* HipAngles: L (-a, -b, -c), R (-a, b, c) */
    {{0, 1, 2, -1, -1, -1, 0}, {0, 1, 2, -1, 1, 1, 0}},
    /* KneeAngles: L (a, -b, -c), R (a, b, c) */
    {{0, 1, 2, 1, -1, -1, 0}, {0, 1, 2, 1, 1, 1, 0}},
    /* AnkleAngles: L (-a - 90, -c, -b), R (-a - 90, c, b) */
    {{0, 2, 1, -1, -1, -1, -90}, {0, 2, 1, -1, 1, 1, -90}},
    /* FootProgressAngles: L (a, c, -b), R (a, -c, b) */
    {{0, 2, 1, 1, 1, -1, 0}, {0, 2, 1, 1, -1, 1, 0}},
    {{0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0}}, /* AbsAnkleAngle: below */
};

/* 90 - the angle (deg) between z_tib and -z_foot, frame by frame; y = z = 0
 * (NaN where either segment is invalid). */
static void abs_ankle(double *out, const geom_frame *tib, const geom_frame *foot,
                      size_t n, double *y, double *x)
{
    for (size_t i = 0; i < n; i++) {
        const double *zt = tib[i].ax[2], *zf = foot[i].ax[2];
        double c[3];
        v3_cross(c, zt, zf);
        y[i] = v3_norm(c);
        x[i] = -v3_dot(zt, zf);
    }
    dm_atan2_n(y, y, x, n);
    for (size_t i = 0; i < n; i++, out += 3) {
        double ang = y[i] * GEOM_DEG;
        if (isnan(ang)) {
            v3_nan(out);
            continue;
        }
        out[0] = 90 - ang;
        out[1] = out[2] = 0;
    }
}

/* The four points of a bone: O and O + len * x, y, z. */
static void bone(double *out[4], size_t i, const double o[3], const geom_frame *f,
                 double len)
{
    if (isnan(len) || isnan(o[0]) || isnan(f->ax[0][0])) {
        for (int a = 0; a < 4; a++)
            v3_nan(out[a] + 3 * i);
        return;
    }
    v3_copy(out[0] + 3 * i, o);
    for (int a = 0; a < 3; a++)
        v3_axpy(out[a + 1] + 3 * i, o, len, f->ax[a]);
}

/* Frames [0, b->n) of one bone's four channels p. */
static void bones_of(double *p[4], int k, int s, const pig_outset *os, const pig_params *pp,
                     const pig_block *b)
{
    for (size_t i = 0; i < b->n; i++) {
        double org[3], len;
        switch (k) {
        case B_PEL: {
            const double *l = b->hjc[0] + 3 * i, *r = b->hjc[1] + 3 * i;
            v3_mid(org, l, r);
            bone(p, i, org, &b->pelvis[i], v3_dist(l, r));
            break;
        }
        case B_FE:
            bone(p, i, b->kjc[s] + 3 * i, &b->femur[s][i],
                 v3_dist(b->hjc[s] + 3 * i, b->kjc[s] + 3 * i));
            break;
        case B_TI:
            len = v3_dist(b->kjc[s] + 3 * i, b->ajc[s] + 3 * i) - pp->knee_width[s] / 5;
            bone(p, i, b->ajc[s] + 3 * i, &b->tib_prox[s][i], len);
            break;
        case B_FO:
        case B_TO: {
            const geom_frame *ft = &b->foot[s][i];
            const double *ajc = b->ajc[s] + 3 * i;
            double L = os->foot_len[s];
            double l[3] = {FOOT_OX * L, (s ? -FOOT_OY : FOOT_OY) * L, FOOT_OZ * L};
            for (int a = 0; a < 3; a++)
                org[a] = ajc[a] + l[0] * ft->ax[0][a] + l[1] * ft->ax[1][a] +
                         l[2] * ft->ax[2][a];
            if (k == B_TO) {
                len = L / 3;
                v3_axpy(org, org, -len, ft->ax[2]);
            } else {
                len = L;
            }
            bone(p, i, org, ft, len);
            break;
        }
        }
    }
}

void pig_outputs_fill(const pig_outset *os, const pig_params *pp, const geom_frame *lab,
                      const pig_block *b, ofm_outputs *o, double *scratch)
{
    size_t n = b->n, ch = 0;
    double (*abc)[3] = (double (*)[3])scratch;
    double *tmp = scratch + 3 * (n ? n : 1);
    int pelvis_done = 0;
    for (int k = 0; k < NANGLES; k++)
        for (int s = 0; s < 2; s++) {
            if (!has_angle(os, k, s))
                continue;
            double *x = o->channels[ch++].xyz;
            switch (k) {
            case A_PELVIS: /* one rotation, both sides' signs */
                if (!pelvis_done)
                    cardan_n(abc, lab, 0, b->pelvis, n);
                pelvis_done = 1;
                break;
            case A_HIP: cardan_n(abc, b->pelvis, 1, b->femur[s], n); break;
            case A_KNEE: cardan_n(abc, b->femur[s], 1, b->tib_prox[s], n); break;
            case A_ANKLE: cardan_n(abc, b->tib_dist[s], 1, b->foot[s], n); break;
            case A_PROGRESS: cardan_n(abc, lab, 0, b->foot[s], n); break;
            case A_ABSANKLE: abs_ankle(x, b->tib_dist[s], b->foot[s], n, tmp, tmp + n); continue;
            }
            apply(x, (const double (*)[3])abc, n, &SIGNS[k][s]);
        }
    for (int k = 0; k < NBONES; k++)
        for (int s = 0; s < (k == B_PEL ? 1 : 2); s++) {
            if (!has_bone(os, k, s))
                continue;
            double *p[4];
            for (int a = 0; a < 4; a++)
                p[a] = o->channels[ch++].xyz;
            bones_of(p, k, s, os, pp, b);
        }
}
