/* test_detmath.c — src/util/detmath: accuracy against long double
 * references (x87 80-bit on x86-64 Linux and MinGW-w64: 11 more bits than
 * double) and IEEE special cases. The bounds are the measured worst case
 * plus about 0.3 ulp (worst seen over these 300,000 and over 2 million
 * inputs: sin 0.77, cos 0.77, atan2 1.68, asin 2.16, log 1.17, pow10 0.49
 * ulp; pow10 is correctly rounded, so < 0.5). Bit-identity across platforms is
 * asserted by tests/windows_check.sh, which compares the Linux and Windows
 * outputs. */
#include "util/detmath.h"

#include "testutil.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static uint64_t state = 88172645463325252u;

static double uniform(double a, double b)
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return a + (b - a) * (double)(state >> 11) / 9007199254740992.0;
}

/* |got - ref| in ulps of the double nearest ref */
static double ulps(double got, long double ref)
{
    double r = (double)ref;
    if (r == 0.0)
        return got == 0.0 ? 0.0 : 1e9;
    int e;
    frexp(r, &e);
    return (double)(fabsl((long double)got - ref) / ldexpl(1.0L, e - 53));
}

/* Reference sin/cos in long double, reduced by pi/2 in three parts here:
 * sinl/cosl of MinGW-w64 (x87 fsin) lose accuracy near multiples of pi
 * for lack of an exact reduction, but are good on [-pi/4, pi/4]. */
static long double ref_sincos(double x, int want_cos)
{
    const long double P1 = 0x1.921fb544p+0L, P2 = 0x1.0b4611a6p-34L,
                      P3 = 0x1.3198a2e037073p-69L;
    long double k = floorl((long double)x * 0.63661977236758134308L + 0.5L);
    long double r = (((long double)x - k * P1) - k * P2) - k * P3;
    int q = (int)(k - 4.0L * floorl(k * 0.25L)) + want_cos;
    switch (q & 3) {
    case 0: return sinl(r);
    case 1: return cosl(r);
    case 2: return -sinl(r);
    default: return -cosl(r);
    }
}

static void accuracy(void)
{
    const double bound[] = {1.1, 1.1, 1.9, 2.5, 1.5, 1.1, 0.5};
    const char *name[] = {"sin", "cos", "atan2", "asin", "log", "sin(1e5 x)", "pow10"};
    for (int fn = 0; fn < 7; fn++) {
        double worst = 0.0, at = 0.0;
        for (int i = 0; i < 300000; i++) {
            double x = uniform(-7, 7), y = uniform(-7, 7), got = 0.0;
            long double ref = 0.0L;
            switch (fn) {
            case 0: got = dm_sin(x); ref = ref_sincos(x, 0); break;
            case 1: got = dm_cos(x); ref = ref_sincos(x, 1); break;
            case 2: got = dm_atan2(x, y); ref = atan2l(x, y); break;
            case 3: x /= 7; got = dm_asin(x); ref = asinl(x); break;
            case 4:
                x = fabs(x) * dm_pow10((int)floor(uniform(-5, 5)));
                got = dm_log(x);
                ref = logl(x);
                break;
            case 5: x *= 1e5; got = dm_sin(x); ref = ref_sincos(x, 0); break;
            default: {
                int k = (int)floor(uniform(-22, 23));
                x = k;
                got = dm_pow10(k);
                ref = k >= 0 ? powl(10.0L, k) : 1.0L / powl(10.0L, -k);
                break;
            }
            }
            double e = ulps(got, ref);
            if (e > worst) {
                worst = e;
                at = x;
            }
        }
        printf("%-10s worst %.3f ulp (at %.17g), bound %.2f\n", name[fn], worst, at, bound[fn]);
        CHECK_MSG(worst <= bound[fn], "%s: %.3f ulp at %.17g", name[fn], worst, at);
    }
}

static void special(void)
{
    CHECK(dm_atan2(0.0, -0.0) == dm_atan2(0.0, -1.0));
    CHECK(dm_atan2(-0.0, 1.0) == 0.0 && signbit(dm_atan2(-0.0, 1.0)));
    CHECK(dm_atan2(1.0, 0.0) == 0x1.921fb54442d18p+0);
    CHECK(dm_atan2(-1.0, -0.0) == -0x1.921fb54442d18p+0);
    CHECK(dm_atan2(1.0, 1.0) == 0x1.921fb54442d18p-1);
    CHECK(dm_atan2(INFINITY, -INFINITY) > 2.35 && dm_atan2(INFINITY, -INFINITY) < 2.36);
    CHECK(isnan(dm_atan2(NAN, 1.0)));
    CHECK(dm_asin(1.0) == 0x1.921fb54442d18p+0 && dm_asin(-1.0) == -0x1.921fb54442d18p+0);
    CHECK(isnan(dm_asin(1.0000000000000002)) && isnan(dm_asin(NAN)));
    CHECK(dm_sin(0.0) == 0.0 && dm_cos(0.0) == 1.0 && signbit(dm_sin(-0.0)));
    CHECK(isnan(dm_sin(INFINITY)) && isnan(dm_cos(NAN)));
    CHECK(dm_log(1.0) == 0.0 && dm_log(0.0) == -INFINITY && isnan(dm_log(-1.0)));
    CHECK(dm_log(INFINITY) == INFINITY);
    CHECK(dm_hypot(3.0, 4.0) == 5.0 && dm_hypot(3e300, 4e300) == 5e300);
    CHECK(dm_hypot(3e-300, 4e-300) > 4.99e-300 && dm_hypot(3e-300, 4e-300) < 5.01e-300);
    CHECK(dm_pow10(-4) == 1e-4 && dm_pow10(22) == 1e22 && dm_pow10(0) == 1.0);
    CHECK(dm_decade(1e-4) == -4 && dm_decade(0.00099999) == -4 && dm_decade(1.0) == 0);
    CHECK(dm_decade(999.999) == 2 && dm_decade(1000.0) == 3 && dm_decade(DBL_MAX) == 308);
    /* the product's exact error: 0.1 * 3 = 0.30000000000000004 rounded up */
    CHECK(dm_mul_err_sign(0.1, 3.0, 0.30000000000000004) < 0);
    CHECK(dm_mul_err_sign(0.5, 3.0, 1.5) == 0);
    CHECK(dm_mul_err_sign(1.0 / 3.0, 3.0, 1.0) < 0); /* 0x1.5555555555555p-2 * 3 < 1 */
}

