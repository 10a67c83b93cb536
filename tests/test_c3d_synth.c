/*
 * test_c3d_synth.c — C3D reading and writing on files built here, byte by
 * byte, in every processor format (always runs; no shared data needed).
 *
 * The builder below is independent of src/c3d: it encodes integers and
 * floats for Intel, DEC (VAX F_floating) and MIPS by hand, so expected
 * values are the ones put in, not our reader's output.
 */
#include "testutil.h"

#include "ofm/c3d.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- independent little file builder ------------------------------------ */

typedef struct fb {
    uint8_t *b;
    size_t len, cap;
    int proc;   /* 84, 85, 86 */
} fb;

static void fb_need(fb *f, size_t n)
{
    if (f->len + n > f->cap) {
        f->cap = (f->len + n) * 2;
        f->b = realloc(f->b, f->cap);
    }
}

static void fb_u8(fb *f, int v)
{
    fb_need(f, 1);
    f->b[f->len++] = (uint8_t)v;
}

static void fb_i16(fb *f, int v)
{
    uint16_t u = (uint16_t)v;
    if (f->proc == 86) {
        fb_u8(f, u >> 8);
        fb_u8(f, u & 0xff);
    } else {
        fb_u8(f, u & 0xff);
        fb_u8(f, u >> 8);
    }
}

static void fb_f32(fb *f, float x)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    if (f->proc == 86) {
        fb_u8(f, u >> 24);
        fb_u8(f, u >> 16 & 0xff);
        fb_u8(f, u >> 8 & 0xff);
        fb_u8(f, u & 0xff);
    } else if (f->proc == 85) {
        /* VAX F: value = IEEE * 4 in the exponent (bias 128, hidden 0.1
         * mantissa), high word first, each word little-endian. */
        if (x != 0.0f)
            u += 2u << 23;
        else
            u = 0;
        fb_u8(f, u >> 16 & 0xff);
        fb_u8(f, u >> 24);
        fb_u8(f, u & 0xff);
        fb_u8(f, u >> 8 & 0xff);
    } else {
        fb_u8(f, u & 0xff);
        fb_u8(f, u >> 8 & 0xff);
        fb_u8(f, u >> 16 & 0xff);
        fb_u8(f, u >> 24);
    }
}

static void fb_pad(fb *f, size_t to)
{
    while (f->len < to)
        fb_u8(f, 0);
}

static void fb_put_i16_at(fb *f, size_t off, int v)
{
    size_t save = f->len;
    f->len = off;
    fb_i16(f, v);
    f->len = save;
}

static void fb_put_f32_at(fb *f, size_t off, float v)
{
    size_t save = f->len;
    f->len = off;
    fb_f32(f, v);
    f->len = save;
}

/* Parameter record; returns the offset of its "next" word for patching. */
static size_t fb_param_head(fb *f, int gid, const char *name)
{
    fb_u8(f, (int)strlen(name));
    fb_u8(f, gid);
    for (const char *p = name; *p; p++)
        fb_u8(f, *p);
    size_t at = f->len;
    fb_i16(f, 0);
    return at;
}

static void fb_next(fb *f, size_t at)
{
    fb_put_i16_at(f, at, (int)(f->len - at));
}

static void fb_group(fb *f, int id, const char *name)
{
    size_t at = fb_param_head(f, -id, name);
    fb_u8(f, 0);
    fb_next(f, at);
}

static void fb_int(fb *f, int gid, const char *name, int v)
{
    size_t at = fb_param_head(f, gid, name);
    fb_u8(f, 2);
    fb_u8(f, 0);
    fb_i16(f, v);
    fb_u8(f, 0);
    fb_next(f, at);
}

static void fb_ints(fb *f, int gid, const char *name, int n, const int *v)
{
    size_t at = fb_param_head(f, gid, name);
    fb_u8(f, 2);
    fb_u8(f, 1);
    fb_u8(f, n);
    for (int i = 0; i < n; i++)
        fb_i16(f, v[i]);
    fb_u8(f, 0);
    fb_next(f, at);
}

static void fb_float(fb *f, int gid, const char *name, int n, const float *v)
{
    size_t at = fb_param_head(f, gid, name);
    fb_u8(f, 4);
    fb_u8(f, n > 1 ? 1 : 0);
    if (n > 1)
        fb_u8(f, n);
    for (int i = 0; i < n; i++)
        fb_f32(f, v[i]);
    fb_u8(f, 3);
    fb_u8(f, 'a');
    fb_u8(f, 'b');
    fb_u8(f, 'c');
    fb_next(f, at);
}

static void fb_strings(fb *f, int gid, const char *name, int w, int n,
                       const char *(*get)(int, void *), void *ctx)
{
    size_t at = fb_param_head(f, gid, name);
    fb_u8(f, -1);
    fb_u8(f, 2);
    fb_u8(f, w);
    fb_u8(f, n);
    for (int i = 0; i < n; i++) {
        const char *s = get(i, ctx);
        int l = (int)strlen(s);
        for (int k = 0; k < w; k++)
            fb_u8(f, k < l ? s[k] : ' ');
    }
    fb_u8(f, 0);
    fb_next(f, at);
}

/* A trial description for the builder. */
typedef struct spec {
    int proc, is_float;
    int npoints, nframes, first;
    int nanalog, per;       /* analog channels, samples per frame */
    float scale;            /* positive; stored negative for float data */
    int unsigned_analog;
    int long_trial;         /* write TRIAL:ACTUAL_*_FIELD, header clamped */
    int label_base;         /* first label number */
} spec;

