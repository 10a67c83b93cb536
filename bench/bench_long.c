/*
 * bench_long.c — time per frame of `ofm process` on long walking trials, as
 * whole processes: Default's static trial and Default's walking trial tiled
 * to N frames (written by bench_memory --make, which lives beside this
 * program), for N = 1,000 10,000 50,000 100,000 unless given.
 *
 *   bench_long [N ...]
 * Each size is run R times (7 up to 10,000 frames, 3 above) with
 * plat_run_usage, each run writing a new output after sync(); prints the
 * median wall time and the median CPU time (user + system of that child)
 * per frame in microseconds, and the median peak RSS. Target: <= 5 us per
 * frame at every size, memory no higher than 86 MB at 100,000 frames.
 * Needs ../shared (or $OFM_SHARED).
 */
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Run argv to completion: wall s, cpu s, peak KB; 0 when it exited 0. */
static int run(char *const *argv, double *wall, double *cpu, double *kb)
{
    plat_usage u;
    int rc = bench_run(argv, &u);
    *wall = u.wall_s;
    *cpu = u.cpu_s;
    *kb = (double)u.peak_kb;
    return rc;
}

int main(int argc, char **argv)
{
    const char *root = getenv("OFM_SHARED") ? getenv("OFM_SHARED") : "../shared";
    char dir[4096], up[4200], ofm[4300], maker[4300], sp[4200];
    bench_self_dir(dir, sizeof dir, argv[0]);
    snprintf(up, sizeof up, "%s/..", dir);
    bench_exe_path(ofm, sizeof ofm, up, "ofm");
    bench_exe_path(maker, sizeof maker, dir, "bench_memory");
    snprintf(sp, sizeof sp, "%s/data/openofm/Default/static.c3d", root);
    if (!bench_is_file(sp)) {
        printf("bench_long: skipped, no %s (set OFM_SHARED or put the shared "
               "folder beside the checkout)\n", sp);
        return 0;
    }
    if (!bench_is_file(ofm) || !bench_is_file(maker)) {
        fprintf(stderr, "bench_long: needs %s and %s\n", ofm, maker);
        return 2;
    }
    size_t sizes[16] = {1000, 10000, 50000, 100000};
    size_t ns = 4;
    if (argc > 1) {
        ns = 0;
        for (int i = 1; i < argc && ns < 16; i++)
            sizes[ns++] = (size_t)strtoul(argv[i], NULL, 10);
    }
    char tmpl[4096];
    if (bench_tmpdir(tmpl, sizeof tmpl, "long") != 0)
        return 1;
    printf("ofm process, Default static + walking trial tiled to N frames, "
           "whole processes:\n");
    int rc = 0;
    for (size_t i = 0; i < ns && rc == 0; i++) {
        char in[4200], out[4200], nbuf[32];
        snprintf(in, sizeof in, "%s/walk.c3d", tmpl);
        snprintf(out, sizeof out, "%s/walk_ofm.c3d", tmpl);
        snprintf(nbuf, sizeof nbuf, "%zu", sizes[i]);
        char *mk[] = {maker, "--make", nbuf, in, NULL};
        double w, c, k;
        if (run(mk, &w, &c, &k) != 0) {
            fprintf(stderr, "bench_long: cannot make a %zu-frame trial\n", sizes[i]);
            rc = 1;
            break;
        }
        char *pr[] = {ofm, "process", "--static", sp, "--dynamic", in, "-o", out, NULL};
        int reps = sizes[i] <= 10000 ? 7 : 3;
        double wall[7], cpu[7], kb[7];
        for (int r = 0; r < reps && rc == 0; r++) {
            /* each run writes a new output, after sync(), untimed: the
             * trial just made is on disk and the last run's output is
             * gone, neither written back nor discarded by the kernel
             * while this run is timed (on a 2-core machine that took a
             * core from some runs: 10,000 frames 5.3 or 7.4 us/frame) */
            plat_remove(out);
            plat_sync();
            if (run(pr, &wall[r], &cpu[r], &kb[r]) != 0) {
                fprintf(stderr, "bench_long: ofm process failed on %zu frames\n",
                        sizes[i]);
                rc = 1;
            }
        }
        if (rc)
            break;
        qsort(wall, (size_t)reps, sizeof wall[0], cmp);
        qsort(cpu, (size_t)reps, sizeof cpu[0], cmp);
        qsort(kb, (size_t)reps, sizeof kb[0], cmp);
        double n = (double)sizes[i];
        printf("%7zu frames: wall %.3f s = %5.2f us/frame (min %.2f), cpu %5.2f "
               "us/frame, peak %.1f MB\n",
               sizes[i], wall[reps / 2], wall[reps / 2] / n * 1e6, wall[0] / n * 1e6,
               cpu[reps / 2] / n * 1e6, kb[reps / 2] / 1024.0);
        plat_remove(in);
        plat_remove(out);
    }
    bench_remove_tree(tmpl);
    printf("target: <= 5 us/frame at every size; <= 86 MB at 100,000 frames\n");
    return rc;
}
