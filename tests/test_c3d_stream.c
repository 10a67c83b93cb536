/*
 * test_c3d_stream.c — the streaming C3D writers.
 *
 *  - ofm_c3d_write() (data written to the file in chunks) gives exactly the
 *    bytes of ofm_c3d_write_mem() for synthetic files of several shapes:
 *    analog or not, > 255 points (LABELS2), 70,000 frames (TRIAL:ACTUAL_*),
 *    no frames; the files also read back with the samples put in.
 *  - ofm_c3d_write_with() gives exactly the bytes of an independently built
 *    reference: a copy of the model with the extra channels added by
 *    ofm_c3d_add_points() (or replaced in place) and their samples stored
 *    with ofm_c3d_sample(), serialised by ofm_c3d_write_mem().
 *  - fill is called in order, in blocks of at most `block` frames, covering
 *    every frame once; a failing fill or bad arguments leave no file.
 *  - With ../shared: Default's dynamic.c3d plus 3 extra channels reads back
 *    with its own points bitwise unchanged and the extras as given.
 */
#include "ofm/c3d.h"
#include "platform/platform.h"
#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- helpers -------------------------------------------------------------- */

static char *path_in_tmp(const char *name)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s/%s", test_tmpdir(), name);
    return buf;
}

static unsigned char *slurp(const char *path, size_t *len)
{
    return (unsigned char *)test_read_file(path, len);
}

static int exists(const char *path)
{
    plat_stat st;
    return plat_stat_path(path, &st) == 0 && st.kind != PLAT_MISSING;
}

/* Entries of the temporary folder that look like a writer's temp file. */
static int temp_files_left(void)
{
    plat_dir *d = plat_dir_open(test_tmpdir());
    int n = 0;
    const char *e;
    while (d && (e = plat_dir_next(d)) != NULL)
        if (strstr(e, ".tmp"))
            n++;
    if (d)
        plat_dir_close(d);
    return n;
}

/* Deterministic sample of point p in frame f; about one in 6 invalid. */
static void synth_sample(size_t f, size_t p, float *s)
{
    if ((f * 7 + p * 3) % 6 == 0) {
        s[0] = s[1] = s[2] = 0.0f;
        s[3] = -1.0f;
        return;
    }
    s[0] = (float)f * 0.25f + (float)p;
    s[1] = -(float)p * 1.5f + 0.125f * (float)(f % 13);
    s[2] = 1000.0f + (float)((f + p) % 17);
    s[3] = (float)((f + 2 * p) % 4);   /* whole numbers: scale is -1 */
}

/* A model built with the public API only: npoints channels "P0001".., some
 * samples invalid, nanalog channels with per samples a frame, one event. */
static ofm_c3d *make_model(size_t nframes, size_t npoints, size_t nanalog, size_t per,
                           long first, int with_descs)
{
    ofm_error err;
    ofm_c3d *c = ofm_c3d_new(nframes, 120.0, first);
    if (!c)
        return NULL;
    if (npoints) {
        char (*lb)[32] = malloc(npoints * 32), (*ds)[32] = malloc(npoints * 32);
        const char **l = malloc(npoints * sizeof *l), **d = malloc(npoints * sizeof *d);
        for (size_t p = 0; p < npoints; p++) {
            snprintf(lb[p], 32, "P%04zu", p + 1);
            snprintf(ds[p], 32, "point %zu", p + 1);
            l[p] = lb[p];
            d[p] = ds[p];
        }
        long first_new = ofm_c3d_add_points(c, npoints, l, with_descs ? d : NULL, &err);
        CHECK(first_new == 0);
        free(lb);
        free(ds);
        free(l);
        free(d);
        if (first_new != 0) {
            ofm_c3d_free(c);
            return NULL;
        }
        for (size_t f = 0; f < nframes; f++)
            for (size_t p = 0; p < npoints; p++)
                synth_sample(f, p, ofm_c3d_sample(c, f, p));
    }
    if (nanalog) {
        c->nanalog = nanalog;
        c->analog_per_frame = per;
        c->analog_rate = c->point_rate * (double)per;
        c->analog_labels = calloc(nanalog, sizeof(char *));
        size_t na = nframes * per * nanalog;
        c->analog = malloc((na ? na : 1) * sizeof(double));
        for (size_t i = 0; i < nanalog; i++) {
            c->analog_labels[i] = malloc(32);
            snprintf(c->analog_labels[i], 32, "EMG%zu", i + 1);
        }
        for (size_t k = 0; k < nframes * per * nanalog; k++)
            c->analog[k] = (double)(k % 1000) * 0.001 - 0.3;
    }
    c->events = calloc(1, sizeof *c->events);
    if (c->events) {
        c->nevents = 1;
        memcpy(c->events[0].label, "RIC", 4);
        c->events[0].time = 0.5f;
        c->events[0].display = 1;
    }
    return c;
}

