/* test_settings.c — settings.yml subset, overrides, merge order, C3D. */
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *write_file(const char *name, const char *text)
{
    static char path[4096];
    snprintf(path, sizeof path, "%s/%s", test_tmpdir(), name);
    FILE *f = fopen(path, "wb");
    if (!f)
        return NULL;
    fputs(text, f);
    fclose(f);
    return path;
}

static void test_init(void)
{
    ofm_settings s;
    ofm_settings_init(&s);
    CHECK(isnan(s.marker_diameter));
    CHECK(isnan(s.leg_length[0]) && isnan(s.leg_length[1]));
    CHECK(isnan(s.xray_offset[1]));
    CHECK(s.hindfoot_flat[0] == -1 && s.hindfoot_flat[1] == -1);
    CHECK(s.travel_direction_x == -1);
    CHECK(s.version == 0);
    CHECK(s.replace4 == -1 && s.single_tibia == -1);
    CHECK(s.new_hindfoot_flat == -1 && s.new_hallux == -1);
    double v;
    CHECK(ofm_settings_get(&s, "MarkerDiameter", &v) == -1);
}

static void test_load_placeholder_layout(void)
{
    const char *p = write_file("settings.yml",
        "# settings to run a subject\n"
        "\n"
        "nexus: False\n"
        "\n"
        "subject_params:\n"
        "  MarkerDiameter: 10        # mm\n"
        "  InterAsisDistance: 200.5  # mm\n"
        "  RLegLength: 1000          # mm\n"
        "  lkneewidth: 50            # case does not matter\n"
        "  RThighRotation: -2.5      # deg\n"
        "  LAsisTrocanterDistance: 70\n"
        "\n"
        "processing:\n"
        "  LHindFootFlat: False\n"
        "  RHindFootFlat: true\n"
        "  LUseFloorFF: yes\n"
        "  RUseFloorFF: 0\n"
        "  TravelDirectionX: 1\n"
        "  Replace4: no\n"
        "  NewHallux: \"True\"\n"
        "version: 1.1\n");
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_settings_load(p, &s, &err);
    CHECK_MSG(rc == 0, "load: %s", err.msg);
    CHECK(s.marker_diameter == 10.0);
    CHECK(s.inter_asis_distance == 200.5);
    CHECK(s.leg_length[1] == 1000.0 && isnan(s.leg_length[0]));
    CHECK(s.knee_width[0] == 50.0 && isnan(s.knee_width[1]));
    CHECK(s.thigh_rotation[1] == -2.5);
    CHECK(s.asis_troch_distance[0] == 70.0);
    CHECK(s.hindfoot_flat[0] == 0 && s.hindfoot_flat[1] == 1);
    CHECK(s.use_floor_ff[0] == 1 && s.use_floor_ff[1] == 0);
    CHECK(s.travel_direction_x == 1);
    CHECK(s.replace4 == 0 && s.new_hallux == 1 && s.single_tibia == -1);
    CHECK(s.version == OFM_V1_1);
    CHECK(isnan(s.ankle_width[0]));
}

/* Each bad file must fail with its line number and the key in the message. */
static void expect_error(const char *text, const char *needle1,
                         const char *needle2)
{
    const char *p = write_file("bad.yml", text);
    ofm_settings s;
    ofm_settings_init(&s);
    s.marker_diameter = 14;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_settings_load(p, &s, &err);
    CHECK_MSG(rc == OFM_EFORMAT, "rc %d for: %s", rc, text);
    CHECK_MSG(strstr(err.msg, needle1) != NULL, "'%s' not in '%s'", needle1,
              err.msg);
    if (needle2)
        CHECK_MSG(strstr(err.msg, needle2) != NULL, "'%s' not in '%s'",
                  needle2, err.msg);
    CHECK(strstr(err.msg, "bad.yml") != NULL);
    CHECK(s.marker_diameter == 14); /* unchanged on error */
}

