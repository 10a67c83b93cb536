/* test_trial.c — marker trajectories from an in-memory C3D. */
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static ofm_c3d *make_c3d(const char *units)
{
    ofm_c3d *c = ofm_c3d_new(3, 100.0, 11);
    ofm_error err;
    const char *labels[] = {"Subj:RHEE", "Subj:LTOE", "Subj:RHEE", "MISS",
                            "RTIBA"};
    for (size_t i = 0; i < 5; i++)
        CHECK(ofm_c3d_add_point(c, labels[i], "", &err) == (long)i);
    for (size_t f = 0; f < 3; f++)
        for (size_t p = 0; p < 5; p++) {
            float *s = ofm_c3d_sample(c, f, p);
            s[0] = (float)(p * 10 + f);
            s[1] = 0.25f;
            s[2] = -1.5f;
            s[3] = 0.0f;
        }
    ofm_c3d_sample(c, 1, 1)[3] = -1.0f; /* LTOE invalid in frame 1 */
    for (size_t f = 0; f < 3; f++)
        ofm_c3d_sample(c, f, 3)[3] = -1.0f; /* MISS never valid */
    if (units) {
        const char *u[] = {units};
        CHECK(ofm_c3d_set_strings(c, "POINT", "UNITS", 1, u, &err) == 0);
    }
    const char *angles[] = {"RTIBA"};
    CHECK(ofm_c3d_set_strings(c, "POINT", "ANGLES", 1, angles, &err) == 0);
    return c;
}

static void test_units(const char *units, double scale)
{
    ofm_c3d *c = make_c3d(units);
    ofm_trial *t = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_trial_from_c3d(c, "x.c3d", &t, &err);
    CHECK_MSG(rc == 0, "units %s: %s", units ? units : "(none)", err.msg);
    if (rc == 0) {
        CHECK(t->nframes == 3 && t->first_frame == 11 && t->rate == 100.0);
        CHECK(t->nmarkers == 3); /* RHEE, LTOE, MISS; RTIBA is an angle */
        CHECK(strcmp(t->names[0], "RHEE") == 0);
        CHECK(strcmp(t->names[1], "LTOE") == 0);
        CHECK(strcmp(t->source, "x.c3d") == 0);
        const double *heel = ofm_trial_marker(t, "RHEE");
        const double *toe = ofm_trial_marker(t, "LTOE");
        const double *miss = ofm_trial_marker(t, "MISS");
        CHECK(heel && toe && miss);
        CHECK(ofm_trial_marker(t, "RTIBA") == NULL);
        CHECK(ofm_trial_marker(t, "Subj:RHEE") == NULL);
        if (heel && toe && miss) {
            /* first of the duplicate labels (p = 0) */
            CHECK(heel[2 * 3 + 0] == 2.0 * scale);
            CHECK(heel[2 * 3 + 1] == 0.25 * scale);
            CHECK(heel[2 * 3 + 2] == -1.5 * scale);
            CHECK(toe[0] == 10.0 * scale);
            CHECK(isnan(toe[3]) && isnan(toe[4]) && isnan(toe[5]));
            CHECK(toe[6] == 12.0 * scale);
            for (int i = 0; i < 9; i++)
                CHECK(isnan(miss[i]));
        }
    }
    ofm_trial_free(t);
    ofm_c3d_free(c);
}

static void test_bad_units(void)
{
    ofm_c3d *c = make_c3d("inch");
    ofm_trial *t = (ofm_trial *)1;
    ofm_error err;
    CHECK(ofm_trial_from_c3d(c, "walk.c3d", &t, &err) == OFM_EFORMAT);
    CHECK(t == NULL);
    CHECK(strstr(err.msg, "walk.c3d") && strstr(err.msg, "POINT:UNITS") &&
          strstr(err.msg, "inch"));
    ofm_c3d_free(c);
}

static void test_label_prefixes(void)
{
    ofm_c3d *c = ofm_c3d_new(1, 50.0, 1);
    ofm_error err;
    CHECK(ofm_c3d_add_point(c, "Anna_RHEE", "", &err) == 0);
    CHECK(ofm_c3d_add_point(c, "odd:name:LHEE", "", &err) == 1);
    const char *pre[] = {"Anna_"};
    CHECK(ofm_c3d_set_strings(c, "SUBJECTS", "LABEL_PREFIXES", 1, pre, &err) == 0);
    ofm_trial *t = NULL;
    CHECK(ofm_trial_from_c3d(c, NULL, &t, &err) == 0);
    CHECK(t && ofm_trial_marker(t, "RHEE") && ofm_trial_marker(t, "LHEE"));
    CHECK(t && t->source == NULL);
    CHECK(t && isnan(ofm_trial_marker(t, "RHEE")[0])); /* new points invalid */
    ofm_trial_free(t);
    ofm_c3d_free(c);
}

