/*
 * pig_frames.h — Plug-in Gait's segment frames and joint centres, frame by
 * frame (private to src/pig/): what the kinematics (pig_model.c) computes
 * and what inverse dynamics needs from it.
 *
 * Owns: a pig_block's arrays (pig_block_init / pig_block_free); every other
 * function works on caller storage.
 *
 * Conventions
 *  - Lab coordinates, millimetres; NaN marks an invalid sample. A frame is a
 *    geom_frame (geom/geom.h): origin o and the unit x, y, z axes as the
 *    rows ax[0], ax[1], ax[2], so the rotation matrix R whose columns are
 *    the axes is R[i][j] = ax[j][i] (pig_frame_matrix). Every frame is
 *    right-handed; for both sides x points forward, y to the subject's
 *    left, z up the segment (the foot's z from the toe back to the ankle).
 *    An invalid frame is all NaN (geom_frame_nan).
 *  - Side index 0 = left, 1 = right. Angles in radians here, degrees only
 *    in the outputs (pig_model.c).
 *
 * The segments (docs/model-pig.md gives every definition):
 *   pelvis      origin mid-ASIS; x forward, y = unit(LASI - RASI)
 *   femur       origin KJC; z = unit(HJC - KJC)
 *   tib_dist    origin AJC; z = unit(KJC - AJC), x the normal of the plane
 *               (AJC, KJC, ANK): the parent of the ankle angles
 *   tib_prox    tib_dist turned about its z by the tibial torsion: the
 *               child of the knee angles and Vicon's tibia bones
 *   foot_unc    origin TOE; z = unit(AJC - TOE), x = unit(y(tib_prox) x z)
 *   foot        the corrected foot: foot_unc turned by the static offsets
 *               (dynamic trial) or built from HEE - TOE (static trial);
 *               origin TOE. The ankle and foot progression angles use it.
 *   lab         the progression frame: x the signed lab axis the subject
 *               progresses along (pig_progression), z vertical.
 */
#ifndef OFM_PIG_FRAMES_H
#define OFM_PIG_FRAMES_H

#include <stddef.h>

#include "geom/geom.h"

/* The markers Plug-in Gait's lower body reads, by index. */
enum {
    PIG_LASI, PIG_RASI, PIG_LPSI, PIG_RPSI, PIG_SACR,
    PIG_LTHI, PIG_LKNE, PIG_LTIB, PIG_LANK, PIG_LHEE, PIG_LTOE,
    PIG_RTHI, PIG_RKNE, PIG_RTIB, PIG_RANK, PIG_RHEE, PIG_RTOE,
    PIG_NMARKERS
};
/* The first leg marker of a side: THI, KNE, TIB, ANK, HEE, TOE follow. */
#define PIG_LEG(side) ((side) ? PIG_RTHI : PIG_LTHI)
enum { PIG_THI, PIG_KNE, PIG_TIB, PIG_ANK, PIG_HEE, PIG_TOE };

/* The name of marker k ("LASI", ...), without a subject prefix. */
const char *pig_marker_name(int k);

/* Everything the per-frame model needs, from the subject values
 * (pig_params_make): lengths in mm, angles in radians. */
typedef struct pig_params {
    double radius;              /* marker radius, mm */
    double hjc[2][3];           /* hip joint centre in pelvis coordinates */
    double knee_offset[2];      /* KneeWidth/2 + radius */
    double ankle_offset[2];     /* AnkleWidth/2 + radius */
    double knee_width[2];       /* mm (the tibia bone's length) */
    /* cosine and sine of the signed offsets: thigh and shank rotation as
     * seen along the femur / tibia axis (+ on the left, - on the right),
     * AnkleAbAdd, tibial torsion (+ on the left, - on the right) */
    double thigh_c[2], thigh_s[2], shank_c[2], shank_s[2];
    double abadd_c[2], abadd_s[2], torsion_c[2], torsion_s[2];
    /* the static offsets: plantar flexion, rotation (- on the right) */
    double plantflex_c[2], plantflex_s[2], rotoff_c[2], rotoff_s[2];
    int use_sacr;               /* SACR instead of the PSIS midpoint */
    /* static trial only: the corrected foot from HEE - TOE, flat foot
     * (HEE at TOE's height + SoleDelta) */
    int flat_foot[2];
    double sole_delta[2];
} pig_params;

