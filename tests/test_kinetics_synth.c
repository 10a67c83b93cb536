/*
 * test_kinetics_synth.c — the PiG kinetics core and its spline against
 * analytic truths:
 *  - the natural quintic spline: a spline built from truncated powers (so
 *    the natural spline through its knots is itself) gives its exact second
 *    derivative; parabolas are reproduced; 1-3 knots; a sampled sine in the
 *    interior;
 *  - the GCV smoothing spline: the smoothing parameter and knot values of
 *    a jittered 3-D path against a dense solution of the same minimisation
 *    (the penalty matrix by quadrature of the tested interpolating spline);
 *    a sampled sine and a parabola stay interpolated, bit for bit;
 *  - a hanging leg at rest (statics: each joint carries the weight below it
 *    and the moment of that weight; no power);
 *  - a rigid straight leg swinging about the hip at a constant rate
 *    (centripetal accelerations, PiG's +-2-frame rate sin(4h W)/(4h), no
 *    angular acceleration; hip power = moment . rate);
 *  - a standing foot loaded through a centre of pressure and free moment,
 *    the same wrench given about another point;
 *  - validity: the first and last 4 frames of each run, a gap, stance frames
 *    without load, the stance rule on fractional event positions; errors.
 * Expected values are computed here from the physics and from Vicon's sign
 * table (docs/kinetics.md), not from the code under test.
 */
#include "testutil.h"

#include "pig/kinetics.h"
#include "pig/spline.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define G 9.81

/* ---- spline ------------------------------------------------------------- */

static double tp5(double x) { return x > 0 ? x * x * x * x * x : 0.0; }
static double tp3(double x) { return x > 0 ? x * x * x : 0.0; }

static void test_spline(void)
{
    enum { N = 40 };
    double y[N * 2], d2[N * 2], truth[N * 2];
    double *work = malloc(ofm_spline5_work_size(N, 2) * sizeof *work);
    CHECK(work != NULL);
    if (!work)
        return;
    /* series 0: q(x) + sum c_j (x - x_j)_+^5 with sum c_j x_j^p = 0 for
     * p = 0, 1, 2 (coefficient patterns (1, -3, 3, -1) at 4 consecutive
     * knots): quadratic outside the knots, C4, so the natural quintic
     * interpolant of its samples is itself. Series 1: a parabola. */
    static const double pat[4] = {1, -3, 3, -1};
    static const int at[3] = {3, 17, 31};
    static const double amp[3] = {2.0, -0.7, 1.3};
    for (int i = 0; i < N; i++) {
        double x = i, s = 0.5 - 0.25 * x + 0.01 * x * x, s2 = 0.02;
        for (int b = 0; b < 3; b++)
            for (int q = 0; q < 4; q++) {
                double xj = at[b] + q;
                s += amp[b] * pat[q] * tp5(x - xj) / 120.0;
                s2 += amp[b] * pat[q] * tp3(x - xj) / 6.0;
            }
        y[2 * i] = s;
        truth[2 * i] = s2;
        y[2 * i + 1] = 3.0 - 2.0 * x + 0.375 * x * x;
        truth[2 * i + 1] = 0.75;
    }
    CHECK(ofm_spline5_d2(N, 2, y, d2, work) == 0);
    double e0 = 0, e1 = 0, scale = 0, ymax = 0;
    for (int i = 0; i < N; i++) {
        ymax = fmax(ymax, fabs(y[2 * i]));
        e0 = fmax(e0, fabs(d2[2 * i] - truth[2 * i]));
        e1 = fmax(e1, fabs(d2[2 * i + 1] - truth[2 * i + 1]));
        scale = fmax(scale, fabs(truth[2 * i]));
    }
    printf("spline: natural quintic spline's s'' error %.2e (of %.2f; values up to %.0f), "
           "parabola %.2e\n", e0, scale, ymax, e1);
    /* exact but for rounding: both the samples (up to ymax) and the truth
     * are sums whose terms cancel to the O(1) curvature (achieved 1.3e-12
     * ymax) */
    CHECK(e0 <= 1e-11 * ymax);
    CHECK(e1 <= 1e-12);
    /* tiny runs: a line (no curvature) and the parabola */
    double y3[3] = {1.0, 4.0, 11.0}, d3[3];
    CHECK(ofm_spline5_d2(3, 1, y3, d3, work) == 0);
    CHECK(fabs(d3[0] - 4.0) < 1e-12 && fabs(d3[1] - 4.0) < 1e-12 && fabs(d3[2] - 4.0) < 1e-12);
    double y2[2] = {1.0, 5.0}, d22[2] = {9, 9};
    CHECK(ofm_spline5_d2(2, 1, y2, d22, work) == 0 && d22[0] == 0 && d22[1] == 0);
    /* a sine sampled 25 times per period: interior s'' within 1e-5 */
    enum { M = 200 };
    double *ys = malloc(M * sizeof *ys), *ds = malloc(M * sizeof *ds);
    double *ws = malloc(ofm_spline5_work_size(M, 1) * sizeof *ws);
    CHECK(ys && ds && ws);
    if (ys && ds && ws) {
        double w = 2 * GEOM_PI / 25, err = 0;
        for (int i = 0; i < M; i++)
            ys[i] = sin(w * i);
        CHECK(ofm_spline5_d2(M, 1, ys, ds, ws) == 0);
        for (int i = 30; i < M - 30; i++)
            err = fmax(err, fabs(ds[i] + w * w * sin(w * i)) / (w * w));
        printf("spline: sine, 25 samples per period, interior relative s'' error %.2e\n", err);
        CHECK(err < 1e-5);
    }
    free(ys);
    free(ds);
    free(ws);
    free(work);
    /* stability on a long run: random samples and the same reversed give
     * the same curvature reversed (the elimination runs one way only) */
    enum { R = 10000 };
    double *yr = malloc(2 * R * sizeof *yr), *dr = malloc(2 * R * sizeof *dr);
    double *wr = malloc(ofm_spline5_work_size(R, 2) * sizeof *wr);
    CHECK(yr && dr && wr);
    if (yr && dr && wr) {
        unsigned seed = 7;
        for (int i = 0; i < R; i++) {
            seed = seed * 1103515245u + 12345u;
            yr[2 * i] = yr[2 * (R - 1 - i) + 1] = (double)(seed >> 8 & 0xffff) / 65536.0;
        }
        CHECK(ofm_spline5_d2(R, 2, yr, dr, wr) == 0);
        double e = 0, m = 0;
        for (int i = 0; i < R; i++) {
            e = fmax(e, fabs(dr[2 * i] - dr[2 * (R - 1 - i) + 1]));
            m = fmax(m, fabs(dr[2 * i]));
        }
        printf("spline: %d random samples, curvature up to %.2f, forward vs reversed %.2e\n", R,
               m, e);
        CHECK(e < 1e-13 * m);
    }
    free(yr);
    free(dr);
    free(wr);
}