/* A deep copy through the in-memory writer and reader. */
static ofm_c3d *copy_model(const ofm_c3d *c)
{
    ofm_error err;
    void *b = NULL;
    size_t n = 0;
    ofm_c3d *r = NULL;
    if (ofm_c3d_write_mem(c, &b, &n, &err) == 0)
        CHECK_MSG(ofm_c3d_read_mem(b, n, "copy", &r, &err) == 0, "copy: %s", err.msg);
    free(b);
    return r;
}

/* ofm_c3d_write() to a file == ofm_c3d_write_mem(); returns the bytes. */
static unsigned char *check_write_same(const ofm_c3d *c, const char *what, size_t *len)
{
    ofm_error err;
    void *mem = NULL;
    size_t ml = 0, fl = 0;
    *len = 0;
    CHECK_MSG(ofm_c3d_write_mem(c, &mem, &ml, &err) == 0, "%s: write_mem: %s", what, err.msg);
    const char *path = path_in_tmp("same.c3d");
    CHECK_MSG(ofm_c3d_write(c, path, &err) == 0, "%s: write: %s", what, err.msg);
    unsigned char *file = slurp(path, &fl);
    CHECK_MSG(file && mem && fl == ml && memcmp(file, mem, ml) == 0,
              "%s: file (%zu bytes) differs from write_mem (%zu bytes)", what, fl, ml);
    CHECK_MSG(ml % 512 == 0, "%s: %zu bytes, not whole blocks", what, ml);
    CHECK(temp_files_left() == 0);
    plat_remove(path);
    free(file);
    *len = ml;
    return mem;
}

/* The bytes read back hold the model's shape and samples. */
static void check_reads_back(const unsigned char *b, size_t len, const ofm_c3d *c,
                             const char *what)
{
    ofm_error err;
    ofm_c3d *r = NULL;
    CHECK_MSG(ofm_c3d_read_mem(b, len, what, &r, &err) == 0, "%s: %s", what, err.msg);
    if (!r)
        return;
    CHECK_MSG(r->npoints == c->npoints && r->nframes == c->nframes &&
                  r->nanalog == c->nanalog && r->first_frame == c->first_frame,
              "%s: shape %zu x %zu, %zu analog, first %ld", what, r->npoints, r->nframes,
              r->nanalog, r->first_frame);
    if (r->npoints == c->npoints && r->nframes == c->nframes) {
        size_t bad = 0;
        for (size_t k = 0; k < c->nframes * c->npoints * 4; k++)
            bad += memcmp(&r->points[k], &c->points[k], sizeof(float)) != 0;
        CHECK_MSG(bad == 0, "%s: %zu point values differ", what, bad);
        for (size_t p = 0; p < c->npoints; p++)
            CHECK_MSG(strcmp(r->point_labels[p], c->point_labels[p]) == 0,
                      "%s: label %zu '%s'", what, p, r->point_labels[p]);
    }
    if (r->nanalog == c->nanalog && r->nframes == c->nframes && c->nanalog) {
        size_t bad = 0;
        for (size_t k = 0; k < c->nframes * c->analog_per_frame * c->nanalog; k++)
            bad += (float)r->analog[k] != (float)c->analog[k];
        CHECK_MSG(bad == 0, "%s: %zu analog values differ", what, bad);
    }
    /* Header: key 0x50 and word 2 = the number of points. */
    CHECK(len > 20 && b[1] == 0x50 && (size_t)(b[2] | b[3] << 8) == c->npoints);
    ofm_c3d_free(r);
}

