/*
 * test_geom.c — vectors, BodyBuilder frames, projections, Cardan/Grood-
 * Suntay angles and the chord function, against properties computed
 * independently (hand-made rotation matrices, distances, orthogonality).
 */
#include "testutil.h"

#include "geom/geom.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static double det3(const geom_frame *f)
{
    double c[3];
    v3_cross(c, f->ax[0], f->ax[1]);
    return v3_dot(c, f->ax[2]);
}

/* R_axis(deg) as a 3x3 matrix (columns = rotated basis). */
static void rot(double m[3][3], int axis, double deg)
{
    double c = cos(deg * GEOM_RAD), s = sin(deg * GEOM_RAD);
    memset(m, 0, 9 * sizeof(double));
    int i = (axis + 1) % 3, j = (axis + 2) % 3;
    m[axis][axis] = 1;
    m[i][i] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m[j][j] = c;
}

static void mul(double out[3][3], double a[3][3], double b[3][3])
{
    double r[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            r[i][j] = 0;
            for (int k = 0; k < 3; k++)
                r[i][j] += a[i][k] * b[k][j];
        }
    memcpy(out, r, sizeof r);
}

static void test_frames(void)
{
    static const char *const orders[] = {"xyz", "yzx", "zxy", "zyx", "yxz", "xzy"};
    double o[3] = {1, 2, 3}, a[3] = {0.3, -1.2, 0.7}, b[3] = {1.1, 0.4, -0.2};
    for (size_t k = 0; k < 6; k++) {
        geom_frame f;
        CHECK(geom_frame_build(&f, o, a, b, orders[k]) == 0);
        int i1 = orders[k][0] - 'x', i2 = orders[k][1] - 'x';
        double ua[3], t[3], u2[3];
        v3_unit(ua, a);
        v3_cross(t, b, ua);
        v3_unit(u2, t);
        for (int c = 0; c < 3; c++) {
            CHECK_NEAR(f.ax[i1][c], ua[c], 1e-12);   /* first axis along a */
            CHECK_NEAR(f.ax[i2][c], u2[c], 1e-12);   /* second along b x a */
        }
        CHECK_NEAR(det3(&f), 1.0, 1e-12);            /* right-handed */
        double p[3] = {-4, 5, 0.5}, l[3], q[3];
        geom_to_local(l, &f, p);
        geom_to_global(q, &f, l);
        for (int c = 0; c < 3; c++)
            CHECK_NEAR(q[c], p[c], 1e-12);
    }
    /* the BodyBuilder lab frame [0, +Y, +Z, xyz]: x = +Y, y = -X, z = +Z */
    geom_frame lab;
    double zero[3] = {0, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    geom_frame_build(&lab, zero, ey, ez, "xyz");
    CHECK_NEAR(lab.ax[1][0], -1, 1e-15);
    CHECK_NEAR(lab.ax[2][2], 1, 1e-15);
    /* degenerate and missing input */
    geom_frame f;
    CHECK(geom_frame_build(&f, o, a, a, "xyz") != 0);
    CHECK(geom_frame_isnan(&f));
    double n[3] = {NAN, 0, 0};
    CHECK(geom_frame_build(&f, o, n, b, "zxy") != 0);
    CHECK(geom_frame_build(&f, o, a, b, "xxy") != 0);
    /* ROT: turning about z by 90 deg maps x onto the old y */
    geom_frame_build(&f, zero, (double[3]){1, 0, 0}, (double[3]){0, 0, 1}, "xyz");
    geom_frame_rotate(&f, 2, 90);
    CHECK_NEAR(f.ax[0][1], 1, 1e-15);
    CHECK_NEAR(f.ax[1][0], -1, 1e-15);
}

static void test_projections(void)
{
    double a[3] = {0, 0, 5}, b[3] = {1, 0, 5}, c[3] = {0, 1, 5};
    double p[3] = {3, -2, 9}, q[3];
    geom_project_plane(q, p, a, b, c);
    CHECK_NEAR(q[0], 3, 1e-12);
    CHECK_NEAR(q[1], -2, 1e-12);
    CHECK_NEAR(q[2], 5, 1e-12);
    geom_project_line(q, p, a, b);
    CHECK_NEAR(q[0], 3, 1e-12);
    CHECK_NEAR(q[1], 0, 1e-12);
    CHECK_NEAR(q[2], 5, 1e-12);
    double n[3] = {NAN, 0, 0};
    geom_project_plane(q, n, a, b, c);
    CHECK(v3_isnan(q));
}

static void test_angles(void)
{
    static const char *const seqs[] = {"yxz", "xyz", "zxy", "zyx", "xzy", "yzx"};
    double ang[3] = {23.5, -41.2, 117.3};
    for (size_t k = 0; k < 6; k++) {
        double m[3][3], r1[3][3], r2[3][3], r3[3][3], out[3];
        rot(r1, seqs[k][0] - 'x', ang[0]);
        rot(r2, seqs[k][1] - 'x', ang[1]);
        rot(r3, seqs[k][2] - 'x', ang[2]);
        mul(m, r1, r2);
        mul(m, m, r3);
        CHECK(geom_cardan(out, m, seqs[k]) == 0);
        for (int i = 0; i < 3; i++)
            CHECK_NEAR(out[i], ang[i], 1e-9);
    }
    /* relative orientation: C = P * R_y(a) R_x(b) R_z(c) in lab axes */
    geom_frame p, c;
    double zero[3] = {0, 0, 0};
    geom_frame_build(&p, zero, (double[3]){0.2, 0.9, 0.1}, (double[3]){0, 0, 1},
                     "zxy");
    double r1[3][3], r2[3][3], r3[3][3], m[3][3];
    rot(r1, 1, 12);
    rot(r2, 0, -7);
    rot(r3, 2, 33);
    mul(m, r1, r2);
    mul(m, m, r3);
    c.o[0] = c.o[1] = c.o[2] = 0;
    for (int j = 0; j < 3; j++)       /* child axis j = sum_i m[i][j] p_i */
        for (int x = 0; x < 3; x++)
            c.ax[j][x] = m[0][j] * p.ax[0][x] + m[1][j] * p.ax[1][x] +
                         m[2][j] * p.ax[2][x];
    double out[3];
    geom_bb_angles(out, &p, &c);
    CHECK_NEAR(out[0], 12, 1e-9);
    CHECK_NEAR(out[1], -7, 1e-9);
    CHECK_NEAR(out[2], 33, 1e-9);
    /* Grood-Suntay with flexion about parent y, rotation about child z is
     * the same yxz sequence */
    geom_grood_suntay(out, &p, &c, 1, 2);
    CHECK_NEAR(out[0], 12, 1e-9);
    CHECK_NEAR(out[1], -7, 1e-9);
    CHECK_NEAR(out[2], 33, 1e-9);
    CHECK_NEAR(geom_unwrap_deg(-179, 179), 181, 1e-12);
    CHECK_NEAR(geom_unwrap_deg(10, 725), 730, 1e-12);
}

static void test_chord(void)
{
    double m[3] = {10, -40, 500}, j[3] = {30, 60, 900}, w[3] = {90, -70, 620};
    double x[3], d1[3], d2[3];
    geom_chord(x, 55, m, j, w);
    CHECK_NEAR(v3_dist(x, m), 55, 1e-9);                /* offset */
    v3_sub(d1, x, m);
    v3_sub(d2, j, x);
    CHECK_NEAR(v3_dot(d1, d2), 0, 1e-7);                /* right angle at x */
    double n[3];
    geom_plane_normal(n, m, j, w);
    v3_sub(d1, x, m);
    CHECK_NEAR(v3_dot(d1, n), 0, 1e-9);                 /* in the plane */
    /* on the side of line m-j away from the wand */
    double u[3], pw[3], px[3];
    v3_sub(u, j, m);
    v3_unit(u, u);
    v3_sub(pw, w, m);
    v3_axpy(pw, pw, -v3_dot(pw, u), u);
    v3_sub(px, x, m);
    v3_axpy(px, px, -v3_dot(px, u), u);
    CHECK(v3_dot(pw, px) < 0);
    geom_chord(x, 1e6, m, j, w);                        /* impossible */
    CHECK(v3_isnan(x));
}

/* An order parsed once builds the same frames, bit for bit, as the string
 * does; a bad order gives an all-NaN frame and -1 both ways. */
static void test_parsed_order(void)
{
    const char *orders[] = {"xyz", "yzx", "zxy", "xzy", "zyx", "yxz",
                            "xxy", "xy", "abc", "xyzz"};
    const double o[3] = {1, 2, 3}, a[3] = {0.3, -1.2, 0.7}, b[3] = {2.1, 0.4, -0.9};
    for (size_t k = 0; k < sizeof orders / sizeof orders[0]; k++) {
        geom_frame f1, f2;
        geom_order ord = geom_order_parse(orders[k]);
        int r1 = geom_frame_build(&f1, o, a, b, orders[k]);
        int r2 = geom_frame_build_ord(&f2, o, a, b, &ord);
        CHECK(r1 == r2);
        CHECK((r1 == 0) == (k < 6));
        CHECK(ord.ok == (k < 6));
        CHECK(memcmp(&f1, &f2, sizeof f1) == 0);
    }
    geom_order zxy = geom_order_parse("zxy");
    CHECK(zxy.idx[0] == 2 && zxy.idx[1] == 0 && zxy.idx[2] == 1);
}

/* geom_bb_angles_n gives geom_bb_angles' bits for every pair, with a
 * fixed parent (step 0) or one per frame, over more frames than one chunk,
 * NaN frames included. */
static void test_angles_batch(void)
{
    enum { N = 150 };
    static geom_frame p[N], c[N];
    static double got[N][3], got0[N][3];
    unsigned seed = 12345u;
    for (int i = 0; i < N; i++) {
        double v[4][3];
        for (int k = 0; k < 4; k++)
            for (int x = 0; x < 3; x++) {
                seed = seed * 1103515245u + 12345u;
                v[k][x] = (double)(seed >> 8) / 65536.0 - 128.0;
            }
        geom_frame_build(&p[i], v[0], v[1], v[2], "yzx");
        geom_frame_build(&c[i], v[0], v[2], v[3], "zxy");
        if (i % 37 == 5)
            geom_frame_nan(&c[i]);
    }
    geom_bb_angles_n(got, p, 1, c, 1, N);
    geom_bb_angles_n(got0, p, 0, c, 1, N);
    int bad = 0;
    for (int i = 0; i < N; i++) {
        double want[3], want0[3];
        geom_bb_angles(want, &p[i], &c[i]);
        geom_bb_angles(want0, &p[0], &c[i]);
        bad += memcmp(want, got[i], sizeof want) != 0 || memcmp(want0, got0[i], sizeof want0) != 0;
    }
    CHECK_MSG(bad == 0, "geom_bb_angles_n differs from geom_bb_angles in %d of %d frames", bad, N);
    CHECK(isnan(got[5][0]) && !isnan(got[6][0]));
}

int main(void)
{
    test_angles_batch();
    test_frames();
    test_parsed_order();
    test_projections();
    test_angles();
    test_chord();
    return test_finish();
}
