/*
 * pig_check.c — Plug-in Gait against a Vicon-processed reference: the
 * channels to compare, the marker diameter the reference's own bones
 * imply, and what to tell the user when the two disagree (ofm/pig.h).
 *
 * Why: Vicon records no PiG marker diameter (docs/model-pig.md); the rule
 * that picks one can be wrong for a file (Default stores the OFM's 8 mm,
 * its PiG ran with 14), and the error then looks like a model error of
 * about a degree. Where the reference carries PiG's bones, the diameter is
 * measurable: the chord function puts the knee joint centre (xFEO) at
 * (KneeWidth + diameter) / 2 from the KNE marker, the ankle joint centre
 * (xTIO) at (AnkleWidth + diameter) / 2 from ANK, in every frame.
 * Likewise the static offsets of a walking trial run from its stored
 * values: a trial may store none, or another calibration's (Vicon's foot
 * bones against the uncorrected foot of its own AJC, tibia and TOE give
 * the ones its PiG used, constant to ~4e-7 rad over the frames).
 */
#include "pig/pig_priv.h"

#include "ofm/compare.h"
#include "geom/geom.h"
#include "util/detmath.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const ANGLES[OFM_PIG_NANGLES] = {
    "PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles", "FootProgressAngles",
    "AbsAnkleAngle"};

const char *ofm_pig_angle_name(int j)
{
    return j >= 0 && j < OFM_PIG_NANGLES ? ANGLES[j] : "";
}

/* Sum of 2|centre - marker| - width over the frames both are valid. */
static void implied(const ofm_c3d *ref, char side, const char *centre,
                    const char *marker, double width, double *sum, size_t *n)
{
    char a[16], b[16];
    if (!(width > 0))
        return;
    snprintf(a, sizeof a, "%c%s", side, centre);
    snprintf(b, sizeof b, "%c%s", side, marker);
    if (ofm_c3d_channel_index(ref, a) < 0 || ofm_c3d_channel_index(ref, b) < 0)
        return;
    double *p = ofm_c3d_channel(ref, a, NULL);
    double *q = p ? ofm_c3d_channel(ref, b, NULL) : NULL;
    for (size_t f = 0; q && f < ref->nframes; f++) {
        double dx = p[3 * f] - q[3 * f], dy = p[3 * f + 1] - q[3 * f + 1],
               dz = p[3 * f + 2] - q[3 * f + 2];
        double d = sqrt(dx * dx + dy * dy + dz * dz);
        if (isfinite(d)) {
            *sum += 2 * d - width;
            (*n)++;
        }
    }
    free(p);
    free(q);
}

size_t ofm_pig_reference_diameter(const ofm_c3d *ref, const ofm_pig_values *v,
                                  double *diameter)
{
    double sum = 0;
    size_t n = 0;
    *diameter = NAN;
    for (int side = 0; side < 2; side++) {
        char s = side ? 'R' : 'L';
        implied(ref, s, "FEO", "KNE", v->knee_width[side], &sum, &n);
        implied(ref, s, "TIO", "ANK", v->ankle_width[side], &sum, &n);
    }
    if (n)
        *diameter = sum / (double)n;
    return n;
}

int ofm_pig_angle_uses_foot(int j)
{
    return j == 3 || j == 4 || j == 5; /* Ankle, FootProgress, AbsAnkle */
}

/* The reference's channel side+name (3 x nframes, NaN invalid), or NULL. */
static double *ref_channel(const ofm_c3d *ref, char side, const char *name)
{
    char a[16];
    snprintf(a, sizeof a, "%c%s", side, name);
    return ofm_c3d_channel_index(ref, a) >= 0 ? ofm_c3d_channel(ref, a, NULL) : NULL;
}

/* The unit vector b - a into u; 0 when not finite. */
static int unit_of(double u[3], const double *a, const double *b)
{
    double d[3];
    v3_sub(d, b, a);
    v3_unit(u, d);
    return !v3_isnan(u) && isfinite(u[0] + u[1] + u[2]);
}

