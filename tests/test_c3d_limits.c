/*
 * test_c3d_limits.c — C3D files made as an attacker, a careless tool or a
 * bad capture would make them, one class each, built here byte by byte by
 * an independent little builder (not the library's writer):
 *
 *  - NaN / infinite coordinates with a valid residual word: invalid samples;
 *  - frame counts bounded by the data (ACTUAL_END_FIELD = 2^32-1 with 0
 *    points and 0 analog: 0 frames; a header claiming more frames than the
 *    data section holds: the frames present, with a warning);
 *  - 65,535 labels (all equal, all empty, clashing with a suffixed name):
 *    unique CSV column names, checked by sorting, not by the code's method;
 *  - pipes, devices and directories refused by every input reader;
 *  - a parameter section of very many tiny records: at most
 *    OFM_C3D_MAX_PARAMS kept, with a warning;
 *  - the header's analog count against ANALOG:USED/RATE (a MotionMonitor
 *    file with 1 sample per frame in the header, 7 in the data): the one
 *    the data size fits, with a warning;
 *  - the file's own ANALOG:RATE kept through a copy (EVaRT: 1000 Hz at
 *    60 Hz, 17 per frame), an impossible one replaced with a warning;
 *  - labels with ESC/OSC/C1 bytes: escaped in info text and CSV headers;
 *  - frame arithmetic that used to overflow (compare, plot events).
 *
 * `test_c3d_limits --write DIR` also writes the files (large ones too) for
 * measuring time and memory with /usr/bin/time -v (docs/robustness.md)
 * and for fuzz seeds.
 */
#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "ofm/model.h"
#include "report/figure.h"
#include "util/text.h"
#include "platform/platform.h"
#include "testutil.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- independent byte builder -------------------------------------------- */

typedef struct bb {
    uint8_t *b;
    size_t n, cap;
} bb;

static void bb_need(bb *x, size_t more)
{
    if (x->n + more <= x->cap)
        return;
    size_t cap = x->cap ? x->cap : 4096;
    while (cap < x->n + more)
        cap *= 2;
    x->b = realloc(x->b, cap);
    if (!x->b) {
        fprintf(stderr, "out of memory\n");
        exit(1);
    }
    x->cap = cap;
}

static void bb_put(bb *x, const void *p, size_t n)
{
    if (n == 0)
        return;
    bb_need(x, n);
    memcpy(x->b + x->n, p, n);
    x->n += n;
}

static void bb_u8(bb *x, int v)
{
    uint8_t c = (uint8_t)v;
    bb_put(x, &c, 1);
}

static void bb_i16(bb *x, int v)
{
    uint8_t c[2] = {(uint8_t)(v & 0xff), (uint8_t)((v >> 8) & 0xff)};
    bb_put(x, c, 2);
}

static void bb_f32(bb *x, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    uint8_t c[4] = {(uint8_t)u, (uint8_t)(u >> 8), (uint8_t)(u >> 16), (uint8_t)(u >> 24)};
    bb_put(x, c, 4);
}

static void bb_pad(bb *x, size_t to)
{
    bb_need(x, to > x->n ? to - x->n : 0);
    while (x->n < to)
        x->b[x->n++] = 0;
}

/* One parameter record: name, group, type, dims, data, empty description. */
static void rec(bb *p, int gid, const char *name, int type, int ndim, const int *dims,
                const void *data, size_t bytes)
{
    size_t nl = strlen(name);
    bb_u8(p, (int)nl);
    bb_u8(p, gid);
    bb_put(p, name, nl);
    bb_i16(p, (int)(2 + 2 + ndim + bytes + 1));   /* offset to the next record */
    bb_u8(p, type);
    bb_u8(p, ndim);
    for (int i = 0; i < ndim; i++)
        bb_u8(p, dims[i]);
    bb_put(p, data, bytes);
    bb_u8(p, 0);
}

static void group(bb *p, int id, const char *name)
{
    size_t nl = strlen(name);
    bb_u8(p, (int)nl);
    bb_u8(p, -id);
    bb_put(p, name, nl);
    bb_i16(p, 3);
    bb_u8(p, 0);
}

static void p_int(bb *p, int gid, const char *name, int v)
{
    uint8_t d[2] = {(uint8_t)(v & 0xff), (uint8_t)((v >> 8) & 0xff)};
    rec(p, gid, name, 2, 0, NULL, d, 2);
}

static void p_ints(bb *p, int gid, const char *name, int n, const int *v)
{
    uint8_t d[64];
    for (int i = 0; i < n; i++) {
        d[2 * i] = (uint8_t)(v[i] & 0xff);
        d[2 * i + 1] = (uint8_t)((v[i] >> 8) & 0xff);
    }
    int dims[1] = {n};
    rec(p, gid, name, 2, 1, dims, d, 2 * (size_t)n);
}

static void p_float(bb *p, int gid, const char *name, float v)
{
    bb t = {0};
    bb_f32(&t, v);
    rec(p, gid, name, 4, 0, NULL, t.b, 4);
    free(t.b);
}

static void p_floats(bb *p, int gid, const char *name, int d0, int d1, const float *v)
{
    bb t = {0};
    for (int i = 0; i < d0 * d1; i++)
        bb_f32(&t, v[i]);
    int dims[2] = {d0, d1};
    rec(p, gid, name, 4, 2, dims, t.b, t.n);
    free(t.b);
}