static const char *label_of(int i, void *ctx)
{
    static char buf[16];
    snprintf(buf, sizeof buf, "M%d", i + *(int *)ctx);
    return buf;
}

static const char *alabel_of(int i, void *ctx)
{
    (void)ctx;
    static char buf[16];
    snprintf(buf, sizeof buf, "CH%d", i + 1);
    return buf;
}

/* Coordinates: exact multiples of the scale so int and float agree. */
static float coord(const spec *s, int f, int p, int k)
{
    int q = ((f * 7 + p * 13 + k * 5) % 2000) - 1000;
    return (float)q * s->scale;
}

static int invalid_at(int f, int p)
{
    return (f + 2 * p) % 5 == 0;
}

static int raw_analog(const spec *s, int f, int j, int i)
{
    int v = ((f * 31 + j * 17 + i * 3) % 4000) - 2000;
    return s->unsigned_analog ? v + 30000 : v;
}

static uint8_t *build(const spec *s, size_t *len)
{
    fb f = {0};
    f.proc = s->proc;
    fb_pad(&f, 512);
    /* parameter section header */
    fb_u8(&f, 1);
    fb_u8(&f, 0x50);
    fb_u8(&f, 0);   /* block count filled later */
    fb_u8(&f, s->proc);
    int base = s->label_base;
    fb_group(&f, 1, "POINT");
    fb_int(&f, 1, "USED", s->npoints);
    float sc = s->is_float ? -s->scale : s->scale;
    fb_float(&f, 1, "SCALE", 1, &sc);
    float rate = 50.0f;
    fb_float(&f, 1, "RATE", 1, &rate);
    size_t ds_at = f.len;
    fb_int(&f, 1, "DATA_START", 0);
    fb_int(&f, 1, "FRAMES", s->nframes > 32767 ? -1 : s->nframes);
    for (int part = 0; part * 255 < s->npoints || part == 0; part++) {
        int n = s->npoints - part * 255;
        if (n > 255)
            n = 255;
        char nm[32];
        if (part == 0)
            snprintf(nm, sizeof nm, "LABELS");
        else
            snprintf(nm, sizeof nm, "LABELS%d", part + 1);
        int b = base + part * 255;
        fb_strings(&f, 1, nm, 8, n, label_of, &b);
        if (n <= 0)
            break;
    }
    fb_group(&f, 2, "ANALOG");
    fb_int(&f, 2, "USED", s->nanalog);
    if (s->nanalog) {
        float gen = 0.5f, sc2[64];
        int off[64];
        for (int i = 0; i < s->nanalog; i++) {
            sc2[i] = 0.25f * (float)(i + 1);
            off[i] = s->unsigned_analog ? 32768 + i : i - 3;
        }
        fb_float(&f, 2, "GEN_SCALE", 1, &gen);
        fb_float(&f, 2, "SCALE", s->nanalog, sc2);
        fb_ints(&f, 2, "OFFSET", s->nanalog, off);
        fb_strings(&f, 2, "LABELS", 6, s->nanalog, alabel_of, NULL);
        if (s->unsigned_analog) {
            size_t at = fb_param_head(&f, 2, "FORMAT");
            fb_u8(&f, -1);
            fb_u8(&f, 1);
            fb_u8(&f, 8);
            for (const char *p = "UNSIGNED"; *p; p++)
                fb_u8(&f, *p);
            fb_u8(&f, 0);
            fb_next(&f, at);
        }
    }
    int last = s->first + s->nframes - 1;
    if (s->long_trial) {
        fb_group(&f, 3, "TRIAL");
        int st[2] = {s->first & 0xffff, s->first >> 16};
        int en[2] = {last & 0xffff, last >> 16};
        fb_ints(&f, 3, "ACTUAL_START_FIELD", 2, st);
        fb_ints(&f, 3, "ACTUAL_END_FIELD", 2, en);
    }
    /* locked parameter with a 3-d byte array in a group of its own */
    fb_group(&f, 4, "EXTRA");
    {
        size_t at = f.len;
        fb_u8(&f, -5);
        fb_u8(&f, 4);
        for (const char *p = "BYTES"; *p; p++)
            fb_u8(&f, *p);
        size_t nx = f.len;
        fb_i16(&f, 0);
        fb_u8(&f, 1);
        fb_u8(&f, 3);
        fb_u8(&f, 2);
        fb_u8(&f, 3);
        fb_u8(&f, 2);
        for (int i = 0; i < 12; i++)
            fb_u8(&f, i * 10);
        fb_u8(&f, 0);
        (void)at;
        fb_put_i16_at(&f, nx, 0);   /* last record: offset 0 */
    }
    size_t pblocks = (f.len - 512 + 511) / 512;
    f.b[514] = (uint8_t)pblocks;
    fb_pad(&f, 512 + pblocks * 512);
    int dstart = (int)(2 + pblocks);
    /* DATA_START value sits 2 + 2 + len("DATA_START") + 2 bytes in */
    fb_put_i16_at(&f, ds_at + 2 + 10 + 2 + 2, dstart);

    /* header */
    f.b[0] = 2;
    f.b[1] = 0x50;
    fb_put_i16_at(&f, 2, s->npoints);
    fb_put_i16_at(&f, 4, s->nanalog * s->per);
    fb_put_i16_at(&f, 6, s->first > 65535 ? 65535 : s->first);
    fb_put_i16_at(&f, 8, last > 65535 ? 65535 : last);
    fb_put_i16_at(&f, 10, 7);
    fb_put_f32_at(&f, 12, sc);
    fb_put_i16_at(&f, 16, dstart);
    fb_put_i16_at(&f, 18, s->per);
    fb_put_f32_at(&f, 20, rate);
    fb_put_i16_at(&f, 298, 12345);
    fb_put_i16_at(&f, 300, 2);
    fb_put_f32_at(&f, 304, 0.5f);
    fb_put_f32_at(&f, 308, 1.25f);
    f.b[376] = 1;
    memcpy(f.b + 396, "RHS LTO ", 8);

    /* data */
    for (int fr = 0; fr < s->nframes; fr++) {
        for (int p = 0; p < s->npoints; p++) {
            int bad = invalid_at(fr, p);
            int cam = (p % 7) + 1, res = (fr + p) % 200;
            int word = bad ? -1 : (cam << 8 | res);
            for (int k = 0; k < 3; k++) {
                float x = bad ? 0.0f : coord(s, fr, p, k);
                if (s->is_float)
                    fb_f32(&f, x);
                else
                    fb_i16(&f, (int)lrintf(x / s->scale));
            }
            if (s->is_float)
                fb_f32(&f, (float)word);
            else
                fb_i16(&f, word);
        }
        for (int j = 0; j < s->per; j++)
            for (int i = 0; i < s->nanalog; i++) {
                int v = raw_analog(s, fr, j, i);
                if (s->is_float)
                    fb_f32(&f, (float)v);
                else
                    fb_i16(&f, v);
            }
    }
    *len = f.len;
    return f.b;
}

