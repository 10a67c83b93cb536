/*
 * spline.c — natural quintic interpolating spline, second derivative at the
 * knots (spline.h has the equations).
 */
#include "pig/spline.h"

#include <math.h>
#include <string.h>

#include "util/detmath.h"

/* The band: KL sub-diagonals, KU super-diagonals; elimination with row
 * exchanges widens the upper part by KL, so a row stores the columns
 * r - KL .. r + KU + KL. */
enum { KL = 3, KU = 3, W = 2 * KL + KU + 1 };

size_t ofm_spline5_work_size(size_t n, size_t m)
{
    return 2 * n * (W + m);
}

/* Element (r, c) of the band matrix ab (the caller keeps c in range). */
#define AB(r, c) ab[(r) * W + (c) + KL - (r)]

/* Rows 2i and 2i + 1 of the system for knot i (unknowns M[i] in column 2i,
 * Q[i] in column 2i + 1); the right-hand sides are set by the caller. */
static void fill_rows(double *ab, size_t n, size_t i)
{
    size_t r = 2 * i, mi = 2 * i, qi = 2 * i + 1;
    if (i == 0) {
        /* s'''(0) = M[1] - M[0] - (2 Q[0] + Q[1]) / 6 = 0, Q[0] = 0 */
        AB(r, mi) = -1.0;
        AB(r, qi) = -2.0 / 6.0;
        AB(r, mi + 2) = 1.0;
        AB(r, qi + 2) = -1.0 / 6.0;
        AB(r + 1, qi) = 1.0;
    } else if (i == n - 1) {
        /* s'''(n-1) = M[n-1] - M[n-2] + (Q[n-2] + 2 Q[n-1]) / 6 = 0 */
        AB(r, mi - 2) = -1.0;
        AB(r, qi - 2) = 1.0 / 6.0;
        AB(r, mi) = 1.0;
        AB(r, qi) = 2.0 / 6.0;
        AB(r + 1, qi) = 1.0;
    } else {
        /* continuity of s': the data row */
        AB(r, mi - 2) = 1.0 / 6.0;
        AB(r, mi) = 4.0 / 6.0;
        AB(r, mi + 2) = 1.0 / 6.0;
        AB(r, qi - 2) = -7.0 / 360.0;
        AB(r, qi) = -16.0 / 360.0;
        AB(r, qi + 2) = -7.0 / 360.0;
        /* continuity of s''' */
        AB(r + 1, mi - 2) = 1.0;
        AB(r + 1, mi) = -2.0;
        AB(r + 1, mi + 2) = 1.0;
        AB(r + 1, qi - 2) = -1.0 / 6.0;
        AB(r + 1, qi) = -4.0 / 6.0;
        AB(r + 1, qi + 2) = -1.0 / 6.0;
    }
}

int ofm_spline5_d2(size_t n, size_t m, const double *y, double *d2, double *work)
{
    if (n < 3) {
        for (size_t k = 0; k < n * m; k++)
            d2[k] = 0.0;
        return 0;
    }
    size_t nr = 2 * n;
    double *ab = work, *b = work + nr * W;
    memset(ab, 0, nr * W * sizeof *ab);
    memset(b, 0, nr * m * sizeof *b);
    for (size_t i = 0; i < n; i++) {
        fill_rows(ab, n, i);
        if (i > 0 && i < n - 1)
            for (size_t j = 0; j < m; j++)
                b[2 * i * m + j] = y[(i - 1) * m + j] - 2.0 * y[i * m + j] + y[(i + 1) * m + j];
    }
    /* Gaussian elimination with partial pivoting inside the band */
    for (size_t k = 0; k < nr; k++) {
        size_t last = k + KL < nr - 1 ? k + KL : nr - 1;
        size_t cend = k + KU + KL < nr - 1 ? k + KU + KL : nr - 1;
        size_t p = k;
        for (size_t r = k + 1; r <= last; r++)
            if (fabs(AB(r, k)) > fabs(AB(p, k)))
                p = r;
        if (!(fabs(AB(p, k)) > 0.0))
            goto singular;
        if (p != k) {
            for (size_t c = k; c <= cend; c++) {
                double t = AB(k, c);
                AB(k, c) = AB(p, c);
                AB(p, c) = t;
            }
            for (size_t j = 0; j < m; j++) {
                double t = b[k * m + j];
                b[k * m + j] = b[p * m + j];
                b[p * m + j] = t;
            }
        }
        for (size_t r = k + 1; r <= last; r++) {
            double l = AB(r, k) / AB(k, k);
            if (l == 0.0)
                continue;
            AB(r, k) = 0.0;
            for (size_t c = k + 1; c <= cend; c++)
                AB(r, c) -= l * AB(k, c);
            for (size_t j = 0; j < m; j++)
                b[r * m + j] -= l * b[k * m + j];
        }
    }
    /* back substitution; the solution overwrites b */
    for (size_t k = nr; k-- > 0;) {
        size_t cend = k + KU + KL < nr - 1 ? k + KU + KL : nr - 1;
        for (size_t j = 0; j < m; j++) {
            double s = b[k * m + j];
            for (size_t c = k + 1; c <= cend; c++)
                s -= AB(k, c) * b[c * m + j];
            b[k * m + j] = s / AB(k, k);
        }
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < m; j++)
            d2[i * m + j] = b[2 * i * m + j];
    return 0;
singular:
    for (size_t k = 0; k < n * m; k++)
        d2[k] = NAN;
    return -1;
}

