/*
 * test_synth_switches.c — the v1.1 changes one at a time on v1.0, on the
 * synthetic trials (ofm/synth.h), and what the paper says each does:
 *  - REPLACE4 off: rigid noiseless clusters -> nothing changes; with marker
 *    noise it does change the angles (it smooths);
 *  - new hallux: only HXFFA changes, and its coronal angle (v1.0 Z) becomes
 *    identically 0; with the old definition it is not 0 on a flexing hallux;
 *  - new hindfoot flat: on a level static foot it is the same HFplantar as
 *    Vicon's HindFootFlat and as no flattening at all (and UseFloorFF
 *    changes nothing either: tests/test_synth_flat.c tilts the hindfoot);
 *  - single tibia: with the thighs starting at the v1.0 BodyBuilder model's
 *    hip centre (opts.bodybuilder_hip; by default they start at Plug-in
 *    Gait's, 0.39 mm away) v1.0's knee and ankle centres lie on the
 *    midMAL-PROT line, so the tibia frame and the angles do not change;
 *  - relabelled axes (Table 6/7): v1.0 with all four switches gives the
 *    same numbers as v1.1 on TIBA, HFTBA, FFTBA, FFHFA, HXFFA (the axis
 *    relabelling and the Cardan sequences cancel exactly;
 *    docs/model-v1.1.md derives it), all four walking directions.
 */
#include "ofm/synth.h"
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const CH[] = {"TIBA", "HFTBA", "FFTBA", "FFHFA", "HXFFA"};
#define NCH 5

typedef struct sw {
    ofm_version version;
    int replace4, single_tibia, new_hff, new_hallux, hff;
} sw;

static ofm_outputs *run(const ofm_synth *sy, sw s)
{
    ofm_settings set = sy->settings;
    ofm_calib *cal = NULL;
    ofm_outputs *out = NULL;
    ofm_error err;
    set.version = s.version;
    set.replace4 = s.replace4;
    set.single_tibia = s.single_tibia;
    set.new_hindfoot_flat = s.new_hff;
    set.new_hallux = s.new_hallux;
    set.hindfoot_flat[0] = set.hindfoot_flat[1] = s.hff;
    if (ofm_calibrate(sy->stat, &set, &cal, &err) ||
        ofm_process_dynamic(sy->dyn, cal, NULL, &out, &err)) {
        fprintf(stderr, "run: %s\n", err.msg);
        out = NULL;
    }
    ofm_calib_free(cal);
    return out;
}

/* max |a - b| of one component over frames; INFINITY when validity differs */
static double maxdiff(const ofm_outputs *a, const ofm_outputs *b, const char *name, int k)
{
    const ofm_channel *x = a ? ofm_outputs_find(a, name) : NULL;
    const ofm_channel *y = b ? ofm_outputs_find(b, name) : NULL;
    if (!x || !y || a->nframes != b->nframes)
        return INFINITY;
    double m = 0;
    for (size_t f = 0; f < a->nframes; f++) {
        double u = x->xyz[3 * f + k], v = y->xyz[3 * f + k];
        if (isfinite(u) != isfinite(v))
            return INFINITY;
        if (isfinite(u))
            m = fmax(m, fabs(u - v));
    }
    return m;
}

static double maxabs(const ofm_outputs *a, const char *name, int k)
{
    const ofm_channel *x = a ? ofm_outputs_find(a, name) : NULL;
    double m = 0;
    for (size_t f = 0; x && f < a->nframes; f++)
        if (isfinite(x->xyz[3 * f + k]))
            m = fmax(m, fabs(x->xyz[3 * f + k]));
    return x ? m : INFINITY;
}

/* Print and return the largest difference over the listed channels. */
static double table(const char *what, const ofm_outputs *a, const ofm_outputs *b,
                    double worst_ch[2][NCH][3])
{
    double worst = 0;
    printf("%-34s", what);
    for (int side = 0; side < 2; side++)
        for (int c = 0; c < NCH; c++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', CH[c]);
            double m = 0;
            for (int k = 0; k < 3; k++) {
                double d = maxdiff(a, b, name, k);
                if (worst_ch)
                    worst_ch[side][c][k] = d;
                m = fmax(m, d);
            }
            printf(" %s %.1e", name, m);
            worst = fmax(worst, m);
        }
    printf("\n");
    return worst;
}

static const sw V10 = {OFM_V1_0, 1, 0, 0, 0, 0};

