/*
 * test_pts_load.c — ofm_pts_load_c3d (a C3D's samples straight into the
 * model's point arrays) gives the trajectories of the two-step path it
 * replaces, ofm_trial_from_c3d_frames + ofm_pts_load_frames, bit for bit:
 * same names in the same order, same values, NaN in the same samples, on
 * Default's walking trial, its Vicon-processed copy (output channels and
 * unlabelled '*N' points), a synthetic file with a repeated label, a
 * subject prefix, an invalid sample and a non-finite one, and blocks that
 * start inside the trial. Bad frame ranges and units fail the same way.
 * Also: ofm_side_name gives what snprintf gave, truncation included.
 */
#include "ofm/c3d.h"
#include "ofm/model.h"
#include "model/segments.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void compare(const ofm_c3d *c, size_t f0, size_t n, const char *what)
{
    ofm_error e1, e2;
    ofm_trial *t = NULL;
    static ofm_pts a, b; /* large: not on the stack */
    ofm_pts_init(&a, n);
    ofm_pts_init(&b, n);
    int r1 = ofm_trial_from_c3d_frames(c, what, f0, n, &t, &e1);
    if (r1 == OFM_OK)
        r1 = ofm_pts_load_frames(&a, t, 0, &e1);
    int r2 = ofm_pts_load_c3d(&b, c, what, f0, &e2);
    CHECK_MSG(r1 == r2, "%s [%zu, +%zu): rc %d vs %d", what, f0, n, r1, r2);
    if (r1 == OFM_OK && r2 == OFM_OK) {
        CHECK_MSG(a.n == b.n, "%s: %zu vs %zu points", what, a.n, b.n);
        for (size_t i = 0; i < a.n && i < b.n; i++) {
            CHECK_MSG(strcmp(a.name[i], b.name[i]) == 0, "%s: point %zu %s vs %s",
                      what, i, a.name[i], b.name[i]);
            CHECK_MSG(memcmp(a.xyz[i], b.xyz[i], n * 3 * sizeof(double)) == 0,
                      "%s: %s differs", what, a.name[i]);
        }
    } else {
        CHECK_MSG(strcmp(e1.msg, e2.msg) == 0, "%s: '%s' vs '%s'", what, e1.msg,
                  e2.msg);
    }
    ofm_trial_free(t);
    ofm_pts_free(&a);
    ofm_pts_free(&b);
}

static void on_file(const char *rel)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    const char *path = test_shared_path(rel);
    if (ofm_c3d_read(path, &c, &err) != OFM_OK) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    compare(c, 0, c->nframes, rel);
    compare(c, 17, c->nframes - 17 > 50 ? 50 : c->nframes - 17, rel);
    compare(c, c->nframes - 1, 1, rel);
    compare(c, c->nframes, 0, rel);
    compare(c, c->nframes - 3, 4, rel); /* past the end: both refuse */
    ofm_c3d_free(c);
}

/* A small file with the awkward cases, built in memory. */
static void synthetic(void)
{
    const char *labels[] = {"Subj:LANK", "RANK", "LANK", "*7", "LHEE", "",
                            "LONG_NAME_OVER_TWENTY_FOUR_CHARS"};
    size_t np = sizeof labels / sizeof labels[0], nf = 6;
    ofm_c3d *c = ofm_c3d_new(nf, 100.0, 1);
    CHECK(c != NULL);
    if (!c)
        return;
    ofm_error err;
    CHECK(ofm_c3d_add_points(c, np, labels, NULL, &err) == 0);
    for (size_t f = 0; f < nf; f++)
        for (size_t p = 0; p < np; p++) {
            float *s = ofm_c3d_sample(c, f, p);
            s[0] = (float)(f * 10 + p) + 0.1f;
            s[1] = -(float)p * 0.37f;
            s[2] = 1000.0f / (float)(f + 1);
            s[3] = 0.5f;
        }
    ofm_c3d_sample(c, 2, 1)[3] = -1.0f;     /* invalid */
    ofm_c3d_sample(c, 3, 4)[1] = INFINITY;  /* not finite */
    ofm_c3d_sample(c, 4, 0)[0] = NAN;
    const char *prefix = "Subj:";
    CHECK(ofm_c3d_set_strings(c, "SUBJECTS", "LABEL_PREFIXES", 1, &prefix, &err) ==
          OFM_OK);
    const char *units = "cm";
    int dims[1] = {2};
    CHECK(ofm_c3d_set_param(c, "POINT", "UNITS", "", OFM_C3D_CHAR, 1, dims, units,
                            &err) == OFM_OK);
    compare(c, 0, nf, "synthetic");
    compare(c, 2, 3, "synthetic");
    CHECK(ofm_c3d_set_param(c, "POINT", "UNITS", "", OFM_C3D_CHAR, 1, dims, "ft",
                            &err) == OFM_OK);
    compare(c, 0, nf, "synthetic ft"); /* both refuse the units */
    ofm_c3d_free(c);
}

/* ofm_side_name (written by hand for speed) gives what snprintf gave. */
static void side_names(void)
{
    char buf[32], want[32];
    const char *names[] = {"ANK", "@PEL0", "@", "", "HFplantar"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        for (int side = 0; side < 2; side++)
            for (size_t size = 1; size <= 8; size++) {
                if (names[i][0] == '@')
                    snprintf(want, size, "%s", names[i] + 1);
                else
                    snprintf(want, size, "%c%s", side == OFM_LEFT ? 'L' : 'R',
                             names[i]);
                memset(buf, 'x', sizeof buf);
                ofm_side_name(buf, size, side, names[i]);
                CHECK_MSG(strcmp(buf, want) == 0 && buf[size] == 'x',
                          "side %d '%s' in %zu bytes: '%s', want '%s'", side,
                          names[i], size, buf, want);
            }
}

int main(void)
{
    side_names();
    synthetic();
    if (!test_shared_dir())
        test_skip("no shared data: set OFM_SHARED or put the shared folder "
                  "beside the checkout (Default walking trials)");
    on_file("data/openofm/Default/dynamic.c3d");
    on_file("data/openofm/Default/dynamic_processed.c3d");
    on_file("data/openofm/Default/static.c3d");
    return test_finish();
}
