/*
 * test_synth_pig.c — Plug-in Gait on the synthetic subject (ofm/synth.h)
 * gives back the angles the generator imposes, by PiG's definitions
 * (pig_truth: pelvis, hip, knee, ankle and foot progression, both sides):
 *  - exact markers in memory (the double-precision trials, the subject
 *    values from the C3D's PROCESSING but AsisTrocanterDistance in double):
 *    every component within 1e-10 deg (measured <= 8e-13), four walking
 *    directions;
 *  - through single-precision C3D samples: within 5e-4 deg (measured
 *    <= 1.7e-4 deg: float32 coordinates of 1-2 m round by up to 6e-5 mm,
 *    over levers of 50-72 mm for the knee and ankle chords);
 *  - a static hindfoot pitched and rolled (non-zero StaticPlantFlex and
 *    StaticRotOff, whose signs the level static leaves unexercised): the
 *    same bounds.
 * The truth is the generator's own construction of PiG's frames (Davis
 * hip with theta 0.5 rad and beta 0.314 rad, chord knee and ankle centres
 * placed on the synthetic joint centres, the uncorrected foot and its
 * static offsets from the static pose), sharing no code with src/pig.
 */
#include "ofm/synth.h"
#include "ofm/c3d.h"
#include "ofm/pig.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define BOUND_EXACT 1e-10
#define BOUND_FLOAT 5e-4

/* Worst |PiG - truth| over every imposed channel, side and frame; NaN
 * outputs count as failures (INFINITY). */
static double worst(const ofm_outputs *o, const ofm_synth *sy, const char *what)
{
    double w = 0;
    for (int j = 0; j < OFM_SYNTH_NPIG; j++)
        for (int side = 0; side < 2; side++) {
            char name[64];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_synth_pig_name(j));
            const ofm_channel *c = ofm_outputs_find(o, name);
            CHECK_MSG(c != NULL, "%s: no %s", what, name);
            if (!c)
                return INFINITY;
            double wc[3] = {0, 0, 0};
            for (size_t f = 0; f < o->nframes && f < sy->dyn->nframes; f++)
                for (int k = 0; k < 3; k++) {
                    double d = fabs(c->xyz[3 * f + (size_t)k] - sy->pig_truth[side][j][3 * f + (size_t)k]);
                    wc[k] = isfinite(d) ? fmax(wc[k], d) : INFINITY;
                }
            printf("    %-20s %.1e %.1e %.1e\n", name, wc[0], wc[1], wc[2]);
            w = fmax(w, fmax(wc[0], fmax(wc[1], wc[2])));
        }
    return w;
}

/* PiG on trials st/dt with the values of the static's C3D (with exact:
 * its AsisTrocanterDistance in double, 67.36 has no float32 value);
 * *out caller's. */
static int run_pig(const ofm_trial *st, const ofm_trial *dt, const ofm_c3d *cs,
                   const ofm_settings *exact, ofm_outputs **out)
{
    ofm_pig_values v;
    ofm_pig_calib cal;
    ofm_error err;
    *out = NULL;
    int rc = ofm_pig_values_resolve(cs, "synthetic static", NULL, 3, &v, &err);
    if (!rc)
        for (int side = 0; exact && side < 2; side++) /* not its float32 value */
            v.asis_troc[side] = exact->asis_troch_distance[side];
    if (!rc)
        rc = ofm_pig_calibrate(st, &v, &cal, &err);
    if (!rc)
        rc = ofm_pig_process(dt, &cal.v, 0, out, &err);
    CHECK_MSG(rc == 0, "PiG: %s", err.msg);
    return rc;
}

static void check_subject(const ofm_synth_opts *o, const char *what)
{
    ofm_synth *sy = NULL;
    ofm_error err;
    CHECK_MSG(ofm_synth_make(o, &sy, &err) == 0, "%s: %s", what, err.msg);
    if (!sy)
        return;
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL, *td = NULL;
    ofm_outputs *out = NULL;
    CHECK(ofm_synth_trial_to_c3d(sy->stat, &sy->settings, &cs, &err) == 0);
    CHECK(ofm_synth_trial_to_c3d(sy->dyn, &sy->settings, &cd, &err) == 0);
    if (cs && cd) {
        /* in memory: the double trials */
        if (run_pig(sy->stat, sy->dyn, cs, &sy->settings, &out) == 0) {
            printf("  %s, exact markers:\n", what);
            double w = worst(out, sy, what);
            printf("  %s exact: worst %.2e deg\n", what, w);
            CHECK_MSG(w <= BOUND_EXACT, "%s exact: %g deg", what, w);
        }
        ofm_outputs_free(out);
        out = NULL;
        /* through float32 samples */
        CHECK(ofm_pig_trial_from_c3d(cs, "synthetic static", &ts, &err) == 0);
        CHECK(ofm_pig_trial_from_c3d(cd, "synthetic walk", &td, &err) == 0);
        if (ts && td && run_pig(ts, td, cs, NULL, &out) == 0) {
            printf("  %s, float32 samples:\n", what);
            double w = worst(out, sy, what);
            printf("  %s float32: worst %.2e deg\n", what, w);
            CHECK_MSG(w <= BOUND_FLOAT, "%s float32: %g deg", what, w);
        }
    }
    ofm_outputs_free(out);
    ofm_trial_free(ts);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    ofm_synth_free(sy);
}

/* The truth is not trivially PiG's output: the imposed motion moves every
 * angle (at least 2 deg of range per component but the pelvis'
 * rotation-free ones) and the ankle's static offset is not 0. */
static void check_truth_moves(void)
{
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.pig_motion = 1;
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!sy)
        return;
    for (int j = 0; j < OFM_SYNTH_NPIG; j++)
        for (int k = 0; k < 3; k++) {
            double lo = INFINITY, hi = -INFINITY;
            for (size_t f = 0; f < sy->dyn->nframes; f++) {
                double v = sy->pig_truth[OFM_RIGHT][j][3 * f + (size_t)k];
                lo = fmin(lo, v);
                hi = fmax(hi, v);
            }
            CHECK_MSG(hi - lo > 2, "R%s[%d] range %.2f deg", ofm_synth_pig_name(j), k, hi - lo);
        }
    ofm_synth_free(sy);
}

int main(void)
{
    check_truth_moves();
    static const ofm_synth_direction dirs[4] = {OFM_SYNTH_POS_X, OFM_SYNTH_NEG_X, OFM_SYNTH_POS_Y,
                                                OFM_SYNTH_NEG_Y};
    for (int d = 0; d < 4; d++) {
        ofm_synth_opts o;
        ofm_synth_opts_init(&o);
    o.pig_motion = 1;
        o.direction = dirs[d];
        o.cycles = 2;
        check_subject(&o, ofm_synth_direction_name(dirs[d]));
    }
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.pig_motion = 1;
    o.cycles = 2;
    o.direction = OFM_SYNTH_NEG_Y;
    o.static_hindfoot[0] = -6;
    o.static_hindfoot[2] = 7;
    check_subject(&o, "-Y, static hindfoot pitched -6, rolled 7");
    return test_finish();
}
