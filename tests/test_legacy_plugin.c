/*
 * test_legacy_plugin.c — Vicon's older OFM plug-in without shared data
 * (ofm/archive.h, docs/model-v1.0.md "Vicon's plug-in versions"):
 *  - the settings keys Plugin and ViconReruns: values and refusals;
 *  - a calibration in an older plug-in's PROCESSING (no %RD5Mlat, one
 *    UseFloorFF, HindFootDefn/UseSTAL/HalluxUsed/ProxFFfactor): accepted
 *    where the values mean the 2020 formulas, refused naming the option
 *    otherwise; the plug-in told from the parameters;
 *  - a calibration without DISTFF and D5Mlat (no output uses them) gives
 *    the same outputs bit for bit; one without HFplantar is refused;
 *  - the heel of K runs of the older pipeline: a synthetic walk with 0.8 mm
 *    noise whose HE1 is made by an independent REPLACE4 written here (K =
 *    3 left, 2 right): the run counts are found, the heel the model
 *    rebuilds (HDF0) is that REPLACE4's after K passes, auto = K;
 *  - a turning walk (+Y, then the same subject walking -Y, no noise): the
 *    older plug-in's laboratory frame frame by frame (the rotations of the
 *    -Y half are those of the -Y walk alone, which the trial-wide frame of
 *    the 2020 rules does not give), the Euler solution at the turn is the
 *    one with the smaller largest change, the angles stay continuous, and
 *    blocks of any size give the whole trial's bits.
 */
#include "ofm/archive.h"
#include "ofm/model.h"
#include "ofm/synth.h"
#include "testutil.h"

#include "model/reruns.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- settings ------------------------------------------------------------ */

static void test_settings(void)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    CHECK(s.plugin == -1 && s.vicon_reruns == -1);
    static const struct {
        const char *name, *value;
        int ok, want;
    } cases[] = {
        {"Plugin", "legacy", 1, OFM_PLUGIN_LEGACY}, {"Plugin", "2020", 1, OFM_PLUGIN_2020},
        {"Plugin", "AUTO", 1, OFM_PLUGIN_AUTO},     {"Plugin", "1", 1, OFM_PLUGIN_LEGACY},
        {"Plugin", "0", 1, OFM_PLUGIN_AUTO},        {"Plugin", "2019", 0, 0},
        {"Plugin", "old", 0, 0},                    {"ViconReruns", "3", 1, 3},
        {"ViconReruns", "auto", 1, 0},              {"ViconReruns", "8", 1, 8},
        {"ViconReruns", "9", 0, 0},                 {"ViconReruns", "1.5", 0, 0},
        {"ViconReruns", "-1", 0, 0},                {"viconreruns", "1", 1, 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ofm_settings_init(&s);
        int rc = ofm_settings_set(&s, cases[i].name, cases[i].value, &err);
        int got = strcmp(cases[i].name, "Plugin") == 0 ? s.plugin : s.vicon_reruns;
        if (cases[i].ok)
            CHECK_MSG(rc == OFM_OK && got == cases[i].want, "%s=%s: rc %d, got %d",
                      cases[i].name, cases[i].value, rc, got);
        else
            CHECK_MSG(rc == OFM_EUSAGE && strstr(err.msg, cases[i].value) &&
                          got == -1,
                      "%s=%s accepted (%d) or message '%s'", cases[i].name,
                      cases[i].value, rc, err.msg);
    }
    /* round trip through the number ofm_settings_get gives (the
     * calibration file's settings.Plugin = N) */
    ofm_settings_init(&s);
    double v;
    CHECK(ofm_settings_get(&s, "Plugin", &v) == -1);
    CHECK(ofm_settings_set(&s, "Plugin", "2020", &err) == OFM_OK);
    CHECK(ofm_settings_get(&s, "Plugin", &v) == 0 && v == 2020);
    CHECK(ofm_settings_set(&s, "Plugin", "", &err) == OFM_OK && s.plugin == -1);
    /* unset does not override in a merge; a set value does */
    ofm_settings a, b;
    ofm_settings_init(&a);
    ofm_settings_init(&b);
    a.plugin = OFM_PLUGIN_LEGACY;
    a.vicon_reruns = 2;
    ofm_settings_merge(&a, &b);
    CHECK(a.plugin == OFM_PLUGIN_LEGACY && a.vicon_reruns == 2);
    b.vicon_reruns = 0;
    ofm_settings_merge(&a, &b);
    CHECK(a.vicon_reruns == 0);
    /* a settings file */
    const char yml[] = "processing:\n  Plugin: legacy\n  ViconReruns: auto\n";
    ofm_settings_init(&s);
    CHECK(ofm_settings_parse(yml, sizeof yml - 1, "t.yml", &s, &err) == OFM_OK);
    CHECK(s.plugin == OFM_PLUGIN_LEGACY && s.vicon_reruns == 0);
}

