/*
 * test_v10_vicon.c — OFM v1.0 against Vicon's own output on the Default
 * trial (shared data): static calibration vs the %-parameters Vicon stored,
 * every output channel vs dynamic_processed.c3d frame by frame, and the
 * invariance of all angles when the laboratory is turned about the vertical.
 * Prints the per-channel table quoted in docs/model-v1.0.md.
 */
#include "testutil.h"

#include "model/ofm_dynamic.h"
#include "ofm/c3d.h"
#include "ofm/model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ofm_c3d *load(const char *rel)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_c3d_read(test_shared_path(rel), &c, &err) != 0) {
        fprintf(stderr, "%s: %s\n", rel, err.msg);
        return NULL;
    }
    return c;
}

static ofm_trial *trial_of(const ofm_c3d *c, const char *name)
{
    ofm_trial *t = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_trial_from_c3d(c, name, &t, &err) != 0)
        fprintf(stderr, "%s: %s\n", name, err.msg);
    return t;
}

/* ---- static calibration ---------------------------------------------- */

static void check_calibration(const ofm_calib *cal, const ofm_c3d *vicon)
{
    static const char *const names[] = {"MMA", "PCA", "HFplantar", "D1M0",
                                        "D5M0", "DISTFF", "D1Mlat", "P1Mlat",
                                        "D5Mlat"};
    double worst = 0;
    char worst_name[32] = "";
    printf("static calibration vs Vicon %%-parameters (mm):\n");
    for (int side = 0; side < 2; side++)
        for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
            const ofm_local_point *p = ofm_calib_point(cal, side, names[k]);
            CHECK_MSG(p != NULL, "calibration lacks %c%s", "LR"[side], names[k]);
            if (!p)
                continue;
            double d = 0;
            for (int a = 0; a < 3; a++) {
                char pname[40];
                double v;
                snprintf(pname, sizeof pname, "%%%c%s%c", "LR"[side], names[k],
                         'X' + a);
                if (ofm_c3d_param_number(vicon, "PROCESSING", pname, 0, &v) != 0) {
                    CHECK_MSG(0, "static_processed lacks %s", pname);
                    continue;
                }
                d = fmax(d, fabs(v - p->xyz[a]));
            }
            printf("  %c%-10s max |diff| %.2e\n", "LR"[side], names[k], d);
            CHECK_MSG(d <= 2e-3, "%c%s differs from Vicon by %.3g mm",
                      "LR"[side], names[k], d);
            if (d > worst) {
                worst = d;
                snprintf(worst_name, sizeof worst_name, "%c%s", "LR"[side],
                         names[k]);
            }
        }
    printf("  worst %s %.2e mm\n", worst_name, worst);
    for (int side = 0; side < 2; side++) {
        char pname[32];
        double v;
        snprintf(pname, sizeof pname, "%cFootLength", "LR"[side]);
        if (ofm_c3d_param_number(vicon, "PROCESSING", pname, 0, &v) == 0) {
            printf("  %s %.6f vs Vicon %.6f\n", pname, cal->foot_length[side], v);
            CHECK_NEAR(cal->foot_length[side], v, 2e-3);
        }
    }
}

/* ---- channels vs Vicon ----------------------------------------------- */

typedef struct stats {
    double rmse, maxabs, nrmse, range;
    size_t n;
} stats;

/* Component `ours` of our channel against component `theirs` of Vicon's. */
static stats compare(const ofm_outputs *o, const ofm_channel *ch, int ours,
                     const ofm_c3d *vicon, long vp, int theirs)
{
    stats s = {0, 0, 0, 0, 0};
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    for (size_t i = 0; i < o->nframes; i++) {
        long vf = (long)i + o->first_frame - vicon->first_frame;
        if (vf < 0 || (size_t)vf >= vicon->nframes)
            continue;
        const float *v = ofm_c3d_sample(vicon, (size_t)vf, (size_t)vp);
        double x = ch->xyz[3 * i + ours];
        if (v[3] < 0 || isnan(x))
            continue;
        double d = x - v[theirs];
        sum += d * d;
        s.maxabs = fmax(s.maxabs, fabs(d));
        lo = fmin(lo, v[theirs]);
        hi = fmax(hi, v[theirs]);
        s.n++;
    }
    if (s.n) {
        s.rmse = sqrt(sum / (double)s.n);
        s.range = hi - lo;
        s.nrmse = s.range > 0 ? s.rmse / s.range : 0;
    }
    return s;
}