/* ---- the GCV smoothing spline ------------------------------------------- */

/* Solve the dense n x n system a x = b (a, b overwritten; partial pivoting). */
static void dense_solve(size_t n, double *a, double *b, size_t nrhs)
{
    for (size_t k = 0; k < n; k++) {
        size_t p = k;
        for (size_t r = k + 1; r < n; r++)
            if (fabs(a[r * n + k]) > fabs(a[p * n + k]))
                p = r;
        for (size_t c = 0; c < n; c++) {
            double t = a[k * n + c];
            a[k * n + c] = a[p * n + c];
            a[p * n + c] = t;
        }
        for (size_t j = 0; j < nrhs; j++) {
            double t = b[k * nrhs + j];
            b[k * nrhs + j] = b[p * nrhs + j];
            b[p * nrhs + j] = t;
        }
        for (size_t r = k + 1; r < n; r++) {
            double l = a[r * n + k] / a[k * n + k];
            for (size_t c = k; c < n; c++)
                a[r * n + c] -= l * a[k * n + c];
            for (size_t j = 0; j < nrhs; j++)
                b[r * nrhs + j] -= l * b[k * nrhs + j];
        }
    }
    for (size_t k = n; k-- > 0;)
        for (size_t j = 0; j < nrhs; j++) {
            double s = b[k * nrhs + j];
            for (size_t c = k + 1; c < n; c++)
                s -= a[k * n + c] * b[c * nrhs + j];
            b[k * nrhs + j] = s / a[k * n + k];
        }
}

#define GN 30

/* The penalty matrix: integral (s''')^2 = y^T om y for the natural quintic
 * spline through y, by 3-point Gauss quadrature (exact: s''' is quadratic
 * on each interval) of s''' from the knot values M = s'' (the interpolating
 * spline, tested above) and Q = s'''' (Delta^2 M = (Q[i-1] + 4 Q[i] +
 * Q[i+1]) / 6, Q = 0 at the ends): independent of the band algebra of
 * ofm_spline5_gcv. */
static void penalty_matrix(double *om)
{
    static double m[GN * GN], a[GN * GN], q[GN * GN];
    double *work = malloc(ofm_spline5_work_size(GN, GN) * sizeof *work), eye[GN * GN];
    for (size_t i = 0; i < GN * GN; i++)
        eye[i] = i / GN == i % GN;
    CHECK(work && ofm_spline5_d2(GN, GN, eye, m, work) == 0);
    memset(a, 0, sizeof a);
    memset(q, 0, sizeof q);
    a[0] = a[GN * GN - 1] = 1;
    for (size_t i = 1; i + 1 < GN; i++) {
        a[i * GN + i - 1] = a[i * GN + i + 1] = 1.0 / 6;
        a[i * GN + i] = 4.0 / 6;
        for (size_t j = 0; j < GN; j++)
            q[i * GN + j] = m[(i - 1) * GN + j] - 2 * m[i * GN + j] + m[(i + 1) * GN + j];
    }
    dense_solve(GN, a, q, GN);
    const double t[3] = {0.5 - 0.5 * sqrt(0.6), 0.5, 0.5 + 0.5 * sqrt(0.6)};
    const double w[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
    memset(om, 0, GN * GN * sizeof *om);
    for (size_t i = 0; i + 1 < GN; i++)
        for (int g = 0; g < 3; g++) {
            double b[GN];
            for (size_t j = 0; j < GN; j++)
                b[j] = m[(i + 1) * GN + j] - m[i * GN + j] +
                       ((1 - 3 * (1 - t[g]) * (1 - t[g])) * q[i * GN + j] +
                        (3 * t[g] * t[g] - 1) * q[(i + 1) * GN + j]) / 6;
            for (size_t j = 0; j < GN; j++)
                for (size_t k = 0; k < GN; k++)
                    om[j * GN + k] += w[g] * b[j] * b[k];
        }
    free(work);
}

/* Dense smoothing of y (GN x 3) with lambda: s, and the GCV value
 * GN |y - s|^2 / (GN - tr A)^2. */
static double dense_gcv(const double *om, const double *y, double lambda, double *s)
{
    static double a[GN * GN], inv[GN * GN];
    for (size_t i = 0; i < GN * GN; i++) {
        a[i] = (i / GN == i % GN) + lambda * om[i];
        inv[i] = i / GN == i % GN;
    }
    dense_solve(GN, a, inv, GN);
    /* y - s = lambda om s and GN - tr A = lambda tr(om A), without the
     * cancellation of y - s */
    double tr = 0, rss = 0;
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 3; j++) {
            double v = 0;
            for (size_t k = 0; k < GN; k++)
                v += inv[i * GN + k] * y[k * 3 + j];
            s[i * 3 + j] = v;
        }
    for (size_t i = 0; i < GN; i++) {
        for (size_t k = 0; k < GN; k++)
            tr += lambda * om[i * GN + k] * inv[k * GN + i];
        for (int j = 0; j < 3; j++) {
            double v = 0;
            for (size_t k = 0; k < GN; k++)
                v += lambda * om[i * GN + k] * s[k * 3 + j];
            rss += v * v;
        }
    }
    return GN * rss / (tr * tr);
}

