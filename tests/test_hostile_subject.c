/*
 * test_hostile_subject.c — missing or impossible subject values (Default
 * data; skipped without ../shared).
 *
 * MarkerDiameter missing, 0 or negative; a leg length missing or not
 * positive (Plug-in Gait joint centres need it); knee or ankle width
 * missing: calibration or processing fails with OFM_EMODEL and a message
 * that names the value and how to supply it (the C3D PROCESSING group, the
 * settings file or --set); the command line adds the file name, which
 * tests/cli_hostile.sh checks. Never garbage numbers from an impossible
 * value. An InterAsisDistance of 0 (measured, as unset) is possible.
 */
#include "robust_util.h"

/* What a usable message must contain. */
static void check_message(const ofm_error *err, const char *value,
                          const char *what)
{
    CHECK_MSG(err->code == OFM_EMODEL, "%s: code %d (%s)", what, err->code,
              err->msg);
    CHECK_MSG(strstr(err->msg, value) != NULL, "%s: message does not name %s: "
              "%s", what, value, err->msg);
    CHECK_MSG(strstr(err->msg, "--set") || strstr(err->msg, "settings") ||
                  strstr(err->msg, "PROCESSING"),
              "%s: message does not say how to supply %s: %s", what, value,
              err->msg);
}

/* Run both stages with s; expect a failure about `value`. */
static void expect_error(const ofm_trial *st, const ofm_trial *dy,
                         const ofm_settings *s, ofm_version v,
                         const char *value, const char *what)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_calib *cal = ru_calibrate(st, s, v, &err);
    ofm_outputs *o = cal ? ru_process(dy, cal, &err) : NULL;
    char label[160];
    snprintf(label, sizeof label, "v1.%d %s", v == OFM_V1_1, what);
    CHECK_MSG(o == NULL, "%s: processed without complaint", label);
    if (!o)
        check_message(&err, value, label);
    ofm_outputs_free(o);
    ofm_calib_free(cal);
}

