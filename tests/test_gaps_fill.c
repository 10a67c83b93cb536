/*
 * test_gaps_fill.c — the rigid-cluster gap filler on synthetic clusters
 * whose true positions are known (no shared data needed).
 *
 *  - Horn fit recovers a known rotation and translation, never a reflection.
 *  - Horn's fit (ofm_gapfill_fit_points) over 20,000 random point sets, from
 *    well spread to nearly collinear (both ways the solver takes): exact
 *    data give the rotation back, noisy data a rotation that no small turn
 *    improves (the least-squares optimum).
 *  - A rigid cluster moving along a known path: a 20-frame gap is filled
 *    back to the true positions (to rounding), visible samples unchanged.
 *  - A cluster whose missing marker drifts linearly in cluster coordinates:
 *    plain rigid fill is off by the drift, the edge-interpolated fill is
 *    exact.
 *  - Fewer than 3 visible markers or collinear markers: nothing is filled.
 */
#include "model/gapfill.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static void rot_from_axis_angle(const double ax[3], double ang, double R[9])
{
    double n = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    double x = ax[0] / n, y = ax[1] / n, z = ax[2] / n;
    double c = cos(ang), s = sin(ang), C = 1 - c;
    double M[9] = {x * x * C + c,     x * y * C - z * s, x * z * C + y * s,
                   y * x * C + z * s, y * y * C + c,     y * z * C - x * s,
                   z * x * C - y * s, z * y * C + x * s, z * z * C + c};
    memcpy(R, M, sizeof M);
}

static void apply(const double R[9], const double t[3], const double p[3],
                  double o[3])
{
    for (int r = 0; r < 3; r++)
        o[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2] +
               t[r];
}

static const double shape4[4][3] = {
    {0, 0, 0}, {40, 0, 5}, {10, 60, -3}, {35, 45, 20}};

static void test_fit(void)
{
    double R[9], t[3] = {100, -50, 300}, x[12], s[12];
    double ax[3] = {0.3, -1.0, 0.7};
    rot_from_axis_angle(ax, 2.5, R);
    for (int i = 0; i < 4; i++) {
        memcpy(s + 3 * i, shape4[i], sizeof shape4[i]);
        apply(R, t, shape4[i], x + 3 * i);
    }
    int use[4] = {1, 1, 1, 1};
    double Rf[9], tf[3];
    CHECK(ofm_gapfill_fit(s, x, use, 4, Rf, tf) == 0);
    double e = 0;
    for (int i = 0; i < 9; i++)
        e = fmax(e, fabs(Rf[i] - R[i]));
    CHECK_NEAR(e, 0.0, 1e-12);
    CHECK_NEAR(tf[0], t[0], 1e-9);
    CHECK_NEAR(tf[2], t[2], 1e-9);
    /* three points are enough */
    int use3[4] = {1, 0, 1, 1};
    CHECK(ofm_gapfill_fit(s, x, use3, 4, Rf, tf) == 0);
    CHECK_NEAR(Rf[4], R[4], 1e-12);
    /* a mirrored target must still give a proper rotation (det +1) */
    for (int i = 0; i < 4; i++)
        x[3 * i] = -x[3 * i];
    CHECK(ofm_gapfill_fit(s, x, use, 4, Rf, tf) == 0);
    double det = Rf[0] * (Rf[4] * Rf[8] - Rf[5] * Rf[7]) -
                 Rf[1] * (Rf[3] * Rf[8] - Rf[5] * Rf[6]) +
                 Rf[2] * (Rf[3] * Rf[7] - Rf[4] * Rf[6]);
    CHECK_NEAR(det, 1.0, 1e-12);
    /* two points or collinear points: refused */
    int use2[4] = {1, 1, 0, 0};
    CHECK(ofm_gapfill_fit(s, x, use2, 4, Rf, tf) != 0);
    double line[12] = {0, 0, 0, 10, 0, 0, 20, 0, 0, 30, 0, 0};
    CHECK(ofm_gapfill_fit(line, x, use, 4, Rf, tf) != 0);
    double bad[12];
    memcpy(bad, s, sizeof bad);
    bad[4] = INFINITY;
    CHECK(ofm_gapfill_fit(bad, x, use, 4, Rf, tf) != 0);
}

/* A deterministic uniform number in [-1, 1). */
static double lcg(unsigned long long *st)
{
    *st = *st * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*st >> 11) / 4503599627370496.0 - 1.0;
}