static void test_load_errors(void)
{
    expect_error("subject_params:\n  MarkerDiameter: 8\n\n# c\n"
                 "  InterAsisDistance: 2\n  MarkerDiametr: 10\n",
                 "bad.yml:6: unknown subject value 'MarkerDiametr'",
                 "did you mean 'MarkerDiameter'");
    expect_error("processing:\n  RHindFootFlat: maybe\n", "bad.yml:2:",
                 "RHindFootFlat");
    expect_error("subject_params:\n  MarkerDiameter: 8mm\n", "bad.yml:2:",
                 "not a number");
    expect_error("subject_params:\n  MarkerDiameter: 8\n  MarkerDiameter: 9\n",
                 "bad.yml:3:", "set twice");
    expect_error("subject_params:\n\tMarkerDiameter: 8\n", "bad.yml:2:", "tab");
    expect_error("subject_params:\n  MarkerDiameter: 8\n    Extra: 1\n",
                 "bad.yml:3:", "nested");
    expect_error("subject_params:\n  - 8\n", "bad.yml:2:", "unsupported");
    expect_error("version: 2.0\n", "bad.yml:1:", "version");
    expect_error("weird:\n  a: 1\n", "bad.yml:1:", "unknown section 'weird'");
    expect_error("MarkerDiameter 8\n", "bad.yml:1:", "key: value");
    expect_error("subject_params:\n  MarkerDiameter: '8\n", "bad.yml:2:",
                 "quote");
    expect_error("processing:\n  Rhindfootflaat: 1\n", "bad.yml:2:",
                 "unknown processing option 'Rhindfootflaat'");

    ofm_settings s;
    ofm_settings_init(&s);
    ofm_error err;
    char missing[4200];
    snprintf(missing, sizeof missing, "%s/does-not-exist.yml", test_tmpdir());
    CHECK(ofm_settings_load(missing, &s, &err) == OFM_EIO);
    CHECK(strstr(err.msg, "does-not-exist.yml") != NULL);
}

static void test_flat_and_quoted(void)
{
    /* openOFM's older subject_measurements.yml is a flat mapping */
    const char *p = write_file("flat.yml",
        "---\nMarkerDiameter: '12.5'   # quoted\nRAnkleWidth: 70\n"
        "nexus:\n  whatever: 1\nLXRayOffset:   # null: stays unset\n");
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_settings_load(p, &s, &err) == 0, "%s", err.msg);
    CHECK(s.marker_diameter == 12.5);
    CHECK(s.ankle_width[1] == 70.0);
    CHECK(isnan(s.xray_offset[0]));
}

static void test_crlf_bom_memory(void)
{
    const char text[] = "\xEF\xBB\xBFsubject_params:\r\n  MarkerDiameter: 9 # x\r\n"
                        "processing:\r\n  RUseFloorFF: TRUE\r\n";
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_settings_parse(text, sizeof text - 1, "mem.yml", &s, &err) == 0,
              "%s", err.msg);
    CHECK(s.marker_diameter == 9.0 && s.use_floor_ff[1] == 1);
    /* a '#' glued to a value is part of it, as in YAML */
    const char glued[] = "subject_params:\n  MarkerDiameter: 9#mm\n";
    CHECK(ofm_settings_parse(glued, sizeof glued - 1, "mem.yml", &s, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "mem.yml:2:") != NULL);
    /* without an error record a bad file still fails (the code is kept
     * where the message gets its file:line prefix) */
    CHECK(ofm_settings_parse(glued, sizeof glued - 1, "mem.yml", &s, NULL) ==
          OFM_EFORMAT);
    /* an empty file sets nothing and is fine */
    CHECK(ofm_settings_parse("", 0, "empty.yml", &s, &err) == 0);
    CHECK(s.marker_diameter == 9.0);
}

