/*
 * test_kinetics_process.c — Plug-in Gait kinetics through the command line
 * (ofm dynamic --pig only, the combined pass of src/process/): the output
 * C3D's L/R Ankle/Knee/Hip Force, Moment, Power, GroundReactionForce,
 * GroundReactionMoment and NormalisedGRF against Vicon's own in the input
 * (shared data: the 13 Vicon-processed walks with force plates and Plug-in
 * Gait kinetics, run from their stored subject values, the automatic plate
 * assignment), frame by frame: worst |error| per channel and validity. The
 * bounds are test_kinetics_vicon's (the same chain; the output's float32
 * storage adds at most half a unit in the last place, 5e-4 N.mm/kg on a
 * ground moment of 1e4). Also: Vicon's groups and units, the assignment
 * in OFM_QUALITY:FORCE_PLATES, the CSV columns; --kinetics off writes none
 * (Vicon's channels of the input pass through untouched); --plates as the
 * automatic one gives the same numbers; a bad --plates is exit 2 naming
 * it; a trial without plates (Default) gets none; the library's
 * whole-trial pass (ofm_process_trial_c3d, the bindings' path) gives the
 * samples the command line's blocks wrote. Prints the per-channel
 * table of docs/kinetics.md.
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/process.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* force N/kg, moment N.mm/kg, power W/kg (test_kinetics_vicon's) */
static const double tol_joint[3] = {3e-6, 2e-3, 4e-6};
#define TOL_GRF 2e-6
#define TOL_GRM 1.5e-3
#define TOL_NGRF 2.5e-5

typedef struct trial {
    const char *name;
    long known_mis_left; /* a joint-channel frame Vicon's validity differs */
} trial;

static const trial trials[] = {
    {"gaitalytics_test_small", -1},
    {"biomechZoo_HC002D06", -1},
    {"biomechZoo_HC030A05", -1},
    {"biomechZoo_HC031A06", -1},
    {"biomechZoo_HC032A03", -1},
    {"biomechZoo_HC033A10", -1},
    {"biomechZoo_HC036A10", -1},
    {"biomechZoo_HC038A11", -1},
    {"biomechZoo_HC039A17", -1},
    {"biomechZoo_HC040A14", -1},
    {"biomechZoo_HC044A15", -1},
    {"biomechZoo_HC050A11", -1},
    {"biomechZoo_HC055A09", -1},
};
#define NTRIALS (sizeof trials / sizeof trials[0])

#define CHANNELS test_kinetic_channels

static double worst[24];
static long worst_mis[24];

/* Is name among the strings of group:param? */
static int in_list(const ofm_c3d *c, const char *group, const char *param, const char *name)
{
    char buf[256];
    for (size_t i = 0; ofm_c3d_param_string(c, group, param, i, buf, sizeof buf) == 0; i++)
        if (strcmp(buf, name) == 0)
            return 1;
    return 0;
}

static void tolerance(const trial *t, size_t ch, double *tol, long *known)
{
    const char *n = CHANNELS[ch];
    int side = n[0] == 'R';
    *known = -1;
    if (strstr(n, "GroundReactionForce"))
        *tol = TOL_GRF;
    else if (strstr(n, "GroundReactionMoment"))
        *tol = TOL_GRM;
    else if (strstr(n, "NormalisedGRF"))
        *tol = TOL_NGRF;
    else {
        int q = strstr(n, "Force") ? 0 : strstr(n, "Moment") ? 1 : 2;
        *tol = tol_joint[q];
        if (side == 0)
            *known = t->known_mis_left;
    }
}

