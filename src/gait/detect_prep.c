/*
 * detect_prep.c — the markers as the detection reads them (detect_priv.h):
 * one-frame spikes dropped, short gaps bridged, noisy trajectories smoothed.
 * The trial itself is never changed: the work is done on a copy of its
 * samples.
 *
 * Owns: the copy it returns (the caller frees it), and scratch arrays
 * freed before each function returns.
 */
#include "gait/detect_priv.h"
#include "util/detmath.h"
#include "util/select.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- the markers detection uses ------------------------------------------ */

static void add_point(long *list, size_t *n, long p)
{
    if (p < 0)
        return;
    for (size_t i = 0; i < *n; i++)
        if (list[i] == p)
            return;
    list[(*n)++] = p;
}

enum { MAX_USED = 2 * (3 * DET_MAX_ALT + 1) + 6 };

/* m's markers (each foot's roles, the pelvis refs) into used; their count. */
static size_t used_points(const det_markers *m, long used[MAX_USED])
{
    size_t nu = 0;
    for (int s = 0; s < 2; s++) {
        const det_foot *f = &m->foot[s];
        for (size_t i = 0; i < f->nheel; i++)
            add_point(used, &nu, f->heel[i]);
        for (size_t i = 0; i < f->ntoe; i++)
            add_point(used, &nu, f->toe[i]);
        add_point(used, &nu, f->ankle);
        for (size_t i = 0; i < f->nother; i++)
            add_point(used, &nu, f->other[i]);
    }
    for (size_t r = 0; r < m->nrefs; r++) {
        add_point(used, &nu, m->refs[r].a);
        add_point(used, &nu, m->refs[r].b);
    }
    return nu;
}

/* *pts, or a fresh copy of c's samples there when it is NULL: 0, or
 * OFM_ENOMEM. */
static int own_copy(const ofm_c3d *c, float **pts, ofm_error *err)
{
    if (*pts)
        return OFM_OK;
    size_t cnt = c->nframes * c->npoints * 4;
    if (!(*pts = malloc(cnt * sizeof **pts)))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    memcpy(*pts, c->points, cnt * sizeof **pts);
    return OFM_OK;
}

int det_to_mm(const ofm_c3d *c, double mm, float **pts, ofm_error *err)
{
    if (mm == 1.0 || !c->points)
        return OFM_OK;
    if (own_copy(c, pts, err))
        return OFM_ENOMEM;
    size_t cnt = c->nframes * c->npoints;
    for (size_t i = 0; i < cnt; i++) {
        float *s = *pts + 4 * i;
        if (ofm_c3d_sample_valid(s))
            for (int k = 0; k < 3; k++)
                s[k] = (float)(s[k] * mm);
    }
    return OFM_OK;
}

/* Sample o of the working copy made invalid, as the reader stores one. */
static void drop_sample(float *o)
{
    o[0] = o[1] = o[2] = 0.0f;
    o[3] = -1.0f;
}

static int valid_at(const ofm_c3d *c, const float *pts, size_t f, size_t p)
{
    return ofm_c3d_sample_valid(pts + (f * c->npoints + p) * 4);
}

/* ---- one marker: spikes out, short gaps bridged ---------------------------- */

/* The cubic Hermite curve from sample a (frame g0 - 1) to sample b (frame
 * g1) of point p, at frame g (g0 <= g < g1), coordinate k: its end slopes
 * the one-frame differences beyond a and b (the chord's where the frame
 * beyond is not valid: ok). */
static double hermite_at(const ofm_c3d *c, const float *pts, const unsigned char *ok, size_t p,
                         size_t g0, size_t g1, size_t g, int k)
{
    size_t n = c->nframes, np = c->npoints;
    const float *a = pts + ((g0 - 1) * np + p) * 4, *b = pts + (g1 * np + p) * 4;
    double len = (double)(g1 - g0 + 1); /* frames from a to b */
    double chord = ((double)b[k] - (double)a[k]) / len;
    double m0 = g0 >= 2 && ok[g0 - 2] ? (double)a[k] - (double)a[(long)k - (long)np * 4] : chord;
    double m1 = g1 + 1 < n && ok[g1 + 1] ? (double)b[(size_t)k + np * 4] - (double)b[k] : chord;
    double s = (double)(g - g0 + 1) / len, s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * a[k] + (s3 - 2 * s2 + s) * len * m0 +
           (-2 * s3 + 3 * s2) * b[k] + (s3 - s2) * len * m1;
}

/* Frames [g0, g1) of point p in pts filled by hermite_at; the residuals 0. */
static void bridge_gap(const ofm_c3d *c, float *pts, const unsigned char *ok, size_t p,
                       size_t g0, size_t g1)
{
    size_t np = c->npoints;
    for (size_t g = g0; g < g1; g++) {
        float v[3];
        for (int k = 0; k < 3; k++)
            v[k] = (float)hermite_at(c, pts, ok, p, g0, g1, g, k);
        float *o = pts + (g * np + p) * 4;
        o[0] = v[0];
        o[1] = v[1];
        o[2] = v[2];
        o[3] = 0.0f;
    }
}

