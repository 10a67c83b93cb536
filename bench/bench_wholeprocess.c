/*
 * bench_wholeprocess.c — `ofm process`, `ofm static` and `ofm dynamic` on
 * the Default pair timed as whole processes (start-up, dynamic loading and
 * first-touch page faults included), next to /bin/true started the same way
 * in the same run, so the process-creation floor of the machine is on the
 * same line.
 *
 *   bench_wholeprocess [OFM [N [VERSION]]] [-- OTHER ARGS...]
 * OFM defaults to ./ofm beside this program's build folder (build/ofm),
 * N = 50 runs of each command, VERSION = 1.0. After "--", one more command
 * (found on PATH; at most 14 arguments) is timed in the same rounds, e.g.
 * openOFM's Python on the same pair, so both are measured side by side; up
 * to three, each after its own "--" (named A:, B:, C:). To compare two
 * builds or two options, give both as such commands, writing into one
 * folder: this program's own `ofm process` has other arguments and a
 * folder of its own. Data: ../shared or
 * $OFM_SHARED. Each run is plat_run_usage (POSIX: posix_spawn + wait4;
 * Windows: CreateProcess + GetProcessTimes; the floor is ofm --version
 * there, no true.exe);
 * every command runs once a round, each round in a shuffled order (a
 * fixed seed), so a drift of the machine's speed, and what a command leaves
 * behind for the next, touch all of them alike. Prints median, min and max wall time
 * (ms), the median CPU time (user + system of the child, ms: less moved
 * by other work on a busy machine than the wall time) and the median peak
 * resident memory (MiB) of each command, and the load average. The
 * commands' output (both streams) goes to /dev/null; a failing run is said.
 * Targets (v1.0 and v1.1): process <= 6 ms, static <= 4 ms,
 * dynamic --calib <= 3 ms (medians).
 */
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXRUNS 1000
#define MAXOTHER 3

typedef struct cmd {
    const char *name;
    char *argv[16];
    double ms[MAXRUNS];
    double cpu[MAXRUNS]; /* user + system ms of the child */
    double mib[MAXRUNS];
} cmd;

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One run of c: wall ms, CPU ms and peak RSS; 0, or -1 when it failed. */
static int run_once(cmd *c, int i)
{
    plat_usage u;
    int status = -1;
    const char *nul = plat_null_device();
    if (plat_run_usage(c->argv[0], (const char *const *)c->argv, nul, nul, &status, &u) != 0) {
        fprintf(stderr, "bench_wholeprocess: cannot start %s\n", c->argv[0]);
        return -1;
    }
    c->ms[i] = u.wall_s * 1e3;
    c->mib[i] = (double)u.peak_kb / 1024.0;
    c->cpu[i] = u.cpu_s * 1e3;
    if (status != 0) {
        fprintf(stderr, "bench_wholeprocess: %s exited with %d\n", c->name, status);
        return -1;
    }
    return 0;
}

static double median(const double *v, int n);

static void report(cmd *c, int n, double floor_ms, const char *floor_name)
{
    double cpu = median(c->cpu, n);
    qsort(c->ms, (size_t)n, sizeof c->ms[0], cmp);
    qsort(c->mib, (size_t)n, sizeof c->mib[0], cmp);
    double med = n % 2 ? c->ms[n / 2] : (c->ms[n / 2 - 1] + c->ms[n / 2]) / 2;
    printf("%-24s median %6.2f ms  min %6.2f  max %6.2f", c->name, med,
           c->ms[0], c->ms[n - 1]);
    if (floor_ms >= 0)
        printf(" (+%.2f over %s)", med - floor_ms, floor_name);
    printf("  cpu %5.2f ms  peak %.1f MiB\n", cpu, c->mib[n / 2]);
}

