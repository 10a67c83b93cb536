/* test_calib_io.c — calibration file and C3D PROCESSING round trips. */
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static ofm_calib *sample_calib(void)
{
    ofm_calib *cal = ofm_calib_new();
    ofm_error err;
    CHECK(cal != NULL);
    cal->version = OFM_V1_1;
    cal->foot_length[0] = 215.35565185546875 + 1.0 / 3.0;
    cal->foot_length[1] = 0.1;
    CHECK(ofm_settings_set(&cal->settings, "MarkerDiameter", "8", &err) == 0);
    CHECK(ofm_settings_set(&cal->settings, "InterAsisDistance", "268.359", &err) == 0);
    CHECK(ofm_settings_set(&cal->settings, "RHindFootFlat", "true", &err) == 0);
    CHECK(ofm_settings_set(&cal->settings, "LUseFloorFF", "0", &err) == 0);
    CHECK(ofm_settings_set(&cal->settings, "RAsisTrocDist", "-35.68", &err) == 0);
    CHECK(ofm_settings_set(&cal->settings, "version", "1.1", &err) == 0);
    CHECK(ofm_settings_set(&cal->settings, "Replace4", "0", &err) == 0);
    CHECK(ofm_calib_set_value(cal, "RStaticPlantFlex", 0.32539212703704834, &err) == 0);
    CHECK(ofm_calib_set_value(cal, "LStaticRotOff", -1e-300, &err) == 0);
    CHECK(ofm_calib_set_value(cal, "Tiny", 4.9406564584124654e-324, &err) == 0);
    const double a[3] = {-2.143496036529541, -41.55365753173828, 1.0 / 7.0};
    /* extremes a calibration may hold: 10 m (the bound), -0, subnormals */
    const double b[3] = {9999.999999999998, -0.0, 3.141592653589793};
    const double c[3] = {-1.0907454358285949e-16, 2.0, -10000.0};
    CHECK(ofm_calib_set_point(cal, OFM_RIGHT, "D1M0", "Forefoot", a, &err) == 0);
    CHECK(ofm_calib_set_point(cal, OFM_LEFT, "HFplantar", "Hindfoot", b, &err) == 0);
    CHECK(ofm_calib_set_point(cal, OFM_LEFT, "D5M0", "", c, &err) == 0);
    return cal;
}

static void test_helpers(void)
{
    ofm_calib *cal = ofm_calib_new();
    ofm_error err;
    CHECK(cal->version == OFM_V1_0 && cal->npoints == 0 && cal->nvalues == 0);
    CHECK(isnan(cal->foot_length[0]) && isnan(cal->settings.marker_diameter));
    const double p[3] = {1, 2, 3}, q[3] = {4, 5, 6};
    CHECK(ofm_calib_set_point(cal, OFM_RIGHT, "MMA", "Tibia", p, &err) == 0);
    CHECK(cal->side_present[1] == 1 && cal->side_present[0] == 0);
    CHECK(ofm_calib_set_point(cal, OFM_RIGHT, "MMA", "Tibia", q, &err) == 0);
    CHECK(cal->npoints == 1); /* replaced, not added */
    const ofm_local_point *lp = ofm_calib_point(cal, OFM_RIGHT, "MMA");
    CHECK(lp && lp->xyz[2] == 6 && strcmp(lp->segment, "Tibia") == 0);
    CHECK(ofm_calib_point(cal, OFM_LEFT, "MMA") == NULL);
    CHECK(ofm_calib_point(cal, OFM_RIGHT, "mma") == lp); /* case-insensitive */
    CHECK(ofm_calib_set_point(cal, 2, "MMA", "Tibia", p, &err) == OFM_EUSAGE);
    CHECK(ofm_calib_set_point(cal, 0, "has space", "Tibia", p, &err) == OFM_EUSAGE);
    CHECK(ofm_calib_set_point(cal, 0, "", "Tibia", p, &err) == OFM_EUSAGE);
    CHECK(ofm_calib_set_point(cal, 0, "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789", "T",
                              p, &err) == OFM_EUSAGE);
    double v = 0;
    CHECK(ofm_calib_value_get(cal, "X", &v) == -1);
    CHECK(ofm_calib_set_value(cal, "X", 1.5, &err) == 0);
    CHECK(ofm_calib_set_value(cal, "X", 2.5, &err) == 0);
    CHECK(cal->nvalues == 1);
    CHECK(ofm_calib_value_get(cal, "X", &v) == 0 && v == 2.5);
    CHECK(ofm_calib_set_value(cal, "a=b", 1, &err) == OFM_EUSAGE);
    ofm_calib_free(cal);
    ofm_calib_free(NULL);
}

