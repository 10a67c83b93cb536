/*
 * gait_stats.h — the mean and SD the cycle and band code share (private
 * to libofm). Owns nothing.
 */
#ifndef OFM_GAIT_STATS_H
#define OFM_GAIT_STATS_H

#include <stddef.h>

#include "ofm/cycles.h"

/* Mean and sample SD (n - 1 in the denominator; 0 for one value; both NaN
 * for none) of v[0..n), in two passes (cycles.c). */
void gait_mean_sd(const double *v, size_t n, double *m, double *sd);

/* 1 when the cycle's stride time is one a person walks with (0.4 to 6 s:
 * cadence 300 to 20 steps/min); cycles outside count in no mean. */
int gait_stride_plausible(const ofm_cycle *cy);

/* 1 when cycle i counts in channel ch's means (the cycle means, the
 * normative band): a plausible stride, the channel present in its trial
 * and every point valid, but for a kinetic channel's edge points (ofm/cycles.h).
 * Else 0 and why (one line) into why[size]. The
 * one rule of ofm_cycles_compute_means() and ofm_band_from_cycles(). */
int gait_cycle_usable(const ofm_cycles *s, size_t i, size_t ch, char *why, size_t size);

#endif