/* openOFM Python vs Vicon RMSE (MODEL_NOTES section 6): R x y z, L x y z. */
static const struct {
    const char *name;
    double r[3], l[3];
} anchor[] = {
    {"TIBA", {0.096, 0.002, 0.060}, {0.350, 0.0003, 0.161}},
    {"HFTBA", {0.010, 0.005, 0.005}, {0.002, 0.004, 0.0005}},
    {"FFTBA", {0.036, 0.004, 0.010}, {0.003, 0.002, 0.002}},
    {"FFHFA", {0.025, 0.003, 0.008}, {0.005, 0.002, 0.003}},
    {"HXFFA", {0.123, 0.013, 0.035}, {0.021, 0.012, 0.009}},
};

static void check_channels(const ofm_outputs *o, const ofm_c3d *vicon)
{
    double nsum = 0;
    int ncount = 0;
    printf("\nchannel      comp   RMSE        max         NRMSE      limit\n");
    /* the 30 channels with the anchor's RMSE as limit */
    for (size_t a = 0; a < sizeof anchor / sizeof anchor[0]; a++)
        for (int side = 0; side < 2; side++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", "LR"[side], anchor[a].name);
            const ofm_channel *ch = ofm_outputs_find(o, name);
            long vp = ofm_c3d_point_index(vicon, name);
            CHECK_MSG(ch && vp >= 0, "channel %s missing", name);
            if (!ch || vp < 0)
                continue;
            for (int k = 0; k < 3; k++) {
                stats s = compare(o, ch, k, vicon, vp, k);
                double lim = side ? anchor[a].r[k] : anchor[a].l[k];
                printf("%-12s %c  %10.6f  %10.6f  %10.7f  %.4f\n", name, 'x' + k,
                       s.rmse, s.maxabs, s.nrmse, lim);
                CHECK_MSG(s.n == o->nframes, "%s: %zu of %zu frames compared",
                          name, s.n, o->nframes);
                CHECK_MSG(s.rmse <= lim, "%s %c: RMSE %.6f > anchor %.6f", name,
                          'x' + k, s.rmse, lim);
                if (a == 0)
                    CHECK_MSG(s.maxabs <= 0.01, "%s %c: max %.6f > 0.01", name,
                              'x' + k, s.maxabs);
                nsum += s.nrmse;
                ncount++;
            }
        }
    double mean = ncount ? nsum / ncount : 1;
    printf("mean NRMSE over %d channel components: %.7f (limit 0.0010)\n",
           ncount, mean);
    CHECK_MSG(ncount == 30 && mean <= 0.0010, "mean NRMSE %.6f", mean);

    static const char *const tight[] = {"HFTFL", "FETBA"};
    for (size_t a = 0; a < 2; a++)
        for (int side = 0; side < 2; side++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", "LR"[side], tight[a]);
            const ofm_channel *ch = ofm_outputs_find(o, name);
            long vp = ofm_c3d_point_index(vicon, name);
            CHECK_MSG(ch && vp >= 0, "channel %s missing", name);
            if (!ch || vp < 0)
                continue;
            for (int k = 0; k < 3; k++) {
                stats s = compare(o, ch, k, vicon, vp, k);
                printf("%-12s %c  %10.6f  %10.6f  %10.7f  0.02\n", name, 'x' + k,
                       s.rmse, s.maxabs, s.nrmse);
                CHECK_MSG(s.rmse <= 0.02, "%s %c: RMSE %.6f", name, 'x' + k,
                          s.rmse);
            }
        }
    for (int side = 0; side < 2; side++) {
        char name[32];
        snprintf(name, sizeof name, "%cArchHeightIndex", "LR"[side]);
        const ofm_channel *ch = ofm_outputs_find(o, name);
        long vp = ofm_c3d_point_index(vicon, name);
        CHECK_MSG(ch && vp >= 0, "channel %s missing", name);
        if (!ch || vp < 0)
            continue;
        /* in Z in both (model.h, as Vicon stores it) */
        stats s = compare(o, ch, 2, vicon, vp, 2);
        double lim = side ? 0.006 : 0.00065;
        printf("%-17s %10.6f  %10.6f  %10.7f  %.5f (NRMSE)\n", name, s.rmse,
               s.maxabs, s.nrmse, lim);
        CHECK_MSG(s.nrmse <= lim, "%s: NRMSE %.6f > %.5f", name, s.nrmse, lim);
    }
}