/* One frame's segments and joint centres (NaN where invalid). */
typedef struct pig_frame_out {
    geom_frame pelvis;
    double hjc[2][3], kjc[2][3], ajc[2][3];
    geom_frame femur[2], tib_dist[2], tib_prox[2], foot_unc[2], foot[2];
} pig_frame_out;

/* The markers of one frame: m[k] points to marker k's x, y, z, or NULL
 * when the trial has no such marker (a NaN sample means missing). */
typedef struct pig_frame_in {
    const double *m[PIG_NMARKERS];
} pig_frame_in;

/* The model on n frames, in[i] -> out[i], each frame from its own markers
 * alone: a step at a time over up to PIG_FRAMES_AT_ONCE frames, so their
 * steps overlap (the bits are those of one frame at a time). static_foot:
 * 1 the corrected foot from the heel (the static trial's), 0 from the
 * static offsets; 2 as 1 for the static offsets alone (no femur frame). */
#define PIG_FRAMES_AT_ONCE 16
void pig_frames_compute(const pig_params *pp, const pig_frame_in *in, size_t n,
                        int static_foot, pig_frame_out *out);

/* The segments of a block of n frames, one array per segment and side
 * (frame i of the block at index i; NULL before pig_block_init). This is
 * what inverse dynamics reads: the segment frames and joint centres of
 * every frame, and the progression frame of the trial. */
typedef struct pig_block {
    size_t n;                    /* frames in the block */
    size_t cap;                  /* frames the arrays hold */
    geom_frame *pelvis;
    geom_frame *femur[2], *tib_dist[2], *tib_prox[2], *foot_unc[2], *foot[2];
    double *hjc[2], *kjc[2], *ajc[2]; /* n * 3 each */
} pig_block;

/* Arrays for n frames (b zeroed first or from pig_block_free); 0, or -1
 * out of memory (b then freed). */
int pig_block_init(pig_block *b, size_t n);
void pig_block_free(pig_block *b);
/* Frame i of o into the block's arrays. */
void pig_block_put(pig_block *b, size_t i, const pig_frame_out *o);

/* R[i][j] = ax[j][i]: the rotation matrix whose columns are the axes. */
void pig_frame_matrix(const geom_frame *f, double R[3][3]);

/* ---- the progression frame ---------------------------------------------- */

/* What the whole trial gives for the progression frame, gathered frame by
 * frame in order (pig_prog_add), so that blocks give the bits of the whole
 * trial: LASI's first and last valid positions and the pelvis' facing
 * direction summed over the middle tenth of the frames. */
typedef struct pig_prog_acc {
    size_t nframes;             /* the trial's */
    size_t mid0, mid1;          /* frames [mid0, mid1) are the middle tenth */
    int have_first;
    double first[3], last[3];   /* LASI */
    /* horizontal (ASIS midpoint - back), summed: [0] with SACR as the back,
     * [1] with the PSIS midpoint; over the middle tenth and over every
     * frame (the fallback when the middle tenth has no pelvis) */
    double facing_mid[2][2], facing_all[2][2];
    size_t nfacing_mid[2], nfacing_all[2];
    int any_sacr;               /* a valid SACR sample seen */
} pig_prog_acc;

void pig_prog_init(pig_prog_acc *a, size_t nframes);
/* Frame i (0-based in the trial) of the markers in. */
void pig_prog_add(pig_prog_acc *a, size_t i, const pig_frame_in *in);
/* 1 when the trial has valid SACR data: the pelvis then uses SACR (even
 * beside LPSI/RPSI), as Vicon does. */
int pig_prog_use_sacr(const pig_prog_acc *a);
/* The progression frame (Vicon's rule): LASI moved more than 800 mm
 * between its first and last valid frames: x = the signed lab X or Y axis
 * of the larger horizontal displacement; else the signed lab axis closest
 * to the direction the pelvis faces over the middle tenth of the frames.
 * z = lab Z, y = z x x, origin 0. Returns 0, or -1 (lab all NaN) when the
 * trial gives neither. how (may be NULL): "travel" or "facing". */
int pig_progression(const pig_prog_acc *a, geom_frame *lab, const char **how);

#endif
