/*
 * test_v10_options.c — OFM v1.0 options and missing data on the Default
 * trial (shared data), checked by properties the BodyBuilder model defines
 * rather than by numbers of our own:
 *  - HindFootFlat: HFplantar at HE0's height; UseFloorFF: D1M0 and D5M0 at
 *    P5M's height; XRayOffset turns HFplantar about the hindfoot by exactly
 *    the offset;
 *  - a marker gap makes exactly the dependent outputs missing in exactly
 *    those frames; REPLACE4 fills a gap of one cluster marker;
 *  - a side without its markers is skipped, both sides missing is an error
 *    naming them, a missing subject value is an error naming it.
 */
#include "testutil.h"

#include "model/segments.h"
#include "ofm/c3d.h"
#include "ofm/model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ofm_trial *load_trial(const char *rel, ofm_settings *s)
{
    ofm_c3d *c = NULL;
    ofm_trial *t = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_c3d_read(test_shared_path(rel), &c, &err) != 0 ||
        ofm_trial_from_c3d(c, rel, &t, &err) != 0)
        fprintf(stderr, "%s: %s\n", rel, err.msg);
    if (c && s) {
        ofm_settings_init(s);
        ofm_settings_from_c3d(c, s);
    }
    ofm_c3d_free(c);
    return t;
}

/* Copy of t without the markers in `drop` (NULL-terminated), and with
 * `gap` missing in frames [g0, g1). */
static ofm_trial *edited(const ofm_trial *t, const char *const *drop,
                         const char *gap, size_t g0, size_t g1)
{
    ofm_trial *r = ofm_trial_new(t->nframes, t->rate, t->first_frame);
    for (size_t m = 0; r && m < t->nmarkers; m++) {
        int skip = 0;
        for (size_t k = 0; drop && drop[k]; k++)
            skip |= strcmp(drop[k], t->names[m]) == 0;
        if (skip)
            continue;
        double *x = ofm_trial_add_marker(r, t->names[m], NULL);
        if (!x) {
            ofm_trial_free(r);
            return NULL;
        }
        memcpy(x, t->xyz + m * t->nframes * 3, t->nframes * 3 * sizeof *x);
        if (gap && strcmp(gap, t->names[m]) == 0)
            for (size_t i = g0; i < g1 && i < t->nframes; i++)
                x[3 * i] = x[3 * i + 1] = x[3 * i + 2] = NAN;
    }
    return r;
}

/* Static frames (technical) of one side, as the model builds them. */
static int static_frames(const ofm_trial *st, ofm_pts *p, ofm_segs *s, int side)
{
    ofm_pts_init(p, st->nframes);
    ofm_segs_init(s, st->nframes);
    return ofm_pts_load_trial(p, st, NULL) || ofm_v10_prepare(p, s, side, 1, NULL, NULL);
}

/* Mean over frames of z(local carried by frame) - z(point). */
static double mean_dz(const ofm_pts *p, const ofm_segs *s, int side,
                      const ofm_local_point *lp, const char *frame,
                      const char *ref)
{
    const geom_frame *f = ofm_segs_side(s, side, frame);
    const double *r = ofm_pts_side(p, side, ref);
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; f && r && i < p->nframes; i++) {
        double g[3];
        geom_to_global(g, &f[i], lp->xyz);
        if (isnan(g[2]) || isnan(r[3 * i + 2]))
            continue;
        sum += g[2] - r[3 * i + 2];
        n++;
    }
    return n ? sum / (double)n : NAN;
}

static void set(ofm_settings *s, const char *name, const char *v)
{
    ofm_error err;
    CHECK_MSG(ofm_settings_set(s, name, v, &err) == 0, "set %s", name);
}

