/*
 * detmath.h — the elementary functions the model uses, giving the same
 * bits on every platform (private to libofm).
 *
 * C libraries round sin, cos, atan2, asin, log and pow differently in the
 * last bit (measured: MinGW-w64/msvcrt against glibc differ in 0.1 % of
 * sin/atan2 results and 6 % of asin, by 1 ulp; its pow(10, k) up to 8 ulp
 * and its fma is not exact), and one ulp can change a printed digit. These
 * use only IEEE-754 +, -, *, /, sqrt and exact operations (floor, frexp,
 * ldexp, fmod), so the Windows build writes byte-identical C3D and CSV
 * files. Accuracy: within about 1 ulp (tests/test_detmath.c measures it
 * against long double references).
 *
 * Build requirement: no FMA contraction (-ffp-contract=off; CMake sets it),
 * round-to-nearest, SSE2 doubles (every x86-64 and AArch64 compiler).
 *
 * Owns nothing; every function is pure.
 */
#ifndef OFM_DETMATH_H
#define OFM_DETMATH_H

#include <stddef.h>

double dm_sin(double x);
double dm_cos(double x);
/* sin and cos of x in one reduction. */
void dm_sincos(double x, double *s, double *c);
double dm_atan2(double y, double x);
/* r[i] = dm_atan2(y[i], x[i]) for n values, the same bits; the divisions
 * of neighbouring values overlap. r may be y or x. */
void dm_atan2_n(double *r, const double *y, const double *x, size_t n);
double dm_asin(double x);
/* y[i] = dm_asin(x[i]), bit for bit, for n values (y and x may be the
 * same array): the series of several values evaluated side by side. */
void dm_asin_n(double *y, const double *x, size_t n);
double dm_log(double x);
/* sqrt(x^2 + y^2), scaled against overflow and underflow. */
double dm_hypot(double x, double y);

/* 10^k, correctly rounded for |k| <= 22, else by repeated steps. */
double dm_pow10(int k);

/* floor(log10(x)) for finite x > 0 (the decade of x), 0 otherwise. */
int dm_decade(double x);

/* The sign (-1, 0, 1) of the exact a * b - c, without fma(). */
int dm_mul_err_sign(double a, double b, double c);

#endif
