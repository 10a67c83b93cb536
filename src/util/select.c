/* select.c — Hoare's selection (see select.h), one body for float and
 * double. */
#include "util/select.h"

#include <stddef.h>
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
