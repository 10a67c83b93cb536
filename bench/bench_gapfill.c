/*
 * bench_gapfill.c — what GapFill = auto (src/model/gapfill_auto.c) costs:
 * the whole `ofm process` job (read both C3D files, calibrate, process the
 * walking trial, store the outputs and write the C3D) on the Default walk
 * (205 frames) complete, and with gaps blanked and filled; and the filler
 * alone. Prints the medians of N runs in ms.
 *
 *   bench_gapfill [N]        (default 30; needs ../shared or $OFM_SHARED)
 *
 * Target: the trial with gaps, filled, under 2x the complete trial's time.
 * Gap sets: "six" = RP1M 30, LLCA 30, RSHN 60, RHLX 10, LASI 30 frames and
 * RTOE + RP5M 30 frames together; "all" = every one of the 36 markers
 * missing for 30 frames (each at another place).
 */
#include "model/gapfill.h"
#include "ofm/c3d.h"
#include "ofm/model.h"

#include <math.h>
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

typedef struct gap {
    const char *marker;
    size_t f0, n;
} gap;

static const gap six[] = {{"RP1M", 110, 30}, {"LLCA", 40, 30},
                          {"RSHN", 80, 60},  {"RHLX", 150, 10},
                          {"LASI", 20, 30},  {"RTOE", 60, 30},
                          {"RP5M", 60, 30}};

static void blank(ofm_trial *t, const char *name, size_t f0, size_t n)
{
    for (size_t i = 0; i < t->nmarkers; i++)
        if (strcmp(t->names[i], name) == 0)
            for (size_t f = f0; f < f0 + n && f < t->nframes; f++)
                for (int c = 0; c < 3; c++)
                    t->xyz[(i * t->nframes + f) * 3 + (size_t)c] = NAN;
}

/* mode 0: complete; 1: six gaps; 2: every marker; fill: GapFill = auto */
static int run(const char *sp, const char *dp, const char *op, int mode,
               int fill, ofm_error *err)
{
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
    if (mode == 1)
        for (size_t k = 0; k < sizeof six / sizeof six[0]; k++)
            blank(dy, six[k].marker, six[k].f0, six[k].n);
    else if (mode == 2)
        for (size_t i = 0; i < dy->nmarkers; i++)
            blank(dy, dy->names[i], (i * 37) % (dy->nframes - 30), 30);
    ofm_settings_from_c3d(cs, &ss);
    ofm_settings_from_c3d(cd, &ds);
    ds.gap_fill = fill ? OFM_GAP_FILL_AUTO : OFM_GAP_FILL_NONE;
    if ((rc = ofm_calibrate(st, &ss, &cal, err)) ||
        (rc = ofm_process_dynamic(dy, cal, &ds, &o, err)) ||
        (rc = ofm_outputs_to_c3d(o, cd, err)) ||
        (rc = ofm_calib_to_c3d(cal, cd, err)) ||
        (rc = ofm_c3d_write(cd, op, err)))
        goto done;
done:
    ofm_outputs_free(o);
    ofm_calib_free(cal);
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    return rc;
}

/* The filler alone on a trial with the gaps of mode. */
static int fill_only(const char *dp, int mode, double *ms, long *filled,
                     size_t *gaps, ofm_error *err)
{
    ofm_c3d *cd = NULL;
    ofm_trial *dy = NULL;
    int rc;
    if ((rc = ofm_c3d_read(dp, &cd, err)) ||
        (rc = ofm_trial_from_c3d(cd, dp, &dy, err))) {
        ofm_c3d_free(cd);
        return rc;
    }
    if (mode == 1)
        for (size_t k = 0; k < sizeof six / sizeof six[0]; k++)
            blank(dy, six[k].marker, six[k].f0, six[k].n);
    else
        for (size_t i = 0; i < dy->nmarkers; i++)
            blank(dy, dy->names[i], (i * 37) % (dy->nframes - 30), 30);
    ofm_gap_report rep;
    double t0 = now_ms();
    *filled = ofm_gapfill_auto(dy, NULL, &rep, err);
    *ms = now_ms() - t0;
    *gaps = rep.ngaps;
    ofm_gap_report_free(&rep);
    ofm_trial_free(dy);
    ofm_c3d_free(cd);
    return *filled < 0 ? OFM_ENOMEM : OFM_OK;
}

int main(int argc, char **argv)
{
    const char *root = getenv("OFM_SHARED") ? getenv("OFM_SHARED") : "../shared";
    char sp[4096], dp[4096];
    snprintf(sp, sizeof sp, "%s/data/openofm/Default/static.c3d", root);
    snprintf(dp, sizeof dp, "%s/data/openofm/Default/dynamic.c3d", root);
    int n = argc > 1 ? atoi(argv[1]) : 30;
    if (n < 1)
        n = 1;
    char tmp[4000], out[4100];
    if (bench_tmpdir(tmp, sizeof tmp, "gapfill") != 0)
        return 1;
    snprintf(out, sizeof out, "%s/out.c3d", tmp);
    static const struct {
        const char *what;
        int mode, fill;
    } runs[] = {{"complete, no fill", 0, 0},
                {"complete, GapFill auto (nothing to do)", 0, 1},
                {"six gaps, no fill", 1, 0},
                {"six gaps, GapFill auto", 1, 1},
                {"36 gaps, GapFill auto", 2, 1}};
    double *t = malloc((size_t)n * sizeof *t), med[5];
    ofm_error err;
    ofm_error_clear(&err);
    int rc = t ? 0 : 1;
    for (size_t r = 0; rc == 0 && r < sizeof runs / sizeof runs[0]; r++) {
        if (run(sp, dp, out, runs[r].mode, runs[r].fill, &err) != 0) {
            fprintf(stderr, "bench_gapfill: %s\n", err.msg);
            rc = 1;
            break;
        }
        for (int i = 0; i < n; i++) {
            double t0 = now_ms();
            run(sp, dp, out, runs[r].mode, runs[r].fill, &err);
            t[i] = now_ms() - t0;
        }
        qsort(t, (size_t)n, sizeof *t, cmp);
        med[r] = t[n / 2];
        printf("ofm process, %-40s median %.3f ms (min %.3f, max %.3f, %d "
               "runs)\n",
               runs[r].what, t[n / 2], t[0], t[n - 1], n);
    }
    if (rc == 0) {
        printf("ratio: six gaps filled / complete %.2f (target < 2); 36 gaps "
               "filled / complete %.2f\n",
               med[3] / med[0], med[4] / med[0]);
        for (int mode = 1; mode <= 2; mode++) {
            double ms;
            long filled = 0;
            size_t gaps = 0;
            for (int i = 0; i < n; i++) {
                if (fill_only(dp, mode, &ms, &filled, &gaps, &err) != 0)
                    break;
                t[i] = ms;
            }
            qsort(t, (size_t)n, sizeof *t, cmp);
            printf("the filler alone, %s: median %.3f ms (min %.3f) for %zu "
                   "gaps (%ld samples filled)\n",
                   mode == 1 ? "six gaps" : "36 gaps", t[n / 2], t[0], gaps,
                   filled);
        }
        printf("load average %.1f\n", bench_loadavg());
    }
    free(t);
    bench_remove_tree(tmp);
    return rc;
}