/* sum (R s'_i . x'_i): what Horn's rotation maximises. */
static double horn_objective(const double R[9], const double S[3][3])
{
    double o = 0.0; /* trace(R^T S^T)... as sum R_ba S_ab */
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            o += R[3 * b + a] * S[a][b];
    return o;
}

static void test_horn(void)
{
    unsigned long long st = 12345;
    double worst_exact = 0.0, worst_gain = 0.0, worst_orth = 0.0;
    double worst_mm = 0.0;
    for (int t = 0; t < 20000; t++) {
        int n = 3 + (t & 1);
        /* flatness: from well spread (1) to nearly collinear (1e-3) */
        double flat = pow(10.0, -3.0 * (double)(t % 10) / 9.0);
        double s[12], x[12], q[4], R[9];
        for (int i = 0; i < n; i++) {
            s[3 * i] = 60.0 * lcg(&st);
            s[3 * i + 1] = 60.0 * flat * lcg(&st);
            s[3 * i + 2] = 30.0 * flat * lcg(&st);
        }
        double qn = 0.0;
        for (int i = 0; i < 4; i++) {
            q[i] = lcg(&st);
            qn += q[i] * q[i];
        }
        qn = sqrt(qn);
        for (int i = 0; i < 4; i++)
            q[i] /= qn;
        double a = q[0], b = q[1], c = q[2], d = q[3];
        double Rt[9] = {a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c),
                        2 * (c * b + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b),
                        2 * (d * b - a * c), 2 * (d * c + a * b), a * a - b * b - c * c + d * d};
        double noise = t % 3 == 0 ? 0.0 : t % 3 == 1 ? 0.05 : 2.0;
        for (int i = 0; i < n; i++)
            for (int r = 0; r < 3; r++)
                x[3 * i + r] = Rt[3 * r] * s[3 * i] + Rt[3 * r + 1] * s[3 * i + 1] +
                               Rt[3 * r + 2] * s[3 * i + 2] + noise * lcg(&st);
        double cs[3] = {0, 0, 0}, cx[3] = {0, 0, 0}, S[3][3] = {{0}}, g = 0.0;
        for (int i = 0; i < n; i++)
            for (int k = 0; k < 3; k++) {
                cs[k] += s[3 * i + k] / n;
                cx[k] += x[3 * i + k] / n;
            }
        for (int i = 0; i < n; i++)
            for (int k = 0; k < 3; k++) {
                double sk = s[3 * i + k] - cs[k], xk = x[3 * i + k] - cx[k];
                g += sk * sk + xk * xk;
                for (int l = 0; l < 3; l++)
                    S[k][l] += sk * (x[3 * i + l] - cx[l]);
            }
        double tr[3];
        CHECK(ofm_gapfill_fit_points(s, x, NULL, (size_t)n, R, tr) == 0);
        for (int i = 0; i < 3; i++) /* R R^T = I */
            for (int j = 0; j < 3; j++) {
                double e = R[3 * i] * R[3 * j] + R[3 * i + 1] * R[3 * j + 1] +
                           R[3 * i + 2] * R[3 * j + 2] - (i == j);
                worst_orth = fmax(worst_orth, fabs(e));
            }
        if (noise == 0.0) {
            /* how far from collinear: twice the largest triangle's area
             * over the longest distance squared */
            double dmax = 0.0, amax = 0.0;
            for (int i = 0; i < n; i++)
                for (int j = i + 1; j < n; j++) {
                    double e[3] = {s[3 * j] - s[3 * i], s[3 * j + 1] - s[3 * i + 1],
                                   s[3 * j + 2] - s[3 * i + 2]};
                    dmax = fmax(dmax, e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                    for (int k = j + 1; k < n; k++) {
                        double f[3] = {s[3 * k] - s[3 * i], s[3 * k + 1] - s[3 * i + 1],
                                       s[3 * k + 2] - s[3 * i + 2]};
                        double cr[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2],
                                        e[0] * f[1] - e[1] * f[0]};
                        amax = fmax(amax, sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]));
                    }
                }
            double spread = amax / dmax, eR = 0.0;
            for (int i = 0; i < 9; i++)
                eR = fmax(eR, fabs(R[i] - Rt[i]));
            /* the turn about the long axis rests on the short extent */
            worst_exact = fmax(worst_exact, eR * spread * spread);
            for (int i = 0; i < n; i++) /* the points themselves, in mm */
                for (int r = 0; r < 3; r++) {
                    double p = R[3 * r] * s[3 * i] + R[3 * r + 1] * s[3 * i + 1] +
                               R[3 * r + 2] * s[3 * i + 2] + tr[r];
                    worst_mm = fmax(worst_mm, fabs(p - x[3 * i + r]));
                }
            continue;
        }
        /* no turn of 1e-4 rad about any axis does better */
        double best = horn_objective(R, S);
        for (int ax = 0; ax < 3; ax++)
            for (int sg = -1; sg <= 1; sg += 2) {
                double axis[3] = {ax == 0, ax == 1, ax == 2}, D[9], RD[9];
                rot_from_axis_angle(axis, 1e-4 * sg, D);
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        RD[3 * i + j] = D[3 * i] * R[j] + D[3 * i + 1] * R[3 + j] +
                                        D[3 * i + 2] * R[6 + j];
                double gain = (horn_objective(RD, S) - best) / (0.5 * g);
                worst_gain = fmax(worst_gain, gain);
            }
    }
    printf("horn: exact data: worst |R - truth| x spread^2 %.2g, points off by %.2g mm; "
           "|R R^T - I| %.2g; best relative gain of a 1e-4 rad turn %.2g\n",
           worst_exact, worst_mm, worst_orth, worst_gain);
    CHECK(worst_exact < 1e-13); /* 3.4e-14 reached (Jacobi alone: 2.6e-15) */
    CHECK(worst_mm < 1e-9);      /* 3.5e-10 mm reached, as Jacobi */
    CHECK(worst_orth < 1e-13);
    CHECK(worst_gain <= 1e-15);
}