static void test_file_round_trip(void)
{
    ofm_calib *cal = sample_calib();
    char path[4200];
    snprintf(path, sizeof path, "%s/subject.calib", test_tmpdir());
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_calib_write(cal, path, &err) == 0, "%s", err.msg);
    char tmp[4300];
    snprintf(tmp, sizeof tmp, "%s.tmp0", path);
    FILE *t = fopen(tmp, "rb");
    CHECK(t == NULL); /* the temporary file is gone */
    if (t)
        fclose(t);

    ofm_calib *back = NULL;
    CHECK_MSG(ofm_calib_read(path, &back, &err) == 0, "%s", err.msg);
    if (!back) {
        ofm_calib_free(cal);
        return;
    }
    CHECK(back->version == OFM_V1_1);
    CHECK(back->side_present[0] == 1 && back->side_present[1] == 1);
    CHECK(same_bits(back->foot_length[0], cal->foot_length[0]));
    CHECK(same_bits(back->foot_length[1], cal->foot_length[1]));
    CHECK(back->settings.marker_diameter == 8.0);
    CHECK(same_bits(back->settings.inter_asis_distance, 268.359));
    CHECK(back->settings.hindfoot_flat[1] == 1 && back->settings.hindfoot_flat[0] == -1);
    CHECK(back->settings.use_floor_ff[0] == 0);
    CHECK(back->settings.asis_troch_distance[1] == -35.68);
    CHECK(back->settings.version == OFM_V1_1 && back->settings.replace4 == 0);
    CHECK(isnan(back->settings.knee_width[0]));
    CHECK(back->nvalues == cal->nvalues && back->npoints == cal->npoints);
    for (size_t i = 0; i < cal->nvalues && i < back->nvalues; i++) {
        CHECK(strcmp(back->values[i].name, cal->values[i].name) == 0);
        CHECK_MSG(same_bits(back->values[i].value, cal->values[i].value),
                  "value %s", cal->values[i].name);
    }
    for (size_t i = 0; i < cal->npoints && i < back->npoints; i++) {
        const ofm_local_point *a = &cal->points[i], *b = &back->points[i];
        CHECK(strcmp(a->name, b->name) == 0 && a->side == b->side);
        CHECK(strcmp(a->segment, b->segment) == 0);
        for (int k = 0; k < 3; k++)
            CHECK_MSG(same_bits(a->xyz[k], b->xyz[k]), "point %s[%d]", a->name, k);
    }
    /* a second write of what was read gives the same bytes */
    char path2[4200];
    snprintf(path2, sizeof path2, "%s/again.calib", test_tmpdir());
    CHECK(ofm_calib_write(back, path2, &err) == 0);
    FILE *f1 = fopen(path, "rb"), *f2 = fopen(path2, "rb");
    static char b1[65536], b2[65536];
    size_t n1 = f1 ? fread(b1, 1, sizeof b1, f1) : 0;
    size_t n2 = f2 ? fread(b2, 1, sizeof b2, f2) : 1;
    CHECK(n1 > 0 && n1 == n2 && memcmp(b1, b2, n1) == 0);
    CHECK(strncmp(b1, "# openofm calibration v1\n", 25) == 0);
    CHECK(strstr(b1, "\npoint R D1M0 Forefoot = ") != NULL);
    CHECK(strstr(b1, "\npoint L D5M0 - = ") != NULL);
    CHECK(strstr(b1, "\nsettings.MarkerDiameter = 8\n") != NULL);
    if (f1)
        fclose(f1);
    if (f2)
        fclose(f2);
    /* the text in memory is the file's bytes, and parses back to them */
    char *text = NULL;
    size_t len = 0;
    CHECK_MSG(ofm_calib_format(cal, &text, &len, &err) == 0, "%s", err.msg);
    CHECK(text && len == n1 && strlen(text) == len && memcmp(text, b1, n1) == 0);
    ofm_calib *mem = NULL;
    CHECK(text && ofm_calib_parse(text, len, "mem", &mem, &err) == 0);
    char *again = NULL;
    CHECK(mem && ofm_calib_format(mem, &again, NULL, &err) == 0);
    CHECK(again && strcmp(again, text) == 0);
    free(again);
    free(text);
    ofm_calib_free(mem);
    CHECK(ofm_calib_format(NULL, &text, &len, &err) == OFM_EUSAGE);
    ofm_calib_free(back);
    ofm_calib_free(cal);

    CHECK(ofm_calib_write(NULL, path, &err) != 0);
    char nodir[4300];
    snprintf(nodir, sizeof nodir, "%s/no/such/dir/x.calib", test_tmpdir());
    cal = ofm_calib_new();
    CHECK(ofm_calib_write(cal, nodir, &err) == OFM_EIO);
    CHECK(strstr(err.msg, "x.calib") != NULL);
    ofm_calib_free(cal);
}

