/* test_outputs.c — output channels: CSV layout and Vicon's C3D layout. */
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ofm_outputs *sample(void)
{
    ofm_outputs *o = ofm_outputs_new(3, 100.0, 191, OFM_V1_0);
    ofm_error err;
    double *a = ofm_outputs_add(o, "RTIBA", OFM_OUT_ANGLE, &err);
    double *s = ofm_outputs_add(o, "LArchHeightIndex", OFM_OUT_SCALAR, &err);
    double *m = ofm_outputs_add(o, "RD1M0", OFM_OUT_MARKER, &err);
    CHECK(a && s && m && o->nchannels == 3);
    for (int i = 0; i < 9 && a; i++)
        CHECK(isnan(a[i]));
    const double av[9] = {1.5, -2.25, 1.0 / 3.0, NAN, 5, 6, 7e-12, 8e20, -9};
    const double mv[9] = {100, 200, 300, 1000.5, NAN, 3, -24.125, 751.25, 77.75};
    for (int i = 0; i < 9; i++) {
        a[i] = av[i];
        m[i] = mv[i];
    }
    s[2 * 3 + 2] = 18.5; /* Vicon keeps the index in Z; only frame 193 has one */
    return o;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static void test_build_find(void)
{
    ofm_outputs *o = sample();
    ofm_error err;
    CHECK(ofm_outputs_find(o, "RTIBA") == &o->channels[0]);
    CHECK(ofm_outputs_find(o, "RD1M0")->kind == OFM_OUT_MARKER);
    CHECK(ofm_outputs_find(o, "rtiba") == NULL);
    CHECK(ofm_outputs_add(o, "RTIBA", OFM_OUT_ANGLE, &err) == NULL);
    CHECK(strstr(err.msg, "RTIBA") != NULL);
    CHECK(ofm_outputs_add(o, "bad name", OFM_OUT_ANGLE, &err) == NULL);
    CHECK(ofm_outputs_add(o, "X", (ofm_output_kind)9, &err) == NULL);
    CHECK(o->nchannels == 3);
    ofm_outputs_free(o);
    ofm_outputs_free(NULL);
}

static void test_csv(void)
{
    ofm_outputs *o = sample();
    char path[4200];
    snprintf(path, sizeof path, "%s/out.csv", test_tmpdir());
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_outputs_write_csv(o, path, &err) == 0, "%s", err.msg);
    const char *want =
        /* a scalar channel is one column, its name alone (docs/outputs.md) */
        "frame,RTIBA_X,RTIBA_Y,RTIBA_Z,LArchHeightIndex,RD1M0_X,RD1M0_Y,RD1M0_Z\n"
        "191,1.5,-2.25,0.333333333,,100,200,300\n"
        "192,,5,6,,1000.5,,3\n"
        "193,7e-12,8e+20,-9,18.5,-24.125,751.25,77.75\n";
    const char *got = slurp(path);
    CHECK(got != NULL);
    if (got)
        CHECK_MSG(strcmp(got, want) == 0, "csv:\n%s", got);
    char bad[4300];
    snprintf(bad, sizeof bad, "%s/missing/dir/out.csv", test_tmpdir());
    CHECK(ofm_outputs_write_csv(o, bad, &err) == OFM_EIO);
    CHECK(strstr(err.msg, "out.csv") != NULL);
    ofm_outputs_free(o);
}

static size_t count_list(const ofm_c3d *c, const char *name, const char *label)
{
    char buf[256];
    size_t hits = 0;
    for (size_t i = 0; ofm_c3d_param_string(c, "POINT", name, i, buf, sizeof buf) == 0; i++)
        hits += strcmp(buf, label) == 0;
    return hits;
}

