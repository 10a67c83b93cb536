/*
 * test_fmt.c — ofm_fmt_g() and ofm_fmt_long() write what printf writes,
 * byte for byte: random values over the whole double range, values close
 * to a rounding boundary (a decimal with prec + 1 digits ending in 5, and
 * its neighbours one ulp away), exact ties, powers of ten and their
 * neighbours, every "%.9g" layout (1-9 significant digits at decimal
 * exponents -6..12), float32 samples, the edges of the "%.9g" fast path's
 * range, and the special values.
 */
#include "util/fmt.h"

#include "testutil.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static long compared, mismatches;

static void same_g(double v, int prec)
{
    char want[64], got[OFM_FMT_G_SIZE + 8];
    snprintf(want, sizeof want, "%.*g", prec, v);
    size_t n = ofm_fmt_g(got, v, prec);
    compared++;
    if (strcmp(want, got) == 0 && n == strlen(want))
        return;
    if (mismatches++ < 20) /* the first few, then only the count */
        CHECK_MSG(0, "%%.%dg of %a: printf '%s', ofm_fmt_g '%s' (%zu)", prec,
                  v, want, got, n);
}

static uint64_t rng = 88172645463325252ull;
static uint64_t next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

/* "%.9g" against printf over the binades 2^lo .. 2^hi: per random values in
 * each (both signs), its power of two and one ulp either side. */
static void binades(int lo, int hi, int per)
{
    for (int b = lo; b <= hi; b++) {
        double v = ldexp(1.0, b);
        for (int k = 0; k < per; k++) {
            double w = v * (1.0 + (double)(next() >> 11) / 9007199254740992.0);
            same_g(w, 9);
            same_g(-w, 9);
        }
        same_g(v, 9);
        same_g(nextafter(v, 0), 9);
        same_g(nextafter(v, INFINITY), 9);
    }
}

static double from_bits(uint64_t b)
{
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

int main(void)
{
    const int precs[] = {1, 2, 6, 9, 12, 15};
    /* random bit patterns: every exponent, both signs */
    for (int i = 0; i < 200000; i++) {
        double v = from_bits(next());
        same_g(v, 9);
        same_g(v, precs[i % 6]);
    }
    /* values of the size the model writes (degrees, mm), uniformly */
    for (int i = 0; i < 200000; i++) {
        double u = (double)(next() >> 11) / 9007199254740992.0;
        double v = (u - 0.5) * pow(10.0, (double)(i % 12) - 4);
        same_g(v, 9);
    }
    /* near rounding boundaries: d.dddddddd5 x 10^e and one ulp either side */
    for (int i = 0; i < 100000; i++) {
        int prec = precs[i % 6];
        uint64_t m = next() % 9000000000000000ull + 1000000000000000ull;
        double base = (double)(m / 10 * 10 + 5); /* 16 digits ending in 5 */
        int e = (int)(next() % 40) - 20;
        double v = base * pow(10.0, e - 15);
        /* shift the 5 to the digit after prec: divide to prec+1 digits */
        double t = floor(v / pow(10.0, floor(log10(v)) - prec)) + 0.5;
        double w = t * pow(10.0, floor(log10(v)) - prec);
        same_g(w, prec);
        same_g(nextafter(w, 0), prec);
        same_g(nextafter(w, INFINITY), prec);
        same_g(-w, prec);
    }
    /* exact ties (integers + 1/2, and multiples of powers of two) */
    for (int i = 0; i < 50000; i++) {
        double v = (double)(next() % 2000000000ull) + 0.5;
        same_g(v, 9);
        same_g(v, 10);
        same_g(ldexp((double)(next() % 4000000000ull), -(int)(next() % 8)), 9);
    }
    /* powers of ten and their neighbours */
    for (int e = -330; e <= 310; e++) {
        double v = pow(10.0, e);
        for (int k = 0; k < 6; k++) {
            same_g(v, precs[k]);
            same_g(nextafter(v, 0), precs[k]);
            same_g(nextafter(v, INFINITY), precs[k]);
            same_g(v * 9.99999999, precs[k]);
            same_g(v * 9.9999999949999, precs[k]);
            same_g(v * 9.999999995, precs[k]);
        }
    }
    /* "%.9g" has a path of its own (digit pairs by multiplication, the
     * point placed first, trailing zeros taken back): every layout --
     * 1 to 9 significant digits at every decimal exponent from -6 to 12,
     * so each number of trailing zeros in each of the %f and %e forms --
     * and every nine-digit mantissa's digit pairs through C3D samples
     * (float32 values widened and scaled as the readers do) */
    for (int i = 0; i < 200000; i++) {
        int nd = 1 + (int)(next() % 9), e = (int)(next() % 19) - 6;
        uint64_t m = next() % 900000000ull + 100000000ull;
        for (int k = nd; k < 9; k++)
            m /= 10; /* nd significant digits */
        double v = (double)m * pow(10.0, e - nd + 1);
        same_g(i & 1 ? -v : v, 9);
        same_g(nextafter(v, 0), 9);
        float f = (float)((double)(int64_t)(next() % 4000000ull) / 1000.0 - 2000.0);
        same_g((double)f, 9);
        same_g((double)f * 1000.0, 9);
        same_g((double)f * 0.001, 9);
    }
    /* the edges of that path's range (2^-46 .. 2^73) and one ulp outside */
    binades(-48, 76, 200);
    /* "%.9g" below that range, 2^-63 .. 2^-46, has an integer path of its
     * own (fmt_g9_tiny): every binade from 2^-66 (outside it) to 2^-44,
     * values at every nine-digit rounding boundary there (d.dddddddd5 x
     * 10^e for e = -20 .. -13) and one ulp either side */
    binades(-66, -44, 2000);
    for (int i = 0; i < 100000; i++) {
        uint64_t m = next() % 9000000000ull + 1000000000ull; /* ten digits */
        double w = ((double)(m / 10 * 10) + 5.0) * pow(10.0, (double)(i % 8) - 29);
        same_g(w, 9);
        same_g(nextafter(w, 0), 9);
        same_g(nextafter(w, INFINITY), 9);
        same_g(-w, 9);
    }
    const double special[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, DBL_MIN,
                              DBL_MAX, DBL_TRUE_MIN, 1e-5, 1e-4, 0.0001,
                              0.00009999999995, 123456789, 1234567890,
                              999999999.5, 999999998.5, 99999999.95, 0.5,
                              1.5, 2.5, 1e15, 1e16, 1e21, 1e22, 1e23};
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++)
        for (int prec = 0; prec <= 17; prec++)
            same_g(special[i], prec);

    CHECK_MSG(mismatches == 0, "%ld of %ld values differ from printf",
              mismatches, compared);

    const long longs[] = {0, 1, -1, 9, 10, -10, 191, 395, 123456789,
                          LONG_MAX, LONG_MIN, LONG_MIN + 1};
    for (size_t i = 0; i < sizeof longs / sizeof longs[0]; i++) {
        char want[32], got[32];
        snprintf(want, sizeof want, "%ld", longs[i]);
        size_t n = ofm_fmt_long(got, longs[i]);
        CHECK_MSG(strcmp(want, got) == 0 && n == strlen(want),
                  "%%ld of %s: got '%s'", want, got);
    }
    return test_finish();
}