static void expect_bad(const char *text, const char *needle)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/bad.calib", test_tmpdir());
    FILE *f = fopen(path, "wb");
    fputs(text, f);
    fclose(f);
    ofm_calib *cal = (ofm_calib *)1;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_calib_read(path, &cal, &err);
    CHECK_MSG(rc == OFM_EFORMAT, "rc %d for %s", rc, text);
    CHECK(cal == NULL);
    CHECK_MSG(strstr(err.msg, needle) != NULL, "'%s' not in '%s'", needle, err.msg);
    CHECK(strstr(err.msg, "bad.calib") != NULL);
}

static void test_malformed(void)
{
    const char *H = "# openofm calibration v1\n";
    char buf[1024];
#define BAD(body, needle) \
    (snprintf(buf, sizeof buf, "%s%s", H, body), expect_bad(buf, needle))
    expect_bad("", "empty");
    expect_bad("hello\n", "bad.calib:1: not an openofm calibration");
    expect_bad("# openofm calibration v7\n", "bad.calib:1: unsupported");
    BAD("version = 1.0\nfoo = 1\n", "bad.calib:3: unknown key 'foo'");
    BAD("\n# comment\nversion = 2.0\n", "bad.calib:4: version");
    BAD("version 1.0\n", "bad.calib:2: expected 'key = value'");
    BAD("point R D1M0 Forefoot = 1 2\n", "bad.calib:2: point R D1M0");
    BAD("point R D1M0 Forefoot = 1 2 3 4\n", "bad.calib:2:");
    BAD("point X D1M0 Forefoot = 1 2 3\n", "bad.calib:2:");
    BAD("point R D1M0 = 1 2 3\n", "bad.calib:2:");
    BAD("point R D1M0 A = 1 2 3\npoint R D1M0 A = 1 2 3\n", "bad.calib:3: point R D1M0 appears twice");
    BAD("value.X = abc\n", "bad.calib:2: value.X");
    BAD("value.X = 1.5e\n", "bad.calib:2:");
    BAD("settings.MarkerDiametr = 8\n", "bad.calib:2: unknown setting 'MarkerDiametr'");
    BAD("settings.RHindFootFlat = 7\n", "bad.calib:2: RHindFootFlat");
    BAD("foot_length.M = 200\n", "bad.calib:2:");
    BAD("side_present.L = yes\n", "bad.calib:2:");
    /* points the model cannot use: NaN, infinite, beyond 10 m */
    BAD("version = 1.0\npoint R D1M0 Forefoot = nan 2 3\n",
        "bad.calib:3: point R D1M0 is (nan 2 3): coordinates must be finite");
    BAD("point L HFplantar Hindfoot = 1 -inf 3\n",
        "bad.calib:2: point L HFplantar is (1 -inf 3)");
    BAD("point L MMA Tibia = 1 2 INF\n", "bad.calib:2: point L MMA");
    BAD("point L MMA Tibia = 10000.001 2 3\n",
        "bad.calib:2: point L MMA is (10000.001 2 3): coordinates must be "
        "finite and within 10 m");
    BAD("point R PCA Hindfoot = 1 -1e300 3\n", "bad.calib:2: point R PCA");
    BAD("foot_length.L = nan\n", "bad.calib:2: foot_length.L is nan");
    BAD("foot_length.R = 0\n", "bad.calib:2: foot_length.R is 0");
    BAD("foot_length.R = 20000\n", "bad.calib:2: foot_length.R is 20000");
    BAD("value.RStaticPlantFlex = inf\n", "bad.calib:2: value.RStaticPlantFlex");
    /* a value named as the foot length is stored as PROCESSING:LFootLength
     * too, so it meets the foot-length check here, not when a C3D holding
     * it is read back (found by fuzz_model_text) */
    BAD("foot_length.L = 215\nvalue.LFootLength = 21555653.9\n",
        "bad.calib:3: value.LFootLength is 21555653.9: a foot length");
#undef BAD
    ofm_calib *cal = NULL;
    ofm_error err;
    CHECK(ofm_calib_read("/nonexistent/dir/x.calib", &cal, &err) == OFM_EIO);
    CHECK(cal == NULL && strstr(err.msg, "/nonexistent/dir/x.calib"));
}

