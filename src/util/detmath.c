/* detmath.c — platform-independent elementary functions (see detmath.h).
 *
 * sin/cos: reduction by pi/2 in three pieces (Cody and Waite), then the
 * Taylor series on [-pi/4, pi/4] (terms to x^17 / x^18: the remainder is
 * below 1e-19 relative). atan: atan(k/8) from a table (double-double) plus
 * the series of atan((x - k/8) / (1 + x k/8)) with |t| <= 1/16 (to t^15).
 * asin x = atan2(x, sqrt((1 - x)(1 + x))). log: 2 atanh((m-1)/(m+1)).
 * The constants were computed to 80 digits and rounded to the nearest
 * double; the hex form is exact. */
#include "util/detmath.h"

#include <math.h>

/* pi/2 = PIO2_1 + PIO2_2 + PIO2_3: the first two have 33 significant bits,
 * so n * PIO2_1 and n * PIO2_2 are exact for |n| < 2^20. */
static const double PIO2_1 = 0x1.921fb544p+0;
static const double PIO2_2 = 0x1.0b4611a6p-34;
static const double PIO2_3 = 0x1.3198a2e037073p-69;
static const double INVPIO2 = 0x1.45f306dc9c883p-1;
static const double PI_HI = 0x1.921fb54442d18p+1, PI_LO = 0x1.1a62633145c07p-53;
static const double PIO2_HI = 0x1.921fb54442d18p+0, PIO2_LO = 0x1.1a62633145c07p-54;
static const double PIO4_HI = 0x1.921fb54442d18p-1;
/* ln 2 = LN2_HI + LN2_LO; LN2_HI has 32 bits: e * LN2_HI exact for |e| < 2^21 */
static const double LN2_HI = 0x1.62e42feep-1, LN2_LO = 0x1.a39ef35793c76p-33;

/* atan(k/8), k = 0..8, as hi + lo */
static const double ATAN_HI[9] = {
    0.0, 0x1.fd5ba9aac2f6ep-4, 0x1.f5b75f92c80ddp-3, 0x1.6f61941e4def1p-2,
    0x1.dac670561bb4fp-2, 0x1.1e00babdefeb4p-1, 0x1.4978fa3269ee1p-1,
    0x1.700a7c5784634p-1, 0x1.921fb54442d18p-1};
static const double ATAN_LO[9] = {
    0.0, -0x1.cd37686760c17p-59, 0x1.8ab6e3cf7afbdp-57, -0x1.c63aae6f6e918p-56,
    0x1.a2b7f222f65e2p-56, -0x1.928df287a668fp-58, 0x1.2419a87f2a458p-56,
    -0x1.8c34d25aadef6p-56, 0x1.1a62633145c07p-55};

/* 1/n! */
static const double F3 = 0x1.5555555555555p-3, F4 = 0x1.5555555555555p-5,
                    F5 = 0x1.1111111111111p-7, F6 = 0x1.6c16c16c16c17p-10,
                    F7 = 0x1.a01a01a01a01ap-13, F8 = 0x1.a01a01a01a01ap-16,
                    F9 = 0x1.71de3a556c734p-19, F10 = 0x1.27e4fb7789f5cp-22,
                    F11 = 0x1.ae64567f544e4p-26, F12 = 0x1.1eed8eff8d898p-29,
                    F13 = 0x1.6124613a86d09p-33, F14 = 0x1.93974a8c07c9dp-37,
                    F15 = 0x1.ae7f3e733b81fp-41, F16 = 0x1.ae7f3e733b81fp-45,
                    F17 = 0x1.952c77030ad4ap-49, F18 = 0x1.6827863b97d97p-53;
/* 1/n, n odd */
static const double I3 = 0x1.5555555555555p-2, I5 = 0x1.999999999999ap-3,
                    I7 = 0x1.2492492492492p-3, I9 = 0x1.c71c71c71c71cp-4,
                    I11 = 0x1.745d1745d1746p-4, I13 = 0x1.3b13b13b13b14p-4,
                    I15 = 0x1.1111111111111p-4, I17 = 0x1.e1e1e1e1e1e1ep-5,
                    I19 = 0x1.af286bca1af28p-5, I21 = 0x1.8618618618618p-5,
                    I23 = 0x1.642c8590b2164p-5;

/* sin(x + y) for |x| <= pi/4, |y| tiny (the reduction's tail). */
static double k_sin(double x, double y)
{
    double z = x * x;
    double p = -F3 + z * (F5 + z * (-F7 + z * (F9 + z * (-F11 + z * (F13 + z * (-F15 + z * F17))))));
    /* x + x z p, plus y cos(x) ~ y (1 - z/2) */
    return x + (x * z * p + y * (1.0 - 0.5 * z));
}

