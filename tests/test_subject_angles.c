/*
 * test_subject_angles.c — a subject angle no subject can have is refused
 * (no shared data: the demo's synthetic subject).
 *
 * v1.0 subtracts L/RTibialTorsion from the knee's rotation (KNA Z) as
 * Vicon's plug-in does, so a damaged value went straight into an output:
 * the fuzzer found LTibialTorsion 12684 giving LKNA -12684.5 deg with
 * success. Now calibration refuses any subject angle (thigh and shank
 * rotation, tibial torsion) beyond +-360 in the unit it
 * was given in, naming it and where to set it; +-360 and unset still
 * calibrate, and a torsion of 20 moves v1.0's KNA Z by exactly -20.
 */
#include "ofm/model.h"
#include "ofm/settings.h"
#include "ofm/synth.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Calibrate the subject with one value set (NULL: none); the code, and
 * err's message. */
static int calibrate_with(const ofm_synth *sy, const char *name, const char *value,
                          ofm_calib **cal, ofm_error *err)
{
    ofm_settings s = sy->settings;
    s.version = OFM_V1_0;
    ofm_error_clear(err);
    *cal = NULL;
    if (name && ofm_settings_set(&s, name, value, err) != OFM_OK)
        return -1;
    return ofm_calibrate(sy->stat, &s, cal, err);
}

static const double *channel(const ofm_outputs *o, const char *name)
{
    for (size_t i = 0; i < o->nchannels; i++)
        if (strcmp(o->channels[i].name, name) == 0)
            return o->channels[i].xyz;
    return NULL;
}

int main(void)
{
    ofm_synth_opts so;
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_synth_opts_init(&so);
    CHECK_MSG(ofm_synth_make(&so, &sy, &err) == 0, "%s", err.msg);
    if (!sy)
        return test_finish();

    static const struct {
        const char *name, *value;
        int ok;
    } cases[] = {
        {"LTibialTorsion", "12684", 0}, {"RTibialTorsion", "-361", 0},
        {"LThighRotation", "400", 0},   {"RShankRotation", "1e9", 0},
        {"RThighRotation", "-720", 0},  {"LTibialTorsion", "360", 1},
        {"RTibialTorsion", "-360", 1},  {"LThighRotation", "0.2", 1},
        {"LTibialTorsion", "", 1}, /* unset */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        ofm_calib *cal = NULL;
        int rc = calibrate_with(sy, cases[i].name, cases[i].value, &cal, &err);
        if (cases[i].ok) {
            CHECK_MSG(rc == OFM_OK && cal, "%s=%s refused: %s", cases[i].name, cases[i].value,
                      err.msg);
        } else {
            CHECK_MSG(rc == OFM_EMODEL && !cal, "%s=%s: code %d", cases[i].name,
                      cases[i].value, rc);
            CHECK_MSG(strstr(err.msg, cases[i].name) && strstr(err.msg, "not an angle") &&
                          strstr(err.msg, "--set"),
                      "%s=%s: '%s'", cases[i].name, cases[i].value, err.msg);
        }
        ofm_calib_free(cal);
    }

    /* a possible torsion reaches KNA Z exactly: -20 against 0 */
    ofm_calib *c0 = NULL, *c20 = NULL;
    ofm_outputs *o0 = NULL, *o20 = NULL;
    CHECK(calibrate_with(sy, "LTibialTorsion", "0", &c0, &err) == OFM_OK);
    CHECK(calibrate_with(sy, "LTibialTorsion", "20", &c20, &err) == OFM_OK);
    if (c0 && c20) {
        CHECK(ofm_process_dynamic(sy->dyn, c0, NULL, &o0, &err) == OFM_OK);
        CHECK(ofm_process_dynamic(sy->dyn, c20, NULL, &o20, &err) == OFM_OK);
    }
    const double *k0 = o0 ? channel(o0, "LKNA") : NULL, *k20 = o20 ? channel(o20, "LKNA") : NULL;
    CHECK(k0 && k20);
    size_t n = 0;
    for (size_t f = 0; k0 && k20 && f < o0->nframes; f++) {
        if (isnan(k0[3 * f + 2]))
            continue;
        n++;
        CHECK_MSG(fabs(k20[3 * f + 2] - (k0[3 * f + 2] - 20.0)) < 1e-9,
                  "frame %zu: KNA Z %g with torsion 20, %g with 0", f, k20[3 * f + 2],
                  k0[3 * f + 2]);
        CHECK(k20[3 * f] == k0[3 * f] && k20[3 * f + 1] == k0[3 * f + 1]);
    }
    CHECK_MSG(n > 100, "LKNA valid in %zu frames", n);
    ofm_outputs_free(o0);
    ofm_outputs_free(o20);
    ofm_calib_free(c0);
    ofm_calib_free(c20);
    ofm_synth_free(sy);
    return test_finish();
}
