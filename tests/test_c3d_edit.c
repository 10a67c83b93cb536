/* test_c3d_edit.c — adding point channels in bulk keeps the old samples and
 * makes the new ones invalid, and a written file reads back the same;
 * ofm_c3d_set_float_list leaves what one ofm_c3d_set_param call a name
 * leaves (a locked parameter, case, namesakes stored and listed, new
 * ones), refuses a bad name changing nothing, and makes no empty group;
 * POINT:UNITS as writers spell them (ofm_units_mm, ofm_c3d_point_mm). */
#include "ofm/c3d.h"
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

/* A trial whose PROCESSING group holds what a file may carry: a locked
 * parameter, one in another case than the list's, two namesakes, one that
 * no list names. */
static ofm_c3d *with_processing(void)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *c = ofm_c3d_new(5, 100.0, 10);
    if (!c)
        return NULL;
    int one[1] = {1};
    float v = 1.5f;
    ofm_c3d_set_param(c, "PROCESSING", "Bodymass", "kg", OFM_C3D_FLOAT, 1, one, &v, &err);
    ofm_c3d_set_param(c, "PROCESSING", "KEEP", "", OFM_C3D_FLOAT, 0, NULL, &v, &err);
    ofm_c3d_set_param(c, "PROCESSING", "%RD1M0X", "", OFM_C3D_FLOAT, 1, one, &v, &err);
    ofm_c3d_set_param(c, "PROCESSING", "Twice", "", OFM_C3D_FLOAT, 1, one, &v, &err);
    ofm_c3d_group *g = ofm_c3d_find_group(c, "PROCESSING");
    if (!g || g->nparams != 4)
        return c;
    g->params[0].locked = 1;
    /* a namesake after the first (set_param would drop it; a file may hold it) */
    ofm_c3d_param *np = realloc(g->params, 5 * sizeof *np);
    if (!np)
        return c;
    g->params = np;
    ofm_c3d_param *t = &g->params[3], *d = &g->params[4];
    *d = *t;
    d->name = strdup("TWICE");
    d->desc = strdup("");
    d->data = malloc(4);
    if (d->data)
        memcpy(d->data, t->data, 4);
    g->nparams = 5;
    return c;
}

/* ofm_c3d_set_float_list leaves what as many ofm_c3d_set_param calls
 * leave: the same bytes written, the same order, locks and spellings. */
static void check_float_list(void)
{
    const char *names[] = {"BODYMASS", "%RD1M0X", "New1", "twice", "%LD1M0Y",
                           "NEW1", "Twice", "Last"};
    const float values[] = {70.5f, 12.25f, 1.0f, 2.0f, -3.5f, 4.0f, 5.0f, 6.0f};
    size_t n = sizeof names / sizeof names[0];
    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *a = with_processing(), *b = with_processing();
    CHECK(a && b);
    if (!a || !b) {
        ofm_c3d_free(a);
        ofm_c3d_free(b);
        return;
    }
    int one[1] = {1};
    for (size_t i = 0; i < n; i++)
        CHECK(ofm_c3d_set_param(a, "PROCESSING", names[i], "", OFM_C3D_FLOAT, 1, one,
                                &values[i], &err) == OFM_OK);
    CHECK(ofm_c3d_set_float_list(b, "PROCESSING", n, names, values, &err) == OFM_OK);
    void *ba = NULL, *bb = NULL;
    size_t la = 0, lb = 0;
    CHECK(ofm_c3d_write_mem(a, &ba, &la, &err) == OFM_OK);
    CHECK(ofm_c3d_write_mem(b, &bb, &lb, &err) == OFM_OK);
    CHECK_MSG(ba && bb && la == lb && memcmp(ba, bb, la) == 0,
              "set_float_list: %zu bytes written, one call at a time %zu", lb, la);
    ofm_c3d_group *ga = ofm_c3d_find_group(a, "PROCESSING"), *gb = ofm_c3d_find_group(b, "PROCESSING");
    CHECK(ga && gb && ga->nparams == gb->nparams && gb->nparams == 7);
    for (size_t i = 0; ga && gb && i < ga->nparams && i < gb->nparams; i++)
        CHECK_MSG(strcmp(ga->params[i].name, gb->params[i].name) == 0 &&
                      ga->params[i].locked == gb->params[i].locked,
                  "set_float_list: parameter %zu is %s (locked %d), one at a time %s (%d)", i,
                  gb->params[i].name, gb->params[i].locked, ga->params[i].name,
                  ga->params[i].locked);
    double v = 0;
    CHECK(ofm_c3d_param_number(b, "PROCESSING", "twice", 0, &v) == 0 && v == 5.0);
    CHECK(ofm_c3d_param_number(b, "PROCESSING", "new1", 0, &v) == 0 && v == 4.0);
    free(ba);
    free(bb);
    /* a bad name: an error, and nothing changed */
    const char *bad[] = {"Fine", ""};
    CHECK(ofm_c3d_set_float_list(b, "PROCESSING", 2, bad, values, &err) == OFM_EUSAGE);
    CHECK(ofm_c3d_find_param(b, "PROCESSING", "Fine") == NULL);
    /* a new group, and an empty list that creates none */
    CHECK(ofm_c3d_set_float_list(b, "NEWGROUP", 1, names, values, &err) == OFM_OK &&
          ofm_c3d_find_param(b, "NEWGROUP", "BODYMASS") != NULL);
    CHECK(ofm_c3d_set_float_list(b, "NONE", 0, names, values, &err) == OFM_OK &&
          ofm_c3d_find_group(b, "NONE") == NULL);
    ofm_c3d_free(a);
    ofm_c3d_free(b);
}

