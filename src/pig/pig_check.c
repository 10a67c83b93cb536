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
 */
#include "pig/pig_priv.h"

#include "ofm/compare.h"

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
