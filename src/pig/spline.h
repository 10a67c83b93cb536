/*
 * spline.h — the natural quintic interpolating spline through equally
 * spaced samples, and its second derivative at the knots: how Plug-in Gait
 * kinetics gets segment accelerations (Woltring's GCVSPL quintic with zero
 * smoothing; docs/kinetics.md).
 *
 * Owns: nothing allocated; the caller provides the scratch (see
 * ofm_spline5_work_size()).
 *
 * The spline s is the piecewise quintic, four times continuously
 * differentiable, with s(i) = y[i] at the knots i = 0 .. n-1 (unit
 * spacing) and s''' = s'''' = 0 at both ends: of all interpolants it has the
 * smallest integral of (s''')^2. On each interval its fourth derivative is
 * linear and its second derivative is the cubic spline through the knot
 * values M[i] = s''(i) whose second derivative is Q[i] = s''''(i), which
 * gives at every interior knot i (Δ² v = v[i-1] - 2 v[i] + v[i+1])
 *
 *   Δ² y = (M[i-1] + 4 M[i] + M[i+1]) / 6 - (7 Q[i-1] + 16 Q[i] + 7 Q[i+1]) / 360
 *   Δ² M = (Q[i-1] + 4 Q[i] + Q[i+1]) / 6
 *
 * (continuity of s' and of s'''), and at the ends Q = 0 and
 * M[1] - M[0] = Q[1] / 6, M[n-1] - M[n-2] = -Q[n-2] / 6 (s''' = 0). These
 * 2n equations in (M, Q) form a band matrix (3 sub- and 3 super-diagonals
 * when M[i], Q[i] are interleaved) solved by Gaussian elimination with
 * partial pivoting. With fewer than 3 knots the spline is the straight line
 * through them (M = 0); with 3 the parabola.
 *
 * For samples at spacing h the second derivative in the samples' unit is
 * M / h^2.
 */
#ifndef OFM_PIG_SPLINE_H
#define OFM_PIG_SPLINE_H

#include <stddef.h>

/* Doubles of scratch ofm_spline5_d2() needs for n knots and m series. */
size_t ofm_spline5_work_size(size_t n, size_t m);

/* Second derivatives at the knots of m splines at once (one factorisation):
 * y holds n rows of m values (row i = knot i, y[i * m + j] = series j),
 * d2 receives the same layout (may not alias y). work: at least
 * ofm_spline5_work_size(n, m) doubles. Every value must be finite (the
 * caller splits its data into runs of valid samples). Returns 0, or -1 when
 * the system is singular (it is not for finite data; the check is against
 * an arithmetic surprise) with d2 set to NaN. */
int ofm_spline5_d2(size_t n, size_t m, const double *y, double *d2, double *work);

/*
 * The smoothing spline chosen by generalised cross-validation: Woltring's
 * GCVSPL quintic in its GCV mode, which is what Vicon's centre-of-mass
 * accelerations are (docs/kinetics.md section 4). For m series of n knots
 * (y[i * stride + j], knot i, series j < m <= stride) with one common
 * smoothing parameter lambda, the smoothed knot values
 *     s = argmin |y - s|^2 + lambda * integral (s''')^2
 * (s''' of the natural quintic spline through s, unit knot spacing) with
 * lambda minimising the GCV function n |y - s|^2 / tr(I - A)^2 (A the
 * influence matrix, s = A y). Writes s into ys (same layout; may not alias
 * y) and returns lambda. lambda = 0 and ys = y bit for bit (interpolation)
 * when none of lambda = 1e-6, 1e-4, 1e-2, 1 has a GCV value below
 * the limit at lambda -> 0, which is the case for almost every trajectory
 * (docs/kinetics.md). Fewer than 8 knots: no smoothing. work: at least
 * ofm_spline5_gcv_work_size(n, m) doubles. The second derivatives then
 * come from ofm_spline5_d2() on ys.
 */
size_t ofm_spline5_gcv_work_size(size_t n, size_t m);
double ofm_spline5_gcv(size_t n, size_t m, size_t stride, const double *y, double *ys,
                       double *work);

/* ng such smoothings at once, group k's m series at y + k * m (ng * m <=
 * stride), into ys + k * m, each with its own lambda (into lambda[k],
 * unless lambda is NULL): bit for bit ng calls of ofm_spline5_gcv, the
 * factorisations of the scan (which do not depend on the data) made once
 * for all of them. The same work size as ofm_spline5_gcv's. */
void ofm_spline5_gcv_groups(size_t n, size_t ng, size_t m, size_t stride, const double *y,
                            double *ys, double *lambda, double *work);

#endif
