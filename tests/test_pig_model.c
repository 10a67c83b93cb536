/*
 * test_pig_model.c — Plug-in Gait's lower body on real and changed data
 * (ofm/pig.h), beside test_pig_vicon.c's comparison with Vicon:
 *  - the chord with thigh/shank rotation (analytic: |KJC - KNE| = d, the
 *    right angle KNE-KJC-HJC, and THI seen along KJC -> HJC turned by the
 *    signed rotation from KNE, + on the left, - on the right);
 *  - AnkleAbAdd keeps |AJC - ANK| and turns the AJC by the angle given;
 *  - tibial torsion turns the knee's rotation by exactly -T (both sides);
 *  - a missing marker invalidates exactly the outputs that need it, in
 *    exactly those frames, and changes nothing else (bit for bit);
 *  - any walking direction: the lab turned by 90, 180, 270 degrees about
 *    the vertical gives the same angles (1e-9 deg) and turned bones;
 *  - subject prefixes, the rate (50 and 300 Hz), a one-sided marker set;
 *  - the flat-foot static: a raised heel with LFlatFoot gives the offsets
 *    of the same static with the heel at the toe's height;
 *  - the session calibration and walking-trial job give the same bytes
 *    with Plug-in Gait in a second thread as without, and the two-step
 *    calibration / the stream with its blocks' memory reserved ahead (what
 *    that thread runs) the same bits as the one-step calls.
 * Uses the Default subject (../shared); the analytic checks run without.
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/process.h"
#include "model/model_priv.h"
#include "platform/platform.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static void v_sub(double *o, const double *a, const double *b)
{
    for (int k = 0; k < 3; k++)
        o[k] = a[k] - b[k];
}
static double v_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static void v_cross(double *o, const double *a, const double *b)
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(o, t, sizeof t);
}
static double v_norm(const double *a)
{
    return sqrt(v_dot(a, a));
}

/* ---- a synthetic trial: one frame of markers ------------------------------ */

typedef struct mk {
    const char *name;
    double p[3];
} mk;

/* A standing subject facing +X (left = +Y), all 16 markers. */
static const mk STAND[] = {
    {"LASI", {120, 130, 1000}}, {"RASI", {120, -130, 1000}},
    {"LPSI", {-40, 50, 1020}},  {"RPSI", {-40, -50, 1020}},
    {"LTHI", {95, 175, 700}},   {"LKNE", {30, 150, 520}},
    {"LTIB", {80, 140, 300}},   {"LANK", {20, 130, 90}},
    {"LHEE", {-20, 100, 60}},   {"LTOE", {150, 115, 40}},
    {"RTHI", {100, -170, 690}}, {"RKNE", {35, -155, 515}},
    {"RTIB", {85, -135, 310}},  {"RANK", {25, -135, 92}},
    {"RHEE", {-15, -100, 62}},  {"RTOE", {155, -118, 42}}};
enum { NSTAND = sizeof STAND / sizeof STAND[0] };

/* n frames of STAND, frame i moved forward by step * i along +X. */
static ofm_trial *stand_trial(size_t n, double step)
{
    ofm_error err;
    ofm_trial *t = ofm_trial_new(n, 100, 1);
    for (size_t k = 0; t && k < NSTAND; k++) {
        double *m = ofm_trial_add_marker(t, STAND[k].name, &err);
        for (size_t i = 0; m && i < n; i++) {
            memcpy(m + 3 * i, STAND[k].p, sizeof STAND[k].p);
            m[3 * i] += step * (double)i;
        }
    }
    return t;
}

static void values_stand(ofm_pig_values *v)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    const char *kv[][2] = {{"LLegLength", "900"}, {"RLegLength", "900"},
                           {"LKneeWidth", "100"}, {"RKneeWidth", "100"},
                           {"LAnkleWidth", "70"}, {"RAnkleWidth", "70"},
                           {"PiGMarkerDiameter", "14"}};
    for (size_t i = 0; i < sizeof kv / sizeof kv[0]; i++)
        ofm_settings_set(&s, kv[i][0], kv[i][1], &err);
    CHECK(ofm_pig_values_resolve(NULL, "stand", &s, 3, v, &err) == OFM_OK);
}

static const double *chan(const ofm_outputs *o, const char *name)
{
    const ofm_channel *c = ofm_outputs_find(o, name);
    return c ? c->xyz : NULL;
}

static const double *marker(const ofm_trial *t, const char *name)
{
    return ofm_trial_marker(t, name);
}

/* The signed angle (rad) from a to b about axis n (all normal to n). */
static double signed_angle(const double *a, const double *b, const double *n)
{
    double c[3];
    v_cross(c, a, b);
    return atan2(v_dot(c, n) / v_norm(n), v_dot(a, b));
}

