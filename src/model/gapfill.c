/*
 * gapfill.c — rigid-cluster gap filling (see gapfill.h).
 *
 * The fit is Horn's closed form (J. Opt. Soc. Am. A 4, 1987): the rotation
 * is the unit quaternion maximising sum (R s_i . x_i), the eigenvector of
 * the largest eigenvalue of a symmetric 4x4 matrix N built from the cross
 * covariance of the centred point sets; a unit quaternion is always a
 * proper rotation. That eigenvalue is the largest root of N's
 * characteristic polynomial, found by Newton's method from above (as in
 * Theobald's QCP, Acta Cryst. A 61, 2005), and the eigenvector is a column
 * of the adjugate of N - lambda I. Where the largest eigenvalue is too
 * close to the next for that to be accurate (points nearly collinear),
 * cyclic Jacobi rotations find it instead.
 */
#include "model/gapfill.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- small linear algebra ---------------------------------------------- */

/* Eigen-decomposition of a symmetric 4x4 matrix a (destroyed) by cyclic
 * Jacobi rotations; v receives the eigenvectors as columns, d the values. */
static void jacobi4(double a[4][4], double v[4][4], double d[4])
{
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            v[i][j] = i == j ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = 0.0, diag = 0.0;
        for (int p = 0; p < 4; p++) {
            diag += a[p][p] * a[p][p];
            for (int q = p + 1; q < 4; q++)
                off += a[p][q] * a[p][q];
        }
        if (off <= 1e-30 * diag || off == 0.0)
            break;
        for (int p = 0; p < 3; p++) {
            for (int q = p + 1; q < 4; q++) {
                if (a[p][q] == 0.0)
                    continue;
                double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) /
                           (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 4; k++) { /* columns p, q */
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 4; k++) { /* rows p, q */
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 4; k++) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    for (int i = 0; i < 4; i++)
        d[i] = a[i][i];
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm3(const double a[3])
{
    return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* 1 when the used points of s span a plane: some triangle's area is not
 * tiny compared with the largest distance. */
static int spans_plane(const double *s, const int *use, size_t k)
{
    double dmax = 0.0, amax = 0.0;
    for (size_t i = 0; i < k; i++) {
        if (!use[i])
            continue;
        for (size_t j = i + 1; j < k; j++) {
            if (!use[j])
                continue;
            double e[3] = {s[3 * j] - s[3 * i], s[3 * j + 1] - s[3 * i + 1],
                           s[3 * j + 2] - s[3 * i + 2]};
            double dj = norm3(e);
            if (dj > dmax)
                dmax = dj;
            for (size_t l = j + 1; l < k; l++) {
                if (!use[l])
                    continue;
                double g[3] = {s[3 * l] - s[3 * i],
                               s[3 * l + 1] - s[3 * i + 1],
                               s[3 * l + 2] - s[3 * i + 2]};
                double c[3];
                cross3(e, g, c);
                double a = norm3(c);
                if (a > amax)
                    amax = a;
            }
        }
    }
    return dmax > 0.0 && amax > 1e-3 * dmax * dmax;
}

static double det3(const double a[4][4], const int r[3], const int c[3])
{
    return a[r[0]][c[0]] * (a[r[1]][c[1]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[1]]) -
           a[r[0]][c[1]] * (a[r[1]][c[0]] * a[r[2]][c[2]] - a[r[1]][c[2]] * a[r[2]][c[0]]) +
           a[r[0]][c[2]] * (a[r[1]][c[0]] * a[r[2]][c[1]] - a[r[1]][c[1]] * a[r[2]][c[0]]);
}

/* The three indices of 0..3 other than i. */
static const int OTHER[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

/* The eigenvector q (not normalised) of the largest eigenvalue of Horn's
 * N (symmetric, trace 0), g >= that eigenvalue. N's characteristic
 * polynomial is l^4 + c2 l^2 + c1 l + c0 (c2 = -tr(N^2) / 2, c1 =
 * -tr(N^3) / 3, c0 = det N); Newton's method from g, above the largest
 * root and to the right of every root of the polynomial's second
 * derivative, descends to it monotonically. The eigenvector is then the
 * adjugate's column of its largest diagonal entry. Returns 0, or -1 when
 * the eigenvalue is not well separated from the next: the polynomial's
 * slope there (the product of the eigenvalue's distances to the other
 * three) under 1e-2 g^3 (the vector's error would exceed about 1e-11). */
static int horn_newton(const double N[4][4], double g, double q[4])
{
    if (!(g > 0.0) || !isfinite(g))
        return -1;
    double N2[4][4];
    for (int i = 0; i < 4; i++)
        for (int j = i; j < 4; j++)
            N2[i][j] = N2[j][i] =
                N[i][0] * N[0][j] + N[i][1] * N[1][j] + N[i][2] * N[2][j] + N[i][3] * N[3][j];
    double t2 = N2[0][0] + N2[1][1] + N2[2][2] + N2[3][3], t3 = 0.0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++)
            t3 += N2[i][j] * N[i][j];
    /* det N from the 2x2 minors of rows 0, 1 and of rows 2, 3 */
    double u01 = N[0][0] * N[1][1] - N[0][1] * N[1][0], u02 = N[0][0] * N[1][2] - N[0][2] * N[1][0];
    double u03 = N[0][0] * N[1][3] - N[0][3] * N[1][0], u12 = N[0][1] * N[1][2] - N[0][2] * N[1][1];
    double u13 = N[0][1] * N[1][3] - N[0][3] * N[1][1], u23 = N[0][2] * N[1][3] - N[0][3] * N[1][2];
    double w01 = N[2][0] * N[3][1] - N[2][1] * N[3][0], w02 = N[2][0] * N[3][2] - N[2][2] * N[3][0];
    double w03 = N[2][0] * N[3][3] - N[2][3] * N[3][0], w12 = N[2][1] * N[3][2] - N[2][2] * N[3][1];
    double w13 = N[2][1] * N[3][3] - N[2][3] * N[3][1], w23 = N[2][2] * N[3][3] - N[2][3] * N[3][2];
    double c2 = -0.5 * t2, c1 = -t3 / 3.0;
    double c0 = u01 * w23 - u02 * w13 + u03 * w12 + u12 * w03 - u13 * w02 + u23 * w01;
    double l = g, slope = 0.0;
    for (int it = 0; it < 100; it++) {
        double l2 = l * l;
        double p = (l2 + c2) * l2 + c1 * l + c0;
        slope = (4.0 * l2 + 2.0 * c2) * l + c1;
        if (!(slope > 0.0))
            return -1;
        double next = l - p / slope;
        if (!(next < l))
            break; /* no lower: at the root to rounding */
        l = next;
    }
    if (!(slope >= 1e-2 * g * g * g))
        return -1;
    double a[4][4];
    memcpy(a, N, sizeof a);
    for (int i = 0; i < 4; i++)
        a[i][i] -= l;
    double m[4];
    int j = 0;
    for (int i = 0; i < 4; i++) {
        m[i] = det3(a, OTHER[i], OTHER[i]);
        if (fabs(m[i]) > fabs(m[j]))
            j = i;
    }
    /* column j of adj(a): (-1)^(i+j) times the minor of row j, column i */
    for (int i = 0; i < 4; i++) {
        double d = i == j ? m[j] : det3(a, OTHER[j], OTHER[i]);
        q[i] = (i + j) & 1 ? -d : d;
    }
    return 0;
}

/* The rotation R (row-major 3x3, proper) of Horn's least-squares fit from
 * the cross covariance S[a][b] = sum s'_a x'_b of two centred point sets
 * and g = (sum |s'|^2 + sum |x'|^2) / 2. Returns 0, or -1 when a value is
 * not finite. */
static int horn_rotation(const double S[3][3], double g, double R[9])
{
    double N[4][4] = {
        {S[0][0] + S[1][1] + S[2][2], S[1][2] - S[2][1], S[2][0] - S[0][2],
         S[0][1] - S[1][0]},
        {S[1][2] - S[2][1], S[0][0] - S[1][1] - S[2][2], S[0][1] + S[1][0],
         S[2][0] + S[0][2]},
        {S[2][0] - S[0][2], S[0][1] + S[1][0], -S[0][0] + S[1][1] - S[2][2],
         S[1][2] + S[2][1]},
        {S[0][1] - S[1][0], S[2][0] + S[0][2], S[1][2] + S[2][1],
         -S[0][0] - S[1][1] + S[2][2]}};
    double q[4];
    if (horn_newton(N, g, q) != 0) {
        double V[4][4], d[4];
        jacobi4(N, V, d);
        int best = 0;
        for (int i = 1; i < 4; i++)
            if (d[i] > d[best])
                best = i;
        for (int i = 0; i < 4; i++)
            q[i] = V[i][best];
    }
    double qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(qn > 0.0) || !isfinite(qn))
        return -1;
    double q0 = q[0] / qn, qx = q[1] / qn, qy = q[2] / qn, qz = q[3] / qn;
    R[0] = q0 * q0 + qx * qx - qy * qy - qz * qz;
    R[1] = 2.0 * (qx * qy - q0 * qz);
    R[2] = 2.0 * (qx * qz + q0 * qy);
    R[3] = 2.0 * (qy * qx + q0 * qz);
    R[4] = q0 * q0 - qx * qx + qy * qy - qz * qz;
    R[5] = 2.0 * (qy * qz - q0 * qx);
    R[6] = 2.0 * (qz * qx - q0 * qy);
    R[7] = 2.0 * (qz * qy + q0 * qx);
    R[8] = q0 * q0 - qx * qx - qy * qy + qz * qz;
    return 0;
}

int ofm_gapfill_fit_points(const double *s, const double *x, const int *use, size_t k,
                           double R[9], double tr[3])
{
    size_t m = 0;
    double cs[3] = {0, 0, 0}, cx[3] = {0, 0, 0};
    for (size_t i = 0; i < k; i++) {
        if (use && !use[i])
            continue;
        for (int c = 0; c < 3; c++) {
            if (!isfinite(s[3 * i + c]) || !isfinite(x[3 * i + c]))
                return -1;
            cs[c] += s[3 * i + c];
            cx[c] += x[3 * i + c];
        }
        m++;
    }
    if (m == 0)
        return -1;
    for (int c = 0; c < 3; c++) {
        cs[c] /= (double)m;
        cx[c] /= (double)m;
    }
    /* S[a][b] = sum s'_a x'_b; G = (sum |s'|^2 + sum |x'|^2) / 2 */
    double S[3][3] = {{0}}, G = 0.0;
    for (size_t i = 0; i < k; i++) {
        if (use && !use[i])
            continue;
        double sp[3], xp[3];
        for (int c = 0; c < 3; c++) {
            sp[c] = s[3 * i + c] - cs[c];
            xp[c] = x[3 * i + c] - cx[c];
            G += sp[c] * sp[c] + xp[c] * xp[c];
        }
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                S[a][b] += sp[a] * xp[b];
    }
    if (horn_rotation(S, 0.5 * G, R) != 0)
        return -1;
    for (int r = 0; r < 3; r++)
        tr[r] = cx[r] - (R[3 * r] * cs[0] + R[3 * r + 1] * cs[1] +
                         R[3 * r + 2] * cs[2]);
    for (int i = 0; i < 3; i++)
        if (!isfinite(tr[i]))
            return -1;
    return 0;
}

int ofm_gapfill_fit(const double *s, const double *x, const int *use,
                    size_t k, double R[9], double tr[3])
{
    size_t m = 0;
    for (size_t i = 0; i < k; i++)
        m += use[i] != 0;
    if (m < 3 || !spans_plane(s, use, k))
        return -1;
    return ofm_gapfill_fit_points(s, x, use, k, R, tr);
}

void ofm_gapfill_apply(const double R[9], const double tr[3], const double p[3],
                       double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2] +
                 tr[r];
}

void ofm_gapfill_apply_inverse(const double R[9], const double tr[3], const double p[3],
                               double out[3])
{
    double d[3] = {p[0] - tr[0], p[1] - tr[1], p[2] - tr[2]};
    for (int c = 0; c < 3; c++)
        out[c] = R[c] * d[0] + R[3 + c] * d[1] + R[6 + c] * d[2];
}

/* ---- trials ------------------------------------------------------------ */

static double *marker_rw(ofm_trial *t, const char *name)
{
    for (size_t i = 0; i < t->nmarkers; i++)
        if (strcmp(t->names[i], name) == 0)
            return t->xyz + i * t->nframes * 3;
    return NULL;
}

static int visible(const double *m, size_t f)
{
    return !isnan(m[3 * f]) && !isnan(m[3 * f + 1]) && !isnan(m[3 * f + 2]);
}

/* A sample the shape may be built from (an infinite one is not missing,
 * so it is never overwritten, but it is no evidence either). */
static int usable(const double *m, size_t f)
{
    return isfinite(m[3 * f]) && isfinite(m[3 * f + 1]) &&
           isfinite(m[3 * f + 2]);
}

long ofm_gapfill_shape(const ofm_trial *t, const char *const *names,
                       size_t n, double *shape)
{
    if (!t || !names || !shape || n < 3 || n > OFM_GAPFILL_MAX_CLUSTER)
        return -1;
    const double *m[OFM_GAPFILL_MAX_CLUSTER];
    for (size_t i = 0; i < n; i++)
        if (!(m[i] = ofm_trial_marker(t, names[i])))
            return -1;
    double ref[3 * OFM_GAPFILL_MAX_CLUSTER], x[3 * OFM_GAPFILL_MAX_CLUSTER];
    int use[OFM_GAPFILL_MAX_CLUSTER];
    for (size_t i = 0; i < n; i++)
        use[i] = 1;
    long nfull = 0;
    size_t first = 0;
    for (size_t f = 0; f < t->nframes; f++) {
        int all = 1;
        for (size_t i = 0; i < n && all; i++)
            all = usable(m[i], f);
        if (all && nfull++ == 0)
            first = f;
    }
    if (nfull == 0)
        return 0;
    for (size_t i = 0; i < n; i++)
        memcpy(ref + 3 * i, m[i] + 3 * first, 3 * sizeof(double));
    /* Generalised Procrustes, two passes: align every complete frame to the
     * current reference, average, repeat with the average. */
    for (int pass = 0; pass < 2; pass++) {
        double acc[3 * OFM_GAPFILL_MAX_CLUSTER] = {0};
        long used = 0;
        for (size_t f = first; f < t->nframes; f++) {
            int all = 1;
            for (size_t i = 0; i < n && all; i++)
                all = usable(m[i], f);
            if (!all)
                continue;
            for (size_t i = 0; i < n; i++)
                memcpy(x + 3 * i, m[i] + 3 * f, 3 * sizeof(double));
            double R[9], tr[3];
            /* fit ref -> x, then bring x into ref's frame */
            if (ofm_gapfill_fit(ref, x, use, n, R, tr) != 0)
                continue;
            for (size_t i = 0; i < n; i++) {
                double p[3];
                ofm_gapfill_apply_inverse(R, tr, x + 3 * i, p);
                for (int c = 0; c < 3; c++)
                    acc[3 * i + c] += p[c];
            }
            used++;
        }
        if (used == 0)
            return 0;
        for (size_t i = 0; i < 3 * n; i++)
            ref[i] = acc[i] / (double)used;
    }
    /* centre it: the fit does not care, but a centred shape reads better */
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += ref[3 * i + k] / (double)n;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            shape[3 * i + k] = ref[3 * i + k] - c[k];
    return nfull;
}

/* One cluster being filled. miss[i * nf + f] marks the samples missing in
 * the ORIGINAL data: fits read only those that were visible, so a sample
 * filled for one marker never feeds the fill of another. */
typedef struct cluster {
    double *m[OFM_GAPFILL_MAX_CLUSTER];
    size_t n, nf;
    const unsigned char *miss;
    const double *shape;
} cluster;

static int seen(const cluster *k, size_t i, size_t f)
{
    return !k->miss[i * k->nf + f];
}

/* Fit of the shape to the markers seen in frame f, except `skip` and
 * except those not seen in frame `also` (when also != (size_t)-1). */
static int fit_frame(const cluster *k, size_t f, size_t skip, size_t also,
                     double R[9], double tr[3])
{
    double x[3 * OFM_GAPFILL_MAX_CLUSTER];
    int use[OFM_GAPFILL_MAX_CLUSTER];
    for (size_t i = 0; i < k->n; i++) {
        use[i] = i != skip && seen(k, i, f) &&
                 (also == (size_t)-1 || seen(k, i, also));
        memcpy(x + 3 * i, k->m[i] + 3 * f, 3 * sizeof(double));
    }
    return ofm_gapfill_fit(k->shape, x, use, k->n, R, tr);
}

/* Offset of marker i from the fitted shape in edge frame e (cluster
 * coordinates), fitting with the markers also seen in gap frame g. */
static int edge_offset(const cluster *k, size_t i, size_t e, size_t g,
                       double d[3])
{
    double R[9], tr[3], p[3];
    if (fit_frame(k, e, i, g, R, tr) != 0)
        return -1;
    ofm_gapfill_apply_inverse(R, tr, k->m[i] + 3 * e, p);
    for (int c = 0; c < 3; c++)
        d[c] = p[c] - k->shape[3 * i + c];
    return isfinite(d[0]) && isfinite(d[1]) && isfinite(d[2]) ? 0 : -1;
}

/* Fill marker i's gap [g0, g1] (inclusive); returns samples filled. */
static long fill_gap(const cluster *k, size_t i, size_t g0, size_t g1,
                     int flags)
{
    double db[3] = {0, 0, 0}, da[3] = {0, 0, 0};
    if (flags & OFM_GAPFILL_EDGES) {
        int hb = g0 > 0 && edge_offset(k, i, g0 - 1, g0, db) == 0;
        int ha = g1 + 1 < k->nf && edge_offset(k, i, g1 + 1, g1, da) == 0;
        if (hb && !ha)
            memcpy(da, db, sizeof da);
        if (ha && !hb)
            memcpy(db, da, sizeof db);
    }
    long filled = 0;
    for (size_t f = g0; f <= g1; f++) {
        double R[9], tr[3], p[3], out[3];
        if (fit_frame(k, f, i, (size_t)-1, R, tr) != 0)
            continue;
        /* w runs from the frame before the gap (0) to the one after (1) */
        double w = (double)(f - g0 + 1) / (double)(g1 - g0 + 2);
        for (int c = 0; c < 3; c++)
            p[c] = k->shape[3 * i + c] + (1.0 - w) * db[c] + w * da[c];
        ofm_gapfill_apply(R, tr, p, out);
        if (!isfinite(out[0]) || !isfinite(out[1]) || !isfinite(out[2]))
            continue;
        memcpy(k->m[i] + 3 * f, out, sizeof out);
        filled++;
    }
    return filled;
}

long ofm_gapfill_cluster(ofm_trial *t, const char *const *names, size_t n,
                         const double *shape, int flags, ofm_error *err)
{
    if (!t || !names || n < 4 || n > OFM_GAPFILL_MAX_CLUSTER ||
        !(flags & OFM_GAPFILL_RIGID))
        return ofm_error_set(err, OFM_EUSAGE,
                             "gap fill: needs a cluster of 4 to %d markers "
                             "and the rigid mode",
                             OFM_GAPFILL_MAX_CLUSTER),
               -1L;
    double *m[OFM_GAPFILL_MAX_CLUSTER];
    for (size_t i = 0; i < n; i++)
        if (!(m[i] = marker_rw(t, names[i])))
            return ofm_error_set(err, OFM_EMODEL,
                                 "gap fill: marker %s is not in the trial",
                                 names[i]),
                   -1L;
    double own[3 * OFM_GAPFILL_MAX_CLUSTER];
    if (!shape) {
        if (ofm_gapfill_shape(t, names, n, own) <= 0)
            return 0; /* no complete frame: nothing to fit */
        shape = own;
    }
    cluster k;
    memset(&k, 0, sizeof k);
    memcpy(k.m, m, n * sizeof m[0]);
    k.n = n;
    k.nf = t->nframes;
    k.shape = shape;
    unsigned char *miss = calloc(k.nf ? k.nf * n : 1, 1);
    if (!miss)
        return ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory"), -1L;
    for (size_t i = 0; i < n; i++)
        for (size_t f = 0; f < k.nf; f++)
            miss[i * k.nf + f] = !visible(m[i], f);
    k.miss = miss;
    long filled = 0;
    for (size_t i = 0; i < n; i++) {
        size_t f = 0;
        while (f < k.nf) {
            if (!miss[i * k.nf + f]) {
                f++;
                continue;
            }
            size_t g1 = f;
            while (g1 + 1 < k.nf && miss[i * k.nf + g1 + 1])
                g1++;
            filled += fill_gap(&k, i, f, g1, flags);
            f = g1 + 1;
        }
    }
    free(miss);
    return filled;
}

/* ---- the OFM clusters --------------------------------------------------- */

static const char *const clusters[3][5] = {
    {"ANK", "HFB", "TUB", "SHN", "MMA"},
    {"HEE", "LCA", "STL", "CPG", "PCA"},
    {"P1M", "D5M", "TOE", "P5M", "D1M"},
};

long ofm_gapfill_trial(ofm_trial *t, const ofm_trial *ref, int flags,
                       ofm_error *err)
{
    static const char sides[2] = {'L', 'R'};
    long total = 0;
    for (int side = 0; side < 2; side++) {
        for (size_t c = 0; c < 3; c++) {
            char buf[OFM_GAPFILL_MAX_CLUSTER][8];
            const char *names[OFM_GAPFILL_MAX_CLUSTER];
            size_t n = 0;
            for (size_t j = 0; j < 5; j++) {
                buf[n][0] = sides[side];
                strcpy(buf[n] + 1, clusters[c][j]);
                /* a member must be in t, and in ref when ref gives the
                 * shape */
                if (!ofm_trial_marker(t, buf[n]) ||
                    (ref && !ofm_trial_marker(ref, buf[n])))
                    continue;
                names[n] = buf[n];
                n++;
            }
            if (n < 4)
                continue;
            double shape[3 * OFM_GAPFILL_MAX_CLUSTER];
            const double *sp = NULL;
            if (ref && ofm_gapfill_shape(ref, names, n, shape) > 0)
                sp = shape;
            long k = ofm_gapfill_cluster(t, names, n, sp, flags, err);
            if (k < 0)
                return -1;
            total += k;
        }
    }
    return total;
}

ofm_trial *ofm_gapfill_copy(const ofm_trial *t, const ofm_trial *ref,
                            int flags, ofm_error *err)
{
    ofm_trial *c = ofm_gapfill_dup(t, err);
    if (c && ofm_gapfill_trial(c, ref, flags, err) < 0) {
        ofm_trial_free(c);
        return NULL;
    }
    return c;
}

ofm_trial *ofm_gapfill_dup(const ofm_trial *t, ofm_error *err)
{
    if (!t)
        return ofm_error_set(err, OFM_EUSAGE, "gap fill: no trial"),
               (ofm_trial *)NULL;
    ofm_trial *c = ofm_trial_new(t->nframes, t->rate, t->first_frame);
    if (!c)
        return ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory"),
               (ofm_trial *)NULL;
    if (t->source) {
        size_t len = strlen(t->source) + 1;
        if (!(c->source = malloc(len))) {
            ofm_trial_free(c);
            return ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory"),
                   (ofm_trial *)NULL;
        }
        memcpy(c->source, t->source, len);
    }
    for (size_t i = 0; i < t->nmarkers; i++) {
        double *m = ofm_trial_add_marker(c, t->names[i], err);
        if (!m) {
            ofm_trial_free(c);
            return NULL;
        }
        memcpy(m, t->xyz + i * t->nframes * 3,
               t->nframes * 3 * sizeof(double));
    }
    return c;
}