/* ---- an older plug-in's calibration in PROCESSING -------------------------- */

static const char *const POINTS[] = {"MMA", "PCA", "HFplantar", "D1M0", "D5M0",
                                     "DISTFF", "D1Mlat", "P1Mlat", "D5Mlat"};

/* A C3D whose PROCESSING holds a calibration: every point on both sides,
 * except D5Mlat on the right when no_rd5mlat (as the older plug-in). */
static ofm_c3d *calib_c3d(int no_rd5mlat)
{
    ofm_c3d *c = ofm_c3d_new(1, 100, 1);
    ofm_error err;
    for (int side = 0; c && side < 2; side++)
        for (size_t k = 0; k < sizeof POINTS / sizeof POINTS[0]; k++) {
            if (no_rd5mlat && side == 1 && strcmp(POINTS[k], "D5Mlat") == 0)
                continue;
            for (int a = 0; a < 3; a++) {
                char n[40];
                snprintf(n, sizeof n, "%%%c%s%c", side ? 'R' : 'L', POINTS[k], "XYZ"[a]);
                CHECK(ofm_c3d_set_float(c, "PROCESSING", n, 10.0 * (double)k + a + 1,
                                        &err) == OFM_OK);
            }
        }
    CHECK(c != NULL);
    return c;
}

static void set_opts(ofm_c3d *c, double defn, double stal, double hallux,
                     double factor)
{
    ofm_error err;
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "HindFootDefn", defn, &err) == OFM_OK);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "UseSTAL", stal, &err) == OFM_OK);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "HalluxUsed", hallux, &err) == OFM_OK);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "ProxFFfactor", factor, &err) == OFM_OK);
}

static void test_calib_parsing(void)
{
    ofm_error err;
    ofm_calib *cal = NULL;
    char why[200];
    /* the older plug-in's: no RD5Mlat, its options with the 2020 values */
    ofm_c3d *c = calib_c3d(1);
    set_opts(c, 1, 1, 0, 2);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "UseFloorFF", 0, &err) == OFM_OK);
    int rc = ofm_calib_from_c3d(c, "old.c3d", &cal, &err);
    CHECK_MSG(rc == OFM_OK, "older plug-in's calibration refused: %s", rc ? err.msg : "");
    if (cal) {
        CHECK(ofm_calib_point(cal, OFM_RIGHT, "D5Mlat") == NULL);
        CHECK(ofm_calib_point(cal, OFM_LEFT, "D5Mlat") != NULL);
        CHECK(ofm_plugin_of_calib(cal, why, sizeof why) == OFM_PLUGIN_LEGACY);
        CHECK_MSG(strstr(why, "HindFootDefn") != NULL, "why: %s", why);
        CHECK(cal->settings.use_floor_ff[0] == 0 && cal->settings.use_floor_ff[1] == 0);
        /* the choice: auto follows the calibration, a given plug-in wins,
         * version 1.1 is openofm's own */
        ofm_settings s;
        ofm_settings_init(&s);
        CHECK(ofm_plugin_choose(&s, cal, NULL, why, sizeof why) == OFM_PLUGIN_LEGACY);
        s.plugin = OFM_PLUGIN_2020;
        CHECK(ofm_plugin_choose(&s, cal, NULL, why, sizeof why) == OFM_PLUGIN_2020);
        s.plugin = OFM_PLUGIN_AUTO;
        s.version = OFM_V1_1;
        CHECK(ofm_plugin_choose(&s, cal, NULL, why, sizeof why) == OFM_PLUGIN_2020);
    }
    CHECK(ofm_plugin_of_c3d(c, why, sizeof why) == OFM_PLUGIN_LEGACY);
    ofm_calib_free(cal);
    ofm_c3d_free(c);

    /* no option at all: the missing RD5Mlat alone tells */
    c = calib_c3d(1);
    CHECK(ofm_plugin_of_c3d(c, why, sizeof why) == OFM_PLUGIN_LEGACY);
    CHECK_MSG(strstr(why, "RD5Mlat") != NULL, "why: %s", why);
    ofm_c3d_free(c);
    /* the 2020 plug-in's: every point, no older option */
    c = calib_c3d(0);
    CHECK(ofm_plugin_of_c3d(c, why, sizeof why) == OFM_PLUGIN_2020 && why[0] == '\0');
    CHECK(ofm_calib_from_c3d(c, "new.c3d", &cal, &err) == OFM_OK);
    CHECK(cal && ofm_plugin_of_calib(cal, NULL, 0) == OFM_PLUGIN_2020);
    ofm_calib_free(cal);
    ofm_c3d_free(c);

    /* values that ask for what is not implemented: refused, named */
    static const struct {
        double v[4];
        const char *name, *value;
    } bad[] = {
        {{2, 1, 0, 2}, "HindFootDefn", "2"}, {{0, 1, 0, 2}, "HindFootDefn", "0"},
        {{1, 0, 0, 2}, "UseSTAL", "0"},      {{1, 1, 1, 2}, "HalluxUsed", "1"},
        {{1, 1, 0, 3}, "ProxFFfactor", "3"}, {{1, 1, 0, 2.5}, "ProxFFfactor", "2.5"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        c = calib_c3d(1);
        set_opts(c, bad[i].v[0], bad[i].v[1], bad[i].v[2], bad[i].v[3]);
        cal = NULL;
        rc = ofm_calib_from_c3d(c, "old.c3d", &cal, &err);
        char is[64];
        snprintf(is, sizeof is, "%s is %s", bad[i].name, bad[i].value);
        CHECK_MSG(rc == OFM_EMODEL && !cal && strstr(err.msg, is) &&
                      strstr(err.msg, "old.c3d"),
                  "%s: rc %d, '%s'", is, rc, rc ? err.msg : "");
        ofm_calib_free(cal);
        ofm_c3d_free(c);
    }
    /* one UseFloorFF for both feet */
    c = calib_c3d(1);
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "UseFloorFF", 1, &err) == OFM_OK);
    CHECK(ofm_calib_from_c3d(c, "old.c3d", &cal, &err) == OFM_OK);
    CHECK(cal && cal->settings.use_floor_ff[0] == 1 && cal->settings.use_floor_ff[1] == 1);
    ofm_calib_free(cal);
    /* ... disagreeing with a sided one: which one Vicon used is unknown */
    CHECK(ofm_c3d_set_float(c, "PROCESSING", "RUseFloorFF", 0, &err) == OFM_OK);
    cal = NULL;
    rc = ofm_calib_from_c3d(c, "old.c3d", &cal, &err);
    CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "RUseFloorFF") &&
                  strstr(err.msg, "UseFloorFF is 1"),
              "UseFloorFF 1 / RUseFloorFF 0: rc %d '%s'", rc, rc ? err.msg : "");
    ofm_calib_free(cal);
    ofm_c3d_free(c);
}