static void test_to_c3d_synthetic(void)
{
    ofm_outputs *o = sample();
    ofm_c3d *c = ofm_c3d_new(5, 100.0, 190); /* frames 190-194 */
    ofm_error err;
    ofm_error_clear(&err);
    CHECK(ofm_c3d_add_point(c, "RHEE", "", &err) == 0);
    CHECK(ofm_c3d_add_point(c, "RTIBA", "old", &err) == 1);
    const char *u[] = {"m"};
    CHECK(ofm_c3d_set_strings(c, "POINT", "UNITS", 1, u, &err) == 0);
    const char *ang[] = {"LHipAngles", "RTIBA"};
    CHECK(ofm_c3d_set_strings(c, "POINT", "ANGLES", 2, ang, &err) == 0);
    const char *au[] = {"rad"}; /* existing units are kept */
    CHECK(ofm_c3d_set_strings(c, "POINT", "ANGLE_UNITS", 1, au, &err) == 0);
    for (size_t f = 0; f < 5; f++)
        ofm_c3d_sample(c, f, 1)[3] = 0.0f;

    CHECK_MSG(ofm_outputs_to_c3d(o, c, &err) == 0, "%s", err.msg);
    CHECK(c->npoints == 4); /* RTIBA replaced, two added */
    long ia = ofm_c3d_point_index(c, "RTIBA");
    long is = ofm_c3d_point_index(c, "LArchHeightIndex");
    long im = ofm_c3d_point_index(c, "RD1M0");
    CHECK(ia == 1 && is == 2 && im == 3);
    if (ia == 1 && is == 2 && im == 3) {
        float *s = ofm_c3d_sample(c, 0, 1); /* frame 190: not in outputs */
        CHECK(s[3] == -1.0f && s[0] == 0.0f);
        s = ofm_c3d_sample(c, 1, 1); /* frame 191 */
        CHECK(s[0] == 1.5f && s[1] == -2.25f && s[2] == (float)(1.0 / 3.0) && s[3] == 0.0f);
        s = ofm_c3d_sample(c, 2, 1); /* frame 192: X is NaN -> invalid */
        CHECK(s[3] == -1.0f && s[0] == 0 && s[1] == 0 && s[2] == 0);
        s = ofm_c3d_sample(c, 4, 1);
        CHECK(s[3] == -1.0f);
        s = ofm_c3d_sample(c, 3, 2); /* scalar in Z */
        CHECK(s[0] == 0 && s[1] == 0 && s[2] == 18.5f && s[3] == 0.0f);
        s = ofm_c3d_sample(c, 1, 2);
        CHECK(s[3] == -1.0f);
        s = ofm_c3d_sample(c, 2, 2);
        CHECK(s[3] == -1.0f);
        s = ofm_c3d_sample(c, 1, 3); /* marker, mm -> m */
        CHECK(s[0] == (float)0.1 && s[1] == (float)0.2 && s[2] == (float)0.3 && s[3] == 0);
        s = ofm_c3d_sample(c, 3, 3);
        CHECK(s[0] == (float)(-0.024125) && s[2] == (float)0.07775);
        s = ofm_c3d_sample(c, 2, 3);
        CHECK(s[3] == -1.0f);
    }
    CHECK(count_list(c, "ANGLES", "RTIBA") == 1);
    CHECK(count_list(c, "ANGLES", "LHipAngles") == 1);
    CHECK(count_list(c, "SCALARS", "LArchHeightIndex") == 1);
    CHECK(count_list(c, "MODELED_MARKERS", "RD1M0") == 1);
    char buf[64];
    CHECK(ofm_c3d_param_string(c, "POINT", "ANGLE_UNITS", 0, buf, sizeof buf) == 0 &&
          strcmp(buf, "rad") == 0);
    CHECK(ofm_c3d_param_string(c, "POINT", "MODELED_MARKER_UNITS", 0, buf, sizeof buf) == 0 &&
          strcmp(buf, "m") == 0);
    CHECK(ofm_c3d_param_string(c, "POINT", "SCALAR_UNITS", 0, buf, sizeof buf) == 0 &&
          strcmp(buf, "m") == 0);
    const ofm_c3d_param *tg = ofm_c3d_find_param(c, "POINT", "TYPE_GROUPS");
    CHECK(tg && tg->type == OFM_C3D_CHAR && tg->ndim == 3 && tg->dims[1] == 2 &&
          tg->dims[2] == 3);
    const char *pairs[] = {"ANGLES", "ANGLE", "SCALARS", "SCALAR", "MODELED_MARKERS",
                           "MODELED_MARKER"};
    for (size_t i = 0; i < 6; i++)
        CHECK(ofm_c3d_param_string(c, "POINT", "TYPE_GROUPS", i, buf, sizeof buf) == 0 &&
              strcmp(buf, pairs[i]) == 0);

    /* a second store replaces, it does not duplicate */
    o->channels[0].kind = OFM_OUT_SCALAR; /* and a channel may change list */
    for (int f = 0; f < 3; f++)
        o->channels[0].xyz[f * 3 + 1] = o->channels[0].xyz[f * 3 + 2] = 0.0;
    CHECK(ofm_outputs_to_c3d(o, c, &err) == 0);
    CHECK(c->npoints == 4);
    if (ia == 1) {
        /* a scalar with its value in X (model.h) goes to Z as in Vicon's:
         * RTIBA's X holds 1.5 (191), NaN (192), 7e-12 (193) */
        float *s = ofm_c3d_sample(c, 1, 1);
        CHECK(s[0] == 0 && s[1] == 0 && s[2] == 1.5f && s[3] == 0.0f);
        s = ofm_c3d_sample(c, 2, 1);
        CHECK(s[3] == -1.0f);
        s = ofm_c3d_sample(c, 3, 1);
        CHECK(s[2] == 7e-12f && s[3] == 0.0f);
    }
    CHECK(count_list(c, "ANGLES", "RTIBA") == 0);
    CHECK(count_list(c, "SCALARS", "RTIBA") == 1);
    CHECK(count_list(c, "SCALARS", "LArchHeightIndex") == 1);
    CHECK(count_list(c, "MODELED_MARKERS", "RD1M0") == 1);
    tg = ofm_c3d_find_param(c, "POINT", "TYPE_GROUPS");
    CHECK(tg && tg->dims[2] == 3);

    /* survives a write and a read */
    void *mem = NULL;
    size_t len = 0;
    CHECK_MSG(ofm_c3d_write_mem(c, &mem, &len, &err) == 0, "%s", err.msg);
    ofm_c3d *r = NULL;
    if (mem)
        CHECK_MSG(ofm_c3d_read_mem(mem, len, "mem", &r, &err) == 0, "%s", err.msg);
    if (r) {
        CHECK(r->npoints == 4 && ofm_c3d_point_index(r, "RD1M0") == 3);
        CHECK(count_list(r, "MODELED_MARKERS", "RD1M0") == 1);
        CHECK(ofm_c3d_sample(r, 1, 3)[0] == (float)0.1);
        CHECK(ofm_c3d_sample(r, 2, 3)[3] < 0);
        ofm_c3d_free(r);
    }
    free(mem);

    /* a different frame rate is refused */
    o->rate = 120.0;
    CHECK(ofm_outputs_to_c3d(o, c, &err) == OFM_EUSAGE);
    CHECK(strstr(err.msg, "120 Hz") != NULL);
    o->rate = 100.0;
    /* outputs outside the file's frames are refused */
    o->first_frame = 193;
    CHECK(ofm_outputs_to_c3d(o, c, &err) == OFM_EUSAGE);
    CHECK(strstr(err.msg, "193-195") != NULL);
    ofm_c3d_free(c);
    ofm_outputs_free(o);
}

