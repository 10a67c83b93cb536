/*
 * test_synth_kinetics.c — Plug-in Gait's kinetics on the synthetic walk
 * with force plates (ofm/synth.h, opts.force_plates) against the joint
 * moments and powers the generator imposes: its own Newton-Euler with
 * PiG's segment parameters on the exact segment kinematics and the
 * plates' per-frame load (docs/synthetic.md). What is left is PiG's
 * numerical differentiation: the quintic spline's accelerations and the
 * +-2-frame rates, whose truncation error falls as h^2 while the float32
 * storage of the markers, differentiated twice, grows as 1/h^2 (relative
 * worst moment / power: 6.8e-3 / 3.0e-2 at 100 Hz, 3.5e-3 / 1.7e-2 at 200,
 * 1.0e-2 / 2.1e-2 at 400, 5.8e-2 / 1.2e-1 at 800 Hz). Asserted at 100 Hz
 * near the level reached, +X and -Y, relative to the largest imposed value
 * of the channel: forces within 1e-3 (measured <= 3.7e-4), moments within
 * 1e-2 (measured <= 6.8e-3), powers within 4e-2 (measured <= 3.0e-2);
 * over every frame PiG gives but those within 0.05 s of the trial's ends
 * and those whose plate load is between 0 and 50 N (the plates' 20 N
 * contact threshold decides there); at least 90 % of the frames valid. A
 * wrong sign, frame or segment parameter is off by the size of the term.
 */
#include "ofm/synth.h"
#include "ofm/c3d.h"
#include "ofm/kinetics.h"
#include "ofm/pig.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Worst relative error (max |PiG - truth| / max |truth|) of the moment
 * (kind 0) or power (kind 1) channels. */
static double run(double rate, ofm_synth_direction d, double *wf, double *wm, double *wp)
{
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.pig_motion = 1;
    o.rate = rate;
    o.direction = d;
    o.force_plates = 1;
    ofm_synth *sy = NULL;
    ofm_error err;
    *wf = *wm = *wp = INFINITY;
    CHECK_MSG(ofm_synth_make(&o, &sy, &err) == 0, "make: %s", err.msg);
    if (!sy)
        return INFINITY;
    CHECK(sy->nplates == 2);
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL;
    ofm_pig_stream *st = NULL;
    ofm_outputs *out = NULL;
    ofm_pig_values v;
    ofm_pig_calib cal;
    ofm_kinetics_info info;
    int rc = ofm_synth_trial_to_c3d(sy->stat, &sy->settings, &cs, &err);
    if (!rc)
        rc = ofm_synth_trial_to_c3d(sy->dyn, &sy->settings, &cd, &err);
    if (!rc)
        rc = ofm_synth_plates_to_c3d(sy, cd, &err);
    if (!rc)
        rc = ofm_pig_values_resolve(cs, "static", NULL, 3, &v, &err);
    if (!rc)
        rc = ofm_pig_trial_from_c3d(cs, "static", &ts, &err);
    if (!rc)
        rc = ofm_pig_calibrate(ts, &v, &cal, &err);
    if (!rc)
        rc = ofm_pig_stream_open_c3d(cd, "walk", &cal.v, 0, &st, &err);
    if (!rc)
        rc = ofm_pig_kinetics_c3d(cd, "walk", st, cal.v.bodymass, "L=1,R=2", 1, &out, &info,
                                  &err);
    CHECK_MSG(rc == 0, "%.0f Hz: %s", rate, err.msg);
    CHECK_NEAR(cal.v.bodymass, 70, 1e-6);
    *wf = *wm = *wp = 0;
    for (int j = 0; out && j < OFM_SYNTH_NKIN; j++)
        for (int side = 0; side < 2; side++) {
            char name[64];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_synth_kin_name(j));
            const ofm_channel *c = ofm_outputs_find(out, name);
            CHECK_MSG(c != NULL, "no %s", name);
            if (!c) {
                *wf = *wm = *wp = INFINITY;
                continue;
            }
            int power = j >= OFM_SYNTH_KIN_ANKLE_P;
            for (int k = power ? 2 : 0; k < 3; k++) {
                double e = 0, big = 0;
                size_t nv = 0, fw = 0;
                for (size_t f = 0; f < out->nframes; f++) {
                    double r = c->xyz[3 * f + (size_t)k], t = sy->kin_truth[side][j][3 * f + (size_t)k];
                    big = fmax(big, fabs(t));
                    if (!isfinite(r))
                        continue;
                    nv++;
                    double ld = sy->kin_load[side][f], tf = (double)f / rate;
                    if ((ld > 0 && ld < 50) || tf < 0.05 || tf > (double)(out->nframes - 1) / rate - 0.05)
                        continue;
                    if (fabs(r - t) > e)
                        e = fabs(r - t), fw = f;
                }
                CHECK_MSG(nv + 8 >= out->nframes * 9 / 10 + 8 && nv + 8 <= out->nframes,
                          "%s[%d]: %zu valid frames of %zu", name, k, nv, out->nframes);
                CHECK_MSG(big > 0, "%s[%d] imposed 0", name, k);
                double rel = big > 0 ? e / big : INFINITY;
                printf("    %.0f Hz %s %-14s[%d] max err %.3g of %.4g (%.1e) frame %zu of %zu\n",
                       rate, ofm_synth_direction_name(d), name, k, e, big, rel, fw,
                       out->nframes);
                if (power)
                    *wp = fmax(*wp, rel);
                else if (j >= OFM_SYNTH_KIN_ANKLE_M)
                    *wm = fmax(*wm, rel);
                else
                    *wf = fmax(*wf, rel);
            }
        }
    ofm_outputs_free(out);
    ofm_pig_stream_close(st);
    ofm_trial_free(ts);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    ofm_synth_free(sy);
    return 0;
}

int main(void)
{
    double f100, m100, p100, f, m, p;
    run(100, OFM_SYNTH_POS_X, &f100, &m100, &p100);
    printf("  100 Hz +X: forces %.2e, moments %.2e, powers %.2e (relative)\n", f100, m100, p100);
    CHECK_MSG(f100 <= 1e-3, "forces at 100 Hz: %g", f100);
    CHECK_MSG(m100 <= 1e-2, "moments at 100 Hz: %g", m100);
    CHECK_MSG(p100 <= 4e-2, "powers at 100 Hz: %g", p100);
    run(100, OFM_SYNTH_NEG_Y, &f, &m, &p);
    printf("  100 Hz -Y: forces %.2e, moments %.2e, powers %.2e (relative)\n", f, m, p);
    CHECK_MSG(f <= 1e-3 && m <= 1e-2 && p <= 4e-2, "-Y at 100 Hz: %g %g %g", f, m, p);
    return test_finish();
}