static void check_markers(const ofm_outputs *o, const ofm_c3d *vicon)
{
    static const char *const names[] = {
        "HJC", "AJC", "TIB1", "TIB2", "TIB3", "HDF0", "HDF1", "HDF2", "HDF3",
        "FOF0", "FOF1", "FOF2", "FOF3", "PROXFF", "D1M0", "HLX0", "HLX1",
        "HLX2", "HLX3", "ArchHeight"};
    printf("\nmodeled markers, max |diff| (mm):\n");
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        for (int side = 0; side < 2; side++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", "LR"[side], names[k]);
            const ofm_channel *ch = ofm_outputs_find(o, name);
            long vp = ofm_c3d_point_index(vicon, name);
            CHECK_MSG(ch && vp >= 0, "marker %s missing", name);
            if (!ch || vp < 0)
                continue;
            double m = 0;
            for (int a = 0; a < 3; a++)
                m = fmax(m, compare(o, ch, a, vicon, vp, a).maxabs);
            printf("  %-12s %.5f\n", name, m);
            CHECK_MSG(m <= 0.1, "%s: %.4f mm from Vicon", name, m);
        }
}

static void print_pig(const ofm_outputs *o, const ofm_c3d *vicon)
{
    static const char *const names[] = {"PELAng", "LHPA", "RHPA", "LKNA",
                                        "RKNA", "LANA", "RANA", "LFTA", "RFTA"};
    printf("\nPlug-in Gait angles (RMSE, max):\n");
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        const ofm_channel *ch = ofm_outputs_find(o, names[k]);
        long vp = ofm_c3d_point_index(vicon, names[k]);
        if (!ch || vp < 0) {
            printf("  %-8s absent\n", names[k]);
            continue;
        }
        for (int a = 0; a < 3; a++) {
            stats s = compare(o, ch, a, vicon, vp, a);
            printf("  %-8s %c %10.6f %10.6f\n", names[k], 'x' + a, s.rmse,
                   s.maxabs);
        }
    }
}

/* Vicon's own calibration (static_processed.c3d %-parameters) gives the
 * same angles as ours: worst RMSE over the OFM angle channels. */
static void check_vicon_calibration(const ofm_trial *dy, const ofm_settings *ds,
                                    const ofm_c3d *vs, const ofm_c3d *vd)
{
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_calib_from_c3d(vs, "static_processed.c3d", &cal, &err);
    CHECK_MSG(rc == 0, "Vicon calibration: %s", err.msg);
    if (rc == 0)
        rc = ofm_process_dynamic(dy, cal, ds, &o, &err);
    CHECK_MSG(rc == 0, "process with Vicon's calibration: %s", err.msg);
    static const char *const names[] = {"TIBA", "HFTFL", "HFTBA", "FFTBA",
                                        "FFHFA", "HXFFA", "FETBA"};
    double worst = 0;
    char wname[48] = "";
    for (size_t k = 0; o && k < sizeof names / sizeof names[0]; k++)
        for (int side = 0; side < 2; side++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", "LR"[side], names[k]);
            const ofm_channel *ch = ofm_outputs_find(o, name);
            long vp = ofm_c3d_point_index(vd, name);
            CHECK_MSG(ch && vp >= 0, "%s missing", name);
            for (int a = 0; ch && vp >= 0 && a < 3; a++) {
                stats st = compare(o, ch, a, vd, vp, a);
                if (st.rmse > worst) {
                    worst = st.rmse;
                    snprintf(wname, sizeof wname, "%s %c", name, 'x' + a);
                }
            }
        }
    printf("\nwith Vicon's stored calibration: worst angle RMSE %.6f deg (%s)\n",
           worst, wname);
    CHECK_MSG(worst <= 0.001, "Vicon calibration: %s RMSE %.6f", wname, worst);
    ofm_outputs_free(o);
    ofm_calib_free(cal);
}

/* Vicon's processed walking trial as input: its output channels (HJC,
 * D1M0, PROXFF, ... as modeled markers) must not leak into the model, so
 * every output is bit for bit the one from the raw trial. */
static void check_processed_input(const ofm_calib *cal, const ofm_settings *ds,
                                  const ofm_c3d *vd, const ofm_outputs *ref)
{
    ofm_trial *t = trial_of(vd, "dynamic_processed.c3d");
    ofm_outputs *o = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = t ? ofm_process_dynamic(t, cal, ds, &o, &err) : -1;
    CHECK_MSG(rc == 0, "processed trial as input: %s", err.msg);
    size_t differ = 0;
    for (size_t k = 0; o && k < ref->nchannels; k++) {
        const ofm_channel *b = ofm_outputs_find(o, ref->channels[k].name);
        CHECK_MSG(b != NULL, "%s missing", ref->channels[k].name);
        if (b && memcmp(b->xyz, ref->channels[k].xyz,
                        ref->nframes * 3 * sizeof(double)) != 0) {
            differ++;
            fprintf(stderr, "processed input changes %s\n", b->name);
        }
    }
    CHECK_MSG(o && o->nchannels == ref->nchannels && differ == 0,
              "processed trial as input: %zu channels differ", differ);
    ofm_outputs_free(o);
    ofm_trial_free(t);
}