/* Spikes at both ends of a short run of samples that are not (spike[],
 * ok[]): the run is a marker swapped or mislabelled for a few frames when
 * it departs more than DET_ISLAND_MM from the curve bridging it from the
 * good samples beyond the spikes; then it is marked a spike too. Returns
 * the samples so marked. */
#define DET_ISLAND_MM 30.0
static size_t spike_islands(const ofm_c3d *c, const float *src, const unsigned char *ok,
                            unsigned char *spike, size_t p, size_t maxgap)
{
    size_t n = c->nframes, np = c->npoints, marked = 0;
    for (size_t f = 1; f + 1 < n; f++) {
        if (!spike[f - 1] || spike[f] || !ok[f])
            continue;
        size_t e = f; /* [f, e): the run */
        while (e + 1 < n && ok[e] && !spike[e])
            e++;
        size_t a = f - 1, b = e; /* the good samples beyond the spikes */
        while (a > 0 && spike[a])
            a--;
        while (b + 1 < n && spike[b])
            b++;
        if (!spike[e] || e - f > maxgap || spike[a] || !ok[a] || spike[b] || !ok[b]) {
            f = e;
            continue;
        }
        double worst = 0.0;
        for (size_t g = f; g < e; g++) {
            const float *x = src + (g * np + p) * 4;
            double d2 = 0.0;
            for (int k = 0; k < 3; k++) {
                double d = (double)x[k] - hermite_at(c, src, ok, p, a + 1, b, g, k);
                d2 += d * d;
            }
            worst = d2 > worst ? d2 : worst;
        }
        if (worst > DET_ISLAND_MM * DET_ISLAND_MM) {
            memset(spike + f, 1, e - f);
            marked += e - f;
        }
        f = e;
    }
    return marked;
}

/* Point p: its samples at the origin made invalid (a gap as some writers
 * store it: ofm_c3d_marker_valid), its spikes dropped (a sample farther
 * than lim mm from its two valid neighbours' mean, judged on the samples
 * as they were), then its interior gaps of at most maxgap frames bridged;
 * ok (nframes) holds its validity, kept up to date. 0, or OFM_ENOMEM. */
static int prepare_point(const ofm_c3d *c, size_t p, double lim, size_t maxgap,
                         unsigned char *ok, unsigned char *spike, float **pts, ofm_error *err)
{
    size_t n = c->nframes, np = c->npoints, nsp = 0, nzero = 0;
    const float *src = *pts ? *pts : c->points;
    for (size_t f = 0; f < n; f++) {
        const float *s = src + (f * np + p) * 4;
        ok[f] = (unsigned char)ofm_c3d_marker_valid(s);
        nzero += !ok[f] && ofm_c3d_sample_valid(s);
    }
    if (nzero) {
        if (own_copy(c, pts, err))
            return OFM_ENOMEM;
        src = *pts;
        for (size_t f = 0; f < n; f++)
            if (!ok[f])
                drop_sample(*pts + (f * np + p) * 4);
    }
    for (size_t f = 1; f + 1 < n; f++) {
        spike[f] = 0;
        if (!ok[f - 1] || !ok[f] || !ok[f + 1])
            continue;
        const float *x = src + (f * np + p) * 4, *a = x - np * 4, *b = x + np * 4;
        double d2 = 0.0;
        for (int k = 0; k < 3; k++) {
            double d = (double)x[k] - 0.5 * ((double)a[k] + (double)b[k]);
            d2 += d * d;
        }
        spike[f] = d2 > lim * lim;
        nsp += spike[f];
    }
    spike[0] = spike[n - 1] = 0;
    if (nsp >= 2)
        nsp += spike_islands(c, src, ok, spike, p, maxgap);
    if (nsp) {
        if (own_copy(c, pts, err))
            return OFM_ENOMEM;
        for (size_t f = 1; f + 1 < n; f++)
            if (spike[f]) {
                drop_sample(*pts + (f * np + p) * 4);
                ok[f] = 0;
            }
    }
    for (size_t f = 1; f + 1 < n; f++) {
        if (ok[f] || !ok[f - 1])
            continue;
        size_t e = f; /* [f, e) invalid */
        while (e < n && !ok[e])
            e++;
        if (e < n && e - f <= maxgap) {
            if (own_copy(c, pts, err))
                return OFM_ENOMEM;
            bridge_gap(c, *pts, ok, p, f, e);
            memset(ok + f, 1, e - f);
        }
        f = e;
    }
    return OFM_OK;
}