/* ---- write() == write_mem() ------------------------------------------------ */

static void test_same_bytes(void)
{
    struct {
        size_t nframes, npoints, nanalog, per;
        long first;
        int descs;
    } shapes[] = {
        {40, 5, 0, 0, 1, 1},       /* points only */
        {33, 7, 3, 4, 10, 0},      /* analog, no descriptions */
        {500, 300, 2, 2, 1, 1},    /* LABELS2; several 1 MB chunks */
        {70000, 4, 1, 1, 1, 1},    /* frame numbers past 65535 */
        {0, 3, 2, 1, 1, 1},        /* no frames */
        {12, 0, 2, 3, 1, 0},       /* analog only */
    };
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
        char what[64];
        snprintf(what, sizeof what, "shape %zu (%zu x %zu)", i, shapes[i].nframes,
                 shapes[i].npoints);
        ofm_c3d *c = make_model(shapes[i].nframes, shapes[i].npoints, shapes[i].nanalog,
                                shapes[i].per, shapes[i].first, shapes[i].descs);
        CHECK(c != NULL);
        if (!c)
            continue;
        size_t len;
        unsigned char *b = check_write_same(c, what, &len);
        if (b)
            check_reads_back(b, len, c, what);
        /* The read-back copy carries raw analog values; same again. */
        ofm_c3d *r = copy_model(c);
        if (r) {
            size_t len2;
            unsigned char *b2 = check_write_same(r, what, &len2);
            CHECK_MSG(b && b2 && len2 == len && memcmp(b, b2, len) == 0,
                      "%s: the copy writes different bytes", what);
            if (shapes[i].npoints > 255) {
                const ofm_c3d_param *l2 = ofm_c3d_find_param(r, "POINT", "LABELS2");
                CHECK_MSG(l2 && l2->ndim == 2 && l2->dims[1] == (int)(shapes[i].npoints - 255),
                          "%s: LABELS2 missing or wrong", what);
            }
            if (shapes[i].nframes > 65535) {
                double lo = 0, hi = 0;
                CHECK(ofm_c3d_param_number(r, "TRIAL", "ACTUAL_END_FIELD", 0, &lo) == 0);
                CHECK(ofm_c3d_param_number(r, "TRIAL", "ACTUAL_END_FIELD", 1, &hi) == 0);
                unsigned long last = (unsigned long)(uint16_t)(int16_t)lo +
                                     65536UL * (unsigned long)(uint16_t)(int16_t)hi;
                CHECK_MSG(last == shapes[i].nframes, "%s: ACTUAL_END_FIELD %lu", what, last);
                /* Header word 5 saturates at 65535. */
                CHECK(b && (b[8] | b[9] << 8) == 65535);
            }
            free(b2);
            ofm_c3d_free(r);
        }
        free(b);
        ofm_c3d_free(c);
    }
}

/* ---- write_with() ------------------------------------------------------------ */

/* The extra sample k of frame f as fill gives it: about one in 5 left
 * invalid. */
static int extra_sample(size_t f, size_t k, float *s)
{
    if ((f + 3 * k) % 5 == 1)
        return 0;
    s[0] = 7.0f * (float)k - (float)f * 0.5f;
    s[1] = (float)(f % 11) + 0.375f;
    s[2] = -250.0f + (float)k;
    s[3] = (float)((f + k) % 3);
    return 1;
}

typedef struct fillctx {
    size_t nextra, block, nframes;
    size_t next;          /* frame0 expected next */
    size_t calls;
    size_t fail_at;       /* 1-based call that fails, 0 = never */
    int set_err;          /* the failing call sets err */
    size_t bad;           /* contract violations seen */
    float as;             /* |POINT:SCALE| for residuals on a grid */
} fillctx;

