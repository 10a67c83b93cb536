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

int pig_outputs_declare(const pig_outset *os, ofm_outputs *o, ofm_error *err)
{
    char name[32];
    for (int k = 0; k < NANGLES; k++)
        for (int s = 0; s < 2; s++) {
            if (!has_angle(os, k, s))
                continue;
            snprintf(name, sizeof name, "%c%s", s ? 'R' : 'L', ANGLE_NAME[k]);
            if (!ofm_outputs_add(o, name, OFM_OUT_ANGLE, err))
                return err ? err->code : OFM_ENOMEM;
        }
    for (int k = 0; k < NBONES; k++)
        for (int s = 0; s < (k == B_PEL ? 1 : 2); s++) {
            if (!has_bone(os, k, s))
                continue;
            for (int a = 0; a < 4; a++) {
                if (k == B_PEL)
                    snprintf(name, sizeof name, "%s%c", BONE_NAME[k], BONE_AXIS[a]);
                else
                    snprintf(name, sizeof name, "%c%s%c", s ? 'R' : 'L',
                             BONE_NAME[k], BONE_AXIS[a]);
                if (!ofm_outputs_add(o, name, OFM_OUT_BONE, err))
                    return err ? err->code : OFM_ENOMEM;
            }
        }
    return OFM_OK;
}

static void set3(double *out, double x, double y, double z)
{
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

/* Cardan YXZ (deg) of d in p; NaN when either is invalid. */
static void cardan(double abc[3], const geom_frame *p, const geom_frame *d)
{
    if (isnan(p->ax[0][0]) || isnan(d->ax[0][0])) {
        v3_nan(abc);
        return;
    }
    geom_bb_angles(abc, p, d);
}

static void angle_of(double *out, int k, int s, const pig_frame_out *f,
                     const geom_frame *lab)
{
    double a[3];
    int r = s == 1;
    switch (k) {
    case A_PELVIS:
        cardan(a, lab, &f->pelvis);
        set3(out, a[0], r ? -a[1] : a[1], r ? a[2] : -a[2]);
        return;
    case A_HIP:
        cardan(a, &f->pelvis, &f->femur[s]);
        set3(out, -a[0], r ? a[1] : -a[1], r ? a[2] : -a[2]);
        return;
    case A_KNEE:
        cardan(a, &f->femur[s], &f->tib_prox[s]);
        set3(out, a[0], r ? a[1] : -a[1], r ? a[2] : -a[2]);
        return;
    case A_ANKLE:
        cardan(a, &f->tib_dist[s], &f->foot[s]);
        set3(out, -a[0] - 90, r ? a[2] : -a[2], r ? a[1] : -a[1]);
        return;
    case A_PROGRESS:
        cardan(a, lab, &f->foot[s]);
        set3(out, a[0], r ? -a[2] : a[2], r ? a[1] : -a[1]);
        return;
    case A_ABSANKLE: {
        const double *zt = f->tib_dist[s].ax[2], *zf = f->foot[s].ax[2];
        double c[3];
        v3_cross(c, zt, zf);
        /* the angle between z_tib and -z_foot: atan2(|z_t x z_f|, -z_t.z_f) */
        double ang = dm_atan2(v3_norm(c), -v3_dot(zt, zf)) * GEOM_DEG;
        if (isnan(ang))
            v3_nan(out);
        else
            set3(out, 90 - ang, 0, 0);
        return;
    }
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

void pig_outputs_fill(const pig_outset *os, const pig_params *pp,
                      const geom_frame *lab, const pig_block *b, ofm_outputs *o)
{
    size_t ch = 0;
    for (int k = 0; k < NANGLES; k++)
        for (int s = 0; s < 2; s++) {
            if (!has_angle(os, k, s))
                continue;
            double *x = o->channels[ch++].xyz;
            for (size_t i = 0; i < b->n; i++)
                angle_of(x + 3 * i, k, s, &b->f[i], lab);
        }
    for (int k = 0; k < NBONES; k++)
        for (int s = 0; s < (k == B_PEL ? 1 : 2); s++) {
            if (!has_bone(os, k, s))
                continue;
            double *p[4];
            for (int a = 0; a < 4; a++)
                p[a] = o->channels[ch++].xyz;
            for (size_t i = 0; i < b->n; i++) {
                const pig_frame_out *f = &b->f[i];
                double org[3], len;
                switch (k) {
                case B_PEL:
                    v3_mid(org, f->hjc[0], f->hjc[1]);
                    bone(p, i, org, &f->pelvis, v3_dist(f->hjc[0], f->hjc[1]));
                    break;
                case B_FE:
                    bone(p, i, f->kjc[s], &f->femur[s], v3_dist(f->hjc[s], f->kjc[s]));
                    break;
                case B_TI:
                    len = v3_dist(f->kjc[s], f->ajc[s]) - pp->knee_width[s] / 5;
                    bone(p, i, f->ajc[s], &f->tib_prox[s], len);
                    break;
                case B_FO:
                case B_TO: {
                    const geom_frame *ft = &f->foot[s];
                    double L = os->foot_len[s];
                    double l[3] = {FOOT_OX * L, (s ? -FOOT_OY : FOOT_OY) * L,
                                   FOOT_OZ * L};
                    for (int a = 0; a < 3; a++)
                        org[a] = f->ajc[s][a] + l[0] * ft->ax[0][a] +
                                 l[1] * ft->ax[1][a] + l[2] * ft->ax[2][a];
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
}
