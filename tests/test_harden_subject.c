/*
 * test_harden_subject.c — settings.yml read as PyYAML reads it (YAML 1.1,
 * what openOFM uses) and Vicon's .mp subject files, on the forms a user
 * or another tool writes that a decimal reading would get wrong.
 *
 * The YAML expectations were checked against PyYAML 6.0 (yaml.safe_load)
 * by hand: 070 -> 56 (octal), 0x10 -> 16, 0b11 -> 3, 1:30 -> 90 (base 60),
 * 1_000 -> 1000, 08 / 1e1 / 1.5e3 / -.5 / +.5 / tRuE / None / nUll ->
 * strings; 1.5e+3 -> 1500.0, .5 -> 0.5, +5 -> 5, 1. -> 1.0; true, True,
 * TRUE, on, No -> booleans; ~, null, Null, NULL, nothing -> None. A form
 * PyYAML reads otherwise than a decimal (or as a string) must be refused
 * naming the line; the others read as PyYAML reads them.
 */
#include "ofm/settings.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* "subject_params:\n  RKneeWidth: <v>\n" read; 0 and *out, or the code. */
static int yaml_value(const char *name, const char *v, double *out, ofm_error *err)
{
    char text[256];
    snprintf(text, sizeof text, "# a subject\nsubject_params:\n  %s: %s\n", name, v);
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_error_clear(err);
    int rc = ofm_settings_parse(text, strlen(text), "s.yml", &s, err);
    *out = NAN;
    if (rc == 0 && ofm_settings_get(&s, name, out) != 0)
        *out = NAN; /* unset */
    return rc;
}

