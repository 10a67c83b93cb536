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

/* The nd decimal digits of n (exactly nd of them) at d[0..nd), two at a
 * time from the table, right to left; 32-bit arithmetic below 2^32. */
static void put_digits(char *d, uint64_t n, int nd)
{
    char *p = d + nd;
    while (n > 0xffffffffu) {
        p -= 2;
        memcpy(p, DIGITS2 + 2 * (n % 100), 2);
        n /= 100;
    }
    uint32_t m = (uint32_t)n;
    while (m >= 100) {
        p -= 2;
        memcpy(p, DIGITS2 + 2 * (m % 100), 2);
        m /= 100;
    }
    if (m >= 10) {
        p -= 2;
        memcpy(p, DIGITS2 + 2 * m, 2);
    } else {
        *--p = (char)('0' + m);
    }
}

/* The e + 1 integer digits one to the left: q[k] = q[k + 1] for k = 0 ..
 * e; the usual one to three by hand (a loop from 0 is a memmove call a
 * number). */
static inline void shift_int_digits(char *q, int e)
{
    q[0] = q[1];
    if (e >= 1) {
        q[1] = q[2];
        if (e >= 2) {
            q[2] = q[3];
            for (int k = 3; k <= e; k++)
                q[k] = q[k + 1];
        }
    }
}

/* The nine digits of n (10^8 <= n < 10^9): the first at *d0, the other
 * eight at d2[0..8), two at a time. n * ceil(2^57 / 10^8) is n / 10^8 in
 * fixed point with 57 fraction bits; the first digit is its integer part
 * and each further pair the integer part of the fraction times 100. The
 * constant's excess (0.24 / 2^57 per unit of n) stays below the margin of
 * every digit: 10^8 of 100^4 after the last pair is 0.17 of a unit (checked
 * for all 9 x 10^8 such n). Four multiplications instead of eight
 * divisions. */
static inline void put_digits9(char *d0, char *d2, uint32_t n)
{
    const uint64_t frac = ((uint64_t)1 << 57) - 1;
    uint64_t t = (uint64_t)n * 1441151881u;
    *d0 = (char)('0' + (t >> 57));
    t = (t & frac) * 100; /* unrolled: a loop here cost a third more */
    memcpy(d2, DIGITS2 + 2 * (t >> 57), 2);
    t = (t & frac) * 100;
    memcpy(d2 + 2, DIGITS2 + 2 * (t >> 57), 2);
    t = (t & frac) * 100;
    memcpy(d2 + 4, DIGITS2 + 2 * (t >> 57), 2);
    t = (t & frac) * 100;
    memcpy(d2 + 6, DIGITS2 + 2 * (t >> 57), 2);
}

/* The end of a "%g" mantissa without its trailing zeros, nor its '.' when
 * no digit follows it: q is one past its last digit (a '.' precedes it). */
static inline char *trim_zeros(char *q)
{
    while (q[-1] == '0')
        q--;
    return q[-1] == '.' ? q - 1 : q;
}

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

/* "%.9g" of v when 2^-46 <= |v| < 2^73 (inside digits_of's exact range,
 * 1e-14 .. 1e22), the CSV's and the text export's every number: the same
 * steps as digits_of and the layout below with the precision a constant,
 * all nine digits written where they go and then the trailing zeros of a
 * fraction and a bare '.' taken back, as %g drops them. Returns the length,
 * or 0 when v is not in that range (the caller then takes the general
 * path; a number is never written as nothing). */
