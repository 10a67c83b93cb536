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
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* Runs `ofm batch ROOT -q [-j JOBS]`; *cpu = its user + system seconds.
 * 0 when it exited 0. */
static int run(const char *ofm, const char *root, const char *jobs,
               double *cpu)
{
    char *argv[] = {(char *)ofm, "batch", (char *)root, "-q", "-j", (char *)jobs, NULL};
    if (!jobs)
        argv[4] = NULL;
    plat_usage u = {0, 0, 0};
    int rc = bench_run(argv, &u);
    *cpu = u.cpu_s;
    return rc;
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
    char ofm[4400];
    if (argc > 1)
        snprintf(ofm, sizeof ofm, "%s", argv[1]);
    else if (getenv("OFM_CLI"))
        snprintf(ofm, sizeof ofm, "%s", getenv("OFM_CLI"));
    else {
        char dir[4000], up[4100]; /* ofm: up + "/ofm.exe" */
        bench_self_dir(dir, sizeof dir, argv[0]);
        snprintf(up, sizeof up, "%s/..", dir);
        bench_exe_path(ofm, sizeof ofm, up, "ofm");
    }
    long trials = argc > 2 ? atol(argv[2]) : 1000;
    long sessions = argc > 3 ? atol(argv[3]) : 10;
    const char *jobs = argc > 4 ? argv[4] : NULL;
    if (trials < 1 || sessions < 1 || sessions > trials) {
        fprintf(stderr, "bench_batch: bad TRIALS/SESSIONS\n");
        return 2;
    }
    if (!bench_is_file(ofm)) {
        fprintf(stderr, "bench_batch: %s is not executable (pass the ofm path)\n",
                ofm);
        return 2;
    }
    char path[4400];
    size_t slen, dlen;
    snprintf(path, sizeof path, "%s/data/openofm/Default/static.c3d", shared_dir());
    char *stat_buf = slurp(path, &slen);
    snprintf(path, sizeof path, "%s/data/openofm/Default/dynamic.c3d", shared_dir());
    char *dyn_buf = slurp(path, &dlen);
    if (!stat_buf || !dyn_buf) {
        fprintf(stderr, "bench_batch: shared data not found (set OFM_SHARED)\n");
        return 77;
    }
    char root[4000];
    if (bench_tmpdir(root, sizeof root, "batch") != 0)
        return 1;
    for (long s = 0; s < sessions; s++) {
        snprintf(path, sizeof path, "%s/subject%03ld", root, s);
        plat_mkdir(path);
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
        plat_sync();
        double t0 = plat_now();
        rc |= run(ofm, root, jobs, &cpu[k]);
        el[k] = plat_now() - t0;
    }
    long missing = 0;
    for (long t = 0; t < trials; t++) {
        plat_stat st;
        snprintf(path, sizeof path, "%s/subject%03ld/walk%05ld.ofm.c3d", root,
                 t % sessions, t);
        if (plat_stat_path(path, &st) != 0 || st.kind != PLAT_REGULAR || st.size == 0)
            missing++;
    }
    /* the CPU time shows what the run costs when the machine is shared */
    double loadavg[1] = {bench_loadavg()};
    static const char *const what[2] = {"new outputs      ", "replacing outputs"};
    for (int k = 0; k < 2; k++)
        printf("bench_batch: %ld trials in %ld sessions, -j %s, %s: %.3f s, %.0f trials/s; "
               "CPU %.3f s = %.2f ms/trial\n",
               trials, sessions, jobs ? jobs : "(cores)", what[k], el[k],
               (double)trials / el[k], cpu[k], 1000.0 * cpu[k] / (double)trials);
    printf("bench_batch: target >= 1,500 trials/s at -j 2 (10 sessions x 50 walks); "
           "load average %.1f%s\n", loadavg[0],
           rc || missing ? "  [ERRORS: outputs missing or batch failed]" : "");
    bench_remove_tree(root); /* clean up the tree */
    free(stat_buf);
    free(dyn_buf);
    return rc || missing ? 1 : 0;
}