/* cos(x + y) for |x| <= pi/4. */
static double k_cos(double x, double y)
{
    double z = x * x;
    double q = F4 + z * (-F6 + z * (F8 + z * (-F10 + z * (F12 + z * (-F14 + z * (F16 - z * F18))))));
    double hz = 0.5 * z;
    double w = 1.0 - hz;
    /* (1 - w) - hz is w's rounding error, exactly */
    return w + (((1.0 - w) - hz) + (z * z * q - x * y));
}

/* x = n pi/2 + (*r + *rr), |*r| <= ~pi/4; returns n mod 4. */
static int reduce(double x, double *r, double *rr)
{
    if (fabs(x) <= PIO4_HI) {
        *r = x;
        *rr = 0.0;
        return 0;
    }
    if (!(fabs(x) < 0x1p19 * PIO2_HI)) {
        /* huge (not expected from angles): fold into [-2pi, 2pi] first;
         * fmod is exact, so this stays deterministic */
        x = fmod(x, 2.0 * PI_HI);
    }
    double n = floor(x * INVPIO2 + 0.5);
    double t = x - n * PIO2_1;     /* exact */
    double u = n * PIO2_2;         /* exact */
    double a = t - u;
    double e = (t - a) - u;        /* the subtraction's rounding error */
    double w = n * PIO2_3;
    *r = a - w;
    *rr = ((a - *r) - w) + e;
    return (int)(n - 4.0 * floor(n * 0.25));
}

void dm_sincos(double x, double *s, double *c)
{
    if (!isfinite(x)) {
        *s = *c = x - x; /* NaN */
        return;
    }
    double r, rr;
    int q = reduce(x, &r, &rr);
    double sr = k_sin(r, rr), cr = k_cos(r, rr);
    switch (q) {
    case 0:
        *s = sr;
        *c = cr;
        break;
    case 1:
        *s = cr;
        *c = -sr;
        break;
    case 2:
        *s = -sr;
        *c = -cr;
        break;
    default:
        *s = -cr;
        *c = sr;
        break;
    }
}

double dm_sin(double x)
{
    double s, c;
    if (fabs(x) < 0x1p-27)
        return x; /* sin x = x to the last bit (keeps -0) */
    dm_sincos(x, &s, &c);
    return s;
}

double dm_cos(double x)
{
    double s, c;
    dm_sincos(x, &s, &c);
    return c;
}

/* atan(t) - t for |t| <= 1/16: the series to t^15 (t^17/17 < 1e-19 t). */
static double atan_corr(double t)
{
    double z = t * t;
    double p = -I3 + z * (I5 + z * (-I7 + z * (I9 + z * (-I11 + z * (I13 - z * I15)))));
    return t * z * p;
}

/* Dekker: a b = *p + *e exactly (Veltkamp split at 27 bits; no overflow
 * for |a|, |b| < 2^995). */
static void two_prod(double a, double b, double *p, double *e)
{
    const double SPLIT = 134217729.0; /* 2^27 + 1 */
    double ca = SPLIT * a, cb = SPLIT * b;
    double ah = ca - (ca - a), al = a - ah;
    double bh = cb - (cb - b), bl = b - bh;
    *p = a * b;
    *e = ((ah * bh - *p) + ah * bl + al * bh) + al * bl;
}

/* atan(x + dx) for 0 <= x <= 1, dx a tiny tail: atan(k/8) + atan(t),
 * t = (x - k/8) / (1 + x k/8), |t| <= 1/16 (x - k/8 is exact by
 * Sterbenz), plus dx / (1 + x^2). */
static double atan_le1(double x, double dx)
{
    int k = (int)(8.0 * x + 0.5); /* floor: 8x + 0.5 >= 0.5 here */
    double tail = dx / (1.0 + x * x);
    if (k == 0)
        return x + (atan_corr(x) + tail);
    double c = 0.125 * (double)k;
    double t = (x - c) / (1.0 + x * c);
    return ATAN_HI[k] + (ATAN_LO[k] + (t + (atan_corr(t) + tail)));
}

/* a / b (0 < a <= b finite) as q + dq: dq = (a - q b) / b from the exact
 * remainder; when b q would overflow the split, dq = 0. */
static double div_tail(double a, double b, double q)
{
    if (b > 0x1p990 || q < 0x1p-900)
        return 0.0;
    double p, e;
    two_prod(q, b, &p, &e);
    return ((a - p) - e) / b;
}

