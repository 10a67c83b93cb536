/*
 * bench_memory.c — peak memory of read + calibrate + process + write on
 * long walking trials (target: < 200 MB peak at 100,000 frames, linear in
 * frames).
 *
 *   bench_memory [N ...]            sizes to measure (default 10000 50000
 *                                   100000 frames)
 *   bench_memory --make N OUT.c3d [MARKER F0 F1]
 *                                   only write an N-frame trial, optionally
 *                                   with MARKER invalid in frames [F0, F1)
 *                                   (used by tests/cli_hostile.sh)
 *
 * The long trial is Default's walking trial (../shared or $OFM_SHARED)
 * tiled: copy k of the 205 frames is shifted by k times the distance the
 * pelvis travels in one copy, plus 0.1 mm * k sideways, so the subject
 * keeps walking. Each size runs in its own child process (this program
 * again, with --stage, through the platform module) so one
 * peak does not hide another: the child writes the trial; a second child
 * reads it back, calibrates on Default's static trial and processes it in
 * blocks straight into the output file (ofm_process_c3d_files, what
 * `ofm process` runs), reporting its peak RSS with the high-water mark
 * after each stage (plat_peak_rss_kb); a third runs
 * `ofm process` itself (the ofm next to build/bench) and reports that
 * process's peak, a fourth `ofm process --gap-fill` (which holds the whole
 * trial). Exit status 2 when any of them peaks over 200 MB on a trial of
 * up to 100,000 frames (the target; longer sizes are reported only).
 */
#include "ofm/c3d.h"
#include "ofm/model.h"
#include "ofm/process.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char shared[4096];

static const char *default_path(const char *file)
{
    static char buf[4200];
    snprintf(buf, sizeof buf, "%s/data/openofm/Default/%s", shared, file);
    return buf;
}

static int find_shared(void)
{
    const char *env = getenv("OFM_SHARED");
    const char *src = getenv("OFM_SOURCE_DIR");
    if (env && *env)
        snprintf(shared, sizeof shared, "%s", env);
    else
        snprintf(shared, sizeof shared, "%s/../shared", src && *src ? src : ".");
    return bench_is_file(default_path("dynamic.c3d")) ? 0 : -1;
}

/* The high-water mark of this process so far (Linux: VmHWM). */
static long hwm_kb(void)
{
    return plat_peak_rss_kb();
}

static double now(void)
{
    return plat_now();
}