/* Thigh and shank rotation: the chord's three conditions, both sides. */
static void check_rotations(void)
{
    ofm_trial *t = stand_trial(1, 0);
    ofm_pig_values v;
    ofm_error err;
    values_stand(&v);
    const double psi = 12 * PI / 180, shank = -9 * PI / 180;
    for (int s = 0; s < 2; s++) {
        v.thigh_rotation[s] = psi;
        v.shank_rotation[s] = shank;
    }
    ofm_outputs *o = NULL;
    CHECK(ofm_pig_process(t, &v, 0, &o, &err) == OFM_OK);
    for (int s = 0; o && s < 2; s++) {
        char n[16];
        const char *S = s ? "R" : "L";
        snprintf(n, sizeof n, "%sFEO", S);
        const double *kjc = chan(o, n);
        snprintf(n, sizeof n, "%sFEP", S);
        const double *hjc = chan(o, n);
        snprintf(n, sizeof n, "%sTIO", S);
        const double *ajc = chan(o, n);
        snprintf(n, sizeof n, "%sKNE", S);
        const double *kne = marker(t, n);
        snprintf(n, sizeof n, "%sTHI", S);
        const double *thi = marker(t, n);
        snprintf(n, sizeof n, "%sANK", S);
        const double *ank = marker(t, n);
        snprintf(n, sizeof n, "%sTIB", S);
        const double *tib = marker(t, n);
        CHECK(kjc && hjc && ajc && kne && thi && ank && tib);
        if (!kjc || !hjc || !ajc || !kne || !thi || !ank || !tib)
            continue;
        struct {
            const double *c, *j, *p, *w;
            double d, phi;
            const char *what;
        } ch[2] = {{kjc, kne, hjc, thi, 50 + 7, s ? -psi : psi, "KJC"},
                   {ajc, ank, kjc, tib, 35 + 7, s ? -shank : shank, "AJC"}};
        for (int k = 0; k < 2; k++) {
            double cj[3], cp[3], cw[3], wp[3], jp[3];
            v_sub(cj, ch[k].j, ch[k].c);
            v_sub(cp, ch[k].p, ch[k].c);
            v_sub(cw, ch[k].w, ch[k].c);
            double a[3];
            for (int i = 0; i < 3; i++)
                a[i] = cp[i] / v_norm(cp);
            /* W projected on the plane normal to C -> P */
            double d = v_dot(cw, a);
            for (int i = 0; i < 3; i++)
                wp[i] = cw[i] - d * a[i];
            d = v_dot(cj, a);
            for (int i = 0; i < 3; i++)
                jp[i] = cj[i] - d * a[i];
            double got = signed_angle(jp, wp, a);
            CHECK_MSG(fabs(v_norm(cj) - ch[k].d) < 1e-9, "%s%s: |C - J| %.12g, want %g", S,
                      ch[k].what, v_norm(cj), ch[k].d);
            CHECK_MSG(fabs(v_dot(cj, cp)) < 1e-7, "%s%s: no right angle (%.3g)", S,
                      ch[k].what, v_dot(cj, cp));
            CHECK_MSG(fabs(got - ch[k].phi) < 1e-9, "%s%s: wand at %.9f deg, want %.9f", S,
                      ch[k].what, got * 180 / PI, ch[k].phi * 180 / PI);
        }
    }
    ofm_outputs_free(o);
    /* without rotation: the plain chord, in the plane of J, P, W */
    values_stand(&v);
    CHECK(ofm_pig_process(t, &v, 0, &o, &err) == OFM_OK);
    const double *kjc = o ? chan(o, "LFEO") : NULL, *hjc = o ? chan(o, "LFEP") : NULL;
    if (kjc && hjc) {
        double a[3], b[3], c[3], n[3];
        v_sub(a, marker(t, "LKNE"), kjc);
        v_sub(b, hjc, kjc);
        v_sub(c, marker(t, "LTHI"), kjc);
        v_cross(n, a, b);
        CHECK_MSG(fabs(v_dot(n, c)) / v_norm(n) < 1e-9, "plain chord off the THI plane");
    }
    ofm_outputs_free(o);
    ofm_trial_free(t);
}

