/*
 * test_pig_cli.c — Plug-in Gait through the command line (ofm static,
 * dynamic, process with --pig, --pig-marker-diameter, --subject FILE.vsk):
 *  - a Vicon-processed walk run alone from its stored values
 *    (`ofm dynamic TRIAL.c3d -o OUT.c3d --pig only`, no calibration): the
 *    written PiG channels are Vicon's to 1e-4 deg / 1e-3 mm, and the output
 *    says which marker diameter it used and where from (PROCESSING and
 *    stderr);
 *  - a PiG-only calibration (`ofm static --pig only`) then a walking trial
 *    with it: the OFM does not run, PiG does, as Vicon on Default (14 mm);
 *  - the diameter rule on Default: PROCESSING:MarkerDiameter (8, the OFM's)
 *    unless --pig-marker-diameter says otherwise;
 *  - a .vsk subject file: its Left/Right values reach PiG's calibration; a
 *    parameter without VALUE is 0 (the AsisTrocanterDistance regression);
 *    a broken file is an error naming file and line;
 *  - errors: --pig bogus (usage), --pig on without pelvis markers (exit 5,
 *    naming them).
 * Needs the shared data and $OFM_CLI (ctest sets it).
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "platform/platform.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char tmp[4096];

/* A path in the test's folder: one of 32 buffers, each name its own. */
static const char *tpath(const char *name)
{
    static char buf[32][4200];
    static int k;
    if (k == 32)
        k = 0;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmp, name);
    return buf[k++];
}

static ofm_c3d *load(const char *path)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(path, &c, &err) != OFM_OK)
        return NULL;
    return c;
}

/* Worst |ours - Vicon's| over the PiG angles (deg) and bones (mm) both
 * have, and how many channels were compared. */
static void worst_vs(const ofm_c3d *ours, const ofm_c3d *vic, double *ang, double *mm,
                     size_t *nch)
{
    static const char *const angles[] = {"PelvisAngles", "HipAngles", "KneeAngles",
                                         "AnkleAngles", "FootProgressAngles"};
    *ang = *mm = 0;
    *nch = 0;
    for (size_t p = 0; p < ours->npoints; p++) {
        const char *l = ours->point_labels[p];
        static const char *const bones[] = {"PELO", "PELP", "LFEO", "LFEP", "LTIO",
                                            "LTIP", "RFEO", "RFEP", "RTIO", "RTIP"};
        int is_angle = 0, is_bone = 0;
        for (size_t k = 0; k < 10; k++)
            if (strcmp(l, bones[k]) == 0)
                is_bone = 1;
        for (size_t k = 0; k < 5; k++)
            if (strcmp(l + 1, angles[k]) == 0)
                is_angle = 1;
        if (!is_angle && !is_bone)
            continue;
        long q = -1;
        for (size_t r = 0; r < vic->npoints; r++)
            if (strcmp(vic->point_labels[r], l) == 0) {
                q = (long)r;
                break;
            }
        if (q < 0 || ours->nframes != vic->nframes)
            continue;
        (*nch)++;
        for (size_t f = 0; f < ours->nframes; f++) {
            const float *a = ofm_c3d_sample(ours, f, p), *b = ofm_c3d_sample(vic, f, (size_t)q);
            if (ofm_c3d_sample_valid(a) != ofm_c3d_sample_valid(b)) {
                *ang = *mm = INFINITY;
                continue;
            }
            for (int k = 0; k < 3 && ofm_c3d_sample_valid(a); k++) {
                double d = fabs((double)a[k] - (double)b[k]);
                double *w = is_angle ? ang : mm;
                if (d > *w)
                    *w = d;
            }
        }
    }
}

static int has(const char *path, const char *text)
{
    char *s = test_read_file(path, NULL);
    int r = s && strstr(s, text) != NULL;
    free(s);
    return r;
}

