/*
 * geom.c — vectors, frames, projections and angle decompositions
 * (see geom.h).
 */
#include "geom/geom.h"
#include "util/detmath.h"

#include <math.h>
#include <string.h>

/* ---- projections ------------------------------------------------------ */

void geom_plane_normal(double out[3], const double a[3], const double b[3],
                       const double c[3])
{
    double u[3], v[3], n[3];
    v3_sub(u, b, a);
    v3_sub(v, c, a);
    v3_cross(n, u, v);
    v3_unit(out, n);
}

void geom_project_plane(double out[3], const double p[3], const double a[3],
                        const double b[3], const double c[3])
{
    double n[3], d[3];
    geom_plane_normal(n, a, b, c);
    v3_sub(d, p, a);
    v3_axpy(out, p, -v3_dot(d, n), n);
}

void geom_project_line(double out[3], const double p[3], const double a[3],
                       const double b[3])
{
    double u[3], d[3];
    v3_sub(u, b, a);
    v3_unit(u, u);
    v3_sub(d, p, a);
    v3_axpy(out, a, v3_dot(d, u), u);
}

/* ---- frames ----------------------------------------------------------- */

void geom_frame_nan(geom_frame *f)
{
    v3_nan(f->o);
    v3_nan(f->ax[0]);
    v3_nan(f->ax[1]);
    v3_nan(f->ax[2]);
}

int geom_frame_isnan(const geom_frame *f)
{
    /* the sum of the twelve numbers is NaN whenever one of them is (and
     * also for +inf and -inf together), so a number sum is the answer "no"
     * with one test instead of twelve */
    const double *v = f->o;
    double sum = 0;
    for (int i = 0; i < 3; i++)
        sum += v[i] + f->ax[0][i] + f->ax[1][i] + f->ax[2][i];
    if (!isnan(sum))
        return 0;
    return v3_isnan(f->o) || v3_isnan(f->ax[0]) || v3_isnan(f->ax[1]) ||
           v3_isnan(f->ax[2]);
}

static int axis_index(char c)
{
    return (c >= 'x' && c <= 'z') ? c - 'x' : -1;
}

/* Parse a three-letter sequence of distinct axes; returns 0 or -1. */
static int parse_seq(const char *s, int idx[3])
{
    if (!s || strlen(s) != 3)
        return -1;
    for (int i = 0; i < 3; i++)
        if ((idx[i] = axis_index(s[i])) < 0)
            return -1;
    if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2])
        return -1;
    return 0;
}

/* +1 when (i, j, k) is a cyclic permutation of (x, y, z). */
static int parity(const int idx[3])
{
    int d = idx[1] - idx[0]; /* (d + 3) % 3 == 1, without the division */
    return d == 1 || d == -2 ? 1 : -1;
}

geom_order geom_order_parse(const char *order)
{
    geom_order r;
    r.ok = parse_seq(order, r.idx) == 0;
    return r;
}

/* geom_frame_build_ord in three steps, shared with geom_frames_build_n so
 * that a chunk of frames takes each step in one loop. First: e1 =
 * v3_unit(a) from its norm n1 (NaN when n1 is 0 or NaN), and t = b x e1,
 * whose norm is the second step's. */
static inline void frame_first_axis(double e1[3], double t[3], const double a[3],
                                    const double b[3], double n1)
{
    if (!(n1 > 0))
        v3_nan(e1);
    else
        v3_scale(e1, a, 1.0 / n1);
    v3_cross(t, b, e1);
}

/* Last: e2 = v3_unit(t) from its norm n2, e3, and f from the three axes
 * in the order's places; 0, or -1 with f all NaN. */