/* n strings of width w (blank padded) as a char parameter [w, n]. */
static void p_strings(bb *p, int gid, const char *name, int w, int n,
                      const char *const *s)
{
    bb t = {0};
    for (int i = 0; i < n; i++) {
        size_t l = strlen(s[i]);
        bb_put(&t, s[i], l < (size_t)w ? l : (size_t)w);
        for (size_t k = l; k < (size_t)w; k++)
            bb_u8(&t, ' ');
    }
    int dims[2] = {w, n};
    rec(p, gid, name, -1, 2, dims, t.b, t.n);
    free(t.b);
}

/* A whole file: header block, parameters from block 2, data after them.
 * hdr_* are the header words as stored (the file may lie in them). */
typedef struct spec {
    int npoints, hanalog, first, last, per;
    float scale, rate;
    const bb *params;   /* records, without the 4-byte section header */
    const bb *data;     /* the data section */
    int data_block;     /* 0: the block after the parameters; -1: none */
} spec;

static uint8_t *build(const spec *s, size_t *len)
{
    bb f = {0};
    size_t pbytes = 4 + s->params->n + 4;   /* + a terminating zero record */
    size_t pblocks = (pbytes + 511) / 512;
    size_t dblock = s->data_block > 0 ? (size_t)s->data_block : 2 + pblocks;
    bb_u8(&f, 2);
    bb_u8(&f, 0x50);
    bb_i16(&f, s->npoints);
    bb_i16(&f, s->hanalog);
    bb_i16(&f, s->first);
    bb_i16(&f, s->last);
    bb_i16(&f, 10);
    bb_f32(&f, s->scale);
    bb_i16(&f, s->data_block < 0 ? 0 : (int)(dblock & 0xffff));
    bb_i16(&f, s->per);
    bb_f32(&f, s->rate);
    bb_pad(&f, 512);
    bb_u8(&f, 1);
    bb_u8(&f, 0x50);
    bb_u8(&f, pblocks > 255 ? 0 : (int)pblocks);
    bb_u8(&f, 84);
    bb_put(&f, s->params->b, s->params->n);
    bb_pad(&f, 512 + pblocks * 512);
    if (s->data_block >= 0) {
        bb_pad(&f, (dblock - 1) * 512);
        if (s->data)
            bb_put(&f, s->data->b, s->data->n);
    }
    *len = f.n;
    return f.b;
}

/* POINT group with USED, SCALE, RATE, LABELS (width 8), FRAMES. */
static void point_group(bb *p, int np, float scale, float rate, int frames,
                        const char *const *labels)
{
    group(p, 1, "POINT");
    p_int(p, 1, "USED", np);
    p_float(p, 1, "SCALE", scale);
    p_float(p, 1, "RATE", rate);
    p_int(p, 1, "FRAMES", frames);
    if (np && labels)
        p_strings(p, 1, "LABELS", 8, np, labels);
}

static ofm_c3d *read_buf(const uint8_t *b, size_t n, const char *what)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    int rc = ofm_c3d_read_mem(b, n, what, &c, &err);
    CHECK_MSG(rc == 0, "%s: %s", what, rc ? err.msg : "");
    return c;
}

/* Text of f after a writer ran into it (caller frees). */
typedef int (*text_fn)(const ofm_c3d *c, FILE *f);
static int csv_fn(const ofm_c3d *c, FILE *f) { return ofm_c3d_write_csv(c, f); }
static int info_fn(const ofm_c3d *c, FILE *f) { return ofm_c3d_describe(c, "t.c3d", 0, f); }
static int json_fn(const ofm_c3d *c, FILE *f) { return ofm_c3d_describe(c, "t.c3d", 1, f); }

static char *text_of(const ofm_c3d *c, text_fn fn, size_t *len)
{
    char path[600];
    snprintf(path, sizeof path, "%s/text_of.txt", test_tmpdir());
    FILE *f = plat_fopen(path, "wb");   /* a file, as ISO C has no memory stream */
    CHECK(f != NULL);
    if (!f)
        return NULL;
    int rc = fn(c, f);
    CHECK(fclose(f) == 0);
    CHECK(rc == 0);
    char *buf = test_read_file(path, len);
    plat_remove(path);
    return buf;
}

/* ---- the crafted files ------------------------------------------------------ */

/* 2 float points x 3 frames; frame 1: point A x = NaN, point B y = +inf,
 * both with residual word 0 (valid); frame 2: A valid, B z = -inf with a
 * residual of 2; frame 0 valid. */