/* ---- a synthetic walk ---------------------------------------------------- */

static ofm_synth *make_synth(ofm_synth_direction dir, double noise)
{
    ofm_synth_opts o;
    ofm_synth *s = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.direction = dir;
    o.noise_mm = noise;
    o.seed = 7;
    o.cycles = 2;
    if (ofm_synth_make(&o, &s, &err) != OFM_OK)
        fprintf(stderr, "synth: %s\n", err.msg);
    CHECK(s != NULL);
    return s;
}

/* A copy of cal without the points named in drop (NULL-terminated). */
static ofm_calib *calib_without(const ofm_calib *cal, const char *const *drop)
{
    ofm_calib *c = ofm_calib_new();
    ofm_error err;
    c->version = cal->version;
    c->settings = cal->settings;
    c->foot_length[0] = cal->foot_length[0];
    c->foot_length[1] = cal->foot_length[1];
    for (size_t i = 0; i < cal->nvalues; i++)
        ofm_calib_set_value(c, cal->values[i].name, cal->values[i].value, &err);
    for (size_t i = 0; i < cal->npoints; i++) {
        const ofm_local_point *p = &cal->points[i];
        int skip = 0;
        for (size_t k = 0; drop[k]; k++)
            skip |= strcmp(p->name, drop[k]) == 0;
        if (!skip)
            ofm_calib_set_point(c, p->side, p->name, p->segment, p->xyz, &err);
    }
    c->side_present[0] = cal->side_present[0];
    c->side_present[1] = cal->side_present[1];
    return c;
}

/* Number of output samples that differ (bits), -1 when the channels do. */
static long differ(const ofm_outputs *a, const ofm_outputs *b)
{
    if (a->nchannels != b->nchannels || a->nframes != b->nframes) {
        fprintf(stderr, "  %zu / %zu channels, %zu / %zu frames\n", a->nchannels,
                b->nchannels, a->nframes, b->nframes);
        for (size_t c = 0; c < b->nchannels; c++)
            if (!ofm_outputs_find(a, b->channels[c].name))
                fprintf(stderr, "   only in the second: %s\n", b->channels[c].name);
        return -1;
    }
    long d = 0;
    for (size_t c = 0; c < a->nchannels; c++) {
        if (strcmp(a->channels[c].name, b->channels[c].name) != 0) {
            fprintf(stderr, "  channel %zu: %s / %s\n", c, a->channels[c].name,
                    b->channels[c].name);
            return -1;
        }
        if (memcmp(a->channels[c].xyz, b->channels[c].xyz,
                   a->nframes * 3 * sizeof(double)) != 0) {
            fprintf(stderr, "  %s differs\n", a->channels[c].name);
            d++;
        }
    }
    return d;
}

