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
    return geom_frame_build(f, o, a, b, "xyz");
}

size_t ofm_replace4_navg(size_t nframes, int ends_trial, size_t trial_frames)
{
    /* Vicon's averages leave the trial's last frame out (found on the
     * Default trial, docs/model-v1.0.md: with it the right forefoot is
     * 0.048 mm off, without it 5e-5 mm) */
    return ends_trial && trial_frames > 1 && nframes > 0 ? nframes - 1
                                                         : nframes;
}

void ofm_replace4_accumulate(ofm_r4_sums *s, double *const p[4],
                             size_t nframes, size_t navg)
{
    if (navg > nframes)
        navg = nframes;
    for (int k = 0; k < 4; k++)
        for (size_t i = 0; i < navg; i++) {
            geom_frame f;
            double l[3];
            if (subframe(&f, p, k, i) != 0 || v3_isnan(p[k] + 3 * i))
                continue;
            geom_to_local(l, &f, p[k] + 3 * i);
            v3_add(s->sum[k], s->sum[k], l);
            s->n[k]++;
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

int ofm_replace4_apply(double *p[4], size_t nframes, const double avg[4][3],
                       ofm_error *err)
{
    /* every prediction from the original markers: all four first */
    double *pred = malloc(4 * nframes * 3 * sizeof *pred + 1);
    if (!pred)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory in REPLACE4");
    for (int k = 0; k < 4; k++) {
        double *out = pred + (size_t)k * nframes * 3;
        int have = !v3_isnan(avg[k]);
        for (size_t i = 0; i < nframes; i++) {
            geom_frame f;
            if (have && subframe(&f, p, k, i) == 0)
                geom_to_global(out + 3 * i, &f, avg[k]);
            else
                v3_nan(out + 3 * i);
        }
    }
    for (int k = 0; k < 4; k++) {
        const double *pr = pred + (size_t)k * nframes * 3;
        for (size_t i = 0; i < nframes; i++) {
            double *x = p[k] + 3 * i;
            const double *v = pr + 3 * i;
            if (v3_isnan(v))
                continue;             /* keep the marker (or its gap) */
            if (v3_isnan(x))
                v3_copy(x, v);        /* fill the gap */
            else
                v3_mid(x, x, v);      /* smooth */
        }
    }
    free(pred);
    return OFM_OK;
}

int ofm_replace4(double *p[4], size_t nframes, double local[4][3],
                 ofm_error *err)
{
    ofm_r4_sums s = {{{0}}, {0}};
    double avg[4][3];
    ofm_replace4_accumulate(&s, p, nframes,
                            ofm_replace4_navg(nframes, 1, nframes));
    ofm_replace4_averages(&s, avg);
    if (local)
        for (int k = 0; k < 4; k++)
            v3_copy(local[k], avg[k]);
    return ofm_replace4_apply(p, nframes, avg, err);
}