static uint8_t *make_nan(size_t *len, int integer)
{
    const char *labels[2] = {"A", "B"};
    bb p = {0}, d = {0};
    float scale = integer ? 3e37f : -1.0f;
    point_group(&p, 2, scale, 100, 3, labels);
    for (int f = 0; f < 3; f++)
        for (int k = 0; k < 2; k++) {
            float x = (float)(10 * f + k + 1), y = x + 0.5f, z = x + 0.25f;
            if (f == 1 && k == 0)
                x = NAN;
            if (f == 1 && k == 1)
                y = INFINITY;
            if (f == 2 && k == 1)
                z = -INFINITY;
            if (integer) {   /* ints times 3e37: 10 or more overflow to inf */
                bb_i16(&d, f == 1 && k == 0 ? 30 : 0);
                bb_i16(&d, f == 1 && k == 1 ? 40 : 0);
                bb_i16(&d, f == 2 && k == 1 ? -50 : 0);
                bb_i16(&d, 0);
            } else {
                bb_f32(&d, x);
                bb_f32(&d, y);
                bb_f32(&d, z);
                bb_f32(&d, f == 2 && k == 1 ? 2.0f : 0.0f);
            }
        }
    spec s = {2, 0, 1, 3, 0, scale, 100, &p, &d, 0};
    uint8_t *b = build(&s, len);
    free(p.b);
    free(d.b);
    return b;
}

static void test_nan(void)
{
    size_t n;
    uint8_t *b = make_nan(&n, 0);
    ofm_c3d *c = read_buf(b, n, "nan.c3d");
    free(b);
    if (!c)
        return;
    CHECK(c->npoints == 2 && c->nframes == 3);
    CHECK(ofm_c3d_sample(c, 0, 0)[3] >= 0 && ofm_c3d_sample(c, 0, 1)[3] >= 0);
    CHECK(ofm_c3d_sample(c, 1, 0)[3] < 0);   /* NaN x */
    CHECK(ofm_c3d_sample(c, 1, 1)[3] < 0);   /* inf y */
    CHECK(ofm_c3d_sample(c, 2, 0)[3] >= 0);
    CHECK(ofm_c3d_sample(c, 2, 1)[3] < 0);   /* -inf z, residual 2 */
    for (size_t f = 0; f < 3; f++)
        for (size_t p = 0; p < 2; p++)
            for (int k = 0; k < 3; k++)
                CHECK(isfinite(ofm_c3d_sample(c, f, p)[k]));
    /* CSV: empty cells, never "nan" or "inf" */
    char *csv = text_of(c, csv_fn, NULL);
    if (csv) {
        CHECK(strstr(csv, "nan") == NULL && strstr(csv, "inf") == NULL);
        CHECK(strstr(csv, "\n2,,,,,,\n") != NULL);
        CHECK(strstr(csv, "\n1,1,1.5,1.25,2,2.5,2.25\n") != NULL);
        free(csv);
    }
    /* the model's view: the trial marks them missing */
    ofm_trial *t = NULL;
    ofm_error err;
    CHECK(ofm_trial_from_c3d(c, "nan.c3d", &t, &err) == 0);
    if (t) {
        /* marker-major: marker m, frame f at (m * nframes + f) * 3 */
        CHECK(t->nmarkers == 2 && strcmp(t->names[0], "A") == 0);
        if (t->nmarkers == 2) {
            CHECK(isnan(t->xyz[(0 * 3 + 1) * 3]) && isnan(t->xyz[(1 * 3 + 1) * 3 + 1]));
            CHECK(isnan(t->xyz[(1 * 3 + 2) * 3 + 2]) && !isnan(t->xyz[(0 * 3 + 2) * 3]));
        }
        ofm_trial_free(t);
    }
    /* written and read back: still invalid */
    void *out = NULL;
    size_t olen = 0;
    CHECK(ofm_c3d_write_mem(c, &out, &olen, &err) == 0);
    ofm_c3d *d = out ? read_buf(out, olen, "nan-copy.c3d") : NULL;
    if (d) {
        CHECK(ofm_c3d_sample(d, 1, 0)[3] < 0 && ofm_c3d_sample(d, 1, 1)[3] < 0);
        CHECK(ofm_c3d_sample(d, 2, 0)[3] >= 0 && ofm_c3d_sample(d, 2, 1)[3] < 0);
        ofm_c3d_free(d);
    }
    free(out);
    /* a model sample set to NaN through the API is written as invalid */
    ofm_c3d_sample(c, 0, 0)[1] = NAN;
    out = NULL;
    CHECK(ofm_c3d_write_mem(c, &out, &olen, &err) == 0);
    d = out ? read_buf(out, olen, "nan-api.c3d") : NULL;
    if (d) {
        CHECK(ofm_c3d_sample(d, 0, 0)[3] < 0 && ofm_c3d_sample(d, 0, 1)[3] >= 0);
        ofm_c3d_free(d);
    }
    free(out);
    ofm_c3d_free(c);

    /* integer data whose scale overflows a coordinate to infinity */
    b = make_nan(&n, 1);
    c = read_buf(b, n, "nan-int.c3d");
    free(b);
    if (c) {
        CHECK(c->nframes == 3 && !c->is_float);
        CHECK(ofm_c3d_sample(c, 0, 0)[3] >= 0);
        CHECK(ofm_c3d_sample(c, 1, 0)[3] < 0 && ofm_c3d_sample(c, 1, 1)[3] < 0);
        CHECK(ofm_c3d_sample(c, 2, 1)[3] < 0 && ofm_c3d_sample(c, 2, 0)[3] >= 0);
        ofm_c3d_free(c);
    }
}

/* 0 points, 0 analog, TRIAL:ACTUAL_START_FIELD 1, END_FIELD 2^32-1, header
 * frames 1..65535. */
