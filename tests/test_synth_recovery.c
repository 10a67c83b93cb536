/*
 * test_synth_recovery.c — OFM v1.1 recovers the angles imposed on the
 * synthetic trials (ofm/synth.h), both sides, all four walking directions:
 *  - exact markers in memory: every angle within 1e-6 deg, the arch height
 *    index within 1e-9;
 *  - through single-precision C3D files: within the float32 bound derived
 *    in docs/synthetic.md;
 *  - with 0.5 mm Gaussian marker noise: within the noise bound of
 *    docs/synthetic.md, and the error is really there (not zero).
 */
#include "ofm/synth.h"
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Largest |recovered - imposed| over frames and components (deg). */
typedef struct maxerr {
    double joint[2][OFM_SYNTH_NJOINTS];
    double rms[2][OFM_SYNTH_NJOINTS];    /* over frames, X/Y only for HXFFA */
    double ahi_rms[2];
    double ahi[2];
    size_t nvalid;
} maxerr;

static int run_v11(const ofm_trial *st, const ofm_trial *dy,
                   const ofm_settings *set, ofm_outputs **out)
{
    ofm_settings s = *set;
    ofm_calib *cal = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    s.version = OFM_V1_1;
    if (ofm_calibrate(st, &s, &cal, &err)) {
        fprintf(stderr, "calibrate: %s\n", err.msg);
        return -1;
    }
    int rc = ofm_process_dynamic(dy, cal, NULL, out, &err);
    if (rc)
        fprintf(stderr, "process: %s\n", err.msg);
    ofm_calib_free(cal);
    return rc;
}

static void measure(const ofm_synth *sy, const ofm_outputs *o, maxerr *e)
{
    memset(e, 0, sizeof *e);
    for (int side = 0; side < 2; side++) {
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_synth_joint_name(j));
            const ofm_channel *ch = ofm_outputs_find(o, name);
            CHECK_MSG(ch != NULL, "channel %s missing", name);
            if (!ch)
                continue;
            double ss = 0;
            size_t n = 0;
            for (size_t f = 0; f < o->nframes; f++)
                for (int k = 0; k < 3; k++) {
                    double a = ch->xyz[3 * f + k], b = sy->truth[side][j][3 * f + k];
                    if (!isfinite(a)) {
                        e->joint[side][j] = INFINITY;
                        continue;
                    }
                    e->nvalid++;
                    if (fabs(a - b) > e->joint[side][j])
                        e->joint[side][j] = fabs(a - b);
                    if (j != OFM_SYNTH_HXFFA || k < 2) {
                        ss += (a - b) * (a - b);
                        n++;
                    }
                }
            e->rms[side][j] = n ? sqrt(ss / (double)n) : INFINITY;
        }
        const ofm_channel *ah = ofm_outputs_find(o, side ? "RArchHeightIndex" : "LArchHeightIndex");
        CHECK(ah != NULL);
        double ss = 0;
        for (size_t f = 0; ah && f < o->nframes; f++) {
            double d = fabs(ah->xyz[3 * f + 2] - sy->arch_height_index[side]);
            ss += d * d;
            if (!(d <= e->ahi[side]))
                e->ahi[side] = isfinite(d) ? d : INFINITY;
        }
        e->ahi_rms[side] = sqrt(ss / (double)o->nframes);
    }
}

static void report(const char *what, const maxerr *e)
{
    printf("%-22s", what);
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
            printf(" %c%s %.1e", side ? 'R' : 'L', ofm_synth_joint_name(j), e->joint[side][j]);
    printf(" AHI %.1e %.1e\n", e->ahi[0], e->ahi[1]);
    printf("%-22s", "  rms");
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
            printf(" %c%s %.1e", side ? 'R' : 'L', ofm_synth_joint_name(j), e->rms[side][j]);
    printf(" AHI %.1e %.1e\n", e->ahi_rms[0], e->ahi_rms[1]);
}

/* Bounds (docs/synthetic.md). Float32 storage: coordinates below 2048 mm
 * round by at most half a unit in the last place, 6.1e-5 mm, so a point
 * moves by d <= 1.06e-4 mm. Worst chain, the hallux: D1M0 is carried by the
 * forefoot technical frame (axes over >= 56 mm, D1M0 65 mm from its origin)
 * in the static and again in the walking trial, <= 1.2e-3 mm; the hallux
 * axis D1M0 -> HLX (32 mm) turns by <= 1.3e-3/32 rad = 2.3e-3 deg and the
 * forefoot plantar plane (D1M0, D5M, P5M, >= 50 mm) by <= 1.4e-3 deg:
 * HXFFA <= 3.7e-3 deg; the other joints have longer levers. Arch height
 * index: P1M, the carried P1Mlat and the plane, <= 3e-3 mm over a 195 mm
 * foot: 1.5e-3. */
