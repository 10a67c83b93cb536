/*
 * test_replace4.c — REPLACE4 on synthetic clusters: a rigid cluster comes
 * out unchanged (every prediction is exact), a gap is filled with the exact
 * position, a marker whose prediction cannot be made is kept, and the
 * smoothing is the mean of marker and prediction.
 */
#include "testutil.h"

#include "geom/geom.h"
#include "model/replace4.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { N = 120 };

static const double shape[4][3] = {
    {0, 0, 0}, {80, 5, 3}, {60, 40, -10}, {10, 35, 8}};

/* Cluster moved rigidly: rotation about a turning axis plus translation. */
static void rigid(double *p[4])
{
    for (size_t i = 0; i < N; i++) {
        double t = (double)i / N;
        double u[3] = {sin(3 * t), cos(2 * t), 0.5};
        v3_unit(u, u);
        for (int k = 0; k < 4; k++) {
            double r[3];
            geom_rotate_vec(r, shape[k], u, 170 * t);
            p[k][3 * i] = r[0] + 500 * t;
            p[k][3 * i + 1] = r[1] - 40 * t;
            p[k][3 * i + 2] = r[2] + 30 * sin(5 * t);
        }
    }
}

int main(void)
{
    double *p[4], *orig[4];
    for (int k = 0; k < 4; k++) {
        p[k] = malloc(N * 3 * sizeof(double));
        orig[k] = malloc(N * 3 * sizeof(double));
    }
    rigid(orig);
    for (int k = 0; k < 4; k++)
        memcpy(p[k], orig[k], N * 3 * sizeof(double));
    /* a gap in marker 2, frames 30..49 */
    for (size_t i = 30; i < 50; i++)
        p[2][3 * i] = p[2][3 * i + 1] = p[2][3 * i + 2] = NAN;
    double local[4][3];
    CHECK(ofm_replace4(p, N, local, NULL) == 0);
    double worst = 0;
    for (int k = 0; k < 4; k++)
        for (size_t i = 0; i < N * 3; i++)
            worst = fmax(worst, fabs(p[k][i] - orig[k][i]));
    CHECK_MSG(worst < 1e-9, "rigid cluster changed by %g", worst);
    /* local position of marker 0 in [p3, p2 - p3, p3 - p4]: its distance to
     * the sub-frame origin (marker 2) is the shape's */
    double d[3];
    v3_sub(d, shape[0], shape[2]);
    CHECK_NEAR(v3_norm(local[0]), v3_norm(d), 1e-9);

    /* two markers missing in one frame: no prediction of either there, and
     * the others cannot be predicted either (every sub-frame needs both) */
    rigid(p);
    for (int k = 0; k < 2; k++)
        p[k][3 * 7] = p[k][3 * 7 + 1] = p[k][3 * 7 + 2] = NAN;
    CHECK(ofm_replace4(p, N, NULL, NULL) == 0);
    CHECK(isnan(p[0][21]) && isnan(p[1][21]));
    CHECK_NEAR(p[2][21], orig[2][21], 1e-9); /* kept as it was */

    /* smoothing: a displaced marker moves halfway back to its prediction */
    rigid(p);
    p[1][3 * 60] += 2.0; /* 2 mm off in one frame */
    CHECK(ofm_replace4(p, N, NULL, NULL) == 0);
    CHECK_MSG(fabs(p[1][3 * 60] - orig[1][3 * 60] - 1.0) < 0.05,
              "displaced marker after REPLACE4: %+.4f mm",
              p[1][3 * 60] - orig[1][3 * 60]);
    for (int k = 0; k < 4; k++) {
        free(p[k]);
        free(orig[k]);
    }
    return test_finish();
}
