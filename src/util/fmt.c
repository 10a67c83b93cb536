/* fmt.c — "%.*g" and "%ld" without printf (see fmt.h). */
#include "util/fmt.h"

#include "util/detmath.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* 10^0 .. 10^22: every one is exactly a double. */
static const double POW10[23] = {
    1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

static const char DIGITS2[201] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

static size_t fallback(char *buf, double v, int prec)
{
    int n = snprintf(buf, OFM_FMT_G_SIZE, "%.*g", prec, v);
    return n > 0 ? (size_t)n : 0;
}

/* a * 10^k rounded to a double; -1 when 10^|k| is not exact. */
static int scale(double a, int k, double *hi)
{
    if (k > 22 || k < -22)
        return -1;
    *hi = k >= 0 ? a * POW10[k] : a / POW10[-k];
    return 0;
}

/* The sign of a * 10^k - hi, hi being scale()'s result: the product's
 * error or the division's remainder, exact without fma() (MinGW-w64's fma
 * is not exact; detmath.h). */
static int error_sign(double a, int k, double hi)
{
    return k >= 0 ? dm_mul_err_sign(a, POW10[k], hi) : -dm_mul_err_sign(hi, POW10[-k], a);
}

/* The first `prec` significant digits of a > 0, rounded half to even as
 * printf rounds, in *digits, and the decimal exponent of the first digit in
 * *exp10. 0, or -1 when the value is outside the exact range. */
static int digits_of(double a, int prec, uint64_t *digits, int *exp10)
{
    double lowb = POW10[prec - 1], highb = POW10[prec];
    uint64_t bits;
    memcpy(&bits, &a, sizeof bits);
    /* a is normal here: 2^(be-1) <= a < 2^be, as frexp() gives */
    int be = (int)((bits >> 52) & 0x7ff) - 1022;
    /* floor(log10(2^(be-1))) = floor((be-1) * 1233 / 4096): the decimal
     * exponent, or one less */
    int t = (be - 1) * 1233;
    int e = t >= 0 ? t / 4096 : -((-t + 4095) / 4096);
    int dir = 0;
    double hi = 0;
    for (int tries = 0;; tries++) {
        if (tries > 3 || scale(a, prec - 1 - e, &hi) != 0)
            return -1;
        if (hi < lowb && dir >= 0 && tries < 3) {
            e--; /* hi < 10^(prec-1) means the exact value is too */
            dir = 1;
        } else if (hi > highb && dir <= 0 && tries < 3) {
            e++;
            dir = -1;
        } else {
            break;
        }
    }
    if (hi < lowb || hi > highb)
        return -1;
    /* hi < 10^15 < 2^53: the integer part and the fraction are exact, and
     * the fraction is a multiple of hi's ulp, as 0.5 is; hi is within half
     * an ulp of the exact value, so only a fraction of exactly 0.5 needs
     * the rounding error's sign. */
    uint64_t n = (uint64_t)hi;
    double frac = hi - (double)n;
    int up;
    if (frac > 0.5)
        up = 1;
    else if (frac < 0.5)
        up = 0;
    else {
        int s = error_sign(a, prec - 1 - e, hi);
        up = s != 0 ? s > 0 : (int)(n & 1); /* an exact tie: to even */
    }
    n += (uint64_t)up;
    if ((double)n >= highb) { /* 999..9.5 rounded to 10^prec */
        n /= 10;
        e++;
    }
    *digits = n;
    *exp10 = e;
    return 0;
}

size_t ofm_fmt_g(char *buf, double v, int prec)
{
    if (v == 0 && prec >= 1) { /* "%.*g" of a zero is "0" or "-0" */
        size_t len = 0;
        if (signbit(v))
            buf[len++] = '-';
        buf[len++] = '0';
        buf[len] = '\0';
        return len;
    }
    if (prec < 1 || prec > 15 || !isfinite(v))
        return fallback(buf, v, prec);
    double a = fabs(v);
    if (a < 1e-14 || a > 1e22)
        return fallback(buf, v, prec);
    uint64_t n;
    int e;
    if (digits_of(a, prec, &n, &e) != 0)
        return fallback(buf, v, prec);

    /* the digits, two at a time from a table, in 32-bit arithmetic for
     * the low nine (n < 10^15); dig[prec..] stay '0' so that the fixed
     * 16-byte copies below read only set bytes */
    char dig[32];
    memset(dig, '0', sizeof dig);
    int i = prec;
    uint32_t lo9, hi6;
    if (prec <= 9) {
        lo9 = (uint32_t)n;
        hi6 = 0;
    } else {
        lo9 = (uint32_t)(n % 1000000000u);
        hi6 = (uint32_t)(n / 1000000000u);
    }
    for (int k = 0; i >= 2 && k < 4; k++) {
        const char *d2 = DIGITS2 + 2 * (lo9 % 100);
        lo9 /= 100;
        dig[--i] = d2[1];
        dig[--i] = d2[0];
    }
    if (i > 0 && i >= prec - 8) { /* the ninth digit from the bottom */
        dig[--i] = (char)('0' + lo9);
    }
    while (i >= 2) {
        const char *d2 = DIGITS2 + 2 * (hi6 % 100);
        hi6 /= 100;
        dig[--i] = d2[1];
        dig[--i] = d2[0];
    }
    if (i == 1)
        dig[0] = (char)('0' + hi6);
    int nd = prec; /* significant digits left after trailing zeros go */
    while (nd > 1 && dig[nd - 1] == '0')
        nd--;

    /* assembled in out with fixed-size copies (no per-character loop, no
     * variable-length memcpy call), then OFM_FMT_G_SIZE bytes to buf: the
     * longest result, "-d.dddddddddddddde-ddd", is 22 bytes */
    char out[64];
    char *q = out;
    if (v < 0)
        *q++ = '-';
    size_t len;
    if (e < prec && e >= -4) { /* %f style */
        if (e < 0) {
            memcpy(q, "0.000000", 8); /* "0." and -e-1 zeros (at most 3) */
            memcpy(q + 1 - e, dig, 16);
            len = (size_t)(1 - e + nd);
        } else {
            memcpy(q, dig, 16);      /* the integer digits (and more) */
            q[e + 1] = '.';
            memcpy(q + e + 2, dig + e + 1, 16);
            len = nd > e + 1 ? (size_t)nd + 1 : (size_t)e + 1;
        }
    } else { /* %e style */
        q[0] = dig[0];
        q[1] = '.';
        memcpy(q + 2, dig + 1, 16);
        len = nd > 1 ? (size_t)nd + 1 : 1;
        q[len++] = 'e';
        q[len++] = e < 0 ? '-' : '+';
        int x = e < 0 ? -e : e;
        if (x >= 100)
            q[len++] = (char)('0' + x / 100);
        q[len++] = (char)('0' + x / 10 % 10);
        q[len++] = (char)('0' + x % 10);
    }
    len += (size_t)(q - out);
    out[len] = '\0';
    memcpy(buf, out, OFM_FMT_G_SIZE);
    return len;
}

size_t ofm_fmt_long(char *buf, long v)
{
    char tmp[24];
    size_t n = 0, len = 0;
    /* work on the negative side: -LONG_MIN does not exist */
    long x = v < 0 ? v : -v;
    do {
        tmp[n++] = (char)('0' - (int)(x % 10));
        x /= 10;
    } while (x);
    if (v < 0)
        buf[len++] = '-';
    while (n)
        buf[len++] = tmp[--n];
    buf[len] = '\0';
    return len;
}