/* ---- checks --------------------------------------------------------------- */

static void check_against_spec(const ofm_c3d *c, const spec *s, const char *what)
{
    CHECK_MSG(c->npoints == (size_t)s->npoints, "%s: npoints %zu", what, c->npoints);
    CHECK_MSG(c->nframes == (size_t)s->nframes, "%s: nframes %zu", what, c->nframes);
    CHECK_MSG(c->first_frame == s->first, "%s: first %ld", what, c->first_frame);
    CHECK_MSG(c->nanalog == (size_t)s->nanalog, "%s: nanalog %zu", what, c->nanalog);
    CHECK_NEAR(c->point_rate, 50.0, 0);
    if (c->npoints != (size_t)s->npoints || c->nframes != (size_t)s->nframes)
        return;
    int bad_coord = 0, bad_valid = 0, bad_res = 0, bad_label = 0;
    for (int p = 0; p < s->npoints; p++) {
        char want[16];
        snprintf(want, sizeof want, "M%d", p + s->label_base);
        if (strcmp(c->point_labels[p], want) != 0)
            bad_label++;
    }
    for (int f = 0; f < s->nframes; f++)
        for (int p = 0; p < s->npoints; p++) {
            const float *x = ofm_c3d_sample(c, (size_t)f, (size_t)p);
            if (invalid_at(f, p)) {
                if (!(x[3] < 0) || x[0] != 0 || x[1] != 0 || x[2] != 0)
                    bad_valid++;
                continue;
            }
            if (x[3] < 0) {
                bad_valid++;
                continue;
            }
            for (int k = 0; k < 3; k++) {
                /* int files: raw * scale in float arithmetic; the builder's
                 * value is (q * scale) in float too, so equal bitwise. */
                if (x[k] != coord(s, f, p, k))
                    bad_coord++;
            }
            float res = (float)((f + p) % 200) * s->scale;
            if (fabsf(x[3] - res) > 1e-6f * (1 + res))
                bad_res++;
        }
    CHECK_MSG(bad_label == 0, "%s: %d labels differ", what, bad_label);
    CHECK_MSG(bad_valid == 0, "%s: %d validity mismatches", what, bad_valid);
    CHECK_MSG(bad_coord == 0, "%s: %d coordinates differ", what, bad_coord);
    CHECK_MSG(bad_res == 0, "%s: %d residuals differ", what, bad_res);
    int bad_an = 0;
    for (int f = 0; f < s->nframes && c->nanalog; f++)
        for (int j = 0; j < s->per; j++)
            for (int i = 0; i < s->nanalog; i++) {
                double off = s->unsigned_analog ? 32768 + i : i - 3;
                double want = ((double)raw_analog(s, f, j, i) - off) * (0.25 * (i + 1)) * 0.5;
                double got = c->analog[((size_t)f * (size_t)s->per + (size_t)j) * (size_t)s->nanalog + (size_t)i];
                if (fabs(got - want) > 1e-9 * (1 + fabs(want)))
                    bad_an++;
            }
    CHECK_MSG(bad_an == 0, "%s: %d analog samples differ", what, bad_an);
    if (s->nanalog)
        CHECK_MSG(c->analog_per_frame == (size_t)s->per, "%s: per frame %zu", what,
                  c->analog_per_frame);
    CHECK_MSG(c->nevents == 2, "%s: %zu events", what, c->nevents);
    if (c->nevents == 2) {
        CHECK(strcmp(c->events[0].label, "RHS") == 0);
        CHECK(strcmp(c->events[1].label, "LTO") == 0);
        CHECK(c->events[0].time == 0.5f && c->events[1].time == 1.25f);
        CHECK(c->events[0].display == 1 && c->events[1].display == 0);
    }
    const ofm_c3d_param *pb = ofm_c3d_find_param(c, "extra", "bytes");
    CHECK_MSG(pb && pb->locked && pb->ndim == 3 && pb->count == 12 && pb->type == OFM_C3D_BYTE,
              "%s: EXTRA:BYTES", what);
    if (pb && pb->count == 12)
        CHECK(((const uint8_t *)pb->data)[11] == 110);
    double v;
    CHECK(ofm_c3d_param_number(c, "POINT", "SCALE", 0, &v) == 0);
    const ofm_c3d_param *ps = ofm_c3d_find_param(c, "POINT", "SCALE");
    CHECK(ps && ps->desc && strcmp(ps->desc, "abc") == 0);
}