static inline int frame_finish(geom_frame *f, const double o[3], const double e1[3],
                               const double t[3], double n1, double n2, const int idx[3],
                               int cyclic)
{
    double e2[3], e3[3];
    if (!(n2 > 0))
        v3_nan(e2);
    else
        v3_scale(e2, t, 1.0 / n2);
    /* right-handed: third = first x second for a cyclic order, else
     * second x first */
    if (cyclic)
        v3_cross(e3, e1, e2);
    else
        v3_cross(e3, e2, e1);
    v3_copy(f->o, o);
    v3_copy(f->ax[idx[0]], e1);
    v3_copy(f->ax[idx[1]], e2);
    v3_copy(f->ax[idx[2]], e3);
    /* both norms finite and positive: a and t were finite, so are the
     * three axes, and only the origin can hold a NaN; otherwise the
     * twelve numbers are looked at */
    int axes_finite = n1 > 0 && n1 < INFINITY && n2 > 0 && n2 < INFINITY;
    if (axes_finite ? v3_isnan(o) : geom_frame_isnan(f)) {
        geom_frame_nan(f);
        return -1;
    }
    return 0;
}

int geom_frame_build_ord(geom_frame *f, const double o[3], const double a[3],
                         const double b[3], const geom_order *ord)
{
    if (!ord->ok) {
        geom_frame_nan(f);
        return -1;
    }
    double e1[3], t[3], n1 = v3_norm(a);
    frame_first_axis(e1, t, a, b, n1);
    return frame_finish(f, o, e1, t, n1, v3_norm(t), ord->idx, parity(ord->idx) > 0);
}

void geom_frames_build_n(geom_frame *f, unsigned char *ok, const double *o,
                         const double *a, const double *b, size_t n,
                         const geom_order *ord)
{
    enum { CHUNK = 64 };
    if (!ord->ok) {
        for (size_t i = 0; i < n; i++) {
            geom_frame_nan(&f[i]);
            if (ok)
                ok[i] = 0;
        }
        return;
    }
    const int cyclic = parity(ord->idx) > 0;
    for (size_t i0 = 0; i0 < n; i0 += CHUNK) {
        size_t m = n - i0 < CHUNK ? n - i0 : CHUNK;
        double n1[CHUNK], n2[CHUNK], e1[CHUNK][3], t[CHUNK][3];
        const double *aa = a + 3 * i0, *bb = b + 3 * i0, *oo = o + 3 * i0;
        /* each step over the chunk */
        for (size_t j = 0; j < m; j++)
            n1[j] = v3_norm(aa + 3 * j);
        for (size_t j = 0; j < m; j++)
            frame_first_axis(e1[j], t[j], aa + 3 * j, bb + 3 * j, n1[j]);
        for (size_t j = 0; j < m; j++)
            n2[j] = v3_norm(t[j]);
        for (size_t j = 0; j < m; j++) {
            int rc = frame_finish(&f[i0 + j], oo + 3 * j, e1[j], t[j], n1[j], n2[j],
                                  ord->idx, cyclic);
            if (ok)
                ok[i0 + j] = rc == 0;
        }
    }
}

int geom_frame_build(geom_frame *f, const double o[3], const double a[3],
                     const double b[3], const char *order)
{
    geom_order ord = geom_order_parse(order);
    return geom_frame_build_ord(f, o, a, b, &ord);
}

void geom_to_local(double out[3], const geom_frame *f, const double p[3])
{
    double d[3];
    v3_sub(d, p, f->o);
    double x = v3_dot(d, f->ax[0]);
    double y = v3_dot(d, f->ax[1]);
    double z = v3_dot(d, f->ax[2]);
    v3_set(out, x, y, z);
}

void geom_to_global(double out[3], const geom_frame *f, const double l[3])
{
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = f->o[i] + l[0] * f->ax[0][i] + l[1] * f->ax[1][i] +
               l[2] * f->ax[2][i];
    v3_copy(out, r);
}