/* dm_atan2's main path (x, y finite and non-zero), last step: from a =
 * atan(q), q = min(|x|, |y|) / max(|x|, |y|) (sw: |y| > |x|), the angle in
 * its quadrant. Shared with dm_atan2_n. */
static inline double atan2_quadrant(double a, int sw, int xneg, int yneg)
{
    if (sw)
        a = PIO2_HI - (a - PIO2_LO);
    double r = xneg ? PI_HI - (a - PI_LO) : a;
    return yneg ? -r : r;
}

double dm_atan2(double y, double x)
{
    if (isnan(x) || isnan(y))
        return x + y;
    int yneg = signbit(y) != 0, xneg = signbit(x) != 0;
    double r;
    if (y == 0.0) {
        if (!xneg)
            return y; /* +-0 */
        return yneg ? -(PI_HI) : PI_HI;
    }
    if (x == 0.0)
        return yneg ? -PIO2_HI : PIO2_HI;
    if (isinf(x)) {
        if (isinf(y))
            r = xneg ? 3.0 * PIO4_HI : PIO4_HI;
        else
            r = xneg ? PI_HI : 0.0;
        return yneg ? -r : r;
    }
    if (isinf(y))
        return yneg ? -PIO2_HI : PIO2_HI;
    double ay = fabs(y), ax = fabs(x);
    int sw = !(ay <= ax);
    double num = sw ? ax : ay, den = sw ? ay : ax, q = num / den;
    return atan2_quadrant(atan_le1(q, div_tail(num, den, q)), sw, xneg, yneg);
}

/* The lanes of dm_atan2_n and dm_asin_n: each kernel below does, lane by
 * lane, the same operations in the same order as its scalar function, with
 * no branch, so that the compiler may run several lanes in one vector
 * instruction (same IEEE operations, so the same bits). */
enum { DM_LANES = 8 };

/* dq[l] = div_tail(num[l], den[l], q[l]), the test a select. */
static void div_tail_lanes(double *restrict dq, const double *restrict num,
                           const double *restrict den, const double *restrict q)
{
    for (size_t l = 0; l < DM_LANES; l++) {
        double p, e;
        two_prod(q[l], den[l], &p, &e);
        double d = ((num[l] - p) - e) / den[l];
        int none = (den[l] > 0x1p990) | (q[l] < 0x1p-900);
        dq[l] = none ? 0.0 : d;
    }
}

/* a[l] = atan_le1(q[l], dq[l]) for 0 <= q[l] <= 1. atan_le1's k = 0 branch
 * is the general sum here with c = 0 and the table's zeros: t = (q - 0) /
 * (1 + q 0) = q exactly, and 0 + (0 + s) = s for s > 0 (and for s = +0). */
static void atan_le1_lanes(double *restrict a, const double *restrict q,
                           const double *restrict dq)
{
    double c[DM_LANES], hi[DM_LANES], lo[DM_LANES];
    for (size_t l = 0; l < DM_LANES; l++) {
        int k = (int)(8.0 * q[l] + 0.5);
        c[l] = 0.125 * (double)k;
        hi[l] = ATAN_HI[k];
        lo[l] = ATAN_LO[k];
    }
    for (size_t l = 0; l < DM_LANES; l++) {
        double x = q[l];
        double tail = dq[l] / (1.0 + x * x);
        double t = (x - c[l]) / (1.0 + x * c[l]);
        double z = t * t;
        double p = -I3 + z * (I5 + z * (-I7 + z * (I9 + z * (-I11 + z * (I13 - z * I15)))));
        a[l] = hi[l] + (lo[l] + (t + (t * z * p + tail)));
    }
}