static void test_gcv(void)
{
    static double om[GN * GN];
    penalty_matrix(om);
    /* a smooth 3-D path plus a deterministic pseudo-random jitter: GCV has
     * an interior minimum; the reference minimises the dense GCV function
     * by a fine scan of log lambda and golden section */
    double y[GN * 3], ys[GN * 4], s[GN * 3];
    unsigned long r = 12345;
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 3; j++) {
            r = (r * 1103515245ul + 12345ul) & 0x7ffffffful;
            double x = (double)i / GN;
            y[i * 3 + j] = 100 * x * x * x + 20 * (j + 1) * x - 5 * j * x * x * x * x +
                           0.1 * ((double)r / 2147483648.0 - 0.5);
        }
    double best = INFINITY, lb = 0;
    for (int k = -160; k <= 40; k++) {
        double l = pow(10.0, k / 20.0), v = dense_gcv(om, y, l, s);
        if (v < best) {
            best = v;
            lb = l;
        }
    }
    double a = log(lb) - 0.12, b = log(lb) + 0.12;
    for (int it = 0; it < 80; it++) {
        double x1 = a + 0.382 * (b - a), x2 = a + 0.618 * (b - a);
        if (dense_gcv(om, y, exp(x1), s) < dense_gcv(om, y, exp(x2), s))
            b = x2;
        else
            a = x1;
    }
    double lref = exp(0.5 * (a + b));
    dense_gcv(om, y, lref, s);
    double *work = malloc(ofm_spline5_gcv_work_size(GN, 3) * sizeof *work);
    double yy[GN * 4];
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 4; j++)
            yy[i * 4 + j] = j < 3 ? y[i * 3 + j] : 777.0; /* stride 4: column 3 unused */
    double lam = ofm_spline5_gcv(GN, 3, 4, yy, ys, work);
    double es = 0;
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 3; j++)
            es = fmax(es, fabs(ys[i * 4 + j] - s[i * 3 + j]));
    printf("  GCV smoothing: lambda %.6e (dense reference %.6e), knot values within %.1e\n",
           lam, lref, es);
    CHECK_MSG(lref > 1e-6 && lref < 10, "the reference minimum %g is not interior", lref);
    /* achieved 1.4e-5 and 1.7e-7 (the GCV minimum is flat: both minimisers
     * locate it to about 1e-5); bounds about 7x and 10x that */
    CHECK_MSG(fabs(lam / lref - 1) < 1e-4, "lambda %.9g, reference %.9g", lam, lref);
    CHECK_MSG(es < 2e-6, "smoothed knot values off the dense solution by %g", es);
    double vref = dense_gcv(om, y, lref, s), vlam = dense_gcv(om, y, lam, s);
    CHECK_MSG(vlam <= vref * (1 + 1e-9), "GCV at our lambda %.12g above the reference's %.12g",
              vlam, vref);
    /* noise-free smooth data: interpolation, the same bits */
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 4; j++)
            yy[i * 4 + j] = 300 * sin(0.1 * (double)i + j) + 10 * (double)i;
    lam = ofm_spline5_gcv(GN, 3, 4, yy, ys, work);
    int same = 1;
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 3; j++)
            same = same && ys[i * 4 + j] == yy[i * 4 + j];
    CHECK_MSG(lam == 0 && same, "a sampled sine smoothed (lambda %g)", lam);
    /* a parabola: nothing to smooth (D y = 0); too few knots: none */
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 4; j++)
            yy[i * 4 + j] = 3.0 * (double)(i * i) - 2.0 * (double)i + j;
    CHECK(ofm_spline5_gcv(GN, 3, 4, yy, ys, work) == 0 && ys[17 * 4 + 2] == yy[17 * 4 + 2]);
    CHECK(ofm_spline5_gcv(7, 3, 4, y, ys, work) == 0 && ys[5 * 4 + 1] == y[5 * 4 + 1]);
    /* three groups at once (stride 9: the noisy series, whose minimum is
     * interior, a sine, a parabola), bit for bit three single calls */
    static double y9[GN * 9], g9[GN * 9], one9[GN * 9];
    for (size_t i = 0; i < GN; i++)
        for (int j = 0; j < 3; j++) {
            y9[i * 9 + j] = y[i * 3 + j];
            y9[i * 9 + 3 + j] = 300 * sin(0.1 * (double)i + j) + 10 * (double)i;
            y9[i * 9 + 6 + j] = 3.0 * (double)(i * i) - 2.0 * (double)i + j;
        }
    double lam3[3];
    ofm_spline5_gcv_groups(GN, 3, 3, 9, y9, g9, lam3, work);
    int bits = 1;
    for (int g = 0; g < 3; g++) {
        double l1 = ofm_spline5_gcv(GN, 3, 9, y9 + 3 * g, one9 + 3 * g, work);
        bits = bits && memcmp(&l1, &lam3[g], sizeof l1) == 0;
        for (size_t i = 0; i < GN; i++)
            bits = bits && memcmp(one9 + i * 9 + 3 * g, g9 + i * 9 + 3 * g, 3 * sizeof *g9) == 0;
    }
    CHECK_MSG(bits && lam3[0] > 0 && lam3[1] == 0 && lam3[2] == 0,
              "three groups at once differ from three calls (lambda %g %g %g)", lam3[0],
              lam3[1], lam3[2]);
    free(work);
}