/* geom_rotate_vec with c = cos, s = sin of the angle. */
static void rotate_vec_cs(double out[3], const double v[3], const double u[3],
                          double c, double s)
{
    /* Rodrigues: v cos + (u x v) sin + u (u.v)(1 - cos) */
    double uxv[3], r[3];
    double k = v3_dot(u, v) * (1 - c);
    v3_cross(uxv, u, v);
    for (int i = 0; i < 3; i++)
        r[i] = v[i] * c + uxv[i] * s + u[i] * k;
    v3_copy(out, r);
}

void geom_rotate_vec(double out[3], const double v[3], const double u[3],
                     double deg)
{
    rotate_vec_cs(out, v, u, dm_cos(deg * GEOM_RAD), dm_sin(deg * GEOM_RAD));
}

geom_turn geom_turn_of(double deg)
{
    geom_turn t = {dm_cos(deg * GEOM_RAD), dm_sin(deg * GEOM_RAD)};
    return t;
}

void geom_frame_turn(geom_frame *f, int axis, const geom_turn *t)
{
    double u[3];
    v3_copy(u, f->ax[axis]);
    for (int i = 0; i < 3; i++)
        if (i != axis)
            rotate_vec_cs(f->ax[i], f->ax[i], u, t->c, t->s);
}

void geom_frame_rotate(geom_frame *f, int axis, double deg)
{
    geom_turn t = geom_turn_of(deg);
    geom_frame_turn(f, axis, &t);
}

/* ---- angles ----------------------------------------------------------- */

void geom_relative(double m[3][3], const geom_frame *p, const geom_frame *c)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[i][j] = v3_dot(p->ax[i], c->ax[j]);
}

/* The middle angle's sine, s M[i][k] (s = parity(idx)), with rounding
 * just outside [-1, 1] clamped so a valid frame never gives NaN. */
static inline double cardan_sine(const double m[3][3], const int idx[3], double s)
{
    double sb = s * m[idx[0]][idx[2]];
    if (sb > 1)
        sb = 1;
    if (sb < -1)
        sb = -1;
    return sb;
}

/* The arguments of the first and third angles' arcus tangents, from the
 * entries M[j][k], M[k][k], M[i][j], M[i][i]: yx = {y0, x0, y2, x2}. */
static inline void cardan_atan_args(const double m[3][3], const int idx[3], double s,
                                    double yx[4])
{
    int i = idx[0], j = idx[1], k = idx[2];
    yx[0] = -s * m[j][k];
    yx[1] = m[k][k];
    yx[2] = -s * m[i][j];
    yx[3] = m[i][i];
}

/* The three angles (degrees) from the arcsine of cardan_sine (b, radians)
 * and the two arcus tangents (a0, a2); NaN when M[i][k] (mik) is. */
static inline void cardan_angles(double out[3], double b, double a0, double a2, double mik)
{
    out[1] = b * GEOM_DEG;
    out[0] = a0 * GEOM_DEG;
    out[2] = a2 * GEOM_DEG;
    if (isnan(mik))
        v3_nan(out);
}

static inline void cardan_finish(double out[3], const double m[3][3], const int idx[3],
                                 double s, double b)
{
    double yx[4];
    cardan_atan_args(m, idx, s, yx);
    cardan_angles(out, b, dm_atan2(yx[0], yx[1]), dm_atan2(yx[2], yx[3]),
                  m[idx[0]][idx[2]]);
}

/* geom_cardan with the sequence parsed. */
static void cardan_idx(double out[3], const double m[3][3], const int idx[3])
{
    double s = parity(idx);
    cardan_finish(out, m, idx, s, dm_asin(cardan_sine(m, idx, s)));
}

int geom_cardan(double out[3], const double m[3][3], const char *seq)
{
    int idx[3];
    if (parse_seq(seq, idx) != 0) {
        v3_nan(out);
        return -1;
    }
    cardan_idx(out, m, idx);
    return 0;
}

/* BodyBuilder's sequence */
static const int YXZ[3] = {1, 0, 2};

void geom_bb_angles(double out[3], const geom_frame *p, const geom_frame *c)
{
    double m[3][3];
    geom_relative(m, p, c);
    cardan_idx(out, m, YXZ);
}

