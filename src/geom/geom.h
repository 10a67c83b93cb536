/*
 * geom.h — 3-vectors, orthonormal frames and the BodyBuilder operations the
 * Oxford Foot Model is written in.
 *
 * Owns: nothing allocated; every function works on caller storage.
 *
 * Conventions
 *  - A vector is double[3]; NaN in any input makes the output NaN (missing
 *    data propagates, nothing stops).
 *  - A frame holds an origin and three unit axes stored as rows: ax[0] = x,
 *    ax[1] = y, ax[2] = z, always right-handed.
 *  - Angles in degrees at the interface.
 */
#ifndef OFM_GEOM_H
#define OFM_GEOM_H

#include <math.h>
#include <stddef.h>

typedef struct geom_frame {
    double o[3];
    double ax[3][3];   /* rows: unit x, y, z axes in lab coordinates */
} geom_frame;

#define GEOM_PI 3.14159265358979323846
#define GEOM_DEG (180.0 / GEOM_PI)
#define GEOM_RAD (GEOM_PI / 180.0)

/* ---- vectors (inline: they are the inner loop of everything) ------- */
static inline void v3_set(double out[3], double x, double y, double z)
{
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

static inline void v3_copy(double out[3], const double a[3])
{
    out[0] = a[0];
    out[1] = a[1];
    out[2] = a[2];
}

static inline void v3_nan(double out[3])
{
    out[0] = out[1] = out[2] = NAN;
}

static inline int v3_isnan(const double a[3])
{
    return isnan(a[0]) || isnan(a[1]) || isnan(a[2]);
}

static inline void v3_add(double out[3], const double a[3], const double b[3])
{
    out[0] = a[0] + b[0];
    out[1] = a[1] + b[1];
    out[2] = a[2] + b[2];
}

static inline void v3_sub(double out[3], const double a[3], const double b[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

static inline void v3_scale(double out[3], const double a[3], double s)
{
    out[0] = a[0] * s;
    out[1] = a[1] * s;
    out[2] = a[2] * s;
}

static inline void v3_axpy(double out[3], const double a[3], double s, const double b[3])
{
    out[0] = a[0] + s * b[0];
    out[1] = a[1] + s * b[1];
    out[2] = a[2] + s * b[2];
}

static inline void v3_mid(double out[3], const double a[3], const double b[3])
{
    out[0] = (a[0] + b[0]) / 2;
    out[1] = (a[1] + b[1]) / 2;
    out[2] = (a[2] + b[2]) / 2;
}

static inline double v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void v3_cross(double out[3], const double a[3], const double b[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

static inline double v3_norm(const double a[3])
{
    return sqrt(v3_dot(a, a));
}

static inline double v3_dist(const double a[3], const double b[3])
{
    double d[3];
    v3_sub(d, a, b);
    return v3_norm(d);
}

static inline void v3_unit(double out[3], const double a[3])
{
    double n = v3_norm(a);
    if (!(n > 0)) { /* zero or NaN */
        v3_nan(out);
        return;
    }
    v3_scale(out, a, 1.0 / n);
}

/* ---- projections ------------------------------------------------------ */
/* Unit normal of the plane through a, b, c: unit((b - a) x (c - a)). */
void geom_plane_normal(double out[3], const double a[3], const double b[3],
                       const double c[3]);
/* Orthogonal projection of p onto the plane through a, b, c
 * (BodyBuilder PROJN). */
void geom_project_plane(double out[3], const double p[3], const double a[3],
                        const double b[3], const double c[3]);
/* Orthogonal projection of p onto the line through a and b (PERP). */
void geom_project_line(double out[3], const double p[3], const double a[3],
                       const double b[3]);

/* ---- frames ----------------------------------------------------------- */
/* BodyBuilder segment [o, a, b, order]: order names the first, second and
 * third axis ("xyz", "zxy", "zyx", ...). First axis = unit(a); second =
 * unit(b x first); third completes a right-handed set. Returns 0, or -1
 * (frame all NaN) when the order is invalid or the lines are degenerate or
 * missing. */
int geom_frame_build(geom_frame *f, const double o[3], const double a[3],
                     const double b[3], const char *order);
/* The same with the order parsed once (geom_order_parse) for a loop over
 * frames: identical arithmetic, no string work per frame. */
typedef struct geom_order {
    int idx[3]; /* axis of the first, second and third line (0 = x) */
    int ok;     /* 0: not a three-letter order of distinct axes */
} geom_order;
geom_order geom_order_parse(const char *order);
int geom_frame_build_ord(geom_frame *f, const double o[3], const double a[3],
                         const double b[3], const geom_order *ord);
/* n frames at once: f[i] = geom_frame_build_ord(o + 3i, a + 3i, b + 3i),
 * ok[i] = 1 where it returns 0 (else f[i] is NaN; ok may be NULL). The same bits as n
 * calls; the square roots and divisions of neighbouring frames are taken
 * in one loop, so they overlap instead of waiting on each other. */
void geom_frames_build_n(geom_frame *f, unsigned char *ok, const double *o,
                         const double *a, const double *b, size_t n,
                         const geom_order *ord);
void geom_frame_nan(geom_frame *f);
int geom_frame_isnan(const geom_frame *f);
/* p / Seg: coordinates of lab point p in f. */
void geom_to_local(double out[3], const geom_frame *f, const double p[3]);
/* l * Seg: lab point of local coordinates l. */
void geom_to_global(double out[3], const geom_frame *f, const double l[3]);
/* ROT(Seg, axis i of Seg, deg): rotate the axes about the frame's own axis
 * (0 = x, 1 = y, 2 = z) by deg, right-hand rule; origin kept. */
void geom_frame_rotate(geom_frame *f, int axis, double deg);
/* The same with the angle's cosine and sine taken once (geom_turn_of)
 * for a loop over frames: the same bits as geom_frame_rotate. */
typedef struct geom_turn {
    double c, s; /* cos and sin of the angle */
} geom_turn;
geom_turn geom_turn_of(double deg);
void geom_frame_turn(geom_frame *f, int axis, const geom_turn *t);
/* Rotate vector v about unit axis u by deg (right-hand rule). */
void geom_rotate_vec(double out[3], const double v[3], const double u[3],
                     double deg);

/* ---- angles ----------------------------------------------------------- */
/* Rotation matrix M = P^T C of child c relative to parent p:
 * M[i][j] = p.ax[i] . c.ax[j]. */
void geom_relative(double m[3][3], const geom_frame *p, const geom_frame *c);
/* Cardan angles (deg) of M = R_i(a) R_j(b) R_k(c) for the sequence
 * "ijk" with three distinct axes (e.g. "yxz": about the parent's y, the
 * moved x, then the child's z). Returns -1 (NaN output) for a bad
 * sequence. */
int geom_cardan(double out[3], const double m[3][3], const char *seq);
/* BodyBuilder -<P, C, yxz> (the expression's minus included), in degrees:
 * M = P^T C = R_y(a) R_x(b) R_z(c), out = {a, b, c} with
 * a = atan2(M02, M22), b = asin(-M12), c = atan2(M10, M11); matches
 * Vicon's outputs to 1e-5 degrees. */
void geom_bb_angles(double out[3], const geom_frame *p, const geom_frame *c);
/* geom_bb_angles of n frame pairs, p[i * ps] and c[i * cs] (a step of 0:
 * the same frame for every i), into out[i]: the same bits as n calls,
 * with the arcsines of several frames evaluated side by side. */
void geom_bb_angles_n(double (*out)[3], const geom_frame *p, size_t ps,
                      const geom_frame *c, size_t cs, size_t n);
/* Grood-Suntay joint angles (deg) with flexion about the parent's axis
 * fp, rotation about the child's axis rc (0..2); the floating axis is
 * their cross product. out = {flexion, ab/adduction, rotation}. */
void geom_grood_suntay(double out[3], const geom_frame *p,
                       const geom_frame *c, int fp, int rc);
/* Shift a by multiples of 360 to be nearest prev (continuity). */
double geom_unwrap_deg(double a, double prev);

/* ---- Plug-in Gait chord ----------------------------------------------- */
/* Joint centre x at distance delta from marker m, in the plane (m, j, w),
 * with angle m-x-j = 90 degrees, on the side of line m-j away from the
 * wand w (Vicon's CHORD(delta, m, j, w)). */
void geom_chord(double out[3], double delta, const double m[3],
                const double j[3], const double w[3]);

#endif
