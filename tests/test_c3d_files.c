/*
 * test_c3d_files.c — the C3D reader and writer on the shared sample files
 * (skipped when ../shared is absent).
 *
 * Independent checks: the c3d.org sample_01/02 sets store the same data in
 * six encodings (Intel/DEC/MIPS x int/float), so agreement between them
 * tests every decoding path; sample_08 stores identical data with the
 * sections moved; raw bytes of an Intel float file are decoded here by hand.
 */
#include "testutil.h"

#include "ofm/c3d.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ofm_c3d *load(const char *rel)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    const char *path = test_shared_path(rel);
    int rc = ofm_c3d_read(path, &c, &err);
    CHECK_MSG(rc == 0, "%s: %s", rel, rc ? err.msg : "");
    return rc ? NULL : c;
}

static uint8_t *slurp(const char *rel, size_t *len)
{
    return (uint8_t *)test_read_file(test_shared_path(rel), len);
}

/* Same shape, labels, validity; coordinates equal within tol (0: bitwise). */
static void same_points(const ofm_c3d *a, const ofm_c3d *b, double tol, const char *what)
{
    CHECK_MSG(a->npoints == b->npoints && a->nframes == b->nframes &&
                  a->first_frame == b->first_frame,
              "%s: shape %zux%zu vs %zux%zu", what, a->nframes, a->npoints, b->nframes, b->npoints);
    if (a->npoints != b->npoints || a->nframes != b->nframes)
        return;
    size_t nlab = 0, nvalid = 0, ncoord = 0, nres = 0;
    for (size_t p = 0; p < a->npoints; p++)
        nlab += strcmp(a->point_labels[p], b->point_labels[p]) != 0;
    for (size_t i = 0; i < a->npoints * a->nframes; i++) {
        const float *x = a->points + 4 * i, *y = b->points + 4 * i;
        if ((x[3] < 0) != (y[3] < 0)) {
            nvalid++;
            continue;
        }
        for (int k = 0; k < 3; k++) {
            if (tol == 0 ? memcmp(&x[k], &y[k], 4) != 0 : !(fabs(x[k] - y[k]) <= tol))
                ncoord++;
        }
        if (!(fabs(x[3] - y[3]) <= (tol == 0 ? 0 : tol)))
            nres++;
    }
    CHECK_MSG(nlab == 0, "%s: %zu labels differ", what, nlab);
    CHECK_MSG(nvalid == 0, "%s: %zu validity flags differ", what, nvalid);
    CHECK_MSG(ncoord == 0, "%s: %zu coordinates differ (tol %g)", what, ncoord, tol);
    CHECK_MSG(nres == 0, "%s: %zu residuals differ", what, nres);
}

static void same_analog(const ofm_c3d *a, const ofm_c3d *b, double tol, const char *what)
{
    CHECK_MSG(a->nanalog == b->nanalog && a->analog_per_frame == b->analog_per_frame,
              "%s: analog shape", what);
    if (a->nanalog != b->nanalog || a->analog_per_frame != b->analog_per_frame ||
        a->nframes != b->nframes)
        return;
    size_t n = a->nanalog * a->analog_per_frame * a->nframes, bad = 0;
    for (size_t i = 0; i < n; i++)
        if (!(fabs(a->analog[i] - b->analog[i]) <= tol))
            bad++;
    CHECK_MSG(bad == 0, "%s: %zu analog samples differ", what, bad);
    for (size_t i = 0; i < a->nanalog; i++)
        CHECK(strcmp(a->analog_labels[i], b->analog_labels[i]) == 0);
}

static size_t count_valid(const ofm_c3d *c)
{
    size_t n = 0;
    for (size_t i = 0; i < c->npoints * c->nframes; i++)
        n += c->points[4 * i + 3] >= 0;
    return n;
}

/* Coordinates of two int files that differ only by whole integer steps:
 * returns how many differ, or (size_t)-1 if any differs otherwise. */
static size_t step_differences(const ofm_c3d *a, const ofm_c3d *b)
{
    if (a->npoints != b->npoints || a->nframes != b->nframes)
        return (size_t)-1;
    size_t n = 0;
    double step = fabs(a->point_scale);
    for (size_t i = 0; i < a->npoints * a->nframes; i++)
        for (int k = 0; k < 3; k++) {
            double d = fabs((double)a->points[4 * i + k] - b->points[4 * i + k]);
            if (d == 0)
                continue;
            /* float products raw * scale carry about one ulp each */
            double ulp = 2.5e-7 * (fabs(a->points[4 * i + k]) + fabs(b->points[4 * i + k]));
            if (fabs(d - step) > 1e-5 * step + ulp)
                return (size_t)-1;
            n++;
        }
    return n;
}