static uint8_t *make_endless(size_t *len)
{
    bb p = {0};
    point_group(&p, 0, -1.0f, 100, 65535, NULL);
    group(&p, 2, "ANALOG");
    p_int(&p, 2, "USED", 0);
    group(&p, 3, "TRIAL");
    int st[2] = {1, 0}, en[2] = {0xffff, 0xffff};
    p_ints(&p, 3, "ACTUAL_START_FIELD", 2, st);
    p_ints(&p, 3, "ACTUAL_END_FIELD", 2, en);
    bb d = {0};
    bb_pad(&d, 512);
    spec s = {0, 0, 1, 65535, 0, -1.0f, 100, &p, &d, 0};
    uint8_t *b = build(&s, len);
    free(p.b);
    free(d.b);
    return b;
}

/* 1 point, header frames 1..65535, ACTUAL_END_FIELD 2^32-1, data for
 * `have` frames. */
static uint8_t *make_short(size_t *len, int have)
{
    const char *labels[1] = {"M"};
    bb p = {0}, d = {0};
    point_group(&p, 1, -1.0f, 100, 65535, labels);
    group(&p, 3, "TRIAL");
    int st[2] = {1, 0}, en[2] = {0xffff, 0xffff};
    p_ints(&p, 3, "ACTUAL_START_FIELD", 2, st);
    p_ints(&p, 3, "ACTUAL_END_FIELD", 2, en);
    for (int f = 0; f < have; f++) {
        bb_f32(&d, (float)f);
        bb_f32(&d, 1);
        bb_f32(&d, 2);
        bb_f32(&d, 0);
    }
    spec s = {1, 0, 1, 65535, 0, -1.0f, 100, &p, &d, 0};
    uint8_t *b = build(&s, len);
    free(p.b);
    free(d.b);
    return b;
}

static void test_frames(void)
{
    size_t n;
    uint8_t *b = make_endless(&n);
    ofm_c3d *c = read_buf(b, n, "endless.c3d");
    free(b);
    if (c) {
        CHECK(c->nframes == 0 && c->npoints == 0 && c->nanalog == 0);
        size_t len = 0;
        char *csv = text_of(c, csv_fn, &len);
        CHECK(csv && strcmp(csv, "frame\n") == 0);
        free(csv);
        void *out = NULL;
        size_t olen = 0;
        ofm_error err;
        CHECK(ofm_c3d_write_mem(c, &out, &olen, &err) == 0);
        CHECK(olen < 64 * 1024);
        free(out);
        ofm_c3d_free(c);
    }
    b = make_short(&n, 10);
    c = read_buf(b, n, "short.c3d");
    free(b);
    if (c) {
        CHECK_MSG(c->nframes == 10, "frames %zu", c->nframes);
        CHECK(strstr(ofm_c3d_warning(c), "10 of 65535 frames") != NULL);
        CHECK(ofm_c3d_sample(c, 9, 0)[0] == 9.0f);
        ofm_c3d_free(c);
    }
}

/* n points (no data, no frames) labelled by label_of(i). */
static uint8_t *make_labels(size_t *len, int n, const char *(*label_of)(int i, char *tmp))
{
    bb p = {0};
    group(&p, 1, "POINT");
    p_int(&p, 1, "USED", n);
    p_float(&p, 1, "SCALE", -1.0f);
    p_float(&p, 1, "RATE", 100);
    const char **s = malloc(255 * sizeof *s);
    char (*tmp)[32] = malloc(255 * sizeof *tmp);
    for (int part = 0; part * 255 < n; part++) {
        int m = n - part * 255 < 255 ? n - part * 255 : 255;
        for (int i = 0; i < m; i++)
            s[i] = label_of(part * 255 + i, tmp[i]);
        char name[32];
        if (part == 0)
            snprintf(name, sizeof name, "LABELS");
        else
            snprintf(name, sizeof name, "LABELS%d", part + 1);
        p_strings(&p, 1, name, 8, m, s);
    }
    free(s);
    free(tmp);
    spec sp = {n, 0, 1, 0, 0, -1.0f, 100, &p, NULL, 0};
    uint8_t *b = build(&sp, len);
    free(p.b);
    return b;
}

static const char *same_label(int i, char *tmp)
{
    (void)i;
    (void)tmp;
    return "A";
}

static const char *no_label(int i, char *tmp)
{
    (void)i;
    (void)tmp;
    return "";
}