static void test_c3d_round_trip(void)
{
    ofm_calib *cal = sample_calib();
    ofm_c3d *c = ofm_c3d_new(2, 100.0, 1);
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_calib_to_c3d(cal, c, &err) == 0, "%s", err.msg);
    double v;
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "%RD1M0X", 0, &v) == 0 &&
          v == (float)-2.143496036529541);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "%LHFplantarZ", 0, &v) == 0 &&
          v == (float)3.141592653589793);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "RStaticPlantFlex", 0, &v) == 0 &&
          v == (float)0.32539212703704834);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "RFootLength", 0, &v) == 0 &&
          v == (float)0.1);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "MarkerDiameter", 0, &v) == 0 && v == 8);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "RHindFootFlat", 0, &v) == 0 && v == 1);
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "RAsisTrocanterDistance", 0, &v) == 0);
    CHECK(ofm_c3d_find_param(c, "PROCESSING", "RAsisTrocDist") == NULL);
    const ofm_c3d_param *p = ofm_c3d_find_param(c, "PROCESSING", "%RD1M0Y");
    CHECK(p && p->type == OFM_C3D_FLOAT && p->ndim == 1 && p->dims[0] == 1);

    ofm_calib *back = NULL;
    CHECK_MSG(ofm_calib_from_c3d(c, "mem.c3d", &back, &err) == 0, "%s", err.msg);
    if (back) {
        CHECK(back->version == OFM_V1_1 && back->settings.version == OFM_V1_1);
        CHECK(back->settings.replace4 == 0 && back->settings.single_tibia == -1);
        CHECK(back->settings.marker_diameter == 8 && back->settings.hindfoot_flat[1] == 1);
        CHECK(back->settings.asis_troch_distance[1] == (float)-35.68);
        CHECK(back->npoints == 3);
        CHECK(back->side_present[0] && back->side_present[1]);
        CHECK(back->foot_length[1] == (float)0.1);
        /* a NaN or absurd point in PROCESSING is refused, naming it */
        ofm_calib *bad = NULL;
        CHECK(ofm_c3d_set_float(c, "PROCESSING", "%RD1M0Y", NAN, &err) == 0);
        CHECK(ofm_calib_from_c3d(c, "mem.c3d", &bad, &err) == OFM_EFORMAT &&
              bad == NULL && strstr(err.msg, "mem.c3d: PROCESSING:%RD1M0X/Y/Z"));
        CHECK(ofm_c3d_set_float(c, "PROCESSING", "%RD1M0Y", 2e4, &err) == 0);
        CHECK(ofm_calib_from_c3d(c, "mem.c3d", &bad, &err) == OFM_EFORMAT &&
              strstr(err.msg, "within 10 m"));
        CHECK(ofm_c3d_set_float(c, "PROCESSING", "%RD1M0Y", 1, &err) == 0);
        CHECK(ofm_c3d_set_float(c, "PROCESSING", "LFootLength", -5, &err) == 0);
        CHECK(ofm_calib_from_c3d(c, "mem.c3d", &bad, &err) == OFM_EFORMAT &&
              strstr(err.msg, "mem.c3d: PROCESSING:LFootLength is -5"));
        CHECK(ofm_c3d_set_float(c, "PROCESSING", "LFootLength", 200, &err) == 0);
        CHECK_MSG(ofm_calib_from_c3d(c, "mem.c3d", &bad, &err) == OFM_OK,
                  "%s", err.msg);
        ofm_calib_free(bad);
        for (size_t i = 0; i < cal->npoints; i++) {
            const ofm_local_point *a = &cal->points[i];
            const ofm_local_point *b = ofm_calib_point(back, a->side, a->name);
            CHECK_MSG(b != NULL, "point %s", a->name);
            if (!b)
                continue;
            for (int k = 0; k < 3; k++)
                CHECK(b->xyz[k] == (double)(float)a->xyz[k] ||
                      (isinf((float)a->xyz[k]) && isinf(b->xyz[k])));
        }
        const ofm_local_point *d = ofm_calib_point(back, OFM_RIGHT, "D1M0");
        CHECK(d && strcmp(d->segment, "Forefoot") == 0);
        const ofm_local_point *h = ofm_calib_point(back, OFM_LEFT, "HFplantar");
        CHECK(h && strcmp(h->segment, "Hindfoot") == 0);
        CHECK(ofm_calib_value_get(back, "RStaticPlantFlex", &v) == 0 &&
              v == (float)0.32539212703704834);
        CHECK(ofm_calib_value_get(back, "LStaticRotOff", &v) == 0 && v == 0.0 &&
              signbit(v)); /* -1e-300 underflows to -0 in a float */
        ofm_calib_free(back);
    }
    /* no %-parameters: no calibration */
    ofm_c3d *empty = ofm_c3d_new(1, 100.0, 1);
    ofm_c3d_set_float(empty, "PROCESSING", "MarkerDiameter", 8, &err);
    back = (ofm_calib *)1;
    CHECK(ofm_calib_from_c3d(empty, "raw.c3d", &back, &err) == OFM_EMODEL);
    CHECK(back == NULL && strstr(err.msg, "raw.c3d") != NULL);
    /* an incomplete triple is an error naming the parameter */
    ofm_c3d_set_float(empty, "PROCESSING", "%RMMAX", 1, &err);
    ofm_c3d_set_float(empty, "PROCESSING", "%RMMAY", 2, &err);
    CHECK(ofm_calib_from_c3d(empty, "raw.c3d", &back, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "%RMMAZ") != NULL);
    ofm_c3d_free(empty);
    ofm_c3d_free(c);
    ofm_calib_free(cal);
}

