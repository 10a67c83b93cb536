/*
 * kinetics.h — Plug-in Gait kinetics of a walking trial (src/pig/): the
 * ground reaction per foot from the trial's force plates and the hip, knee
 * and ankle force, moment and power, in Vicon's names, units, frames and
 * signs (docs/kinetics.md). The combined pass (ofm/process.h) calls it
 * after Plug-in Gait's kinematics; the settings' Kinetics and ForcePlates
 * (--kinetics, --plates) say whether and with which plates.
 *
 * Owns: the ofm_outputs it returns (ofm_outputs_free).
 */
#ifndef OFM_KINETICS_H
#define OFM_KINETICS_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/pig.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a run did: for the user and the data-quality record. */
typedef struct ofm_kinetics_info {
    int ran;                 /* 1: the channels were computed */
    int manual;              /* 1: the plates were given (ForcePlates) */
    char assignment[64];     /* the plates that reached each foot,
                                "L=2,R=1+4" ("-" none) */
    size_t nundecided;       /* plate contacts given to no foot (automatic:
                                the place for --plates) */
    char note[256];          /* one line: the assignment and the first
                                reason a contact was not given; or why
                                kinetics did not run */
} ofm_kinetics_info;

/* The number of output channels: L/R GroundReactionForce, NormalisedGRF,
 * Ankle/Knee/Hip Force (POINT:FORCES), GroundReactionMoment, Ankle/Knee/
 * Hip Moment (MOMENTS), Ankle/Knee/Hip Power (POWERS). */
#define OFM_KINETICS_NCHANNELS 24

/* Kinetics of the walking trial c (its markers, analog channels, FORCE_
 * PLATFORM and EVENT groups) from Plug-in Gait's stream st on it (opened
 * with ofm_pig_stream_open_c3d, not a static trial; st is used for the
 * whole trial's segments, then serves its blocks as before). bodymass in
 * kg (OFM_BODYMASS_MIN_KG to _MAX_KG, ofm/settings.h). plates: NULL or
 * "" for the automatic assignment, else "L=1, R=2+4" (checked against
 * the trial's plates: OFM_EUSAGE naming it).
 * required: 0 = a trial without usable force plates gives *out NULL and
 * info->ran 0 with the reason (auto); 1 = that is an OFM_EMODEL error.
 * *out: the whole trial's channels (c's frames, rate and first frame), in
 * Vicon's order, kinds OFM_OUT_FORCE / MOMENT / POWER, per kg; NaN where
 * Vicon's are invalid. source names c in messages. info may be NULL. */
int ofm_pig_kinetics_c3d(const ofm_c3d *c, const char *source, ofm_pig_stream *st,
                         double bodymass, const char *plates, int required,
                         ofm_outputs **out, ofm_kinetics_info *info, ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