/* Rebuild Vicon's own output channels on the raw walking trial: every
 * sample, list and TYPE_GROUPS entry must come out as in Vicon's file. */
static void test_like_vicon(void)
{
    const char *pp = test_shared_path("data/openofm/Default/dynamic_processed.c3d");
    if (!pp) {
        fprintf(stderr, "no shared data: skipping the Vicon layout part\n");
        return;
    }
    char proc_path[4096], raw_path[4096];
    snprintf(proc_path, sizeof proc_path, "%s", pp);
    snprintf(raw_path, sizeof raw_path, "%s",
             test_shared_path("data/openofm/Default/dynamic.c3d"));
    ofm_c3d *proc = NULL, *raw = NULL;
    ofm_error err;
    if (ofm_c3d_read(proc_path, &proc, &err) || ofm_c3d_read(raw_path, &raw, &err)) {
        CHECK_MSG(0, "%s", err.msg);
        ofm_c3d_free(proc);
        return;
    }
    ofm_outputs *o = ofm_outputs_new(proc->nframes, proc->point_rate,
                                     proc->first_frame, OFM_V1_0);
    static const char *const lists[] = {"ANGLES", "SCALARS", "MODELED_MARKERS"};
    char name[256];
    for (int k = 0; k < 3; k++)
        for (size_t i = 0; ofm_c3d_param_string(proc, "POINT", lists[k], i, name,
                                                sizeof name) == 0; i++) {
            long p = ofm_c3d_point_index(proc, name);
            if (p < 0 || ofm_outputs_find(o, name))
                continue;
            double *d = ofm_outputs_add(o, name, (ofm_output_kind)(k + 1), &err);
            CHECK_MSG(d != NULL, "%s: %s", name, err.msg);
            for (size_t f = 0; d && f < proc->nframes; f++) {
                const float *s = ofm_c3d_sample(proc, f, (size_t)p);
                for (int a = 0; a < 3; a++)
                    d[f * 3 + a] = s[3] < 0 ? NAN : s[a];
            }
        }
    CHECK(o->nchannels >= 70);
    CHECK_MSG(ofm_outputs_to_c3d(o, raw, &err) == 0, "%s", err.msg);
    size_t diffs = 0;
    for (size_t i = 0; i < o->nchannels; i++) {
        long a = ofm_c3d_point_index(proc, o->channels[i].name);
        long b = ofm_c3d_point_index(raw, o->channels[i].name);
        CHECK(b >= 0);
        for (size_t f = 0; b >= 0 && f < raw->nframes; f++) {
            const float *x = ofm_c3d_sample(proc, f, (size_t)a);
            const float *y = ofm_c3d_sample(raw, f, (size_t)b);
            if (x[3] < 0 ? !(y[3] < 0) : memcmp(x, y, 4 * sizeof(float)) != 0)
                diffs++;
        }
    }
    CHECK_MSG(diffs == 0, "%zu samples differ from Vicon's", diffs);
    for (int k = 0; k < 3; k++) {
        char a[256], b[256];
        size_t i = 0;
        for (; ofm_c3d_param_string(proc, "POINT", lists[k], i, a, sizeof a) == 0; i++) {
            int ok = ofm_c3d_param_string(raw, "POINT", lists[k], i, b, sizeof b) == 0 &&
                     strcmp(a, b) == 0;
            CHECK_MSG(ok, "%s[%zu] %s", lists[k], i, a);
        }
        CHECK(ofm_c3d_param_string(raw, "POINT", lists[k], i, b, sizeof b) != 0);
    }
    char b[64];
    const char *want[] = {"ANGLES", "ANGLE", "SCALARS", "SCALAR", "MODELED_MARKERS",
                          "MODELED_MARKER"};
    for (size_t i = 0; i < 6; i++)
        CHECK(ofm_c3d_param_string(raw, "POINT", "TYPE_GROUPS", i, b, sizeof b) == 0 &&
              strcmp(b, want[i]) == 0);
    CHECK(ofm_c3d_param_string(raw, "POINT", "ANGLE_UNITS", 0, b, sizeof b) == 0 &&
          strcmp(b, "deg") == 0);
    CHECK(ofm_c3d_param_string(raw, "POINT", "MODELED_MARKER_UNITS", 0, b, sizeof b) == 0 &&
          strcmp(b, "mm") == 0);
    ofm_outputs_free(o);
    ofm_c3d_free(proc);
    ofm_c3d_free(raw);
}

int main(void)
{
    test_build_find();
    test_csv();
    test_to_c3d_synthetic();
    test_like_vicon();
    return test_finish();
}