#define BOUND_EXACT 1e-6
#define BOUND_FLOAT 4e-3
#define BOUND_AHI_FLOAT 2e-3

static void check_exact(ofm_synth_direction d)
{
    ofm_synth_opts o;
    ofm_synth *sy = NULL;
    ofm_outputs *out = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.direction = d;
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!sy)
        return;
    CHECK(run_v11(sy->stat, sy->dyn, &sy->settings, &out) == 0);
    if (out) {
        maxerr e;
        char what[64];
        measure(sy, out, &e);
        snprintf(what, sizeof what, "exact %s", ofm_synth_direction_name(d));
        report(what, &e);
        CHECK(e.nvalid == 2 * OFM_SYNTH_NJOINTS * 3 * out->nframes);
        for (int side = 0; side < 2; side++) {
            for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
                CHECK_MSG(e.joint[side][j] <= BOUND_EXACT, "%s %c%s: %g deg", what,
                          side ? 'R' : 'L', ofm_synth_joint_name(j), e.joint[side][j]);
            CHECK_MSG(e.ahi[side] <= 1e-9, "%s AHI %g", what, e.ahi[side]);
        }
    }
    ofm_outputs_free(out);
    ofm_synth_free(sy);
}

/* Through C3D files (float32 coordinates, PROCESSING values). */
static void check_files(ofm_synth_direction d)
{
    ofm_synth_opts o;
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.direction = d;
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!sy)
        return;
    char sp[512], dp[512];
    snprintf(sp, sizeof sp, "%s/static_%d.c3d", test_tmpdir(), (int)d);
    snprintf(dp, sizeof dp, "%s/dynamic_%d.c3d", test_tmpdir(), (int)d);
    CHECK_MSG(ofm_synth_write(sy, sp, dp, &err) == 0, "write: %s", err.msg);
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL, *td = NULL;
    ofm_settings set;
    ofm_settings_init(&set);
    int ok = ofm_c3d_read(sp, &cs, &err) == 0 && ofm_c3d_read(dp, &cd, &err) == 0 &&
             ofm_trial_from_c3d(cs, sp, &ts, &err) == 0 &&
             ofm_trial_from_c3d(cd, dp, &td, &err) == 0;
    CHECK_MSG(ok, "read back: %s", err.msg);
    if (ok) {
        /* the subject values come from the file's PROCESSING group */
        ofm_settings_from_c3d(cs, &set);
        CHECK_NEAR(set.marker_diameter, sy->settings.marker_diameter, 1e-6);
        CHECK_NEAR(set.knee_width[1], sy->settings.knee_width[1], 1e-5);
        CHECK(set.travel_direction_x == sy->settings.travel_direction_x);
        ofm_outputs *out = NULL;
        CHECK(run_v11(ts, td, &set, &out) == 0);
        if (out) {
            maxerr e;
            char what[64];
            measure(sy, out, &e);
            snprintf(what, sizeof what, "float32 C3D %s", ofm_synth_direction_name(d));
            report(what, &e);
            for (int side = 0; side < 2; side++) {
                for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
                    CHECK_MSG(e.joint[side][j] <= BOUND_FLOAT, "%s %c%s: %g deg", what,
                              side ? 'R' : 'L', ofm_synth_joint_name(j), e.joint[side][j]);
                CHECK_MSG(e.ahi[side] <= BOUND_AHI_FLOAT, "%s AHI %g", what, e.ahi[side]);
            }
        }
        ofm_outputs_free(out);
    }
    ofm_trial_free(ts);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    ofm_synth_free(sy);
}

/* ---- noise: first-order error propagation -------------------------------
 * For small independent Gaussian noise of sigma per coordinate, an output
 * y(markers) errs by J . e with J its gradient: a Gaussian of standard
 * deviation sigma * |J|. J is measured by finite differences on the exact
 * trial: walking-trial frames are processed independently (no REPLACE4 in
 * v1.1; the lab axis is snapped), so shifting one coordinate of one
 * marker in every frame gives that coordinate's column of J in every frame
 * at once; the static trial enters through its mean over N frames, whose
 * noise is sigma / sqrt(N). The test then asks the noisy trial's errors to
 * look like that Gaussian: every |error| <= 5.5 sigma_pred (p < 4e-8 per
 * sample) and RMS(error / sigma_pred) within 0.8-1.2 (its sampling spread
 * over ~2000 samples is ~0.016). docs/synthetic.md has the hand estimate. */

