/*
 * test_select.c — ofm_select_kth_f/_d give what a sort puts at position k,
 * for every k, on random arrays, arrays with many equal values, sorted and
 * reversed ones, and sizes 1 to 300; and leave the k smallest in v[0..k);
 * ofm_median_d/_f give the sorted array's middle value (or the mean of the
 * two middle ones); the sorted sliding window (ofm_sorted_insert/_remove/
 * _median) gives ofm_median_d's value at every position of a window
 * sliding over random data with gaps (NaN, skipped), ties and signed
 * zeros, and stays sorted.
 */
#include "util/select.h"

#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng = 88172645463325252ull;
static double next(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void check_array(const double *src, size_t n, const char *what)
{
    double *sorted = malloc(n * sizeof *sorted), *v = malloc(n * sizeof *v);
    float *vf = malloc(n * sizeof *vf);
    memcpy(sorted, src, n * sizeof *sorted);
    qsort(sorted, n, sizeof *sorted, cmp_d);
    for (size_t k = 0; k < n; k++) {
        memcpy(v, src, n * sizeof *v);
        double got = ofm_select_kth_d(v, n, k);
        CHECK_MSG(got == sorted[k], "%s n=%zu k=%zu: %g, sort %g", what, n, k, got, sorted[k]);
        int low = 1;
        for (size_t i = 0; i < k; i++)
            low &= v[i] <= got;
        for (size_t i = k; i < n; i++)
            low &= v[i] >= got;
        CHECK_MSG(low, "%s n=%zu k=%zu: not partitioned", what, n, k);
        for (size_t i = 0; i < n; i++)
            vf[i] = (float)src[i];
        float gf = ofm_select_kth_f(vf, n, k);
        CHECK_MSG(gf == (float)sorted[k], "%s float n=%zu k=%zu", what, n, k);
    }
    memcpy(v, src, n * sizeof *v);
    double med = n % 2 ? sorted[n / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2;
    CHECK_MSG(ofm_median_d(v, n) == med, "%s n=%zu: median", what, n);
    for (size_t i = 0; i < n; i++)
        vf[i] = (float)src[i];
    float *sf = malloc(n * sizeof *sf);
    memcpy(sf, vf, n * sizeof *sf);
    for (size_t i = 1; i < n; i++) /* insertion sort: the float reference */
        for (size_t j = i; j > 0 && sf[j - 1] > sf[j]; j--) {
            float t = sf[j];
            sf[j] = sf[j - 1];
            sf[j - 1] = t;
        }
    double medf = n % 2 ? sf[n / 2] : ((double)sf[n / 2 - 1] + sf[n / 2]) / 2;
    CHECK_MSG(ofm_median_f(vf, n) == medf, "%s n=%zu: float median", what, n);
    for (size_t i = 0; i < n; i++)
        vf[i] = (float)src[i];
    double medn = ofm_median_nonneg_f(vf, n); /* negative values: the fallback */
    CHECK_MSG(memcmp(&medn, &medf, sizeof medn) == 0, "%s n=%zu: radix median %.9g, sort %.9g",
              what, n, medn, medf);
    free(sf);
    free(sorted);
    free(v);
    free(vf);
}

/* A window of half-width w sliding over a[0..n) (NaN: not in it), as
 * ground_speed slides it: its median against ofm_median_d of the window's
 * values each time, and sorted. */
static void check_window(const double *a, size_t n, long w, const char *what)
{
    double *win = malloc((size_t)(2 * w + 1) * sizeof *win), *tmp = malloc(n * sizeof *tmp);
    size_t ns = 0;
    for (long f = 0; f < (long)n; f++) {
        long lo = f - w, hi = f + w;
        if (lo > 0 && a[lo - 1] == a[lo - 1])
            ofm_sorted_remove(win, &ns, a[lo - 1]);
        for (long q = f ? hi : 0; q <= hi && q < (long)n; q++)
            if (a[q] == a[q])
                ofm_sorted_insert(win, &ns, a[q]);
        size_t m = 0;
        for (long q = lo < 0 ? 0 : lo; q <= hi && q < (long)n; q++)
            if (a[q] == a[q])
                tmp[m++] = a[q];
        CHECK_MSG(ns == m, "%s w=%ld f=%ld: %zu values, window %zu", what, w, f, ns, m);
        int sorted = 1;
        for (size_t i = 1; i < ns; i++)
            sorted &= win[i - 1] <= win[i];
        CHECK_MSG(sorted, "%s w=%ld f=%ld: not sorted", what, w, f);
        if (m && ns == m) {
            double want = ofm_median_d(tmp, m), got = ofm_sorted_median(win, ns);
            CHECK_MSG(got == want, "%s w=%ld f=%ld: median %.17g, selection %.17g", what, w,
                      f, got, want);
        }
    }
    free(win);
    free(tmp);
}

/* ofm_median_nonneg_f against the sorted middle, bit for bit, on
 * distance-like data: values close together (one binade, a few ulps
 * apart), ties, +0, subnormals, values from 1e-30 to 1e30, infinity; n
 * from 1 to 3000. */
static void check_nonneg(void)
{
    enum { N = 3000 };
    float *v = malloc(N * sizeof *v), *s = malloc(N * sizeof *s);
    long bad = 0, runs = 0;
    for (int r = 0; r < 700; r++) {
        size_t n = r < 400 ? 1 + (size_t)r : 1 + (size_t)(next() * N) % N;
        int kind = r % 7;
        for (size_t i = 0; i < n; i++) {
            double u = next();
            switch (kind) {
            case 0: v[i] = (float)(50.0 + 0.5 * (u - 0.5)); break;      /* a pair's distance */
            case 1: v[i] = nextafterf(32.0f, 64.0f) + (float)(int)(u * 4) * 1e-5f; break;
            case 2: v[i] = (float)(int)(u * 5); break;                  /* ties and +0 */
            case 3: v[i] = (float)pow(10.0, 60.0 * u - 30.0); break;    /* every size */
            case 4: v[i] = u < 0.3 ? 0x1p-140f * (float)(1 + (int)(u * 40)) : (float)u; break;
            case 5: v[i] = u < 0.05 ? INFINITY : (float)(u * 1e6); break;
            default: v[i] = (float)(i % 3 == 0 ? 7.25 : 7.25 + u); break;
            }
        }
        memcpy(s, v, n * sizeof *s);
        for (size_t i = 1; i < n; i++) /* insertion sort */
            for (size_t j = i; j > 0 && s[j - 1] > s[j]; j--) {
                float t = s[j];
                s[j] = s[j - 1];
                s[j - 1] = t;
            }
        double want = n % 2 ? s[n / 2] : ((double)s[n / 2 - 1] + s[n / 2]) / 2;
        double got = ofm_median_nonneg_f(v, n);
        runs++;
        bad += memcmp(&got, &want, sizeof got) != 0;
    }
    CHECK_MSG(bad == 0, "ofm_median_nonneg_f: %ld of %ld arrays differ from the sort", bad, runs);
    CHECK(isnan(ofm_median_nonneg_f(v, 0))); /* nothing: no middle, and no endless loop */
    free(v);
    free(s);
}

int main(void)
{
    check_nonneg();
    double a[300];
    for (size_t n = 1; n <= 300; n += n < 20 ? 1 : 37) {
        for (size_t i = 0; i < n; i++)
            a[i] = next() * 200 - 100;
        check_array(a, n, "random");
        for (size_t i = 0; i < n; i++)
            a[i] = (double)(int)(next() * 3); /* many equal values */
        check_array(a, n, "three values");
        for (size_t i = 0; i < n; i++)
            a[i] = (double)i;
        check_array(a, n, "sorted");
        for (size_t i = 0; i < n; i++)
            a[i] = (double)(n - i);
        check_array(a, n, "reversed");
        for (size_t i = 0; i < n; i++)
            a[i] = 7.5;
        check_array(a, n, "all equal");
    }
    double b[400];
    for (size_t i = 0; i < 400; i++) {
        double u = next();
        b[i] = u < 0.1 ? NAN : u < 0.2 ? 0.0 : u < 0.3 ? -0.0 : u < 0.5 ? (double)(int)(u * 20)
                                                                        : next() * 50 - 25;
    }
    for (long w = 0; w <= 60; w += w < 4 ? 1 : 14)
        check_window(b, 400, w, "gaps, ties, zeros");
    for (size_t i = 0; i < 400; i++)
        b[i] = i % 7 == 3 ? NAN : (double)i;
    check_window(b, 400, 50, "rising");
    check_window(b, 20, 50, "window over the whole");
    return test_finish();
}