/* dm_asin_n gives dm_asin's bits for every value, at every position of
 * its lanes (n = 1..40, in place and not), for values over [-1, 1], near
 * 1/2 and 1, tiny ones, and NaN, infinities and |x| > 1. */
static void asin_batch(void)
{
    double x[40], y[40], z[40];
    long bad = 0, n_cmp = 0;
    for (int r = 0; r < 3000; r++) {
        size_t n = 1 + (size_t)r % 40;
        for (size_t i = 0; i < n; i++) {
            switch ((r + (int)i) % 7) {
            case 0: x[i] = uniform(-1, 1); break;
            case 1: x[i] = 0.5 + uniform(-1e-15, 1e-15); break;
            case 2: x[i] = (r & 1 ? -1 : 1) * (1 - uniform(0, 1e-12)); break;
            case 3: x[i] = uniform(-1e-8, 1e-8); break;
            case 4: x[i] = r % 3 == 0 ? NAN : r % 3 == 1 ? INFINITY : 1.0000000000000002; break;
            case 5: x[i] = uniform(-0.5, 0.5); break;
            default: x[i] = i % 2 ? -0.0 : 1.0; break;
            }
        }
        dm_asin_n(y, x, n);
        for (size_t i = 0; i < n; i++)
            z[i] = x[i];
        dm_asin_n(z, z, n); /* in place */
        for (size_t i = 0; i < n; i++) {
            double want = dm_asin(x[i]);
            n_cmp++;
            bad += memcmp(&want, &y[i], sizeof want) != 0 || memcmp(&want, &z[i], sizeof want) != 0;
        }
    }
    CHECK_MSG(bad == 0, "dm_asin_n differs from dm_asin in %ld of %ld values", bad, n_cmp);
}

/* One of atan2's arguments: ordinary values of every size and sign, and
 * the special ones (signed zeros, infinities, NaN, subnormals, huge). */
static double atan_arg(int r, size_t i)
{
    switch ((r * 7 + (int)i * 3) % 11) {
    case 0: return uniform(-2, 2);
    case 1: return uniform(-1e6, 1e6);
    case 2: return uniform(-1e-9, 1e-9);
    case 3: return (r & 1) ? 0.0 : -0.0;
    case 4: return (r & 2) ? INFINITY : -INFINITY;
    case 5: return NAN;
    case 6: return (i & 1 ? -1 : 1) * 4e-320; /* subnormal */
    case 7: return (i & 1 ? -1 : 1) * 1.5e300;
    case 8: return 1.0;
    default: return uniform(-1, 1) * uniform(0, 1);
    }
}

/* dm_atan2_n gives dm_atan2's bits for every pair, at every position of
 * its lanes (n = 1..40), into a third array and in place (r = y). */
static void atan2_batch(void)
{
    double y[40], x[40], r1[40], z[40];
    long bad = 0, n_cmp = 0;
    for (int r = 0; r < 6000; r++) {
        size_t n = 1 + (size_t)r % 40;
        for (size_t i = 0; i < n; i++) {
            y[i] = atan_arg(r, i);
            x[i] = atan_arg(r + 5, i + 1);
        }
        dm_atan2_n(r1, y, x, n);
        for (size_t i = 0; i < n; i++)
            z[i] = y[i];
        dm_atan2_n(z, z, x, n); /* in place */
        for (size_t i = 0; i < n; i++) {
            double want = dm_atan2(y[i], x[i]);
            n_cmp++;
            bad += memcmp(&want, &r1[i], sizeof want) != 0 ||
                   memcmp(&want, &z[i], sizeof want) != 0;
        }
    }
    CHECK_MSG(bad == 0, "dm_atan2_n differs from dm_atan2 in %ld of %ld pairs", bad, n_cmp);
}

int main(void)
{
    accuracy();
    special();
    asin_batch();
    atan2_batch();
    return test_finish();
}