#define NCH (OFM_SYNTH_NJOINTS + 1) /* + ArchHeightIndex */

static const double *channel_of(const ofm_outputs *o, int side, int j)
{
    char name[40];
    if (j == OFM_SYNTH_NJOINTS)
        snprintf(name, sizeof name, "%cArchHeightIndex", side ? 'R' : 'L');
    else
        snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_synth_joint_name(j));
    const ofm_channel *c = ofm_outputs_find(o, name);
    return c ? c->xyz : NULL;
}

static ofm_trial *trial_copy(const ofm_trial *t)
{
    ofm_trial *c = ofm_trial_new(t->nframes, t->rate, t->first_frame);
    for (size_t m = 0; c && m < t->nmarkers; m++) {
        double *x = ofm_trial_add_marker(c, t->names[m], NULL);
        if (!x) {
            ofm_trial_free(c);
            return NULL;
        }
        memcpy(x, t->xyz + m * t->nframes * 3, t->nframes * 3 * sizeof *x);
    }
    return c;
}

/* var[side][ch][frame*3+k] += sum over coordinates of (dy/dx)^2 * w */
static void accumulate(const ofm_synth *sy, const ofm_outputs *base, int perturb_static,
                       double w, double *var[2][NCH])
{
    const double h = 1e-4;
    const ofm_trial *t = perturb_static ? sy->stat : sy->dyn;
    for (size_t m = 0; m < t->nmarkers; m++)
        for (int c = 0; c < 3; c++) {
            ofm_trial *q = trial_copy(t);
            CHECK(q != NULL);
            if (!q)
                return;
            double *x = q->xyz + m * q->nframes * 3;
            for (size_t f = 0; f < q->nframes; f++)
                x[3 * f + c] += h;
            ofm_outputs *o = NULL;
            int rc = perturb_static ? run_v11(q, sy->dyn, &sy->settings, &o)
                                    : run_v11(sy->stat, q, &sy->settings, &o);
            CHECK(rc == 0);
            for (int side = 0; o && side < 2; side++)
                for (int j = 0; j < NCH; j++) {
                    const double *a = channel_of(o, side, j), *b = channel_of(base, side, j);
                    for (size_t i = 0; a && b && i < 3 * o->nframes; i++) {
                        double d = (a[i] - b[i]) / h;
                        var[side][j][i] += w * d * d;
                    }
                }
            ofm_outputs_free(o);
            ofm_trial_free(q);
        }
}

static void check_noise(ofm_synth_direction d)
{
    const double sigma = 0.5;
    ofm_synth_opts o;
    ofm_synth *ex = NULL, *sy = NULL;
    ofm_outputs *base = NULL, *out = NULL;
    ofm_error err;
    double *var[2][NCH];
    ofm_synth_opts_init(&o);
    o.direction = d;
    CHECK(ofm_synth_make(&o, &ex, &err) == 0);
    o.noise_mm = sigma;
    o.seed = 7 + (unsigned)d;
    CHECK(ofm_synth_make(&o, &sy, &err) == 0);
    if (!ex || !sy)
        goto done;
    size_t n = ex->dyn->nframes;
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < NCH; j++)
            var[side][j] = calloc(3 * n, sizeof(double));
    CHECK(run_v11(ex->stat, ex->dyn, &ex->settings, &base) == 0);
    CHECK(run_v11(sy->stat, sy->dyn, &sy->settings, &out) == 0);
    if (!base || !out)
        goto done;
    accumulate(ex, base, 0, sigma * sigma, var);
    accumulate(ex, base, 1, sigma * sigma / (double)ex->stat->nframes, var);
    printf("noise %.1f mm %s: max |err|/sigma_pred, rms(err/sigma_pred), "
           "median sigma_pred\n", sigma, ofm_synth_direction_name(d));
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < NCH; j++) {
            const double *y = channel_of(out, side, j);
            double worst = 0, ss = 0, smed = 0, ssk[3] = {0, 0, 0};
            size_t cnt = 0, cntk[3] = {0, 0, 0};
            const char *nm = j < OFM_SYNTH_NJOINTS ? ofm_synth_joint_name(j)
                                                   : "ArchHeightIndex";
            CHECK(y != NULL);
            for (size_t i = 0; y && i < 3 * n; i++) {
                if (j == OFM_SYNTH_NJOINTS && i % 3 != 2)
                    continue; /* scalar in Z */
                double truth = j < OFM_SYNTH_NJOINTS ? sy->truth[side][j][i]
                                                     : sy->arch_height_index[side];
                double e = y[i] - truth, sp = sqrt(var[side][j][i]);
                if (sp < 1e-6) { /* insensitive: HXFFA Z is identically 0 */
                    CHECK_MSG(fabs(e) < 1e-9, "%c%s[%zu] moved by noise: %g",
                              side ? 'R' : 'L', nm, i, e);
                    continue;
                }
                double z = fabs(e) / sp;
                worst = z > worst ? z : worst;
                ss += z * z;
                ssk[i % 3] += z * z;
                cntk[i % 3]++;
                smed += sp;
                cnt++;
            }
            double rms = cnt ? sqrt(ss / (double)cnt) : 0;
            printf("  %c%-16s %5.2f %5.3f %6.3f  (X %.3f Y %.3f Z %.3f)\n", side ? 'R' : 'L',
                   nm, worst, rms, cnt ? smed / (double)cnt : 0,
                   cntk[0] ? sqrt(ssk[0] / (double)cntk[0]) : 0,
                   cntk[1] ? sqrt(ssk[1] / (double)cntk[1]) : 0,
                   cntk[2] ? sqrt(ssk[2] / (double)cntk[2]) : 0);
            CHECK_MSG(cnt > 0 && worst <= 5.5, "%c%s: error %.2f sigma", side ? 'R' : 'L',
                      nm, worst);
            CHECK_MSG(rms >= 0.8 && rms <= 1.2, "%c%s: rms %.3f sigma", side ? 'R' : 'L',
                      nm, rms);
        }