static void roundtrip(const ofm_c3d *c, const char *what, const spec *sp)
{
    void *buf = NULL;
    size_t len = 0;
    ofm_error err;
    int rc = ofm_c3d_write_mem(c, &buf, &len, &err);
    CHECK_MSG(rc == 0, "%s: write: %s", what, rc ? err.msg : "");
    if (rc)
        return;
    if (sp && sp->npoints > 1 && sp->nframes > 1) {
        /* the written 4th words keep the camera bits: cam << 8 | residual */
        const uint8_t *b = buf;
        size_t dpos = ((size_t)(b[16] | b[17] << 8) - 1) * 512;
        size_t fb = ((size_t)sp->npoints * 4 + (size_t)(sp->nanalog * sp->per)) * 4;
        size_t bad = 0;
        for (int f = 0; f < sp->nframes && f < 20; f++)
            for (int p = 0; p < sp->npoints; p++) {
                size_t at = dpos + (size_t)f * fb + (size_t)p * 16 + 12;
                if (at + 4 > len) {
                    bad++;
                    continue;
                }
                float w;
                uint32_t u = (uint32_t)b[at] | (uint32_t)b[at + 1] << 8 |
                             (uint32_t)b[at + 2] << 16 | (uint32_t)b[at + 3] << 24;
                memcpy(&w, &u, 4);
                float want = invalid_at(f, p) ? -1.0f : (float)(((p % 7) + 1) << 8 | ((f + p) % 200));
                bad += w != want;
            }
        CHECK_MSG(bad == 0, "%s: %zu written residual words lost camera bits", what, bad);
    }
    ofm_c3d *d = NULL;
    rc = ofm_c3d_read_mem(buf, len, "rt", &d, &err);
    CHECK_MSG(rc == 0, "%s: reread: %s", what, rc ? err.msg : "");
    free(buf);
    if (rc)
        return;
    CHECK(d->processor == OFM_C3D_INTEL && d->is_float);
    CHECK(d->npoints == c->npoints && d->nframes == c->nframes && d->nanalog == c->nanalog);
    CHECK(d->first_frame == c->first_frame);
    if (d->npoints == c->npoints && d->nframes == c->nframes)
        CHECK_MSG(memcmp(d->points, c->points, c->npoints * c->nframes * 16) == 0,
                  "%s: points differ after round trip", what);
    if (d->nanalog == c->nanalog && d->nframes == c->nframes && c->nanalog)
        CHECK_MSG(memcmp(d->analog, c->analog,
                         c->nanalog * c->analog_per_frame * c->nframes * sizeof(double)) == 0,
                  "%s: analog differs after round trip", what);
    for (size_t i = 0; i < c->npoints && i < d->npoints; i++)
        CHECK(strcmp(c->point_labels[i], d->point_labels[i]) == 0);
    /* every parameter but the header mirrors comes back unchanged */
    for (size_t g = 0; g < c->ngroups; g++)
        for (size_t k = 0; k < c->groups[g].nparams; k++) {
            const ofm_c3d_param *p = &c->groups[g].params[k];
            const ofm_c3d_param *q = ofm_c3d_find_param(d, c->groups[g].name, p->name);
            if (!strcmp(p->name, "DATA_START") || !strcmp(p->name, "SCALE") ||
                !strcmp(p->name, "FRAMES"))
                continue;
            CHECK_MSG(q && q->type == p->type && q->count == p->count &&
                          q->locked == p->locked &&
                          memcmp(q->data, p->data, p->count * (size_t)abs((int)p->type)) == 0,
                      "%s: parameter %s:%s differs", what, c->groups[g].name, p->name);
        }
    CHECK(d->nevents == c->nevents);
    ofm_c3d_free(d);
}

static void test_formats(void)
{
    const int procs[3] = {84, 85, 86};
    for (int pi = 0; pi < 3; pi++)
        for (int fl = 0; fl < 2; fl++) {
            spec s = {procs[pi], fl, 5, 40, 3, 4, 3, 0.125f, 0, 0, 1};
            size_t len;
            uint8_t *b = build(&s, &len);
            ofm_c3d *c = NULL;
            ofm_error err;
            char what[64];
            snprintf(what, sizeof what, "proc %d %s", procs[pi], fl ? "float" : "int");
            int rc = ofm_c3d_read_mem(b, len, what, &c, &err);
            CHECK_MSG(rc == 0, "%s: %s", what, rc ? err.msg : "");
            if (!rc) {
                CHECK((int)c->processor == procs[pi] && c->is_float == fl);
                check_against_spec(c, &s, what);
                roundtrip(c, what, &s);
                ofm_c3d_free(c);
            }
            free(b);
        }
}

static void test_unsigned_and_labels2(void)
{
    spec s = {84, 0, 300, 6, 1, 2, 2, 0.5f, 1, 0, 10};
    size_t len;
    uint8_t *b = build(&s, &len);
    ofm_c3d *c = NULL;
    ofm_error err;
    int rc = ofm_c3d_read_mem(b, len, "labels2", &c, &err);
    CHECK_MSG(rc == 0, "labels2: %s", rc ? err.msg : "");
    if (!rc) {
        check_against_spec(c, &s, "labels2+unsigned");
        CHECK(ofm_c3d_point_index(c, "M309") == 299);
        CHECK(ofm_c3d_point_index(c, "M264") == 254);
        CHECK(ofm_c3d_point_index(c, "M265") == 255);
        roundtrip(c, "labels2+unsigned", &s);
        ofm_c3d_free(c);
    }
    free(b);
}