/* A, A_2 (a real label), A, A, B, ... : A, A_2, A_3, A_4 */
static const char *clash_label(int i, char *tmp)
{
    static const char *const l[] = {"A", "A_2", "A", "A", "B", "B_3", "B", "B"};
    if (i < 8)
        return l[i];
    snprintf(tmp, 32, "L%d", i % 1000);   /* many repeats of 1000 names */
    return tmp;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Column base names of the CSV header (the _X columns), in order. */
static char **csv_columns(char *csv, size_t *n)
{
    char *nl = strchr(csv, '\n');
    if (!nl)
        return NULL;
    *nl = '\0';
    size_t cap = 1024, k = 0;
    char **v = malloc(cap * sizeof *v);
    char *save = NULL;
    int col = 0;
    for (char *tok = strtok_r(csv, ",", &save); tok; tok = strtok_r(NULL, ",", &save), col++) {
        if (col == 0 || (col - 1) % 3 != 0)
            continue;
        size_t l = strlen(tok);
        if (l >= 2 && strcmp(tok + l - 2, "_X") == 0)
            tok[l - 2] = '\0';
        if (k == cap)
            v = realloc(v, (cap *= 2) * sizeof *v);
        v[k++] = tok;
    }
    *n = k;
    return v;
}

static void check_unique(const ofm_c3d *c, const char *what, const char *first,
                         const char *last, const char *pos7)
{
    char *csv = text_of(c, csv_fn, NULL);
    if (!csv)
        return;
    size_t n = 0;
    char **cols = csv_columns(csv, &n);
    CHECK_MSG(cols && n == c->npoints, "%s: %zu columns for %zu points", what, n, c->npoints);
    if (cols && n == c->npoints && n > 7) {
        CHECK_MSG(strcmp(cols[0], first) == 0, "%s: first column %s", what, cols[0]);
        CHECK_MSG(strcmp(cols[n - 1], last) == 0, "%s: last column %s", what, cols[n - 1]);
        CHECK_MSG(strcmp(cols[7], pos7) == 0, "%s: column 8 is %s", what, cols[7]);
        char **sorted = malloc(n * sizeof *sorted);
        memcpy(sorted, cols, n * sizeof *sorted);
        qsort(sorted, n, sizeof *sorted, cmp_str);
        size_t dup = 0;
        for (size_t i = 1; i < n; i++)
            dup += strcmp(sorted[i - 1], sorted[i]) == 0;
        CHECK_MSG(dup == 0, "%s: %zu repeated column names", what, dup);
        free(sorted);
    }
    free(cols);
    free(csv);
}

static void test_many_labels(void)
{
    size_t n;
    uint8_t *b = make_labels(&n, 65535, same_label);
    ofm_c3d *c = read_buf(b, n, "same65535.c3d");
    free(b);
    if (c) {
        CHECK(c->npoints == 65535);
        check_unique(c, "65535 x A", "A", "A_65535", "A_8");
        ofm_c3d_free(c);
    }
    b = make_labels(&n, 65535, no_label);
    c = read_buf(b, n, "empty65535.c3d");
    free(b);
    if (c) {
        check_unique(c, "65535 x \"\"", "POINT1", "POINT65535", "POINT8");
        ofm_c3d_free(c);
    }
    b = make_labels(&n, 65535, clash_label);
    c = read_buf(b, n, "clash65535.c3d");
    free(b);
    if (c) {
        /* A A_2 A_3 A_4 B B_3 B_2 B_4; L(i % 1000) repeats 65 times each */
        check_unique(c, "clashes", "A", "L534_66", "B_4");
        char *csv = text_of(c, csv_fn, NULL);
        if (csv) {
            const char *want = "frame,A_X,A_Y,A_Z,A_2_X,A_2_Y,A_2_Z,A_3_X,A_3_Y,A_3_Z,A_4_X,"
                               "A_4_Y,A_4_Z,B_X,B_Y,B_Z,B_3_X,B_3_Y,B_3_Z,B_2_X,";
            CHECK(strncmp(csv, want, strlen(want)) == 0);
            free(csv);
        }
        ofm_c3d_free(c);
    }
    /* a header alone (about 1.3 KB) claiming 65535 points */
    bb p = {0};
    point_group(&p, 0, -1.0f, 100, 0, NULL);
    spec s = {65535, 0, 1, 0, 0, -1.0f, 100, &p, NULL, 0};
    b = build(&s, &n);
    free(p.b);
    c = read_buf(b, n, "claim65535.c3d");
    free(b);
    if (c) {
        CHECK(c->npoints == 65535 && c->nframes == 0);
        check_unique(c, "header only", "POINT1", "POINT65535", "POINT8");
        ofm_c3d_free(c);
    }
}

/* ---- non-regular inputs -------------------------------------------------------- */

static void refused(int rc, const ofm_error *err, const char *what)
{
    CHECK_MSG(rc == OFM_EIO, "%s: code %d", what, rc);
    CHECK_MSG(strstr(err->msg, "not a regular file") != NULL ||
                  strstr(err->msg, "is a folder") != NULL, "%s: '%s'", what, err->msg);
}

/* A folder on every system, and a device where there is one (/dev/zero:
 * endless bytes, so a reader that does not refuse it never ends). A FIFO
 * needs mkfifo, which only POSIX has: tests/cli_c3d_limits.sh gives one to
 * each reader (c3d info, static, dynamic --calib, --settings). */
static void test_non_regular(void)
{
    const char *paths[2] = {test_tmpdir(), "/dev/zero"};
    plat_stat st;
    int n = plat_stat_path(paths[1], &st) == 0 && st.kind == PLAT_OTHER ? 2 : 1;
    if (n == 1)
        printf("non-regular inputs: /dev/zero skipped (not a device here; the folder "
               "is checked)\n");
    for (int i = 0; i < n; i++) {
        ofm_error err;
        ofm_c3d *c = (ofm_c3d *)1;
        refused(ofm_c3d_read(paths[i], &c, &err), &err, paths[i]);
        CHECK(c == NULL);
        ofm_calib *cal = (ofm_calib *)1;
        refused(ofm_calib_read(paths[i], &cal, &err), &err, paths[i]);
        CHECK(cal == NULL);
        ofm_settings s;
        ofm_settings_init(&s);
        refused(ofm_settings_load(paths[i], &s, &err), &err, paths[i]);
    }
}

/* ---- many tiny parameters ---------------------------------------------------------- */

/* POINT with 0 points, then n one-byte char parameters (9 bytes each) in
 * group 2: a file that is all parameter section. Header word 9 is 0 (so
 * the section runs to the end of the file) and POINT:DATA_START, a float
 * (past 65535 blocks), names the last block. */
static uint8_t *make_tiny_params(size_t *len, size_t n)
{
    bb p = {0};
    point_group(&p, 0, -1.0f, 100, 0, NULL);
    size_t pbytes = 4 + p.n + 21 + 6 + 9 * n + 4;
    p_float(&p, 1, "DATA_START", (float)(1 + (pbytes + 511) / 512));
    group(&p, 2, "X");
    for (size_t i = 0; i < n; i++) {
        char v = 'a';
        rec(&p, 2, "P", -1, 0, NULL, &v, 1);
    }
    spec s = {0, 0, 1, 0, 0, -1.0f, 100, &p, NULL, -1};
    uint8_t *b = build(&s, len);
    free(p.b);
    return b;
}

static void test_tiny_params(void)
{
    size_t n;
    uint8_t *b = make_tiny_params(&n, 100000);
    ofm_c3d *c = read_buf(b, n, "tiny.c3d");
    free(b);
    if (!c)
        return;
    size_t total = 0;
    for (size_t g = 0; g < c->ngroups; g++)
        total += c->groups[g].nparams;
    CHECK_MSG(total == OFM_C3D_MAX_PARAMS, "%zu parameters kept", total);
    CHECK(strstr(ofm_c3d_warning(c), "more than 65535 parameters") != NULL);
    ofm_c3d_free(c);
}

/* ---- analog shape and rate --------------------------------------------------------- */

/* 1 point, na channels, `per` analog samples per frame in the data, rates
 * prate/arate, header word 3 = hanalog and word 10 = hper; analog sample
 * j of channel i in frame f is 1000 f + 10 j + i (int16). */
static uint8_t *make_analog(size_t *len, int nf, int na, int per, float prate, float arate,
                            int hanalog, int hper)
{
    const char *labels[1] = {"M"};
    const char *alabels[4] = {"F1", "F2", "F3", "F4"};
    bb p = {0}, d = {0};
    point_group(&p, 1, 0.1f, prate, nf, labels);
    group(&p, 2, "ANALOG");
    p_int(&p, 2, "USED", na);
    p_float(&p, 2, "RATE", arate);
    p_strings(&p, 2, "LABELS", 4, na, alabels);
    p_float(&p, 2, "GEN_SCALE", 1.0f);
    float sc[4] = {1, 1, 1, 1};
    p_floats(&p, 2, "SCALE", na, 1, sc);
    for (int f = 0; f < nf; f++) {
        bb_i16(&d, f);
        bb_i16(&d, 2);
        bb_i16(&d, 3);
        bb_i16(&d, 0);
        for (int j = 0; j < per; j++)
            for (int i = 0; i < na; i++)
                bb_i16(&d, 1000 * f + 10 * j + i);
    }
    spec s = {1, hanalog, 1, nf, hper, 0.1f, prate, &p, &d, 0};
    uint8_t *b = build(&s, len);
    free(p.b);
    free(d.b);
    return b;
}

static void check_analog(const ofm_c3d *c, int nf, int na, int per, const char *what)
{
    CHECK_MSG(c->nframes == (size_t)nf && c->nanalog == (size_t)na &&
              c->analog_per_frame == (size_t)per,
              "%s: %zu frames, %zu channels x %zu", what, c->nframes, c->nanalog,
              c->analog_per_frame);
    if (c->nframes != (size_t)nf || c->nanalog != (size_t)na ||
        c->analog_per_frame != (size_t)per)
        return;
    size_t bad = 0;
    for (int f = 0; f < nf; f++)
        for (int j = 0; j < per; j++)
            for (int i = 0; i < na; i++)
                bad += c->analog[((size_t)f * per + j) * na + i] != 1000.0 * f + 10 * j + i;
    CHECK_MSG(bad == 0, "%s: %zu analog samples off", what, bad);
    CHECK_MSG(ofm_c3d_sample(c, (size_t)nf - 1, 0)[0] == (float)(nf - 1) * 0.1f,
              "%s: point samples off", what);
}

static double written_rate(const ofm_c3d *c)
{
    void *out = NULL;
    size_t n = 0;
    ofm_error err;
    double v = -1;
    if (ofm_c3d_write_mem(c, &out, &n, &err) == 0) {
        ofm_c3d *d = read_buf(out, n, "copy.c3d");
        if (d && ofm_c3d_param_number(d, "ANALOG", "RATE", 0, &v) != 0)
            v = -1;
        ofm_c3d_free(d);
    }
    free(out);
    return v;
}

static void test_analog(void)
{
    size_t n;
    /* MotionMonitor-like: the header says 2 samples per frame in all (1 per
     * channel), the data and ANALOG:RATE / POINT:RATE = 980 / 140 say 7 */
    uint8_t *b = make_analog(&n, 20, 2, 7, 140, 980, 2, 1);
    ofm_c3d *c = read_buf(b, n, "mm.c3d");
    free(b);
    if (c) {
        check_analog(c, 20, 2, 7, "header 1 per frame, data 7");
        CHECK(strstr(ofm_c3d_warning(c), "ANALOG:USED 2 x 7") != NULL);
        CHECK(c->analog_rate == 980);
        CHECK(written_rate(c) == 980);
        ofm_c3d_free(c);
    }
    /* the header word 10 right, word 3 wrong (3 instead of 2 x 4) */
    b = make_analog(&n, 20, 2, 4, 100, 400, 3, 4);
    c = read_buf(b, n, "w3.c3d");
    free(b);
    if (c) {
        check_analog(c, 20, 2, 4, "header word 3 wrong");
        CHECK(ofm_c3d_warning(c)[0] != '\0');
        ofm_c3d_free(c);
    }
    /* header and data agree, parameters say otherwise: the header wins,
     * no shape warning */
    b = make_analog(&n, 20, 2, 3, 100, 500, 6, 3);
    c = read_buf(b, n, "hdr.c3d");
    free(b);
    if (c) {
        check_analog(c, 20, 2, 3, "header consistent");
        CHECK(strstr(ofm_c3d_warning(c), "ANALOG:USED") == NULL);
        /* ANALOG:RATE 500 cannot be 3 per frame at 100 Hz: 300, warned */
        CHECK(c->analog_rate == 300);
        CHECK(strstr(ofm_c3d_warning(c), "ANALOG:RATE 500 Hz disagrees") != NULL);
        ofm_c3d_free(c);
    }
    /* EVaRT-like: 1000 Hz at 60 Hz, 17 per frame: the file's rate stays */
    b = make_analog(&n, 12, 1, 17, 60, 1000, 17, 17);
    c = read_buf(b, n, "evart.c3d");
    free(b);
    if (c) {
        check_analog(c, 12, 1, 17, "EVaRT");
        CHECK(c->analog_rate == 1000);
        CHECK(ofm_c3d_warning(c)[0] == '\0');
        CHECK(written_rate(c) == 1000);
        ofm_c3d_free(c);
    }
}

/* ---- terminal escapes ---------------------------------------------------------------- */

static void test_escapes(void)
{
    char buf[64];
    CHECK(ofm_text_escape(buf, sizeof buf, "ok é") == 5 && strcmp(buf, "ok é") == 0);
    CHECK(ofm_text_escape(buf, sizeof buf, "a\x1b]0;x\x07") == 13);
    CHECK(strcmp(buf, "a\\x1b]0;x\\x07") == 0);
    ofm_text_escape(buf, sizeof buf, "\xc2\x9b" "2J\x9b\x7f\xff");
    CHECK(strcmp(buf, "\\xc2\\x9b2J\\x9b\\x7f\\xff") == 0);
    CHECK(ofm_text_escape(buf, 4, "ab\x01") == 6 && strcmp(buf, "ab") == 0);
    CHECK(ofm_text_is_plain("Schrödinger") && !ofm_text_is_plain("\x1b[2J"));

    const char *labels[3] = {"\x1b]0;own\x07", "R\x1b[2J", "LT\xc3\xa9"};
    bb p = {0}, d = {0};
    point_group(&p, 3, -1.0f, 100, 1, labels);
    group(&p, 5, "EV\x1b[5m");
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 4; i++)
            bb_f32(&d, 0);
    spec s = {3, 0, 1, 1, 0, -1.0f, 100, &p, &d, 0};
    size_t n;
    uint8_t *b = build(&s, &n);
    free(p.b);
    free(d.b);
    ofm_c3d *c = read_buf(b, n, "esc\x1b.c3d");
    free(b);
    if (!c)
        return;
    text_fn fns[3] = {info_fn, json_fn, csv_fn};
    for (int k = 0; k < 3; k++) {
        size_t len = 0;
        char *t = text_of(c, fns[k], &len);
        if (!t)
            continue;
        size_t ctl = 0;
        for (size_t i = 0; i < len; i++)
            ctl += ((unsigned char)t[i] < 0x20 && t[i] != '\n') || t[i] == 0x7f;
        CHECK_MSG(ctl == 0, "view %d: %zu control bytes", k, ctl);
        CHECK(strstr(t, "LT\xc3\xa9") != NULL || k == 1);   /* UTF-8 kept (JSON: \u) */
        if (k != 1)
            CHECK(strstr(t, "\\x1b]0;own\\x07") != NULL);
        free(t);
    }
    ofm_c3d_free(c);
}