int main(void)
{
    ofm_c3d *sc, *dc;
    ofm_trial *st, *dy;
    ofm_settings s;
    ru_load("static.c3d", &sc, &st, &s);
    ru_load("dynamic.c3d", &dc, &dy, NULL);
    ofm_error err;
    /* the Default values work (so a failure below is the value's doing) */
    for (int k = 0; k < 2; k++) {
        ofm_version v = k ? OFM_V1_1 : OFM_V1_0;
        ofm_calib *cal = ru_calibrate(st, &s, v, &err);
        ofm_outputs *o = cal ? ru_process(dy, cal, &err) : NULL;
        CHECK_MSG(o != NULL, "v1.%d Default: %s", k, err.msg);
        ofm_outputs_free(o);
        ofm_calib_free(cal);
    }
    static const double bad_diameters[] = {NAN, 0.0, -8.0};
    for (int k = 0; k < 2; k++) {
        ofm_version v = k ? OFM_V1_1 : OFM_V1_0;
        for (size_t i = 0; i < 3; i++) {
            ofm_settings t = s;
            t.marker_diameter = bad_diameters[i];
            char what[64];
            snprintf(what, sizeof what, "MarkerDiameter %g", bad_diameters[i]);
            expect_error(st, dy, &t, v, "MarkerDiameter", what);
        }
    }
    /* Plug-in Gait (v1.0's tibia) needs the leg lengths and widths */
    static const struct {
        const char *name;
        size_t off;
        int side;
        double value;
    } pig[] = {
        {"LLegLength", offsetof(ofm_settings, leg_length), 0, NAN},
        {"RLegLength", offsetof(ofm_settings, leg_length), 1, NAN},
        {"RLegLength", offsetof(ofm_settings, leg_length), 1, 0.0},
        {"LLegLength", offsetof(ofm_settings, leg_length), 0, -100.0},
        {"LKneeWidth", offsetof(ofm_settings, knee_width), 0, NAN},
        {"RAnkleWidth", offsetof(ofm_settings, ankle_width), 1, NAN},
    };
    for (size_t i = 0; i < sizeof pig / sizeof pig[0]; i++) {
        ofm_settings t = s;
        double *d = (double *)((char *)&t + pig[i].off) + pig[i].side;
        *d = pig[i].value;
        char what[64];
        snprintf(what, sizeof what, "%s %g", pig[i].name, pig[i].value);
        expect_error(st, dy, &t, OFM_V1_0, pig[i].name, what);
    }
    /* an impossible value that is set is refused already by the static
     * calibration (not only when a walking trial needs it), in mm bounds */
    static const struct {
        const char *name;
        size_t off;
        int side;
        double value;
    } set_bad[] = {
        {"MarkerDiameter", offsetof(ofm_settings, marker_diameter), 0, -8.0},
        {"RKneeWidth", offsetof(ofm_settings, knee_width), 1, 0.0},
        {"RKneeWidth", offsetof(ofm_settings, knee_width), 1, 1e9},
        {"LAnkleWidth", offsetof(ofm_settings, ankle_width), 0, INFINITY},
        {"InterAsisDistance", offsetof(ofm_settings, inter_asis_distance), 0, -1.0},
    };
    for (int k = 0; k < 2; k++)
        for (size_t i = 0; i < sizeof set_bad / sizeof set_bad[0]; i++) {
            ofm_settings t = s;
            double *d = (double *)((char *)&t + set_bad[i].off) + set_bad[i].side;
            *d = set_bad[i].value;
            ofm_error_clear(&err);
            ofm_calib *cal = ru_calibrate(st, &t, k ? OFM_V1_1 : OFM_V1_0, &err);
            char what[80];
            snprintf(what, sizeof what, "v1.%d static, %s %g", k, set_bad[i].name,
                     set_bad[i].value);
            CHECK_MSG(cal == NULL, "%s: calibrated without complaint", what);
            if (!cal)
                check_message(&err, set_bad[i].name, what);
            ofm_calib_free(cal);
        }
    /* an InterAsisDistance of 0 is "measured", as unset: what Nexus writes
     * for a subject whose distance was not entered (it was refused as not
     * a length, so such a static could not be calibrated); the outputs of
     * 0 and of unset are the same, in both versions */
    for (int k = 0; k < 2; k++) {
        ofm_version v = k ? OFM_V1_1 : OFM_V1_0;
        ofm_settings t0 = s, tn = s;
        t0.inter_asis_distance = 0.0;
        tn.inter_asis_distance = NAN;
        ofm_calib *c0 = ru_calibrate(st, &t0, v, &err);
        CHECK_MSG(c0 != NULL, "v1.%d InterAsisDistance 0: %s", k, err.msg);
        ofm_calib *cn = ru_calibrate(st, &tn, v, &err);
        CHECK_MSG(cn != NULL, "v1.%d InterAsisDistance unset: %s", k, err.msg);
        ofm_outputs *o0 = c0 ? ru_process(dy, c0, &err) : NULL;
        ofm_outputs *on = cn ? ru_process(dy, cn, &err) : NULL;
        CHECK(o0 && on && o0->nchannels == on->nchannels && o0->nframes == on->nframes);
        size_t same = 0, all = 0;
        for (size_t i = 0; o0 && on && i < o0->nchannels && i < on->nchannels; i++)
            for (size_t j = 0; j < 3 * o0->nframes; j++, all++) {
                double a = o0->channels[i].xyz[j], b = on->channels[i].xyz[j];
                same += (a == b) || (isnan(a) && isnan(b));
            }
        CHECK_MSG(all > 0 && same == all, "v1.%d: InterAsisDistance 0 and unset differ in %zu "
                  "of %zu values", k, all - same, all);
        ofm_outputs_free(o0);
        ofm_outputs_free(on);
        ofm_calib_free(c0);
        ofm_calib_free(cn);
    }
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(sc);
    ofm_c3d_free(dc);
    return test_finish();
}
