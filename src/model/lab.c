/*
 * lab.c — the laboratory frame from the walking direction (see lab.h).
 */
#include "model/lab.h"
#include "util/detmath.h"

#include <math.h>
#include <string.h>

void ofm_lab_init(ofm_lab_acc *a)
{
    memset(a, 0, sizeof *a);
}

/* Add the unit horizontal directions b - a of frames where both exist. */
static void add_dirs(double sum[3], size_t *k, const double *a,
                     const double *b, size_t n)
{
    for (size_t i = 0; a && b && i < n; i++) {
        double v[3];
        v3_sub(v, b + 3 * i, a + 3 * i);
        v[2] = 0;
        v3_unit(v, v);
        if (v3_isnan(v))
            continue;
        v3_add(sum, sum, v);
        (*k)++;
    }
}

void ofm_lab_accumulate(ofm_lab_acc *a, const ofm_pts *p)
{
    add_dirs(a->pel, &a->npel, ofm_pts_get(p, "PiGSACR"),
             ofm_pts_get(p, "PEL0"), p->nframes);
    for (int side = 0; side < 2; side++) {
        const double *hee = ofm_pts_side(p, side, "HEE");
        add_dirs(a->foot[side], &a->nfoot[side], hee,
                 ofm_pts_side(p, side, "TOE"), p->nframes);
        for (size_t i = 0; hee && i < p->nframes; i++) {
            if (v3_isnan(hee + 3 * i))
                continue;
            if (!a->nhee[side]++)
                v3_copy(a->hee_first[side], hee + 3 * i);
            v3_copy(a->hee_last[side], hee + 3 * i);
        }
    }
}

/* Mean direction of a sum of k unit vectors. */
static int mean_dir(const double sum[3], size_t k, double d[3])
{
    if (!k || v3_norm(sum) < 1e-9)
        return -1;
    v3_unit(d, sum);
    return 0;
}

/* Horizontal direction from the first to the last heel sample, when it
 * moves at least a stride (300 mm) over the trial. */
static int progression(const ofm_lab_acc *a, int side, double d[3])
{
    if (a->nhee[side] < 2)
        return -1;
    v3_sub(d, a->hee_last[side], a->hee_first[side]);
    d[2] = 0;
    if (!(v3_norm(d) >= 300))
        return -1;
    v3_unit(d, d);
    return 0;
}

int ofm_lab_frame(const ofm_lab_acc *a, ofm_lab_mode mode,
                  int travel_direction_x, geom_frame *lab)
{
    double d[3], o[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    int ok = mean_dir(a->pel, a->npel, d) == 0;
    for (int side = 0; !ok && side < 2; side++)
        ok = progression(a, side, d) == 0;
    for (int side = 0; !ok && side < 2; side++) {
        ok = mean_dir(a->foot[side], a->nfoot[side], d) == 0;
        if (ok && mode == OFM_LAB_AUTO)
            mode = OFM_LAB_AXIS;
    }
    if (!ok)
        return -1;
    if (mode == OFM_LAB_AUTO) {
        /* off-axis angle of the walking direction, 0..45 degrees */
        double ax = fabs(d[0]), ay = fabs(d[1]);
        double off = dm_atan2(ax < ay ? ax : ay, ax < ay ? ay : ax) * GEOM_DEG;
        mode = off <= OFM_LAB_SNAP_DEG ? OFM_LAB_AXIS : OFM_LAB_FREE;
    }
    if (mode == OFM_LAB_AXIS) {
        /* Vicon: x along +-Y, or +-X with TravelDirectionX; the data
         * decide which axis (a hint only when it is a tie) and the sign */
        int use_x = fabs(d[0]) > fabs(d[1]) ||
                    (fabs(d[0]) == fabs(d[1]) && travel_direction_x == 1);
        if (use_x)
            v3_set(d, d[0] > 0 ? 1 : -1, 0, 0);
        else
            v3_set(d, 0, d[1] > 0 ? 1 : -1, 0);
    }
    geom_frame_build(lab, o, d, up, "xyz");
    return 0;
}