/* int_anomaly: sample_02's pc_int and sgi_int were rounded differently from
 * dec_int (one integer step in a few values; dec_int agrees with all three
 * float files within half a step), see test_sample01_02. */
static void six_formats(const char *dir, const char *const names[6], int int_anomaly)
{
    /* names: Intel int, Intel float, MIPS int, MIPS float, DEC int, DEC float */
    ofm_c3d *c[6];
    char rel[256];
    for (int i = 0; i < 6; i++) {
        snprintf(rel, sizeof rel, "%s/%s", dir, names[i]);
        c[i] = load(rel);
    }
    for (int i = 0; i < 6; i++)
        if (!c[i])
            goto out;
    const ofm_c3d_processor want[6] = {OFM_C3D_INTEL, OFM_C3D_INTEL, OFM_C3D_MIPS,
                                       OFM_C3D_MIPS, OFM_C3D_DEC, OFM_C3D_DEC};
    for (int i = 0; i < 6; i++) {
        CHECK_MSG(c[i]->processor == want[i] && c[i]->is_float == (i % 2),
                  "%s: processor %d float %d", names[i], c[i]->processor, c[i]->is_float);
        CHECK(count_valid(c[i]) > 0);
    }
    /* same data type: bitwise; int vs float: within half a scale step */
    for (int i = 2; i < 6; i++) {
        char what[128];
        snprintf(what, sizeof what, "%s vs %s", names[i % 2], names[i]);
        if (!(int_anomaly && i == 4))
            same_points(c[i % 2], c[i], 0, what);
        same_analog(c[i % 2], c[i], 0, what);
    }
    double half = fabs(c[0]->point_scale) / 2;
    char what[128];
    /* int vs float: within half an integer step, every int file against
     * every float file (bar the anomaly) */
    for (int i = 0; i < 6; i += 2)
        for (int j = 1; j < 6; j += 2) {
            snprintf(what, sizeof what, "%s vs %s", names[i], names[j]);
            if (!(int_anomaly && i != 4))
                same_points(c[i], c[j], half * (1 + 1e-5), what);
            same_analog(c[i], c[j], 1e-9, what);
        }
    if (int_anomaly) {
        size_t n = step_differences(c[0], c[4]);
        size_t total = c[0]->npoints * c[0]->nframes * 3;
        CHECK_MSG(n != (size_t)-1 && n > 0 && n * 100 < total,
                  "%s vs %s: %zu one-step differences of %zu", names[0], names[4], n, total);
        same_points(c[0], c[2], 0, "pc_int vs sgi_int");
    }
    /* parameters are decoded identically across processors */
    for (int i = 1; i < 6; i++) {
        for (size_t g = 0; g < c[0]->ngroups; g++)
            for (size_t k = 0; k < c[0]->groups[g].nparams; k++) {
                const ofm_c3d_param *p = &c[0]->groups[g].params[k];
                const ofm_c3d_param *q = ofm_c3d_find_param(c[i], c[0]->groups[g].name, p->name);
                if (!strcmp(p->name, "SCALE") && !strcmp(c[0]->groups[g].name, "POINT"))
                    continue;   /* sign differs between int and float files */
                CHECK_MSG(q && q->type == p->type && q->count == p->count,
                          "%s: %s:%s missing or different", names[i], c[0]->groups[g].name,
                          p->name);
                if (q && q->type == p->type && q->count == p->count && p->type != OFM_C3D_FLOAT)
                    CHECK_MSG(memcmp(p->data, q->data, p->count * (size_t)abs((int)p->type)) == 0,
                              "%s: %s:%s values differ", names[i], c[0]->groups[g].name, p->name);
                if (q && q->type == OFM_C3D_FLOAT && p->type == OFM_C3D_FLOAT && q->count == p->count)
                    for (size_t e = 0; e < p->count; e++)
                        CHECK_NEAR(((float *)p->data)[e], ((float *)q->data)[e],
                                   1e-6 * fabs(((float *)p->data)[e]));
            }
        CHECK(c[i]->nevents == c[0]->nevents || i == 4);
    }
out:
    for (int i = 0; i < 6; i++)
        ofm_c3d_free(c[i]);
}