/* ---- a leg -------------------------------------------------------------- */

typedef struct leg {
    size_t n;
    geom_frame *pelvis, *femur, *tibia, *foot;
    double *hjc, *kjc, *ajc, *grf, *grm, *at;
    unsigned char *stance;
    double *out[OFM_KIN_NCHANNELS];
} leg;

static int leg_alloc(leg *l, size_t n)
{
    memset(l, 0, sizeof *l);
    l->n = n;
    l->pelvis = calloc(n, sizeof *l->pelvis);
    l->femur = calloc(n, sizeof *l->femur);
    l->tibia = calloc(n, sizeof *l->tibia);
    l->foot = calloc(n, sizeof *l->foot);
    l->hjc = calloc(n * 3, sizeof(double));
    l->kjc = calloc(n * 3, sizeof(double));
    l->ajc = calloc(n * 3, sizeof(double));
    l->grf = calloc(n * 3, sizeof(double));
    l->grm = calloc(n * 3, sizeof(double));
    l->at = calloc(n * 3, sizeof(double));
    l->stance = calloc(n, 1);
    int ok = l->pelvis && l->femur && l->tibia && l->foot && l->hjc && l->kjc && l->ajc &&
             l->grf && l->grm && l->at && l->stance;
    for (size_t c = 0; c < OFM_KIN_NCHANNELS; c++)
        ok = ok && (l->out[c] = malloc(n * 3 * sizeof(double))) != NULL;
    for (size_t i = 0; i < n * 3; i++)
        l->grf[i] = NAN;
    return ok;
}

static void leg_free(leg *l)
{
    free(l->pelvis);
    free(l->femur);
    free(l->tibia);
    free(l->foot);
    free(l->hjc);
    free(l->kjc);
    free(l->ajc);
    free(l->grf);
    free(l->grm);
    free(l->at);
    free(l->stance);
    for (size_t c = 0; c < OFM_KIN_NCHANNELS; c++)
        free(l->out[c]);
}

static void set_axes(geom_frame *f, const double x[3], const double y[3], const double z[3])
{
    v3_copy(f->ax[0], x);
    v3_copy(f->ax[1], y);
    v3_copy(f->ax[2], z);
}

/* The input with the left leg = l (side 0) or the right (side 1). */
static ofm_kin_input input_of(const leg *l, int side, double rate, double bm, double foot_len)
{
    ofm_kin_input in;
    memset(&in, 0, sizeof in);
    in.nframes = l->n;
    in.rate = rate;
    in.bodymass = bm;
    in.pelvis = l->pelvis;
    ofm_kin_leg *g = &in.leg[side];
    g->femur = l->femur;
    g->tibia = l->tibia;
    g->foot = l->foot;
    g->hjc = l->hjc;
    g->kjc = l->kjc;
    g->ajc = l->ajc;
    g->foot_length = foot_len;
    g->grf = l->grf;
    g->grm = l->grm;
    g->grm_at = l->at;
    g->stance = l->stance;
    return in;
}

/* Vicon's outputs from a joint load (lab, N and N.m) on the distal frame d
 * (the table of docs/kinetics.md), per kg. */
static void vicon_of(int joint, int side, const geom_frame *d, const double F[3],
                     const double M[3], double bm, double f_out[3], double m_out[3])
{
    double f[3], m[3], s = side == 0 ? 1 : -1;
    for (int a = 0; a < 3; a++) {
        f[a] = v3_dot(d->ax[a], F) / bm;
        m[a] = v3_dot(d->ax[a], M) * 1000.0 / bm;
    }
    if (joint == OFM_KIN_ANKLE) {
        v3_set(f_out, -f[0], f[1], -f[2]);
        v3_set(m_out, m[1], -s * m[2], s * m[0]);
    } else if (joint == OFM_KIN_KNEE) {
        v3_set(f_out, f[0], f[1], f[2]);
        v3_set(m_out, -m[1], s * m[0], s * m[2]);
    } else {
        v3_set(f_out, f[0], f[1], f[2]);
        v3_set(m_out, m[1], s * m[0], s * m[2]);
    }
}

static double err3(const double *a, const double b[3])
{
    return fmax(fabs(a[0] - b[0]), fmax(fabs(a[1] - b[1]), fabs(a[2] - b[2])));
}