/* AnkleAbAdd: |AJC - ANK| kept, AJC turned by the angle about ANK. */
static void check_abadd(void)
{
    ofm_trial *t = stand_trial(1, 0);
    ofm_pig_values v;
    ofm_error err;
    values_stand(&v);
    ofm_outputs *a = NULL, *b = NULL;
    CHECK(ofm_pig_process(t, &v, 0, &a, &err) == OFM_OK);
    const double g = 7 * PI / 180;
    v.ankle_abadd[0] = v.ankle_abadd[1] = g;
    CHECK(ofm_pig_process(t, &v, 0, &b, &err) == OFM_OK);
    for (int s = 0; a && b && s < 2; s++) {
        const char *ajc = s ? "RTIO" : "LTIO";
        const double *p0 = chan(a, ajc), *p1 = chan(b, ajc);
        const double *ank = marker(t, s ? "RANK" : "LANK");
        const double *kjc = chan(a, s ? "RFEO" : "LFEO");
        double u[3], w[3], n[3], q[3], r[3];
        v_sub(u, p0, ank);
        v_sub(w, p1, ank);
        CHECK_MSG(fabs(v_norm(u) - v_norm(w)) < 1e-9, "AnkleAbAdd changed |AJC - ANK|");
        /* the axis: n = (KJC - AJC) x (ANK - AJC), right-handed */
        v_sub(q, kjc, p0);
        v_sub(r, ank, p0);
        v_cross(n, q, r);
        double got = signed_angle(u, w, n);
        CHECK_MSG(fabs(got - g) < 1e-9, "AnkleAbAdd turned the AJC by %.9f deg, want 7",
                  got * 180 / PI);
    }
    ofm_outputs_free(a);
    ofm_outputs_free(b);
    ofm_trial_free(t);
}

/* Tibial torsion T: the knee's rotation (z) moves by exactly -T on both
 * sides (the proximal tibia is the distal one turned about its z), its
 * flexion and ab/adduction stay. */
static void check_torsion(void)
{
    ofm_trial *t = stand_trial(3, 300);
    ofm_pig_values v;
    ofm_error err;
    values_stand(&v);
    ofm_outputs *a = NULL, *b = NULL;
    CHECK(ofm_pig_process(t, &v, 0, &a, &err) == OFM_OK);
    const double T = -21.0;
    v.tibial_torsion[0] = v.tibial_torsion[1] = T * PI / 180;
    CHECK(ofm_pig_process(t, &v, 0, &b, &err) == OFM_OK);
    for (int s = 0; a && b && s < 2; s++) {
        const double *k0 = chan(a, s ? "RKneeAngles" : "LKneeAngles");
        const double *k1 = chan(b, s ? "RKneeAngles" : "LKneeAngles");
        CHECK(k0 && k1);
        if (!k0 || !k1)
            continue;
        CHECK_MSG(fabs(k1[0] - k0[0]) < 1e-9 && fabs(k1[1] - k0[1]) < 1e-9,
                  "torsion moved the knee's flexion or ab/adduction");
        CHECK_MSG(fabs((k1[2] - k0[2]) - (-T)) < 1e-9 || fabs((k1[2] - k0[2]) - T) < 1e-9,
                  "%s knee rotation moved by %.9f, not by the torsion", s ? "R" : "L",
                  k1[2] - k0[2]);
        CHECK_MSG(fabs((k1[2] - k0[2]) + T) < 1e-9, "%s knee rotation moved by %.9f, want %g",
                  s ? "R" : "L", k1[2] - k0[2], -T);
    }
    ofm_outputs_free(a);
    ofm_outputs_free(b);
    ofm_trial_free(t);
}

/* The flat-foot static: HEE raised by 20 mm, FlatFoot, SoleDelta 0: the
 * offsets of the same static with HEE at TOE's height (no FlatFoot). */
static void check_flat_foot(void)
{
    ofm_trial *raised = stand_trial(4, 0), *level = stand_trial(4, 0);
    double *hr = (double *)marker(raised, "LHEE"), *hl = (double *)marker(level, "LHEE");
    const double *toe = marker(level, "LTOE");
    for (size_t i = 0; i < 4; i++) {
        hr[3 * i + 2] += 20;
        hl[3 * i + 2] = toe[3 * i + 2];
    }
    ofm_pig_values v;
    ofm_pig_calib a, b;
    ofm_error err;
    values_stand(&v);
    CHECK(ofm_pig_calibrate(level, &v, &b, &err) == OFM_OK);
    v.flat_foot[0] = 1;
    CHECK(ofm_pig_calibrate(raised, &v, &a, &err) == OFM_OK);
    CHECK_MSG(fabs(a.v.static_plantflex[0] - b.v.static_plantflex[0]) < 1e-12 &&
                  fabs(a.v.static_rotoff[0] - b.v.static_rotoff[0]) < 1e-12,
              "flat foot: %.12g %.12g, want %.12g %.12g", a.v.static_plantflex[0],
              a.v.static_rotoff[0], b.v.static_plantflex[0], b.v.static_rotoff[0]);
    /* the right foot, not flat, keeps its own */
    CHECK(a.v.static_plantflex[1] == b.v.static_plantflex[1]);
    ofm_trial_free(raised);
    ofm_trial_free(level);
}

/* ---- the Default walk ------------------------------------------------------ */

