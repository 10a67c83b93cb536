/*
 * pig_priv.h — what the files of src/pig/ share: the per-frame model's
 * parameters from the subject values, reading a trial's Plug-in Gait
 * markers, and the output channels of a block.
 *
 * Owns: a pig_outset's channel table (pig_outset_free).
 */
#ifndef OFM_PIG_PRIV_H
#define OFM_PIG_PRIV_H

#include "ofm/pig.h"
#include "pig/pig_frames.h"

/* Davis' regression constants as Vicon uses them: radians, the float32
 * values of 0.5 and 0.314 (docs/model-pig.md). */
#define PIG_THETA 0.500000178813934
#define PIG_BETA 0.314000427722931

/* pig_params from resolved values: inter_asis (mm, > 0) is the one to use
 * (the derived one when v's is 0); use_sacr as the trial decides. */
void pig_params_make(pig_params *pp, const ofm_pig_values *v, double inter_asis,
                     int use_sacr);

/* The AsisTrocanterDistance of a side as used: v's, or the regression when
 * it is 0. */
double pig_asis_troc(const ofm_pig_values *v, int side);

/* Which markers a trial has (by label): present[k] for k < PIG_NMARKERS. */
void pig_present_in_trial(const ofm_trial *t, int present[PIG_NMARKERS]);

/* The frame-in of frame i of a trial (pointers into its arrays). */
void pig_frame_in_trial(const ofm_trial *t, size_t i, pig_frame_in *in);

/* ---- outputs --------------------------------------------------------- */

/* The channels a trial's markers allow, and where each one's samples go
 * in an ofm_outputs (pig_outputs.c). */
typedef struct pig_outset {
    int pelvis, leg[2], tibia[2], foot[2], lab; /* what can be built */
    int static_trial;
    double foot_len[2];   /* the foot bone's length (mm), per trial; NaN:
                             no heel marker, no foot and toe bones */
} pig_outset;

/* The output channels for a trial whose labels are `present`: 0, or -1
 * when none can be made. */
int pig_outset_make(pig_outset *os, const int present[PIG_NMARKERS],
                    int have_lab, int static_trial);

/* Add the channels to o (all NaN); 0 or an OFM_E* code. */
int pig_outputs_declare(const pig_outset *os, ofm_outputs *o, ofm_error *err);

/* Fill frames [0, b->n) of o (declared by pig_outputs_declare, the same
 * frames) from the block's segments; scratch: room for
 * PIG_OUTPUTS_SCRATCH(b->n) doubles (the caller's, so that a second thread
 * filling them allocates nothing). */
#define PIG_OUTPUTS_SCRATCH(n) (5 * ((n) ? (n) : 1))
void pig_outputs_fill(const pig_outset *os, const pig_params *pp,
                      const geom_frame *lab, const pig_block *b, ofm_outputs *o,
                      double *scratch);

/* ---- what inverse dynamics reads (pig_kinetics.c) --------------------- */

/* The whole trial's segments and joint centres into *blk (the stream's
 * block, which then serves ofm_pig_stream_block's frames without computing
 * them again: valid until the stream closes), with its progression frame (*lab,
 * all NaN when the trial gives none) and, per side, the foot bone's length
 * (mm, NaN without a heel) and whether the leg is modelled (legs[s]: its
 * values and markers are there). 0, or an OFM_E* code. */
int pig_stream_whole(ofm_pig_stream *st, const pig_block **blk, geom_frame *lab,
                     double foot_len[2], int legs[2], ofm_error *err);

#endif
