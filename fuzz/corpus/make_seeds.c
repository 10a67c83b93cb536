/*
 * make_seeds.c — writes the seed inputs of fuzz/fuzz_process.c: short cuts
 * of the Default static and dynamic trials (../shared) in the target's
 * "OFM2" two-file form, each well under 64 KB. Not built by CMake; run:
 *
 *   cc -std=c11 -D_POSIX_C_SOURCE=200809L -Iinclude -Isrc \
 *      fuzz/corpus/make_seeds.c build-robust/libofm.a -lm -o /tmp/make_seeds
 *   /tmp/make_seeds ../shared/data/openofm/Default fuzz/corpus/fuzz_process
 */
#include "ofm/c3d.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *dup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* Frames [f0, f0+nf) of src's points, with its POINT:UNITS, PROCESSING and
 * SUBJECTS groups; labels get `prefix` prepended; points whose label is in
 * `drop` (space separated, without prefix) are left out. */
static ofm_c3d *cut(const ofm_c3d *src, size_t f0, size_t nf,
                    const char *prefix, const char *drop)
{
    ofm_c3d *c = ofm_c3d_new(nf, src->point_rate, src->first_frame + (long)f0);
    ofm_error err;
    size_t keep = 0;
    size_t *idx = malloc(src->npoints * sizeof *idx);
    for (size_t p = 0; p < src->npoints; p++) {
        char pat[64];
        snprintf(pat, sizeof pat, " %s ", src->point_labels[p]);
        char dl[512];
        snprintf(dl, sizeof dl, " %s ", drop ? drop : "");
        if (!strstr(dl, pat))
            idx[keep++] = p;
    }
    c->npoints = keep;
    c->point_labels = calloc(keep ? keep : 1, sizeof(char *));
    c->point_descs = calloc(keep ? keep : 1, sizeof(char *));
    c->points = malloc((nf * keep != 0 ? nf * keep : 1) * 4 * sizeof(float));
    for (size_t k = 0; k < keep; k++) {
        char lab[256];
        snprintf(lab, sizeof lab, "%s%s", prefix ? prefix : "",
                 src->point_labels[idx[k]]);
        c->point_labels[k] = dup(lab);
        c->point_descs[k] = dup("");
        for (size_t f = 0; f < nf; f++)
            memcpy(c->points + (f * keep + k) * 4,
                   ofm_c3d_sample(src, f0 + f, idx[k]), 4 * sizeof(float));
    }
    free(idx);
    static const char *const groups[] = {"PROCESSING", "SUBJECTS"};
    for (size_t g = 0; g < 2; g++) {
        const ofm_c3d_group *gr = ofm_c3d_find_group(src, groups[g]);
        for (size_t i = 0; gr && i < gr->nparams; i++) {
            const ofm_c3d_param *p = &gr->params[i];
            ofm_c3d_set_param(c, groups[g], p->name, p->desc, p->type, p->ndim,
                              p->dims, p->data, &err);
        }
    }
    char units[32];
    if (ofm_c3d_param_string(src, "POINT", "UNITS", 0, units, sizeof units) == 0) {
        const char *u = units;
        ofm_c3d_set_strings(c, "POINT", "UNITS", 1, &u, &err);
    }
    return c;
}

static int put(const char *dir, const char *name, const ofm_c3d *st,
               const ofm_c3d *dy)
{
    void *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;
    ofm_error err;
    if (ofm_c3d_write_mem(st, &a, &na, &err) ||
        (dy && ofm_c3d_write_mem(dy, &b, &nb, &err))) {
        fprintf(stderr, "%s: %s\n", name, err.msg);
        return 1;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f)
        return 1;
    if (dy) {
        unsigned char h[8] = {'O', 'F', 'M', '2', (unsigned char)na,
                              (unsigned char)(na >> 8), (unsigned char)(na >> 16),
                              (unsigned char)(na >> 24)};
        fwrite(h, 1, 8, f);
    }
    fwrite(a, 1, na, f);
    if (dy)
        fwrite(b, 1, nb, f);
    fclose(f);
    printf("%s: %zu bytes\n", path, (dy ? 8 : 0) + na + nb);
    free(a);
    free(b);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: make_seeds DEFAULT_DIR OUT_DIR\n");
        return 2;
    }
    char p[1024];
    ofm_c3d *st = NULL, *dy = NULL;
    ofm_error err;
    snprintf(p, sizeof p, "%s/static.c3d", argv[1]);
    if (ofm_c3d_read(p, &st, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    snprintf(p, sizeof p, "%s/dynamic.c3d", argv[1]);
    if (ofm_c3d_read(p, &dy, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    int rc = 0;
    ofm_c3d *s1 = cut(st, 400, 12, NULL, NULL);
    ofm_c3d *d1 = cut(dy, 60, 20, NULL, NULL);
    rc |= put(argv[2], "pair_12_20", s1, d1);
    /* right side markers missing from the dynamic trial (left only) */
    ofm_c3d *d2 = cut(dy, 80, 16, NULL,
                      "RANK RHFB RTUB RSHN RHEE RLCA RSTL RCPG RP1M RD5M RTOE RP5M RHLX");
    rc |= put(argv[2], "pair_left_only", s1, d2);
    /* prefixed labels in both */
    ofm_c3d *s3 = cut(st, 100, 10, "Subject:", NULL);
    ofm_c3d *d3 = cut(dy, 100, 14, "Subject:", NULL);
    rc |= put(argv[2], "pair_prefixed", s3, d3);
    /* a single dynamic file as both trials (static markers absent) */
    rc |= put(argv[2], "single_dynamic", d1, NULL);
    ofm_c3d_free(s1);
    ofm_c3d_free(d1);
    ofm_c3d_free(d2);
    ofm_c3d_free(s3);
    ofm_c3d_free(d3);
    ofm_c3d_free(st);
    ofm_c3d_free(dy);
    return rc;
}