/* WFTBA has no Vicon counterpart: its X and Y (the whole foot's long axis
 * HE0 -> TOE in the tibia) against the openOFM Python's v1.0 output
 * (reference CSV: frame, then <name>_X/_Y/_Z columns). The Python's
 * REPLACE4 averages over all frames, ours not over the last one, so a few
 * hundredths of a degree remain. */
static void check_wftba(const ofm_outputs *o)
{
    FILE *f = fopen(test_shared_path(
                        "data/openofm/Default/reference-openofm-python-v1.0.csv"),
                    "r");
    CHECK_MSG(f != NULL, "reference-openofm-python-v1.0.csv missing");
    if (!f)
        return;
    char line[8192];
    int col[2][2] = {{-1, -1}, {-1, -1}}; /* side, X/Y */
    if (fgets(line, sizeof line, f)) {
        int k = 0;
        for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), k++)
            for (int side = 0; side < 2; side++)
                for (int a = 0; a < 2; a++) {
                    char want[32];
                    snprintf(want, sizeof want, "%cWFTBA_%c", "LR"[side], 'X' + a);
                    if (strcmp(tok, want) == 0)
                        col[side][a] = k;
                }
    }
    double sum[2][2] = {{0, 0}, {0, 0}};
    size_t n = 0;
    const ofm_channel *ch[2] = {ofm_outputs_find(o, "LWFTBA"),
                                ofm_outputs_find(o, "RWFTBA")};
    CHECK(ch[0] && ch[1] && col[0][0] >= 0 && col[1][1] >= 0);
    while (ch[0] && ch[1] && fgets(line, sizeof line, f)) {
        double v[64];
        int k = 0;
        for (char *tok = strtok(line, ","); tok && k < 64; tok = strtok(NULL, ","))
            v[k++] = atof(tok);
        long i = (long)v[0] - o->first_frame;
        if (i < 0 || (size_t)i >= o->nframes)
            continue;
        for (int side = 0; side < 2; side++)
            for (int a = 0; a < 2; a++) {
                double d = ch[side]->xyz[3 * i + a] - v[col[side][a]];
                sum[side][a] += d * d;
            }
        n++;
    }
    fclose(f);
    CHECK(n == o->nframes);
    for (int side = 0; side < 2; side++)
        for (int a = 0; a < 2; a++) {
            double r = n ? sqrt(sum[side][a] / (double)n) : INFINITY;
            printf("%cWFTBA %c vs openOFM Python: RMSE %.4f deg\n", "LR"[side],
                   'x' + a, r);
            CHECK_MSG(r <= 0.05, "%cWFTBA %c: RMSE %.4f vs the openOFM Python",
                      "LR"[side], 'x' + a, r);
        }
}

/* ---- turning the laboratory ------------------------------------------ */

static ofm_trial *rotated(const ofm_trial *t, double deg)
{
    ofm_trial *r = ofm_trial_new(t->nframes, t->rate, t->first_frame);
    double c = cos(deg * 3.14159265358979323846 / 180), s = sin(deg * 3.14159265358979323846 / 180);
    for (size_t m = 0; r && m < t->nmarkers; m++) {
        double *x = ofm_trial_add_marker(r, t->names[m], NULL);
        if (!x) {
            ofm_trial_free(r);
            return NULL;
        }
        const double *y = t->xyz + m * t->nframes * 3;
        for (size_t i = 0; i < t->nframes; i++) {
            x[3 * i] = c * y[3 * i] - s * y[3 * i + 1];
            x[3 * i + 1] = s * y[3 * i] + c * y[3 * i + 1];
            x[3 * i + 2] = y[3 * i + 2];
        }
    }
    return r;
}