static void test_unused_points(const ofm_synth *sy, const ofm_calib *cal)
{
    ofm_error err;
    static const char *const unused[] = {"DISTFF", "D5Mlat", NULL};
    static const char *const needed[] = {"HFplantar", NULL};
    ofm_calib *lean = calib_without(cal, unused), *bad = calib_without(cal, needed);
    ofm_outputs *a = NULL, *b = NULL, *x = NULL;
    /* (without D5Mlat the calibration looks like the older plug-in's: the
     * 2020 rules are asked for here, to compare like with like) */
    ofm_settings s;
    ofm_settings_init(&s);
    s.plugin = OFM_PLUGIN_2020;
    CHECK(ofm_plugin_of_calib(lean, NULL, 0) == OFM_PLUGIN_LEGACY);
    CHECK(ofm_process_dynamic(sy->dyn, cal, &s, &a, &err) == OFM_OK);
    int rc = ofm_process_dynamic(sy->dyn, lean, &s, &b, &err);
    CHECK_MSG(rc == OFM_OK, "without DISTFF, D5Mlat: %s", rc ? err.msg : "");
    CHECK_MSG(a && b && differ(a, b) == 0, "DISTFF/D5Mlat changed an output");
    rc = ofm_process_dynamic(sy->dyn, bad, &s, &x, &err);
    CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "lacks LHFplantar"),
              "without HFplantar: rc %d '%s'", rc, rc ? err.msg : "");
    ofm_outputs_free(a);
    ofm_outputs_free(b);
    ofm_outputs_free(x);
    ofm_calib_free(lean);
    ofm_calib_free(bad);
}

/* ---- an independent REPLACE4 (every frame, the heel cluster) -------------- */

/* Unit vector; 0 when a is (nearly) zero or not finite. */
static int unit(double o[3], const double a[3])
{
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(n > 1e-12))
        return 0;
    for (int k = 0; k < 3; k++)
        o[k] = a[k] / n;
    return 1;
}