/* A 4-marker cluster moving on a smooth path over n frames; marker 0's
 * local position drifts by drift*f mm along x. */
static ofm_trial *make_cluster(size_t n, double drift, double truth[][3])
{
    ofm_trial *t = ofm_trial_new(n, 100.0, 1);
    const char *names[4] = {"RP1M", "RD5M", "RTOE", "RP5M"};
    ofm_error err;
    for (int i = 0; i < 4; i++) {
        double *m = ofm_trial_add_marker(t, names[i], &err);
        (void)m;
    }
    for (size_t f = 0; f < n; f++) {
        double R[9], tr[3] = {5.0 * (double)f, 20 * sin(0.05 * (double)f),
                              50 + 30 * cos(0.03 * (double)f)};
        double ax[3] = {sin(0.01 * (double)f), 1.0, 0.2};
        rot_from_axis_angle(ax, 0.02 * (double)f, R);
        for (int i = 0; i < 4; i++) {
            double p[3] = {shape4[i][0], shape4[i][1], shape4[i][2]};
            if (i == 0)
                p[0] += drift * (double)f;
            double *m = t->xyz + (size_t)i * n * 3;
            apply(R, tr, p, m + 3 * f);
            if (i == 0)
                memcpy(truth[f], m + 3 * f, sizeof truth[f]);
        }
    }
    return t;
}

static double max_err(const ofm_trial *t, double truth[][3], size_t f0,
                      size_t f1)
{
    const double *m = ofm_trial_marker(t, "RP1M");
    double e = 0;
    for (size_t f = f0; f < f1; f++)
        for (int c = 0; c < 3; c++)
            e = fmax(e, fabs(m[3 * f + c] - truth[f][c]));
    return e;
}

static void test_rigid_gap(void)
{
    enum { N = 200 };
    static double truth[N][3];
    ofm_trial *t = make_cluster(N, 0.0, truth);
    double *m = t->xyz; /* RP1M is marker 0 */
    for (size_t f = 80; f < 100; f++)
        m[3 * f] = m[3 * f + 1] = m[3 * f + 2] = NAN;
    /* a second marker missing in other frames, to check independence */
    double *d5 = t->xyz + 1 * N * 3;
    double keep[3];
    memcpy(keep, d5 + 3 * 150, sizeof keep);
    d5[3 * 150] = d5[3 * 150 + 1] = d5[3 * 150 + 2] = NAN;
    /* an infinite sample in the first complete frame: no evidence for the
     * shape, and not missing either (it stays as it is) */
    d5[0] = INFINITY;
    ofm_error err;
    ofm_trial *c = ofm_gapfill_copy(t, NULL, OFM_GAPFILL_RIGID, &err);
    CHECK(c != NULL);
    if (c) {
        CHECK_NEAR(max_err(c, truth, 80, 100), 0.0, 1e-9);
        const double *cd5 = ofm_trial_marker(c, "RD5M");
        CHECK_NEAR(cd5[3 * 150 + 1], keep[1], 1e-9);
        CHECK(isinf(cd5[0]));
        /* visible samples bitwise unchanged */
        const double *cm = ofm_trial_marker(c, "RP1M");
        CHECK(memcmp(cm, m, 80 * 3 * sizeof(double)) == 0);
        CHECK(memcmp(cm + 300, m + 300, 100 * 3 * sizeof(double)) == 0);
        ofm_trial_free(c);
    }
    /* the original is untouched */
    CHECK(isnan(m[3 * 85]));
    /* two markers missing together leave only 2 visible: no fill there */
    double *toe = t->xyz + 2 * N * 3;
    for (size_t f = 85; f < 90; f++)
        toe[3 * f] = toe[3 * f + 1] = toe[3 * f + 2] = NAN;
    c = ofm_gapfill_copy(t, NULL, OFM_GAPFILL_DEFAULT, &err);
    CHECK(c != NULL);
    if (c) {
        const double *cm = ofm_trial_marker(c, "RP1M");
        const double *ct = ofm_trial_marker(c, "RTOE");
        CHECK(isnan(cm[3 * 86]) && isnan(ct[3 * 86]));
        CHECK(!isnan(cm[3 * 84]) && !isnan(cm[3 * 91]));
        CHECK_NEAR(max_err(c, truth, 80, 85), 0.0, 1e-9);
        ofm_trial_free(c);
    }
    ofm_trial_free(t);
}