static void test_static_options(const ofm_trial *st, const ofm_settings *base)
{
    ofm_settings s = *base;
    ofm_calib *plain = NULL, *opt = NULL, *xray = NULL;
    ofm_error err;
    CHECK(ofm_calibrate(st, base, &plain, &err) == 0);
    set(&s, "LHindFootFlat", "1");
    set(&s, "RHindFootFlat", "1");
    set(&s, "LUseFloorFF", "1");
    set(&s, "RUseFloorFF", "1");
    CHECK_MSG(ofm_calibrate(st, &s, &opt, &err) == 0, "%s", err.msg);
    set(&s, "LXRayOffset", "10");
    set(&s, "RXRayOffset", "10");
    CHECK_MSG(ofm_calibrate(st, &s, &xray, &err) == 0, "%s", err.msg);
    if (!plain || !opt || !xray)
        goto done;
    for (int side = 0; side < 2; side++) {
        ofm_pts p;
        ofm_segs sg;
        CHECK(static_frames(st, &p, &sg, side) == 0);
        const ofm_local_point *h0 = ofm_calib_point(plain, side, "HFplantar");
        const ofm_local_point *h1 = ofm_calib_point(opt, side, "HFplantar");
        const ofm_local_point *h2 = ofm_calib_point(xray, side, "HFplantar");
        const ofm_local_point *d1 = ofm_calib_point(opt, side, "D1M0");
        const ofm_local_point *d5 = ofm_calib_point(opt, side, "D5M0");
        const ofm_local_point *d1p = ofm_calib_point(plain, side, "D1M0");
        CHECK(h0 && h1 && h2 && d1 && d5 && d1p);
        if (h0 && h1 && h2 && d1 && d5 && d1p) {
            double flat = mean_dz(&p, &sg, side, h1, "DummyHindfoot", "HE0");
            double notflat = mean_dz(&p, &sg, side, h0, "DummyHindfoot", "HE0");
            printf("%c HFplantar - HE0 height: flat %.2e mm, not flat %.2f mm\n",
                   "LR"[side], flat, notflat);
            /* averaging local positions of a still subject: jitter only */
            CHECK_MSG(fabs(flat) < 0.02, "HindFootFlat height %.3g", flat);
            CHECK(fabs(notflat) > 1);
            double z1 = mean_dz(&p, &sg, side, d1, "DummyForefoot", "P5M");
            double z5 = mean_dz(&p, &sg, side, d5, "DummyForefoot", "P5M");
            double z1p = mean_dz(&p, &sg, side, d1p, "DummyForefoot", "P5M");
            printf("%c D1M0/D5M0 - P5M height: floor %.2e / %.2e, plain %.2f mm\n",
                   "LR"[side], z1, z5, z1p);
            CHECK_MSG(fabs(z1) < 0.02 && fabs(z5) < 0.02, "UseFloorFF %g %g", z1, z5);
            CHECK(fabs(z1p) > 1);
            /* XRayOffset: HFplantar turned about an axis through HE0 (the
             * origin of the hindfoot technical frame) by the offset */
            double c = v3_dot(h1->xyz, h2->xyz) / v3_norm(h1->xyz) / v3_norm(h2->xyz);
            double ang = acos(fmin(1, c)) * GEOM_DEG;
            printf("%c XRayOffset 10: HFplantar turned %.5f deg\n", "LR"[side], ang);
            CHECK_NEAR(ang, 10, 0.01);
            CHECK_NEAR(v3_norm(h1->xyz), v3_norm(h2->xyz), 0.01);
        }
        ofm_pts_free(&p);
        ofm_segs_free(&sg);
    }
    /* the dynamic trial runs with both options on both sides */
    ofm_settings ds;
    ofm_trial *dy = load_trial("data/openofm/Default/dynamic.c3d", &ds);
    ofm_outputs *o = NULL;
    CHECK_MSG(dy && ofm_process_dynamic(dy, opt, &ds, &o, &err) == 0, "%s",
              err.msg);
    static const char *const chans[] = {"LHFTBA", "RHFTBA", "LFFHFA", "RFFHFA",
                                        "LHXFFA", "RHXFFA", "LArchHeightIndex",
                                        "RArchHeightIndex"};
    for (size_t k = 0; o && k < sizeof chans / sizeof chans[0]; k++) {
        const ofm_channel *ch = ofm_outputs_find(o, chans[k]);
        CHECK_MSG(ch != NULL, "%s missing with options", chans[k]);
        size_t bad = 0;
        for (size_t i = 0; ch && i < o->nframes * 3; i++)
            bad += !isfinite(ch->xyz[i]) && (ch->kind == OFM_OUT_ANGLE || i % 3 == 0);
        CHECK_MSG(bad == 0, "%s: %zu missing values with options", chans[k], bad);
    }
    ofm_outputs_free(o);
    ofm_trial_free(dy);
done:
    ofm_calib_free(plain);
    ofm_calib_free(opt);
    ofm_calib_free(xray);
}

static int has_value(const ofm_channel *ch, size_t i)
{
    return !isnan(ch->xyz[3 * i]);
}

