/*
 * synth.h — a synthetic static + walking trial whose joint angles are known.
 *
 * Owns: an ofm_synth and everything in it (two trials, the imposed angle
 * series). ofm_synth_make() allocates one, ofm_synth_free() releases it.
 *
 * What it builds (details and the error bounds: docs/synthetic.md)
 *  - A pelvis, two thighs, shanks, hindfeet, forefeet and halluces moved
 *    through gait-like rotations at `rate` Hz for `cycles` strides, walking
 *    along +X, -X, +Y or -Y of the lab (Z up).
 *  - The full OFM marker set (Table 3 of the openOFM paper) and the
 *    Plug-in Gait markers (LASI RASI LPSI RPSI LTHI RTHI LKNE RKNE LTIB
 *    RTIB LANK RANK LHEE RHEE LTOE RTOE). MMA, PCA and D1M are in the static
 *    trial only, as in a real session.
 *  - Every segment's anatomical frame IS the OFM v1.1 frame of that
 *    segment: the markers are placed in segment coordinates so that the
 *    model's construction (midMAL, PROT, HFPlantar, projTOE, proxFF with the
 *    marker radius, the hallux axis from the forefoot medio-lateral axis)
 *    reproduces it exactly. The static pose has every joint angle zero.
 *  - The imposed angles, as OFM v1.1 outputs them (`truth`): TIBA
 *    (tibia/lab), HFTBA, FFTBA, FFHFA, HXFFA (X = the first rotation, about
 *    the parent's medio-lateral axis; Y = about the floating axis; Z =
 *    about the child's long axis; left side with the model's left-side
 *    signs), and the ArchHeightIndex the markers imply.
 *  - Optionally a static hindfoot that is not level (static_hindfoot[]):
 *    `truth_hff` then holds the angles v1.1 must give with HindFootFlat,
 *    whose hindfoot frame is turned about its medio-lateral axis until its
 *    x axis is horizontal (computed from the generator's own frames).
 *  - The gait events the motion imposes (`events`): per side, the foot
 *    strikes at the maxima of the heel's (HEE) forward position relative to
 *    the pelvis (the PSIs' midpoint) and the foot offs at the minima of the
 *    toe's (TOE), found from the generator's own poses on a 1 ms grid
 *    (the events Zeni et al. 2008 define). Times count from the walking
 *    trial's first frame (frame 1 = 0 s).
 *  - Optional Gaussian noise (sigma mm) from a private generator seeded by
 *    opts->seed: no global state, the same seed gives the same trials.
 * Subject values (MarkerDiameter, InterAsisDistance, leg lengths, knee and
 * ankle widths chosen so that Plug-in Gait's Davis hip and chord joint
 * centres fall on the synthetic joint centres, ...) are in `settings` and are written to
 * the C3D PROCESSING group by ofm_synth_write().
 */
#ifndef OFM_SYNTH_H
#define OFM_SYNTH_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Walking direction of the synthetic subject in the lab. */
typedef enum {
    OFM_SYNTH_POS_X = 0,
    OFM_SYNTH_NEG_X = 1,
    OFM_SYNTH_POS_Y = 2,
    OFM_SYNTH_NEG_Y = 3
} ofm_synth_direction;

/* Imposed angle channels (v1.1 names, prefix L/R in outputs). */
enum {
    OFM_SYNTH_TIBA = 0,
    OFM_SYNTH_HFTBA,
    OFM_SYNTH_FFTBA,
    OFM_SYNTH_FFHFA,
    OFM_SYNTH_HXFFA,
    OFM_SYNTH_NJOINTS
};

/* Plug-in Gait angles of the imposed motion (L/R<name> in outputs). */
enum {
    OFM_SYNTH_PIG_PELVIS = 0,
    OFM_SYNTH_PIG_HIP,
    OFM_SYNTH_PIG_KNEE,
    OFM_SYNTH_PIG_ANKLE,
    OFM_SYNTH_PIG_FOOTPROG,
    OFM_SYNTH_NPIG
};
/* "PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles",
 * "FootProgressAngles" */

/* Imposed kinetic channels (L/R<name>). */
enum {
    OFM_SYNTH_KIN_ANKLE_F = 0, OFM_SYNTH_KIN_KNEE_F, OFM_SYNTH_KIN_HIP_F,
    OFM_SYNTH_KIN_ANKLE_M, OFM_SYNTH_KIN_KNEE_M, OFM_SYNTH_KIN_HIP_M,
    OFM_SYNTH_KIN_ANKLE_P, OFM_SYNTH_KIN_KNEE_P, OFM_SYNTH_KIN_HIP_P,
    OFM_SYNTH_NKIN
};
/* "AnkleForce", ..., "HipPower" */
const char *ofm_synth_kin_name(int j);
const char *ofm_synth_pig_name(int j);