static size_t fmt_g9(char *buf, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    int be = (int)((bits >> 52) & 0x7ff) - 1022;
    if (be < -45 || be > 73) /* zeros, subnormals, inf, NaN too */
        return 0;
    double a = fabs(v);
    int t = (be - 1) * 1233;
    int e = t >= 0 ? t / 4096 : -((-t + 4095) / 4096);
    int dir = 0;
    double hi = 0;
    /* as digits_of with prec 9: |8 - e| <= 22 for every e here */
    for (int tries = 0;; tries++) {
        if (tries > 3)
            return 0;
        int k = 8 - e;
        hi = k >= 0 ? a * POW10[k] : a / POW10[-k];
        if (hi < 1e8 && dir >= 0 && tries < 3) {
            e--;
            dir = 1;
        } else if (hi > 1e9 && dir <= 0 && tries < 3) {
            e++;
            dir = -1;
        } else {
            break;
        }
    }
    if (hi < 1e8 || hi > 1e9)
        return 0;
    uint64_t n = (uint64_t)hi;
    double frac = hi - (double)n;
    if (frac > 0.5)
        n++;
    else if (!(frac < 0.5)) {
        int s = error_sign(a, 8 - e, hi);
        n += s != 0 ? s > 0 : (int)(n & 1);
    }
    if (n >= 1000000000u) {
        n /= 10;
        e++;
    }
    char *q = buf;
    if (v < 0)
        *q++ = '-';
    if (e < 9 && e >= -4) { /* %f style */
        if (e == 8) {       /* nine integer digits, no point */
            put_digits9(q, q + 1, (uint32_t)n);
            q[9] = '\0';
            return (size_t)(q + 9 - buf);
        }
        if (e < 0) { /* "0.", -e-1 zeros, the digits */
            memcpy(q, "0.000", 5);
            q += 1 - e;
            put_digits9(q, q + 1, (uint32_t)n);
            q += 9;
        } else { /* e + 1 integer digits, '.', the rest */
            put_digits9(q + (e > 0), q + 2, (uint32_t)n);
            if (e >= 1)
                shift_int_digits(q, e);
            q[e + 1] = '.';
            q += 10;
        }
        q = trim_zeros(q);
        *q = '\0';
        return (size_t)(q - buf);
    }
    /* %e style: d[.dddddddd]e+XX */
    put_digits9(q, q + 2, (uint32_t)n);
    q[1] = '.';
    q += 10;
    q = trim_zeros(q);
    *q++ = 'e';
    *q++ = e < 0 ? '-' : '+';
    int x = e < 0 ? -e : e;
    if (x >= 100)
        *q++ = (char)('0' + x / 100);
    *q++ = (char)('0' + x / 10 % 10);
    *q++ = (char)('0' + x % 10);
    *q = '\0';
    return (size_t)(q - buf);
}

/* 5^22 .. 5^27: what 10^k needs beyond a power of two, exact in 64 bits. */
static const uint64_t POW5_22[6] = {2384185791015625ull,    11920928955078125ull,
                                    59604644775390625ull,   298023223876953125ull,
                                    1490116119384765625ull, 7450580596923828125ull};

/* The 128-bit product a * b as hi:lo, from 32-bit halves. */
static void mul_64x64(uint64_t a, uint64_t b, uint64_t *hi, uint64_t *lo)
{
    uint64_t a0 = a & 0xffffffffu, a1 = a >> 32, b0 = b & 0xffffffffu, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    *lo = (mid << 32) | (p00 & 0xffffffffu);
    *hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
}

/* "%.9g" of v when 2^-63 <= |v| < 2^-46, below fmt_g9's range (rounding
 * noise in an output that is zero in theory, such as a moment about the
 * axis a joint cannot load, which printf's exact conversion takes
 * thousands of instructions for): in integers, exactly. |v| = M 2^E (M the
 * 53-bit significand), so |v| 10^k = M 5^k 2^(E + k), with 5^k in 64 bits
 * for k <= 27 (decimal exponents down to -19); its integer part and
 * whether the rest is above, at or below one half come from the 128-bit
 * product M 5^k, rounded half to even as printf rounds. Always the %e
 * layout (the exponent is below -4). Returns the length, or 0 outside
 * that range (the caller then takes the general path). */