static void test_missing(const ofm_trial *st, const ofm_settings *ss,
                         const ofm_trial *dy, const ofm_settings *ds)
{
    ofm_calib *cal = NULL;
    ofm_outputs *ref = NULL, *o = NULL;
    ofm_error err;
    CHECK(ofm_calibrate(st, ss, &cal, &err) == 0);
    CHECK(cal && ofm_process_dynamic(dy, cal, ds, &ref, &err) == 0);
    if (!cal || !ref)
        goto done;

    /* HLX gap: only the hallux outputs go missing, only there; the rest is
     * bit for bit the same */
    ofm_trial *t = edited(dy, NULL, "RHLX", 10, 20);
    CHECK(t && ofm_process_dynamic(t, cal, ds, &o, &err) == 0);
    for (size_t k = 0; o && k < ref->nchannels; k++) {
        const ofm_channel *a = &ref->channels[k];
        const ofm_channel *b = ofm_outputs_find(o, a->name);
        CHECK_MSG(b != NULL, "%s missing", a->name);
        int hallux = strcmp(a->name, "RHXFFA") == 0 ||
                     strncmp(a->name, "RHLX", 4) == 0;
        size_t diff = 0, gaps = 0;
        for (size_t i = 0; b && i < ref->nframes; i++) {
            int in_gap = i >= 10 && i < 20;
            if (hallux && in_gap) {
                gaps += has_value(b, i);
                continue;
            }
            diff += memcmp(&a->xyz[3 * i], &b->xyz[3 * i], 3 * sizeof(double)) != 0;
        }
        CHECK_MSG(diff == 0, "%s changed in %zu frames by a hallux gap", a->name, diff);
        CHECK_MSG(gaps == 0, "%s has values inside the HLX gap", a->name);
    }
    ofm_outputs_free(o);
    o = NULL;
    ofm_trial_free(t);

    /* a forefoot cluster marker gap is filled by REPLACE4 (how well is
     * test_replace4's business: the forefoot is not rigid) */
    t = edited(dy, NULL, "RD5M", 50, 60);
    CHECK(t && ofm_process_dynamic(t, cal, ds, &o, &err) == 0);
    const ofm_channel *a = o ? ofm_outputs_find(ref, "RFFHFA") : NULL;
    const ofm_channel *b = o ? ofm_outputs_find(o, "RFFHFA") : NULL;
    CHECK(a && b);
    double worst = 0;
    size_t filled = 0;
    for (size_t i = 50; a && b && i < 60; i++) {
        filled += has_value(b, i);
        for (int c = 0; c < 3; c++)
            worst = fmax(worst, fabs(a->xyz[3 * i + c] - b->xyz[3 * i + c]));
    }
    printf("RD5M gap filled by REPLACE4: RFFHFA within %.3f deg of the full data\n",
           worst);
    CHECK_MSG(filled == 10, "REPLACE4 filled %zu of 10 frames", filled);
    ofm_outputs_free(o);
    o = NULL;
    ofm_trial_free(t);

    /* right foot markers absent: right side skipped, left side unchanged */
    static const char *const noright[] = {"RP5M", NULL};
    t = edited(dy, noright, NULL, 0, 0);
    CHECK(t && ofm_process_dynamic(t, cal, ds, &o, &err) == 0);
    CHECK(o && !ofm_outputs_find(o, "RFFHFA") && ofm_outputs_find(o, "LFFHFA"));
    a = o ? ofm_outputs_find(ref, "LHXFFA") : NULL;
    b = o ? ofm_outputs_find(o, "LHXFFA") : NULL;
    CHECK(a && b && memcmp(a->xyz, b->xyz, ref->nframes * 3 * sizeof(double)) == 0);
    ofm_outputs_free(o);
    o = NULL;
    ofm_trial_free(t);

    /* no pelvis: no Plug-in Gait (so no tibia-based angles), but the lab
     * frame comes from the feet and gives the same TIBA */
    static const char *const nopelvis[] = {"LASI", NULL};
    t = edited(dy, nopelvis, NULL, 0, 0);
    CHECK(t && ofm_process_dynamic(t, cal, ds, &o, &err) == 0);
    CHECK(o && !ofm_outputs_find(o, "RHFTBA") && !ofm_outputs_find(o, "PELAng"));
    CHECK(o && ofm_outputs_find(o, "RFFHFA") && ofm_outputs_find(o, "LHXFFA"));
    a = o ? ofm_outputs_find(ref, "RTIBA") : NULL;
    b = o ? ofm_outputs_find(o, "RTIBA") : NULL;
    CHECK(a && b && memcmp(a->xyz, b->xyz, ref->nframes * 3 * sizeof(double)) == 0);
    ofm_outputs_free(o);
    o = NULL;
    ofm_trial_free(t);

    /* both sides absent: an error naming the markers */
    static const char *const noboth[] = {"RP5M", "LP5M", NULL};
    t = edited(dy, noboth, NULL, 0, 0);
    int rc = t ? ofm_process_dynamic(t, cal, ds, &o, &err) : -1;
    CHECK(rc == OFM_EMODEL && o == NULL);
    CHECK_MSG(strstr(err.msg, "LP5M") && strstr(err.msg, "RP5M"), "message: %s",
              err.msg);
    ofm_trial_free(t);

    /* a missing subject value names itself and how to set it */
    ofm_settings s2 = cal->settings, ov;
    ofm_calib *c2 = NULL;
    s2.leg_length[1] = NAN;
    ofm_settings_init(&ov);
    rc = ofm_calibrate(st, &s2, &c2, &err);
    CHECK(rc == 0);
    if (c2) {
        rc = ofm_process_dynamic(dy, c2, &ov, &o, &err);
        CHECK(rc == OFM_EMODEL && o == NULL);
        CHECK_MSG(strstr(err.msg, "RLegLength is missing") &&
                      strstr(err.msg, "--set RLegLength"),
                  "message: %s", err.msg);
    }
    ofm_calib_free(c2);

    /* the static trial without MMA on the left: left side not calibrated */
    static const char *const nolmma[] = {"LMMA", NULL};
    t = edited(st, nolmma, NULL, 0, 0);
    c2 = NULL;
    CHECK(t && ofm_calibrate(t, ss, &c2, &err) == 0);
    CHECK(c2 && !c2->side_present[0] && c2->side_present[1]);
    ofm_calib_free(c2);
    ofm_trial_free(t);
done:
    ofm_outputs_free(ref);
    ofm_calib_free(cal);
}