static void test_long_trial(void)
{
    spec s = {84, 1, 1, 70000, 5, 0, 0, 1.0f, 0, 1, 1};
    size_t len;
    uint8_t *b = build(&s, &len);
    ofm_c3d *c = NULL;
    ofm_error err;
    int rc = ofm_c3d_read_mem(b, len, "long", &c, &err);
    CHECK_MSG(rc == 0, "long: %s", rc ? err.msg : "");
    if (!rc) {
        check_against_spec(c, &s, "long trial");
        roundtrip(c, "long trial", &s);
        ofm_c3d_free(c);
    }
    free(b);
}

static void test_dec_known_bits(void)
{
    /* VAX F 1.0 is 0x4080 0x0000; -2.5 is 0xC120 0x0000 (word order). */
    spec s = {85, 1, 1, 1, 1, 0, 0, 1.0f, 0, 0, 1};
    size_t len;
    uint8_t *b = build(&s, &len);
    ofm_c3d *c = NULL;
    ofm_error err;
    int rc = ofm_c3d_read_mem(b, len, "dec", &c, &err);
    CHECK(rc == 0);
    if (!rc) {
        const ofm_c3d_param *p = ofm_c3d_find_param(c, "POINT", "RATE");
        CHECK(p && p->type == OFM_C3D_FLOAT && ((float *)p->data)[0] == 50.0f);
        ofm_c3d_free(c);
    }
    /* Patch the first point's x with hand-made VAX words. */
    size_t dpos = 0;
    {
        ofm_c3d *t;
        if (ofm_c3d_read_mem(b, len, "dec", &t, NULL) == 0) {
            double v;
            ofm_c3d_param_number(t, "POINT", "DATA_START", 0, &v);
            dpos = ((size_t)v - 1) * 512;
            ofm_c3d_free(t);
        }
    }
    CHECK(dpos > 0 && dpos + 16 <= len);
    if (dpos > 0 && dpos + 16 <= len) {
        const uint8_t one[4] = {0x80, 0x40, 0x00, 0x00};
        const uint8_t m25[4] = {0x20, 0xC1, 0x00, 0x00};
        const uint8_t zero[4] = {0, 0, 0, 0};
        memcpy(b + dpos, one, 4);
        memcpy(b + dpos + 4, m25, 4);
        memcpy(b + dpos + 8, zero, 4);
        memcpy(b + dpos + 12, zero, 4);
        rc = ofm_c3d_read_mem(b, len, "dec", &c, &err);
        CHECK(rc == 0);
        if (!rc) {
            const float *x = ofm_c3d_sample(c, 0, 0);
            CHECK(x[0] == 1.0f);
            CHECK(x[1] == -2.5f);
            CHECK(x[2] == 0.0f && x[3] == 0.0f);
            ofm_c3d_free(c);
        }
    }
    free(b);
}