static ofm_c3d *load(const char *rel)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(test_shared_path(rel), &c, &err) != OFM_OK)
        fprintf(stderr, "%s: %s\n", rel, err.msg);
    return c;
}

static ofm_outputs *run_c3d(const ofm_c3d *c, const ofm_pig_values *v)
{
    ofm_trial *t = NULL;
    ofm_outputs *o = NULL;
    ofm_error err;
    if (ofm_trial_from_c3d(c, "dynamic.c3d", &t, &err) == OFM_OK &&
        ofm_pig_process(t, v, 0, &o, &err) != OFM_OK)
        fprintf(stderr, "dynamic.c3d: %s\n", err.msg);
    ofm_trial_free(t);
    return o;
}

static int same_bits(const double *a, const double *b, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (memcmp(&a[i], &b[i], sizeof a[i]) != 0 && !(isnan(a[i]) && isnan(b[i])))
            return 0;
    return 1;
}

/* Which channels need marker m (by the model's dependencies). */
static int depends(const char *ch, const char *m)
{
    int side = m[0] == 'L' ? 0 : m[0] == 'R' ? 1 : -1;
    const char *base = m + 1;
    int pelvis = strcmp(m, "LASI") == 0 || strcmp(m, "RASI") == 0 ||
                 strcmp(m, "LPSI") == 0 || strcmp(m, "RPSI") == 0;
    if (pelvis)
        return 1; /* everything rests on the pelvis */
    char cs = ch[0];
    if ((cs == 'L' && side != 0) || (cs == 'R' && side != 1) || strncmp(ch, "PEL", 3) == 0)
        return 0;
    const char *c = ch + 1;
    int femur = strcmp(base, "THI") == 0 || strcmp(base, "KNE") == 0;
    int tibia = femur || strcmp(base, "TIB") == 0 || strcmp(base, "ANK") == 0;
    int foot = tibia || strcmp(base, "TOE") == 0;
    if (strstr(c, "PelvisAngles"))
        return 0;
    if (strstr(c, "HipAngles") || strncmp(c, "FE", 2) == 0)
        return femur;
    if (strstr(c, "KneeAngles") || strncmp(c, "TI", 2) == 0)
        return tibia;
    return foot; /* ankle, foot progression, abs ankle, foot and toe bones */
}

/* A marker missing in frames 60..79: exactly its dependants are invalid
 * there, and every other sample is bit for bit the complete run's. */
static void check_gaps(const ofm_c3d *dy, const ofm_pig_values *v, const ofm_outputs *full)
{
    static const char *const gone[] = {"LKNE", "RTIB", "LTOE", "RASI", "LTHI", "RANK"};
    for (size_t g = 0; g < sizeof gone / sizeof gone[0]; g++) {
        ofm_c3d *c = load("data/openofm/Default/dynamic.c3d");
        long p = c ? ofm_c3d_point_index(c, gone[g]) : -1;
        CHECK(p >= 0);
        if (p < 0) {
            ofm_c3d_free(c);
            continue;
        }
        for (size_t f = 60; f < 80; f++) {
            float *s = ofm_c3d_sample(c, f, (size_t)p);
            s[0] = s[1] = s[2] = 0;
            s[3] = -1;
        }
        ofm_outputs *o = run_c3d(c, v);
        CHECK(o && o->nchannels == full->nchannels);
        size_t bad = 0;
        for (size_t k = 0; o && k < o->nchannels && k < full->nchannels; k++) {
            const ofm_channel *a = &o->channels[k], *b = &full->channels[k];
            int dep = depends(a->name, gone[g]);
            /* a heel or toe gap changes the foot bones' length, a trial
             * mean, in every frame: only their validity is checked */
            int mean = (strcmp(gone[g] + 1, "TOE") == 0) &&
                       (strncmp(a->name + 1, "FO", 2) == 0 || strncmp(a->name + 1, "TO", 2) == 0);
            for (size_t i = 0; i < o->nframes; i++) {
                int in = i >= 60 && i < 80;
                int nan = isnan(a->xyz[3 * i]) || isnan(a->xyz[3 * i + 1]) ||
                          isnan(a->xyz[3 * i + 2]);
                if (in && dep) {
                    bad += !nan;
                    continue;
                }
                if (mean)
                    bad += nan;
                else
                    bad += !same_bits(a->xyz + 3 * i, b->xyz + 3 * i, 3);
            }
        }
        CHECK_MSG(bad == 0, "%s missing in frames 60-79: %zu samples not as the model's "
                            "dependencies say", gone[g], bad);
        ofm_outputs_free(o);
        ofm_c3d_free(c);
    }
    (void)dy;
}