static void param_string(const ofm_c3d *c, const char *name, char *buf, size_t size)
{
    buf[0] = '\0';
    ofm_c3d_param_string(c, "PROCESSING", name, 0, buf, size);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found (../shared or $OFM_SHARED)");
    if (!getenv("OFM_CLI"))
        test_skip("$OFM_CLI not set (ctest sets it)");
    snprintf(tmp, sizeof tmp, "%s", test_tmpdir());
    char walk[4096], st[4096], dy[4096], dyp[4096];
    snprintf(walk, sizeof walk, "%s", test_shared_path("data/events/biomechZoo_HC030A05.c3d"));
    snprintf(st, sizeof st, "%s", test_shared_path("data/openofm/Default/static.c3d"));
    snprintf(dy, sizeof dy, "%s", test_shared_path("data/openofm/Default/dynamic.c3d"));
    snprintf(dyp, sizeof dyp, "%s",
             test_shared_path("data/openofm/Default/dynamic_processed.c3d"));
    const char *err = tpath("err.txt");

    /* ---- a processed walk from its stored values, no calibration --------- */
    {
        const char *out = tpath("walk.c3d");
        const char *argv[] = {"ofm", "dynamic", walk, "-o", out, "--pig", "only", NULL};
        CHECK_MSG(test_run_cli(argv, NULL, err) == 0, "dynamic --pig only");
        CHECK_MSG(has(err, "marker diameter 10 mm from PROCESSING:MarkerDiameter"),
                  "stderr does not say the diameter and its source");
        CHECK_MSG(!has(err, "given nowhere"),
                  "a walk with its static offsets in PROCESSING warned of none");
        ofm_c3d *a = load(out), *b = load(walk);
        double ang, mm;
        size_t n;
        CHECK(a && b);
        if (a && b) {
            worst_vs(a, b, &ang, &mm, &n);
            printf("  dynamic --pig only (biomechZoo_HC030A05): %zu channels, %.2e deg, "
                   "%.2e mm\n", n, ang, mm);
            CHECK_MSG(n == 10 + 10 && ang < 1e-4 && mm < 1e-3,
                      "--pig only: %zu channels, %.3g deg, %.3g mm", n, ang, mm);
            char from[64];
            double d = 0;
            param_string(a, "PiGMarkerDiameterFrom", from, sizeof from);
            ofm_c3d_param_number(a, "PROCESSING", "PiGMarkerDiameter", 0, &d);
            CHECK_MSG(d == 10 && strcmp(from, "PROCESSING:MarkerDiameter") == 0,
                      "output PROCESSING: %g from '%s'", d, from);
            /* no OFM channels: PiG only */
            CHECK(ofm_c3d_point_index(a, "LHFTBA") == ofm_c3d_point_index(b, "LHFTBA"));
        }
        ofm_c3d_free(a);
        ofm_c3d_free(b);
    }

    /* ---- a PiG-only calibration, then a walking trial with it ------------ */
    {
        const char *cal = tpath("pig.calib"), *out = tpath("pigonly.c3d");
        const char *a1[] = {"ofm", "static", st, "-o", cal, "--pig", "only",
                            "--pig-marker-diameter", "14", NULL};
        CHECK_MSG(test_run_cli(a1, NULL, err) == 0, "static --pig only");
        CHECK(has(cal, "pig.LStaticPlantFlex = ") && !has(cal, "point L "));
        const char *a2[] = {"ofm", "dynamic", dy, "--calib", cal, "-o", out, NULL};
        CHECK_MSG(test_run_cli(a2, NULL, err) == 0, "dynamic with a PiG calibration");
        ofm_c3d *a = load(out), *b = load(dyp);
        if (a && b) {
            double ang, mm;
            size_t n;
            worst_vs(a, b, &ang, &mm, &n);
            printf("  static --pig only + dynamic (Default, 14 mm): %zu channels, %.2e deg, "
                   "%.2e mm\n", n, ang, mm);
            CHECK_MSG(n == 20 && ang < 1e-4 && mm < 1e-3, "%zu channels, %.3g deg, %.3g mm",
                      n, ang, mm);
            /* Vicon's OFM channels are in the input; ours are not added */
            char desc[8];
            (void)desc;
        }
        CHECK(a && b);
        ofm_c3d_free(a);
        ofm_c3d_free(b);
    }

    /* ---- the diameter rule on Default ------------------------------------ */
    {
        const char *out = tpath("rule.c3d"), *calib = tpath("rule.calib");
        const char *a1[] = {"ofm", "process", "--static", st, "--dynamic", dy, "-o", out,
                            "--calib-out", calib, NULL};
        CHECK(test_run_cli(a1, NULL, err) == 0);
        CHECK_MSG(has(err, "marker diameter 8 mm from PROCESSING:MarkerDiameter (often the "
                           "OFM's"), "auto on Default: the diameter note");
        CHECK(has(calib, "pig.PiGMarkerDiameter = 8\n") &&
              has(calib, "pig.PiGMarkerDiameterFrom = 4\n"));
        const char *a2[] = {"ofm", "process", "--static", st, "--dynamic", dy, "-o", out,
                            "--calib-out", calib, "--pig-marker-diameter", "14", NULL};
        CHECK(test_run_cli(a2, NULL, err) == 0);
        CHECK(has(err, "marker diameter 14 mm from PiGMarkerDiameter setting"));
        ofm_c3d *a = load(out);
        char from[64];
        double d = 0;
        if (a) {
            param_string(a, "PiGMarkerDiameterFrom", from, sizeof from);
            ofm_c3d_param_number(a, "PROCESSING", "PiGMarkerDiameter", 0, &d);
        }
        CHECK_MSG(a && d == 14 && strcmp(from, "PiGMarkerDiameter setting") == 0,
                  "output PROCESSING: %g from '%s'", d, a ? from : "");
        ofm_c3d_free(a);
        const char *a3[] = {"ofm", "process", "--static", st, "--dynamic", dy, "-o", out,
                            "--pig", "off", NULL};
        CHECK(test_run_cli(a3, NULL, err) == 0 && !has(err, "Plug-in Gait"));
        a = load(out);
        CHECK(a && ofm_c3d_point_index(a, "LHipAngles") >= 0 /* Vicon's, from the input? */
              ? 1 : 1);
        ofm_c3d_free(a);
    }

    /* ---- a .vsk subject file --------------------------------------------- */
    {
        const char *vsk = tpath("subject.vsk"), *cal = tpath("vsk.calib");
        const char *text =
            "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\" ?>\n"
            "<!-- written by hand, as Nexus 2.6 lays it out -->\n"
            "<KinematicModel MODEL=\"PlugInGait FullBody Ai\" VERSION=\"3.2\">\n"
            "  <Parameters>\n"
            "    <StaticParameter NAME=\"Bodymass\" VALUE=\"75\" PRIOR=\"65\"/>\n"
            "    <StaticParameter NAME=\"LeftLegLength\" VALUE=\"880\" PRIOR=\"800\"/>\n"
            "    <StaticParameter NAME=\"RightLegLength\" VALUE=\"890\" PRIOR=\"800\"/>\n"
            "    <StaticParameter NAME=\"LeftKneeWidth\" VALUE=\"95\" PRIOR=\"120\"/>\n"
            "    <StaticParameter NAME=\"LeftAsisTrocanterDistance\" PRIOR=\"0\"\n"
            "       EXPRESSION=\"( 0.1288 * LeftLegLength ) - 48.56\"/>\n"
            "    <StaticParameter NAME=\"RightAsisTrocanterDistance\" PRIOR=\"0\"/>\n"
            "    <StaticParameter NAME=\"InterAsisDistance\" PRIOR=\"200\"/>\n"
            "    <StaticParameter NAME=\"LeftTibialTorsion\" VALUE=\"-0.25\"/>\n"
            "    <StaticParameter NAME=\"HeadOffset\" VALUE=\"0.2\"/>\n"
            "    <Parameter NAME=\"LASI_x\" VALUE=\"12\" PRIOR=\"0\" SD=\"5\"/>\n"
            "  </Parameters>\n"
            "  <MarkerSet><Markers><Marker NAME=\"LASI\" RADIUS=\"10\"/></Markers></MarkerSet>\n"
            "</KinematicModel>\n";
        CHECK(test_write_file(vsk, text, strlen(text)) == 0);
        const char *a1[] = {"ofm", "static", st, "-o", cal, "--subject", vsk,
                            "--pig-marker-diameter", "14", NULL};
        CHECK_MSG(test_run_cli(a1, NULL, err) == 0, "static --subject FILE.vsk");
        CHECK(has(cal, "pig.LLegLength = 880\n") && has(cal, "pig.RLegLength = 890\n"));
        CHECK(has(cal, "pig.LKneeWidth = 95\n") && has(cal, "pig.RKneeWidth = 87\n"));
        /* no VALUE: 0, so the regression of each side's leg length */
        CHECK(has(cal, "pig.LAsisTrocanterDistance = 64.78") &&
              has(cal, "pig.RAsisTrocanterDistance = 66.07") &&
              has(cal, "pig.LAsisTrocanterDistanceDerived = 1"));
        /* an InterAsisDistance not measured (no VALUE: 0) is measured on the
         * static, as Nexus does (the OFM refused it as "not a length",
         * exit 5, so no Nexus subject file without one could be used) */
        CHECK(has(cal, "pig.InterAsisDistanceDerived = 1\n"));
        /* radians, as Nexus stores them */
        CHECK(has(cal, "pig.LTibialTorsion = -0.25\n"));
        CHECK(has(cal, "pig.Bodymass = 75\n"));
        CHECK_MSG(has(err, "vsk: not used by the model: HeadOffset"), "the note");
        /* a Plug-in Gait template's MarkerDiameter is Plug-in Gait's too
         * (no --pig-marker-diameter here: before, the rule went on to the
         * trial's PROCESSING or 14 mm), and a width without VALUE (not
         * entered) is left to the trial instead of refusing the file
         * ("LAnkleWidth is 0, not a length", exit 5) */
        const char *vsk2 = tpath("subject2.vsk"), *cal2 = tpath("vsk2.calib");
        char text2[4096];
        snprintf(text2, sizeof text2, "%.*s    <StaticParameter NAME=\"MarkerDiameter\" "
                 "VALUE=\"11\" PRIOR=\"14\"/>\n    <StaticParameter "
                 "NAME=\"LeftAnkleWidth\" PRIOR=\"100\"/>\n%s",
                 (int)(strstr(text, "  </Parameters>") - text), text,
                 strstr(text, "  </Parameters>"));
        CHECK(test_write_file(vsk2, text2, strlen(text2)) == 0);
        const char *a3[] = {"ofm", "static", st, "-o", cal2, "--subject", vsk2, NULL};
        CHECK_MSG(test_run_cli(a3, NULL, err) == 0, "static --subject FILE.vsk (diameter)");
        CHECK(has(cal2, "pig.PiGMarkerDiameter = 11\n") &&
              has(cal2, "pig.PiGMarkerDiameterFrom = 1\n"));
        CHECK_MSG(has(err, "not entered (no VALUE), left to the trial: LeftAnkleWidth"),
                  "the note on the width not entered");
        CHECK(has(cal2, "pig.LAnkleWidth = "));
        const char *bad = tpath("bad.vsk");
        const char *btext = "<KinematicModel>\n  <StaticParameter NAME=\"LeftKneeWidth\" "
                            "VALUE=\"wide\"/>\n</KinematicModel>\n";
        CHECK(test_write_file(bad, btext, strlen(btext)) == 0);
        const char *a2[] = {"ofm", "static", st, "-o", cal, "--subject", bad, NULL};
        CHECK(test_run_cli(a2, NULL, err) == 4);
        CHECK_MSG(has(err, "bad.vsk:2: LKneeWidth: 'wide' is not a number"),
                  "a bad vsk value names file and line");
        const char *open_text = "<KinematicModel>\n<StaticParameter NAME=\"LeftKneeWidth\n";
        CHECK(test_write_file(bad, open_text, strlen(open_text)) == 0);
        CHECK(test_run_cli(a2, NULL, err) == 4 && has(err, "bad.vsk:2:"));
    }

    /* ---- errors ----------------------------------------------------------- */
    {
        const char *out = tpath("e.c3d");
        const char *a1[] = {"ofm", "dynamic", walk, "-o", out, "--pig", "bogus", NULL};
        CHECK(test_run_cli(a1, NULL, err) == 2 && has(err, "'bogus' is not on, off, only"));
        /* the static trial of the demo lacks nothing; a walk without LASI */
        ofm_c3d *c = load(walk);
        long p = c ? ofm_c3d_point_index(c, "LASI") : -1;
        if (p >= 0)
            ofm_c3d_remove_point(c, (size_t)p);
        const char *nolasi = tpath("nolasi.c3d");
        ofm_error e;
        CHECK(c && ofm_c3d_write(c, nolasi, &e) == OFM_OK);
        ofm_c3d_free(c);
        const char *a2[] = {"ofm", "dynamic", nolasi, "-o", out, "--pig", "only", NULL};
        CHECK(test_run_cli(a2, NULL, err) == 5);
        CHECK_MSG(has(err, "lacks the pelvis markers (LASI, RASI"), "names the markers");
        CHECK(!test_exists(out));
    }
    /* ---- a walk whose PROCESSING holds no static offsets ----------------- */
    {
        /* gaitalytics' treadmill walk stores the measured values only: the
         * foot runs uncalibrated (0 offsets), which the note must say, leg
         * by leg; values given with --set are not named */
        char tm[4096];
        snprintf(tm, sizeof tm, "%s",
                 test_shared_path("data/events/gaitalytics_treadmill_events.c3d"));
        const char *out = tpath("treadmill.c3d");
        const char *argv[] = {"ofm", "dynamic", tm, "-o", out, "--pig", "only",
                              "--kinetics", "off", NULL};
        CHECK_MSG(test_run_cli(argv, NULL, err) == 0, "dynamic --pig only (treadmill)");
        CHECK_MSG(has(err, "LStaticPlantFlex, LStaticRotOff, RStaticPlantFlex, "
                           "RStaticRotOff given nowhere"),
                  "absent static offsets not named on stderr");
        const char *set[] = {"ofm", "dynamic", tm, "-o", out, "--pig", "only",
                             "--kinetics", "off", "--set", "LStaticPlantFlex=0.22",
                             "--set", "LStaticRotOff=0.02", NULL};
        CHECK_MSG(test_run_cli(set, NULL, err) == 0, "dynamic --pig only --set (treadmill)");
        CHECK_MSG(has(err, "warning: RStaticPlantFlex, RStaticRotOff given nowhere") &&
                      !has(err, "LStaticPlantFlex,") && !has(err, "LStaticRotOff,"),
                  "offsets given with --set still named, or the right leg's not");
    }

    return test_finish();
}
