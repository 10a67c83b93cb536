/*
 * reruns.c — the heel after K runs of Vicon's older pipeline (reruns.h).
 */
#include "model/reruns.h"

#include "model/replace4.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const names[OFM_HEEL_N] = {"HEE", "LCA", "STL", "CPG",
                                              "HE1"};

void ofm_heel_hist_init(ofm_heel_hist *h)
{
    memset(h, 0, sizeof *h);
}

void ofm_heel_hist_free(ofm_heel_hist *h)
{
    for (int k = 0; k < OFM_HEEL_N; k++)
        free(h->m[k]);
    ofm_heel_hist_init(h);
}

static int grow(ofm_heel_hist *h, size_t need, ofm_error *err)
{
    if (need <= h->cap)
        return OFM_OK;
    size_t cap = h->cap ? h->cap : 1024;
    while (cap < need)
        cap *= 2;
    for (int k = 0; k < OFM_HEEL_N; k++) {
        double *m = realloc(h->m[k], cap * 3 * sizeof *m);
        if (!m)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for the heel");
        h->m[k] = m;
    }
    h->cap = cap;
    return OFM_OK;
}

int ofm_heel_hist_add(ofm_heel_hist *h, const ofm_pts *p, int side,
                      ofm_error *err)
{
    int rc = grow(h, h->n + p->nframes, err);
    if (rc)
        return rc;
    const double *hee = ofm_pts_side(p, side, "HEE");
    h->have_raw = hee != NULL;
    h->have_he1 = ofm_pts_side(p, side, "HE1") != NULL;
    for (int k = 0; k < OFM_HEEL_N; k++) {
        const double *x = k == OFM_HEEL_HEE && !hee
                              ? ofm_pts_side(p, side, "HE1")
                              : ofm_pts_side(p, side, names[k]);
        double *to = h->m[k] + 3 * h->n;
        if (x)
            memcpy(to, x, p->nframes * 3 * sizeof *to);
        else
            for (size_t i = 0; i < p->nframes * 3; i++)
                to[i] = NAN;
    }
    h->n += p->nframes;
    return OFM_OK;
}

/* Largest distance between a and b over the frames where both exist. */
static double max_dist(const double *a, const double *b, size_t n)
{
    double worst = NAN;
    for (size_t i = 0; i < n; i++) {
        double d = v3_dist(a + 3 * i, b + 3 * i);
        if (!isnan(d) && !(d <= worst))
            worst = d;
    }
    return worst;
}

int ofm_heel_passes(const ofm_heel_hist *h, int K, double avg[][4][3],
                    double *dev, ofm_error *err)
{
    if (K < 1 || K > OFM_VICON_RERUNS_MAX)
        return ofm_error_set(err, OFM_EUSAGE, "heel passes: %d is not 1..%d",
                             K, OFM_VICON_RERUNS_MAX);
    size_t n = h->n, bytes = (n ? n : 1) * 3 * sizeof(double);
    double *q[4] = {NULL, NULL, NULL, NULL};
    int rc = OFM_OK;
    for (int k = 0; k < 4; k++)
        if (!(q[k] = malloc(bytes)))
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory for the heel");
    if (rc == OFM_OK && n)
        memcpy(q[0], h->m[OFM_HEEL_HEE], n * 3 * sizeof(double));
    for (int j = 0; rc == OFM_OK && j < K; j++) {
        /* run j + 1: its heel is the last run's; LCA, STL, CPG raw */
        for (int k = 1; k < 4 && n; k++)
            memcpy(q[k], h->m[k], n * 3 * sizeof(double));
        ofm_r4_sums s;
        memset(&s, 0, sizeof s);
        ofm_replace4_accumulate(&s, q, n, n); /* every frame */
        ofm_replace4_averages(&s, avg[j]);
        rc = ofm_replace4_apply(q, n, (const double(*)[3])avg[j], err);
        if (rc == OFM_OK && dev)
            dev[j] = h->have_he1 ? max_dist(q[0], h->m[OFM_HEEL_HE1], n) : NAN;
    }
    for (int k = 0; k < 4; k++)
        free(q[k]);
    return rc;
}

int ofm_heel_detect(const ofm_heel_hist *h, int *k, int *best, double *dev,
                    ofm_error *err)
{
    *k = 0;
    *best = 0;
    *dev = NAN;
    if (!h->have_raw || !h->have_he1)
        return OFM_OK; /* nothing to compare */
    double avg[OFM_VICON_RERUNS_MAX][4][3], d[OFM_VICON_RERUNS_MAX];
    int rc = ofm_heel_passes(h, OFM_VICON_RERUNS_MAX, avg, d, err);
    if (rc)
        return rc;
    for (int j = 0; j < OFM_VICON_RERUNS_MAX; j++) {
        if (isnan(d[j]))
            continue;
        if (!*best || d[j] < *dev) {
            *best = j + 1;
            *dev = d[j];
        }
        if (!*k && d[j] <= OFM_RERUNS_FIT_MM)
            *k = j + 1;
    }
    if (*k)
        *dev = d[*k - 1];
    return OFM_OK;
}