/* Compare our channel (out) with Vicon's (in). */
static void compare(const trial *t, const ofm_c3d *in, const ofm_c3d *out, size_t ch)
{
    long pi = test_point_of(in, CHANNELS[ch]), po = test_point_of(out, CHANNELS[ch]);
    CHECK_MSG(pi >= 0 && po >= 0, "%s: %s missing (input %ld, output %ld)", t->name,
              CHANNELS[ch], pi, po);
    if (pi < 0 || po < 0 || in->nframes != out->nframes)
        return;
    double tol, mx = 0;
    long known, mis = 0;
    tolerance(t, ch, &tol, &known);
    for (size_t f = 0; f < in->nframes; f++) {
        const float *a = ofm_c3d_sample(out, f, (size_t)po), *b = ofm_c3d_sample(in, f, (size_t)pi);
        int va = ofm_c3d_sample_valid(a), vb = ofm_c3d_sample_valid(b);
        if (va != vb) {
            mis += (long)f != known;
            continue;
        }
        if (!va)
            continue;
        for (int k = 0; k < 3; k++) {
            double d = fabs((double)a[k] - (double)b[k]);
            mx = d > mx ? d : mx;
        }
    }
    if (known >= 0) {
        const float *a = ofm_c3d_sample(out, (size_t)known, (size_t)po);
        const float *b = ofm_c3d_sample(in, (size_t)known, (size_t)pi);
        CHECK_MSG(ofm_c3d_sample_valid(a) != ofm_c3d_sample_valid(b),
                  "%s %s: the known validity frame %ld agrees now: update the test",
                  t->name, CHANNELS[ch], known);
    }
    CHECK_MSG(mis == 0, "%s %s: %ld frames valid on one side only", t->name, CHANNELS[ch], mis);
    CHECK_MSG(mx <= tol, "%s %s: max |error| %.3g > %.3g", t->name, CHANNELS[ch], mx, tol);
    printf("  %-22s max %.2e  mismatches %ld\n", CHANNELS[ch], mx, mis);
    if (mx > worst[ch])
        worst[ch] = mx;
    worst_mis[ch] += mis;
}

static char *tmp_path(const char *name)
{
    static char buf[32][512]; /* a ring: each function uses fewer */
    static int k;
    k = (k + 1) % 32;
    snprintf(buf[k], sizeof buf[k], "%s/%s", test_tmpdir(), name);
    return buf[k];
}