void dm_atan2_n(double *r, const double *y, const double *x, size_t n)
{
    for (size_t i0 = 0; i0 < n; i0 += DM_LANES) {
        size_t k = n - i0 < DM_LANES ? n - i0 : DM_LANES;
        double num[DM_LANES], den[DM_LANES], q[DM_LANES], dq[DM_LANES], a[DM_LANES];
        int main_path[DM_LANES], sw[DM_LANES], xneg[DM_LANES], yneg[DM_LANES];
        /* dm_atan2's main path (both finite and non-zero) lane by lane;
         * the other values, and the lanes past n (num 0, den 1: q = 0),
         * through dm_atan2 itself or not at all */
        for (size_t l = 0; l < DM_LANES; l++) {
            double yy = l < k ? y[i0 + l] : 0.0, xx = l < k ? x[i0 + l] : 0.0;
            main_path[l] = isfinite(yy) && isfinite(xx) && yy != 0.0 && xx != 0.0;
            xneg[l] = signbit(xx) != 0;
            yneg[l] = signbit(yy) != 0;
            double ay = fabs(yy), ax = fabs(xx);
            sw[l] = !(ay <= ax);
            num[l] = main_path[l] ? (sw[l] ? ax : ay) : 0.0;
            den[l] = main_path[l] ? (sw[l] ? ay : ax) : 1.0;
        }
        for (size_t l = 0; l < DM_LANES; l++)
            q[l] = num[l] / den[l];
        div_tail_lanes(dq, num, den, q);
        atan_le1_lanes(a, q, dq);
        for (size_t l = 0; l < k; l++) {
            size_t i = i0 + l;
            r[i] = main_path[l] ? atan2_quadrant(a[l], sw[l], xneg[l], yneg[l])
                                : dm_atan2(y[i], x[i]);
        }
    }
}

/* asin(w) for 0 <= w <= 1/2: w + w z P(z), P the Taylor series of asin
 * (coefficients C(2n, n) / (4^n (2n + 1)), to z^26: the rest is below
 * 1e-17 w). */
static const double ASIN_C[26] = {
    0x1.5555555555555p-3, 0x1.3333333333333p-4, 0x1.6db6db6db6db7p-5,
    0x1.f1c71c71c71c7p-6, 0x1.6e8ba2e8ba2e9p-6, 0x1.1c4ec4ec4ec4fp-6,
    0x1.c99999999999ap-7, 0x1.7a87878787878p-7, 0x1.3fde50d79435ep-7,
    0x1.12ef3cf3cf3cfp-7, 0x1.df3bd37a6f4dfp-8, 0x1.a6863d70a3d71p-8,
    0x1.782dda12f684cp-8, 0x1.51ba308d3dcb1p-8, 0x1.31683bdef7bdfp-8,
    0x1.15ee9d45d1746p-8, 0x1.fcaf8fb6db6dbp-9, 0x1.d3d2a8e0dd67dp-9,
    0x1.b026f57b13b14p-9, 0x1.90cb77f60c7cep-9, 0x1.750de64d7d05fp-9,
    0x1.5c5f56efaaaabp-9, 0x1.464c0950f7d47p-9, 0x1.3275586c5f2f0p-9,
    0x1.208d3570ae5a6p-9, 0x1.1052bc5fa960ap-9};

static double asin_series(double w)
{
    double z = w * w, p = ASIN_C[25];
    for (int i = 24; i >= 0; i--)
        p = ASIN_C[i] + z * p;
    return w + w * z * p;
}

/* asin x in three steps, shared by dm_asin and dm_asin_n: asin_prep
 * returns 1 with *y set when x needs no series (NaN, |x| > 1, tiny);
 * else the series' argument *w (|x|, or sqrt((1 - |x|) / 2) with its
 * rounding error *cw for |x| > 1/2: asin x = pi/2 - 2 asin(w)), and
 * asin_finish makes asin x of the series' value. */
static int asin_prep(double x, double *y, double *w, double *cw)
{
    *w = *cw = 0.0;
    if (isnan(x)) {
        *y = x + x;
        return 1;
    }
    double ax = fabs(x);
    if (ax > 1.0) {
        *y = NAN;
        return 1;
    }
    if (ax < 0x1p-27) {
        *y = x;
        return 1;
    }
    if (ax <= 0.5) {
        *w = ax;
        return 0;
    }
    /* w's rounding error corrected from the exact w^2 (1 - x is exact) */
    double z = (1.0 - ax) * 0.5;
    *w = sqrt(z);
    if (*w > 0.0) {
        double p, e;
        two_prod(*w, *w, &p, &e);
        *cw = ((z - p) - e) / (2.0 * *w);
    }
    return 0;
}

static double asin_finish(double x, double series, double cw)
{
    double r = series;
    if (fabs(x) > 0.5)
        r = PIO2_HI - (2.0 * (series + cw) - PIO2_LO);
    return x < 0 ? -r : r;
}

double dm_asin(double x)
{
    double y, w, cw;
    if (asin_prep(x, &y, &w, &cw))
        return y;
    return asin_finish(x, asin_series(w), cw);
}