/* ---- frame arithmetic ------------------------------------------------------------------- */

/* Right foot strikes fig_foot_strikes finds in a 4-frame, 100 Hz file
 * with 4 Right Foot Strike events at times (minutes, seconds) t[8]. */
static size_t strikes_at(const float *t)
{
    const char *labels[1] = {"M"};
    bb p = {0}, dd = {0};
    point_group(&p, 1, -1.0f, 100, 4, labels);
    group(&p, 4, "EVENT");
    const char *ctx[4] = {"Right", "Right", "Right", "Right"};
    const char *lab[4] = {"Foot Strike", "Foot Strike", "Foot Strike", "Foot Strike"};
    p_strings(&p, 4, "CONTEXTS", 8, 4, ctx);
    p_strings(&p, 4, "LABELS", 12, 4, lab);
    p_floats(&p, 4, "TIMES", 2, 4, t);
    p_int(&p, 4, "USED", 4);
    for (int f = 0; f < 4; f++)
        for (int i = 0; i < 4; i++)
            bb_f32(&dd, 0);
    spec s = {1, 0, 1, 4, 0, -1.0f, 100, &p, &dd, 0};
    size_t n;
    uint8_t *b = build(&s, &n);
    free(p.b);
    free(dd.b);
    ofm_c3d *c = read_buf(b, n, "events.c3d");
    free(b);
    size_t k = 0;
    if (c) {
        fig_cycles cy;
        memset(&cy, 0, sizeof cy);
        k = fig_foot_strikes(c, OFM_RIGHT, &cy);
        ofm_c3d_free(c);
    }
    return k;
}