static void test_model_api(void)
{
    ofm_error err;
    ofm_c3d *c = ofm_c3d_new(4, 120.0, 10);
    CHECK(c != NULL);
    if (!c)
        return;
    CHECK(ofm_c3d_add_point(c, "LHEE", "left heel", &err) == 0);
    CHECK(ofm_c3d_add_point(c, "RHEE", "", &err) == 1);
    CHECK(ofm_c3d_point_index(c, "RHEE") == 1);
    CHECK(ofm_c3d_point_index(c, "rhee") == -1);   /* labels are case-sensitive */
    CHECK(ofm_c3d_sample(c, 3, 1)[3] < 0);          /* new channels start invalid */
    for (size_t f = 0; f < 4; f++) {
        float *s = ofm_c3d_sample(c, f, 1);
        s[0] = (float)f + 0.1f;
        s[1] = -1e6f;
        s[2] = 3.14159f;
        s[3] = 0.0f;
    }
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "MarkerDiameter", 14, &err) == 0);
    const char *names[2] = {"Jane", "Joe"};
    CHECK(ofm_c3d_set_strings(c, "SUBJECTS", "NAMES", 2, names, &err) == 0);
    char buf[32];
    CHECK(ofm_c3d_param_string(c, "subjects", "names", 1, buf, sizeof buf) == 0 &&
          strcmp(buf, "Joe") == 0);
    CHECK(ofm_c3d_param_string(c, "subjects", "names", 2, buf, sizeof buf) == -1);
    double v;
    CHECK(ofm_c3d_param_number(c, "processing", "markerdiameter", 0, &v) == 0 && v == 14);
    CHECK(ofm_c3d_param_number(c, "processing", "markerdiameter", 1, &v) == -1);
    CHECK(ofm_c3d_param_number(c, "processing", "nothing", 0, &v) == -1);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "MARKERDIAMETER", 8, &err) == 0);  /* replace */
    CHECK(ofm_c3d_find_group(c, "PROCESSING")->nparams == 1);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "MarkerDiameter", 0, &v) == 0 && v == 8);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "Tmp", 1, &err) == 0);
    CHECK(ofm_c3d_remove_param(c, "PROCESSING", "tmp") == 0);
    CHECK(ofm_c3d_find_param(c, "PROCESSING", "Tmp") == NULL);
    CHECK(ofm_c3d_set_param(c, "", "X", NULL, OFM_C3D_FLOAT, 0, NULL, &v, &err) != 0);
    int bigdims[1] = {300};
    float big[300] = {0};
    CHECK(ofm_c3d_set_param(c, "G", "BIG", NULL, OFM_C3D_FLOAT, 1, bigdims, big, &err) == 0);
    void *out;
    size_t len;
    CHECK(ofm_c3d_write_mem(c, &out, &len, &err) != 0);   /* dimension > 255 */
    CHECK(strstr(err.msg, "G:BIG") != NULL);
    ofm_c3d_remove_param(c, "G", "BIG");

    CHECK(ofm_c3d_write_mem(c, &out, &len, &err) == 0);
    ofm_c3d *d = NULL;
    CHECK(ofm_c3d_read_mem(out, len, "new", &d, &err) == 0);
    free(out);
    if (d) {
        CHECK(d->npoints == 2 && d->nframes == 4 && d->first_frame == 10);
        CHECK(d->point_rate == 120.0);
        CHECK(strcmp(d->point_labels[0], "LHEE") == 0 && strcmp(d->point_descs[0], "left heel") == 0);
        CHECK(ofm_c3d_sample(d, 0, 0)[3] < 0);
        CHECK(ofm_c3d_sample(d, 2, 1)[0] == 2.1f && ofm_c3d_sample(d, 2, 1)[1] == -1e6f);
        CHECK(ofm_c3d_param_number(d, "POINT", "USED", 0, &v) == 0 && v == 2);
        CHECK(ofm_c3d_param_number(d, "POINT", "FRAMES", 0, &v) == 0 && v == 4);
        CHECK(ofm_c3d_param_number(d, "POINT", "SCALE", 0, &v) == 0 && v < 0);
        CHECK(ofm_c3d_param_number(d, "PROCESSING", "MarkerDiameter", 0, &v) == 0 && v == 8);
        CHECK(ofm_c3d_param_string(d, "SUBJECTS", "NAMES", 0, buf, sizeof buf) == 0 &&
              strcmp(buf, "Jane") == 0);
        /* remove a point, write again */
        CHECK(ofm_c3d_remove_point(d, 0) == 0);
        CHECK(d->npoints == 1 && strcmp(d->point_labels[0], "RHEE") == 0);
        CHECK(ofm_c3d_sample(d, 3, 0)[0] == 3.1f);
        CHECK(ofm_c3d_write_mem(d, &out, &len, &err) == 0);
        ofm_c3d *e = NULL;
        CHECK(ofm_c3d_read_mem(out, len, "new2", &e, &err) == 0);
        free(out);
        if (e) {
            CHECK(e->npoints == 1 && ofm_c3d_sample(e, 1, 0)[0] == 1.1f);
            CHECK(ofm_c3d_param_number(e, "POINT", "USED", 0, &v) == 0 && v == 1);
            ofm_c3d_free(e);
        }
        ofm_c3d_free(d);
    }

    /* write to a file: temp + rename, result reads back */
    char path[4200];
    snprintf(path, sizeof path, "%s/new.c3d", test_tmpdir());
    CHECK(ofm_c3d_write(c, path, &err) == 0);
    CHECK(ofm_c3d_read(path, &d, &err) == 0);
    if (d) {
        CHECK(d->npoints == 2);
        ofm_c3d_free(d);
    }
    CHECK(ofm_c3d_write(c, "/nonexistent-dir/x.c3d", &err) == OFM_EIO);
    CHECK(ofm_c3d_read("/nonexistent-dir/x.c3d", &d, &err) == OFM_EIO && d == NULL);
    ofm_c3d_free(c);
}