/* Segment masses, centres of mass and inertia of the model (the notes). */
static const double frac[3] = {0.0145, 0.0465, 0.100};

/* ---- hanging leg at rest ------------------------------------------------- */

static void test_static(int side)
{
    enum { N = 30 };
    leg l;
    CHECK(leg_alloc(&l, N));
    const double bm = 70, L = 250; /* mm */
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1}, mx[3] = {-1, 0, 0};
    for (size_t i = 0; i < N; i++) {
        set_axes(&l.pelvis[i], ex, ey, ez);
        set_axes(&l.femur[i], ex, ey, ez);
        set_axes(&l.tibia[i], ex, ey, ez);
        set_axes(&l.foot[i], ez, ey, mx); /* x up, z back */
        v3_set(l.hjc + 3 * i, 10, 100, 900);
        v3_set(l.kjc + 3 * i, 10, 100, 500);
        v3_set(l.ajc + 3 * i, 10, 100, 100);
    }
    ofm_kin_input in = input_of(&l, side, 100, bm, L);
    ofm_error err;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == 0);
    /* statics in SI: joint j carries the weight of the segments below and
     * their moment about it */
    double pos[3][3] = {{0.010 + 0.5 * L / 1000, 0.1, 0.1},
                        {0.010, 0.1, 0.1 + 0.567 * 0.4},
                        {0.010, 0.1, 0.5 + 0.567 * 0.4}};
    double joint[3][3] = {{0.010, 0.1, 0.1}, {0.010, 0.1, 0.5}, {0.010, 0.1, 0.9}};
    const geom_frame *dist[3] = {&l.foot[0], &l.tibia[0], &l.femur[0]};
    double worst = 0;
    for (int j = 0; j < 3; j++) {
        double F[3] = {0, 0, 0}, M[3] = {0, 0, 0};
        for (int s = 0; s <= j; s++) {
            double w[3] = {0, 0, frac[s] * bm * G}, r[3], t[3];
            v3_add(F, F, w);
            v3_sub(r, pos[s], joint[j]);
            v3_cross(t, r, w);
            v3_add(M, M, t);
        }
        double fo[3], mo[3], zero[3] = {0, 0, 0};
        vicon_of(j, side, dist[j], F, M, bm, fo, mo);
        for (size_t i = 4; i < N - 4; i++) {
            worst = fmax(worst, err3(l.out[ofm_kin_channel(side, j, OFM_KIN_FORCE)] + 3 * i, fo));
            worst = fmax(worst, err3(l.out[ofm_kin_channel(side, j, OFM_KIN_MOMENT)] + 3 * i, mo) / 1000);
            worst = fmax(worst, err3(l.out[ofm_kin_channel(side, j, OFM_KIN_POWER)] + 3 * i, zero));
        }
        CHECK(isnan(l.out[ofm_kin_channel(side, j, OFM_KIN_FORCE)][3 * 3]));
        CHECK(!isnan(l.out[ofm_kin_channel(side, j, OFM_KIN_FORCE)][3 * 4]));
        CHECK(isnan(l.out[ofm_kin_channel(side, j, OFM_KIN_MOMENT)][3 * (N - 4)]));
        CHECK(isnan(l.out[ofm_kin_channel(1 - side, j, OFM_KIN_FORCE)][3 * 10]));
    }
    /* the hanging foot's weight pulls it into plantarflexion: Vicon's
     * ankle moment x (plantarflexor +) is negative, the force z -m g */
    double *am = l.out[ofm_kin_channel(side, OFM_KIN_ANKLE, OFM_KIN_MOMENT)] + 30;
    double *af = l.out[ofm_kin_channel(side, OFM_KIN_ANKLE, OFM_KIN_FORCE)] + 30;
    CHECK_NEAR(am[0], -0.0145 * G * 0.125 * 1000, 1e-9);
    CHECK_NEAR(af[0], -0.0145 * G, 1e-12);
    printf("static %s leg: worst error %.2e\n", side ? "right" : "left", worst);
    CHECK(worst < 1e-9);
    leg_free(&l);
}

/* ---- rigid leg swinging at a constant rate ------------------------------- */

