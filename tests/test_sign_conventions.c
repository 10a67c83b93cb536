/*
 * test_sign_conventions.c — the positive directions documented in
 * docs/outputs.md and used for the `ofm plot` axis labels, checked by
 * moving markers, not by reading the model's code.
 *
 * For each check a rigid marker cluster of the Default walking trial is
 * rotated by +3 degrees about an axis built from the raw markers only
 * (forward = HEE -> TOE, medial = P5M -> P1M made perpendicular, up =
 * their cross product; the walking direction from the pelvis), in the
 * anatomical direction named, and the trial is processed again with the
 * same calibration. The named component must grow by about 3 degrees
 * (median over frames between 1.5 and 4.5) and change more than either
 * other component, on both sides. (The others do move: the marker-built
 * axes are not the model's segment axes, e.g. the left hindfoot sits about
 * 5 degrees externally rotated on the tibia, so a rotation about "up" of
 * the foot also shows up in the sagittal angle, up to ~1.6 degrees here.)
 */
#include "ofm/capi.h"
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct { double x, y, z; } v3;

static v3 vsub(v3 a, v3 b) { return (v3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static v3 vadd(v3 a, v3 b) { return (v3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static v3 vmul(v3 a, double s) { return (v3){a.x * s, a.y * s, a.z * s}; }
static double vdot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3 vcross(v3 a, v3 b)
{
    return (v3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z,
                a.x * b.y - a.y * b.x};
}
static v3 vunit(v3 a) { return vmul(a, 1.0 / sqrt(vdot(a, a))); }

/* Rodrigues: v rotated about unit axis n by angle t (radians). */
static v3 rotate(v3 v, v3 n, double t)
{
    return vadd(vadd(vmul(v, cos(t)), vmul(vcross(n, v), sin(t))),
                vmul(n, vdot(n, v) * (1.0 - cos(t))));
}

static double *marker(ofm_trial *t, const char *name)
{
    for (size_t i = 0; i < t->nmarkers; i++)
        if (strcmp(t->names[i], name) == 0)
            return t->xyz + i * t->nframes * 3;
    return NULL;
}

static int get(ofm_trial *t, const char *side, const char *name, size_t f,
               v3 *out)
{
    char full[32];
    snprintf(full, sizeof full, "%s%s", side, name);
    const double *m = marker(t, full);
    if (!m || isnan(m[f * 3]))
        return -1;
    *out = (v3){m[f * 3], m[f * 3 + 1], m[f * 3 + 2]};
    return 0;
}

typedef enum { AX_FOOT_DORSI, AX_FOOT_SUP, AX_FOOT_ADD, AX_FOOT_ABD, AX_TIB_FWD,
               AX_TIB_LAT, AX_TIB_INT } axis_kind;

/* Rotate the cluster markers of one side by +deg in direction kind. */
static void rotate_cluster(ofm_trial *t, int side, const char *const *names,
                           size_t nnames, axis_kind kind, double deg, v3 walk,
                           const double *pivot)
{
    const char *s = side == OFM_RIGHT ? "R" : "L";
    for (size_t f = 0; f < t->nframes; f++) {
        v3 hee, toe, p1m, p5m;
        if (get(t, s, "HEE", f, &hee) || get(t, s, "TOE", f, &toe) ||
            get(t, s, "P1M", f, &p1m) || get(t, s, "P5M", f, &p5m))
            continue;
        v3 fwd = vunit(vsub(toe, hee));
        v3 med = vsub(p1m, p5m);
        med = vunit(vsub(med, vmul(fwd, vdot(med, fwd))));
        v3 up = side == OFM_RIGHT ? vcross(fwd, med) : vcross(med, fwd);
        v3 labup = {0, 0, 1};
        v3 n;
        switch (kind) {
        case AX_FOOT_DORSI: n = vcross(fwd, up); break;            /* toes up */
        case AX_FOOT_SUP: n = side == OFM_RIGHT ? fwd : vmul(fwd, -1); break;
        case AX_FOOT_ADD: n = side == OFM_RIGHT ? up : vmul(up, -1); break;
        case AX_FOOT_ABD: n = side == OFM_RIGHT ? vmul(up, -1) : up; break;
        case AX_TIB_FWD: n = vcross(labup, walk); break;  /* top forward */
        case AX_TIB_LAT: n = side == OFM_RIGHT ? walk : vmul(walk, -1); break;
        default: n = side == OFM_RIGHT ? labup : vmul(labup, -1); break;
        }
        n = vunit(n);
        /* pivot: a given point, else the cluster's centre in this frame */
        v3 c = {0, 0, 0};
        size_t k = 0;
        if (pivot) {
            if (isnan(pivot[f * 3]))
                continue;
            c = (v3){pivot[f * 3], pivot[f * 3 + 1], pivot[f * 3 + 2]};
        } else {
            for (size_t i = 0; i < nnames; i++) {
                v3 p;
                if (get(t, s, names[i], f, &p) == 0) {
                    c = vadd(c, p);
                    k++;
                }
            }
            if (k == 0)
                continue;
            c = vmul(c, 1.0 / (double)k);
        }
        for (size_t i = 0; i < nnames; i++) {
            char full[32];
            snprintf(full, sizeof full, "%s%s", s, names[i]);
            double *m = marker(t, full);
            if (!m || isnan(m[f * 3]))
                continue;
            v3 p = {m[f * 3], m[f * 3 + 1], m[f * 3 + 2]};
            v3 q = vadd(c, rotate(vsub(p, c), n, deg * 3.14159265358979323846 / 180.0));
            m[f * 3] = q.x;
            m[f * 3 + 1] = q.y;
            m[f * 3 + 2] = q.z;
        }
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median over valid frames of (after - before) for component k. */
static double median_change(const ofm_outputs *a, const ofm_outputs *b,
                            const char *name, int k)
{
    const ofm_channel *ca = ofm_outputs_find(a, name);
    const ofm_channel *cb = ofm_outputs_find(b, name);
    if (!ca || !cb)
        return NAN;
    double *d = malloc(a->nframes * sizeof *d);
    size_t n = 0;
    for (size_t f = 0; f < a->nframes; f++) {
        double x = cb->xyz[f * 3 + k] - ca->xyz[f * 3 + k];
        if (isfinite(x))
            d[n++] = x;
    }
    qsort(d, n, sizeof *d, cmp_double);
    double m = n ? d[n / 2] : NAN;
    free(d);
    return m;
}

typedef struct check {
    const char *what;
    const char *channel;    /* without side */
    const char *const *cluster;
    size_t ncluster;
    axis_kind kind;
    int component;          /* that must grow */
    const char *pivot;      /* output point to rotate about, NULL = centre */
} check;

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found");
    static const char *const forefoot[] = {"P1M", "P5M", "D5M", "TOE", "HLX"};
    static const char *const hindfoot[] = {"HEE", "CPG", "STL", "LCA"};
    static const char *const tibia[] = {"ANK", "HFB", "TUB", "SHN"};
    static const char *const hallux[] = {"HLX"};
    const check checks[] = {
        {"forefoot dorsiflexion", "FFHFA", forefoot, 5, AX_FOOT_DORSI, 0, NULL},
        {"forefoot supination", "FFHFA", forefoot, 5, AX_FOOT_SUP, 2, NULL},
        {"forefoot adduction", "FFHFA", forefoot, 5, AX_FOOT_ADD, 1, NULL},
        {"forefoot/tibia dorsiflexion", "FFTBA", forefoot, 5, AX_FOOT_DORSI, 0, NULL},
        {"forefoot/tibia supination", "FFTBA", forefoot, 5, AX_FOOT_SUP, 2, NULL},
        {"forefoot/tibia adduction", "FFTBA", forefoot, 5, AX_FOOT_ADD, 1, NULL},
        {"hindfoot dorsiflexion", "HFTBA", hindfoot, 4, AX_FOOT_DORSI, 0, NULL},
        {"hindfoot inversion", "HFTBA", hindfoot, 4, AX_FOOT_SUP, 2, NULL},
        {"hindfoot internal rotation", "HFTBA", hindfoot, 4, AX_FOOT_ADD, 1, NULL},
        {"tibia forward tilt", "TIBA", tibia, 4, AX_TIB_FWD, 0, NULL},
        {"tibia lateral tilt", "TIBA", tibia, 4, AX_TIB_LAT, 1, NULL},
        {"tibia internal rotation", "TIBA", tibia, 4, AX_TIB_INT, 2, NULL},
        /* hindfoot/lab: its transverse sign is the other way round */
        {"hindfoot/lab dorsiflexion", "HFTFL", hindfoot, 4, AX_FOOT_DORSI, 0, NULL},
        {"hindfoot/lab inversion", "HFTFL", hindfoot, 4, AX_FOOT_SUP, 2, NULL},
        {"hindfoot/lab external rotation", "HFTFL", hindfoot, 4, AX_FOOT_ABD, 1, NULL},
        /* the hallux turns about D1M0, its frame's origin */
        {"hallux dorsiflexion", "HXFFA", hallux, 1, AX_FOOT_DORSI, 0, "D1M0"},
        {"hallux adduction", "HXFFA", hallux, 1, AX_FOOT_ADD, 1, "D1M0"},
    };

    ofm_error err;
    ofm_calib *cal = NULL;
    ofm_settings over;
    ofm_settings_init(&over);
    over.version = OFM_V1_0;
    if (ofm_run_static(test_shared_path("data/openofm/Default/static.c3d"), &over,
                       &cal, &err) != 0)
        test_skip("static calibration failed (model not available?)");
    ofm_c3d *c = NULL;
    CHECK(ofm_c3d_read(test_shared_path("data/openofm/Default/dynamic.c3d"), &c,
                       &err) == 0);
    if (!c)
        return test_finish();
    ofm_trial *base_t = NULL;
    CHECK(ofm_trial_from_c3d(c, "dynamic.c3d", &base_t, &err) == 0);
    ofm_outputs *base = NULL;
    CHECK_MSG(ofm_process_dynamic(base_t, cal, NULL, &base, &err) == 0, "%s",
              err.msg);

    /* walking direction: mean horizontal velocity of the ASIS midpoint */
    const double *la = marker(base_t, "LASI"), *ra = marker(base_t, "RASI");
    v3 walk = {0, 0, 0};
    if (la && ra) {
        size_t n = base_t->nframes;
        v3 a = {(la[0] + ra[0]) / 2, (la[1] + ra[1]) / 2, 0};
        v3 b = {(la[(n - 1) * 3] + ra[(n - 1) * 3]) / 2,
                (la[(n - 1) * 3 + 1] + ra[(n - 1) * 3 + 1]) / 2, 0};
        walk = vunit(vsub(b, a));
    }
    CHECK(vdot(walk, walk) > 0.5);

    for (size_t i = 0; i < sizeof checks / sizeof checks[0] && base; i++) {
        for (int side = 0; side < 2; side++) {
            ofm_trial *t = NULL;
            CHECK(ofm_trial_from_c3d(c, "dynamic.c3d", &t, &err) == 0);
            const double *pivot = NULL;
            if (checks[i].pivot) {
                char pn[32];
                snprintf(pn, sizeof pn, "%c%s", side ? 'R' : 'L', checks[i].pivot);
                const ofm_channel *pc = ofm_outputs_find(base, pn);
                CHECK_MSG(pc != NULL, "no output %s", pn);
                pivot = pc ? pc->xyz : NULL;
                if (!pivot) {
                    ofm_trial_free(t);
                    continue;
                }
            }
            rotate_cluster(t, side, checks[i].cluster, checks[i].ncluster,
                           checks[i].kind, 3.0, walk, pivot);
            ofm_outputs *o = NULL;
            CHECK_MSG(ofm_process_dynamic(t, cal, NULL, &o, &err) == 0, "%s",
                      err.msg);
            char name[32];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L',
                     checks[i].channel);
            double d[3];
            for (int k = 0; k < 3 && o; k++)
                d[k] = median_change(base, o, name, k);
            int want = checks[i].component;
            if (o) {
                CHECK_MSG(d[want] > 1.5 && d[want] < 4.5,
                          "%s: %s component %c changed by %.3f, want ~+3",
                          checks[i].what, name, "XYZ"[want], d[want]);
                for (int k = 0; k < 3; k++)
                    if (k != want)
                        CHECK_MSG(fabs(d[k]) < d[want],
                                  "%s: %s component %c changed by %.3f, "
                                  "more than %c (%.3f)",
                                  checks[i].what, name, "XYZ"[k], d[k],
                                  "XYZ"[want], d[want]);
            }
            ofm_outputs_free(o);
            ofm_trial_free(t);
        }
    }
    ofm_outputs_free(base);
    ofm_trial_free(base_t);
    ofm_c3d_free(c);
    ofm_calib_free(cal);
    return test_finish();
}
