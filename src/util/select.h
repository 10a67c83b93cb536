/*
 * select.h — the k-th smallest of an array without sorting it (private to
 * libofm).
 *
 * Owns nothing; works in place on the caller's array.
 *
 * Hoare's selection with a median-of-three pivot: O(n) on average where a
 * sort is O(n log n), and the value a sort would put at v[k] (values that
 * compare equal are interchangeable; -0 and +0 compare equal, so of the
 * two either may come back). v is left reordered so that v[0..k) holds the
 * k smallest. NaN must not be in v (callers filter it out).
 */
#ifndef OFM_UTIL_SELECT_H
#define OFM_UTIL_SELECT_H

#include <stddef.h>

/* The k-th smallest (0-based, k < n) of v[0..n). */
float ofm_select_kth_f(float *v, size_t n, size_t k);
double ofm_select_kth_d(double *v, size_t n, size_t k);

/* The median of v[0..n) (n > 0; v reordered): the middle value, or the
 * mean of the two middle ones, (a + b) / 2 in double. */
double ofm_median_f(float *v, size_t n);
double ofm_median_d(double *v, size_t n);

/* ofm_median_f's value for values that are all +0 or more (distances),
 * found from the values' bits (for such floats their order as unsigned
 * integers), eight bits at a time from the highest bit in which they
 * differ: no comparison whose branch the processor must guess, where the
 * selection above mispredicts about one in two. v's contents are
 * overwritten (not a permutation of them). When a value has its sign bit
 * set (negative, -0), ofm_median_f itself. NaN must not be in v; n = 0
 * gives NaN. */
double ofm_median_nonneg_f(float *v, size_t n);

/* A sliding window's values kept sorted, for a median per position in
 * O(window) instead of a selection over the window each time: v[0..*n)
 * ascending (NaN must not be added). insert adds x after the values equal
 * to it; remove takes out one value with x's bits (-0 and +0 told apart),
 * or, when none has them, one that compares equal (x must be there).
 * ofm_sorted_median gives ofm_median_d's value of v[0..n) (n > 0). */
void ofm_sorted_insert(double *v, size_t *n, double x);
void ofm_sorted_remove(double *v, size_t *n, double x);
double ofm_sorted_median(const double *v, size_t n);

#endif
