/*
 * bench_long.c — time per frame of `ofm process` on long walking trials, as
 * whole processes: Default's static trial and Default's walking trial tiled
 * to N frames (written by bench_memory --make, which lives beside this
 * program), for N = 1,000 10,000 50,000 100,000 unless given.
 *
 *   bench_long [N ...]
 * Each size is run R times (7 up to 10,000 frames, 3 above) with
 * posix_spawn + wait4; prints the median wall time and the median CPU time
 * (user + system of that child) per frame in microseconds, and the median
 * peak RSS. Target: <= 5 us per frame at every size, memory no higher than
 * 86 MB at 100,000 frames. Needs ../shared (or $OFM_SHARED). POSIX only.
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

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec / 1e9;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Run argv to completion: wall s, cpu s, peak KB; 0 when it exited 0. */
static int run(char *const *argv, double *wall, double *cpu, double *kb)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", 1 /* O_WRONLY */, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", 1 /* O_WRONLY */, 0);
    pid_t pid;
    double t0 = now_s();
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int st;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) != pid)
        return -1;
    *wall = now_s() - t0;
    *cpu = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec / 1e6 + ru.ru_stime.tv_sec +
           ru.ru_stime.tv_usec / 1e6;
    *kb = (double)ru.ru_maxrss;
    return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

int main(int argc, char **argv)
{
    const char *root = getenv("OFM_SHARED") ? getenv("OFM_SHARED") : "../shared";
    char dir[4096], ofm[4200], maker[4200], sp[4200];
    snprintf(dir, sizeof dir, "%s", argv[0]);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    snprintf(ofm, sizeof ofm, "%s/../ofm", dir);
    snprintf(maker, sizeof maker, "%s/bench_memory", dir);
    snprintf(sp, sizeof sp, "%s/data/openofm/Default/static.c3d", root);
    if (access(sp, R_OK) != 0) {
        printf("bench_long: skipped, no %s (set OFM_SHARED or put the shared "
               "folder beside the checkout)\n", sp);
        return 0;
    }
    if (access(ofm, X_OK) != 0 || access(maker, X_OK) != 0) {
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
    char tmpl[] = "/tmp/ofm-bench-long-XXXXXX";
    if (!mkdtemp(tmpl)) {
        perror("mkdtemp");
        return 1;
    }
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
        for (int r = 0; r < reps && rc == 0; r++)
            if (run(pr, &wall[r], &cpu[r], &kb[r]) != 0) {
                fprintf(stderr, "bench_long: ofm process failed on %zu frames\n",
                        sizes[i]);
                rc = 1;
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
        unlink(in);
        unlink(out);
    }
    rmdir(tmpl);
    printf("target: <= 5 us/frame at every size; <= 86 MB at 100,000 frames\n");
    return rc;
}