static void test_drift_gap(void)
{
    enum { N = 200 };
    static double truth[N][3];
    ofm_trial *t = make_cluster(N, 0.05, truth); /* 0.05 mm per frame */
    double *m = t->xyz;
    for (size_t f = 100; f < 140; f++)
        m[3 * f] = m[3 * f + 1] = m[3 * f + 2] = NAN;
    ofm_error err;
    ofm_trial *a = ofm_gapfill_copy(t, NULL, OFM_GAPFILL_RIGID, &err);
    ofm_trial *b = ofm_gapfill_copy(t, NULL, OFM_GAPFILL_DEFAULT, &err);
    CHECK(a && b);
    if (a && b) {
        double ea = max_err(a, truth, 100, 140);
        double eb = max_err(b, truth, 100, 140);
        /* rigid fill puts the marker at its mean position: the drift over
         * the gap is 0.05 * (100..139) - mean, i.e. a few mm */
        CHECK_MSG(ea > 1.0, "rigid fill error %.3g mm should show drift", ea);
        /* the drift is linear in cluster coordinates, so edge
         * interpolation is exact */
        CHECK_NEAR(eb, 0.0, 1e-9);
    }
    ofm_trial_free(a);
    ofm_trial_free(b);
    ofm_trial_free(t);
}

static void test_settings_name(void)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    CHECK(s.gap_fill < 0);
    CHECK(ofm_settings_set(&s, "GapFill", "1", &err) == 0);
    CHECK(s.gap_fill == 1);
    CHECK(ofm_settings_set(&s, "gapfill", "no", &err) == 0);
    CHECK(s.gap_fill == 0);
    /* the methods: auto (= true, 1), rigid (= 2), none (= false: a method,
     * not "unset" as "none" is for other values) */
    CHECK(ofm_settings_set(&s, "GapFill", "rigid", &err) == 0);
    CHECK(s.gap_fill == OFM_GAP_FILL_RIGID);
    CHECK(ofm_settings_set(&s, "GapFill", "AUTO", &err) == 0);
    CHECK(s.gap_fill == OFM_GAP_FILL_AUTO);
    CHECK(ofm_settings_set(&s, "GapFill", "none", &err) == 0);
    CHECK(s.gap_fill == OFM_GAP_FILL_NONE);
    CHECK(ofm_settings_set(&s, "GapFill", "2", &err) == 0);
    CHECK(s.gap_fill == OFM_GAP_FILL_RIGID);
    CHECK(ofm_settings_set(&s, "GapFill", "sometimes", &err) == OFM_EUSAGE);
    CHECK(strstr(err.msg, "auto, rigid or none") != NULL);
    CHECK(s.gap_fill == OFM_GAP_FILL_RIGID); /* unchanged */
    CHECK(ofm_settings_set(&s, "GapFill", "", &err) == 0);
    CHECK(s.gap_fill < 0); /* unset: the version's default */
    double v;
    CHECK(ofm_settings_set(&s, "GapFill", "rigid", &err) == 0 &&
          ofm_settings_get(&s, "GapFill", &v) == 0 && v == 2.0);
}

int main(void)
{
    test_fit();
    test_horn();
    test_rigid_gap();
    test_drift_gap();
    test_settings_name();
    return test_finish();
}