static void run_trial(const trial *t)
{
    char rel[128];
    snprintf(rel, sizeof rel, "data/events/%s.c3d", t->name);
    char input[512];
    snprintf(input, sizeof input, "%s", test_shared_path(rel));
    const char *oc3d = tmp_path("k.c3d"), *ocsv = tmp_path("k.csv"), *oerr = tmp_path("k.err");
    const char *blank = tmp_path("blank.c3d");
    ofm_c3d *in = NULL, *out = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    /* the trial with Vicon's kinetic channels invalid in every frame: what
     * the output holds there is ours */
    int rc = ofm_c3d_read(input, &in, &err);
    for (size_t ch = 0; rc == 0 && ch < 24; ch++) {
        long p = test_point_of(in, CHANNELS[ch]);
        for (size_t f = 0; p >= 0 && f < in->nframes; f++) {
            float *sm = ofm_c3d_sample(in, f, (size_t)p);
            sm[0] = sm[1] = sm[2] = 0.0f;
            sm[3] = -1.0f;
        }
    }
    if (rc == 0)
        rc = ofm_c3d_write(in, blank, &err);
    ofm_c3d_free(in);
    in = NULL;
    CHECK_MSG(rc == 0, "%s: %s", t->name, err.msg);
    const char *argv[] = {"ofm", "dynamic", blank, "--pig", "only", "-o", oc3d, "--csv", ocsv,
                          NULL};
    rc = rc ? rc : test_run_cli(argv, NULL, oerr);
    CHECK_MSG(rc == 0, "%s: ofm dynamic --pig only exit %d", t->name, rc);
    if (rc != 0 || ofm_c3d_read(input, &in, &err) != 0 || ofm_c3d_read(oc3d, &out, &err) != 0) {
        CHECK_MSG(0, "%s: %s", t->name, err.msg);
        ofm_c3d_free(in);
        return;
    }
    char fp[256] = "";
    ofm_c3d_param_string(out, "OFM_QUALITY", "FORCE_PLATES", 0, fp, sizeof fp);
    printf("%s: %s\n", t->name, fp);
    CHECK_MSG(strstr(fp, "(automatic)") && !strstr(fp, "undecided"),
              "%s: OFM_QUALITY:FORCE_PLATES '%s'", t->name, fp);
    char *msg = test_read_file(oerr, NULL);
    CHECK_MSG(msg && strstr(msg, "Plug-in Gait kinetics: force plates"),
              "%s: stderr does not give the plates: %s", t->name, msg ? msg : "");
    free(msg);
    for (size_t ch = 0; ch < 24; ch++) {
        compare(t, in, out, ch);
        const char *list = strstr(CHANNELS[ch], "Power") ? "POWERS"
                           : strstr(CHANNELS[ch], "Moment") ? "MOMENTS" : "FORCES";
        CHECK_MSG(in_list(out, "POINT", list, CHANNELS[ch]), "%s: %s not in POINT:%s",
                  t->name, CHANNELS[ch], list);
    }
    char u[16];
    CHECK(ofm_c3d_param_string(out, "POINT", "FORCE_UNITS", 0, u, sizeof u) == 0 &&
          strcmp(u, "N") == 0);
    CHECK(ofm_c3d_param_string(out, "POINT", "MOMENT_UNITS", 0, u, sizeof u) == 0 &&
          strcmp(u, "Nmm") == 0);
    CHECK(ofm_c3d_param_string(out, "POINT", "POWER_UNITS", 0, u, sizeof u) == 0 &&
          strcmp(u, "W") == 0);
    char *csv = test_read_file(ocsv, NULL);
    char *eol = csv ? strchr(csv, '\n') : NULL;
    if (eol)
        *eol = '\0';
    CHECK_MSG(csv && strstr(csv, ",LAnklePower_X,LAnklePower_Y,LAnklePower_Z") &&
                  strstr(csv, ",RNormalisedGRF_Z"),
              "%s: the CSV lacks the kinetic columns", t->name);
    free(csv);
    ofm_c3d_free(in);
    ofm_c3d_free(out);
}

/* The same samples of point name in a and b (bitwise). */
static int same_point(const ofm_c3d *a, const ofm_c3d *b, const char *name)
{
    long pa = test_point_of(a, name), pb = test_point_of(b, name);
    if (pa < 0 || pb < 0 || a->nframes != b->nframes)
        return 0;
    for (size_t f = 0; f < a->nframes; f++)
        if (memcmp(ofm_c3d_sample(a, f, (size_t)pa), ofm_c3d_sample(b, f, (size_t)pb),
                   4 * sizeof(float)) != 0)
            return 0;
    return 1;
}