static void check_yaml_numbers(void)
{
    static const struct {
        const char *v;
        double want; /* NaN: unset; refused when why != NULL */
        const char *why;
    } cases[] = {
        {"070", 0, "octal"},          {"0x10", 0, "hexadecimal"}, {"-0x10", 0, "hexadecimal"},
        {"0b11", 0, "binary"},        {"1:30", 0, "base 60"},     {"1_000", 0, "'_'"},
        {"00", 0, "octal"},           {"08", 0, "string"},        {"1e1", 0, "string"},
        {"1.5e3", 0, "string"},       {"-.5", 0, "string"},       {"+.5", 0, "string"},
        {"None", 0, "not null"},      {"none", 0, "not null"},    {"nUll", 0, "not null"},
        {"'0x10'", 0, "decimal"},     {"1.5e+3", 1500, NULL},     {".5", 0.5, NULL},
        {"+5", 5, NULL},              {"1.", 1, NULL},            {"100", 100, NULL},
        {"99.5", 99.5, NULL},         {"1.05E-2", 0.0105, NULL},  {"'70'", 70, NULL},
        {"\"1e2\"", 100, NULL},       {"~", NAN, NULL},           {"null", NAN, NULL},
        {"Null", NAN, NULL},          {"NULL", NAN, NULL},        {"", NAN, NULL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ofm_error err;
        double got;
        int rc = yaml_value("RKneeWidth", cases[i].v, &got, &err);
        if (cases[i].why) {
            CHECK_MSG(rc == OFM_EFORMAT && strstr(err.msg, "s.yml:3:") &&
                          strstr(err.msg, cases[i].why),
                      "RKneeWidth: %s: rc %d '%s', want refused (line 3, '%s')", cases[i].v, rc,
                      err.msg, cases[i].why);
        } else if (isnan(cases[i].want)) {
            CHECK_MSG(rc == 0 && isnan(got), "RKneeWidth: %s: rc %d %g, want unset (%s)",
                      cases[i].v, rc, got, err.msg);
        } else {
            CHECK_MSG(rc == 0 && got == cases[i].want, "RKneeWidth: %s: rc %d %g, want %g (%s)",
                      cases[i].v, rc, got, cases[i].want, err.msg);
        }
    }
}

static void check_yaml_booleans(void)
{
    static const struct {
        const char *v;
        int want; /* -1 refused */
    } cases[] = {
        {"true", 1},  {"True", 1},  {"TRUE", 1},  {"on", 1},    {"Yes", 1},  {"1", 1},
        {"false", 0}, {"No", 0},    {"OFF", 0},   {"0", 0},     {"tRuE", -1}, {"yEs", -1},
        {"oN", -1},   {"y", -1},    {"n", -1},    {"2", -1},    {"0x1", -1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ofm_error err;
        double got;
        int rc = yaml_value("RHindFootFlat", cases[i].v, &got, &err);
        if (cases[i].want < 0)
            CHECK_MSG(rc == OFM_EFORMAT && strstr(err.msg, "s.yml:3:"),
                      "RHindFootFlat: %s: rc %d, want refused at line 3 (%s)", cases[i].v, rc,
                      err.msg);
        else
            CHECK_MSG(rc == 0 && got == cases[i].want, "RHindFootFlat: %s: rc %d %g, want %d",
                      cases[i].v, rc, got, cases[i].want);
    }
}

/* A section given as null (PyYAML: None) or left empty is an empty
 * section, not an "unknown key"; an impossible value names its line. */
static void check_yaml_sections(void)
{
    static const char *const empty[] = {"subject_params: null\n", "subject_params:\n",
                                        "processing: ~\nsubject_params:\n  RKneeWidth: 90\n",
                                        "subject_params: NULL\n# nothing else\n"};
    for (size_t i = 0; i < sizeof empty / sizeof empty[0]; i++) {
        ofm_settings s;
        ofm_error err;
        ofm_settings_init(&s);
        int rc = ofm_settings_parse(empty[i], strlen(empty[i]), "s.yml", &s, &err);
        CHECK_MSG(rc == 0, "'%s': rc %d: %s", empty[i], rc, err.msg);
    }
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    const char *t = "subject_params: 12\n";
    CHECK(ofm_settings_parse(t, strlen(t), "s.yml", &s, &err) == OFM_EFORMAT &&
          strstr(err.msg, "s.yml:1:") && strstr(err.msg, "is a section"));
    double v;
    CHECK(yaml_value("RKneeWidth", "-5", &v, &err) == OFM_EMODEL &&
          strstr(err.msg, "s.yml:3: RKneeWidth is -5, not a length"));
    CHECK(yaml_value("MarkerDiameter", "0", &v, &err) == OFM_EMODEL &&
          strstr(err.msg, "s.yml:3: MarkerDiameter is 0"));
}

/* Plug-in Gait's and the kinetics' values outside any subject's range are
 * refused where they are read, naming the line, in settings.yml, .mp and
 * .vsk alike (they reached the model unchecked: a LAsisTrocanterDistance of
 * 1e9 gave hip angles of a hip 1e8 mm away, a Bodymass of 1e-300 moments of
 * 1e304, both with exit 0); possible ones, negative where Vicon's are
 * (its regression gives a negative AsisTrocanterDistance for a short leg),
 * and 0 where it means "measured" or "none", are read. */
static void check_subject_ranges(void)
{
    static const struct {
        const char *name, *value;
        int ok;
    } cases[] = {
        {"Bodymass", "-70", 0},          {"Bodymass", "0.00001", 0},
        {"Bodymass", "2000", 0},         {"Bodymass", "0", 1},
        {"Bodymass", "70.5", 1},         {"Height", "-5", 0},
        {"Height", "1750", 1},           {"LSoleDelta", "1000000000", 0},
        {"RSoleDelta", "-4.5", 1},       {"PiGMarkerDiameter", "-14", 0},
        {"PiGMarkerDiameter", "0", 1},   {"PiGMarkerDiameter", "14", 1},
        {"LAsisTrocanterDistance", "1000000000", 0},
        {"RAsisTrocanterDistance", "-35.68", 1},
        {"LAnkleAbAdd", "400", 0},       {"RAnkleAbAdd", "0.1", 1},
        /* 0: measured from the static, as unset (it was refused as "not a
         * length", against docs/settings.md) */
        {"InterAsisDistance", "0", 1},   {"InterAsisDistance", "-1", 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *n = cases[i].name, *v = cases[i].value;
        ofm_settings s;
        ofm_error err;
        double got;
        char text[512], note[256], line[64];
        int rc = yaml_value(n, v, &got, &err);
        if (cases[i].ok)
            CHECK_MSG(rc == 0, "s.yml %s: %s refused: %s", n, v, err.msg);
        else
            CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "s.yml:3:") && strstr(err.msg, " not "),
                      "s.yml %s: %s: rc %d: %s", n, v, rc, err.msg);
        snprintf(text, sizeof text, "{* subject *}\n$%s = %s\n", n, v);
        ofm_settings_init(&s);
        ofm_error_clear(&err);
        rc = ofm_settings_parse_mp(text, strlen(text), "subject.mp", &s, note, sizeof note, &err);
        snprintf(line, sizeof line, "subject.mp:2: %s is", n);
        if (cases[i].ok)
            CHECK_MSG(rc == 0, "subject.mp %s: %s refused: %s", n, v, err.msg);
        else
            CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "subject.mp:2:"),
                      "subject.mp %s: %s: rc %d: %s", n, v, rc, err.msg);
        snprintf(text, sizeof text,
                 "<KinematicModel>\n<Parameters>\n"
                 "<StaticParameter NAME=\"%s\" VALUE=\"%s\"/>\n</Parameters>\n"
                 "</KinematicModel>\n", n, v);
        ofm_settings_init(&s);
        ofm_error_clear(&err);
        rc = ofm_settings_parse_vsk(text, strlen(text), "subject.vsk", &s, note, sizeof note,
                                    &err);
        if (cases[i].ok)
            CHECK_MSG(rc == 0, "subject.vsk %s: %s refused: %s", n, v, err.msg);
        else
            CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "subject.vsk:3:"),
                      "subject.vsk %s: %s: rc %d: %s", n, v, rc, err.msg);
        /* the rule itself */
        ofm_settings_init(&s);
        CHECK(ofm_settings_set(&s, n, v, NULL) == 0);
        double bad;
        const char *what = NULL;
        const char *name = ofm_settings_impossible_value(&s, &bad, &what);
        CHECK_MSG(cases[i].ok ? name == NULL : (name && what && bad == atof(v)),
                  "%s = %s: rule says %s", n, v, name ? name : "possible");
    }
}

