/*
 * bench_c3d_read.c — time ofm_c3d_read on one file and report memory.
 *
 *   bench_c3d_read [FILE] [N]
 *
 * FILE defaults to $OFM_SHARED (or ../shared) data/openofm/Default/
 * static_processed.c3d. Prints the time of the first read in this fresh
 * process (every page of the model newly faulted in), the median time per
 * read for (a) ofm_c3d_read (file -> model) and (b) ofm_c3d_read_mem on a
 * buffer already in memory, and memory: the ru_maxrss growth over the first
 * read (the read's peak, process baseline subtracted) next to the file
 * size. Targets: <= 10 ms per read, <= 3x the file size.
 */
#include "ofm/c3d.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "platform/platform.h"

static double now_ms(void)
{
    return plat_now() * 1e3;
}

/* CPU time of this process: unaffected by other jobs on a busy machine. */
static double cpu_ms(void)
{
    return plat_cpu_seconds() * 1e3;
}

static long maxrss_kb(void)
{
    return plat_peak_rss_kb();
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Bytes the model holds: its arrays and strings (plus, not counted here,
 * a raw 4th-word array when the file's words carry camera bits). */
static size_t model_bytes(const ofm_c3d *c)
{
    size_t n = sizeof *c;
    n += c->nframes * c->npoints * 4 * sizeof(float);            /* points */
    size_t na = c->nframes * c->analog_per_frame * c->nanalog;
    n += na * (sizeof(double) + (c->is_float ? 4 : 2));          /* analog + raw */
    for (size_t i = 0; i < c->npoints; i++)
        n += strlen(c->point_labels[i]) + strlen(c->point_descs[i]) + 2 + 2 * sizeof(char *);
    for (size_t g = 0; g < c->ngroups; g++)
        for (size_t k = 0; k < c->groups[g].nparams; k++) {
            const ofm_c3d_param *p = &c->groups[g].params[k];
            n += sizeof *p + p->count * (size_t)abs((int)p->type) + strlen(p->name) + strlen(p->desc) + 2;
        }
    return n;
}

int main(int argc, char **argv)
{
    char def[4096];
    const char *path = argc > 1 ? argv[1] : NULL;
    int n = argc > 2 ? atoi(argv[2]) : 50;
    if (n < 1)
        n = 1;
    if (!path) {
        const char *sh = getenv("OFM_SHARED");
        snprintf(def, sizeof def, "%s/data/openofm/Default/static_processed.c3d",
                 sh && *sh ? sh : "../shared");
        path = def;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "bench_c3d_read: cannot open %s\n", path);
        return 3;
    }
    fseek(f, 0, SEEK_END);
    size_t len = (size_t)ftell(f);
    rewind(f);

    /* First read in a fresh process: the ru_maxrss growth is its peak. */
    long rss0 = maxrss_kb();
    ofm_c3d *c;
    ofm_error err;
    double first_wall = now_ms(), first_cpu = cpu_ms();
    int first_rc = ofm_c3d_read(path, &c, &err);
    first_wall = now_ms() - first_wall;
    first_cpu = cpu_ms() - first_cpu;
    if (first_rc) {
        fprintf(stderr, "bench_c3d_read: %s\n", err.msg);
        fclose(f);
        return 4;
    }
    long rss1 = maxrss_kb();
    size_t held = model_bytes(c);
    ofm_c3d_free(c);

    uint8_t *buf = malloc(len);
    if (!buf || fread(buf, 1, len, f) != len) {
        fprintf(stderr, "bench_c3d_read: cannot read %s\n", path);
        return 3;
    }
    fclose(f);

    size_t sz = sizeof(double) * (size_t)n;
    double *t1 = malloc(sz), *t2 = malloc(sz), *c1 = malloc(sz), *c2 = malloc(sz);
    for (int i = 0; i < n; i++) {
        double a = now_ms(), ca = cpu_ms();
        if (ofm_c3d_read(path, &c, &err))
            return 4;
        t1[i] = now_ms() - a;
        c1[i] = cpu_ms() - ca;
        ofm_c3d_free(c);
        a = now_ms();
        ca = cpu_ms();
        if (ofm_c3d_read_mem(buf, len, "bench", &c, &err))
            return 4;
        t2[i] = now_ms() - a;
        c2[i] = cpu_ms() - ca;
        ofm_c3d_free(c);
    }
    qsort(t1, (size_t)n, sizeof *t1, cmp_d);
    qsort(t2, (size_t)n, sizeof *t2, cmp_d);
    qsort(c1, (size_t)n, sizeof *c1, cmp_d);
    qsort(c2, (size_t)n, sizeof *c2, cmp_d);
    double mb = 1024.0 * 1024.0;
    printf("file            %s (%.2f MB)\n", path, len / mb);
    printf("reads           %d\n", n);
    printf("first read      %.2f ms wall, %.2f ms CPU (fresh process: every page new)\n",
           first_wall, first_cpu);
    printf("read+parse      median %.2f ms wall (min %.2f), %.2f ms CPU\n", t1[n / 2], t1[0],
           c1[n / 2]);
    printf("parse only      median %.2f ms wall (min %.2f), %.2f ms CPU\n", t2[n / 2], t2[0],
           c2[n / 2]);
    printf("model holds     %.2f MB (%.2fx file)\n", held / mb, held / (double)len);
    printf("peak during read %.2f MB above baseline (ru_maxrss %ld -> %ld kB): %.2fx file\n",
           (rss1 - rss0) / 1024.0, rss0, rss1, (rss1 - rss0) * 1024.0 / (double)len);
    printf("ru_maxrss       %.2f MB at exit\n", maxrss_kb() / 1024.0);
    free(t1);
    free(t2);
    free(c1);
    free(c2);
    free(buf);
    return 0;
}
