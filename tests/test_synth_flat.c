/*
 * test_synth_flat.c — HindFootFlat on a synthetic static trial whose
 * hindfoot is not level (pitched and rolled): v1.1 with HindFootFlat must
 * give the generator's flattened truth (the hindfoot frame turned about its
 * medio-lateral axis until x is horizontal; ofm/synth.h truth_hff), v1.1
 * without it the plain truth, both to 1e-6 deg; Vicon's HindFootFlat (v1.0,
 * P5M's projection lowered to HEE's height) leaves the mid-sagittal plane
 * when the calcaneus is rolled, so it differs (the paper's Figure 7), and
 * agrees with v1.1's for a pitch alone.
 */
#include "ofm/synth.h"
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static ofm_outputs *run(const ofm_synth *sy, ofm_version v, int hff, int new_hff)
{
    ofm_settings set = sy->settings;
    ofm_calib *cal = NULL;
    ofm_outputs *out = NULL;
    ofm_error err;
    set.version = v;
    set.replace4 = 0;
    set.single_tibia = set.new_hallux = 1;
    set.new_hindfoot_flat = new_hff;
    set.hindfoot_flat[0] = set.hindfoot_flat[1] = hff;
    if (ofm_calibrate(sy->stat, &set, &cal, &err) ||
        ofm_process_dynamic(sy->dyn, cal, NULL, &out, &err)) {
        fprintf(stderr, "run: %s\n", err.msg);
        out = NULL;
    }
    ofm_calib_free(cal);
    return out;
}

/* max |output - truth| over the joints, both sides */
static double worst(const ofm_outputs *o, double *const truth[2][OFM_SYNTH_NJOINTS])
{
    double w = o ? 0 : INFINITY;
    for (int side = 0; o && side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_synth_joint_name(j));
            const ofm_channel *c = ofm_outputs_find(o, name);
            if (!c)
                return INFINITY;
            for (size_t i = 0; i < 3 * o->nframes; i++) {
                double d = fabs(c->xyz[i] - truth[side][j][i]);
                w = isfinite(d) ? fmax(w, d) : INFINITY;
            }
        }
    return w;
}

static void tilted(double pitch, double roll, ofm_synth_direction d)
{
    ofm_synth_opts o;
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.direction = d;
    o.static_hindfoot[0] = pitch;
    o.static_hindfoot[2] = roll;
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!sy)
        return;
    ofm_outputs *plain = run(sy, OFM_V1_1, 0, 1), *flat = run(sy, OFM_V1_1, 1, 1);
    ofm_outputs *v10new = run(sy, OFM_V1_0, 1, 1), *v10old = run(sy, OFM_V1_0, 1, 0);
    double wp = worst(plain, sy->truth), wf = worst(flat, sy->truth_hff);
    double wflat_vs_plain = worst(flat, sy->truth);
    double wn = worst(v10new, sy->truth_hff), wo = worst(v10old, sy->truth_hff);
    printf("%s pitch %4.1f roll %4.1f: v1.1 %.1e, v1.1 HFF %.1e (unflattened truth %.2f), "
           "v1.0 new HFF %.1e, Vicon HFF %.3f deg\n",
           ofm_synth_direction_name(d), pitch, roll, wp, wf, wflat_vs_plain, wn, wo);
    CHECK_MSG(wp < 1e-6, "v1.1 without HindFootFlat: %g", wp);
    CHECK_MSG(wf < 1e-6, "v1.1 with HindFootFlat: %g", wf);
    CHECK_MSG(wn < 1e-6, "v1.0 with the new HindFootFlat: %g", wn);
    CHECK_MSG(wflat_vs_plain > 0.5 * fmax(fabs(pitch), fabs(roll)) || (pitch == 0 && roll == 0),
              "HindFootFlat changed nothing (%g)", wflat_vs_plain);
    if (roll == 0)
        CHECK_MSG(wo < 1e-6, "pitch only: Vicon's HindFootFlat differs by %g", wo);
    else
        CHECK_MSG(wo > 0.01, "rolled: Vicon's HindFootFlat equals v1.1's (%g)", wo);
    ofm_outputs_free(plain);
    ofm_outputs_free(flat);
    ofm_outputs_free(v10new);
    ofm_outputs_free(v10old);
    ofm_synth_free(sy);
}

int main(void)
{
    for (int d = 0; d < 4; d++) {
        tilted(8, 0, (ofm_synth_direction)d);
        tilted(-6, 7, (ofm_synth_direction)d);
    }
    tilted(0, 0, OFM_SYNTH_POS_X);
    tilted(12, -10, OFM_SYNTH_NEG_Y);
    return test_finish();
}