/* The lab turned about the vertical: the same angles; bones turned. */
static void check_directions(const ofm_pig_values *v, const ofm_outputs *full)
{
    for (int q = 1; q < 4; q++) {
        ofm_c3d *c = load("data/openofm/Default/dynamic.c3d");
        double a = q * PI / 2, ca = q == 2 ? -1 : 0, sa = q == 1 ? 1 : q == 3 ? -1 : 0;
        (void)a;
        for (size_t i = 0; c && i < c->nframes * c->npoints; i++) {
            float *s = c->points + 4 * i;
            float x = s[0], y = s[1];
            s[0] = (float)(ca * x - sa * y);
            s[1] = (float)(sa * x + ca * y);
        }
        ofm_outputs *o = c ? run_c3d(c, v) : NULL;
        double worst = 0, bone = 0;
        for (size_t k = 0; o && k < o->nchannels; k++) {
            const ofm_channel *x = &o->channels[k], *y = &full->channels[k];
            for (size_t i = 0; i < o->nframes; i++) {
                const double *p = x->xyz + 3 * i, *r = y->xyz + 3 * i;
                if (x->kind == OFM_OUT_ANGLE) {
                    for (int j = 0; j < 3; j++) {
                        double d = fabs(p[j] - r[j]);
                        if (!(d <= worst))
                            worst = d;
                    }
                } else {
                    double t[3] = {ca * r[0] - sa * r[1], sa * r[0] + ca * r[1], r[2]};
                    for (int j = 0; j < 3; j++) {
                        double d = fabs(p[j] - t[j]);
                        if (!(d <= bone))
                            bone = d;
                    }
                }
            }
        }
        printf("  lab turned %3d deg: angles within %.2e deg, bones %.2e mm\n", q * 90, worst,
               bone);
        CHECK_MSG(o && worst < 1e-9, "turned %d deg: angles differ by %.3g", q * 90, worst);
        CHECK_MSG(o && bone < 1e-9, "turned %d deg: bones differ by %.3g", q * 90, bone);
        ofm_outputs_free(o);
        ofm_c3d_free(c);
    }
}

/* Prefixes, rate, one side: the same numbers. */
static void check_variants(const ofm_pig_values *v, const ofm_outputs *full)
{
    ofm_error err;
    /* subject prefixes */
    ofm_c3d *c = load("data/openofm/Default/dynamic.c3d");
    for (size_t p = 0; c && p < c->npoints; p++) {
        char lab[256];
        snprintf(lab, sizeof lab, "Jane Doe:%s", c->point_labels[p]);
        char *d = malloc(strlen(lab) + 1);
        strcpy(d, lab);
        free(c->point_labels[p]);
        c->point_labels[p] = d;
    }
    const char *pre[1] = {"Jane Doe:"};
    ofm_c3d_set_strings(c, "SUBJECTS", "LABEL_PREFIXES", 1, pre, &err);
    ofm_outputs *o = c ? run_c3d(c, v) : NULL;
    int same = o && o->nchannels == full->nchannels;
    for (size_t k = 0; same && k < o->nchannels; k++)
        same = same_bits(o->channels[k].xyz, full->channels[k].xyz, 3 * o->nframes);
    CHECK_MSG(same, "subject prefixes changed the outputs");
    ofm_outputs_free(o);
    ofm_c3d_free(c);
    /* the rate: 50 and 300 Hz */
    for (int r = 0; r < 2; r++) {
        c = load("data/openofm/Default/dynamic.c3d");
        if (c)
            c->point_rate = r ? 300 : 50;
        o = c ? run_c3d(c, v) : NULL;
        same = o && o->nchannels == full->nchannels && o->rate == (r ? 300 : 50);
        for (size_t k = 0; same && k < o->nchannels; k++)
            same = same_bits(o->channels[k].xyz, full->channels[k].xyz, 3 * o->nframes);
        CHECK_MSG(same, "%d Hz changed the outputs", r ? 300 : 50);
        ofm_outputs_free(o);
        ofm_c3d_free(c);
    }
    /* the left leg's markers only (a one-sided set): the left and pelvis
     * channels as before, no right ones */
    c = load("data/openofm/Default/dynamic.c3d");
    static const char *const right[] = {"RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE"};
    for (size_t k = 0; c && k < 6; k++) {
        long p = ofm_c3d_point_index(c, right[k]);
        if (p >= 0)
            ofm_c3d_remove_point(c, (size_t)p);
    }
    o = c ? run_c3d(c, v) : NULL;
    size_t left = 0, rights = 0;
    same = o != NULL;
    for (size_t k = 0; o && k < o->nchannels; k++) {
        const ofm_channel *x = &o->channels[k];
        const ofm_channel *y = ofm_outputs_find(full, x->name);
        if (x->name[0] == 'R' && strcmp(x->name, "RPelvisAngles") != 0)
            rights++;
        else
            left++;
        same = same && y && same_bits(x->xyz, y->xyz, 3 * o->nframes);
    }
    CHECK_MSG(same && rights == 0 && left == 7 + 4 + 16, "left-only set: %zu channels, %zu "
              "right ones, %s", left, rights, same ? "same numbers" : "other numbers");
    ofm_outputs_free(o);
    ofm_c3d_free(c);
}