int det_prepare_markers(const ofm_c3d *c, const det_markers *m, double max_acc, double max_s,
                        double noise_limit, float **pts, double *noise, ofm_error *err)
{
    *noise = 0.0;
    size_t n = c->nframes, np = c->npoints;
    if (n < 3 || !c->points)
        return OFM_OK;
    /* a sample that far from its neighbours' mean needs an acceleration
     * above max_acc (mm/s^2): (x[f-1] - 2 x[f] + x[f+1]) rate^2 */
    double dt = 1.0 / c->point_rate, lim = 0.5 * max_acc * dt * dt;
    size_t maxgap = (size_t)(max_s * c->point_rate + 0.5);
    long used[MAX_USED];
    size_t nu = used_points(m, used);
    /* the noise from the first pelvis reference's markers (both, or one) */
    long ref[2] = {m->nrefs ? m->refs[0].a : -1, m->nrefs ? m->refs[0].b : -1};
    unsigned char *ok = malloc(2 * n);
    double *d3 = malloc(2 * 3 * n * sizeof *d3);
    if (!ok || !d3) {
        free(ok);
        free(d3);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    size_t nd = 0;
    int rc = OFM_OK;
    for (size_t i = 0; i < nu && rc == OFM_OK; i++) {
        size_t p = (size_t)used[i];
        if (p >= np)
            continue;
        rc = prepare_point(c, p, lim, maxgap, ok, ok + n, pts, err);
        if (rc || ((long)p != ref[0] && (long)p != ref[1]))
            continue;
        /* white noise of SD s: the third difference has SD sqrt(20) s */
        const float *src = *pts ? *pts : c->points;
        for (size_t f = 3; f < n; f++) {
            if (!ok[f - 3] || !ok[f - 2] || !ok[f - 1] || !ok[f])
                continue;
            const float *s3 = src + (f * np + p) * 4, *s2 = s3 - np * 4, *s1 = s2 - np * 4,
                        *s0 = s1 - np * 4;
            for (int k = 0; k < 3; k++)
                d3[nd++] = fabs(((double)s3[k] - (double)s0[k]) -
                                3.0 * ((double)s2[k] - (double)s1[k]));
        }
    }
    /* whose median |value| is 0.6745 sqrt(20) s = 3.016 s; the median is
     * taken only when more than half the values say noise_limit is passed */
    size_t above = 0;
    for (size_t i = 0; i < nd; i++)
        above += d3[i] > 3.016 * noise_limit;
    if (rc == OFM_OK && nd && 2 * above > nd)
        *noise = ofm_median_d(d3, nd) / 3.016;
    free(ok);
    free(d3);
    return rc;
}

/* ---- smoothing ------------------------------------------------------------ */

/* x[0..len) through a 2nd-order Butterworth low-pass (coefficients b, a),
 * forward then backward (zero phase), each pass started at rest on its
 * first value; y scratch of len. */
static void filtfilt(double *x, double *y, size_t len, const double b[3], const double a[3])
{
    for (int pass = 0; pass < 2; pass++) {
        double x1 = x[0], x2 = x[0], y1 = x[0], y2 = x[0];
        for (size_t i = 0; i < len; i++) {
            double yy = b[0] * x[i] + b[1] * x1 + b[2] * x2 - a[1] * y1 - a[2] * y2;
            x2 = x1;
            x1 = x[i];
            y2 = y1;
            y1 = yy;
            y[i] = yy;
        }
        for (size_t i = 0; i < len; i++)
            x[i] = y[len - 1 - i];
    }
}

int det_smooth(const ofm_c3d *c, const det_markers *m, double fc, float **pts, ofm_error *err)
{
    size_t n = c->nframes, np = c->npoints;
    if (n < DET_SMOOTH_MIN_RUN || !c->points)
        return OFM_OK;
    if (fc > c->point_rate / 4.0)
        fc = c->point_rate / 4.0;
    /* bilinear transform of the analogue Butterworth, prewarped */
    double sn, cs;
    dm_sincos(3.14159265358979323846 * fc / c->point_rate, &sn, &cs);
    double w = sn / cs, r2 = sqrt(2.0) * w, d = 1.0 + r2 + w * w;
    const double b[3] = {w * w / d, 2.0 * w * w / d, w * w / d};
    const double a[3] = {1.0, 2.0 * (w * w - 1.0) / d, (1.0 - r2 + w * w) / d};
    if (own_copy(c, pts, err))
        return OFM_ENOMEM;
    double *x = malloc(2 * n * sizeof *x);
    if (!x)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    long used[MAX_USED];
    size_t nu = used_points(m, used);
    for (size_t i = 0; i < nu; i++) {
        size_t p = (size_t)used[i];
        if (p >= np)
            continue;
        for (size_t f = 0; f < n;) {
            if (!valid_at(c, *pts, f, p)) {
                f++;
                continue;
            }
            size_t e = f;
            while (e < n && valid_at(c, *pts, e, p))
                e++;
            /* each run of valid samples on its own; too short ones stay */
            if (e - f >= DET_SMOOTH_MIN_RUN)
                for (int k = 0; k < 3; k++) {
                    for (size_t q = f; q < e; q++)
                        x[q - f] = (*pts)[(q * np + p) * 4 + (size_t)k];
                    filtfilt(x, x + n, e - f, b, a);
                    for (size_t q = f; q < e; q++)
                        (*pts)[(q * np + p) * 4 + (size_t)k] = (float)x[q - f];
                }
            f = e;
        }
    }
    free(x);
    return OFM_OK;
}