/* POINT:UNITS as writers spell them. */
static void check_units(void)
{
    static const struct {
        const char *u;
        double mm;
    } t[] = {{"mm", 1}, {"MM", 1}, {"", 1}, {"  mm", 1}, {"Millimeters", 1}, {"millimetre", 1},
             {"m", 1000}, {"M", 1000}, {"meters", 1000}, {"Metre", 1000}, {"cm", 10},
             {"Centimeters", 10}, {"in", 0}, {"mmm", 0}, {"meter s", 0}, {"mm.", 0}, {"km", 0}};
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++)
        CHECK_MSG(ofm_units_mm(t[i].u) == t[i].mm, "'%s': %g mm, not %g", t[i].u,
                  ofm_units_mm(t[i].u), t[i].mm);
    ofm_c3d *c = ofm_c3d_new(1, 100.0, 1);
    ofm_error err;
    const char *cm = "cm";
    double mm = 0.0;
    CHECK(c && ofm_c3d_point_mm(c, &mm, &err) == 0 && mm == 1.0); /* no POINT:UNITS: mm */
    CHECK(c && ofm_c3d_set_strings(c, "POINT", "UNITS", 1, &cm, &err) == 0 &&
          ofm_c3d_point_mm(c, &mm, &err) == 0 && mm == 10.0);
    const char *in = "in";
    CHECK(c && ofm_c3d_set_strings(c, "POINT", "UNITS", 1, &in, &err) == 0 &&
          ofm_c3d_point_mm(c, &mm, &err) == OFM_EFORMAT && mm == 0.0 &&
          strcmp(err.msg, "POINT:UNITS 'in' is not m, cm or mm") == 0);
    ofm_c3d_free(c);
}

int main(void)
{
    check_units();
    check_float_list();
    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *c = ofm_c3d_new(5, 100.0, 10);
    CHECK(c != NULL);
    if (!c)
        return test_finish();
    CHECK(ofm_c3d_add_point(c, "A", "first", &err) == 0);
    for (size_t f = 0; f < c->nframes; f++) {
        float *s = ofm_c3d_sample(c, f, 0);
        s[0] = (float)f;
        s[1] = 2.0f * (float)f;
        s[2] = -1.0f;
        s[3] = 0.5f;
    }
    const char *labels[] = {"B", "C", "D"};
    const char *descs[] = {"b", "c", "d"};
    CHECK(ofm_c3d_add_points(c, 3, labels, descs, &err) == 1);
    CHECK(ofm_c3d_add_points(c, 1, labels, NULL, &err) == 4); /* no description */
    CHECK(c->npoints == 5);
    CHECK(ofm_c3d_point_index(c, "C") == 2);
    CHECK(strcmp(c->point_descs[3], "d") == 0 && strcmp(c->point_descs[4], "") == 0);
    for (size_t f = 0; f < c->nframes; f++) {
        const float *a = ofm_c3d_sample(c, f, 0);
        CHECK(a[0] == (float)f && a[1] == 2.0f * (float)f && a[2] == -1.0f && a[3] == 0.5f);
        for (size_t p = 1; p < c->npoints; p++)
            CHECK(ofm_c3d_sample(c, f, p)[3] < 0);
    }
    CHECK(ofm_c3d_add_points(c, 0, labels, NULL, &err) == -1);

    void *buf = NULL;
    size_t len = 0;
    CHECK(ofm_c3d_write_mem(c, &buf, &len, &err) == 0);
    ofm_c3d *r = NULL;
    CHECK(buf && ofm_c3d_read_mem(buf, len, "edited", &r, &err) == 0);
    CHECK(r && r->npoints == 5 && r->nframes == 5);
    for (size_t f = 0; r && f < r->nframes; f++) {
        CHECK(ofm_c3d_sample(r, f, 0)[1] == 2.0f * (float)f);
        CHECK(ofm_c3d_sample(r, f, 3)[3] < 0);
    }
    CHECK(r && strcmp(r->point_labels[3], "D") == 0);
    ofm_c3d_free(r);
    free(buf);
    ofm_c3d_free(c);
    return test_finish();
}
