/*
 * gait_stats.h — the mean and SD the cycle and band code share (private
 * to libofm). Owns nothing.
 */
#ifndef OFM_GAIT_STATS_H
#define OFM_GAIT_STATS_H

#include <stddef.h>

/* Mean and sample SD (n - 1 in the denominator; 0 for one value; both NaN
 * for none) of v[0..n), in two passes (cycles.c). */
void gait_mean_sd(const double *v, size_t n, double *m, double *sd);

#endif