static size_t fmt_g9_tiny(char *buf, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    int ex = (int)((bits >> 52) & 0x7ff), be = ex - 1022;
    if (be < -62 || be > -46)
        return 0;
    uint64_t sig = (bits & (((uint64_t)1 << 52) - 1)) | ((uint64_t)1 << 52);
    int t = (be - 1) * 1233;
    int e = -((-t + 4095) / 4096); /* t < 0 here: floor(t / 4096) */
    uint64_t n = 0, hi = 0, lo = 0;
    int sh = 0;
    for (int tries = 0;; tries++) {
        int k = 8 - e;
        if (tries > 2 || k < 22 || k > 27)
            return 0;
        mul_64x64(sig, POW5_22[k - 22], &hi, &lo);
        sh = 1075 - ex - k; /* |v| 10^k = (hi:lo) / 2^sh */
        if (sh < 65 || sh > 127)
            return 0;
        n = hi >> (sh - 64);
        if (n >= 1000000000u)
            e++;
        else if (n < 100000000u)
            e--;
        else
            break;
    }
    /* the rest against one half (2^(sh - 1): hi bit sh - 65, lo 0) */
    uint64_t rest = hi & ((((uint64_t)1) << (sh - 64)) - 1), half = (uint64_t)1 << (sh - 65);
    if (rest > half || (rest == half && lo != 0))
        n++;
    else if (rest == half && lo == 0)
        n += n & 1; /* an exact tie: to even */
    if (n >= 1000000000u) {
        n /= 10;
        e++;
    }
    char *q = buf;
    if (v < 0)
        *q++ = '-';
    put_digits9(q, q + 2, (uint32_t)n);
    q[1] = '.';
    q += 10;
    q = trim_zeros(q);
    *q++ = 'e';
    *q++ = '-';
    *q++ = (char)('0' + -e / 10);
    *q++ = (char)('0' + -e % 10);
    *q = '\0';
    return (size_t)(q - buf);
}

size_t ofm_fmt_g(char *buf, double v, int prec)
{
    if (prec == 9) {
        size_t len = fmt_g9(buf, v);
        if (len)
            return len;
    }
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
    if (a < 1e-14 || a > 1e22) {
        size_t len = prec == 9 ? fmt_g9_tiny(buf, v) : 0;
        return len ? len : fallback(buf, v, prec);
    }
    uint64_t n;
    int e;
    if (digits_of(a, prec, &n, &e) != 0)
        return fallback(buf, v, prec);
    /* the trailing zeros go: n keeps nd significant digits, the first
     * non-zero (digits_of gives 10^(prec-1) <= n < 10^prec) */
    int nd = prec;
    while (nd > 1 && n % 10 == 0) {
        n /= 10;
        nd--;
    }
    /* written in place, left to right, with no stack copy read back as a
     * wide word (a load that spans several earlier narrow stores stalls:
     * that copy was a third of the time) */
    char *q = buf;
    if (v < 0)
        *q++ = '-';
    if (e < prec && e >= -4) { /* %f style */
        if (e < 0) {           /* "0.", -e-1 zeros, the digits */
            memcpy(q, "0.000", 5);
            q += 1 - e;
            put_digits(q, n, nd);
            q += nd;
        } else if (nd > e + 1) { /* e + 1 integer digits, '.', the rest */
            put_digits(q + 1, n, nd);
            shift_int_digits(q, e);
            q[e + 1] = '.';
            q += nd + 1;
        } else { /* an integer: the digits, then zeros */
            put_digits(q, n, nd);
            for (int k = nd; k <= e; k++)
                q[k] = '0';
            q += e + 1;
        }
    } else { /* %e style: d[.ddd]e+XX */
        if (nd > 1) {
            put_digits(q + 1, n, nd);
            q[0] = q[1];
            q[1] = '.';
            q += nd + 1;
        } else {
            *q++ = (char)('0' + n);
        }
        *q++ = 'e';
        *q++ = e < 0 ? '-' : '+';
        int x = e < 0 ? -e : e;
        if (x >= 100)
            *q++ = (char)('0' + x / 100);
        *q++ = (char)('0' + x / 10 % 10);
        *q++ = (char)('0' + x % 10);
    }
    *q = '\0';
    return (size_t)(q - buf);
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