/* text parsed as a .vsk named subject.vsk into a fresh s. */
static int vsk(const char *text, ofm_settings *s, char *note, size_t note_size,
               ofm_error *err)
{
    ofm_settings_init(s);
    ofm_error_clear(err);
    return ofm_settings_parse_vsk(text, strlen(text), "subject.vsk", s, note, note_size, err);
}

/* A .vsk value given twice (by one name, or by Vicon's and ours) with two
 * values is refused naming both lines (it was read, the last one winning);
 * the same value twice is one value. */
static void check_vsk_twice(void)
{
    static const struct {
        const char *a, *b;
        int ok;
    } cases[] = {
        {"NAME=\"LeftLegLength\" VALUE=\"880\"", "NAME=\"LeftLegLength\" VALUE=\"900\"", 0},
        {"NAME=\"LeftLegLength\" VALUE=\"880\"", "NAME=\"LLegLength\" VALUE=\"900\"", 0},
        {"NAME=\"LeftLegLength\" VALUE=\"880\"", "NAME=\"LeftLegLength\" VALUE=\"880.0\"", 1},
        {"NAME=\"LeftLegLength\" VALUE=\"880\"", "NAME=\"RightLegLength\" VALUE=\"900\"", 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[512], note[256];
        snprintf(text, sizeof text,
                 "<KinematicModel>\n<Parameters>\n<StaticParameter %s/>\n"
                 "<StaticParameter %s/>\n</Parameters>\n</KinematicModel>\n",
                 cases[i].a, cases[i].b);
        ofm_settings s;
        ofm_error err;
        int rc = vsk(text, &s, note, sizeof note, &err);
        double v = 0;
        if (cases[i].ok)
            CHECK_MSG(rc == 0 && ofm_settings_get(&s, "LLegLength", &v) == 0 && v == 880,
                      "case %zu: rc %d (%s), LLegLength %g", i, rc, err.msg, v);
        else
            CHECK_MSG(rc == OFM_EFORMAT && strstr(err.msg, "subject.vsk:4:") &&
                          strstr(err.msg, "line 3") && strstr(err.msg, "LLegLength"),
                      "case %zu: rc %d: %s", i, rc, err.msg);
    }
}

/* A .vsk StaticParameter without VALUE (not entered): a length, width or
 * marker diameter is left unset, so the trial's PROCESSING or the missing
 * value's own error decides (before: "LLegLength is 0, not a length",
 * the whole subject file refused); where 0 is a value it stays 0 (the
 * distances: derive; the angles). And a Plug-in Gait template's
 * MarkerDiameter is Plug-in Gait's too, another model's is not. */
static void check_vsk_unentered(void)
{
    static const struct {
        const char *model, *param, *name; /* name: what the parameter sets */
        int set;                          /* 1: set to 0, 0: left unset */
    } cases[] = {
        {"PlugInGait", "LeftLegLength", "LLegLength", 0},
        {"PlugInGait", "RightKneeWidth", "RKneeWidth", 0},
        {"PlugInGait", "LeftAnkleWidth", "LAnkleWidth", 0},
        {"PlugInGait", "MarkerDiameter", "MarkerDiameter", 0},
        {"PlugInGait", "MarkerDiameter", "PiGMarkerDiameter", 0},
        {"PlugInGait", "InterAsisDistance", "InterAsisDistance", 1},
        {"PlugInGait", "LeftAsisTrocanterDistance", "LAsisTrocanterDistance", 1},
        {"PlugInGait", "RightTibialTorsion", "RTibialTorsion", 1},
        {"PlugInGait", "LeftSoleDelta", "LSoleDelta", 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[512], note[256];
        snprintf(text, sizeof text,
                 "<KinematicModel MODEL=\"%s\">\n<Parameters>\n"
                 "<StaticParameter NAME=\"%s\" PRIOR=\"100\"/>\n"
                 "<StaticParameter NAME=\"RightLegLength\" VALUE=\"880\"/>\n"
                 "</Parameters>\n</KinematicModel>\n", cases[i].model, cases[i].param);
        ofm_settings s;
        ofm_error err;
        int rc = vsk(text, &s, note, sizeof note, &err);
        double v = -1, r = 0;
        int got = ofm_settings_get(&s, cases[i].name, &v) == 0;
        CHECK_MSG(rc == 0 && ofm_settings_get(&s, "RLegLength", &r) == 0 && r == 880,
                  "%s: rc %d (%s)", cases[i].param, rc, err.msg);
        if (cases[i].set)
            CHECK_MSG(got && v == 0, "%s without VALUE: %s %s %g", cases[i].param,
                      cases[i].name, got ? "is" : "unset", v);
        else
            CHECK_MSG(!got && strstr(note, "not entered") && strstr(note, cases[i].param),
                      "%s without VALUE: %s %s %g; note '%s'", cases[i].param, cases[i].name,
                      got ? "is" : "unset", v, note);
    }
    /* a VALUE of 0 is given, not "not entered": refused with its line */
    {
        const char *text = "<KinematicModel MODEL=\"PlugInGait\">\n<Parameters>\n"
                           "<StaticParameter NAME=\"LeftLegLength\" VALUE=\"0\"/>\n"
                           "</Parameters>\n</KinematicModel>\n";
        char note[256];
        ofm_settings s;
        ofm_error err;
        int rc = vsk(text, &s, note, sizeof note, &err);
        CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "subject.vsk:3: LLegLength is 0"),
                  "VALUE=\"0\": rc %d: %s", rc, err.msg);
    }
    /* a given MarkerDiameter: Plug-in Gait's too in a Plug-in Gait template
     * (Nexus 1.x wrote it to PROCESSING, where Plug-in Gait read it), not in
     * another model's; the OFM's MarkerDiameter either way */
    static const struct {
        const char *model;
        int pig;
    } models[] = {{"PlugInGait", 1}, {"PlugInGait FullBody Ai", 1},
                  {"Plug-in Gait Lower Body", 1}, {"OxfordFootModel", 0}, {"", 0}};
    for (size_t i = 0; i < sizeof models / sizeof models[0]; i++) {
        char text[512], note[256];
        snprintf(text, sizeof text,
                 "<KinematicModel MODEL=\"%s\">\n<Parameters>\n"
                 "<StaticParameter NAME=\"MarkerDiameter\" VALUE=\"10\"/>\n"
                 "</Parameters>\n</KinematicModel>\n", models[i].model);
        ofm_settings s;
        ofm_error err;
        int rc = vsk(text, &s, note, sizeof note, &err);
        double md = 0, pmd = 0;
        int has_pig = ofm_settings_get(&s, "PiGMarkerDiameter", &pmd) == 0;
        CHECK_MSG(rc == 0 && ofm_settings_get(&s, "MarkerDiameter", &md) == 0 && md == 10 &&
                      has_pig == models[i].pig && (!has_pig || pmd == 10),
                  "MODEL \"%s\": rc %d, PiGMarkerDiameter %s %g", models[i].model, rc,
                  has_pig ? "set" : "unset", pmd);
        /* 200 mm: a length for the OFM's rule, no Plug-in Gait diameter */
        snprintf(text, sizeof text,
                 "<KinematicModel MODEL=\"%s\">\n<Parameters>\n"
                 "<StaticParameter NAME=\"MarkerDiameter\" VALUE=\"200\"/>\n"
                 "</Parameters>\n</KinematicModel>\n", models[i].model);
        rc = vsk(text, &s, note, sizeof note, &err);
        if (models[i].pig)
            CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "subject.vsk:3: PiGMarkerDiameter "
                                                          "is 200"),
                      "MODEL \"%s\", 200 mm: rc %d: %s", models[i].model, rc, err.msg);
        else
            CHECK_MSG(rc == 0, "MODEL \"%s\", 200 mm: rc %d: %s", models[i].model, rc,
                      err.msg);
    }
}

