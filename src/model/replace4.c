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

int ofm_replace4(double *p[4], size_t nframes, double local[4][3],
                 ofm_error *err)
{
    double *pred = malloc(4 * nframes * 3 * sizeof *pred + 1);
    geom_frame *sf = malloc(nframes * sizeof *sf + 1);
    unsigned char *ok = malloc(nframes + 1);
    if (!pred || !sf || !ok) {
        free(pred);
        free(sf);
        free(ok);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory in REPLACE4");
    }
    for (int k = 0; k < 4; k++) {
        /* Average(pk / sub-frame) over the frames where it exists, except
         * the trial's last frame: Vicon's averages come out that way
         * (found on the Default trial, docs/model-v1.0.md; with the last
         * frame the right forefoot is 0.048 mm off, without it 5e-5 mm) */
        double sum[3] = {0, 0, 0}, avg[3];
        size_t n = 0;
        size_t navg = nframes > 1 ? nframes - 1 : nframes;
        for (size_t i = 0; i < nframes; i++) /* each sub-frame built once */
            ok[i] = subframe(&sf[i], p, k, i) == 0;
        for (size_t i = 0; i < navg; i++) {
            double l[3];
            if (!ok[i] || v3_isnan(p[k] + 3 * i))
                continue;
            geom_to_local(l, &sf[i], p[k] + 3 * i);
            v3_add(sum, sum, l);
            n++;
        }
        if (n)
            v3_scale(avg, sum, 1.0 / (double)n);
        else
            v3_nan(avg);
        if (local)
            v3_copy(local[k], avg);
        double *out = pred + (size_t)k * nframes * 3;
        for (size_t i = 0; i < nframes; i++) {
            if (n && ok[i])
                geom_to_global(out + 3 * i, &sf[i], avg);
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
    free(sf);
    free(ok);
    return OFM_OK;
}
