/* select.c — Hoare's selection (see select.h), one body for float and
 * double. */
#include "util/select.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define SELECT_KTH(NAME, T)                                                    \
    T NAME(T *v, size_t n, size_t k)                                           \
    {                                                                          \
        ptrdiff_t lo = 0, hi = (ptrdiff_t)n - 1, kk = (ptrdiff_t)k;            \
        T t;                                                                   \
        while (hi > lo) {                                                      \
            ptrdiff_t mid = lo + (hi - lo) / 2;                                \
            if (v[mid] < v[lo])                                                \
                t = v[mid], v[mid] = v[lo], v[lo] = t;                         \
            if (v[hi] < v[lo])                                                 \
                t = v[hi], v[hi] = v[lo], v[lo] = t;                           \
            if (v[hi] < v[mid])                                                \
                t = v[hi], v[hi] = v[mid], v[mid] = t;                         \
            T pivot = v[mid];                                                  \
            ptrdiff_t i = lo, j = hi;                                          \
            while (i <= j) {                                                   \
                while (v[i] < pivot)                                           \
                    i++;                                                       \
                while (v[j] > pivot)                                           \
                    j--;                                                       \
                if (i <= j) {                                                  \
                    t = v[i], v[i] = v[j], v[j] = t;                           \
                    i++;                                                       \
                    j--;                                                       \
                }                                                              \
            }                                                                  \
            /* v[lo..j] <= pivot <= v[i..hi], v[j+1..i-1] == pivot */          \
            if (kk <= j)                                                       \
                hi = j;                                                        \
            else if (kk >= i)                                                  \
                lo = i;                                                        \
            else                                                               \
                return v[kk];                                                  \
        }                                                                      \
        return v[kk];                                                          \
    }

SELECT_KTH(ofm_select_kth_f, float)
SELECT_KTH(ofm_select_kth_d, double)

/* after the selection v[0..n/2) holds the n/2 smallest: the lower middle
 * value is the largest of them */
#define MEDIAN(NAME, T, SELECT)                                                \
    double NAME(T *v, size_t n)                                                \
    {                                                                          \
        T upper = SELECT(v, n, n / 2);                                         \
        if (n % 2)                                                             \
            return upper;                                                      \
        T lower = v[0];                                                        \
        for (size_t i = 1; i < n / 2; i++)                                     \
            if (v[i] > lower)                                                  \
                lower = v[i];                                                  \
        return ((double)lower + upper) / 2;                                    \
    }

MEDIAN(ofm_median_f, float, ofm_select_kth_f)
MEDIAN(ofm_median_d, double, ofm_select_kth_d)

static uint32_t key_of(const float *v, size_t i)
{
    uint32_t k;
    memcpy(&k, v + i, sizeof k);
    return k;
}

static float float_of(uint32_t k)
{
    float f;
    memcpy(&f, &k, sizeof f);
    return f;
}

/* Ranks k1 <= k2 (k2 = k1 or k1 + 1) of v[0..m): each round takes the
 * eight bits below the highest bit in which the values still differ, counts
 * the values per digit, and keeps only the values of the digit that holds
 * the ranks. Once the two ranks fall in different digits, k1 is the
 * largest value of its digit and k2 the smallest of its own. */
double ofm_median_nonneg_f(float *v, size_t n)
{
    if (n == 0)
        return NAN; /* no middle (ofm_median_f requires n > 0) */
    uint32_t any = 0;
    for (size_t i = 0; i < n; i++)
        any |= key_of(v, i);
    if (any & 0x80000000u)
        return ofm_median_f(v, n);
    size_t m = n, k1 = (n - 1) / 2, k2 = n / 2;
    for (;;) {
        uint32_t all_or = 0, all_and = 0xffffffffu;
        for (size_t i = 0; i < m; i++) {
            uint32_t k = key_of(v, i);
            all_or |= k;
            all_and &= k;
        }
        uint32_t differ = all_or ^ all_and;
        if (differ == 0) { /* every value left is the same */
            float x = v[0];
            return n % 2 ? x : ((double)x + x) / 2;
        }
        int top = 31;
        while (!(differ >> top & 1u))
            top--;
        int shift = top >= 7 ? top - 7 : 0;
        size_t count[256] = {0};
        for (size_t i = 0; i < m; i++)
            count[(key_of(v, i) >> shift) & 255u]++;
        size_t below = 0, b1 = 0, b2 = 0, below1 = 0;
        int have1 = 0;
        for (size_t b = 0; b < 256; b++) {
            if (!have1 && k1 < below + count[b]) {
                b1 = b;
                below1 = below;
                have1 = 1;
            }
            if (k2 < below + count[b]) {
                b2 = b;
                break;
            }
            below += count[b];
        }
        if (b1 != b2) {
            uint32_t lo = 0, hi = 0xffffffffu;
            for (size_t i = 0; i < m; i++) {
                uint32_t k = key_of(v, i), d = (k >> shift) & 255u;
                lo = d == b1 && k > lo ? k : lo;
                hi = d == b2 && k < hi ? k : hi;
            }
            return ((double)float_of(lo) + float_of(hi)) / 2;
        }
        size_t j = 0;
        for (size_t i = 0; i < m; i++) { /* j <= i: v[i] is still unread */
            uint32_t k = key_of(v, i);
            memcpy(v + j, &k, sizeof k);
            j += ((k >> shift) & 255u) == b1;
        }
        m = j;
        k1 -= below1;
        k2 -= below1;
    }
}

/* first index whose value is not below x (le = 0) or is above x (le = 1) */
static size_t bound(const double *v, size_t n, double x, int le)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (le ? v[mid] <= x : v[mid] < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

void ofm_sorted_insert(double *v, size_t *n, double x)
{
    size_t i = bound(v, *n, x, 1);
    memmove(v + i + 1, v + i, (*n - i) * sizeof *v);
    v[i] = x;
    (*n)++;
}

void ofm_sorted_remove(double *v, size_t *n, double x)
{
    size_t i = bound(v, *n, x, 0), j = i;
    while (j < *n && v[j] == x && memcmp(&v[j], &x, sizeof x) != 0)
        j++; /* the equal value with x's bits, when there is one */
    if (j < *n && v[j] == x)
        i = j;
    if (i >= *n)
        return;
    memmove(v + i, v + i + 1, (*n - i - 1) * sizeof *v);
    (*n)--;
}

double ofm_sorted_median(const double *v, size_t n)
{
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}
