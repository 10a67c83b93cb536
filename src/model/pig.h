/*
 * pig.h — the parts of Vicon's Plug-in Gait the OFM v1.0 needs, exactly as
 * the BodyBuilder model "2footandlegs" computes them: Davis hip joint
 * centres, knee and ankle joint centres by the chord function with thigh and
 * shank rotation offsets, and the Pelvis, Femur, Tibia and Foot frames.
 *
 * Owns: nothing; adds trajectories to the caller's ofm_pts / ofm_segs.
 *
 * Points added (per side): HJC, THR, KJC, TIR, PiGAJC; unsided: PEL0 and
 *   PiGSACR (the PSIS midpoint where both exist, else SACR).
 * Frames added: Pelvis (unsided), Femur, Tibia, Foot (per side).
 */
#ifndef OFM_MODEL_PIG_H
#define OFM_MODEL_PIG_H

#include "model/segments.h"

typedef struct ofm_pig_params {
    double marker_diameter;      /* mm */
    double inter_asis;           /* mm; NaN or 0 = |LASI - RASI| per frame */
    double leg_length;           /* mm, one value for both sides */
    double asis_troc[2];         /* mm */
    double knee_offset;          /* (MarkerDiameter + mean knee width) / 2 */
    double ankle_offset;         /* (MarkerDiameter + mean ankle width) / 2 */
    double thigh_rotation[2];    /* deg */
    double shank_rotation[2];    /* deg */
    double static_plantflex[2];  /* deg (PROCESSING holds radians) */
    double static_rotoff[2];     /* deg (PROCESSING holds radians) */
} ofm_pig_params;

/* Every subject length that is set (MarkerDiameter, InterAsisDistance,
 * leg lengths, knee and ankle widths) lies in (0, 5000] mm, and every
 * subject angle within +-360 in its unit (ofm_settings_impossible_angle);
 * else an OFM_EMODEL error naming it and how to set it. Unset values pass. */
int ofm_check_lengths(const ofm_settings *s, ofm_error *err);

/* Fill p from resolved settings; OFM_EMODEL naming the first missing
 * value. */
int ofm_pig_params_from_settings(ofm_pig_params *p, const ofm_settings *s,
                                 ofm_error *err);

/* Pelvis and both hip joint centres; absent pelvis markers: nothing is
 * added and 0 is returned (the PiG-based outputs are then absent). */
int ofm_pig_pelvis(ofm_pts *pts, ofm_segs *segs, const ofm_pig_params *pp,
                   ofm_error *err);

/* Femur, Tibia and Foot of one side (needs HJC, KNE, THI, ANK, TIB, TOE). */
int ofm_pig_leg(ofm_pts *pts, ofm_segs *segs, int side,
                const ofm_pig_params *pp, ofm_error *err);

/* BodyBuilder's rotation of a wand marker's frame that makes Vicon's
 * thigh/shank rotation offset psi (deg) hold, for one frame: axes
 * [jc, m - jc, w - m, zxy], thi = asin(offset / |jc - m|). */
double ofm_pig_wand_rotation(const double jc[3], const double m[3],
                             const double w[3], double offset, double psi);

#endif
