/*
 * test_v11_geometry.c — the v1.1 hindfoot-flat point (ofm_v11_flat_hfplantar)
 * on calcanei in many orientations, both feet, every heading: it is at HEE's
 * height, in the mid-sagittal plane (HEE, PCA, midCAL), in front of HEE,
 * and missing input gives NaN. Vicon's HindFootFlat (P5M's projection with
 * its height set to HEE's) agrees with it for a pitched but not rolled
 * calcaneus and leaves the mid-sagittal plane once the calcaneus rolls,
 * which is what the v1.1 change is for (paper 2.2.4).
 */
#include "geom/geom.h"
#include "model/v11.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>

/* rows of r: the calcaneus' forward, up and right axes in the lab */
static void frame(double r[3][3], double heading, double pitch, double roll)
{
    double h = heading * GEOM_RAD, p = pitch * GEOM_RAD, q = roll * GEOM_RAD;
    double f[3] = {cos(h) * cos(p), sin(h) * cos(p), sin(p)};
    double l0[3] = {-sin(h), cos(h), 0};              /* left, horizontal */
    double u0[3];
    v3_cross(u0, f, l0);                               /* up, tilted */
    /* roll about f */
    for (int i = 0; i < 3; i++) {
        double up = cos(q) * u0[i] + sin(q) * l0[i];
        double lt = cos(q) * l0[i] - sin(q) * u0[i];
        r[0][i] = f[i];
        r[1][i] = up;
        r[2][i] = -lt; /* right */
    }
}

static void place(double out[3], const double o[3], const double r[3][3], double x, double y,
                  double z)
{
    for (int i = 0; i < 3; i++)
        out[i] = o[i] + x * r[0][i] + y * r[1][i] + z * r[2][i];
}

int main(void)
{
    int n = 0;
    for (int side = 0; side < 2; side++)
        for (double heading = -180; heading < 180; heading += 45)
            for (double pitch = -20; pitch <= 20; pitch += 10)
                for (double roll = -15; roll <= 15; roll += 7.5) {
                    double r[3][3], hee[3], pca[3], stl[3], lca[3], mid[3], p5m[3], out[3];
                    double o[3] = {350.0, -1200.0, 40.0}, s = side ? 1 : -1;
                    frame(r, heading, pitch, roll);
                    v3_copy(hee, o);
                    place(pca, o, r, -6, 42, 0);
                    place(stl, o, r, 44, 26, -27 * s);
                    place(lca, o, r, 44, 26, 27 * s);
                    place(p5m, o, r, 125, -3, 32 * s);
                    v3_mid(mid, stl, lca);
                    ofm_v11_flat_hfplantar(out, hee, pca, mid);
                    double d[3], nrm[3], fwd[3];
                    v3_sub(d, out, hee);
                    geom_plane_normal(nrm, hee, pca, mid);
                    v3_sub(fwd, mid, hee);
                    n++;
                    CHECK_MSG(fabs(out[2] - hee[2]) < 1e-9, "height %g", out[2] - hee[2]);
                    CHECK_MSG(fabs(v3_dot(d, nrm)) < 1e-9, "off the plane by %g",
                              v3_dot(d, nrm));
                    CHECK_MSG(v3_dot(d, fwd) > 0, "points backwards (h %g p %g r %g)",
                              heading, pitch, roll);
                    CHECK(v3_norm(d) > 0.5);
                    /* Vicon's HindFootFlat */
                    double v10[3], e[3];
                    geom_project_plane(v10, p5m, hee, pca, mid);
                    v10[2] = hee[2];
                    v3_sub(e, v10, hee);
                    v3_unit(e, e);
                    v3_unit(d, d);
                    double ang = acos(fmin(1.0, v3_dot(e, d))) / GEOM_RAD;
                    if (roll == 0)
                        CHECK_MSG(ang < 1e-6, "pitch only: %g deg apart", ang);
                    else if (pitch != 0)
                        CHECK_MSG(ang > 1e-3 && fabs(v3_dot(e, nrm)) > 1e-6,
                                  "rolled and pitched: Vicon's point stays in the plane");
                }
    double nanv[3] = {NAN, 0, 0}, a[3] = {0, 0, 0}, b[3] = {0, 0, 40}, out[3];
    ofm_v11_flat_hfplantar(out, a, b, nanv);
    CHECK(v3_isnan(out));
    ofm_v11_flat_hfplantar(out, a, a, a); /* degenerate */
    CHECK(v3_isnan(out));
    printf("%d calcaneus orientations\n", n);
    return test_finish();
}
