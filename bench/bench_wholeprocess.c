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
 * openOFM's Python on the same pair, so both are measured side by side. Data: ../shared or
 * $OFM_SHARED. Each run is posix_spawn + wait4 (rusage of that child);
 * commands run in turn (a b c d a b c d ...) so a drift of the machine's
 * speed touches all of them alike. Prints median, min and max wall time
 * (ms), the median CPU time (user + system of the child, ms: less moved
 * by other work on a busy machine than the wall time) and the median peak
 * resident memory (MiB) of each command, and the load average. The
 * commands' output (both streams) goes to /dev/null; a failing run is said.
 * Targets (v1.0 and v1.1): process <= 6 ms, static <= 4 ms,
 * dynamic --calib <= 3 ms (medians). POSIX only.
 */
#define _DEFAULT_SOURCE /* wait4 */
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define MAXRUNS 1000

typedef struct cmd {
    const char *name;
    int search_path;     /* posix_spawnp: the "--" command */
    char *argv[16];
    double ms[MAXRUNS];
    double cpu[MAXRUNS]; /* user + system ms of the child */
    double mib[MAXRUNS];
} cmd;

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One run of c: wall ms and peak RSS; 0, or -1 when it failed. */
static int run_once(cmd *c, int i)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", 1 /* O_WRONLY */, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", 1 /* O_WRONLY */, 0);
    pid_t pid;
    double t0 = now_ms();
    int rc = c->search_path ? posix_spawnp(&pid, c->argv[0], &fa, NULL, c->argv, environ)
                            : posix_spawn(&pid, c->argv[0], &fa, NULL, c->argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        fprintf(stderr, "bench_wholeprocess: cannot start %s\n", c->argv[0]);
        return -1;
    }
    int status;
    struct rusage ru;
    if (wait4(pid, &status, 0, &ru) != pid)
        return -1;
    c->ms[i] = now_ms() - t0;
    c->mib[i] = ru.ru_maxrss / 1024.0; /* kB on Linux */
    c->cpu[i] = (ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
                (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e3;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr, "bench_wholeprocess: %s exited with %d\n", c->name,
                WIFEXITED(status) ? WEXITSTATUS(status) : -1);
        return -1;
    }
    return 0;
}

static double median(const double *v, int n);

static void report(cmd *c, int n, double floor_ms)
{
    double cpu = median(c->cpu, n);
    qsort(c->ms, (size_t)n, sizeof c->ms[0], cmp);
    qsort(c->mib, (size_t)n, sizeof c->mib[0], cmp);
    double med = n % 2 ? c->ms[n / 2] : (c->ms[n / 2 - 1] + c->ms[n / 2]) / 2;
    printf("%-24s median %6.2f ms  min %6.2f  max %6.2f", c->name, med,
           c->ms[0], c->ms[n - 1]);
    if (floor_ms >= 0)
        printf(" (+%.2f over /bin/true)", med - floor_ms);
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
    /* the positional arguments, then an optional command after "--" */
    int npos = argc, other = 0;
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--") == 0) {
            npos = i;
            other = i + 1;
            break;
        }
    if (other && (other >= argc || argc - other > 15)) {
        fprintf(stderr, "bench_wholeprocess: after --, a command with at most 14 "
                        "arguments\n");
        return 2;
    }
    argc = npos;
    const char *root = getenv("OFM_SHARED") ? getenv("OFM_SHARED") : "../shared";
    char ofm[4096], sp[4096], dp[4096], calib[64], out[64], csv[64];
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
    if (access(sp, R_OK) != 0 || access(dp, R_OK) != 0) {
        printf("bench_wholeprocess: skipped, no %s (set OFM_SHARED or put the "
               "shared folder beside the checkout)\n", sp);
        return 0;
    }
    if (access(ofm, X_OK) != 0) {
        fprintf(stderr, "bench_wholeprocess: no program %s (give its path)\n", ofm);
        return 2;
    }
    long pid = (long)getpid();
    snprintf(calib, sizeof calib, "/tmp/bench_wp_%ld.calib", pid);
    snprintf(out, sizeof out, "/tmp/bench_wp_%ld.c3d", pid);
    snprintf(csv, sizeof csv, "/tmp/bench_wp_%ld.csv", pid);

    static cmd c[5];
    int nc = 4;
    c[0] = (cmd){"/bin/true", 0, {"/bin/true", NULL}, {0}, {0}, {0}};
    c[1] = (cmd){"ofm process (C3D + CSV)", 0,
                 {ofm, "process", "--static", sp, "--dynamic", dp, "-o", out,
                  "--csv", csv, "--version", (char *)ver, NULL}, {0}, {0}, {0}};
    c[2] = (cmd){"ofm static", 0, {ofm, "static", sp, "-o", calib, "--version",
                                (char *)ver, NULL}, {0}, {0}, {0}};
    c[3] = (cmd){"ofm dynamic --calib", 0, {ofm, "dynamic", dp, "--calib", calib,
                                         "-o", out, NULL}, {0}, {0}, {0}};
    static char other_name[64];
    if (other) {
        snprintf(other_name, sizeof other_name, "%.23s", argv[other]);
        c[4] = (cmd){other_name, 1, {NULL}, {0}, {0}, {0}};
        for (int i = other; argv[i] && i - other < 15; i++)
            c[4].argv[i - other] = argv[i];
        nc = 5;
    }
    /* one unmeasured round: the calibration file exists, caches are warm */
    for (int k = 0; k < nc; k++)
        if (run_once(&c[k], 0) != 0)
            return 1;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < nc; k++)
            if (run_once(&c[k], i) != 0)
                return 1;
    printf("whole processes, OFM v%s, Default pair, %d runs each, in turn:\n",
           ver, n);
    double floor_ms = median(c[0].ms, n);
    report(&c[0], n, -1);
    for (int k = 1; k < nc; k++)
        report(&c[k], n, floor_ms);
    double load[1] = {0};
    FILE *la = fopen("/proc/loadavg", "r");
    if (la) {
        if (fscanf(la, "%lf", &load[0]) != 1)
            load[0] = 0;
        fclose(la);
    }
    printf("targets (wall medians): process <= 6 ms, static <= 4 ms, dynamic "
           "<= 3 ms; load average %.1f\n", load[0]);
    remove(calib);
    remove(out);
    remove(csv);
    return 0;
}