static void options(void)
{
    char input[512];
    snprintf(input, sizeof input, "%s", test_shared_path("data/events/biomechZoo_HC002D06.c3d"));
    const char *oc3d = tmp_path("o.c3d"), *ocsv = tmp_path("o.csv"), *oerr = tmp_path("o.err");
    ofm_c3d *in = NULL, *out = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK(ofm_c3d_read(input, &in, &err) == 0);

    /* off: Vicon's channels of the input untouched, no assignment, no columns */
    const char *off[] = {"ofm", "dynamic", input, "--pig", "only", "--kinetics", "off",
                         "-o", oc3d, "--csv", ocsv, NULL};
    CHECK(test_run_cli(off, NULL, oerr) == 0);
    if (in && ofm_c3d_read(oc3d, &out, &err) == 0) {
        char fp[256];
        CHECK_MSG(ofm_c3d_param_string(out, "OFM_QUALITY", "FORCE_PLATES", 0, fp, sizeof fp) != 0,
                  "--kinetics off: FORCE_PLATES written");
        for (size_t ch = 0; ch < 24; ch++)
            CHECK_MSG(same_point(in, out, CHANNELS[ch]),
                      "--kinetics off: %s differs from the input's", CHANNELS[ch]);
        ofm_c3d_free(out);
        out = NULL;
    }
    char *csv = test_read_file(ocsv, NULL);
    CHECK_MSG(csv && !strstr(csv, "Force") && !strstr(csv, "Moment") && !strstr(csv, "Power"),
              "--kinetics off: kinetic columns in the CSV");
    free(csv);

    /* --plates as the automatic assignment: the same samples, "(given)" */
    const char *oc3d2 = tmp_path("g.c3d");
    const char *auto_[] = {"ofm", "dynamic", input, "--pig", "only", "-o", oc3d, NULL};
    const char *given[] = {"ofm", "dynamic", input, "--pig", "only", "--plates", "L=1,R=2",
                           "-o", oc3d2, NULL};
    CHECK(test_run_cli(auto_, NULL, oerr) == 0);
    CHECK(test_run_cli(given, NULL, oerr) == 0);
    ofm_c3d *g = NULL;
    if (ofm_c3d_read(oc3d, &out, &err) == 0 && ofm_c3d_read(oc3d2, &g, &err) == 0) {
        for (size_t ch = 0; ch < 24; ch++)
            CHECK_MSG(same_point(out, g, CHANNELS[ch]), "--plates L=1,R=2: %s differs",
                      CHANNELS[ch]);
        char fp[256] = "";
        ofm_c3d_param_string(g, "OFM_QUALITY", "FORCE_PLATES", 0, fp, sizeof fp);
        CHECK_MSG(strstr(fp, "L=1,R=2 (given)") != NULL, "--plates: FORCE_PLATES '%s'", fp);
    }
    ofm_c3d_free(g);
    g = NULL;
    /* the whole-trial pass of the library (Python, MEX): the same channels */
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    ofm_process_info info;
    ofm_settings over;
    ofm_settings_init(&over);
    CHECK(ofm_settings_set(&over, "PiG", "only", &err) == 0);
    CHECK_MSG(in && ofm_session_calib_from_c3d(in, input, &cal, &err) == 0 &&
                  ofm_process_trial_c3d(in, input, cal, &over, &over, 0, &o, &info, &err) == 0,
              "whole trial: %s", err.msg);
    if (o && out) {
        CHECK(info.kinetics == 1 && strstr(info.kinetics_note, "L=1,R=2 (automatic)"));
        CHECK(o->quality && strstr(o->quality->force_plates, "L=1,R=2 (automatic)"));
        for (size_t ch = 0; ch < 24; ch++) {
            const ofm_channel *k = ofm_outputs_find(o, CHANNELS[ch]);
            long p = test_point_of(out, CHANNELS[ch]);
            long diff = k && p >= 0 ? 0 : -1;
            for (size_t f = 0; k && p >= 0 && f < out->nframes; f++) {
                const float *sm = ofm_c3d_sample(out, f, (size_t)p);
                int valid = !isnan(k->xyz[3 * f]);
                if (valid != (ofm_c3d_sample_valid(sm) != 0))
                    diff++;
                else if (valid)
                    for (int a = 0; a < 3; a++)
                        diff += (float)k->xyz[3 * f + a] != sm[a];
            }
            CHECK_MSG(diff == 0, "whole trial %s: %ld samples differ from the blocks'",
                      CHANNELS[ch], diff);
        }
    }
    ofm_outputs_free(o);
    ofm_calib_free(cal);
    ofm_c3d_free(out);
    out = NULL;

    /* --plates giving the right foot nothing: its kinetics invalid in its
     * stance, the left's as before */
    const char *left[] = {"ofm", "dynamic", input, "--pig", "only", "--plates", "L=1,R=-",
                          "-o", oc3d2, NULL};
    CHECK(test_run_cli(left, NULL, oerr) == 0);
    if (ofm_c3d_read(oc3d2, &g, &err) == 0) {
        CHECK(same_point(in, g, "LAnkleMoment") == 0); /* ours, not the input's */
        long p = test_point_of(g, "RGroundReactionForce");
        size_t valid = 0;
        for (size_t f = 0; p >= 0 && f < g->nframes; f++)
            valid += ofm_c3d_sample_valid(ofm_c3d_sample(g, f, (size_t)p)) != 0;
        CHECK_MSG(p >= 0 && valid == 0, "--plates L=1,R=-: %zu right GRF frames", valid);
        ofm_c3d_free(g);
    }

    /* a bad --plates: exit 2, naming it */
    static const char *const bad[] = {"L=3", "X=1", "L=1,R=1", "L=0"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *argv[] = {"ofm", "dynamic", input, "--pig", "only", "--plates", bad[i],
                              "-o", tmp_path("bad.c3d"), NULL};
        int rc = test_run_cli(argv, NULL, oerr);
        char *msg = test_read_file(oerr, NULL);
        CHECK_MSG(rc == 2 && msg && strstr(msg, "--plates") && strstr(msg, bad[i]),
                  "--plates %s: exit %d, '%s'", bad[i], rc, msg ? msg : "");
        free(msg);
        CHECK_MSG(!test_exists(tmp_path("bad.c3d")), "--plates %s: an output written", bad[i]);
    }
    /* a bad --kinetics */
    const char *badk[] = {"ofm", "dynamic", input, "--pig", "only", "--kinetics", "maybe",
                          "-o", tmp_path("bad.c3d"), NULL};
    CHECK(test_run_cli(badk, NULL, oerr) == 2);
    ofm_c3d_free(in);

    /* no force plates (Default's walk): none with auto, an error with on */
    char dflt[512];
    snprintf(dflt, sizeof dflt, "%s",
             test_shared_path("data/openofm/Default/dynamic_processed.c3d"));
    const char *np[] = {"ofm", "dynamic", dflt, "--pig", "only", "--set", "Bodymass=70",
                        "-o", oc3d, NULL};
    CHECK(test_run_cli(np, NULL, oerr) == 0);
    if (ofm_c3d_read(oc3d, &out, &err) == 0) {
        char fp[256];
        CHECK(ofm_c3d_param_string(out, "OFM_QUALITY", "FORCE_PLATES", 0, fp, sizeof fp) != 0);
        ofm_c3d *din = NULL; /* Vicon's inertial kinetics pass through */
        CHECK(ofm_c3d_read(dflt, &din, &err) == 0 && same_point(din, out, "LAnkleForce") &&
              same_point(din, out, "LHipMoment"));
        ofm_c3d_free(din);
        ofm_c3d_free(out);
    }
    const char *npon[] = {"ofm", "dynamic", dflt, "--pig", "only", "--set", "Bodymass=70",
                          "--kinetics", "on", "-o", tmp_path("bad.c3d"), NULL};
    int rc = test_run_cli(npon, NULL, oerr);
    char *msg = test_read_file(oerr, NULL);
    CHECK_MSG(rc == 5 && msg && strstr(msg, "force plate"), "--kinetics on without plates: "
              "exit %d, '%s'", rc, msg ? msg : "");
    free(msg);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("needs ../shared (Vicon-processed walks of data/events/ with force "
                  "plates and Plug-in Gait kinetics)");
    if (!getenv("OFM_CLI"))
        test_skip("needs OFM_CLI (run through ctest)");
    for (size_t i = 0; i < NTRIALS; i++)
        run_trial(&trials[i]);
    options();
    printf("\nworst over the %zu trials, |error| and validity "
           "mismatches:\n", NTRIALS);
    for (size_t ch = 0; ch < 24; ch++)
        printf("  %-22s %.2e  %ld\n", CHANNELS[ch], worst[ch], worst_mis[ch]);
    return test_finish();
}
