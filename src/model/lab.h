/*
 * lab.h — the laboratory frame of TIBA, HFTFL, PELAng and FTA (modes in
 * ofm_dynamic.h): the trial's walking direction, gathered over the frames
 * block by block, and the frame built on it.
 *
 * Owns: nothing.
 *
 * The walking direction is, in order of preference: the mean horizontal
 * direction PiGSACR -> PEL0; the heels' progression (first to last sample,
 * when at least a stride, 300 mm); the feet's mean pointing HEE -> TOE
 * (toe-out makes that a poor heading, so it only picks a lab axis). All of
 * them use the markers as recorded (before REPLACE4).
 */
#ifndef OFM_MODEL_LAB_H
#define OFM_MODEL_LAB_H

#include "model/ofm_dynamic.h"
#include "model/segments.h"

typedef struct ofm_lab_acc {
    double pel[3];          /* sum of unit horizontal PEL0 - PiGSACR */
    size_t npel;
    double foot[2][3];      /* per side: sum of unit horizontal TOE - HEE */
    size_t nfoot[2];
    double hee_first[2][3]; /* per side: first and last valid heel sample */
    double hee_last[2][3];
    size_t nhee[2];
} ofm_lab_acc;

/* Zero a before the first block. */
void ofm_lab_init(ofm_lab_acc *a);

/* Add the frames of one block (blocks in frame order). */
void ofm_lab_accumulate(ofm_lab_acc *a, const ofm_pts *p);

/* The laboratory frame (x walking direction, z up); 0, or -1 when the
 * trial gives no walking direction. travel_direction_x: TravelDirectionX,
 * the tie-break between the X and Y axes. */
int ofm_lab_frame(const ofm_lab_acc *a, ofm_lab_mode mode,
                  int travel_direction_x, geom_frame *lab);

#endif
