/*
 * compare.c — RMSE/NRMSE between output series and reading output
 * channels from processed C3D files (see ofm/compare.h).
 */
#include "ofm/compare.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* first + n, or LONG_MAX when that does not fit in a long. */
static long frame_end(long first, size_t n)
{
    /* room = LONG_MAX - first, in unsigned arithmetic (size_t holds it) */
    size_t room = first >= 0 ? (size_t)(LONG_MAX - first)
                             : (size_t)LONG_MAX + (size_t)(-(first + 1)) + 1;
    if (n > room)
        return LONG_MAX;
    if (n <= (size_t)LONG_MAX)
        return first + (long)n;   /* n <= room: no overflow either way */
    /* first < 0 and n > LONG_MAX: add in two parts that each fit */
    return (long)(n - (size_t)LONG_MAX - 1) + (first + LONG_MAX + 1);
}

void ofm_diff_series(const double *a, long first_a, size_t na,
                     const double *b, long first_b, size_t nb, int comp,
                     ofm_diff *out)
{
    out->n = 0;
    out->rmse = out->range = out->nrmse = out->max_abs = NAN;
    if (!a || !b || comp < 0 || comp > 2)
        return;
    /* common 1-based frame numbers [lo, hi); an end past LONG_MAX is cut
     * there (no signed overflow for any first frame or count) */
    long lo = first_a > first_b ? first_a : first_b;
    long end_a = frame_end(first_a, na), end_b = frame_end(first_b, nb);
    long hi = end_a < end_b ? end_a : end_b;
    double sum = 0.0, mn = INFINITY, mx = -INFINITY, worst = 0.0;
    size_t n = 0;
    for (long f = lo; f < hi; f++) {
        double va = a[(size_t)(f - first_a) * 3 + (size_t)comp];
        double vb = b[(size_t)(f - first_b) * 3 + (size_t)comp];
        if (!isfinite(va) || !isfinite(vb))
            continue;
        double d = va - vb;
        sum += d * d;
        if (fabs(d) > worst)
            worst = fabs(d);
        if (vb < mn)
            mn = vb;
        if (vb > mx)
            mx = vb;
        n++;
    }
    if (n == 0)
        return;
    out->n = n;
    out->rmse = sqrt(sum / (double)n);
    out->range = mx - mn;
    out->max_abs = worst;
    out->nrmse = out->range > 0.0 ? out->rmse / out->range : NAN;
}

long ofm_c3d_channel_index(const ofm_c3d *c, const char *name)
{
    long p = ofm_c3d_point_index(c, name);
    if (p >= 0)
        return p;
    size_t len = strlen(name);
    for (size_t i = 0; i < c->npoints; i++) {
        const char *l = c->point_labels[i];
        if (!l)
            continue;
        const char *colon = strrchr(l, ':');
        if (colon && strlen(colon + 1) == len && strcmp(colon + 1, name) == 0)
            return (long)i;
    }
    return -1;
}

double *ofm_c3d_channel(const ofm_c3d *c, const char *name, ofm_error *err)
{
    long p = ofm_c3d_channel_index(c, name);
    if (p < 0) {
        ofm_error_set(err, OFM_EMODEL, "no point channel '%s'", name);
        return NULL;
    }
    size_t n = c->nframes;
    if (n > (size_t)-1 / (3 * sizeof(double))) {
        ofm_error_set(err, OFM_ENOMEM, "channel '%s': too many frames", name);
        return NULL;
    }
    double *v = malloc((n ? n : 1) * 3 * sizeof *v);
    if (!v) {
        ofm_error_set(err, OFM_ENOMEM, "channel '%s': out of memory", name);
        return NULL;
    }
    for (size_t f = 0; f < n; f++) {
        const float *s = ofm_c3d_sample(c, f, (size_t)p);
        int ok = ofm_c3d_sample_valid(s);
        for (int k = 0; k < 3; k++)
            v[f * 3 + k] = ok ? (double)s[k] : NAN;
    }
    return v;
}