void ofm_pig_reference_offsets(const ofm_c3d *ref, double plantflex[2],
                               double rotoff[2], size_t n[2])
{
    static const char *const NAMES[7] = {"TIO", "TIL", "TOE", "FOO", "FOA", "FOL", "FOP"};
    for (int side = 0; side < 2; side++) {
        char s = side ? 'R' : 'L';
        double *c[7];
        int ok = 1;
        for (int k = 0; k < 7; k++) {
            c[k] = ok ? ref_channel(ref, s, NAMES[k]) : NULL;
            ok = ok && c[k];
        }
        double sb = 0, sa = 0;
        n[side] = 0;
        for (size_t f = 0; ok && f < ref->nframes; f++) {
            const double *ajc = c[0] + 3 * f, *toe = c[2] + 3 * f, *fo = c[3] + 3 * f;
            double yt[3], z[3], x[3], y[3], fx[3], fy[3], fz[3], t[3];
            if (!unit_of(yt, ajc, c[1] + 3 * f) || !unit_of(z, toe, ajc) ||
                !unit_of(fx, fo, c[4] + 3 * f) || !unit_of(fy, fo, c[5] + 3 * f) ||
                !unit_of(fz, fo, c[6] + 3 * f))
                continue;
            v3_cross(t, yt, z);
            v3_unit(x, t);
            v3_cross(y, z, x);
            if (v3_isnan(x))
                continue;
            double b = dm_atan2(v3_dot(fx, z), v3_dot(fx, x));
            double a = dm_atan2(v3_dot(fz, y), v3_dot(fy, y));
            sb += b;
            sa += side ? -a : a;
            n[side]++;
        }
        plantflex[side] = n[side] ? sb / (double)n[side] : NAN;
        rotoff[side] = n[side] ? sa / (double)n[side] : NAN;
        for (int k = 0; k < 7; k++)
            free(c[k]);
    }
}

/* The note for implied static offsets (OFM_PIG_REF_OFFSETS), or 0 when the
 * reference's bones give none or the ones v used. */
static int offsets_note(const ofm_c3d *ref, const ofm_pig_values *v, const char *used,
                        double worst_deg, char *note, size_t size)
{
    double pf[2], ro[2];
    size_t n[2];
    ofm_pig_reference_offsets(ref, pf, ro, n);
    int off = 0;
    for (int s = 0; s < 2; s++)
        off |= n[s] && (fabs(pf[s] - v->static_plantflex[s]) > OFM_PIG_OFFSET_TOL_RAD ||
                        fabs(ro[s] - v->static_rotoff[s]) > OFM_PIG_OFFSET_TOL_RAD);
    if (!off)
        return 0;
    char side[2][200];
    for (int s = 0; s < 2; s++) {
        const char *L = s ? "R" : "L";
        if (n[s])
            snprintf(side[s], sizeof side[s], "%sStaticPlantFlex %.9g (used %.9g), "
                     "%sStaticRotOff %.9g (used %.9g)", L, pf[s],
                     v->static_plantflex[s], L, ro[s], v->static_rotoff[s]);
        else
            snprintf(side[s], sizeof side[s], "%s: no foot bones", L);
    }
    snprintf(note, size, "Plug-in Gait: %s, but the reference's foot bones imply "
             "other static offsets (rad): %s; %s: its ankle, foot progression and "
             "AbsAnkleAngle rows differ by the offsets (up to %.2g deg over all PiG "
             "rows) and are not judged by --max-nrmse/--max-diff; rerun with --set "
             "NAME=VALUE (the file's PROCESSING lacks them or holds another "
             "calibration's)", used, side[0], side[1], worst_deg);
    return 1;
}

int ofm_pig_reference_check(const ofm_c3d *ref, const ofm_pig_values *v,
                            double worst_deg, char *note, size_t size)
{
    char used[200];
    ofm_pig_describe(v, used, sizeof used);
    if (!(worst_deg > OFM_PIG_FLOAT_LEVEL_DEG)) {
        snprintf(note, size, "Plug-in Gait: %s; it matches the reference (largest "
                 "|difference| %.2g deg)", used, worst_deg);
        return OFM_PIG_REF_AGREES;
    }
    double md;
    size_t n = ofm_pig_reference_diameter(ref, v, &md);
    if (n && fabs(md - v->marker_diameter) > OFM_PIG_DIAMETER_TOL_MM) {
        snprintf(note, size, "Plug-in Gait: %s, but the reference's own bones "
                 "(KJC, AJC from KNE, ANK) imply %.1f mm: its PiG rows differ by up "
                 "to %.2g deg, the effect of the diameter, and are not judged by "
                 "--max-nrmse/--max-diff; rerun with --pig-marker-diameter %.0f",
                 used, md, worst_deg, md);
        return OFM_PIG_REF_DIAMETER;
    }
    if (offsets_note(ref, v, used, worst_deg, note, size))
        return OFM_PIG_REF_OFFSETS;
    if (n)
        snprintf(note, size, "Plug-in Gait: %s (the reference's bones agree: %.1f "
                 "mm); its PiG rows differ by up to %.2g deg, more than float "
                 "level: not the marker diameter", used, md, worst_deg);
    else
        snprintf(note, size, "Plug-in Gait: %s; the reference's PiG rows differ by "
                 "up to %.2g deg, more than float level: if Vicon's pipeline used "
                 "another marker diameter (Plug-in Gait's default is 14 mm), give "
                 "it with --pig-marker-diameter MM", used, worst_deg);
    return OFM_PIG_REF_DIFFERS;
}