static void test_sample01_02(void)
{
    const char *s1[6] = {"Eb015pi.c3d", "Eb015pr.c3d", "Eb015si.c3d",
                         "Eb015sr.c3d", "Eb015vi.c3d", "Eb015vr.c3d"};
    six_formats("data/c3d/c3d.org/sample_01", s1, 0);
    const char *s2[6] = {"pc_int.c3d", "pc_real.c3d", "sgi_int.c3d",
                         "sgi_real.c3d", "dec_int.c3d", "dec_real.c3d"};
    /* sample_02's readme says the six files hold identical data; decoded,
     * pc_int and sgi_int agree bitwise, dec_int and the three float files
     * agree within half a step, and pc_int differs from dec_int by exactly
     * one integer step in 59 of 9612 coordinates: a rounding difference in
     * how the files were made, not a decoding one (the float files settle
     * it). */
    six_formats("data/c3d/c3d.org/sample_02", s2, 1);

    /* sample_02 readme: 36 markers, 16 channels, frames 1..89, 50 / 200 Hz,
     * scale 0.28, data start block 13, header events. */
    ofm_c3d *c = load("data/c3d/c3d.org/sample_02/pc_int.c3d");
    if (c) {
        CHECK(c->npoints == 36 && c->nanalog == 16 && c->nframes == 89 && c->first_frame == 1);
        CHECK(c->point_rate == 50.0 && c->analog_rate == 200.0 && c->analog_per_frame == 4);
        CHECK_NEAR(c->point_scale, 0.28, 0.005);
        double v;
        CHECK(ofm_c3d_param_number(c, "POINT", "DATA_START", 0, &v) == 0 && v == 13);
        CHECK(c->nevents >= 8);
        int found = 0;
        for (size_t i = 0; i < c->nevents; i++)
            found += strcmp(c->events[i].label, "RHS") == 0 && c->events[i].time > 0.37f &&
                     c->events[i].time < 0.39f;
        CHECK(found == 1);
        CHECK(ofm_c3d_find_group(c, "FPLOC") != NULL);
        ofm_c3d_free(c);
    }
}

static void test_sample08(void)
{
    const char *names[5] = {"EB015PI.c3d", "TESTAPI.c3d", "TESTBPI.c3d", "TESTCPI.c3d",
                            "TESTDPI.c3d"};
    const int pblock[5] = {2, 2, 11, 2, 7}, dblock[5] = {11, 11, 20, 20, 20};
    ofm_c3d *c[5];
    size_t len;
    char rel[128];
    for (int i = 0; i < 5; i++) {
        snprintf(rel, sizeof rel, "data/c3d/c3d.org/sample_08/%s", names[i]);
        c[i] = load(rel);
        uint8_t *b = slurp(rel, &len);
        CHECK(b && len > 512 && b[0] == pblock[i] && (b[16] | b[17] << 8) == dblock[i]);
        free(b);
    }
    for (int i = 0; i < 5; i++) {
        if (!c[i])
            continue;
        CHECK_MSG(c[i]->npoints == 26 && c[i]->nanalog == 16 && c[i]->first_frame == 1 &&
                      c[i]->nframes == 450,
                  "%s: shape", names[i]);
        CHECK(c[i]->point_rate == 50.0 && c[i]->analog_rate == 200.0);
        CHECK_NEAR(c[i]->point_scale, 0.08, 0.005);
        CHECK(!c[i]->is_float && c[i]->processor == OFM_C3D_INTEL);
        CHECK(ofm_c3d_warning(c[i])[0] == '\0');
        if (i > 0 && c[0]) {
            same_points(c[0], c[i], 0, names[i]);
            same_analog(c[0], c[i], 0, names[i]);
            size_t n0 = 0, n1 = 0;
            for (size_t g = 0; g < c[0]->ngroups; g++)
                n0 += c[0]->groups[g].nparams;
            for (size_t g = 0; g < c[i]->ngroups; g++)
                n1 += c[i]->groups[g].nparams;
            CHECK_MSG(n0 == n1, "%s: %zu parameters vs %zu", names[i], n1, n0);
        }
    }
    for (int i = 0; i < 5; i++)
        ofm_c3d_free(c[i]);
}

static void test_bad_parameter_section(void)
{
    /* The file has a group record whose "next" offset is broken. Our reader
     * keeps the records before it, locates the data from the header and
     * reports the problem as a warning. */
    ofm_c3d *c = load("data/c3d/c3d.org/sample_18/bad_parameter_section.c3d");
    if (!c)
        return;
    const char *w = ofm_c3d_warning(c);
    CHECK_MSG(w[0] != '\0' && strstr(w, "byte") != NULL, "warning: '%s'", w);
    CHECK(c->npoints > 0 && c->nframes > 0);
    CHECK(ofm_c3d_find_group(c, "POINT") != NULL);
    CHECK(count_valid(c) > 0);
    ofm_c3d_free(c);
}

