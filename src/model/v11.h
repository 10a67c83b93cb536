/*
 * v11.h — OFM version 1.1 ("as described") and the v1.1 changes applied
 * one at a time on v1.0, as hooks into the v1.0 pipeline (ofm_static.c,
 * ofm_dynamic.c) and tables in the format of segments.h.
 *
 * Owns: nothing allocated beyond the points and frames it adds to the
 * caller's ofm_pts / ofm_segs.
 *
 * The switches (ofm_settings, resolved by ofm_resolve_settings):
 *   replace4 = 0        no REPLACE4 (handled by ofm_v10_prepare)
 *   single_tibia = 1    one tibia: origin AnkleJC (the trial's marker) or
 *                       midMAL, first axis to KneeJC or PROT, plane MMA-ANK;
 *                       used for TIBA, HFTBA and FFTBA
 *   new_hindfoot_flat=1 with HindFootFlat, HFplantar on the intersection of
 *                       the calcaneal mid-sagittal plane (HEE, PCA, midCAL)
 *                       with the horizontal plane through HEE
 *   new_hallux = 1      hallux second axis from the forefoot medio-lateral
 *                       axis (the hallux coronal angle is then 0)
 * version 1.1 turns all four on and uses the v1.1 axis labels (Table 6)
 * and angle definitions (Table 7): Cardan zyx of P^T C for HFTBA, FFTBA,
 * FFHFA, HXFFA (hallux relabelled so that it is the identity in neutral)
 * and zxy of the laboratory (x forward, y up, z right) for TIBA.
 */
#ifndef OFM_MODEL_V11_H
#define OFM_MODEL_V11_H

#include "model/segments.h"

/* Extra ofm_angledef flags (v1.1 decompositions). */
enum {
    OFM_ANG_ZYX = 16,      /* raw = Cardan zyx of P^T C (not -<P,C,yxz>) */
    OFM_ANG_ZXY = 32,      /* raw = Cardan zxy of P^T C */
    OFM_ANG_LAB11 = 64,    /* parent @LAB relabelled x fwd, y up, z right */
    OFM_ANG_HALLUX11 = 128, /* child hallux relabelled (y, x, -z) */
    OFM_ANG_FOLD90 = 256    /* each raw angle a -> asin(sin a) (openOFM) */
};

/* v1.1 angle and modeled-marker tables. */
extern const ofm_angledef ofm_v11_angles[];
extern const size_t ofm_v11_nangles;
extern const ofm_markerdef ofm_v11_markers[];
extern const size_t ofm_v11_nmarkers;

/* Static trial, new hindfoot flat: HFplantar from HE0, PCA and midCAL in
 * one frame (NaN when degenerate): HE0 + n x Z, n = unit((PCA - HE0) x
 * unit(midCAL - HE0)), which points forwards for either foot. */
void ofm_v11_flat_hfplantar(double out[3], const double he0[3],
                            const double pca[3], const double midcal[3]);

/* Dynamic: the single tibia's ends TJA (AnkleJC marker or midMAL) and TJK
 * (KneeJC marker or PROT), after midMAL and PROT exist. */
int ofm_v11_tibia_points(ofm_pts *p, int side, const ofm_settings *s,
                         ofm_error *err);

/* Dynamic, v1.1 (no Plug-in Gait): PEL0 and PiGSACR, the points the
 * laboratory frame's walking direction is taken from. */
int ofm_v11_pelvis_points(ofm_pts *p, ofm_error *err);

/* Dynamic: every anatomical frame of one side for the settings' version
 * and switches (v1.0 table with the single tibia / new hallux rows
 * swapped in, or the v1.1 table). */
int ofm_v11_anatomical(ofm_pts *p, ofm_segs *s, int side,
                       const ofm_settings *set, ofm_error *err);

/* Angle and marker tables of the settings' version. */
const ofm_angledef *ofm_v11_angle_table(const ofm_settings *s, size_t *n);
const ofm_markerdef *ofm_v11_marker_table(const ofm_settings *s, size_t *n);

/* Parent segment an angle uses under the switches (v1.0 HFTBA/FFTBA take
 * the single tibia when single_tibia is on). */
const char *ofm_v11_parent(const ofm_angledef *d, const ofm_settings *s);

/* Raw angles of one frame for an angle definition (BodyBuilder or the
 * v1.1 Cardan sequences per d->flags). */
void ofm_v11_raw_angles(double out[3], const ofm_angledef *d,
                        const geom_frame *p, const geom_frame *c);
/* The same for n frame pairs p[i * ps], c[i * cs] (a step of 0: one
 * frame for all, the laboratory's) into out[i], bit for bit as n calls
 * (BodyBuilder's angles through geom_bb_angles_n). */
void ofm_v11_raw_angles_n(double (*out)[3], const ofm_angledef *d,
                          const geom_frame *p, size_t ps, const geom_frame *c,
                          size_t cs, size_t n);

#endif