static void cross(double o[3], const double a[3], const double b[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(o, t, sizeof t);
}

/* Rows x, y, z of [o, line, plane] with x along line, y along plane x x. */
static int subframe(double ax[3][3], const double line[3], const double plane[3])
{
    double t[3];
    if (!unit(ax[0], line))
        return 0;
    cross(t, plane, ax[0]);
    if (!unit(ax[1], t))
        return 0;
    cross(ax[2], ax[0], ax[1]);
    return 1;
}

/* One REPLACE4 pass on p[0..3] (n frames each, NaN missing), averages over
 * every frame where the local position exists. */
static void naive_r4(double *p[4], size_t n)
{
    double *pred[4];
    for (int k = 0; k < 4; k++) {
        pred[k] = malloc(n * 3 * sizeof(double));
        double sum[3] = {0, 0, 0};
        size_t m = 0;
        for (int pass = 0; pass < 2; pass++)
            for (size_t i = 0; i < n; i++) {
                const double *o = p[(k + 2) % 4] + 3 * i, *l = p[(k + 1) % 4] + 3 * i,
                             *q = p[(k + 3) % 4] + 3 * i, *x = p[k] + 3 * i;
                double line[3], plane[3], ax[3][3];
                for (int j = 0; j < 3; j++) {
                    line[j] = l[j] - o[j];
                    plane[j] = o[j] - q[j];
                }
                int ok = subframe(ax, line, plane) && !isnan(o[0]);
                if (pass == 0) {
                    if (!ok || isnan(x[0]))
                        continue;
                    for (int r = 0; r < 3; r++)
                        sum[r] += ax[r][0] * (x[0] - o[0]) + ax[r][1] * (x[1] - o[1]) +
                                  ax[r][2] * (x[2] - o[2]);
                    m++;
                } else {
                    for (int j = 0; j < 3; j++)
                        pred[k][3 * i + j] = ok && m ? o[j] + (ax[0][j] * sum[0] +
                                                               ax[1][j] * sum[1] +
                                                               ax[2][j] * sum[2]) / (double)m
                                                     : NAN;
                }
            }
    }
    for (int k = 0; k < 4; k++) {
        for (size_t i = 0; i < n; i++) {
            double *x = p[k] + 3 * i, *v = pred[k] + 3 * i;
            for (int j = 0; j < 3; j++)
                if (isnan(x[0]))
                    x[j] = v[j];
                else if (!isnan(v[0]))
                    x[j] = (x[j] + v[j]) / 2;
        }
        free(pred[k]);
    }
}

/* The heel of `runs` runs: HEE passed through naive_r4 with raw LCA, STL,
 * CPG each time; malloc'd n * 3. */
static double *naive_heel(const ofm_trial *t, int side, int runs)
{
    size_t n = t->nframes, bytes = n * 3 * sizeof(double);
    static const char *const nm[4] = {"HEE", "LCA", "STL", "CPG"};
    double *h = malloc(bytes), *q[4];
    char full[16];
    snprintf(full, sizeof full, "%cHEE", side ? 'R' : 'L');
    memcpy(h, ofm_trial_marker(t, full), bytes);
    for (int r = 0; r < runs; r++) {
        q[0] = h;
        for (int k = 1; k < 4; k++) {
            snprintf(full, sizeof full, "%c%s", side ? 'R' : 'L', nm[k]);
            q[k] = malloc(bytes);
            memcpy(q[k], ofm_trial_marker(t, full), bytes);
        }
        naive_r4(q, n);
        for (int k = 1; k < 4; k++)
            free(q[k]);
    }
    return h;
}

/* Largest distance between an output channel and a trajectory. */
static double max_dist(const ofm_outputs *o, const char *name, const double *x)
{
    const ofm_channel *ch = ofm_outputs_find(o, name);
    double w = -1;
    for (size_t i = 0; ch && i < o->nframes; i++) {
        double d = 0;
        for (int j = 0; j < 3; j++)
            d += (ch->xyz[3 * i + j] - x[3 * i + j]) * (ch->xyz[3 * i + j] - x[3 * i + j]);
        if (sqrt(d) > w)
            w = sqrt(d);
    }
    return ch ? w : INFINITY;
}

static void test_reruns(const ofm_synth *sy, const ofm_calib *cal)
{
    ofm_error err;
    const int K[2] = {3, 2};
    /* the walk with an HE1 as K runs of the older pipeline left it */
    ofm_trial *t = ofm_trial_new(sy->dyn->nframes, sy->dyn->rate, sy->dyn->first_frame);
    for (size_t m = 0; t && m < sy->dyn->nmarkers; m++) {
        double *x = ofm_trial_add_marker(t, sy->dyn->names[m], &err);
        memcpy(x, sy->dyn->xyz + m * sy->dyn->nframes * 3, t->nframes * 3 * sizeof *x);
    }
    double *heel[2][4] = {{NULL}};
    for (int side = 0; side < 2; side++) {
        for (int r = 1; r <= 3; r++)
            heel[side][r] = naive_heel(sy->dyn, side, r);
        char n[8];
        snprintf(n, sizeof n, "%cHE1", side ? 'R' : 'L');
        double *x = ofm_trial_add_marker(t, n, &err);
        memcpy(x, heel[side][K[side]], t->nframes * 3 * sizeof *x);
    }
    /* the passes of the library against the naive ones, and detection */
    ofm_pts *p = malloc(sizeof *p);
    ofm_pts_init(p, t->nframes);
    CHECK(ofm_pts_load_trial(p, t, &err) == OFM_OK);
    for (int side = 0; side < 2; side++) {
        ofm_heel_hist h;
        ofm_heel_hist_init(&h);
        CHECK(ofm_heel_hist_add(&h, p, side, &err) == OFM_OK);
        int k, best;
        double dev, d[OFM_VICON_RERUNS_MAX], avg[OFM_VICON_RERUNS_MAX][4][3];
        CHECK(ofm_heel_detect(&h, &k, &best, &dev, &err) == OFM_OK);
        CHECK_MSG(k == K[side] && best == K[side] && dev < 1e-9,
                  "side %d: k %d best %d dev %g (want %d)", side, k, best, dev, K[side]);
        CHECK(ofm_heel_passes(&h, 3, avg, d, &err) == OFM_OK);
        for (int r = 0; r < 3; r++) /* a pass from K: the heel moves */
            CHECK_MSG(r + 1 == K[side] ? d[r] < 1e-9 : d[r] > 10 * OFM_RERUNS_FIT_MM,
                      "side %d pass %d: %g mm from HE1", side, r + 1, d[r]);
        ofm_heel_hist_free(&h);
    }
    ofm_pts_free(p);
    free(p);
    /* the same from a C3D (float samples: HE1 within storage precision) */
    ofm_c3d *c = NULL;
    CHECK(ofm_synth_trial_to_c3d(t, &sy->settings, &c, &err) == OFM_OK);
    ofm_reruns r;
    CHECK(c && ofm_reruns_of_c3d(c, "synth.c3d", &r, &err) == OFM_OK);
    CHECK_MSG(c && r.compared[0] && r.compared[1] && r.k[0] == 3 && r.k[1] == 2 &&
                  r.dev[0] < OFM_RERUNS_FIT_MM && r.dev[1] < OFM_RERUNS_FIT_MM,
              "C3D: k %d %d dev %g %g", r.k[0], r.k[1], r.dev[0], r.dev[1]);
    ofm_c3d_free(c);

    /* the model: the heel it rebuilds (HDF0 = HE0, also written as HE1) */
    ofm_settings s;
    ofm_settings_init(&s);
    s.plugin = OFM_PLUGIN_LEGACY;
    ofm_outputs *o[4] = {NULL, NULL, NULL, NULL}; /* runs 1, 2, 3, auto */
    for (int runs = 1; runs <= 4; runs++) {
        s.vicon_reruns = runs == 4 ? 0 : runs;
        int rc = ofm_process_dynamic(t, cal, &s, &o[runs - 1], &err);
        CHECK_MSG(rc == OFM_OK, "ViconReruns %d: %s", s.vicon_reruns, rc ? err.msg : "");
    }
    for (int side = 0; o[0] && o[1] && o[2] && side < 2; side++) {
        char hdf[8], he1[8];
        snprintf(hdf, sizeof hdf, "%cHDF0", side ? 'R' : 'L');
        snprintf(he1, sizeof he1, "%cHE1", side ? 'R' : 'L');
        for (int runs = 1; runs <= 3; runs++) {
            double d = max_dist(o[runs - 1], hdf, heel[side][runs]);
            CHECK_MSG(d < 1e-9, "%s after %d runs: %g mm from the naive REPLACE4", hdf,
                      runs, d);
            CHECK(max_dist(o[runs - 1], he1, heel[side][runs]) < 1e-9);
        }
    }
    if (o[3] && o[2] && o[1]) {
        /* auto: 3 runs on the left, 2 on the right, said */
        for (size_t ch = 0; ch < o[3]->nchannels; ch++) {
            const ofm_channel *a = &o[3]->channels[ch];
            const ofm_channel *want = ofm_outputs_find(a->name[0] == 'L' ? o[2] : o[1],
                                                       a->name);
            if (a->name[0] != 'L' && a->name[0] != 'R')
                continue;
            CHECK_MSG(want && memcmp(a->xyz, want->xyz, o[3]->nframes * 3 *
                                                            sizeof(double)) == 0,
                      "auto: %s is not the one of its foot's K runs", a->name);
        }
        CHECK_MSG(strstr(o[3]->warning, "left heel as after 3 runs") &&
                      strstr(o[3]->warning, "right heel as after 2 runs") &&
                      strstr(o[3]->warning, "its HE1 shows 3"),
                  "warning: %s", o[3]->warning);
        /* more runs, another hindfoot: the re-runs matter */
        const ofm_channel *h1 = ofm_outputs_find(o[0], "LHFTBA");
        const ofm_channel *h3 = ofm_outputs_find(o[2], "LHFTBA");
        double w = 0;
        for (size_t i = 0; h1 && h3 && i < o[0]->nframes * 3; i++)
            w = fmax(w, fabs(h1->xyz[i] - h3->xyz[i]));
        CHECK_MSG(w > 1e-3, "1 and 3 runs: LHFTBA differs by %g deg only", w);
    }
    for (int k = 0; k < 4; k++)
        ofm_outputs_free(o[k]);
    /* the 2020 plug-in smoothed nothing twice: more runs refused */
    s.plugin = OFM_PLUGIN_2020;
    s.vicon_reruns = 2;
    ofm_outputs *x = NULL;
    int rc = ofm_process_dynamic(t, cal, &s, &x, &err);
    CHECK_MSG(rc == OFM_EUSAGE && strstr(err.msg, "ViconReruns 2"), "2020 + 2 runs: %d %s",
              rc, rc ? err.msg : "");
    ofm_outputs_free(x);
    for (int side = 0; side < 2; side++)
        for (int k = 1; k <= 3; k++)
            free(heel[side][k]);
    ofm_trial_free(t);
}

/* ---- a turning walk -------------------------------------------------------- */

/* The trial a then b (the same markers), frames renumbered from 1. */
static ofm_trial *concat(const ofm_trial *a, const ofm_trial *b)
{
    ofm_error err;
    size_t n = a->nframes + b->nframes;
    ofm_trial *t = ofm_trial_new(n, a->rate, 1);
    for (size_t m = 0; t && m < a->nmarkers; m++) {
        const double *y = ofm_trial_marker(b, a->names[m]);
        double *x = ofm_trial_add_marker(t, a->names[m], &err);
        if (!x || !y)
            continue;
        memcpy(x, a->xyz + m * a->nframes * 3, a->nframes * 3 * sizeof *x);
        memcpy(x + a->nframes * 3, y, b->nframes * 3 * sizeof *x);
    }
    return t;
}

/* Output signs of a channel (right side; the left flips y and z) and the
 * x offset: out = raw * sign + offset. */
static void raw_of(double raw[3], const double out[3], const char *name)
{
    int left = name[0] == 'L';
    int hf = strstr(name, "HFTFL") != NULL; /* HFTFL: -x + 90; else TIBA: + */
    double sg[3] = {hf ? -1 : 1, 1, 1}, off = hf ? 90 : 0;
    if (left)
        sg[1] = -sg[1], sg[2] = -sg[2];
    raw[0] = (out[0] - off) / sg[0];
    raw[1] = out[1] / sg[1];
    raw[2] = out[2] / sg[2];
}

/* M = Ry(a) Rx(b) Rz(c) of raw angles (degrees). */
static void rot(double m[3][3], const double r[3])
{
    const double rad = 3.14159265358979323846 / 180;
    double a = r[0] * rad, b = r[1] * rad, c = r[2] * rad;
    double ry[3][3] = {{cos(a), 0, sin(a)}, {0, 1, 0}, {-sin(a), 0, cos(a)}};
    double rx[3][3] = {{1, 0, 0}, {0, cos(b), -sin(b)}, {0, sin(b), cos(b)}};
    double rz[3][3] = {{cos(c), -sin(c), 0}, {sin(c), cos(c), 0}, {0, 0, 1}};
    double t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            t[i][j] = 0;
            for (int k = 0; k < 3; k++)
                t[i][j] += ry[i][k] * rx[k][j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            m[i][j] = 0;
            for (int k = 0; k < 3; k++)
                m[i][j] += t[i][k] * rz[k][j];
        }
}

static double rot_diff(const double r1[3], const double r2[3])
{
    double a[3][3], b[3][3], w = 0;
    rot(a, r1);
    rot(b, r2);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            w = fmax(w, fabs(a[i][j] - b[i][j]));
    return w;
}

static double unwrap(double x, double prev)
{
    while (x - prev > 180)
        x -= 360;
    while (x - prev < -180)
        x += 360;
    return x;
}

typedef struct slicer {
    const ofm_trial *t;
} slicer;

static int slice(void *ctx, size_t f0, size_t n, ofm_trial **out, ofm_error *err)
{
    const ofm_trial *t = ((slicer *)ctx)->t;
    ofm_trial *b = ofm_trial_new(n, t->rate, t->first_frame + (long)f0);
    for (size_t i = 0; b && i < t->nmarkers; i++) {
        double *x = ofm_trial_add_marker(b, t->names[i], err);
        if (!x) {
            ofm_trial_free(b);
            return OFM_ENOMEM;
        }
        memcpy(x, t->xyz + (i * t->nframes + f0) * 3, n * 3 * sizeof *x);
    }
    *out = b;
    return b ? OFM_OK : OFM_ENOMEM;
}

static void test_turn(void)
{
    ofm_synth *a = make_synth(OFM_SYNTH_POS_Y, 0), *b = make_synth(OFM_SYNTH_NEG_Y, 0);
    if (!a || !b) {
        ofm_synth_free(a);
        ofm_synth_free(b);
        return;
    }
    ofm_error err;
    ofm_calib *cal = NULL;
    CHECK(ofm_calibrate(a->stat, &a->settings, &cal, &err) == OFM_OK);
    ofm_trial *t = concat(a->dyn, b->dyn);
    ofm_settings s;
    ofm_settings_init(&s);
    s.plugin = OFM_PLUGIN_LEGACY;
    ofm_outputs *turn = NULL, *alone = NULL, *v2020 = NULL;
    CHECK(ofm_process_dynamic(t, cal, &s, &turn, &err) == OFM_OK);
    CHECK(ofm_process_dynamic(b->dyn, cal, &s, &alone, &err) == OFM_OK);
    s.plugin = OFM_PLUGIN_2020;
    CHECK(ofm_process_dynamic(t, cal, &s, &v2020, &err) == OFM_OK);
    size_t n1 = a->dyn->nframes, n2 = b->dyn->nframes;
    static const char *const chans[] = {"LTIBA", "RTIBA", "LHFTFL", "RHFTFL"};
    for (size_t c = 0; turn && alone && v2020 && c < 4; c++) {
        const ofm_channel *x = ofm_outputs_find(turn, chans[c]);
        const ofm_channel *y = ofm_outputs_find(alone, chans[c]);
        const ofm_channel *z = ofm_outputs_find(v2020, chans[c]);
        CHECK(x && y && z);
        if (!x || !y || !z)
            continue;
        /* the -Y half: the rotation of the -Y walk alone (the lab frame of
         * that frame), which the 2020 rules' one frame for the trial miss */
        double worst = 0, worst2020 = 0, jump = 0;
        for (size_t i = 0; i < n2; i++) {
            double r1[3], r2[3], r3[3];
            raw_of(r1, x->xyz + 3 * (n1 + i), chans[c]);
            raw_of(r2, y->xyz + 3 * i, chans[c]);
            raw_of(r3, z->xyz + 3 * (n1 + i), chans[c]);
            worst = fmax(worst, rot_diff(r1, r2));
            worst2020 = fmax(worst2020, rot_diff(r3, r2));
        }
        CHECK_MSG(worst < 1e-9, "%s: the -Y half's rotations differ by %g", chans[c], worst);
        CHECK_MSG(worst2020 > 0.5, "%s: the 2020 rules' trial-wide frame gives the "
                  "-Y half's rotations too (%g)", chans[c], worst2020);
        /* at the turn: the solution with the smaller largest change from
         * the frame before (both computed here from the -Y walk alone) */
        double p[3], q[3], cand[2][3], d[2] = {0, 0};
        raw_of(p, x->xyz + 3 * (n1 - 1), chans[c]);
        raw_of(q, y->xyz, chans[c]);
        double alt[3] = {q[0] + 180, 180 - q[1], q[2] + 180};
        for (int k = 0; k < 3; k++) {
            cand[0][k] = unwrap(q[k], p[k]);
            cand[1][k] = unwrap(alt[k], p[k]);
            d[0] = fmax(d[0], fabs(cand[0][k] - p[k]));
            d[1] = fmax(d[1], fabs(cand[1][k] - p[k]));
        }
        double got[3];
        raw_of(got, x->xyz + 3 * n1, chans[c]);
        int want = d[1] < d[0];
        double e = 0;
        for (int k = 0; k < 3; k++) /* TIBA's third may be wrapped by 360 */
            e = fmax(e, fabs(unwrap(got[k], cand[want][k]) - cand[want][k]));
        CHECK_MSG(e < 1e-9, "%s at the turn: not the nearer solution (%g off; "
                  "changes %g / %g)", chans[c], e, d[0], d[1]);
        /* and continuous after it */
        for (size_t i = n1 + 1; i < n1 + n2; i++)
            for (int k = 0; k < 3; k++) {
                double u = x->xyz[3 * i + k], v = x->xyz[3 * (i - 1) + k];
                double dd = fabs(k == 2 && strstr(chans[c], "TIBA") ? unwrap(u, v) - v
                                                                     : u - v);
                jump = fmax(jump, dd);
            }
        CHECK_MSG(jump < 20, "%s: jumps by %g deg after the turn", chans[c], jump);
    }
    /* blocks of any size: the whole trial's bits */
    s.plugin = OFM_PLUGIN_LEGACY;
    const size_t sizes[] = {1, 7, 64, t->nframes - 1};
    for (size_t k = 0; turn && k < sizeof sizes / sizeof sizes[0]; k++) {
        slicer sl = {t};
        ofm_stream *st = NULL;
        int rc = ofm_stream_open(slice, &sl, t->nframes, t->rate, t->first_frame, cal,
                                 &s, sizes[k], &st, &err);
        CHECK_MSG(rc == OFM_OK, "block %zu: %s", sizes[k], rc ? err.msg : "");
        const ofm_outputs *blk;
        size_t f = 0;
        long bad = 0;
        while (rc == OFM_OK && ofm_stream_next(st, &blk, &err) == OFM_OK && blk) {
            for (size_t c = 0; c < blk->nchannels && c < turn->nchannels; c++)
                bad += memcmp(blk->channels[c].xyz, turn->channels[c].xyz + 3 * f,
                              blk->nframes * 3 * sizeof(double)) != 0;
            bad += blk->nchannels != turn->nchannels;
            f += blk->nframes;
        }
        CHECK_MSG(bad == 0 && f == t->nframes, "block %zu: %ld channel blocks differ",
                  sizes[k], bad);
        ofm_stream_close(st);
    }
    ofm_outputs_free(turn);
    ofm_outputs_free(alone);
    ofm_outputs_free(v2020);
    ofm_trial_free(t);
    ofm_calib_free(cal);
    ofm_synth_free(a);
    ofm_synth_free(b);
}

int main(void)
{
    test_settings();
    test_calib_parsing();
    ofm_synth *sy = make_synth(OFM_SYNTH_POS_X, 0.8);
    ofm_calib *cal = NULL;
    ofm_error err;
    if (sy && ofm_calibrate(sy->stat, &sy->settings, &cal, &err) == OFM_OK) {
        test_unused_points(sy, cal);
        test_reruns(sy, cal);
    } else {
        CHECK_MSG(0, "synthetic calibration: %s", err.msg);
    }
    ofm_calib_free(cal);
    ofm_synth_free(sy);
    test_turn();
    return test_finish();
}
