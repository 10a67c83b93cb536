/*
 * spline.c — natural quintic interpolating spline, second derivative at the
 * knots (spline.h has the equations).
 */
#include "pig/spline.h"

#include <math.h>
#include <string.h>

/* The band: KL sub-diagonals, KU super-diagonals; elimination with row
 * exchanges widens the upper part by KL, so a row stores the columns
 * r - KL .. r + KU + KL. */
enum { KL = 3, KU = 3, W = 2 * KL + KU + 1 };

size_t ofm_spline5_work_size(size_t n, size_t m)
{
    return 2 * n * (W + m);
}

/* Element (r, c) of the band matrix ab (the caller keeps c in range). */
#define AB(r, c) ab[(r) * W + (c) + KL - (r)]

/* Rows 2i and 2i + 1 of the system for knot i (unknowns M[i] in column 2i,
 * Q[i] in column 2i + 1); the right-hand sides are set by the caller. */
static void fill_rows(double *ab, size_t n, size_t i)
{
    size_t r = 2 * i, mi = 2 * i, qi = 2 * i + 1;
    if (i == 0) {
        /* s'''(0) = M[1] - M[0] - (2 Q[0] + Q[1]) / 6 = 0, Q[0] = 0 */
        AB(r, mi) = -1.0;
        AB(r, qi) = -2.0 / 6.0;
        AB(r, mi + 2) = 1.0;
        AB(r, qi + 2) = -1.0 / 6.0;
        AB(r + 1, qi) = 1.0;
    } else if (i == n - 1) {
        /* s'''(n-1) = M[n-1] - M[n-2] + (Q[n-2] + 2 Q[n-1]) / 6 = 0 */
        AB(r, mi - 2) = -1.0;
        AB(r, qi - 2) = 1.0 / 6.0;
        AB(r, mi) = 1.0;
        AB(r, qi) = 2.0 / 6.0;
        AB(r + 1, qi) = 1.0;
    } else {
        /* continuity of s': the data row */
        AB(r, mi - 2) = 1.0 / 6.0;
        AB(r, mi) = 4.0 / 6.0;
        AB(r, mi + 2) = 1.0 / 6.0;
        AB(r, qi - 2) = -7.0 / 360.0;
        AB(r, qi) = -16.0 / 360.0;
        AB(r, qi + 2) = -7.0 / 360.0;
        /* continuity of s''' */
        AB(r + 1, mi - 2) = 1.0;
        AB(r + 1, mi) = -2.0;
        AB(r + 1, mi + 2) = 1.0;
        AB(r + 1, qi - 2) = -1.0 / 6.0;
        AB(r + 1, qi) = -4.0 / 6.0;
        AB(r + 1, qi + 2) = -1.0 / 6.0;
    }
}

int ofm_spline5_d2(size_t n, size_t m, const double *y, double *d2, double *work)
{
    if (n < 3) {
        for (size_t k = 0; k < n * m; k++)
            d2[k] = 0.0;
        return 0;
    }
    size_t nr = 2 * n;
    double *ab = work, *b = work + nr * W;
    memset(ab, 0, nr * W * sizeof *ab);
    memset(b, 0, nr * m * sizeof *b);
    for (size_t i = 0; i < n; i++) {
        fill_rows(ab, n, i);
        if (i > 0 && i < n - 1)
            for (size_t j = 0; j < m; j++)
                b[2 * i * m + j] = y[(i - 1) * m + j] - 2.0 * y[i * m + j] + y[(i + 1) * m + j];
    }
    /* Gaussian elimination with partial pivoting inside the band */
    for (size_t k = 0; k < nr; k++) {
        size_t last = k + KL < nr - 1 ? k + KL : nr - 1;
        size_t cend = k + KU + KL < nr - 1 ? k + KU + KL : nr - 1;
        size_t p = k;
        for (size_t r = k + 1; r <= last; r++)
            if (fabs(AB(r, k)) > fabs(AB(p, k)))
                p = r;
        if (!(fabs(AB(p, k)) > 0.0))
            goto singular;
        if (p != k) {
            for (size_t c = k; c <= cend; c++) {
                double t = AB(k, c);
                AB(k, c) = AB(p, c);
                AB(p, c) = t;
            }
            for (size_t j = 0; j < m; j++) {
                double t = b[k * m + j];
                b[k * m + j] = b[p * m + j];
                b[p * m + j] = t;
            }
        }
        for (size_t r = k + 1; r <= last; r++) {
            double l = AB(r, k) / AB(k, k);
            if (l == 0.0)
                continue;
            AB(r, k) = 0.0;
            for (size_t c = k + 1; c <= cend; c++)
                AB(r, c) -= l * AB(k, c);
            for (size_t j = 0; j < m; j++)
                b[r * m + j] -= l * b[k * m + j];
        }
    }
    /* back substitution; the solution overwrites b */
    for (size_t k = nr; k-- > 0;) {
        size_t cend = k + KU + KL < nr - 1 ? k + KU + KL : nr - 1;
        for (size_t j = 0; j < m; j++) {
            double s = b[k * m + j];
            for (size_t c = k + 1; c <= cend; c++)
                s -= AB(k, c) * b[c * m + j];
            b[k * m + j] = s / AB(k, k);
        }
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < m; j++)
            d2[i * m + j] = b[2 * i * m + j];
    return 0;
singular:
    for (size_t k = 0; k < n * m; k++)
        d2[k] = NAN;
    return -1;
}