static int fill_cb(void *vctx, size_t frame0, size_t n, float *samples, ofm_error *err)
{
    fillctx *x = vctx;
    x->calls++;
    if (frame0 != x->next || n == 0 || n > x->block || frame0 + n > x->nframes)
        x->bad++;
    for (size_t i = 0; i < n * x->nextra; i++)
        if (samples[4 * i] != 0 || samples[4 * i + 1] != 0 || samples[4 * i + 2] != 0 ||
            samples[4 * i + 3] != -1.0f)
            x->bad++;   /* not preset to invalid */
    x->next = frame0 + n;
    if (x->fail_at && x->calls == x->fail_at) {
        if (x->set_err)
            ofm_error_set(err, OFM_EMODEL, "synthetic failure at frame %zu", frame0);
        return 1;
    }
    for (size_t j = 0; j < n; j++)
        for (size_t k = 0; k < x->nextra; k++) {
            float *s = samples + (j * x->nextra + k) * 4;
            if (extra_sample(frame0 + j, k, s) && x->as > 0)
                s[3] = (float)s[3] * x->as;   /* a multiple of the scale */
        }
    return 0;
}

/* The reference bytes: r (an independently built twin of c, consumed)
 * + the extra channels by the editing API. */
static unsigned char *reference(const ofm_c3d *c, ofm_c3d *r, size_t nextra,
                                const char *const *labels, const char *const *descs,
                                size_t *len)
{
    ofm_error err;
    *len = 0;
    CHECK(r != NULL);
    if (!r)
        return NULL;
    /* Precondition: the twin serialises exactly like c. */
    void *b0 = NULL, *b1 = NULL;
    size_t l0 = 0, l1 = 0;
    CHECK(ofm_c3d_write_mem(c, &b0, &l0, &err) == 0);
    CHECK(ofm_c3d_write_mem(r, &b1, &l1, &err) == 0);
    CHECK(b0 && b1 && l0 == l1 && memcmp(b0, b1, l0) == 0);
    free(b0);
    free(b1);
    for (size_t k = 0; k < nextra; k++) {
        long at = ofm_c3d_point_index(r, labels[k]);
        if (at < 0) {
            at = ofm_c3d_add_points(r, 1, &labels[k], descs ? &descs[k] : NULL, &err);
            CHECK(at >= 0);
        } else if (descs && descs[k]) {
            free(r->point_descs[at]);
            r->point_descs[at] = malloc(strlen(descs[k]) + 1);
            strcpy(r->point_descs[at], descs[k]);
        }
        if (at < 0)
            continue;
        for (size_t f = 0; f < r->nframes; f++) {
            float *s = ofm_c3d_sample(r, f, (size_t)at);
            s[0] = s[1] = s[2] = 0.0f;
            s[3] = -1.0f;
            extra_sample(f, k, s);
        }
    }
    void *out = NULL;
    CHECK(ofm_c3d_write_mem(r, &out, len, &err) == 0);
    ofm_c3d_free(r);
    return out;
}

/* twin: a model built like c, but separately (same stored parameters),
 * from which the reference is made; consumed. */
static void check_with(const ofm_c3d *c, ofm_c3d *twin, size_t nextra,
                       const char *const *labels, const char *const *descs, const char *what)
{
    size_t rl = 0;
    unsigned char *ref = reference(c, twin, nextra, labels, descs, &rl);
    size_t blocks[] = {1, 7, 1024, c->nframes ? c->nframes : 1, 0};
    for (size_t i = 0; i < sizeof blocks / sizeof blocks[0]; i++) {
        size_t block = blocks[i];
        if (block == 1 && c->nframes > 5000)
            continue;   /* 70,000 calls prove nothing more than 1,000 */
        fillctx x = {nextra, block ? block : 1024, c->nframes, 0, 0, 0, 0, 0, 0};
        ofm_error err;
        ofm_error_clear(&err);
        const char *path = path_in_tmp("with.c3d");
        int rc = ofm_c3d_write_with(c, nextra, labels, descs, block, fill_cb, &x, path, &err);
        CHECK_MSG(rc == 0, "%s block %zu: %s", what, block, err.msg);
        CHECK_MSG(x.bad == 0 && x.next == (nextra ? c->nframes : 0), "%s block %zu: fill "
                  "contract broken "
                  "(%zu bad, ended at %zu)", what, block, x.bad, x.next);
        /* No extra channels: nothing to fill, never called. */
        size_t want_calls = c->nframes && nextra ? (c->nframes + x.block - 1) / x.block : 0;
        CHECK_MSG(x.calls == want_calls, "%s block %zu: %zu calls", what, block, x.calls);
        size_t fl = 0;
        unsigned char *file = slurp(path, &fl);
        CHECK_MSG(file && ref && fl == rl && memcmp(file, ref, rl) == 0,
                  "%s block %zu: %zu bytes differ from the reference's %zu", what, block, fl,
                  rl);
        CHECK(temp_files_left() == 0);
        free(file);
        plat_remove(path);
    }
    free(ref);
}

