/*
 * replace4.h — BodyBuilder's REPLACE4 smoothing / gap filling of four
 * markers fixed on one segment.
 *
 * Owns: nothing; works in place on the caller's trajectories and returns
 * its scratch memory before returning.
 *
 * Each marker k is predicted from the other three through the sub-frame
 * [p(k+2), p(k+1) - p(k+2), p(k+2) - p(k+3)] (order xyz, indices mod 4)
 * and its local position averaged over the frames of this trial where both
 * exist, leaving out the trial's last frame as Vicon's BodyBuilder does
 * (see docs/model-v1.0.md: that is what reproduces Vicon's numbers). All
 * four predictions use the original markers; then each marker becomes
 * (marker + prediction)/2, or the prediction where the marker is missing,
 * or stays as it is where the prediction is missing.
 *
 * A trial processed in blocks of frames (ofm_stream) needs the averages of
 * the whole trial before its first block: ofm_replace4_accumulate() adds
 * one block's local positions to running sums in frame order, so the
 * averages come out bitwise as ofm_replace4() computes them on the whole
 * trial, and ofm_replace4_apply() then uses them block by block.
 */
#ifndef OFM_MODEL_REPLACE4_H
#define OFM_MODEL_REPLACE4_H

#include <stddef.h>

#include "ofm/error.h"

/* Running sums of the four local positions and their frame counts. */
typedef struct ofm_r4_sums {
    double sum[4][3];
    size_t n[4];
} ofm_r4_sums;

/* Frames of a block of nframes that count towards the averages: all, but
 * the trial's last frame when the block ends the trial (and the trial has
 * more than one frame). */
size_t ofm_replace4_navg(size_t nframes, int ends_trial, size_t trial_frames);

/* Add the local positions of frames [0, navg) of p[0..3] (nframes * 3
 * each) to s (zeroed by the caller before the first block). */
void ofm_replace4_accumulate(ofm_r4_sums *s, double *const p[4],
                             size_t nframes, size_t navg);

/* The averages of s (NaN where no frame counted). */
void ofm_replace4_averages(const ofm_r4_sums *s, double avg[4][3]);

/* REPLACE4 with given averages (from ofm_replace4_averages). */
int ofm_replace4_apply(double *p[4], size_t nframes, const double avg[4][3],
                       ofm_error *err);

/* REPLACE4 on a whole trial: accumulate + averages + apply. p[0..3]:
 * nframes * 3 each. Returns OFM_OK or OFM_ENOMEM. If `local` is not NULL
 * it receives the four averaged local positions (for reports). */
int ofm_replace4(double *p[4], size_t nframes, double local[4][3],
                 ofm_error *err);

#endif