/* The session and the job with and without the second thread (one the
 * call starts, or one helper kept for the whole session, as `ofm process`
 * does): the same calibration text and the same files. */
static void check_threads(void)
{
    ofm_error err;
    ofm_settings over;
    ofm_settings_init(&over);
    ofm_settings_set(&over, "PiG", "on", &err);
    ofm_settings_set(&over, "PiGMarkerDiameter", "14", &err);
    ofm_calib *cal[3] = {NULL, NULL, NULL};
    char *text[3] = {NULL, NULL, NULL};
    ofm_worker *w = ofm_worker_start();
    /* no helper where the process may use one processor only */
    CHECK_MSG(plat_ncpu() < 2 ? w == NULL : w != NULL,
              "ofm_worker_start on %d processor(s): %s", plat_ncpu(), w ? "a helper" : "none");
    for (int k = 0; k < 3; k++) {
        ofm_c3d *st = load("data/openofm/Default/static.c3d");
        ofm_session_opts o = {OFM_SESSION_CONSUME | (k ? OFM_SESSION_THREADS : 0),
                              k == 2 ? w : NULL};
        CHECK(st && ofm_calibrate_session_c3d_opts(st, &o, "static.c3d", &over, &cal[k],
                                                   NULL, &err) == OFM_OK);
        CHECK(cal[k] && cal[k]->npig > 0 && ofm_calib_format(cal[k], &text[k], NULL, &err) == 0);
        ofm_c3d_free(st);
    }
    for (int k = 1; k < 3; k++)
        CHECK_MSG(text[0] && text[k] && strcmp(text[0], text[k]) == 0,
                  "the calibration differs with the second thread (%s)",
                  k == 2 ? "the session's helper" : "the call's");
    /* the walking trial in one block and in blocks of 64 and 70 frames
     * (205 frames: a short last block), C3D and CSV: with the second
     * thread, PiG's CSV cells are made there and spliced into the rows */
    static const size_t blocks[3] = {0, 64, 70};
    char *csv0 = NULL;
    size_t lcsv0 = 0;
    for (int bi = 0; bi < 3 && cal[0]; bi++) {
        char out[3][4200], csv[3][4200];
        for (int k = 0; k < 3; k++) {
            snprintf(out[k], sizeof out[k], "%s/pm_%d.c3d", test_tmpdir(), k);
            snprintf(csv[k], sizeof csv[k], "%s/pm_%d.csv", test_tmpdir(), k);
            ofm_c3d *dy = load("data/openofm/Default/dynamic.c3d");
            ofm_session_opts o = {k ? OFM_SESSION_THREADS : 0, k == 2 ? w : NULL};
            CHECK(dy && ofm_process_c3d_opts(dy, "dynamic.c3d", cal[0], &over, &over, out[k],
                                             csv[k], blocks[bi], &o, NULL, NULL,
                                             &err) == OFM_OK);
            ofm_c3d_free(dy);
        }
        size_t la = 0, lb = 0, lc = 0, ld = 0, le = 0, lf = 0;
        char *a = test_read_file(out[0], &la), *b = test_read_file(out[1], &lb);
        char *c = test_read_file(csv[0], &lc), *d = test_read_file(csv[1], &ld);
        char *e = test_read_file(out[2], &le), *f = test_read_file(csv[2], &lf);
        CHECK_MSG(a && b && la == lb && memcmp(a, b, la) == 0,
                  "the walking trial's C3D differs with the second thread (block %zu)",
                  blocks[bi]);
        CHECK_MSG(c && d && lc == ld && memcmp(c, d, lc) == 0,
                  "the walking trial's CSV differs with the second thread (block %zu)",
                  blocks[bi]);
        CHECK_MSG(a && e && la == le && memcmp(a, e, la) == 0,
                  "the walking trial's C3D differs with the session's helper (block %zu)",
                  blocks[bi]);
        CHECK_MSG(c && f && lc == lf && memcmp(c, f, lc) == 0,
                  "the walking trial's CSV differs with the session's helper (block %zu)",
                  blocks[bi]);
        free(e);
        free(f);
        /* the rows carry PiG's columns (206 lines: the header and 205 frames) */
        size_t lines = 0;
        for (size_t i = 0; c && i < lc; i++)
            lines += c[i] == '\n';
        CHECK_MSG(c && lines == 206 && strstr(c, "LKneeAngles_X"), "CSV: %zu lines", lines);
        if (bi == 0) {
            csv0 = c;
            lcsv0 = lc;
            c = NULL;
            /* more runs with the session's helper: whether this thread
             * formats some of the rows while the helper writes the others
             * depends on timing; the bytes do not */
            for (int r = 0; r < 8 && csv0; r++) {
                ofm_c3d *dy = load("data/openofm/Default/dynamic.c3d");
                ofm_session_opts o = {OFM_SESSION_THREADS, w};
                CHECK(dy && ofm_process_c3d_opts(dy, "dynamic.c3d", cal[0], &over, &over,
                                                 out[2], csv[2], 0, &o, NULL, NULL,
                                                 &err) == OFM_OK);
                ofm_c3d_free(dy);
                size_t lr = 0;
                char *rr = test_read_file(csv[2], &lr);
                CHECK_MSG(rr && lr == lcsv0 && memcmp(rr, csv0, lr) == 0,
                          "the CSV differs with the session's helper (run %d)", r);
                free(rr);
            }
        } else {
            CHECK_MSG(csv0 && d && ld == lcsv0 && memcmp(csv0, d, ld) == 0,
                      "the CSV in blocks of %zu differs from the one block's", blocks[bi]);
        }
        free(a);
        free(b);
        free(c);
        free(d);
        for (int k = 0; k < 3; k++) {
            plat_remove(out[k]);
            plat_remove(csv[k]);
        }
    }
    free(csv0);
    for (int k = 0; k < 3; k++) {
        ofm_calib_free(cal[k]);
        free(text[k]);
    }
    ofm_worker_stop(w);
}