static void test_swing(void)
{
    enum { N = 120 };
    leg l;
    CHECK(leg_alloc(&l, N));
    const double bm = 60, L = 200, rate = 100, W = 3.0; /* rad/s about lab y */
    const double hip[3] = {0, 80, 1000};
    /* at angle th = W t the leg is rotated by Ry(th): x' = (c, 0, -s),
     * z' = (s, 0, c); the joint centres hang below the hip along -z' */
    double com_true[N][3][3], joint[N][3][3];
    for (size_t i = 0; i < N; i++) {
        double th = W * (double)i / rate, c = cos(th), s = sin(th);
        double x[3] = {c, 0, -s}, y[3] = {0, 1, 0}, z[3] = {s, 0, c}, mx[3] = {-c, 0, s};
        set_axes(&l.pelvis[i], (double[3]){1, 0, 0}, y, (double[3]){0, 0, 1});
        set_axes(&l.femur[i], x, y, z);
        set_axes(&l.tibia[i], x, y, z);
        set_axes(&l.foot[i], z, y, mx);
        double dist[3] = {0, 400, 800}; /* HJC, KJC, AJC below the hip, mm */
        double *jc[3] = {l.hjc + 3 * i, l.kjc + 3 * i, l.ajc + 3 * i};
        for (int j = 0; j < 3; j++) {
            for (int a = 0; a < 3; a++)
                jc[j][a] = hip[a] - dist[j] * z[a];
            for (int a = 0; a < 3; a++)
                joint[i][j][a] = jc[j][a] / 1000;
        }
        /* centres of mass: foot, tibia, femur (SI) */
        for (int a = 0; a < 3; a++) {
            com_true[i][0][a] = (l.ajc[3 * i + a] - 0.5 * L * mx[a]) / 1000;
            com_true[i][1][a] = (l.ajc[3 * i + a] + 0.567 * (l.kjc[3 * i + a] - l.ajc[3 * i + a])) / 1000;
            com_true[i][2][a] = (l.kjc[3 * i + a] + 0.567 * (l.hjc[3 * i + a] - l.kjc[3 * i + a])) / 1000;
        }
    }
    ofm_kin_input in = input_of(&l, 0, rate, bm, L);
    ofm_error err;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == 0);
    double west = sin(4 * W / rate) / (4 / rate); /* PiG's rate estimate */
    const double hipc[3] = {hip[0] / 1000, hip[1] / 1000, hip[2] / 1000};
    double worst[3] = {0, 0, 0}, scale[3] = {0, 0, 0};
    for (size_t i = 20; i < N - 20; i++) {
        /* segment j: m (a - g) with a = -W^2 (c - hip); the inertia terms
         * vanish (w along the principal y axis, constant). Joint j carries
         * segments 0 .. j (foot, tibia, femur). */
        double F[3] = {0, 0, 0}, M[3], Fs[3][3], Ms[3][3];
        for (int j = 0; j < 3; j++) {
            double m = frac[j] * bm, r[3], ma[3];
            v3_sub(r, com_true[i][j], hipc);
            v3_set(ma, -m * W * W * r[0], -m * W * W * r[1], m * (-W * W * r[2] + G));
            v3_add(F, F, ma);
            v3_copy(Fs[j], F);
        }
        for (int j = 0; j < 3; j++) {
            v3_set(M, 0, 0, 0);
            for (int s = 0; s <= j; s++) {
                double m = frac[s] * bm, r[3], a[3], ma[3], t[3];
                v3_sub(r, com_true[i][s], hipc);
                v3_scale(a, r, -W * W);
                v3_set(ma, m * a[0], m * a[1], m * (a[2] + G));
                v3_sub(r, com_true[i][s], joint[i][2 - j]);
                v3_cross(t, r, ma);
                v3_add(M, M, t);
            }
            v3_copy(Ms[j], M);
        }
        const geom_frame *d[3] = {&l.foot[i], &l.tibia[i], &l.femur[i]};
        for (int j = 0; j < 3; j++) {
            double fo[3], mo[3];
            vicon_of(j, 0, d[j], Fs[j], Ms[j], bm, fo, mo);
            double ef = err3(l.out[ofm_kin_channel(0, j, OFM_KIN_FORCE)] + 3 * i, fo);
            double em = err3(l.out[ofm_kin_channel(0, j, OFM_KIN_MOMENT)] + 3 * i, mo);
            worst[0] = fmax(worst[0], ef);
            worst[1] = fmax(worst[1], em);
            scale[0] = fmax(scale[0], fabs(fo[0]) + fabs(fo[1]) + fabs(fo[2]));
            scale[1] = fmax(scale[1], fabs(mo[0]) + fabs(mo[1]) + fabs(mo[2]));
        }
        /* power: ankle and knee 0 (no relative rotation); hip M . w */
        double pw = Ms[2][1] * west / bm;
        double *ph = l.out[ofm_kin_channel(0, OFM_KIN_HIP, OFM_KIN_POWER)] + 3 * i;
        double *pk = l.out[ofm_kin_channel(0, OFM_KIN_KNEE, OFM_KIN_POWER)] + 3 * i;
        worst[2] = fmax(worst[2], fabs(ph[2] - pw) + fabs(pk[2]) + fabs(ph[0]) + fabs(ph[1]));
        scale[2] = fmax(scale[2], fabs(pw));
    }
    printf("swinging leg: worst error force %.2e (of %.2f N/kg), moment %.2e (of %.1f "
           "N.mm/kg), power %.2e (of %.3f W/kg)\n",
           worst[0], scale[0], worst[1], scale[1], worst[2], scale[2]);
    CHECK(worst[0] < 1e-9 * scale[0]);
    CHECK(worst[1] < 1e-9 * scale[1]);
    CHECK(worst[2] < 1e-9 * scale[2]);
    CHECK(scale[2] > 0.01); /* the hip's power is not trivially 0 */
    leg_free(&l);
}

/* ---- standing foot loaded by the ground ------------------------------------ */

