/*
 * replace4.c — REPLACE4 (see replace4.h).
 */
#include "model/replace4.h"

#include "geom/geom.h"

#include <math.h>
#include <stdlib.h>

enum { R4_CHUNK = 64 };

/* Sub-frames predicting marker k in frames [i0, i0 + m), m <= R4_CHUNK,
 * into f and ok (1 where built): [p(k+2), p(k+1) - p(k+2), p(k+2) -
 * p(k+3)], order xyz, built together (geom_frames_build_n). */
static void subframes(geom_frame *f, unsigned char *ok, double *const p[4],
                      int k, size_t i0, size_t m)
{
    const double *o = p[(k + 2) % 4] + 3 * i0;
    const double *l = p[(k + 1) % 4] + 3 * i0;
    const double *q = p[(k + 3) % 4] + 3 * i0;
    double a[R4_CHUNK][3], b[R4_CHUNK][3];
    for (size_t j = 0; j < m; j++) {
        v3_sub(a[j], l + 3 * j, o + 3 * j);
        v3_sub(b[j], o + 3 * j, q + 3 * j);
    }
    static const geom_order xyz = {{0, 1, 2}, 1};
    geom_frames_build_n(f, ok, o, &a[0][0], &b[0][0], m, &xyz);
}

size_t ofm_replace4_navg(size_t nframes, int ends_trial, size_t trial_frames)
{
    /* Vicon's averages leave the trial's last frame out (found on the
     * Default trial, docs/model-v1.0.md: with it the right forefoot is
     * 0.048 mm off, without it 5e-5 mm) */
    return ends_trial && trial_frames > 1 && nframes > 0 ? nframes - 1
                                                         : nframes;
}

/* Add marker x's local position in sub-frame f (when both exist). */
static void add_local(double sum[3], size_t *n, const geom_frame *f, int ok,
                      const double *x)
{
    double l[3];
    if (!ok || v3_isnan(x))
        return;
    geom_to_local(l, f, x);
    v3_add(sum, sum, l);
    (*n)++;
}

void ofm_replace4_accumulate(ofm_r4_sums *s, double *const p[4],
                             size_t nframes, size_t navg)
{
    if (navg > nframes)
        navg = nframes;
    for (int k = 0; k < 4; k++)
        for (size_t i0 = 0; i0 < navg; i0 += R4_CHUNK) {
            size_t m = navg - i0 < R4_CHUNK ? navg - i0 : R4_CHUNK;
            geom_frame f[R4_CHUNK];
            unsigned char ok[R4_CHUNK];
            subframes(f, ok, p, k, i0, m);
            for (size_t j = 0; j < m; j++) /* in frame order */
                add_local(s->sum[k], &s->n[k], &f[j], ok[j],
                          p[k] + 3 * (i0 + j));
        }
}

void ofm_replace4_averages(const ofm_r4_sums *s, double avg[4][3])
{
    for (int k = 0; k < 4; k++) {
        if (s->n[k])
            v3_scale(avg[k], s->sum[k], 1.0 / (double)s->n[k]);
        else
            v3_nan(avg[k]);
    }
}

/* The markers smoothed / filled from their predictions: sub-frame sf[k]
 * with the average avg[k]. The sub-frames were all built from the original
 * markers before, so a marker changed here changes no other's prediction. */
static void blend(double *p[4], size_t nframes, const double avg[4][3],
                  const geom_frame *sf, const unsigned char *ok)
{
    for (int k = 0; k < 4; k++) {
        if (v3_isnan(avg[k]))
            continue; /* no prediction: every marker kept (or its gap) */
        for (size_t i = 0; i < nframes; i++) {
            size_t j = (size_t)k * nframes + i;
            if (!ok[j])
                continue;
            double v[3];
            geom_to_global(v, &sf[j], avg[k]);
            if (v3_isnan(v))
                continue;             /* keep the marker (or its gap) */
            double *x = p[k] + 3 * i;
            if (v3_isnan(x))
                v3_copy(x, v);        /* fill the gap */
            else
                v3_mid(x, x, v);      /* smooth */
        }
    }
}

/* REPLACE4 with the averages `avg`, or (avg NULL) with the averages of
 * frames [0, navg) of p itself, stored in `local` when not NULL. Every
 * sub-frame is built once. */
static int replace4(double *p[4], size_t nframes, size_t navg,
                    const double avg[4][3], double local[4][3],
                    ofm_error *err)
{
    /* every sub-frame from the original markers: all four first */
    geom_frame *sf = malloc(4 * nframes * sizeof *sf + 1);
    unsigned char *ok = malloc(4 * nframes + 1);
    if (!sf || !ok) {
        free(sf);
        free(ok);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory in REPLACE4");
    }
    for (int k = 0; k < 4; k++)
        for (size_t i0 = 0; i0 < nframes; i0 += R4_CHUNK) {
            size_t m = nframes - i0 < R4_CHUNK ? nframes - i0 : R4_CHUNK;
            size_t at = (size_t)k * nframes + i0;
            subframes(&sf[at], &ok[at], p, k, i0, m);
        }
    double own[4][3];
    if (!avg) {
        ofm_r4_sums s = {{{0}}, {0}};
        for (int k = 0; k < 4; k++)
            for (size_t i = 0; i < navg && i < nframes; i++)
                add_local(s.sum[k], &s.n[k], &sf[k * nframes + i],
                          ok[k * nframes + i], p[k] + 3 * i);
        ofm_replace4_averages(&s, own);
        if (local)
            for (int k = 0; k < 4; k++)
                v3_copy(local[k], own[k]);
        avg = (const double(*)[3])own;
    }
    blend(p, nframes, avg, sf, ok);
    free(sf);
    free(ok);
    return OFM_OK;
}

int ofm_replace4_apply(double *p[4], size_t nframes, const double avg[4][3],
                       ofm_error *err)
{
    return replace4(p, nframes, 0, avg, NULL, err);
}

int ofm_replace4(double *p[4], size_t nframes, double local[4][3],
                 ofm_error *err)
{
    return replace4(p, nframes, ofm_replace4_navg(nframes, 1, nframes), NULL,
                    local, err);
}