static char *dup_s(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* Gap to cut into the made trial (--make ... MARKER F0 F1). */
static const char *gap_marker;
static size_t gap_f0, gap_f1;

/* Default's walking trial tiled to n frames, written to path. */
static int make_trial(size_t n, const char *path)
{
    ofm_c3d *src = NULL;
    ofm_error err;
    if (ofm_c3d_read(default_path("dynamic.c3d"), &src, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    size_t nf = src->nframes, np = src->npoints;
    /* pelvis travel over one copy: mean of the ASIS from first to last */
    long l = ofm_c3d_point_index(src, "LASI"), r = ofm_c3d_point_index(src, "RASI");
    double step[3] = {0, 0, 0};
    if (l >= 0 && r >= 0 && nf > 1) {
        const float *a0 = ofm_c3d_sample(src, 0, (size_t)l);
        const float *b0 = ofm_c3d_sample(src, 0, (size_t)r);
        const float *a1 = ofm_c3d_sample(src, nf - 1, (size_t)l);
        const float *b1 = ofm_c3d_sample(src, nf - 1, (size_t)r);
        for (int k = 0; k < 3; k++)
            step[k] = ((a1[k] + b1[k]) - (a0[k] + b0[k])) / 2.0 *
                      (double)nf / (double)(nf - 1);
        step[2] = 0.0;
    }
    ofm_c3d *c = ofm_c3d_new(n, src->point_rate, 1);
    c->npoints = np;
    c->point_labels = calloc(np, sizeof(char *));
    c->point_descs = calloc(np, sizeof(char *));
    c->points = malloc(n * np * 4 * sizeof(float));
    if (!c->point_labels || !c->point_descs || !c->points) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    for (size_t p = 0; p < np; p++) {
        c->point_labels[p] = dup_s(src->point_labels[p]);
        c->point_descs[p] = dup_s("");
    }
    for (size_t f = 0; f < n; f++) {
        size_t k = f / nf, g = f % nf;
        for (size_t p = 0; p < np; p++) {
            const float *s = ofm_c3d_sample(src, g, p);
            float *d = ofm_c3d_sample(c, f, p);
            if (s[3] < 0 || (gap_marker && f >= gap_f0 && f < gap_f1 &&
                             strcmp(src->point_labels[p], gap_marker) == 0)) {
                d[0] = d[1] = d[2] = 0;
                d[3] = -1;
                continue;
            }
            d[0] = (float)(s[0] + (double)k * step[0] + 0.1 * (double)k * (step[1] != 0));
            d[1] = (float)(s[1] + (double)k * step[1] + 0.1 * (double)k * (step[0] != 0));
            d[2] = s[2];
            d[3] = s[3];
        }
    }
    const ofm_c3d_group *g = ofm_c3d_find_group(src, "PROCESSING");
    for (size_t i = 0; g && i < g->nparams; i++) {
        const ofm_c3d_param *p = &g->params[i];
        ofm_c3d_set_param(c, "PROCESSING", p->name, p->desc, p->type, p->ndim,
                          p->dims, p->data, &err);
    }
    const char *mm = "mm";
    ofm_c3d_set_strings(c, "POINT", "UNITS", 1, &mm, &err);
    int rc = ofm_c3d_write(c, path, &err);
    if (rc)
        fprintf(stderr, "%s\n", err.msg);
    ofm_c3d_free(c);
    ofm_c3d_free(src);
    return rc ? 1 : 0;
}

/* The measured pipeline, as `ofm process` runs it: calibrate, read the
 * walking trial, process it in blocks straight into the output file
 * (ofm_process_c3d_files). Prints the high-water mark after each stage. */
static int pipeline(const char *in, const char *out)
{
    ofm_error err;
    ofm_c3d *sc = NULL, *dc = NULL;
    ofm_trial *st = NULL;
    ofm_calib *cal = NULL;
    ofm_settings s;
    double t0 = now();
    long base = hwm_kb();
    if (ofm_c3d_read(default_path("static.c3d"), &sc, &err) ||
        ofm_trial_from_c3d(sc, "static.c3d", &st, &err))
        goto fail;
    ofm_settings_init(&s);
    ofm_settings_from_c3d(sc, &s);
    if (ofm_calibrate(st, &s, &cal, &err))
        goto fail;
    ofm_trial_free(st);
    st = NULL;
    ofm_c3d_free(sc);
    sc = NULL;
    long h_static = hwm_kb();
    if (ofm_c3d_read(in, &dc, &err))
        goto fail;
    long h_read = hwm_kb();
    char warning[512];
    if (ofm_process_c3d_files(dc, in, cal, NULL, out, NULL, 0, warning,
                              sizeof warning, &err))
        goto fail;
    long h_write = hwm_kb();
    printf("  library stages (VmHWM MB): start %.1f, static %.1f, read C3D "
           "%.1f, process + write %.1f; %.2f s\n",
           base / 1024.0, h_static / 1024.0, h_read / 1024.0,
           h_write / 1024.0, now() - t0);
    ofm_calib_free(cal);
    ofm_c3d_free(dc);
    return 0;
fail:
    fprintf(stderr, "bench_memory: %s\n", err.msg);
    return 1;
}

/* The command line itself: `ofm process` (plus extra), its own peak. */
static char ofm_cli[4400];
static int cli_run(const char *in, const char *out, const char *extra)
{
    char *argv[] = {ofm_cli, "process", "--static", (char *)default_path("static.c3d"),
                    "--dynamic", (char *)in, "-o", (char *)out, (char *)extra, NULL};
    char st[4200];
    snprintf(st, sizeof st, "%s", argv[3]); /* default_path's buffer is reused */
    argv[3] = st;
    plat_usage u;
    if (bench_run(argv, &u) != 0) {
        fprintf(stderr, "bench_memory: %s process failed\n", ofm_cli);
        return 1;
    }
    if (u.peak_kb > 0)
        printf("  ofm process%s%s: peak RSS %.1f MB, %.2f s\n", extra ? " " : "",
               extra ? extra : "", u.peak_kb / 1024.0, u.wall_s);
    else
        printf("  ofm process%s%s: peak RSS unknown, %.2f s\n", extra ? " " : "",
               extra ? extra : "", u.wall_s);
    return u.peak_kb > 200 * 1024 ? 2 : 0;
}

/* A stage in a child process of its own (this program again, with
 * --stage), so one peak does not hide another; its exit status, and its
 * peak RSS in KB. */
static const char *self;
static int in_child(const char *stage, const char *a, const char *b, long *maxrss_kb)
{
    char *argv[] = {(char *)self, "--stage", (char *)stage, (char *)a, (char *)(b ? b : "-"),
                    NULL};
    plat_usage u = {0, 0, 0};
    int status = -1;
    fflush(stdout);
    if (plat_run_usage(self, (const char *const *)argv, NULL, NULL, &status, &u) != 0)
        return -1;
    *maxrss_kb = u.peak_kb;
    return status;
}

int main(int argc, char **argv)
{
    if (find_shared() != 0) {
        fprintf(stderr, "bench_memory: needs ../shared (or $OFM_SHARED)\n");
        return 77;
    }
    if (argc == 5 && strcmp(argv[1], "--stage") == 0) { /* in_child() */
        const char *stage = argv[2], *a = argv[3], *b = argv[4];
        if (strcmp(stage, "make") == 0)
            return make_trial((size_t)strtoul(b, NULL, 10), a);
        if (strcmp(stage, "pipeline") == 0)
            return pipeline(a, b);
        return 2;
    }
    if ((argc == 4 || argc == 7) && strcmp(argv[1], "--make") == 0) {
        if (argc == 7) {
            gap_marker = argv[4];
            gap_f0 = (size_t)strtoul(argv[5], NULL, 10);
            gap_f1 = (size_t)strtoul(argv[6], NULL, 10);
        }
        return make_trial((size_t)strtoul(argv[2], NULL, 10), argv[3]);
    }
    /* the ofm next to this program's folder (build/bench/.. = build) */
    self = argv[0];
    char dir[4000], up[4100];
    bench_self_dir(dir, sizeof dir, argv[0]);
    snprintf(up, sizeof up, "%s/..", dir);
    bench_exe_path(ofm_cli, sizeof ofm_cli, up, "ofm");
    if (!bench_is_file(ofm_cli))
        ofm_cli[0] = '\0';
    size_t sizes[16] = {10000, 50000, 100000};
    size_t nsizes = 3;
    if (argc > 1) {
        nsizes = 0;
        for (int i = 1; i < argc && nsizes < 16; i++)
            sizes[nsizes++] = (size_t)strtoul(argv[i], NULL, 10);
    }
    char tmp[4000];
    if (bench_tmpdir(tmp, sizeof tmp, "memory") != 0)
        return 1;
    double kb_per_frame[16];
    int rc = 0;
    for (size_t i = 0; i < nsizes && rc != 1; i++) {
        char in[4100], out[4100], nbuf[32];
        snprintf(in, sizeof in, "%s/walk_%zu.c3d", tmp, sizes[i]);
        snprintf(out, sizeof out, "%s/walk_%zu_ofm.c3d", tmp, sizes[i]);
        snprintf(nbuf, sizeof nbuf, "%zu", sizes[i]);
        long rss_make = 0, rss = 0;
        if (in_child("make", in, nbuf, &rss_make) != 0) {
            rc = 1;
            break;
        }
        printf("%zu frames:\n", sizes[i]);
        if (in_child("pipeline", in, out, &rss) != 0) {
            rc = 1;
            break;
        }
        long rss_cli = 0;
        int crc = 0;
        (void)rss_cli;
        if (ofm_cli[0] && ((crc = cli_run(in, out, NULL)) == 1 ||
                           (crc = cli_run(in, out, "--gap-fill")) == 1)) {
            rc = 1;
            break;
        }
        if (crc == 2 && sizes[i] <= 100000)
            rc = 2;
        kb_per_frame[i] = (double)rss / (double)sizes[i];
        int over = sizes[i] <= 100000 && rss > 200 * 1024;
        if (rss > 0)
            printf("  library: peak RSS %.1f MB (%.2f KB/frame)%s\n", rss / 1024.0,
                   kb_per_frame[i], over ? "  OVER 200 MB" : "");
        else /* the system did not say (Wine for an exited process) */
            printf("  library: peak RSS unknown\n");
        if (over)
            rc = 2;
        plat_remove(in);
        plat_remove(out);
    }
    bench_remove_tree(tmp);
    if (nsizes >= 2 && rc == 0) {
        /* linear: the per-frame cost of the largest and smallest agree */
        printf("slope between %zu and %zu frames: %.2f KB/frame\n", sizes[0],
               sizes[nsizes - 1],
               (kb_per_frame[nsizes - 1] * (double)sizes[nsizes - 1] -
                kb_per_frame[0] * (double)sizes[0]) /
                   (double)(sizes[nsizes - 1] - sizes[0]));
    }
    return rc;
}