static void test_build(void)
{
    ofm_trial *t = ofm_trial_new(4, 120.0, 1);
    ofm_error err;
    CHECK(t && t->nmarkers == 0 && ofm_trial_marker(t, "A") == NULL);
    char name[16];
    for (int i = 0; i < 40; i++) {
        snprintf(name, sizeof name, "M%d", i);
        double *m = ofm_trial_add_marker(t, name, &err);
        CHECK(m != NULL);
        if (m)
            for (int k = 0; k < 12; k++) {
                CHECK(isnan(m[k]));
                m[k] = i * 100 + k;
            }
    }
    /* earlier markers survive the array growing */
    for (int i = 0; i < 40; i++) {
        snprintf(name, sizeof name, "M%d", i);
        const double *m = ofm_trial_marker(t, name);
        CHECK(m && m[0] == i * 100 && m[11] == i * 100 + 11);
    }
    CHECK(ofm_trial_add_marker(t, "M3", &err) == NULL); /* duplicate */
    CHECK(strstr(err.msg, "M3") != NULL);
    CHECK(ofm_trial_add_marker(t, "", &err) == NULL);
    CHECK(t->nmarkers == 40);
    ofm_trial_free(t);

    ofm_trial *e = ofm_trial_new(0, 100.0, 1); /* zero frames is legal */
    CHECK(e && ofm_trial_add_marker(e, "A", &err) != NULL);
    ofm_trial_free(e);
    ofm_trial_free(NULL);
}

static void test_default_static(void)
{
    const char *p = test_shared_path("data/openofm/Default/static.c3d");
    if (!p) {
        fprintf(stderr, "no shared data: skipping the Default static.c3d part\n");
        return;
    }
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(p, &c, &err) != 0) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    ofm_trial *t = NULL;
    CHECK(ofm_trial_from_c3d(c, p, &t, &err) == 0);
    CHECK(t && t->nframes == 912);
    CHECK(t && ofm_trial_marker(t, "RHEE") && ofm_trial_marker(t, "LD1M"));
    ofm_trial_free(t);
    ofm_c3d_free(c);
}

/* A label is an output channel (not a marker) only when it is an entry of
 * POINT:ANGLES ... padded with blanks or NULs: not a prefix of one, not
 * one with more after it, not one with a trailing blank. */
static void test_output_lists(void)
{
    ofm_c3d *c = ofm_c3d_new(2, 100.0, 1);
    ofm_error err;
    const char *labels[] = {"LHipAngles", "LKneeAngles", "LHip", "LHipAngle",
                            "LKneeAnglesX", "LHipAngles ", "RHEE"};
    const int marker[] = {0, 0, 1, 1, 1, 1, 1};
    enum { NL = sizeof labels / sizeof labels[0] };
    for (size_t i = 0; i < NL; i++)
        CHECK(ofm_c3d_add_point(c, labels[i], "", &err) == (long)i);
    for (size_t f = 0; f < 2; f++)
        for (size_t p = 0; p < NL; p++) {
            float *x = ofm_c3d_sample(c, f, p);
            x[0] = x[1] = x[2] = 1.0f;
            x[3] = 0.0f;
        }
    /* entries 11 wide: "LHipAngles" padded with one blank */
    const char *angles[] = {"LHipAngles", "LKneeAngles"};
    CHECK(ofm_c3d_set_strings(c, "POINT", "ANGLES", 2, angles, &err) == 0);
    ofm_trial *t = NULL;
    CHECK(ofm_trial_from_c3d(c, "lists.c3d", &t, &err) == 0);
    for (size_t i = 0; t && i < NL; i++)
        CHECK_MSG((ofm_trial_marker(t, labels[i]) != NULL) == marker[i],
                  "'%s' %s", labels[i], marker[i] ? "is a marker" : "is an angle");
    ofm_trial_free(t);
    ofm_c3d_free(c);
}

int main(void)
{
    test_output_lists();
    test_units(NULL, 1.0);
    test_units("mm", 1.0);
    test_units("m", 1000.0);
    test_units("cm", 10.0);
    test_bad_units();
    test_label_prefixes();
    test_build();
    test_default_static();
    return test_finish();
}