static void test_ground(void)
{
    enum { N = 40 };
    leg a, b;
    CHECK(leg_alloc(&a, N) && leg_alloc(&b, N));
    const double bm = 80, L = 220;
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1}, mx[3] = {-1, 0, 0};
    for (size_t i = 0; i < N; i++) {
        leg *l[2] = {&a, &b};
        for (int k = 0; k < 2; k++) {
            set_axes(&l[k]->pelvis[i], ex, ey, ez);
            set_axes(&l[k]->femur[i], ex, ey, ez);
            set_axes(&l[k]->tibia[i], ex, ey, ez);
            set_axes(&l[k]->foot[i], ez, ey, mx);
            v3_set(l[k]->hjc + 3 * i, 0, -90, 880);
            v3_set(l[k]->kjc + 3 * i, 0, -90, 480);
            v3_set(l[k]->ajc + 3 * i, 0, -90, 80);
        }
        /* a: vertical load 700 N and a free moment 2 N.m at the centre of
         * pressure 60 mm ahead of the ankle, on the floor; b: the same
         * wrench about a plate centre elsewhere */
        double F[3] = {15, -8, 700}, cop[3] = {60, -85, 0}, T[3] = {0, 0, 2000};
        double pc[3] = {250, 300, 0}, r[3], t[3];
        v3_copy(a.grf + 3 * i, F);
        v3_copy(a.grm + 3 * i, T);
        v3_copy(a.at + 3 * i, cop);
        v3_copy(b.grf + 3 * i, F);
        v3_sub(r, cop, pc);
        v3_cross(t, r, F); /* N.mm */
        v3_add(b.grm + 3 * i, T, t);
        v3_copy(b.at + 3 * i, pc);
        a.stance[i] = b.stance[i] = 1;
    }
    ofm_kin_input ia = input_of(&a, 1, 100, bm, L), ib = input_of(&b, 1, 100, bm, L);
    ofm_error err;
    CHECK(ofm_kinetics_run(&ia, a.out, &err) == 0 && ofm_kinetics_run(&ib, b.out, &err) == 0);
    /* ankle: the foot at rest carries the ground load and its weight */
    double F[3] = {-15, 8, -700 + frac[0] * bm * G}, M[3], r[3], t[3];
    double cop[3] = {0.060, -0.085, 0}, ajc[3] = {0, -0.090, 0.080};
    double com[3] = {0.5 * L / 1000, -0.090, 0.080}, w[3] = {0, 0, frac[0] * bm * G};
    v3_sub(r, cop, ajc);
    v3_cross(M, r, (double[3]){-15, 8, -700});
    v3_add(M, M, (double[3]){0, 0, -2});
    v3_sub(r, com, ajc);
    v3_cross(t, r, w);
    v3_add(M, M, t);
    double fo[3], mo[3];
    vicon_of(OFM_KIN_ANKLE, 1, &a.foot[0], F, M, bm, fo, mo);
    double ea = 0, eab = 0;
    for (size_t i = 4; i < N - 4; i++) {
        ea = fmax(ea, err3(a.out[ofm_kin_channel(1, OFM_KIN_ANKLE, OFM_KIN_FORCE)] + 3 * i, fo));
        ea = fmax(ea, err3(a.out[ofm_kin_channel(1, OFM_KIN_ANKLE, OFM_KIN_MOMENT)] + 3 * i, mo) / 1000);
        for (size_t c = ofm_kin_channel(1, 0, 0); c < OFM_KIN_NCHANNELS; c++)
            for (int k = 0; k < 3; k++) {
                double d = fabs(a.out[c][3 * i + k] - b.out[c][3 * i + k]);
                eab = fmax(eab, isnan(d) ? INFINITY : d);
            }
    }
    printf("standing foot: ankle error %.2e, COP+free moment vs moment about a plate centre %.2e\n",
           ea, eab);
    CHECK(ea < 1e-9);
    CHECK(eab < 1e-9);
    /* the load pushes the foot up at the heel's front: a plantarflexor
     * (positive) ankle moment is needed with the COP ahead of the ankle */
    CHECK(a.out[ofm_kin_channel(1, OFM_KIN_ANKLE, OFM_KIN_MOMENT)][3 * 10] > 0);
    leg_free(&a);
    leg_free(&b);
}

/* ---- validity -------------------------------------------------------------- */