/* p[l] = the series' sum for z[l] = w[l]^2: asin_series's steps. */
static void asin_series_lanes(double *restrict s, const double *restrict w)
{
    double z[DM_LANES], p[DM_LANES];
    for (size_t l = 0; l < DM_LANES; l++) {
        z[l] = w[l] * w[l];
        p[l] = ASIN_C[25];
    }
    for (int c = 24; c >= 0; c--) {
        double cc = ASIN_C[c];
        for (size_t l = 0; l < DM_LANES; l++)
            p[l] = cc + z[l] * p[l];
    }
    for (size_t l = 0; l < DM_LANES; l++)
        s[l] = w[l] + w[l] * z[l] * p[l];
}

void dm_asin_n(double *y, const double *x, size_t n)
{
    for (size_t i0 = 0; i0 < n; i0 += DM_LANES) {
        size_t k = n - i0 < DM_LANES ? n - i0 : DM_LANES;
        double w[DM_LANES], cw[DM_LANES], s[DM_LANES];
        int done[DM_LANES];
        for (size_t l = 0; l < DM_LANES; l++) {
            w[l] = cw[l] = 0.0;
            done[l] = l >= k || asin_prep(x[i0 + l], &y[i0 + l], &w[l], &cw[l]);
        }
        asin_series_lanes(s, w);
        for (size_t l = 0; l < k; l++)
            if (!done[l])
                y[i0 + l] = asin_finish(x[i0 + l], s[l], cw[l]);
    }
}

double dm_log(double x)
{
    if (isnan(x))
        return x + x;
    if (x < 0.0)
        return NAN;
    if (x == 0.0)
        return -INFINITY;
    if (isinf(x))
        return x;
    int e;
    double m = frexp(x, &e); /* x = m 2^e, 0.5 <= m < 1 */
    if (m < 0x1.6a09e667f3bcdp-1) { /* m into [sqrt(1/2), sqrt(2)) */
        m *= 2.0;
        e--;
    }
    double f = m - 1.0; /* exact */
    double s = f / (2.0 + f);
    double z = s * s;
    /* log m = 2 atanh(s) = f - (f^2/2 - s (f^2/2 + R)), R = 2z/3 + 2z^2/5
     * + ... (|s| < 0.172: to z^11), which keeps the leading f exact */
    double p = I3 + z * (I5 + z * (I7 + z * (I9 + z * (I11 + z * (I13 + z * (I15 + z * (I17 + z * (I19 + z * (I21 + z * I23)))))))));
    double hfsq = 0.5 * f * f;
    double lm = f - (hfsq - s * (hfsq + 2.0 * z * p));
    double de = (double)e;
    return de * LN2_HI + (de * LN2_LO + lm);
}

double dm_hypot(double x, double y)
{
    if (isinf(x) || isinf(y))
        return INFINITY;
    if (isnan(x) || isnan(y))
        return x + y;
    x = fabs(x);
    y = fabs(y);
    double m = x > y ? x : y;
    if (m > 0x1p500) /* powers of two: exact scaling */
        return ldexp(sqrt(ldexp(x, -600) * ldexp(x, -600) + ldexp(y, -600) * ldexp(y, -600)), 600);
    if (m < 0x1p-500 && m > 0.0)
        return ldexp(sqrt(ldexp(x, 600) * ldexp(x, 600) + ldexp(y, 600) * ldexp(y, 600)), -600);
    return sqrt(x * x + y * y);
}

double dm_pow10(int k)
{
    static const double P[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                 1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    if (k >= 0 && k <= 22)
        return P[k];
    if (k < 0 && k >= -22)
        return 1.0 / P[-k]; /* one correctly rounded division */
    double v = 1.0;
    if (k > 0) {
        for (; k > 22; k -= 22)
            v *= P[22];
        return v * P[k];
    }
    for (; k < -22; k += 22)
        v /= P[22];
    return v / P[-k];
}

int dm_decade(double x)
{
    if (!(x > 0.0) || isinf(x))
        return 0;
    int be;
    frexp(x, &be); /* 2^(be-1) <= x < 2^be */
    int t = (be - 1) * 1233; /* log10(2) ~ 1233/4096 */
    int d = t >= 0 ? t / 4096 : -((-t + 4095) / 4096);
    while (d > -400 && x < dm_pow10(d))
        d--;
    while (d < 400 && x >= dm_pow10(d + 1))
        d++;
    return d;
}

int dm_mul_err_sign(double a, double b, double c)
{
    double p, err;
    two_prod(a, b, &p, &err); /* a b = p + err exactly */
    /* p - c is exact when c is within a factor 2 of p (Sterbenz), as for
     * the rounded product itself; a non-zero sum never rounds to 0 */
    double d = (p - c) + err;
    return (d > 0) - (d < 0);
}