typedef struct ofm_synth_opts {
    ofm_synth_direction direction;  /* default +X */
    double rate;                    /* Hz, default 100 */
    int cycles;                     /* strides, default 3 */
    double stride_time;             /* s, default 1.1 */
    double speed;                   /* mm/s, default 1200 */
    size_t static_frames;           /* default 100 */
    double noise_mm;                /* Gaussian sigma per coordinate, 0 */
    unsigned long long seed;        /* noise seed, default 1 */
    double marker_diameter;         /* mm, default 14 */
    double amplitude;               /* scale of the joint motions, 1 */
    double static_hindfoot[3];      /* HFTBA of the static pose, deg (0) */
    /* where the thighs start: 0 (default) Plug-in Gait's hip joint centre
     * (Davis regression with theta 0.5 rad, beta 0.314 rad, as Vicon's
     * PiG); 1 the OFM v1.0 BodyBuilder model's (28.4 and 18 deg, 0.39 mm
     * away), on which v1.0's Plug-in Gait tibia is exact */
    int bodybuilder_hip;
    /* 1: the walking trial gains two force plates (type 2, 1000 Hz analog;
     * plate 1 under one left stance, plate 2 under one right stance) with
     * a known ground reaction, and kin_truth the joint kinetics it implies
     * (default 0) */
    int force_plates;
    /* 1: the pelvis also tilts (8 +- 2 deg) and rolls (+-3 deg) and the
     * knee has varus (1 +- 2 deg), so that every Plug-in Gait angle
     * component moves; the legs' motion in the lab stays that of 0 but
     * for the varus (default 0; on in ofm demo) */
    int pig_motion;
    double bodymass;                /* kg, default 70 (PROCESSING:Bodymass) */
} ofm_synth_opts;

/* One imposed gait event. */
typedef struct ofm_synth_event {
    int side;                       /* OFM_LEFT / OFM_RIGHT */
    int foot_off;                   /* 0 foot strike, 1 foot off */
    double time;                    /* s, frame 1 = 0 s */
} ofm_synth_event;

typedef struct ofm_synth {
    ofm_trial *stat;                /* static trial, frames 1.. */
    ofm_trial *dyn;                 /* walking trial, frames 1.. */
    ofm_settings settings;          /* subject values and options */
    /* truth[side][joint]: dyn->nframes * 3 degrees, v1.1 convention */
    double *truth[2][OFM_SYNTH_NJOINTS];
    /* the same with HindFootFlat (v1.1 definition); = truth when the
     * static hindfoot is level */
    double *truth_hff[2][OFM_SYNTH_NJOINTS];
    /* Plug-in Gait's angles of the imposed motion, by its conventions
     * (docs/model-pig.md): pig_truth[side][OFM_SYNTH_PIG_*], nframes * 3
     * degrees: the generator's own PiG frames (the foot with the static
     * offsets its static pose implies), Cardan YXZ, Vicon's sign table. */
    double *pig_truth[2][OFM_SYNTH_NPIG];
    double arch_height_index[2];    /* expected ArchHeightIndex (constant) */
    double foot_length[2];          /* static |HEE - TOE|, mm */
    double lever_min;               /* shortest marker-to-marker distance
                                       defining an axis, mm (docs) */
    size_t nevents;                 /* imposed gait events, by time */
    ofm_synth_event *events;
    /* force plates (opts.force_plates): FORCE_PLATFORM values as written
     * (lab mm), the analog samples (nframes * plate_spf rows of 12: Fx Fy
     * Fz Mx My Mz of plate 1, then plate 2; N and N mm, the reaction on
     * the subject in plate axes about the sensor origin) */
    int nplates;                    /* 0 or 2 (0 also when the walk has
                                       no whole stance of each foot, e.g.
                                       one stride; kin_* are then NULL) */
    double plate_corners[2][4][3];
    double plate_origin[3];         /* surface centre -> sensor, plate axes */
    size_t plate_spf;               /* analog samples per frame */
    double *plate_analog;
    /* the imposed Plug-in Gait kinetics (Vicon's names, frames, signs and
     * units: N/kg, N mm/kg, W/kg; docs/synthetic.md), from the generator's
     * own Newton-Euler on its exact segment kinematics and the plates'
     * per-frame load: kin_truth[side][OFM_SYNTH_KIN_*], nframes * 3 */
    double *kin_truth[2][9];
    /* |ground reaction| of each foot's plate per frame, N (0 off it):
     * where it is below the plates' contact threshold PiG gives the foot
     * no load, so compare only frames with 0 or >= 50 N */
    double *kin_load[2];
} ofm_synth;

void ofm_synth_opts_init(ofm_synth_opts *o);

/* Build both trials. Returns 0, or an OFM_E* code with err set. */
int ofm_synth_make(const ofm_synth_opts *o, ofm_synth **out, ofm_error *err);

void ofm_synth_free(ofm_synth *s);

/* "TIBA", "HFTBA", ... for a joint index, NULL when out of range. */
const char *ofm_synth_joint_name(int joint);

/* Parse "+X", "-X", "+Y", "-Y" (also "x", "-y", ...). 0 or -1. */
int ofm_synth_parse_direction(const char *s, ofm_synth_direction *out);
const char *ofm_synth_direction_name(ofm_synth_direction d);

/* A C3D model of a trial: float data, POINT:UNITS mm, the settings'
 * subject values and options in PROCESSING. Caller frees with
 * ofm_c3d_free(). */
int ofm_synth_trial_to_c3d(const ofm_trial *t, const ofm_settings *s,
                           ofm_c3d **out, ofm_error *err);

/* Add the walking trial's force plates (s->nplates; nothing when 0) to c,
 * the C3D model of s->dyn: 12 analog channels (Fx1..Mz2, N and N mm, at
 * plate_spf samples a frame) and FORCE_PLATFORM (type 2, CORNERS, ORIGIN,
 * CHANNEL) as Vicon writes them. */
int ofm_synth_plates_to_c3d(const ofm_synth *s, ofm_c3d *c, ofm_error *err);

/* Write the static and the walking trial (temporary file + rename; the
 * walking trial with its force plates). */
int ofm_synth_write(const ofm_synth *s, const char *static_path,
                    const char *dynamic_path, ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