/* Vicon's own calibration: values checked against the file's parameter
 * section decoded independently (a Python struct dump). */
static void test_vicon_static(void)
{
    const char *p = test_shared_path("data/openofm/Default/static_processed.c3d");
    if (!p) {
        fprintf(stderr, "no shared data: skipping the Vicon calibration part\n");
        return;
    }
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(p, &c, &err) != 0) {
        CHECK_MSG(0, "%s", err.msg);
        return;
    }
    ofm_calib *cal = NULL;
    CHECK_MSG(ofm_calib_from_c3d(c, p, &cal, &err) == 0, "%s", err.msg);
    if (cal) {
        CHECK(cal->npoints == 18); /* 9 points per side */
        CHECK(cal->version == OFM_V1_0);
        CHECK(cal->side_present[0] && cal->side_present[1]);
        const ofm_local_point *d = ofm_calib_point(cal, OFM_RIGHT, "D1M0");
        CHECK(d && d->xyz[0] == (float)-2.143496036529541 &&
              d->xyz[1] == (float)-41.55365753173828 &&
              d->xyz[2] == (float)48.168888092041016);
        const ofm_local_point *m = ofm_calib_point(cal, OFM_LEFT, "MMA");
        CHECK(m && m->xyz[2] == (float)76.64869689941406 &&
              strcmp(m->segment, "Tibia") == 0);
        CHECK(ofm_calib_point(cal, OFM_LEFT, "P1Mlat") != NULL);
        CHECK(cal->foot_length[0] == (float)215.35565185546875);
        CHECK(cal->foot_length[1] == (float)214.1892547607422);
        double v;
        CHECK(ofm_calib_value_get(cal, "LStaticPlantFlex", &v) == 0 &&
              v == (float)0.31928780674934387);
        CHECK(cal->settings.marker_diameter == 8);
        CHECK_NEAR(cal->settings.inter_asis_distance, 268.359, 1e-3);
        ofm_calib_free(cal);
    }
    ofm_c3d_free(c);
}