done:
    for (int side = 0; ex && sy && side < 2; side++)
        for (int j = 0; j < NCH; j++)
            free(var[side][j]);
    ofm_outputs_free(base);
    ofm_outputs_free(out);
    ofm_synth_free(ex);
    ofm_synth_free(sy);
}

/* Same seed, same trial; another seed, another trial. */
static void check_determinism(void)
{
    ofm_synth_opts o;
    ofm_synth *a = NULL, *b = NULL, *c = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.noise_mm = 0.5;
    o.seed = 42;
    CHECK(ofm_synth_make(&o, &a, &err) == 0);
    CHECK(ofm_synth_make(&o, &b, &err) == 0);
    o.seed = 43;
    CHECK(ofm_synth_make(&o, &c, &err) == 0);
    if (a && b && c) {
        size_t n = a->dyn->nmarkers * a->dyn->nframes * 3;
        CHECK(a->dyn->nmarkers == b->dyn->nmarkers);
        CHECK(memcmp(a->dyn->xyz, b->dyn->xyz, n * sizeof(double)) == 0);
        CHECK(memcmp(a->dyn->xyz, c->dyn->xyz, n * sizeof(double)) != 0);
    }
    ofm_synth_free(a);
    ofm_synth_free(b);
    ofm_synth_free(c);
}

static void check_bad_options(void)
{
    ofm_synth_opts o;
    ofm_synth *s = NULL;
    ofm_error err;
    ofm_synth_opts_init(&o);
    o.rate = 0;
    CHECK(ofm_synth_make(&o, &s, &err) == OFM_EUSAGE && s == NULL);
    ofm_synth_opts_init(&o);
    o.noise_mm = -1;
    CHECK(ofm_synth_make(&o, &s, &err) == OFM_EUSAGE && s == NULL);
    ofm_synth_opts_init(&o);
    o.direction = (ofm_synth_direction)9;
    CHECK(ofm_synth_make(&o, &s, &err) == OFM_EUSAGE && s == NULL);
    ofm_synth_direction d;
    CHECK(ofm_synth_parse_direction("-Y", &d) == 0 && d == OFM_SYNTH_NEG_Y);
    CHECK(ofm_synth_parse_direction("x", &d) == 0 && d == OFM_SYNTH_POS_X);
    CHECK(ofm_synth_parse_direction("+z", &d) == -1);
    CHECK(ofm_synth_parse_direction("", &d) == -1);
}

int main(void)
{
    check_bad_options();
    check_determinism();
    for (int d = 0; d < 4; d++)
        check_exact((ofm_synth_direction)d);
    for (int d = 0; d < 4; d++)
        check_files((ofm_synth_direction)d);
    for (int d = 0; d < 4; d++)
        check_noise((ofm_synth_direction)d);
    return test_finish();
}