static void test_overflow(void)
{
    double a[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9}, bv[9] = {1, 2, 3, 4, 5, 6, 7, 8, 10};
    ofm_diff d;
    ofm_diff_series(a, LONG_MAX, 3, bv, 0, 3, 0, &d);
    CHECK(d.n == 0);
    ofm_diff_series(a, LONG_MAX - 1, 3, bv, LONG_MAX - 1, 3, 0, &d);
    CHECK(d.n == 1);   /* frames LONG_MAX - 1 only: the end is cut at LONG_MAX */
    ofm_diff_series(a, LONG_MIN, 3, bv, LONG_MIN, 3, 2, &d);
    CHECK(d.n == 3 && fabs(d.max_abs - 1) < 1e-12);
    ofm_diff_series(a, -5, (size_t)-1 / 64, bv, -5, 3, 0, &d);
    CHECK(d.n == 3);

    /* foot strikes at absurd times (1e30 s, -1e30 s, 1e30 min) convert
     * without overflow: the event group is refused, no strike is used;
     * the same file with a sane time gives its strike */
    static const float absurd[8] = {0, 1e30f, 0, -1e30f, 1e30f, 0, 0, 0.01f};
    static const float sane[8] = {0, 0.02f, 0, 0.03f, 0, 5.0f, 0, 0.01f};
    size_t k = strikes_at(absurd);
    CHECK_MSG(k == 0, "%zu strikes at absurd times", k);
    k = strikes_at(sane);
    CHECK_MSG(k == 3, "%zu strikes", k);
}