/* ---- the smoothing spline chosen by generalised cross-validation -------- */

/*
 * With knot values s, the natural quintic spline through them has
 * integral (s''')^2 = s^T D^T G^-1 D s, D the (n-3) x n third differences
 * (rows -1, 3, -3, 1) and G the Gram matrix of the quadratic B-splines on
 * unit knots (1, 26, 66, 26, 1) / 120. The smoothing spline minimises
 * |y - s|^2 + lambda s^T D^T G^-1 D s, so s = y - lambda D^T u with
 *     (G + lambda D D^T) u = D y,
 * a symmetric band system (half-bandwidth 3) factored as L diag(d) L^T.
 * The influence matrix A (s = A y) has tr(I - A) = lambda tr(M^-1 D D^T),
 * M = G + lambda D D^T, which needs only the band of M^-1 (Hutchinson and
 * de Hoog's recursion on the factors). Generalised cross-validation
 * minimises n |y - s|^2 / tr(I - A)^2, the sum over the m series; lambda
 * cancels from it: V = n |D^T u|^2 / tr(M^-1 D D^T)^2, exact at lambda = 0
 * too (the limit).
 */

enum { HB = 3 }; /* half-bandwidth of M; also the padding rows below */

static const double dd_band[HB + 1] = {20.0, -15.0, 6.0, -1.0}; /* D D^T */
static const double gram_band[HB + 1] = {66.0 / 120.0, 26.0 / 120.0, 1.0 / 120.0, 0.0};

/* The lambdas of the scan: 0, then 10^k for k = GCV_LOG_MIN,
 * GCV_LOG_MIN + GCV_LOG_STEP, .. GCV_LOG_MAX (knots at unit spacing). */
#define GCV_LOG_MIN (-6)
#define GCV_LOG_MAX 0
#define GCV_LOG_STEP 2
enum { NGRID = 1 + (GCV_LOG_MAX - GCV_LOG_MIN) / GCV_LOG_STEP + 1 };

/* Rows of the padded arrays for n knots. */
static size_t gcv_rows(size_t n)
{
    return (n > 3 ? n - 3 : 1) + 2 * HB;
}

size_t ofm_spline5_gcv_work_size(size_t n, size_t m)
{
    size_t rows = gcv_rows(n);
    /* per factorisation (NGRID of the scan + one for the golden section):
     * l (rows * HB), d (rows); sigma (rows * (HB + 1)), u (rows * m),
     * D y (rows * m), r (n * m) */
    return (NGRID + 1) * rows * (HB + 1) + rows * (HB + 1 + 2 * m) + n * m;
}

/* The arrays carry HB padding rows before and after the p = n - 3 rows of
 * M (row r of an array = row r - HB of M) with L = 0, d = 1, u = 0 and
 * M^-1 = 0 there, so that the band loops need no tests at the edges. */
typedef struct gcv_ws {
    size_t n, m, stride, p;
    const double *y;
    double *sig, *u, *dy, *r;
} gcv_ws;

/* D y of the series at w->y into w->dy (row r = HB + i: knots i .. i + 3),
 * the right-hand side of every lambda's system. */
static void gcv_dy(gcv_ws *w)
{
    size_t m = w->m, st = w->stride;
    for (size_t r = HB; r < w->p + HB; r++) {
        const double *y = w->y + (r - HB) * st;
        for (size_t j = 0; j < m; j++)
            w->dy[r * m + j] = -y[j] + 3.0 * y[st + j] - 3.0 * y[2 * st + j] + y[3 * st + j];
    }
}

/* The factorisation L diag(d) L^T of M(lambda) into l, d (padded) and
 * tr(M^-1 D D^T) into *tr, from the band of M^-1 (w->sig). Neither depends
 * on the data: one factorisation serves every series of n knots. 0, or -1
 * when it breaks down. */