static void check_rotation(const ofm_trial *st, const ofm_trial *dy,
                           const ofm_settings *ss, const ofm_settings *ds,
                           const ofm_outputs *ref, double deg,
                           ofm_lab_mode mode)
{
    ofm_trial *rs = rotated(st, deg), *rd = rotated(dy, deg);
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    ofm_error err;
    ofm_process_opts opts = {mode};
    ofm_error_clear(&err);
    CHECK(rs && rd);
    int rc = rs && rd ? ofm_calibrate(rs, ss, &cal, &err) : -1;
    if (rc == 0)
        rc = ofm_process_dynamic_ex(rd, cal, ds, &opts, &o, &err);
    CHECK_MSG(rc == 0, "rotation %.0f: %s", deg, err.msg);
    double worst = 0;
    char wname[32] = "";
    for (size_t k = 0; o && k < ref->nchannels; k++) {
        const ofm_channel *a = &ref->channels[k];
        if (a->kind != OFM_OUT_ANGLE && a->kind != OFM_OUT_SCALAR)
            continue;
        const ofm_channel *b = ofm_outputs_find(o, a->name);
        CHECK_MSG(b != NULL, "rotation %.0f: %s missing", deg, a->name);
        for (size_t i = 0; b && i < ref->nframes * 3; i++) {
            double d = fabs(a->xyz[i] - b->xyz[i]);
            if (isnan(a->xyz[i]) != isnan(b->xyz[i]))
                d = INFINITY;
            if (d > worst) {
                worst = d;
                snprintf(wname, sizeof wname, "%s", a->name);
            }
        }
    }
    printf("lab turned %5.1f deg (%s): worst angle change %.3g deg (%s)\n", deg,
           mode == OFM_LAB_FREE ? "free" : mode == OFM_LAB_AXIS ? "axis" : "auto",
           worst, wname);
    CHECK_MSG(worst <= 1e-6, "rotation %.0f changes %s by %.3g deg", deg,
              wname, worst);
    ofm_outputs_free(o);
    ofm_calib_free(cal);
    ofm_trial_free(rs);
    ofm_trial_free(rd);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found");
    ofm_c3d *cs = load("data/openofm/Default/static.c3d");
    ofm_c3d *cd = load("data/openofm/Default/dynamic.c3d");
    ofm_c3d *vs = load("data/openofm/Default/static_processed.c3d");
    ofm_c3d *vd = load("data/openofm/Default/dynamic_processed.c3d");
    CHECK(cs && cd && vs && vd);
    if (!cs || !cd || !vs || !vd)
        return test_finish();
    ofm_trial *st = trial_of(cs, "static.c3d"), *dy = trial_of(cd, "dynamic.c3d");
    CHECK(st && dy);
    ofm_settings ss, ds;
    ofm_settings_init(&ss);
    ofm_settings_init(&ds);
    ofm_settings_from_c3d(cs, &ss);
    ofm_settings_from_c3d(cd, &ds);
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_calibrate(st, &ss, &cal, &err);
    CHECK_MSG(rc == 0, "calibrate: %s", err.msg);
    if (rc == 0) {
        check_calibration(cal, vs);
        rc = ofm_process_dynamic(dy, cal, &ds, &o, &err);
        CHECK_MSG(rc == 0, "process: %s", err.msg);
    }
    if (rc == 0) {
        check_channels(o, vd);
        check_markers(o, vd);
        print_pig(o, vd);
        check_vicon_calibration(dy, &ds, vs, vd);
        check_processed_input(cal, &ds, vd, o);
        check_wftba(o);
        printf("\n");
        static const double turns[] = {90, 180, 270, 37};
        for (size_t k = 0; k < 3; k++) {
            check_rotation(st, dy, &ss, &ds, o, turns[k], OFM_LAB_AXIS);
            check_rotation(st, dy, &ss, &ds, o, turns[k], OFM_LAB_AUTO);
        }
        /* a turn that is not a multiple of 90 degrees needs the free lab
         * frame; compare it with the unturned free-frame result */
        ofm_process_opts free_lab = {OFM_LAB_FREE};
        ofm_outputs *of = NULL;
        rc = ofm_process_dynamic_ex(dy, cal, &ds, &free_lab, &of, &err);
        CHECK_MSG(rc == 0, "process (free lab): %s", err.msg);
        if (rc == 0) {
            check_rotation(st, dy, &ss, &ds, of, 37, OFM_LAB_FREE);
            check_rotation(st, dy, &ss, &ds, of, 180, OFM_LAB_FREE);
            /* the default turns to the free frame once the walking
             * direction is more than OFM_LAB_SNAP_DEG off every lab axis
             * (Default walks 2 degrees off -Y; 37 + 2 > 10) */
            check_rotation(st, dy, &ss, &ds, of, 37, OFM_LAB_AUTO);
        }
        ofm_outputs_free(of);
    }
    ofm_outputs_free(o);
    ofm_calib_free(cal);
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    ofm_c3d_free(vs);
    ofm_c3d_free(vd);
    return test_finish();
}