static void test_write_with(void)
{
    /* Replaced (P0002, P0004) and appended channels, descs or not. The
     * reference of each case is made from a second make_model() twin. */
    const char *labels[] = {"NEW1", "P0002", "NEW2", "P0004", "NEW3"};
    const char *descs[] = {"first new", "replaced two", NULL, "replaced four", "third"};
#define TWIN make_model(61, 5, 2, 3, 4, 1)
    ofm_c3d *c = TWIN;
    CHECK(c != NULL);
    if (c) {
        check_with(c, TWIN, 5, labels, NULL, "mixed, no descs");
        check_with(c, TWIN, 5, labels, descs, "mixed, descs");
        check_with(c, TWIN, 2, labels + 1, descs + 1, "replaced only");
        check_with(c, TWIN, 2, labels + 1, NULL, "replaced only, no descs");
        check_with(c, TWIN, 1, labels, NULL, "appended only");
        check_with(c, TWIN, 0, NULL, NULL, "no extras");
        /* A model as read (stored parameters, raw analog values); its
         * twin is a copy of it. */
        ofm_c3d *r = copy_model(c);
        if (r) {
            check_with(r, copy_model(r), 5, labels, descs, "read back, mixed");
            check_with(r, copy_model(r), 5, labels, NULL, "read back, no descs");
        }
        ofm_c3d_free(r);
    }
    ofm_c3d_free(c);
#undef TWIN

    /* 250 points + 10 extras: LABELS2 appears only in the combined set. */
    c = make_model(30, 250, 0, 0, 1, 0);
    if (c) {
        const char *many[10];
        char buf[10][16];
        for (int k = 0; k < 10; k++) {
            snprintf(buf[k], sizeof buf[k], "X%d", k);
            many[k] = buf[k];
        }
        many[3] = "P0100";   /* one replaced */
        check_with(c, make_model(30, 250, 0, 0, 1, 0), 10, many, NULL, "past 255");
    }
    ofm_c3d_free(c);

    /* Long trial, several data chunks per fill block; no frames; no points
     * of its own. */
    c = make_model(70000, 3, 1, 1, 1, 1);
    if (c)
        check_with(c, make_model(70000, 3, 1, 1, 1, 1), 2, labels + 2, descs + 2,
                   "70000 frames");
    ofm_c3d_free(c);
    c = make_model(0, 3, 1, 1, 1, 1);
    if (c)
        check_with(c, make_model(0, 3, 1, 1, 1, 1), 3, labels, descs, "no frames");
    ofm_c3d_free(c);
    c = make_model(9, 0, 0, 0, 1, 0);
    if (c)
        check_with(c, make_model(9, 0, 0, 0, 1, 0), 2, labels, NULL, "no own points");
    ofm_c3d_free(c);
}

/* ---- failures ----------------------------------------------------------------- */

static void expect_fail(int rc, const ofm_error *err, const char *path, const char *what)
{
    CHECK_MSG(rc != 0, "%s: succeeded", what);
    CHECK_MSG(err->msg[0] != '\0' && strstr(err->msg, path) != NULL,
              "%s: message '%s' does not name the file", what, err->msg);
    CHECK_MSG(!exists(path), "%s: a file was left", what);
    CHECK_MSG(temp_files_left() == 0, "%s: a temporary file was left", what);
}