void geom_bb_angles_n(double (*out)[3], const geom_frame *p, size_t ps,
                      const geom_frame *c, size_t cs, size_t n)
{
    /* cardan_idx over a chunk of frames, every arcsine of the chunk at
     * once; of geom_relative's matrix only the five entries the angles
     * read are computed: M[i][k] first, for the sine, the rest after */
    enum { CH = 32 };
    const int i = YXZ[0], j = YXZ[1], k = YXZ[2];
    const double s = parity(YXZ);
    for (size_t i0 = 0; i0 < n; i0 += CH) {
        size_t len = n - i0 < CH ? n - i0 : CH;
        double mik[CH], b[CH], y0[CH], x0[CH], y2[CH], x2[CH];
        for (size_t f = 0; f < len; f++) {
            const geom_frame *pf = &p[(i0 + f) * ps], *cf = &c[(i0 + f) * cs];
            double m[3][3];
            m[i][k] = mik[f] = v3_dot(pf->ax[i], cf->ax[k]);
            b[f] = cardan_sine((const double(*)[3])m, YXZ, s);
        }
        dm_asin_n(b, b, len);
        for (size_t f = 0; f < len; f++) {
            const geom_frame *pf = &p[(i0 + f) * ps], *cf = &c[(i0 + f) * cs];
            double m[3][3], yx[4];
            m[i][k] = mik[f];
            m[j][k] = v3_dot(pf->ax[j], cf->ax[k]);
            m[k][k] = v3_dot(pf->ax[k], cf->ax[k]);
            m[i][j] = v3_dot(pf->ax[i], cf->ax[j]);
            m[i][i] = v3_dot(pf->ax[i], cf->ax[i]);
            cardan_atan_args((const double(*)[3])m, YXZ, s, yx);
            y0[f] = yx[0];
            x0[f] = yx[1];
            y2[f] = yx[2];
            x2[f] = yx[3];
        }
        /* every arcus tangent of the chunk at once, as the arcsines */
        dm_atan2_n(y0, y0, x0, len);
        dm_atan2_n(y2, y2, x2, len);
        for (size_t f = 0; f < len; f++)
            cardan_angles(out[i0 + f], b[f], y0[f], y2[f], mik[f]);
    }
}

void geom_grood_suntay(double out[3], const geom_frame *p,
                       const geom_frame *c, int fp, int rc)
{
    char seq[4];
    int fl = 3 - fp - rc;
    if (fp == rc || fp < 0 || fp > 2 || rc < 0 || rc > 2) {
        v3_nan(out);
        return;
    }
    seq[0] = (char)('x' + fp);
    seq[1] = (char)('x' + fl);
    seq[2] = (char)('x' + rc);
    seq[3] = 0;
    double m[3][3];
    geom_relative(m, p, c);
    geom_cardan(out, m, seq);
}

double geom_unwrap_deg(double a, double prev)
{
    if (isnan(a) || isnan(prev))
        return a;
    while (a - prev > 180)
        a -= 360;
    while (a - prev < -180)
        a += 360;
    return a;
}

/* ---- Plug-in Gait chord ----------------------------------------------- */

void geom_chord(double out[3], double delta, const double m[3],
                const double j[3], const double w[3])
{
    double mj[3], mw[3], n[3], u[3], v[3];
    v3_sub(mj, j, m);
    v3_sub(mw, w, m);
    double l = v3_norm(mj);
    v3_unit(u, mj);
    v3_cross(n, mw, mj);
    v3_unit(n, n);
    v3_cross(v, n, u); /* in-plane, perpendicular to m-j, away from w */
    double c = delta / l;
    if (!(c <= 1 && c >= -1)) {
        v3_nan(out);
        return;
    }
    double s = sqrt(1 - c * c);
    for (int i = 0; i < 3; i++)
        out[i] = m[i] + delta * (c * u[i] + s * v[i]);
}