static void test_set_and_merge(void)
{
    ofm_settings c3d, file, flags, r;
    ofm_settings_init(&c3d);
    ofm_settings_init(&file);
    ofm_settings_init(&flags);
    ofm_error err;
    CHECK(ofm_settings_set(&c3d, "MarkerDiameter", "8", &err) == 0);
    CHECK(ofm_settings_set(&c3d, "RKneeWidth", "87", &err) == 0);
    CHECK(ofm_settings_set(&c3d, "rhindfootflat", "0", &err) == 0);
    CHECK(ofm_settings_set(&file, "MarkerDiameter", "10", &err) == 0);
    CHECK(ofm_settings_set(&file, "RHindFootFlat", "true", &err) == 0);
    CHECK(ofm_settings_set(&flags, "MarkerDiameter", "14", &err) == 0);
    CHECK(ofm_settings_set(&flags, "version", "1.1", &err) == 0);
    CHECK(ofm_settings_set(&flags, "SingleTibia", "on", &err) == 0);
    CHECK(ofm_settings_set(&flags, "RAsisTrocanterDistance", "71", &err) == 0);
    CHECK(flags.asis_troch_distance[1] == 71.0);

    ofm_settings_init(&r);
    ofm_settings_merge(&r, &c3d);
    ofm_settings_merge(&r, &file);
    ofm_settings_merge(&r, &flags);
    CHECK(r.marker_diameter == 14.0);     /* flags win */
    CHECK(r.hindfoot_flat[1] == 1);       /* file over C3D */
    CHECK(r.knee_width[1] == 87.0);       /* only the C3D had it */
    CHECK(r.version == OFM_V1_1 && r.single_tibia == 1);
    CHECK(r.hindfoot_flat[0] == -1);

    double v = 0;
    CHECK(ofm_settings_get(&r, "version", &v) == 0 && v == 1.1);
    CHECK(ofm_settings_get(&r, "RHindFootFlat", &v) == 0 && v == 1.0);
    CHECK(ofm_settings_get(&r, "nonsense", &v) == -1);

    CHECK(ofm_settings_set(&r, "MarkerDiameter", "none", &err) == 0);
    CHECK(isnan(r.marker_diameter));

    CHECK(ofm_settings_set(&r, "MarkerDiametr", "8", &err) == OFM_EUSAGE);
    CHECK(strstr(err.msg, "MarkerDiametr") && strstr(err.msg, "MarkerDiameter"));
    CHECK(ofm_settings_set(&r, "LLegLength", "abc", &err) == OFM_EUSAGE);
    CHECK(strstr(err.msg, "LLegLength") != NULL);
    CHECK(ofm_settings_set(&r, "LLegLength", "inf", &err) == OFM_EUSAGE);
    CHECK(ofm_settings_set(&r, "version", "1.2", &err) == OFM_EUSAGE);
    CHECK(ofm_settings_set(&r, "RUseFloorFF", "2", &err) == OFM_EUSAGE);

    /* both sides at once: L/left, R/right, both, none, any case */
    static const struct {
        const char *v;
        int l, r;
    } sides[] = {{"L", 1, 0},   {"left", 1, 0},  {"LEFT", 1, 0}, {"r", 0, 1},
                 {"Right", 0, 1}, {"both", 1, 1}, {"BOTH", 1, 1}, {"none", 0, 0}};
    for (size_t i = 0; i < sizeof sides / sizeof sides[0]; i++) {
        ofm_settings t;
        ofm_settings_init(&t);
        CHECK_MSG(ofm_settings_set_sides(&t, "HindFootFlat", sides[i].v, NULL, &err) == 0 &&
                      t.hindfoot_flat[0] == sides[i].l && t.hindfoot_flat[1] == sides[i].r,
                  "HindFootFlat %s", sides[i].v);
        CHECK_MSG(ofm_settings_set_sides(&t, "UseFloorFF", sides[i].v, NULL, &err) == 0 &&
                      t.use_floor_ff[0] == sides[i].l && t.use_floor_ff[1] == sides[i].r,
                  "UseFloorFF %s", sides[i].v);
    }
    {
        ofm_settings t;
        ofm_settings_init(&t);
        CHECK(ofm_settings_set_sides(&t, "HindFootFlat", "lft", "--hindfoot-flat", &err) ==
                  OFM_EUSAGE &&
              strcmp(err.msg, "--hindfoot-flat: 'lft' is not L, R, both or none") == 0);
        CHECK(t.hindfoot_flat[0] == -1 && t.hindfoot_flat[1] == -1);  /* unchanged */
        CHECK(ofm_settings_set_sides(&t, "UseFloorFF", "", NULL, &err) == OFM_EUSAGE &&
              strstr(err.msg, "UseFloorFF: ''") != NULL);
        CHECK(ofm_settings_set_sides(&t, "Nonsense", "L", NULL, &err) == OFM_EUSAGE &&
              strstr(err.msg, "LNonsense") != NULL);
    }

    /* every advertised name is accepted */
    size_t n = 0;
    for (const char *name; (name = ofm_settings_name(n)) != NULL; n++) {
        ofm_settings t;
        ofm_settings_init(&t);
        if (strcmp(name, "ForcePlates") == 0) { /* text: the plates per foot */
            CHECK(ofm_settings_set(&t, name, "l = 1, R=2+4", &err) == 0 &&
                  strcmp(t.force_plates, "l = 1, R=2+4") == 0 &&
                  ofm_settings_get(&t, name, &v) != 0);
            CHECK(ofm_settings_set(&t, name, "1", &err) == OFM_EUSAGE &&
                  strstr(err.msg, "ForcePlates") && strcmp(t.force_plates, "l = 1, R=2+4") == 0);
            ofm_settings u;
            ofm_settings_init(&u);
            ofm_settings_merge(&u, &t);
            CHECK(strcmp(u.force_plates, t.force_plates) == 0);
            CHECK(ofm_settings_set(&u, name, "none", &err) == 0 && u.force_plates[0] == 0);
            ofm_settings_merge(&t, &u); /* unset: t keeps its own */
            CHECK(strcmp(t.force_plates, "l = 1, R=2+4") == 0);
            continue;
        }
        int ok = ofm_settings_set(&t, name, "1", &err) == 0;
        CHECK_MSG(ok, "%s: %s", name, err.msg);
        CHECK_MSG(ofm_settings_get(&t, name, &v) == 0 && v == 1.0, "%s", name);
    }
    CHECK(n >= 32); /* 27 PROCESSING names, version, 4 switches, maybe more */
    const char *must[] = {"MarkerDiameter", "RAsisTrocDist", "TravelDirectionX",
                          "version", "Replace4", "SingleTibia", "NewHindFootFlat",
                          "NewHallux"};
    for (size_t k = 0; k < sizeof must / sizeof must[0]; k++) {
        int found = 0;
        for (size_t i = 0; ofm_settings_name(i); i++)
            found |= strcmp(ofm_settings_name(i), must[k]) == 0;
        CHECK_MSG(found, "%s not listed", must[k]);
    }
}

static void test_from_c3d(void)
{
    const char *p = test_shared_path("data/openofm/Default/static.c3d");
    if (!p) {
        fprintf(stderr, "no shared data: skipping the Default static.c3d part\n");
        return;
    }
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(p, &c, &err) != 0) {
        CHECK_MSG(0, "read %s: %s", p, err.msg);
        return;
    }
    ofm_settings s;
    ofm_settings_init(&s);
    int found = ofm_settings_from_c3d(c, &s);
    CHECK(found >= 20);
    CHECK_NEAR(s.marker_diameter, 8.0, 0);
    CHECK_NEAR(s.inter_asis_distance, 268.359, 1e-3);
    CHECK(s.hindfoot_flat[0] == 0 && s.hindfoot_flat[1] == 0);
    CHECK(s.travel_direction_x == 0);
    CHECK(s.version == 0); /* not a Vicon value */
    ofm_c3d_free(c);
}

int main(void)
{
    test_init();
    test_load_placeholder_layout();
    test_load_errors();
    test_flat_and_quoted();
    test_crlf_bom_memory();
    test_set_and_merge();
    test_from_c3d();
    return test_finish();
}