static double median(const double *v, int n)
{
    double *s = malloc((size_t)n * sizeof *s);
    if (!s)
        return 0;
    memcpy(s, v, (size_t)n * sizeof *s);
    qsort(s, (size_t)n, sizeof *s, cmp);
    double m = n % 2 ? s[n / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
    free(s);
    return m;
}

int main(int argc, char **argv)
{
    /* the positional arguments, then up to MAXOTHER commands, each after
     * a "--" (its arguments end at the next "--") */
    int npos = argc, nother = 0, other[MAXOTHER], other_end[MAXOTHER];
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--") != 0)
            continue;
        if (nother == 0)
            npos = i;
        else
            other_end[nother - 1] = i;
        if (nother == MAXOTHER) {
            fprintf(stderr, "bench_wholeprocess: at most %d commands after --\n", MAXOTHER);
            return 2;
        }
        other[nother] = i + 1;
        other_end[nother++] = argc;
    }
    for (int k = 0; k < nother; k++)
        if (other[k] >= other_end[k] || other_end[k] - other[k] > 15) {
            fprintf(stderr, "bench_wholeprocess: after --, a command with at most 14 "
                            "arguments\n");
            return 2;
        }
    argc = npos;
    const char *root = getenv("OFM_SHARED") ? getenv("OFM_SHARED") : "../shared";
    char ofm[4096], sp[4096], dp[4096], tmp[4096], calib[4200], out[4200], csv[4200];
    if (argc > 1)
        snprintf(ofm, sizeof ofm, "%s", argv[1]);
    else {
        /* build/bench/bench_wholeprocess -> build/ofm */
        snprintf(ofm, sizeof ofm, "%s", argv[0]);
        char *slash = strrchr(ofm, '/');
        if (slash)
            snprintf(slash, sizeof ofm - (size_t)(slash - ofm), "/../ofm");
        else
            snprintf(ofm, sizeof ofm, "../ofm");
    }
    int n = argc > 2 ? atoi(argv[2]) : 50;
    const char *ver = argc > 3 ? argv[3] : "1.0";
    if (n < 1 || n > MAXRUNS) {
        fprintf(stderr, "bench_wholeprocess: N must be 1..%d\n", MAXRUNS);
        return 2;
    }
    snprintf(sp, sizeof sp, "%s/data/openofm/Default/static.c3d", root);
    snprintf(dp, sizeof dp, "%s/data/openofm/Default/dynamic.c3d", root);
    if (!bench_is_file(sp) || !bench_is_file(dp)) {
        printf("bench_wholeprocess: skipped, no %s (set OFM_SHARED or put the "
               "shared folder beside the checkout)\n", sp);
        return 0;
    }
    if (!bench_is_file(ofm)) {
        fprintf(stderr, "bench_wholeprocess: no program %s (give its path)\n", ofm);
        return 2;
    }
    if (bench_tmpdir(tmp, sizeof tmp, "wp") != 0)
        return 1;
    snprintf(calib, sizeof calib, "%s/calib.txt", tmp);
    snprintf(out, sizeof out, "%s/out.c3d", tmp);
    snprintf(csv, sizeof csv, "%s/out.csv", tmp);
    /* the floor: true(1) where there is one (Windows: ofm --version) */
    static char floor_prog[4096], other_prog[MAXOTHER][4096];
    int have_true = plat_find_program("true", floor_prog, sizeof floor_prog);

    static cmd c[4 + MAXOTHER];
    int nc = 4;
    if (have_true)
        c[0] = (cmd){"/bin/true", {floor_prog, NULL}, {0}, {0}, {0}};
    else
        c[0] = (cmd){"ofm --version", {ofm, "--version", NULL}, {0}, {0}, {0}};
    c[1] = (cmd){"ofm process (C3D + CSV)",
                 {ofm, "process", "--static", sp, "--dynamic", dp, "-o", out,
                  "--csv", csv, "--version", (char *)ver, NULL}, {0}, {0}, {0}};
    c[2] = (cmd){"ofm static", {ofm, "static", sp, "-o", calib, "--version",
                                (char *)ver, NULL}, {0}, {0}, {0}};
    c[3] = (cmd){"ofm dynamic --calib", {ofm, "dynamic", dp, "--calib", calib,
                                         "-o", out, NULL}, {0}, {0}, {0}};
    static char other_name[MAXOTHER][64];
    for (int k = 0; k < nother; k++) {
        /* the name: the program and, for a second one, its letter */
        if (nother > 1)
            snprintf(other_name[k], sizeof other_name[k], "%c: %.20s", 'A' + k, argv[other[k]]);
        else
            snprintf(other_name[k], sizeof other_name[k], "%.23s", argv[other[k]]);
        if (!plat_find_program(argv[other[k]], other_prog[k], sizeof other_prog[k]))
            snprintf(other_prog[k], sizeof other_prog[k], "%s", argv[other[k]]); /* a path */
        cmd *o = &c[4 + k];
        *o = (cmd){other_name[k], {NULL}, {0}, {0}, {0}};
        o->argv[0] = other_prog[k];
        for (int i = other[k] + 1; i < other_end[k]; i++)
            o->argv[i - other[k]] = argv[i];
        nc++;
    }
    /* one unmeasured round: the calibration file exists, caches are warm */
    for (int k = 0; k < nc; k++)
        if (run_once(&c[k], 0) != 0)
            return 1;
    /* each round in an order of its own (a shuffle from a fixed seed), so
     * that no command always follows the same one: what the command before
     * leaves (its output in the page cache, the file system's queue) moved
     * a median by up to 0.5 ms when the order was fixed -- the same
     * program in three places measured 5.73, 5.96 and 6.26 ms */
    unsigned long long seed = 88172645463325252ull;
    for (int i = 0; i < n; i++) {
        int order[4 + MAXOTHER];
        for (int k = 0; k < nc; k++)
            order[k] = k;
        for (int k = nc - 1; k > 0; k--) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            int r = (int)((seed >> 33) % (unsigned long long)(k + 1));
            int t = order[k];
            order[k] = order[r];
            order[r] = t;
        }
        for (int r = 0; r < nc; r++)
            if (run_once(&c[order[r]], i) != 0)
                return 1;
    }
    printf("whole processes, OFM v%s, Default pair, %d runs each, in turn:\n",
           ver, n);
    double floor_ms = median(c[0].ms, n);
    report(&c[0], n, -1, NULL);
    for (int k = 1; k < nc; k++)
        report(&c[k], n, floor_ms, c[0].name);
    printf("targets (wall medians): process <= 6 ms, static <= 4 ms, dynamic "
           "<= 3 ms; load average %.1f\n", bench_loadavg());
    bench_remove_tree(tmp);
    return 0;
}