static void direction(ofm_synth_direction d)
{
    ofm_synth_opts o;
    ofm_synth *sy = NULL;
    ofm_error err;
    char what[80];
    double w[2][NCH][3];
    ofm_synth_opts_init(&o);
    o.direction = d;
    o.bodybuilder_hip = 1; /* v1.0's knee and ankle centres exact */
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!sy)
        return;
    const char *dn = ofm_synth_direction_name(d);
    ofm_outputs *base = run(sy, V10);
    CHECK(base != NULL);

    sw s = V10;
    s.replace4 = 0;
    ofm_outputs *r4 = run(sy, s);
    snprintf(what, sizeof what, "%s v1.0 REPLACE4 off - on", dn);
    CHECK_MSG(table(what, r4, base, NULL) < 1e-6, "%s", what);

    s = V10;
    s.new_hallux = 1;
    ofm_outputs *hx = run(sy, s);
    snprintf(what, sizeof what, "%s v1.0 new hallux - old", dn);
    table(what, hx, base, w);
    for (int side = 0; side < 2; side++) {
        char name[32];
        snprintf(name, sizeof name, "%cHXFFA", side ? 'R' : 'L');
        for (int c = 0; c < NCH; c++)
            for (int k = 0; k < 3; k++)
                if (c != 4)
                    CHECK_MSG(w[side][c][k] < 1e-9, "%s: new hallux moved %c%s", what,
                              side ? 'R' : 'L', CH[c]);
        CHECK_MSG(maxabs(hx, name, 2) < 1e-9, "%s: %s Z %g", what, name, maxabs(hx, name, 2));
        CHECK_MSG(maxabs(base, name, 2) > 0.01, "%s: old %s Z already 0", what, name);
        printf("    %s old coronal (Z) up to %.3f deg; X, Y change up to %.3f, %.3f deg\n",
               name, maxabs(base, name, 2), w[side][4][0], w[side][4][1]);
    }

    s = V10;
    s.hff = 1;
    ofm_outputs *hf_old = run(sy, s);
    s.new_hff = 1;
    ofm_outputs *hf_new = run(sy, s);
    snprintf(what, sizeof what, "%s v1.0 HFF new - old (level)", dn);
    CHECK_MSG(table(what, hf_new, hf_old, NULL) < 1e-9, "%s", what);
    snprintf(what, sizeof what, "%s v1.0 HFF new - none (level)", dn);
    CHECK_MSG(table(what, hf_new, base, NULL) < 1e-9, "%s", what);

    s = V10;
    s.single_tibia = 1;
    ofm_outputs *st = run(sy, s);
    snprintf(what, sizeof what, "%s v1.0 single tibia - PiG tibia", dn);
    CHECK_MSG(table(what, st, base, NULL) < 1e-6, "%s", what);

    /* UseFloorFF: the synthetic D1M, D5M and P5M are level in the static
     * pose, so putting D1M0 and D5M0 at P5M's height changes nothing */
    {
        ofm_settings set = sy->settings;
        ofm_calib *cal = NULL;
        ofm_outputs *ff = NULL, *ref = run(sy, (sw){OFM_V1_1, -1, -1, -1, -1, 0});
        set.version = OFM_V1_1;
        set.use_floor_ff[0] = set.use_floor_ff[1] = 1;
        CHECK(ofm_calibrate(sy->stat, &set, &cal, &err) == 0 &&
              ofm_process_dynamic(sy->dyn, cal, NULL, &ff, &err) == 0);
        snprintf(what, sizeof what, "%s v1.1 UseFloorFF - none (level)", dn);
        CHECK_MSG(table(what, ff, ref, NULL) < 1e-9, "%s", what);
        ofm_outputs_free(ff);
        ofm_outputs_free(ref);
        ofm_calib_free(cal);
    }

    sw all = {OFM_V1_0, 0, 1, 1, 1, 0};
    sw v11 = {OFM_V1_1, -1, -1, -1, -1, 0};
    ofm_outputs *a = run(sy, all), *b = run(sy, v11);
    snprintf(what, sizeof what, "%s v1.0 + 4 switches - v1.1", dn);
    CHECK_MSG(table(what, a, b, NULL) < 1e-9, "%s", what);

    ofm_outputs_free(base);
    ofm_outputs_free(r4);
    ofm_outputs_free(hx);
    ofm_outputs_free(hf_old);
    ofm_outputs_free(hf_new);
    ofm_outputs_free(st);
    ofm_outputs_free(a);
    ofm_outputs_free(b);
    ofm_synth_free(sy);
}

/* REPLACE4 is not a no-op once the clusters are not rigid. */
static void replace4_with_noise(void)
{
    ofm_synth_opts o;
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.noise_mm = 0.5;
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!sy)
        return;
    sw s = V10;
    ofm_outputs *on = run(sy, s);
    s.replace4 = 0;
    ofm_outputs *off = run(sy, s);
    double w = table("+X noise 0.5 mm REPLACE4 off - on", off, on, NULL);
    CHECK_MSG(w > 0.1, "REPLACE4 changed nothing on noisy markers (%g)", w);
    ofm_outputs_free(on);
    ofm_outputs_free(off);
    ofm_synth_free(sy);
}

int main(void)
{
    for (int d = 0; d < 4; d++)
        direction((ofm_synth_direction)d);
    replace4_with_noise();
    return test_finish();
}
