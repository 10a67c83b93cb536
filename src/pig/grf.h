/*
 * grf.h — the ground reaction on each foot from a trial's force plates, as
 * Vicon's Plug-in Gait takes it (docs/kinetics.md): which plates belong to
 * which foot, the wrench per foot and frame for the inverse dynamics
 * (kinetics.h), and Vicon's output channels L/RGroundReactionForce,
 * L/RGroundReactionMoment and L/RNormalisedGRF.
 *
 * Owns: the arrays of an ofm_grf (ofm_grf_free() releases them). The
 * report is a plain struct. Nothing keeps a pointer to the ofm_c3d.
 *
 * Which plates belong to which foot
 *  - automatic: the plate contacts of src/forceplate/ (ofm_fp_contacts:
 *    load above a threshold with release hysteresis, minimum gap, duration
 *    and peak) and the stances the event detection uses (ofm_fp_stances:
 *    the foot whose markers stand over the plate with the centre of
 *    pressure under it; the stance is clean when the other foot stays off
 *    the plates and the sole lies inside their outlines). A clean stance
 *    gives its contacts to its foot; any other contact goes to no foot and
 *    the report says why (the caller may then ask for an assignment). Each
 *    contact owns its plate from halfway after the previous contact on the
 *    plate to halfway before the next (the whole trial for a plate loaded
 *    once);
 *  - manual ("L=1,R=2+4", ofm_fp_assignment_parse): each listed plate
 *    belongs to its foot over the whole trial.
 *
 * The wrench per frame (Vicon's rule, measured on 18 Vicon trials: Nexus
 * 1.4, 2.2.3, 2.10, Workstation 5.2): a plate's box-averaged force acts on
 * the foot that owns the plate in that frame when its magnitude exceeds
 * OFM_GRF_MIN_N and the foot's ankle joint centre lies inside the plate's
 * outline; so the ground reaction starts when the ankle crosses onto a
 * plate that carries an offset, and a frame whose force is exactly zero
 * (Nexus zeroes the plate's samples below its threshold) has none. The
 * other plates of the same stance (a foot across two plates) that carry
 * more than OFM_GRF_MIN_N are added, their moments moved to the centre of
 * the plate struck first (Nexus' "Allow cross-plate strikes"; not verified
 * against Vicon). The moment is about that plate's surface centre, lab
 * axes: Vicon's L/RGroundReactionMoment point.
 */
#ifndef OFM_PIG_GRF_H
#define OFM_PIG_GRF_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/forceplate.h"

#define OFM_GRF_MIN_N 5.0     /* N: a plate's |F| that reaches the foot */
#define OFM_GRF_MAX_NOTES 16  /* contacts described in a report */

typedef struct ofm_grf_opts {
    /* NULL: automatic; else the user's plates per foot (mask[0] left,
     * mask[1] right, bit p = plate p + 1, as ofm_fp_assignment_parse). */
    const unsigned *mask;
    /* contact detection; NULL: the defaults (those of event detection) */
    const ofm_fp_contact_opts *contact;
} ofm_grf_opts;

/* One plate contact and what became of it. */
typedef struct ofm_grf_note {
    size_t plate;            /* 0-based */
    int side;                /* foot given the contact: 0 L, 1 R, -1 none */
    int clean;               /* the stance was clean (automatic) */
    size_t f_on, f_off;      /* frames: first loaded, first unloaded after */
    double t_on, t_off;      /* s from the capture start; NAN at an end */
    char why[96];            /* "" when given; else why not */
} ofm_grf_note;

/* What was assigned and why: for the data-quality record and stderr. */
typedef struct ofm_grf_report {
    int manual;              /* 1: the user's mask */
    size_t nplates, nusable;
    unsigned mask[2];        /* plates whose load reached each foot */
    size_t frames[2];        /* frames with a ground reaction, per foot */
    int ajc_marker[2];       /* 1: the foot's ankle marker stood in for the
                                AJC (no AJC given) */
    size_t ncontacts;        /* plate contacts found (automatic) */
    size_t nundecided;       /* contacts given to no foot */
    size_t nnotes;           /* notes filled (the first OFM_GRF_MAX_NOTES) */
    ofm_grf_note note[OFM_GRF_MAX_NOTES];
    char assignment[64];     /* mask as "L=2,R=1+4" ("-" for none) */
    char summary[256];       /* one line: assignment, rule, first reason */
} ofm_grf_report;

/* The ground reaction on each foot, every array nframes * 3, lab axes,
 * NaN where the foot has none (swing). */
typedef struct ofm_grf {
    size_t nframes;
    double *force[2];        /* N: the reaction on the foot */
    double *moment[2];       /* N.mm about at[] */
    double *at[2];           /* mm: surface centre of the (first) plate */
    signed char *plate[2];   /* nframes: 0-based plate at the AJC, -1 none */
} ofm_grf;

/* Compute the ground reaction per foot of trial c with its plates ps
 * (ofm_plates_read of c). ajc[s] (nframes * 3 mm, NaN = missing) is the
 * foot's ankle joint centre, the PiG AJC; NULL: the L/RANK marker stands in
 * (report.ajc_marker). opt may be NULL (automatic). rep may be NULL.
 * A trial without usable plates gives an all-NaN ground reaction. Returns
 * 0, or OFM_EUSAGE (a mask naming a plate the trial lacks or is unusable),
 * OFM_ENOMEM; out is then empty. Free out with ofm_grf_free(). */
int ofm_grf_compute(const ofm_c3d *c, const ofm_plates *ps, const double *const ajc[2],
                    const ofm_grf_opts *opt, ofm_grf *out, ofm_grf_report *rep,
                    ofm_error *err);
void ofm_grf_free(ofm_grf *g);

/* L/RGroundReactionForce (N/kg) and L/RGroundReactionMoment (N.mm/kg,
 * about the plate's surface centre), lab axes, of one side: nframes * 3
 * each into force_out and moment_out (either may be NULL); NaN where the
 * foot has no ground reaction. bodymass in kg (> 0). */
void ofm_grf_channels(const ofm_grf *g, int side, double bodymass, double *force_out,
                      double *moment_out);

/* NormalisedGRF's x axis. Vicon expresses L/RNormalisedGRF in the
 * progression frame, but the older Plug-in Gait (Vicon Workstation, Nexus
 * 1.x and 2.0-2.2) rotates the wrong way: its x axis is the progression
 * axis mirrored in lab X, (p_x, -p_y, 0), the same when walking along lab
 * X and opposite along lab Y. ofm_grf_ngrf_legacy() says from the file's
 * MANUFACTURER:SOFTWARE and VERSION_LABEL (or VERSION) whether c is such a
 * file (1) or not (0: a later Nexus, another writer, no MANUFACTURER);
 * why (may be NULL) gets a short reason. ofm_grf_ngrf_axis() gives the
 * x axis for ofm_kin_normalised_grf() from the unit progression axis p. */
int ofm_grf_ngrf_legacy(const ofm_c3d *c, char *why, size_t whysize);
void ofm_grf_ngrf_axis(const double p[3], int legacy, double x[3]);

#endif
