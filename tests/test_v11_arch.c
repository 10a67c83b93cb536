/*
 * test_v11_arch.c — v1.1's arch height index uses the same lateral plantar
 * plane as v1.0 and BodyBuilder, (D1Mlat, D5M0, P5M), where D5M0 is D5M
 * dropped to P5M's height under UseFloorFF (MODEL_NOTES section 7): v1.0
 * with the four v1.1 switches gives v1.1's ArchHeightIndex exactly, with
 * UseFloorFF on both feet, on the synthetic subject (its static D5M raised
 * 8 mm, so the floor matters) and on Default.
 *
 * That the comparison can fail: UseFloorFF changes the index by more than
 * 0.05 (% of foot length) on both trials, so a v1.1 plane through the raw
 * D5M (the error this test guards against: up to 1.1 on Default) would
 * differ from v1.0's.
 */
#include "ofm/model.h"
#include "ofm/synth.h"
#include "robust_util.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static ofm_outputs *run(const ofm_trial *stat, const ofm_trial *dyn,
                        const ofm_settings *base, int v11, int floor)
{
    ofm_settings s = *base;
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    ofm_error err;
    s.version = v11 ? OFM_V1_1 : OFM_V1_0;
    if (!v11)
        s.replace4 = 0, s.single_tibia = 1, s.new_hindfoot_flat = 1,
        s.new_hallux = 1;
    s.use_floor_ff[0] = s.use_floor_ff[1] = floor;
    if (ofm_calibrate(stat, &s, &cal, &err) != OFM_OK ||
        ofm_process_dynamic(dyn, cal, NULL, &o, &err) != OFM_OK) {
        fprintf(stderr, "run: %s\n", err.msg);
        o = NULL;
    }
    ofm_calib_free(cal);
    return o;
}

/* max |a - b| of the index (Z) over frames valid in both; INFINITY when
 * the channel is absent or validity differs. */
static double maxdiff(const ofm_outputs *a, const ofm_outputs *b,
                      const char *name)
{
    const ofm_channel *x = a ? ofm_outputs_find(a, name) : NULL;
    const ofm_channel *y = b ? ofm_outputs_find(b, name) : NULL;
    if (!x || !y || a->nframes != b->nframes)
        return INFINITY;
    double m = 0;
    size_t n = 0;
    for (size_t i = 0; i < a->nframes; i++) {
        double p = x->xyz[3 * i + 2], q = y->xyz[3 * i + 2];
        if (isnan(p) != isnan(q))
            return INFINITY;
        if (!isnan(p)) {
            n++;
            if (fabs(p - q) > m)
                m = fabs(p - q);
        }
    }
    return n ? m : INFINITY;
}

static void check(const char *what, const ofm_trial *stat,
                  const ofm_trial *dyn, const ofm_settings *s)
{
    ofm_outputs *sw = run(stat, dyn, s, 0, 1), *v11 = run(stat, dyn, s, 1, 1);
    ofm_outputs *sw0 = run(stat, dyn, s, 0, 0), *v110 = run(stat, dyn, s, 1, 0);
    for (int side = 0; side < 2; side++) {
        const char *n = side ? "RArchHeightIndex" : "LArchHeightIndex";
        double d = maxdiff(sw, v11, n), d0 = maxdiff(sw0, v110, n);
        double floor_effect = maxdiff(v11, v110, n);
        printf("%s %s: v1.0+switches vs v1.1 %.3g (UseFloorFF), %.3g "
               "(without); UseFloorFF moves v1.1's index by %.3f\n",
               what, n, d, d0, floor_effect);
        CHECK_MSG(d == 0, "%s %s: v1.0 + switches = v1.1 with UseFloorFF",
                  what, n);
        CHECK(d0 == 0);
        CHECK_MSG(floor_effect > 0.05 && isfinite(floor_effect),
                  "%s %s: UseFloorFF matters to the arch here", what, n);
    }
    ofm_outputs_free(sw);
    ofm_outputs_free(v11);
    ofm_outputs_free(sw0);
    ofm_outputs_free(v110);
}

int main(void)
{
    ofm_error err;
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    ofm_synth *sy = NULL;
    CHECK(ofm_synth_make(&o, &sy, &err) == OFM_OK);
    if (sy) {
        /* the static D5M 8 mm above its level pose: D5M0 != D5M */
        for (int side = 0; side < 2; side++) {
            double *x = (double *)ofm_trial_marker(sy->stat,
                                                   side ? "RD5M" : "LD5M");
            CHECK(x != NULL);
            for (size_t i = 0; x && i < sy->stat->nframes; i++)
                x[3 * i + 2] += 8;
        }
        check("synthetic", sy->stat, sy->dyn, &sy->settings);
    }
    ofm_synth_free(sy);

    if (!test_shared_dir()) {
        printf("Default: skipped (set OFM_SHARED or put the shared folder "
               "beside the checkout)\n");
        return test_finish();
    }
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL, *td = NULL;
    ofm_settings s;
    ru_load("static.c3d", &cs, &ts, &s);
    ru_load("dynamic.c3d", &cd, &td, NULL);
    check("Default", ts, td, &s);
    ofm_trial_free(ts);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    return test_finish();
}
