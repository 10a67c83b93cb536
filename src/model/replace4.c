/*
 * replace4.c — REPLACE4 (see replace4.h).
 */
#include "model/replace4.h"

#include "geom/geom.h"

#include <math.h>
#include <stdlib.h>

/* Sub-frame predicting marker k in frame i. */
static int subframe(geom_frame *f, double *const p[4], int k, size_t i)
{
    const double *o = p[(k + 2) % 4] + 3 * i;
    const double *l = p[(k + 1) % 4] + 3 * i;
    const double *q = p[(k + 3) % 4] + 3 * i;
    double a[3], b[3];
    v3_sub(a, l, o);
    v3_sub(b, o, q);
    static const geom_order xyz = {{0, 1, 2}, 1}; /* "xyz", per frame */
    return geom_frame_build_ord(f, o, a, b, &xyz);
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
        for (size_t i = 0; i < navg; i++) {
            geom_frame f;
            int ok = subframe(&f, p, k, i) == 0;
            add_local(s->sum[k], &s->n[k], &f, ok, p[k] + 3 * i);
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
        for (size_t i = 0; i < nframes; i++)
            ok[k * nframes + i] = subframe(&sf[k * nframes + i], p, k, i) == 0;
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