/* ---- --write DIR ------------------------------------------------------------------------- */

static int save(const char *dir, const char *name, uint8_t *b, size_t n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    int ok = f && fwrite(b, 1, n, f) == n;
    if (f && fclose(f) != 0)
        ok = 0;
    free(b);
    printf("%s %zu bytes%s\n", path, n, ok ? "" : " (write failed)");
    return ok ? 0 : 1;
}

/* Int analog making up nearly all of a file of about mb megabytes: 4
 * channels x 160 samples per frame (1280 bytes) and one point (8 bytes). */
static uint8_t *make_big_analog(size_t *len, int mb)
{
    int nf = (int)((size_t)mb * 1000000 / (4 * 160 * 2 + 8));
    return make_analog(len, nf, 4, 160, 100, 16000, 640, 160);
}

/* the file is made before its size is used */
#define SAVE(name, expr)                                                          \
    do {                                                                          \
        uint8_t *b_ = (expr);                                                     \
        bad |= save(dir, name, b_, n);                                            \
    } while (0)

static int write_all(const char *dir)
{
    size_t n;
    int bad = 0;
    SAVE("nan.c3d", make_nan(&n, 0));
    SAVE("nan_int.c3d", make_nan(&n, 1));
    SAVE("endless.c3d", make_endless(&n));
    SAVE("short.c3d", make_short(&n, 10));
    SAVE("same65535.c3d", make_labels(&n, 65535, same_label));
    SAVE("dup4000.c3d", make_labels(&n, 4000, same_label));
    SAVE("clash65535.c3d", make_labels(&n, 65535, clash_label));
    bb p = {0};
    point_group(&p, 0, -1.0f, 100, 0, NULL);
    spec s = {65535, 0, 1, 0, 0, -1.0f, 100, &p, NULL, 0};
    SAVE("claim65535.c3d", build(&s, &n));
    free(p.b);
    SAVE("tiny_params_1k.c3d", make_tiny_params(&n, 1000));
    SAVE("tiny_params_8M.c3d", make_tiny_params(&n, 8000000));
    SAVE("motionmonitor.c3d", make_analog(&n, 20, 2, 7, 140, 980, 2, 1));
    SAVE("evart.c3d", make_analog(&n, 12, 1, 17, 60, 1000, 17, 17));
    SAVE("int_analog_64M.c3d", make_big_analog(&n, 64));
    SAVE("short_60M.c3d", make_short(&n, 60 * 1000000 / 16));
    return bad;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--write") == 0)
        return write_all(argv[2]);
    test_nan();
    test_frames();
    test_many_labels();
    test_non_regular();
    test_tiny_params();
    test_analog();
    test_escapes();
    test_overflow();
    return test_finish();
}