static void test_corrupt(void)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    uint8_t small[100] = {2, 0x50};
    CHECK(ofm_c3d_read_mem(small, sizeof small, "small", &c, &err) == OFM_EFORMAT && !c);
    CHECK(strstr(err.msg, "small") && strstr(err.msg, "byte"));
    CHECK(ofm_c3d_read_mem(NULL, 0, "empty", &c, &err) == OFM_EFORMAT);

    spec s = {84, 1, 3, 10, 1, 2, 2, 1.0f, 0, 0, 1};
    size_t len;
    uint8_t *b = build(&s, &len);
    uint8_t *t = malloc(len);

    memcpy(t, b, len);
    t[1] = 0x51;
    CHECK(ofm_c3d_read_mem(t, len, "key", &c, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "0x50") != NULL);

    memcpy(t, b, len);
    t[0] = 200;  /* parameter block past the end */
    CHECK(ofm_c3d_read_mem(t, len, "pblock", &c, &err) == OFM_EFORMAT);

    memcpy(t, b, len);
    t[515] = 99; /* processor */
    CHECK(ofm_c3d_read_mem(t, len, "proc", &c, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "processor") && strstr(err.msg, "byte 515"));

    /* header data start past the end, and POINT:DATA_START zeroed too */
    memcpy(t, b, len);
    t[16] = 0xff;
    t[17] = 0x7f;
    {
        ofm_c3d *ok = NULL;
        /* POINT:DATA_START still right: the reader uses it */
        CHECK(ofm_c3d_read_mem(t, len, "dstart", &ok, &err) == 0);
        if (ok) {
            CHECK(ok->nframes == 10);
            ofm_c3d_free(ok);
        }
    }

    /* counts stored as float with absurd values (1e30, NaN, -5): ignored
     * safely, the header decides */
    {
        ofm_c3d *m = ofm_c3d_new(3, 60.0, 1);
        CHECK(m && ofm_c3d_add_point(m, "P", "", &err) == 0);
        CHECK(ofm_c3d_set_float(m, "ANALOG", "USED", 0, &err) == 0);
        CHECK(ofm_c3d_set_float(m, "POINT", "DATA_START", 0, &err) == 0);
        CHECK(ofm_c3d_set_float(m, "TRIAL", "ACTUAL_START_FIELD", 0, &err) == 0);
        void *o;
        size_t ol;
        CHECK(m && ofm_c3d_write_mem(m, &o, &ol, &err) == 0);
        const float bad[3] = {1e30f, NAN, -5.0f};
        for (int k = 0; m && k < 3; k++) {
            uint8_t *q = malloc(ol);
            memcpy(q, o, ol);
            /* patch the float data of ANALOG:USED and POINT:DATA_START */
            int patched = 0;
            for (size_t i = 512; i + 12 < ol && i < 2048; i++) {
                int is_used = memcmp(q + i, "USED", 4) == 0 && q[i - 2] == 4;
                int is_ds = memcmp(q + i, "DATA_START", 10) == 0 && q[i - 2] == 10;
                size_t nl = is_used ? 4 : 10;
                if ((is_used || is_ds) && q[i + nl + 2] == 4) {
                    size_t at = i + nl + 2 + 2 + (size_t)q[i + nl + 3];
                    memcpy(q + at, &bad[k], 4);
                    patched++;
                }
            }
            CHECK(patched == 2);
            ofm_c3d *z = NULL;
            CHECK(ofm_c3d_read_mem(q, ol, "badcounts", &z, &err) == 0);
            if (z) {
                CHECK(z->nanalog == 0 && z->nframes == 3 && z->npoints == 1);
                ofm_c3d_free(z);
            }
            free(q);
        }
        if (m)
            free(o);
        ofm_c3d_free(m);
    }

    /* header word 9 pointing into the parameter section (POINT:DATA_START
     * right): the reader notices the records run past it and uses the
     * parameter */
    {
        spec s2 = {84, 1, 300, 4, 1, 0, 0, 1.0f, 0, 0, 1};
        size_t l2;
        uint8_t *b2 = build(&s2, &l2);
        ofm_c3d *good = NULL, *moved = NULL;
        CHECK(ofm_c3d_read_mem(b2, l2, "good", &good, &err) == 0);
        CHECK(b2[514] >= 3);          /* the parameters span several blocks */
        b2[16] = 3;                   /* header: data at block 3 (wrong) */
        b2[17] = 0;
        int rc = ofm_c3d_read_mem(b2, l2, "inside", &moved, &err);
        CHECK_MSG(rc == 0, "inside: %s", rc ? err.msg : "");
        if (good && moved) {
            CHECK(moved->nframes == good->nframes && moved->npoints == good->npoints);
            CHECK(memcmp(moved->points, good->points, good->nframes * good->npoints * 16) == 0);
            CHECK(ofm_c3d_warning(moved)[0] == '\0');
            CHECK(ofm_c3d_point_index(moved, "M300") == 299);
        }
        ofm_c3d_free(good);
        ofm_c3d_free(moved);
        free(b2);
    }

    /* a dimension byte that runs past the end of the file: corrupt record */
    memcpy(t, b, len);
    {
        /* find "LABELS" record and blow up its second dimension */
        size_t i;
        for (i = 512; i + 6 < len; i++)
            if (memcmp(t + i, "LABELS", 6) == 0)
                break;
        CHECK(i + 6 < len);
        /* name, next(2), type, ndim, dims[0], dims[1] */
        t[i + 6 + 2 + 2] = 255;
        t[i + 6 + 2 + 3] = 255;
        ofm_c3d *w = NULL;
        int rc = ofm_c3d_read_mem(t, 2048, "dims", &w, &err);
        if (rc == 0) {
            CHECK(strstr(ofm_c3d_warning(w), "POINT:LABELS") != NULL);
            ofm_c3d_free(w);
        } else {
            CHECK(strstr(err.msg, "byte") != NULL);
        }
    }

    /* truncated data: complete frames kept, warning set */
    {
        ofm_c3d *w = NULL;
        size_t frame = (3 * 4 + 2 * 2) * 4;
        size_t dlen = len - (len - 1024) % 512;  /* no-op keep */
        (void)dlen;
        double v;
        ofm_c3d *full = NULL;
        CHECK(ofm_c3d_read_mem(b, len, "full", &full, &err) == 0);
        if (full) {
            ofm_c3d_param_number(full, "POINT", "DATA_START", 0, &v);
            size_t dpos = ((size_t)v - 1) * 512;
            CHECK(ofm_c3d_read_mem(b, dpos + 3 * frame + 5, "cut", &w, &err) == 0);
            if (w) {
                CHECK(w->nframes == 3);
                CHECK(strstr(ofm_c3d_warning(w), "truncated") != NULL);
                CHECK(memcmp(w->points, full->points, 3 * 3 * 16) == 0);
                ofm_c3d_free(w);
            }
            CHECK(ofm_c3d_read_mem(b, dpos, "cut0", &w, &err) != 0);
            ofm_c3d_free(full);
        }
    }

    /* every prefix: success or error, never a crash (ASan in CI) */
    int n_ok = 0, n_err = 0;
    for (size_t l = 0; l <= len; l += (l < 1100 ? 1 : 37)) {
        ofm_c3d *w = NULL;
        if (ofm_c3d_read_mem(b, l, "prefix", &w, &err) == 0) {
            n_ok++;
            CHECK(w->nframes <= 10);
            ofm_c3d_free(w);
        } else {
            n_err++;
            CHECK(err.msg[0] != '\0' && w == NULL);
        }
    }
    CHECK(n_ok > 0 && n_err > 0);

    /* random byte flips: never a crash */
    unsigned seed = 12345;
    for (int it = 0; it < 3000; it++) {
        memcpy(t, b, len);
        for (int k = 0; k < 4; k++) {
            seed = seed * 1103515245u + 12345u;
            size_t at = (seed >> 8) % (len < 2048 ? len : 2048);
            seed = seed * 1103515245u + 12345u;
            t[at] = (uint8_t)(seed >> 16);
        }
        ofm_c3d *w = NULL;
        if (ofm_c3d_read_mem(t, len, "flip", &w, &err) == 0) {
            void *o;
            size_t ol;
            if (ofm_c3d_write_mem(w, &o, &ol, &err) == 0) {
                ofm_c3d *z = NULL;
                CHECK_MSG(ofm_c3d_read_mem(o, ol, "flip-rt", &z, &err) == 0, "%s", err.msg);
                if (z) {
                    CHECK(z->npoints == w->npoints && z->nframes == w->nframes);
                    ofm_c3d_free(z);
                }
                free(o);
            }
            ofm_c3d_free(w);
        }
    }
    free(t);
    free(b);
}