static void test_bad_writes(void)
{
    ofm_c3d *c = make_model(50, 4, 1, 2, 1, 1);
    CHECK(c != NULL);
    if (!c)
        return;
    const char *path = path_in_tmp("fail.c3d");
    const char *labels[] = {"A", "B", "C"};
    ofm_error err;

    /* The 3rd fill fails: its message, no file. */
    fillctx x = {3, 7, 50, 0, 0, 3, 1, 0, 0};
    ofm_error_clear(&err);
    int rc = ofm_c3d_write_with(c, 3, labels, NULL, 7, fill_cb, &x, path, &err);
    expect_fail(rc, &err, path, "fill fails");
    CHECK(strstr(err.msg, "synthetic failure at frame 14") != NULL);
    CHECK(rc == OFM_EMODEL);
    CHECK(x.calls == 3);

    /* A failing fill that sets no message still gets one. */
    fillctx y = {3, 7, 50, 0, 0, 2, 0, 0, 0};
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 3, labels, NULL, 7, fill_cb, &y, path, &err);
    expect_fail(rc, &err, path, "fill fails silently");

    /* A failed write leaves an existing file as it was. */
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fputs("old contents", f);
        fclose(f);
    }
    fillctx z = {3, 7, 50, 0, 0, 3, 1, 0, 0};
    rc = ofm_c3d_write_with(c, 3, labels, NULL, 7, fill_cb, &z, path, &err);
    size_t ol = 0;
    unsigned char *old = slurp(path, &ol);
    CHECK(rc != 0 && old && ol == 12 && memcmp(old, "old contents", 12) == 0);
    CHECK(temp_files_left() == 0);
    free(old);
    plat_remove(path);

    /* Bad arguments. */
    const char *dup[] = {"A", "B", "A"};
    const char *empty[] = {"A", ""};
    const char *blank[] = {"  "};
    const char *null_label[] = {"A", NULL};
    fillctx ok = {3, 1024, 50, 0, 0, 0, 0, 0, 0};
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 3, dup, NULL, 0, fill_cb, &ok, path, &err);
    expect_fail(rc, &err, path, "duplicate labels");
    CHECK(rc == OFM_EUSAGE && strstr(err.msg, "'A'") != NULL);
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 2, empty, NULL, 0, fill_cb, &ok, path, &err);
    expect_fail(rc, &err, path, "empty label");
    CHECK(rc == OFM_EUSAGE);
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 1, blank, NULL, 0, fill_cb, &ok, path, &err);
    expect_fail(rc, &err, path, "blank label");
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 2, null_label, NULL, 0, fill_cb, &ok, path, &err);
    expect_fail(rc, &err, path, "NULL label");
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 3, labels, NULL, 0, NULL, NULL, path, &err);
    expect_fail(rc, &err, path, "NULL fill");
    CHECK(rc == OFM_EUSAGE);
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 3, NULL, NULL, 0, fill_cb, &ok, path, &err);
    expect_fail(rc, &err, path, "NULL labels");
    CHECK(ok.calls == 0);
    /* Errors are still reported without an error record. */
    CHECK(ofm_c3d_write_with(c, 3, dup, NULL, 0, fill_cb, &ok, path, NULL) != 0);
    CHECK(!exists(path));

    /* A folder that does not exist. */
    char missing[4200];
    snprintf(missing, sizeof missing, "%s/no-such-folder/x.c3d", test_tmpdir());
    fillctx m = {3, 1024, 50, 0, 0, 0, 0, 0, 0};
    ofm_error_clear(&err);
    rc = ofm_c3d_write_with(c, 3, labels, NULL, 0, fill_cb, &m, missing, &err);
    CHECK(rc == OFM_EIO && strstr(err.msg, "no-such-folder") != NULL);
    CHECK(m.calls == 0);
    ofm_error_clear(&err);
    rc = ofm_c3d_write(c, missing, &err);
    CHECK(rc == OFM_EIO && strstr(err.msg, "no-such-folder") != NULL);
    CHECK(ofm_c3d_write(c, missing, NULL) != 0);
    ofm_c3d_free(c);

    /* Combined shape checked: 65535 points + 1 new is too many; replacing
     * one of them is fine. */
    c = make_model(1, 65535, 0, 0, 1, 0);
    if (c) {
        const char *one_new[] = {"NEW"};
        const char *one_old[] = {"P0007"};
        fillctx b = {1, 1024, 1, 0, 0, 0, 0, 0, 0};
        ofm_error_clear(&err);
        rc = ofm_c3d_write_with(c, 1, one_new, NULL, 0, fill_cb, &b, path, &err);
        expect_fail(rc, &err, path, "65536 points");
        CHECK(rc == OFM_EUSAGE && strstr(err.msg, "65536") != NULL);
        fillctx b2 = {1, 1024, 1, 0, 0, 0, 0, 0, 0};
        ofm_error_clear(&err);
        rc = ofm_c3d_write_with(c, 1, one_old, NULL, 0, fill_cb, &b2, path, &err);
        CHECK_MSG(rc == 0 && b2.calls == 1, "65535 points, one replaced: %s", err.msg);
        plat_remove(path);
    }
    ofm_c3d_free(c);
}