/* Mean over frames of component k of a channel. */
static double mean_of(const ofm_outputs *o, const char *name, int k)
{
    const ofm_channel *ch = ofm_outputs_find(o, name);
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; ch && i < o->nframes; i++)
        if (!isnan(ch->xyz[3 * i + k])) {
            sum += ch->xyz[3 * i + k];
            n++;
        }
    return n ? sum / (double)n : NAN;
}

/* Thigh and shank rotation offsets: the same offset on both sides turns
 * the femur / tibia the same way in Vicon's mirrored output conventions,
 * by about the offset (it is defined in a projection, so not exactly). */
static void test_rotation_offsets(const ofm_trial *st, const ofm_settings *ss,
                                  const ofm_trial *dy, const ofm_settings *ds)
{
    static const struct {
        const char *set, *angle;
    } cases[] = {{"ShankRotation", "KNA"}, {"ThighRotation", "HPA"}};
    ofm_calib *cal = NULL;
    ofm_outputs *ref = NULL;
    ofm_error err;
    CHECK(ofm_calibrate(st, ss, &cal, &err) == 0);
    CHECK(cal && ofm_process_dynamic(dy, cal, ds, &ref, &err) == 0);
    for (size_t c = 0; ref && c < 2; c++) {
        ofm_settings o = *ds;
        ofm_outputs *out = NULL;
        char l[32], r[32];
        snprintf(l, sizeof l, "L%s", cases[c].set);
        snprintf(r, sizeof r, "R%s", cases[c].set);
        set(&o, l, "10");
        set(&o, r, "10");
        CHECK(ofm_process_dynamic(dy, cal, &o, &out, &err) == 0);
        if (!out)
            continue;
        double d[2];
        for (int side = 0; side < 2; side++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", "LR"[side], cases[c].angle);
            d[side] = mean_of(out, name, 2) - mean_of(ref, name, 2);
        }
        printf("%s 10 deg: L%s z %+.2f, R%s z %+.2f deg\n", cases[c].set,
               cases[c].angle, d[0], cases[c].angle, d[1]);
        CHECK_MSG(d[0] * d[1] > 0, "%s: sides turn opposite ways", cases[c].set);
        for (int side = 0; side < 2; side++)
            CHECK_MSG(fabs(d[side]) > 5 && fabs(d[side]) < 20,
                      "%s: %c change %.2f deg", cases[c].set, "LR"[side], d[side]);
        ofm_outputs_free(out);
    }
    ofm_outputs_free(ref);
    ofm_calib_free(cal);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found");
    ofm_settings ss, ds;
    ofm_trial *st = load_trial("data/openofm/Default/static.c3d", &ss);
    ofm_trial *dy = load_trial("data/openofm/Default/dynamic.c3d", &ds);
    CHECK(st && dy);
    if (st && dy) {
        test_static_options(st, &ss);
        test_missing(st, &ss, dy, &ds);
        test_rotation_offsets(st, &ss, dy, &ds);
    }
    ofm_trial_free(st);
    ofm_trial_free(dy);
    return test_finish();
}