static int gcv_factor(const gcv_ws *w, double lambda, double *l, double *d, double *tr_out)
{
    size_t p = w->p;
    double *sg = w->sig;
    double mb[HB + 1];
    for (int k = 0; k <= HB; k++)
        mb[k] = gram_band[k] + lambda * dd_band[k];
    /* L diag(d) L^T = M: l[r * HB + k - 1] = L(r, r - k) */
    for (size_t r = HB; r < p + HB; r++) {
        size_t i = r - HB;
        double c1 = i >= 1 ? mb[1] : 0.0, c2 = i >= 2 ? mb[2] : 0.0, c3 = i >= 3 ? mb[3] : 0.0;
        double l3 = c3 / d[r - 3];
        double l2 = (c2 - l3 * l[(r - 2) * HB] * d[r - 3]) / d[r - 2];
        double l1 = (c1 - l3 * l[(r - 1) * HB + 1] * d[r - 3] - l2 * l[(r - 1) * HB] * d[r - 2]) /
                    d[r - 1];
        double dr = mb[0] - l1 * l1 * d[r - 1] - l2 * l2 * d[r - 2] - l3 * l3 * d[r - 3];
        if (!(dr > 0.0))
            return -1;
        l[r * HB] = l1;
        l[r * HB + 1] = l2;
        l[r * HB + 2] = l3;
        d[r] = dr;
    }
    /* the band of M^-1 (sg[r * (HB + 1) + e] = (M^-1)(r, r + e)) and
     * tr(M^-1 D D^T) */
    double tr = 0.0;
    for (size_t r = p + HB; r-- > HB;) {
        double a1 = l[(r + 1) * HB], a2 = l[(r + 2) * HB + 1], a3 = l[(r + 3) * HB + 2];
        const double *s1 = sg + (r + 1) * (HB + 1), *s2 = sg + (r + 2) * (HB + 1),
                     *s3 = sg + (r + 3) * (HB + 1);
        double *s0 = sg + r * (HB + 1);
        s0[3] = -(a1 * s1[2] + a2 * s2[1] + a3 * s3[0]);
        s0[2] = -(a1 * s1[1] + a2 * s2[0] + a3 * s2[1]);
        s0[1] = -(a1 * s1[0] + a2 * s1[1] + a3 * s1[2]);
        s0[0] = 1.0 / d[r] - (a1 * s0[1] + a2 * s0[2] + a3 * s0[3]);
        tr += dd_band[0] * s0[0] +
              2.0 * (dd_band[1] * s0[1] + dd_band[2] * s0[2] + dd_band[3] * s0[3]);
    }
    *tr_out = tr;
    return 0;
}

/* With M(lambda) factored (l, d, tr) and D y in w->dy: solve for u, form
 * r = D^T u (into w->r when keep_r); returns V (or NaN). m is w's, given
 * apart so that the compiler can specialise the loops for the kinetics'
 * m = 3 (gcv_solve). */
static inline double solve_m(gcv_ws *w, const double *l, const double *d, double tr, size_t m,
                             int keep_r)
{
    size_t p = w->p;
    double *u = w->u;
    const double *dy = w->dy;
    /* u = M^-1 D y: forward with L, then diag(d), backward with L^T */
    for (size_t r = HB; r < p + HB; r++) {
        const double *lr = l + r * HB;
        for (size_t j = 0; j < m; j++)
            u[r * m + j] = dy[r * m + j] - lr[0] * u[(r - 1) * m + j] -
                           lr[1] * u[(r - 2) * m + j] - lr[2] * u[(r - 3) * m + j];
    }
    for (size_t r = p + HB; r-- > HB;) {
        double a1 = l[(r + 1) * HB], a2 = l[(r + 2) * HB + 1], a3 = l[(r + 3) * HB + 2];
        for (size_t j = 0; j < m; j++)
            u[r * m + j] = u[r * m + j] / d[r] - a1 * u[(r + 1) * m + j] -
                           a2 * u[(r + 2) * m + j] - a3 * u[(r + 3) * m + j];
    }
    /* r = D^T u and |r|^2 (knot k: rows k .. k + 3 of the padded u) */
    double rss = 0.0;
    for (size_t k = 0; k < w->n; k++)
        for (size_t j = 0; j < m; j++) {
            double s = -u[(k + 3) * m + j] + 3.0 * u[(k + 2) * m + j] - 3.0 * u[(k + 1) * m + j] +
                       u[k * m + j];
            if (keep_r)
                w->r[k * m + j] = s;
            rss += s * s;
        }
    if (!(tr > 0.0) || !isfinite(rss))
        return NAN;
    return rss / (tr * tr);
}

static double gcv_solve(gcv_ws *w, const double *l, const double *d, double tr, int keep_r)
{
    if (w->m == 3)
        return keep_r ? solve_m(w, l, d, tr, 3, 1) : solve_m(w, l, d, tr, 3, 0);
    return solve_m(w, l, d, tr, w->m, keep_r);
}