/* ---- Default's dynamic.c3d ------------------------------------------------------ */

static void test_shared_dynamic(void)
{
    const char *src = test_shared_path("data/openofm/Default/dynamic.c3d");
    if (!src || !exists(src)) {
        printf("note: ../shared absent, dynamic.c3d round trip not run\n");
        return;
    }
    char in[4096];
    snprintf(in, sizeof in, "%s", src);
    ofm_error err;
    ofm_c3d *c = NULL;
    CHECK_MSG(ofm_c3d_read(in, &c, &err) == 0, "%s", err.msg);
    if (!c)
        return;
    size_t len;
    free(check_write_same(c, "dynamic.c3d", &len));

    const char *labels[] = {"XTRA_A", "XTRA_B", "XTRA_C"};
    const char *descs[] = {"extra a", "extra b", "extra c"};
    float as = c->point_scale == 0.0f ? 1.0f : fabsf(c->point_scale);
    fillctx x = {3, 100, c->nframes, 0, 0, 0, 0, 0, as};
    const char *path = path_in_tmp("dynamic_with.c3d");
    CHECK_MSG(ofm_c3d_write_with(c, 3, labels, descs, 100, fill_cb, &x, path, &err) == 0,
              "%s", err.msg);
    CHECK(x.bad == 0 && x.next == c->nframes);
    ofm_c3d *r = NULL;
    CHECK_MSG(ofm_c3d_read(path, &r, &err) == 0, "%s", err.msg);
    if (r) {
        CHECK(r->npoints == c->npoints + 3 && r->nframes == c->nframes &&
              r->nanalog == c->nanalog);
    }
    if (r && r->npoints == c->npoints + 3 && r->nframes == c->nframes) {
        size_t bad_own = 0, bad_extra = 0;
        for (size_t f = 0; f < c->nframes; f++) {
            for (size_t p = 0; p < c->npoints; p++)
                bad_own += memcmp(ofm_c3d_sample(r, f, p), ofm_c3d_sample(c, f, p),
                                  4 * sizeof(float)) != 0;
            for (size_t k = 0; k < 3; k++) {
                float want[4] = {0, 0, 0, -1};
                if (extra_sample(f, k, want))
                    want[3] *= as;
                bad_extra += memcmp(ofm_c3d_sample(r, f, c->npoints + k), want,
                                    sizeof want) != 0;
            }
        }
        CHECK_MSG(bad_own == 0, "dynamic.c3d: %zu own samples changed", bad_own);
        CHECK_MSG(bad_extra == 0, "dynamic.c3d: %zu extra samples differ", bad_extra);
        for (size_t k = 0; k < 3; k++)
            CHECK(strcmp(r->point_labels[c->npoints + k], labels[k]) == 0 &&
                  strcmp(r->point_descs[c->npoints + k], descs[k]) == 0);
        for (size_t p = 0; p < c->npoints; p++)
            CHECK(strcmp(r->point_labels[p], c->point_labels[p]) == 0);
        if (r->nanalog == c->nanalog && c->nanalog && r->analog_per_frame == c->analog_per_frame)
            CHECK(memcmp(r->analog, c->analog,
                         c->nframes * c->analog_per_frame * c->nanalog * sizeof(double)) == 0);
    }
    ofm_c3d_free(r);
    plat_remove(path);
    ofm_c3d_free(c);
}

int main(void)
{
    test_same_bytes();
    test_write_with();
    test_bad_writes();
    test_shared_dynamic();
    CHECK(temp_files_left() == 0);
    plat_rmdir(test_tmpdir());
    return test_finish();
}
