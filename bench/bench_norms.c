/*
 * bench_norms.c — the time of building a normative band (what `ofm norms
 * build` does after reading the trials: ofm_band_from_cycles) against the
 * points per cycle.
 *
 * usage: bench_norms [CYCLES]   (default 16)
 *
 * One synthetic trial at 100 Hz whose Left side has CYCLES gait cycles of
 * 100 frames, every OFM channel a known curve (cycle k: sin + k), is cut at
 * 1,001 and at 10,001 points per cycle; the band is built at each and its
 * mean checked against the mean of the curves (known: sin + (CYCLES-1)/2).
 * Each build is repeated for 0.2 s of CPU (a Windows process clock ticks in
 * 15.6 ms steps, so one build can read 0 s and the ratio be meaningless).
 * Prints the CPU seconds a build and their ratio. The build must be
 * linear in points x cycles: 10 times the points may cost at most 30 times
 * the time (a build that scans every point of every cycle at each point,
 * as before issue 19, costs 100 times: 26 s at 16 cycles and 10,001
 * points); exit 1 when it costs more or a value is wrong.
 * Measured (2-core machine, load ~8): 0.003 s CPU at 1,001 points, 0.027 s
 * at 10,001 (before issue 19: 0.26 s and 28.8 s).
 */
#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "platform/platform.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static double build_once(size_t ncycles, size_t npoints, int *bad)
{
    size_t nframes = ncycles * 100 + 1;
    double *x = malloc(nframes * 3 * sizeof *x);
    long *strikes = malloc((ncycles + 1) * sizeof *strikes);
    if (!x || !strikes) {
        free(x);
        free(strikes);
        *bad = 1;
        return 0;
    }
    for (size_t f = 0; f < nframes; f++) {
        double ph = 2.0 * 3.14159265358979 * (double)(f % 100) / 100.0;
        for (int k = 0; k < 3; k++)
            x[f * 3 + (size_t)k] = sin(ph) + (double)(f / 100) + k;
    }
    for (size_t k = 0; k <= ncycles; k++)
        strikes[k] = (long)(k * 100) + 1;
    ofm_error err;
    ofm_cycles *s = ofm_cycles_new(npoints, &err);
    ofm_cycle_trial info = {0};
    snprintf(info.name, sizeof info.name, "synthetic");
    info.version = OFM_V1_0;
    info.first_frame = 1;
    info.nframes = nframes;
    info.rate = 100.0;
    const double *ch[2][OFM_CYCLE_NCHANNELS] = {{0}};
    for (size_t c = 0; c < OFM_CYCLE_NCHANNELS; c++)
        ch[OFM_LEFT][c] = x;
    const long *st[2] = {strikes, NULL}, *of[2] = {NULL, NULL};
    size_t nst[2] = {ncycles + 1, 0}, nof[2] = {0, 0};
    ofm_band *b = NULL;
    double t = 0;
    if (!s || ofm_cycles_add_trial(s, &info, ch, st, nst, of, nof, &err) != 0 ||
        ofm_cycles_compute_means(s, &err) != 0) {
        fprintf(stderr, "bench_norms: %s\n", err.msg);
        *bad = 1;
    } else {
        /* Repeat the build until 0.2 s of CPU have passed: a process clock
         * ticks in 15.6 ms steps on Windows, so one fast build reads 0. */
        double t0 = plat_cpu_seconds(), spent = 0;
        long reps = 0;
        do {
            ofm_band_free(b);
            b = NULL;
            if (ofm_band_from_cycles(s, NULL, &b, &err) != 0) {
                fprintf(stderr, "bench_norms: %s\n", err.msg);
                *bad = 1;
                break;
            }
            reps++;
            spent = plat_cpu_seconds() - t0;
        } while (spent < 0.2 && reps < 100000);
        t = reps > 0 ? spent / (double)reps : 0;
    }
    /* the mean at each point: sin + (ncycles - 1) / 2 + component */
    const ofm_band_curve *c = b ? ofm_band_find(b, OFM_BAND_BOTH, "HFTBA", 1) : NULL;
    if (b && (!c || c->npoints != npoints || c->n[npoints / 2] != ncycles))
        *bad = 1;
    for (size_t p = 0; c && p + 1 < npoints; p += npoints / 10) {
        double ph = 2.0 * 3.14159265358979 * (double)p / (double)(npoints - 1);
        double want = sin(ph) + (double)(ncycles - 1) / 2.0 + 1.0;
        if (!(fabs(c->mean[p] - want) < 1e-9)) {
            fprintf(stderr, "bench_norms: mean %.12g at point %zu, want %.12g\n", c->mean[p],
                    p, want);
            *bad = 1;
        }
    }
    ofm_band_free(b);
    ofm_cycles_free(s);
    free(x);
    free(strikes);
    return t;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? strtol(argv[1], NULL, 10) : 16;
    if (n < 2 || n > 1000) {
        fprintf(stderr, "usage: bench_norms [CYCLES 2-1000]\n");
        return 2;
    }
    int bad = 0;
    double t1 = build_once((size_t)n, 1001, &bad);
    double t10 = build_once((size_t)n, 10001, &bad);
    double ratio = t10 / (t1 > 1e-7 ? t1 : 1e-7);
    printf("bench_norms: %ld cycles: band at 1,001 points %.5f s, at 10,001 points %.5f s "
           "CPU a build (x%.1f for x10 points; linear: at most x30)\n", n, t1, t10, ratio);
    if (bad)
        printf("bench_norms: FAILED: a band value is wrong\n");
    if (ratio > 30)
        printf("bench_norms: FAILED: the build is not linear in the points\n");
    return bad || ratio > 30 ? 1 : 0;
}