static void test_default_folder(void)
{
    const char *names[4] = {"dynamic.c3d", "dynamic_processed.c3d", "static.c3d",
                            "static_processed.c3d"};
    for (int i = 0; i < 4; i++) {
        char rel[128];
        snprintf(rel, sizeof rel, "data/openofm/Default/%s", names[i]);
        ofm_c3d *c = load(rel);
        if (!c)
            continue;
        double v;
        CHECK_MSG(ofm_c3d_param_number(c, "PROCESSING", "MarkerDiameter", 0, &v) == 0 && v == 8,
                  "%s: MarkerDiameter", names[i]);
        CHECK(ofm_c3d_param_number(c, "processing", "MARKERDIAMETER", 0, &v) == 0);
        CHECK(ofm_c3d_find_param(c, "PROCESSING", "%RD1M0X") != NULL);
        CHECK(ofm_c3d_point_index(c, "RHEE") >= 0 && ofm_c3d_point_index(c, "LHEE") >= 0);
        CHECK(ofm_c3d_point_index(c, "LASI") >= 0);
        CHECK(c->is_float && c->processor == OFM_C3D_INTEL && c->point_rate == 100.0);
        CHECK(ofm_c3d_warning(c)[0] == '\0');
        /* all labels non-empty and matching POINT:USED */
        CHECK(ofm_c3d_param_number(c, "POINT", "USED", 0, &v) == 0 && (size_t)v == c->npoints);
        size_t empty = 0;
        for (size_t p = 0; p < c->npoints; p++)
            empty += c->point_labels[p][0] == '\0';
        CHECK(empty == 0);

        /* decode a few samples from the raw bytes by hand */
        size_t len;
        uint8_t *b = slurp(rel, &len);
        size_t dstart = (size_t)(b[16] | b[17] << 8);
        size_t np = (size_t)(b[2] | b[3] << 8);
        CHECK(np == c->npoints);
        size_t bad = 0, checked = 0;
        for (size_t f = 0; f < c->nframes; f += 17)
            for (size_t p = 0; p < np; p += 3) {
                size_t off = (dstart - 1) * 512 + (f * np + p) * 16;
                float x[4];
                for (int k = 0; k < 4; k++) {
                    uint32_t u = (uint32_t)b[off + 4 * k] | (uint32_t)b[off + 4 * k + 1] << 8 |
                                 (uint32_t)b[off + 4 * k + 2] << 16 |
                                 (uint32_t)b[off + 4 * k + 3] << 24;
                    memcpy(&x[k], &u, 4);
                }
                const float *s = ofm_c3d_sample(c, f, p);
                int valid = !(x[3] < 0);
                if (valid != (s[3] >= 0))
                    bad++;
                else if (valid && (s[0] != x[0] || s[1] != x[1] || s[2] != x[2]))
                    bad++;
                else if (!valid && (s[0] != 0 || s[1] != 0 || s[2] != 0))
                    bad++;
                checked++;
            }
        CHECK_MSG(bad == 0 && checked > 100, "%s: %zu of %zu raw samples differ", names[i], bad,
                  checked);
        free(b);
        ofm_c3d_free(c);
    }
    ofm_c3d *c = load("data/openofm/Default/dynamic.c3d");
    if (c) {
        CHECK(c->first_frame == 191 && c->nframes == 205 && c->npoints == 37);
        ofm_c3d_free(c);
    }
}

static int param_equal(const ofm_c3d_param *p, const ofm_c3d_param *q)
{
    if (!q || p->type != q->type || p->ndim != q->ndim || p->count != q->count ||
        p->locked != q->locked || strcmp(p->desc, q->desc) != 0)
        return 0;
    for (int i = 0; i < p->ndim; i++)
        if (p->dims[i] != q->dims[i])
            return 0;
    return memcmp(p->data, q->data, p->count * (size_t)abs((int)p->type)) == 0;
}

