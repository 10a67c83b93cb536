/*
 * bench_batch.c — throughput of `ofm batch` on Default-sized walking trials.
 *
 * usage: bench_batch [OFM] [TRIALS] [SESSIONS] [JOBS]
 *   OFM       the ofm program (default: ../ofm next to this program, or
 *             $OFM_CLI)
 *   TRIALS    walking trials in total (default 1000)
 *   SESSIONS  sessions they are spread over, one static each (default 10)
 *   JOBS      -j for ofm batch (default: its own, the number of cores)
 *
 * Builds a tree in a fresh temporary folder with copies of the shared
 * Default static.c3d / dynamic.c3d ($OFM_SHARED or ../shared of the source
 * tree), runs `ofm batch ROOT -q` twice, each time after sync(): with no
 * outputs yet, then replacing them; checks that every output exists, and
 * prints trials/s of each (wall clock of the whole command, static
 * calibrations included) and the CPU time a trial. Target (issue 14):
 * >= 1,500 trials/s at -j 2 on 10 sessions x 50 walks.
 */
#define _DEFAULT_SOURCE 1 /* sync */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = n > 0 ? malloc((size_t)n) : NULL;
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return buf;
}

static int spit(const char *path, const char *buf, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    size_t w = fwrite(buf, 1, len, f);
    return (fclose(f) == 0 && w == len) ? 0 : -1;
}

/* User + system seconds of all waited-for children so far. */
static double children_cpu(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_CHILDREN, &ru) != 0)
        return 0.0;
    return (double)ru.ru_utime.tv_sec + (double)ru.ru_utime.tv_usec * 1e-6 +
           (double)ru.ru_stime.tv_sec + (double)ru.ru_stime.tv_usec * 1e-6;
}

/* Runs `ofm batch ROOT -q [-j JOBS]`; *cpu = the child's user+system
 * seconds. */
static int run(const char *ofm, const char *root, const char *jobs,
               double *cpu)
{
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stdout))
            _exit(126);
        if (jobs)
            execl(ofm, "ofm", "batch", root, "-q", "-j", jobs, (char *)NULL);
        else
            execl(ofm, "ofm", "batch", root, "-q", (char *)NULL);
        _exit(127);
    }
    int st = 0;
    double before = children_cpu();
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR)
        ;
    *cpu = children_cpu() - before;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* $OFM_SHARED, else ../shared beside the source tree (found from __FILE__,
 * which CMake passes as an absolute path). */
static const char *shared_dir(void)
{
    static char buf[4096];
    const char *env = getenv("OFM_SHARED");
    if (env)
        return env;
    snprintf(buf, sizeof buf, "%s", __FILE__);
    char *cut = strstr(buf, "/bench/bench_batch.c");
    if (cut)
        snprintf(cut, sizeof buf - (size_t)(cut - buf), "/../shared");
    else
        snprintf(buf, sizeof buf, "../shared");
    return buf;
}

