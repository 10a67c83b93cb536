/*
 * bench_process.c — wall time of a whole `ofm process`: read the static and
 * the walking trial, calibrate, process, store the outputs in the walking
 * trial's C3D and write it. Prints the median (and min/max) of N runs in ms.
 *
 *   bench_process [static.c3d dynamic.c3d [N [out.c3d]]]
 * Defaults: ../shared/data/openofm/Default/{static,dynamic}.c3d, N = 50,
 * out = out.c3d in a fresh temporary folder (removed at the end). Target:
 * median <= 5 ms.
 */
#include "ofm/c3d.h"
#include "ofm/model.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"

static double now_ms(void)
{
    return plat_now() * 1e3;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Phase times of the last run (ms): read, calibrate, process, write. */
static double phase[4];

/* One full run; returns 0 on success. */
static int run(const char *sp, const char *dp, const char *op, ofm_error *err)
{
    double t0 = now_ms(), t1 = t0, t2 = t0, t3 = t0;
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *st = NULL, *dy = NULL;
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    ofm_settings ss, ds;
    int rc;
    ofm_settings_init(&ss);
    ofm_settings_init(&ds);
    if ((rc = ofm_c3d_read(sp, &cs, err)) || (rc = ofm_c3d_read(dp, &cd, err)) ||
        (rc = ofm_trial_from_c3d(cs, sp, &st, err)) ||
        (rc = ofm_trial_from_c3d(cd, dp, &dy, err)))
        goto done;
    ofm_settings_from_c3d(cs, &ss);
    ofm_settings_from_c3d(cd, &ds);
    t1 = now_ms();
    if ((rc = ofm_calibrate(st, &ss, &cal, err)))
        goto done;
    t2 = now_ms();
    if ((rc = ofm_process_dynamic(dy, cal, &ds, &o, err)))
        goto done;
    t3 = now_ms();
    if ((rc = ofm_outputs_to_c3d(o, cd, err)) ||
        (rc = ofm_calib_to_c3d(cal, cd, err)) ||
        (rc = ofm_c3d_write(cd, op, err)))
        goto done;
    phase[0] = t1 - t0;
    phase[1] = t2 - t1;
    phase[2] = t3 - t2;
    phase[3] = now_ms() - t3;
done:
    ofm_outputs_free(o);
    ofm_calib_free(cal);
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    return rc;
}

int main(int argc, char **argv)
{
    const char *root = getenv("OFM_SHARED") ? getenv("OFM_SHARED") : "../shared";
    char sp[4096], dp[4096];
    snprintf(sp, sizeof sp, "%s/data/openofm/Default/static.c3d", root);
    snprintf(dp, sizeof dp, "%s/data/openofm/Default/dynamic.c3d", root);
    const char *s = argc > 2 ? argv[1] : sp, *d = argc > 2 ? argv[2] : dp;
    int n = argc > 3 ? atoi(argv[3]) : 50;
    char tmp[4000] = "", tmp_out[4100];
    const char *out = argc > 4 ? argv[4] : NULL;
    if (!out) {
        if (bench_tmpdir(tmp, sizeof tmp, "process") != 0)
            return 1;
        snprintf(tmp_out, sizeof tmp_out, "%s/out.c3d", tmp);
        out = tmp_out;
    }
    if (n < 1)
        n = 1;
    double *t = malloc((size_t)n * sizeof *t);
    if (!t)
        return 1;
    ofm_error err;
    ofm_error_clear(&err);
    if (run(s, d, out, &err) != 0) { /* warm-up, and fail early */
        fprintf(stderr, "bench_process: %s\n", err.msg);
        free(t);
        return 1;
    }
    double *ph[4];
    for (int k = 0; k < 4; k++)
        ph[k] = malloc((size_t)n * sizeof **ph);
    for (int i = 0; i < n; i++) {
        double t0 = now_ms();
        if (!ph[0] || !ph[1] || !ph[2] || !ph[3] || run(s, d, out, &err) != 0) {
            fprintf(stderr, "bench_process: %s\n", err.msg);
            for (int k = 0; k < 4; k++)
                free(ph[k]);
            free(t);
            return 1;
        }
        t[i] = now_ms() - t0;
        for (int k = 0; k < 4; k++)
            ph[k][i] = phase[k];
    }
    qsort(t, (size_t)n, sizeof *t, cmp);
    for (int k = 0; k < 4; k++)
        qsort(ph[k], (size_t)n, sizeof *ph[k], cmp);
    printf("phases (median ms): read+trials %.3f, calibrate %.3f, process %.3f, "
           "store+write %.3f\n",
           ph[0][n / 2], ph[1][n / 2], ph[2][n / 2], ph[3][n / 2]);
    for (int k = 0; k < 4; k++)
        free(ph[k]);
    printf("ofm process (read 2 C3D + calibrate + process + write C3D): "
           "median %.3f ms, min %.3f, max %.3f over %d runs (target <= 5 ms)\n",
           t[n / 2], t[0], t[n - 1], n);
    free(t);
    if (tmp[0])
        bench_remove_tree(tmp);
    return 0;
}