static void roundtrip(const char *rel)
{
    ofm_c3d *c = load(rel);
    if (!c)
        return;
    /* reading from memory gives the same model as reading the file */
    {
        size_t flen;
        uint8_t *fb = slurp(rel, &flen);
        ofm_c3d *m = NULL;
        CHECK(fb && ofm_c3d_read_mem(fb, flen, "mem", &m, NULL) == 0);
        if (m) {
            same_points(c, m, 0, rel);
            same_analog(c, m, 0, rel);
            ofm_c3d_free(m);
        }
        free(fb);
    }
    void *buf;
    size_t len;
    ofm_error err;
    int rc = ofm_c3d_write_mem(c, &buf, &len, &err);
    CHECK_MSG(rc == 0, "%s: write: %s", rel, rc ? err.msg : "");
    ofm_c3d *d = NULL;
    if (rc == 0) {
        rc = ofm_c3d_read_mem(buf, len, "rt", &d, &err);
        CHECK_MSG(rc == 0, "%s: reread: %s", rel, rc ? err.msg : "");
        free(buf);
    }
    if (d) {
        CHECK(ofm_c3d_warning(d)[0] == '\0');
        /* float files bitwise; int files were written as float and come
         * back as exactly the scaled values we had */
        same_points(c, d, 0, rel);
        same_analog(c, d, 0, rel);
        CHECK(d->nevents == c->nevents);
        for (size_t i = 0; i < c->nevents && i < d->nevents; i++)
            CHECK(!strcmp(c->events[i].label, d->events[i].label) &&
                  c->events[i].time == d->events[i].time);
        size_t nbad = 0;
        for (size_t g = 0; g < c->ngroups; g++)
            for (size_t k = 0; k < c->groups[g].nparams; k++) {
                const ofm_c3d_param *p = &c->groups[g].params[k];
                const char *gn = c->groups[g].name;
                if (!strcmp(gn, "POINT") && (!strcmp(p->name, "DATA_START") ||
                                             (!c->is_float && !strcmp(p->name, "SCALE"))))
                    continue;   /* header mirrors, changed on purpose */
                if (!param_equal(p, ofm_c3d_find_param(d, gn, p->name))) {
                    nbad++;
                    fprintf(stderr, "%s: parameter %s:%s changed\n", rel, gn, p->name);
                }
            }
        CHECK_MSG(nbad == 0, "%s: %zu parameters changed", rel, nbad);
        /* a second round trip is byte-identical */
        void *b1, *b2;
        size_t l1, l2;
        ofm_c3d *e = NULL;
        CHECK(ofm_c3d_write_mem(d, &b1, &l1, &err) == 0);
        CHECK(ofm_c3d_read_mem(b1, l1, "rt2", &e, &err) == 0);
        CHECK(e && ofm_c3d_write_mem(e, &b2, &l2, &err) == 0);
        CHECK(e && l1 == l2 && memcmp(b1, b2, l1) == 0);
        free(b1);
        if (e)
            free(b2);
        ofm_c3d_free(e);
        ofm_c3d_free(d);
    }
    ofm_c3d_free(c);
}

static void test_roundtrips(void)
{
    const char *files[] = {
        "data/openofm/Default/dynamic.c3d", "data/openofm/Default/dynamic_processed.c3d",
        "data/openofm/Default/static.c3d", "data/openofm/Default/static_processed.c3d",
        "data/c3d/c3d.org/sample_01/Eb015pi.c3d", "data/c3d/c3d.org/sample_01/Eb015pr.c3d",
        "data/c3d/c3d.org/sample_01/Eb015si.c3d", "data/c3d/c3d.org/sample_01/Eb015sr.c3d",
        "data/c3d/c3d.org/sample_01/Eb015vi.c3d", "data/c3d/c3d.org/sample_01/Eb015vr.c3d",
        "data/c3d/c3d.org/sample_02/pc_int.c3d", "data/c3d/c3d.org/sample_02/pc_real.c3d",
        "data/c3d/c3d.org/sample_02/sgi_int.c3d", "data/c3d/c3d.org/sample_02/sgi_real.c3d",
        "data/c3d/c3d.org/sample_02/dec_int.c3d", "data/c3d/c3d.org/sample_02/dec_real.c3d",
        "data/c3d/c3d.org/sample_08/EB015PI.c3d", "data/c3d/c3d.org/sample_08/TESTAPI.c3d",
        "data/c3d/c3d.org/sample_08/TESTBPI.c3d", "data/c3d/c3d.org/sample_08/TESTCPI.c3d",
        "data/c3d/c3d.org/sample_08/TESTDPI.c3d",
        "data/c3d/c3d.org/sample_18/bad_parameter_section.c3d",
    };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        roundtrip(files[i]);
}

/* The first l bytes of b written to path (whose file name is name) and read
 * from there and from memory: 1 when both fail with the same message, or
 * both read the same model (points, analog samples, warnings); *read set
 * when both read. */