int main(int argc, char **argv)
{
    char ofm[4096];
    if (argc > 1)
        snprintf(ofm, sizeof ofm, "%s", argv[1]);
    else if (getenv("OFM_CLI"))
        snprintf(ofm, sizeof ofm, "%s", getenv("OFM_CLI"));
    else {
        snprintf(ofm, sizeof ofm, "%s", argv[0]);
        char *slash = strrchr(ofm, '/');
        if (slash)
            snprintf(slash + 1, sizeof ofm - (size_t)(slash + 1 - ofm), "../ofm");
        else
            snprintf(ofm, sizeof ofm, "../ofm");
    }
    long trials = argc > 2 ? atol(argv[2]) : 1000;
    long sessions = argc > 3 ? atol(argv[3]) : 10;
    const char *jobs = argc > 4 ? argv[4] : NULL;
    if (trials < 1 || sessions < 1 || sessions > trials) {
        fprintf(stderr, "bench_batch: bad TRIALS/SESSIONS\n");
        return 2;
    }
    if (access(ofm, X_OK) != 0) {
        fprintf(stderr, "bench_batch: %s is not executable (pass the ofm path)\n",
                ofm);
        return 2;
    }
    char path[4096];
    size_t slen, dlen;
    snprintf(path, sizeof path, "%s/data/openofm/Default/static.c3d", shared_dir());
    char *stat_buf = slurp(path, &slen);
    snprintf(path, sizeof path, "%s/data/openofm/Default/dynamic.c3d", shared_dir());
    char *dyn_buf = slurp(path, &dlen);
    if (!stat_buf || !dyn_buf) {
        fprintf(stderr, "bench_batch: shared data not found (set OFM_SHARED)\n");
        return 77;
    }
    char root[] = "/tmp/ofm-bench-batch-XXXXXX";
    if (!mkdtemp(root)) {
        perror("mkdtemp");
        return 1;
    }
    for (long s = 0; s < sessions; s++) {
        snprintf(path, sizeof path, "%s/subject%03ld", root, s);
        mkdir(path, 0777);
        snprintf(path, sizeof path, "%s/subject%03ld/static.c3d", root, s);
        if (spit(path, stat_buf, slen) != 0) {
            perror(path);
            return 1;
        }
    }
    for (long t = 0; t < trials; t++) {
        snprintf(path, sizeof path, "%s/subject%03ld/walk%05ld.c3d", root,
                 t % sessions, t);
        if (spit(path, dyn_buf, dlen) != 0) {
            perror(path);
            return 1;
        }
    }
    /* Two timed runs over the same tree, each after sync() (the files just
     * written are on disk, so no write-back of earlier runs competes with
     * the timed one): first with no outputs yet (a new session tree), then
     * again, every output replacing the one of the first run. Replacing a
     * file costs the file system more than creating one (ext4 writes the
     * new file's data at the rename and frees the old one's blocks, with
     * discard where mounted so), and that cost is the file system's. */
    double cpu[2] = {0.0, 0.0}, el[2] = {0.0, 0.0};
    int rc = 0;
    for (int k = 0; k < 2; k++) {
        sync();
        double t0 = now();
        rc |= run(ofm, root, jobs, &cpu[k]);
        el[k] = now() - t0;
    }
    long missing = 0;
    for (long t = 0; t < trials; t++) {
        struct stat st;
        snprintf(path, sizeof path, "%s/subject%03ld/walk%05ld.ofm.c3d", root,
                 t % sessions, t);
        if (stat(path, &st) != 0 || st.st_size == 0)
            missing++;
    }
    /* the CPU time shows what the run costs when the machine is shared */
    double loadavg[1] = {0};
    FILE *la = fopen("/proc/loadavg", "r");
    if (la) {
        if (fscanf(la, "%lf", &loadavg[0]) != 1)
            loadavg[0] = 0;
        fclose(la);
    }
    static const char *const what[2] = {"new outputs      ", "replacing outputs"};
    for (int k = 0; k < 2; k++)
        printf("bench_batch: %ld trials in %ld sessions, -j %s, %s: %.3f s, %.0f trials/s; "
               "CPU %.3f s = %.2f ms/trial\n",
               trials, sessions, jobs ? jobs : "(cores)", what[k], el[k],
               (double)trials / el[k], cpu[k], 1000.0 * cpu[k] / (double)trials);
    printf("bench_batch: target >= 1,500 trials/s at -j 2 (10 sessions x 50 walks); "
           "load average %.1f%s\n", loadavg[0],
           rc || missing ? "  [ERRORS: outputs missing or batch failed]" : "");
    /* clean up the tree */
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", root);
    if (system(cmd) != 0)
        fprintf(stderr, "bench_batch: could not remove %s\n", root);
    free(stat_buf);
    free(dyn_buf);
    return rc || missing ? 1 : 0;
}