/* The two-step calibration (buffers made first, in this thread) and a
 * stream whose blocks' memory is reserved ahead give bit for bit what the
 * one-step calls give, also when a reservation names other frames than the
 * block asked for; and they refuse what those refuse. */
static void check_reserve(const ofm_c3d *st, const ofm_c3d *dy, const ofm_pig_values *v)
{
    ofm_error err;
    ofm_pig_calib one, two;
    ofm_pig_cal_work *w = NULL;
    CHECK(ofm_pig_calibrate_c3d(st, "static.c3d", v, &one, &err) == OFM_OK);
    CHECK(ofm_pig_cal_prepare(st, "static.c3d", &w, &err) == OFM_OK && w);
    CHECK(w && ofm_pig_cal_run(w, v, &two, &err) == OFM_OK);
    CHECK_MSG(w &&
                  memcmp(one.v.static_plantflex, two.v.static_plantflex,
                         sizeof one.v.static_plantflex) == 0 &&
                  memcmp(one.v.static_rotoff, two.v.static_rotoff, sizeof one.v.static_rotoff) == 0 &&
                  memcmp(&one.v.inter_asis, &two.v.inter_asis, sizeof one.v.inter_asis) == 0 &&
                  memcmp(one.v.asis_troc, two.v.asis_troc, sizeof one.v.asis_troc) == 0 &&
                  one.nframes == two.nframes &&
                  one.side_present[0] == two.side_present[0] &&
                  one.side_present[1] == two.side_present[1] && one.nframes > 0,
              "the two-step calibration differs: plantflex %.17g / %.17g",
              one.v.static_plantflex[0], two.v.static_plantflex[0]);
    ofm_pig_cal_free(w);
    w = (ofm_pig_cal_work *)1;
    CHECK(ofm_pig_cal_prepare(NULL, "x", &w, &err) == OFM_EUSAGE && w == NULL);
    CHECK(ofm_pig_cal_run(NULL, v, &two, &err) == OFM_EUSAGE);

    ofm_pig_stream *s[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++)
        CHECK(ofm_pig_stream_open_c3d(dy, "dynamic.c3d", &one.v, 0, &s[k], &err) == OFM_OK);
    if (!s[0] || !s[1]) {
        ofm_pig_stream_close(s[0]);
        ofm_pig_stream_close(s[1]);
        return;
    }
    size_t n = dy->nframes, cut[4] = {0, n / 2, n / 2 + 7, n};
    int differ = 0;
    CHECK(ofm_pig_stream_reserve(s[1], 0, n + 1, &err) == OFM_EUSAGE);
    CHECK(ofm_pig_stream_reserve(s[1], n + 1, 0, &err) == OFM_EUSAGE);
    for (int b = 0; b < 3; b++) {
        size_t f0 = cut[b], m = cut[b + 1] - cut[b];
        /* block 1 is reserved for other frames (its own made by the call) */
        CHECK(ofm_pig_stream_reserve(s[1], b == 1 ? f0 + 1 : f0, b == 1 ? m - 1 : m,
                                     &err) == OFM_OK);
        const ofm_outputs *o[2] = {NULL, NULL};
        for (int k = 0; k < 2; k++)
            CHECK(ofm_pig_stream_block(s[k], f0, m, &o[k], &err) == OFM_OK);
        if (!o[0] || !o[1] || o[0]->nchannels != o[1]->nchannels || o[0]->nframes != m ||
            o[1]->nframes != m || o[0]->first_frame != o[1]->first_frame) {
            differ++;
            continue;
        }
        for (size_t c = 0; c < o[0]->nchannels; c++)
            if (strcmp(o[0]->channels[c].name, o[1]->channels[c].name) != 0 ||
                !same_bits(o[0]->channels[c].xyz, o[1]->channels[c].xyz, 3 * m))
                differ++;
    }
    CHECK_MSG(differ == 0, "%d channel blocks differ with memory reserved ahead", differ);
    ofm_pig_stream_close(s[0]);
    ofm_pig_stream_close(s[1]);
}