static int same_from_file(const uint8_t *b, size_t l, const char *path, const char *name,
                          int *read)
{
    FILE *f = fopen(path, "wb");
    CHECK(f && fwrite(b, 1, l, f) == l);
    if (f)
        fclose(f);
    ofm_c3d *m = NULL, *d = NULL;
    ofm_error e1, e2;
    int r1 = ofm_c3d_read_mem(b, l, name, &m, &e1);
    int r2 = ofm_c3d_read(path, &d, &e2);
    int same = r1 == r2 && r1 != 0 && strcmp(e1.msg, e2.msg) == 0;
    *read = r1 == 0 && r2 == 0;
    if (*read && m->nframes == d->nframes && m->npoints == d->npoints &&
        m->nanalog == d->nanalog && m->analog_per_frame == d->analog_per_frame &&
        !memcmp(m->points, d->points, m->nframes * m->npoints * 16) &&
        (!m->nanalog ||
         !memcmp(m->analog, d->analog, m->nframes * m->analog_per_frame * m->nanalog *
                                           sizeof(double))) &&
        !strcmp(ofm_c3d_warning(m), ofm_c3d_warning(d)))
        same = 1;
    ofm_c3d_free(m);
    ofm_c3d_free(d);
    return same;
}

static void truncation_sweep(const char *rel)
{
    size_t len;
    uint8_t *b = slurp(rel, &len);
    CHECK(b != NULL);
    if (!b)
        return;
    size_t ok = 0, bad = 0;
    for (size_t l = 0; l <= len; l += (l < 2048 ? 1 : 997)) {
        uint8_t *copy = malloc(l ? l : 1);   /* exact size so ASan sees overreads */
        memcpy(copy, b, l);
        ofm_c3d *c = NULL;
        ofm_error err;
        if (ofm_c3d_read_mem(copy, l, "cut", &c, &err) == 0) {
            ok++;
            ofm_c3d_free(c);
        } else {
            bad++;
            CHECK(c == NULL && strstr(err.msg, "cut") != NULL);
        }
        free(copy);
    }
    CHECK_MSG(ok > 0 && bad > 0, "%s: %zu ok, %zu errors", rel, ok, bad);

    /* From a file (header and parameters loaded, data streamed) the result
     * is the same as from memory, also for cut files. */
    char path[4200];
    snprintf(path, sizeof path, "%s/cut.c3d", test_tmpdir());
    size_t same = 0, tried = 0;
    for (size_t l = 0; l <= len; l += (l < 2048 ? 101 : 4999)) {
        int read;
        same += (size_t)same_from_file(b, l, path, "cut.c3d", &read);
        tried++;
    }
    CHECK_MSG(same == tried, "%s: file and memory reads differ for %zu of %zu prefixes", rel,
              tried - same, tried);
    free(b);
}

/* A file over 1 MiB is read in file mode (header and parameters loaded,
 * the data section a chunk at a time; smaller ones are read whole): whole
 * and cut above 1 MiB, the same model, warnings and errors as from memory. */
static void file_mode_sweep(const char *rel)
{
    size_t len;
    uint8_t *b = slurp(rel, &len);
    CHECK(b != NULL);
    if (!b)
        return;
    CHECK_MSG(len > 1024 * 1024 + 4096, "%s: %zu bytes, not over 1 MiB", rel, len);
    char path[4200];
    snprintf(path, sizeof path, "%s/cut-large.c3d", test_tmpdir());
    size_t same = 0, tried = 0, ok = 0;
    for (size_t l = 1024 * 1024 + 1; l <= len; l = l + 4999 < len || l == len ? l + 4999 : len) {
        int read, sm = same_from_file(b, l, path, "cut-large.c3d", &read);
        same += (size_t)sm;
        ok += (size_t)(sm && read);
        tried++;
    }
    CHECK_MSG(same == tried && ok > 1, "%s: file and memory reads differ for %zu of %zu "
              "prefixes over 1 MiB (%zu read)", rel, tried - same, tried, ok);
    free(b);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found");
    test_sample01_02();
    test_sample08();
    test_bad_parameter_section();
    test_default_folder();
    test_roundtrips();
    truncation_sweep("data/c3d/c3d.org/sample_01/Eb015vr.c3d");
    truncation_sweep("data/openofm/Default/dynamic.c3d");
    file_mode_sweep("data/events/biomechZoo_HC002D06.c3d");
    return test_finish();
}