/* Factor M(lambda) into l, d, solve: V (or NaN); r = D^T u kept when
 * keep_r. */
static double gcv_eval(gcv_ws *w, double lambda, double *l, double *d, int keep_r)
{
    double tr;
    if (gcv_factor(w, lambda, l, d, &tr) != 0)
        return NAN;
    return gcv_solve(w, l, d, tr, keep_r);
}

/* The smoothing of the series at w->y (m of them) into ys, given V over
 * the scan (v[0] at lambda = 0); returns lambda. */
static double gcv_choose(gcv_ws *w, const double v[NGRID], double *l, double *d, double *ys)
{
    size_t n = w->n, m = w->m, stride = w->stride;
    /* interpolation unless a grid point is below lambda = 0 */
    double v0 = v[0], best = v0;
    int kbest = GCV_LOG_MIN - GCV_LOG_STEP;
    for (int k = GCV_LOG_MIN, i = 1; k <= GCV_LOG_MAX; k += GCV_LOG_STEP, i++)
        if (v[i] < best) {
            best = v[i];
            kbest = k;
        }
    if (!(v0 == v0) || kbest < GCV_LOG_MIN)
        return 0.0;
    /* golden section between the neighbouring grid points (V is unimodal
     * there in every trial seen) */
    const double g = 0.6180339887498949;
    double a = kbest == GCV_LOG_MIN ? 0.0 : dm_pow10(kbest - GCV_LOG_STEP);
    double b = dm_pow10(kbest + GCV_LOG_STEP);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = gcv_eval(w, x1, l, d, 0), f2 = gcv_eval(w, x2, l, d, 0);
    for (int it = 0; it < 64; it++) {
        if (f1 < f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = gcv_eval(w, x1, l, d, 0);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = gcv_eval(w, x2, l, d, 0);
        }
    }
    double lambda = 0.5 * (a + b);
    double vl = gcv_eval(w, lambda, l, d, 1);
    if (!(vl == vl))
        return 0.0;
    const double *y = w->y;
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < m; j++)
            ys[i * stride + j] = y[i * stride + j] - lambda * w->r[i * m + j];
    return lambda;
}

void ofm_spline5_gcv_groups(size_t n, size_t ng, size_t m, size_t stride, const double *y,
                            double *ys, double *lambda, double *work)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < ng * m; j++)
            ys[i * stride + j] = y[i * stride + j];
    for (size_t k = 0; k < ng; k++)
        if (lambda)
            lambda[k] = 0.0;
    if (n < 8)
        return;
    gcv_ws w;
    w.n = n;
    w.m = m;
    w.stride = stride;
    w.p = n - 3;
    size_t rows = gcv_rows(n);
    double *fl[NGRID + 1], *fd[NGRID + 1];
    for (int s = 0; s <= NGRID; s++) {
        fl[s] = work + (size_t)s * rows * (HB + 1);
        fd[s] = fl[s] + rows * HB;
    }
    w.sig = work + (NGRID + 1) * rows * (HB + 1);
    w.u = w.sig + rows * (HB + 1);
    w.dy = w.u + rows * m;
    w.r = w.dy + rows * m;
    for (size_t r = 0; r < rows; r++)
        if (r < HB || r >= w.p + HB) {
            for (int s = 0; s <= NGRID; s++) {
                for (int k = 0; k < HB; k++)
                    fl[s][r * HB + k] = 0.0;
                fd[s][r] = 1.0;
            }
            for (int k = 0; k <= HB; k++)
                w.sig[r * (HB + 1) + k] = 0.0;
            for (size_t j = 0; j < m; j++)
                w.u[r * m + j] = 0.0;
        }
    /* the scan's factorisations, once for all the groups */
    double tr[NGRID];
    int ok[NGRID];
    for (int s = 0; s < NGRID; s++)
        ok[s] = gcv_factor(&w, s == 0 ? 0.0 : dm_pow10(GCV_LOG_MIN + (s - 1) * GCV_LOG_STEP),
                           fl[s], fd[s], &tr[s]) == 0;
    for (size_t k = 0; k < ng; k++) {
        double v[NGRID];
        w.y = y + k * m;
        gcv_dy(&w);
        for (int s = 0; s < NGRID; s++)
            v[s] = ok[s] ? gcv_solve(&w, fl[s], fd[s], tr[s], 0) : NAN;
        double lam = gcv_choose(&w, v, fl[NGRID], fd[NGRID], ys + k * m);
        if (lambda)
            lambda[k] = lam;
    }
}

double ofm_spline5_gcv(size_t n, size_t m, size_t stride, const double *y, double *ys,
                       double *work)
{
    double lambda;
    ofm_spline5_gcv_groups(n, 1, m, stride, y, ys, &lambda, work);
    return lambda;
}