static int mp(const char *text, size_t len, ofm_settings *s, ofm_error *err)
{
    char note[256];
    ofm_settings_init(s);
    ofm_error_clear(err);
    return ofm_settings_parse_mp(text, len, "subject.mp", s, note, sizeof note, err);
}

static void check_mp(void)
{
    ofm_settings s;
    ofm_error err;
    double v = 0;
    /* a value twice: both lines */
    const char *twice = "$Bodymass = 70\n$RKneeWidth = 100\n{* c *}\n$RKneeWidth = 90\n";
    CHECK_MSG(mp(twice, strlen(twice), &s, &err) == OFM_EFORMAT &&
                  strstr(err.msg, "subject.mp:4:") && strstr(err.msg, "line 2"),
              "twice: %s", err.msg);
    /* the alias names the same value */
    const char *alias = "$LAsisTrocDist = 75\n$LAsisTrocanterDistance = 76\n";
    CHECK_MSG(mp(alias, strlen(alias), &s, &err) == OFM_EFORMAT &&
                  strstr(err.msg, "subject.mp:2:") && strstr(err.msg, "line 1"),
              "alias twice: %s", err.msg);
    /* hex, inf, nan refused */
    static const char *const bad[] = {"$RKneeWidth = 0x64\n", "$RKneeWidth = inf\n",
                                      "$RKneeWidth = nan\n", "$RKneeWidth = 1e2x\n"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK_MSG(mp(bad[i], strlen(bad[i]), &s, &err) == OFM_EFORMAT &&
                      strstr(err.msg, "subject.mp:1:"),
                  "%s -> %s", bad[i], err.msg);
    /* a UTF-8 byte order mark is accepted */
    const char *bom = "\xEF\xBB\xBF$RKneeWidth = 101\n$LKneeWidth = 1.01e2\n";
    CHECK_MSG(mp(bom, strlen(bom), &s, &err) == 0 && ofm_settings_get(&s, "RKneeWidth", &v) == 0 &&
                  v == 101 && ofm_settings_get(&s, "LKneeWidth", &v) == 0 && v == 101,
              "BOM: %s", err.msg);
    /* UTF-16 (Notepad's "Unicode") is named */
    const char u16le[] = "\xFF\xFE$\0R\0K\0n\0e\0e\0W\0i\0d\0t\0h\0 \0=\0 \0" "1\0\n\0";
    const char u16be[] = "\xFE\xFF\0$\0R\0K";
    const char u16nobom[] = "$\0R\0K\0";
    CHECK(mp(u16le, sizeof u16le - 1, &s, &err) == OFM_EFORMAT && strstr(err.msg, "UTF-16"));
    CHECK(mp(u16be, sizeof u16be - 1, &s, &err) == OFM_EFORMAT && strstr(err.msg, "UTF-16"));
    CHECK(mp(u16nobom, sizeof u16nobom - 1, &s, &err) == OFM_EFORMAT &&
          strstr(err.msg, "UTF-16"));
    /* an impossible value names the file and its line */
    const char *neg = "$Bodymass = 70\n$MarkerDiameter = -14\n";
    CHECK_MSG(mp(neg, strlen(neg), &s, &err) == OFM_EMODEL &&
                  strstr(err.msg, "subject.mp:2: MarkerDiameter is -14"),
              "impossible: %s", err.msg);
    const char *big = "$RLegLength = 880000\n";
    CHECK_MSG(mp(big, strlen(big), &s, &err) == OFM_EMODEL &&
                  strstr(err.msg, "subject.mp:1: RLegLength is 880000"),
              "impossible: %s", err.msg);
    /* a plain file still reads */
    const char *ok = "$Bodymass = 66.2 \n$RKneeWidth = 101\n$LTibialTorsion = -19\n";
    CHECK_MSG(mp(ok, strlen(ok), &s, &err) == 0 && ofm_settings_get(&s, "LTibialTorsion", &v) == 0 &&
                  v == -19,
              "plain: %s", err.msg);
}

/* The command line blames the subject file, not the static trial. */
static void check_mp_blame(void)
{
    const char *tmp = test_tmpdir();
    char demo[1024], mpf[1100], st[1100], out[1100], errf[1100];
    snprintf(demo, sizeof demo, "%s/demo", tmp);
    snprintf(mpf, sizeof mpf, "%s/subject.mp", tmp);
    snprintf(st, sizeof st, "%s/static.c3d", demo);
    snprintf(out, sizeof out, "%s/out.calib", tmp);
    snprintf(errf, sizeof errf, "%s/err.txt", tmp);
    const char *dv[] = {"ofm", "demo", demo, "--model", "1.0", "--cycles", "1", NULL};
    CHECK(test_run_cli(dv, errf, errf) == 0);
    const char *text = "$RKneeWidth = 100\n$LKneeWidth = 0\n";
    CHECK(test_write_file(mpf, text, strlen(text)) == 0);
    const char *sv[] = {"ofm", "static", st, "--subject", mpf, "-o", out, NULL};
    int rc = test_run_cli(sv, NULL, errf);
    char *e = test_read_file(errf, NULL);
    char want[1200];
    snprintf(want, sizeof want, "%s:2: LKneeWidth is 0", mpf);
    CHECK_MSG(rc == 5 && e && strstr(e, want), "ofm static --subject: exit %d: %s", rc,
              e ? e : "");
    free(e);
}

int main(void)
{
    check_yaml_numbers();
    check_yaml_booleans();
    check_yaml_sections();
    check_mp();
    check_subject_ranges();
    check_vsk_twice();
    check_vsk_unentered();
    if (getenv("OFM_CLI"))
        check_mp_blame();
    return test_finish();
}