static void test_validity(void)
{
    enum { N = 60 };
    leg l;
    CHECK(leg_alloc(&l, N));
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1}, mx[3] = {-1, 0, 0};
    for (size_t i = 0; i < N; i++) {
        set_axes(&l.pelvis[i], ex, ey, ez);
        set_axes(&l.femur[i], ex, ey, ez);
        set_axes(&l.tibia[i], ex, ey, ez);
        set_axes(&l.foot[i], ez, ey, mx);
        v3_set(l.hjc + 3 * i, 0, 90, 880 + 0.1 * (double)i);
        v3_set(l.kjc + 3 * i, 0, 90, 480);
        v3_set(l.ajc + 3 * i, 0, 90, 80);
    }
    l.kjc[3 * 30 + 1] = NAN;  /* a one-frame gap in the KJC */
    l.pelvis[45].ax[0][0] = NAN; /* and one in the pelvis */
    /* stances (9.9999, 14.0] and (20.0, 24.0000001]: frames 10..14 and
     * 21..24; the load only from frame 12: 10, 11 and 21..24 have none */
    double st[2][2] = {{9.9999, 14.0}, {20.0, 24.0000001}};
    ofm_kin_stance_frames(N, (const double(*)[2])st, 2, l.stance);
    for (size_t i = 0; i < N; i++)
        CHECK(l.stance[i] == ((i >= 10 && i <= 14) || (i >= 21 && i <= 24)));
    for (size_t i = 12; i <= 16; i++) {
        v3_set(l.grf + 3 * i, 0, 0, 500);
        v3_set(l.grm + 3 * i, 0, 0, 0);
        v3_set(l.at + 3 * i, 0, 90, 0);
    }
    ofm_kin_input in = input_of(&l, 0, 100, 70, 200);
    ofm_error err;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == 0);
    for (size_t c = 0; c < OFM_KIN_NCHANNELS / 2; c++)
        for (size_t i = 0; i < N; i++) {
            int expect = i >= 4 && i <= 25 && i != 10 && i != 11 && !(i >= 21 && i <= 24);
            expect = expect || (i >= 35 && i <= 40); /* the run 31..44 */
            expect = expect || (i >= 50 && i <= N - 5); /* the run 46..59 */
            CHECK_MSG((!isnan(l.out[c][3 * i])) == expect, "%s frame %zu: %s",
                      ofm_kin_channel_name(c), i, expect ? "missing" : "present");
        }
    /* the loaded frames carry the load */
    CHECK(l.out[ofm_kin_channel(0, OFM_KIN_ANKLE, OFM_KIN_FORCE)][3 * 13] > 500 / 70.0 - 0.2);
    /* a load with no point to take the moment about is no input */
    l.at[3 * 13 + 2] = NAN;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == 0);
    CHECK(isnan(l.out[0][3 * 13]));
    CHECK(!isnan(l.out[0][3 * 14]));
    /* errors */
    /* no mass, and masses no subject has (moments per kg of 1e-300 kg
     * were 1e304 N.mm/kg with exit 0) */
    static const double bad_mass[] = {0, -70, 1e-300, 0.05, 1001, 1e308};
    for (size_t b = 0; b < sizeof bad_mass / sizeof bad_mass[0]; b++) {
        in.bodymass = bad_mass[b];
        CHECK_MSG(ofm_kinetics_run(&in, l.out, &err) == OFM_EUSAGE &&
                      strstr(err.msg, "Bodymass"),
                  "Bodymass %g not refused", bad_mass[b]);
    }
    in.bodymass = 70;
    in.rate = NAN;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == OFM_EUSAGE);
    in.rate = 100;
    in.leg[0].foot_length = -1;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == OFM_EUSAGE && strstr(err.msg, "foot length"));
    /* a run shorter than 9 frames has no kinetics; no frames at all is fine */
    in.leg[0].foot_length = 200;
    in.nframes = 8;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == 0);
    for (size_t i = 0; i < 8; i++)
        CHECK(isnan(l.out[0][3 * i]));
    in.nframes = 0;
    CHECK(ofm_kinetics_run(&in, l.out, &err) == 0);
    /* event positions */
    CHECK(ofm_kin_event_position(1.35f, 100, 124) > 12.0);
    CHECK(ofm_kin_event_position(2.27f, 100, 124) < 104.0);
    CHECK(ofm_kin_event_position(2.0, 100, 79) == 122.0);
    /* Nexus 2.3 and later: the product in single precision (gaitalytics'
     * Foot Off, stored as 5.1399999 s, on frame 266 from frame 0) */
    CHECK(ofm_kin_event_position(5.14f, 100, 249) < 266.0);
    CHECK(ofm_kin_event_position_single(5.14f, 100, 249) == 266.0);
    CHECK(ofm_kin_event_position_rule(0, 5.14f, 100, 249) == 266.0);
    CHECK(ofm_kin_event_position_rule(1, 5.14f, 100, 249) < 266.0);
    CHECK(ofm_kin_event_position_single(5.145f, 100, 249) > 266.0); /* sub-frame kept */
    /* an event stored as the float nearest its frame's time is on that
     * frame whatever the first frame's number (a lab's frame counter):
     * the single product alone puts 11.74 s at 1173.9999 */
    static const double rates[] = {100, 120, 150, 200, 240, 250};
    static const long firsts[] = {1, 158, 1001, 1158, 12345, 100001};
    size_t off = 0, n = 0;
    for (size_t r = 0; r < sizeof rates / sizeof rates[0]; r++)
        for (size_t q = 0; q < sizeof firsts / sizeof firsts[0]; q++)
            for (long k = 0; k < 600; k++, n++) {
                float t = (float)((double)(k + firsts[q] - 1) / rates[r]);
                if (ofm_kin_event_position_single(t, rates[r], firsts[q]) != (double)k)
                    off++;
            }
    CHECK_MSG(off == 0, "%zu of %zu events stored at their frame's time lie off it", off, n);
    /* half a frame stays half a frame, at any first frame */
    CHECK(ofm_kin_event_position_single((float)(11999.5 / 100), 100, 11001) == 999.5);
    leg_free(&l);
}

static void test_normalised_grf(void)
{
    double g[6] = {1, 2, 3, -4, 5, 6}, o[6], x[3] = {0, -1, 0};
    ofm_kin_normalised_grf(2, g, x, 0, o);
    double k = 100 / 9.81;
    /* x = -Y, y = z x x = +X, left: y negated */
    CHECK_NEAR(o[0], -2 * k, 1e-12);
    CHECK_NEAR(o[1], -1 * k, 1e-12);
    CHECK_NEAR(o[2], 3 * k, 1e-12);
    ofm_kin_normalised_grf(2, g, x, 1, o);
    CHECK_NEAR(o[3], -5 * k, 1e-12);
    CHECK_NEAR(o[4], -4 * k, 1e-12);
    CHECK(strcmp(ofm_kin_channel_name(ofm_kin_channel(1, OFM_KIN_KNEE, OFM_KIN_POWER)),
                 "RKneePower") == 0);
    CHECK(ofm_kin_channel_name(OFM_KIN_NCHANNELS) == NULL);
}

int main(void)
{
    test_spline();
    test_gcv();
    test_static(0);
    test_static(1);
    test_swing();
    test_ground();
    test_validity();
    test_normalised_grf();
    return test_finish();
}