static void test_parse_memory(void)
{
    /* no trailing newline, CRLF line ends, blanks around '=' */
    const char text[] = "# openofm calibration v1\r\nversion=1.1\r\n"
                        "  value.X   =  2.5  \r\npoint L MMA Tibia = 1 2 3";
    ofm_calib *cal = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_calib_parse(text, sizeof text - 1, "mem", &cal, &err) == 0, "%s", err.msg);
    double v;
    CHECK(cal && cal->version == OFM_V1_1);
    CHECK(cal && ofm_calib_value_get(cal, "X", &v) == 0 && v == 2.5);
    CHECK(cal && ofm_calib_point(cal, OFM_LEFT, "MMA") &&
          ofm_calib_point(cal, OFM_LEFT, "MMA")->xyz[2] == 3.0);
    /* a value named like our reserved C3D parameters cannot go to a C3D */
    ofm_c3d *c = ofm_c3d_new(1, 100.0, 1);
    CHECK(ofm_calib_set_value(cal, "OFMVersion", 5, &err) == 0);
    CHECK(ofm_calib_to_c3d(cal, c, &err) == OFM_EUSAGE);
    CHECK(strstr(err.msg, "OFMVersion") != NULL);
    ofm_c3d_free(c);
    ofm_calib_free(cal);
    const char nul[] = "# openofm calibration v1\nvalue.X = 1\0\n";
    CHECK(ofm_calib_parse(nul, sizeof nul - 1, "mem", &cal, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "mem:2:") != NULL);
}

/* ofm_calib_read sizes its buffer from the file: a file past the first
 * buffer sizes (comment lines making it ~200 kB) reads like the short one,
 * and one byte over 16 MiB is refused with the reason. */
static void test_file_sizes(void)
{
    ofm_calib *cal = sample_calib();
    char path[4200];
    snprintf(path, sizeof path, "%s/long.calib", test_tmpdir());
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_calib_write(cal, path, &err) == 0, "%s", err.msg);
    FILE *f = fopen(path, "ab");
    CHECK(f != NULL);
    if (!f) {
        ofm_calib_free(cal);
        return;
    }
    for (int i = 0; i < 5000; i++)
        fprintf(f, "# padding line %d of a long calibration file\n", i);
    fprintf(f, "value.LateFootValue = 12.5\n"); /* past every boundary */
    fclose(f);
    ofm_calib *back = NULL;
    CHECK_MSG(ofm_calib_read(path, &back, &err) == 0, "%s", err.msg);
    if (back) {
        CHECK(same_bits(back->foot_length[0], cal->foot_length[0]));
        CHECK(same_bits(back->foot_length[1], cal->foot_length[1]));
        int found = 0;
        for (size_t i = 0; i < back->nvalues; i++)
            if (strcmp(back->values[i].name, "LateFootValue") == 0)
                found = back->values[i].value == 12.5;
        CHECK_MSG(found, "the value at the end of a 200 kB file was read");
        ofm_calib_free(back);
    }

    f = fopen(path, "ab");
    CHECK(f != NULL);
    if (f) {
        static char block[65536];
        memset(block, '#', sizeof block);
        for (int i = 0; i < 16 * 16; i++)
            fwrite(block, 1, sizeof block, f); /* now > 16 MiB */
        fclose(f);
        back = NULL;
        CHECK(ofm_calib_read(path, &back, &err) == OFM_EFORMAT);
        CHECK_MSG(strstr(err.msg, "larger than 16 MiB") && strstr(err.msg, path),
                  "%s", err.msg);
        CHECK(back == NULL);
    }
    remove(path);
    ofm_calib_free(cal);
}

int main(void)
{
    test_parse_memory();
    test_helpers();
    test_file_round_trip();
    test_file_sizes();
    test_malformed();
    test_c3d_round_trip();
    test_vicon_static();
    return test_finish();
}