/* The float 4th word is the 16-bit word it encodes (C3D spec: converted to
 * a signed integer, high byte cameras, low byte residual): an integer value
 * 32768..65535 is a negative word, so invalid (Vicon writes gaps as
 * (0, 0, 0, 65535.0) in some files); a value beyond 16 bits (Biogesta's
 * 1.7e38 on every valid sample) is no 16-bit word and stays valid, and so
 * do non-integer values. Every processor; the words are written into the
 * built file here, so the expected validity is the rule's, not the
 * reader's output. A copy keeps each word (the file round trip). */
static void test_float_words(void)
{
    static const struct { float word; int valid; } w[] = {
        {0.0f, 1}, {1.0f, 1}, {513.0f, 1}, {32767.0f, 1}, {32768.0f, 0}, {40000.0f, 0},
        {65280.0f, 0}, {65535.0f, 0}, {65536.0f, 1}, {1.7e38f, 1}, {0.83f, 1},
        {32768.5f, 1}, {-1.0f, 0}, {-0.0f, 0}, {-65535.0f, 0}, {NAN, 0},
    };
    const int nw = (int)(sizeof w / sizeof w[0]);
    const int procs[3] = {84, 85, 86};
    for (int pi = 0; pi < 3; pi++) {
        spec s = {procs[pi], 1, 2, nw, 1, 0, 0, 0.125f, 0, 0, 1};
        size_t len;
        uint8_t *b = build(&s, &len);
        fb f = {b, len, len, procs[pi]};
        int dstart = procs[pi] == 86 ? b[16] << 8 | b[17] : b[16] | b[17] << 8;
        /* point 0 of frame k gets word k, coordinates (10, 20, 30); VAX
         * floats have no NaN, -0 or 1.7e38: word 0 there instead */
        int expect[64];
        for (int k = 0; k < nw; k++) {
            float word = w[k].word;
            expect[k] = w[k].valid;
            if (procs[pi] == 85 && (word != word || fabsf(word) > 1e38f || (signbit(word) && word == 0))) {
                word = 0.0f;
                expect[k] = 1;
            }
            size_t at = (size_t)(dstart - 1) * 512 + (size_t)k * 2 * 16;
            fb_put_f32_at(&f, at, 10.0f);
            fb_put_f32_at(&f, at + 4, 20.0f);
            fb_put_f32_at(&f, at + 8, 30.0f);
            fb_put_f32_at(&f, at + 12, word);
        }
        ofm_c3d *c = NULL;
        ofm_error err;
        char what[64];
        snprintf(what, sizeof what, "float words, proc %d", procs[pi]);
        int rc = ofm_c3d_read_mem(b, len, what, &c, &err);
        CHECK_MSG(rc == 0, "%s: %s", what, rc ? err.msg : "");
        if (!rc) {
            for (int k = 0; k < nw; k++) {
                const float *smp = ofm_c3d_sample(c, (size_t)k, 0);
                int v = ofm_c3d_sample_valid(smp);
                CHECK_MSG(v == expect[k], "%s: word %g read as %s", what, (double)w[k].word,
                          v ? "valid" : "invalid");
                if (v)
                    CHECK_MSG(smp[0] == 10.0f && smp[2] == 30.0f, "%s: word %g coordinates",
                              what, (double)w[k].word);
                else
                    CHECK_MSG(smp[0] == 0.0f && smp[3] < 0, "%s: word %g not a gap", what,
                              (double)w[k].word);
            }
            /* a copy stores the same words, so reads the same validity */
            void *out = NULL;
            size_t olen = 0;
            rc = ofm_c3d_write_mem(c, &out, &olen, &err);
            CHECK_MSG(rc == 0, "%s: write: %s", what, rc ? err.msg : "");
            ofm_c3d *d = NULL;
            if (!rc && ofm_c3d_read_mem(out, olen, what, &d, &err) == 0) {
                for (int k = 0; k < nw; k++)
                    CHECK_MSG(ofm_c3d_sample_valid(ofm_c3d_sample(d, (size_t)k, 0)) == expect[k],
                              "%s: word %g after a copy", what, (double)w[k].word);
                ofm_c3d_free(d);
            }
            free(out);
            ofm_c3d_free(c);
        }
        free(b);
    }
}

int main(void)
{
    test_formats();
    test_float_words();
    test_unsigned_and_labels2();
    test_long_trial();
    test_dec_known_bits();
    test_model_api();
    test_corrupt();
    return test_finish();
}