/* The CSV rows made in memory (the calling thread's share of a block's
 * rows while the helper writes the rest: process_file.c) are the bytes the
 * file rows are, for a range of frames, with all channels formatted and
 * with the last ones' cells made beforehand (the helper's tail). */
static void check_csv_rows_mem(const ofm_outputs *o)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/rows_mem.csv", test_tmpdir());
    size_t i0 = 3, n = 40, k = o->nchannels / 2, lf = 0;
    FILE *f = fopen(path, "wb");
    CHECK(f && ofm_outputs_csv_rows(f, o, i0, n) == 0);
    if (f)
        fclose(f);
    char *file = test_read_file(path, &lf);
    plat_remove(path);
    size_t cap = ofm_outputs_csv_cells_size(o, n) + 26 * n;
    char *a = malloc(cap), *b = malloc(cap);
    ofm_outputs tail = *o;
    tail.channels = o->channels + k;
    tail.nchannels = o->nchannels - k;
    char *tc = malloc(ofm_outputs_csv_cells_size(&tail, o->nframes) + 1);
    size_t *te = malloc(o->nframes * sizeof *te);
    CHECK(file && a && b && tc && te && lf > 0);
    if (file && a && b && tc && te) {
        size_t la = ofm_outputs_csv_rows_mem(a, o, o->nchannels, i0, n, NULL, NULL);
        ofm_outputs_csv_cells(&tail, o->nframes, tc, te);
        size_t lb = ofm_outputs_csv_rows_mem(b, o, k, i0, n, tc, te);
        CHECK_MSG(la == lf && memcmp(a, file, lf) == 0, "CSV rows in memory: %zu bytes, "
                  "the file's %zu, %s", la, lf, la == lf ? "other bytes" : "");
        CHECK_MSG(lb == lf && memcmp(b, file, lf) == 0, "CSV rows in memory with a tail of "
                  "%zu channels: %zu bytes, the file's %zu", o->nchannels - k, lb, lf);
        CHECK(la <= cap && lb <= cap);
    }
    free(file);
    free(a);
    free(b);
    free(tc);
    free(te);
}

int main(void)
{
    check_rotations();
    check_abadd();
    check_torsion();
    check_flat_foot();
    if (!test_shared_dir()) {
        printf("test_pig_model: the Default subject (../shared or $OFM_SHARED) not found: "
               "its checks are skipped\n");
        return test_finish();
    }
    ofm_c3d *st = load("data/openofm/Default/static.c3d");
    ofm_c3d *dy = load("data/openofm/Default/dynamic.c3d");
    CHECK(st && dy);
    if (st && dy) {
        ofm_settings over;
        ofm_error err;
        ofm_pig_values v;
        ofm_pig_calib cal;
        ofm_trial *ts = NULL;
        ofm_settings_init(&over);
        ofm_settings_set(&over, "PiGMarkerDiameter", "14", &err);
        CHECK(ofm_pig_values_resolve(st, "static.c3d", &over, 3, &v, &err) == OFM_OK);
        CHECK(ofm_trial_from_c3d(st, "static.c3d", &ts, &err) == OFM_OK);
        CHECK(ts && ofm_pig_calibrate(ts, &v, &cal, &err) == OFM_OK);
        ofm_outputs *full = run_c3d(dy, &cal.v);
        CHECK(full && full->nchannels == 48);
        if (full) {
            check_csv_rows_mem(full);
            check_gaps(dy, &cal.v, full);
            check_directions(&cal.v, full);
            check_variants(&cal.v, full);
        }
        ofm_outputs_free(full);
        ofm_trial_free(ts);
        check_reserve(st, dy, &v);
        check_threads();
    }
    ofm_c3d_free(st);
    ofm_c3d_free(dy);
    return test_finish();
}
