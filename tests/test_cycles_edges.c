/*
 * test_cycles_edges.c — the edge rule of Plug-in Gait's kinetics in the
 * gait cycles (ofm/cycles.h), on curves made here (no shared data).
 *
 * Vicon's moments and powers start where a plate's load starts, a frame
 * or two after the strike event, and end where the next contact lands off
 * the plates: a cycle cut from a strike on a plate lacks values at its two
 * ends only. Such a cycle counts in the kinetic channels' means and band,
 * its missing points missing (each point's mean over the cycles that have
 * it), as long as no more than floor(5 % of the cycle) is missing at
 * either end and nothing inside; its stance peak is taken over the frames
 * that have values. Any other gap, and any gap in an angle channel, still
 * leaves the cycle out. Expected values are the curves' own numbers,
 * computed here from the frames.
 */
#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { NF = 300, FIRST = 1 };

/* A smooth curve of frame f (the same for all three components but an
 * offset), scaled by k. */
static double value(long f, int comp, double k)
{
    return k * (100.0 * sin(0.05 * (double)f) + 10.0 * comp);
}

static double *channel(double k)
{
    double *x = malloc(NF * 3 * sizeof *x);
    for (long f = 0; x && f < NF; f++)
        for (int c = 0; c < 3; c++)
            x[f * 3 + c] = value(f + FIRST, c, k);
    return x;
}

static void blank(double *x, long from, long to) /* file frames, inclusive */
{
    for (long f = from; f <= to; f++)
        for (int c = 0; c < 3; c++)
            x[(f - FIRST) * 3 + c] = NAN;
}

/* Whether cycle i is excluded from channel ch's mean. */
static int excluded(const ofm_cycles *s, size_t i, size_t ch)
{
    for (size_t e = 0; e < s->nexcluded; e++)
        if (s->excluded[e].cycle == i && s->excluded[e].channel == ch)
            return 1;
    return 0;
}

/* The cycle of side and number. */
static long find_cycle(const ofm_cycles *s, size_t trial, int side, int number)
{
    for (size_t i = 0; i < s->ncycles; i++)
        if (s->cycles[i].trial == trial && s->cycles[i].side == side &&
            s->cycles[i].number == number)
            return (long)i;
    return -1;
}

int main(void)
{
    ofm_error err;
    ofm_error_clear(&err);
    long hip = ofm_cycle_channel_index("HipMoment");
    long power = ofm_cycle_channel_index("AnklePower");
    long tiba = ofm_cycle_channel_index("TIBA");
    CHECK(hip >= 0 && power >= 0 && tiba >= 0);
    if (hip < 0 || power < 0 || tiba < 0)
        return test_finish();

    /* Left: strikes 11, 121, 231 (110 frames: floor(5.5) = 5 edge frames
     * allowed), foot offs 77, 187. Right: strikes 41, 151, 261, offs 107,
     * 217. Each cycle has its own gap:
     *   Left 1 HipMoment: strike frames 11-12 and its last, 120-121 (edges:
     *     the next strike's contact off the plates)
     *   Left 2 HipMoment: so its strike frame 121 (an edge) lacks a value too
     *   Right 1 HipMoment: frame 70, mid-stance (out)
     *   Right 2 HipMoment: frames 151-158, 8 frames > 5 (out)
     *   Left 1 TIBA: frame 11 (an angle: out)
     *   AnklePower: complete everywhere */
    double *ch[2][OFM_CYCLE_NCHANNELS];
    memset(ch, 0, sizeof ch);
    for (int s = 0; s < 2; s++) {
        ch[s][hip] = channel(s ? 2.0 : 1.0);
        ch[s][power] = channel(0.01);
        ch[s][tiba] = channel(0.1);
        CHECK(ch[s][hip] && ch[s][power] && ch[s][tiba]);
        if (!ch[s][hip] || !ch[s][power] || !ch[s][tiba])
            return test_finish();
    }
    blank(ch[0][hip], 11, 12);
    blank(ch[0][hip], 120, 121);
    blank(ch[1][hip], 70, 70);
    blank(ch[1][hip], 151, 158);
    blank(ch[0][tiba], 11, 11);
    static const long lstr[] = {11, 121, 231}, rstr[] = {41, 151, 261};
    static const long loff[] = {77, 187}, roff[] = {107, 217};
    const long *const strikes[2] = {lstr, rstr}, *const offs[2] = {loff, roff};
    const size_t ns[2] = {3, 3}, no[2] = {2, 2};
    const double *cch[2][OFM_CYCLE_NCHANNELS];
    for (int s = 0; s < 2; s++)
        for (size_t c = 0; c < OFM_CYCLE_NCHANNELS; c++)
            cch[s][c] = ch[s][c];

    ofm_cycles *set = ofm_cycles_new(0, &err);
    CHECK(set != NULL);
    ofm_cycle_trial info;
    memset(&info, 0, sizeof info);
    snprintf(info.name, sizeof info.name, "edges");
    info.version = OFM_V1_0;
    info.first_frame = FIRST;
    info.nframes = NF;
    info.rate = 100.0;
    CHECK_MSG(set && ofm_cycles_add_trial(set, &info, cch, strikes, ns, offs, no, &err) == 0,
              "%s", err.msg);
    CHECK_MSG(set && ofm_cycles_compute_means(set, &err) == 0, "%s", err.msg);
    if (!set || set->ncycles != 4) {
        CHECK(set && set->ncycles == 4);
        ofm_cycles_free(set);
        return test_finish();
    }
    size_t np = set->npoints;
    long l1 = find_cycle(set, 0, OFM_LEFT, 1), l2 = find_cycle(set, 0, OFM_LEFT, 2);
    long r1 = find_cycle(set, 0, OFM_RIGHT, 1), r2 = find_cycle(set, 0, OFM_RIGHT, 2);
    CHECK(l1 >= 0 && l2 >= 0 && r1 >= 0 && r2 >= 0);
    if (l1 < 0 || l2 < 0 || r1 < 0 || r2 < 0) {
        ofm_cycles_free(set);
        return test_finish();
    }

    /* which cycles count */
    CHECK_MSG(!excluded(set, (size_t)l1, (size_t)hip), "Left 1: edge gaps left it out");
    CHECK(!excluded(set, (size_t)l2, (size_t)hip));
    CHECK_MSG(excluded(set, (size_t)r1, (size_t)hip), "Right 1: a mid-stance gap kept");
    CHECK_MSG(excluded(set, (size_t)r2, (size_t)hip), "Right 2: an 8-frame edge gap kept");
    CHECK_MSG(excluded(set, (size_t)l1, (size_t)tiba), "Left 1 TIBA: an angle's gap kept");
    CHECK(!excluded(set, (size_t)l2, (size_t)tiba));
    CHECK(set->nmean[OFM_LEFT][hip] == 2 && set->nmean[OFM_RIGHT][hip] == 0);
    CHECK(set->nmean[OFM_LEFT][tiba] == 1 && set->nmean[OFM_RIGHT][tiba] == 2);
    CHECK(set->nmean[OFM_LEFT][power] == 2 && set->nmean[OFM_RIGHT][power] == 2);

    /* the Left mean at each point: over the cycles that have it */
    const ofm_cycle *c1 = &set->cycles[l1], *c2 = &set->cycles[l2];
    size_t missing = 0, both = 0, none = 0;
    for (size_t p = 0; p < np; p++)
        for (int comp = 0; comp < 3; comp++) {
            size_t j = ((size_t)hip * 3 + (size_t)comp) * np + p;
            double a = c1->curve[j], b = c2->curve[j], m = set->mean[OFM_LEFT][j];
            CHECK_MSG(!isnan(b) || p == 0, "Left 2 point %zu invalid", p);
            if (isnan(a) && isnan(b)) {
                none += comp == 0;
                CHECK_MSG(isnan(m), "point %zu: mean %g of no cycle", p, m);
            } else if (isnan(a)) {
                missing += comp == 0;
                CHECK_MSG(fabs(m - b) <= 1e-12 * fmax(1.0, fabs(b)),
                          "point %zu: mean %g, the one cycle %g", p, m, b);
                CHECK(set->sd[OFM_LEFT][j] == 0.0);
            } else {
                both += comp == 0;
                CHECK_MSG(fabs(m - 0.5 * (a + b)) <= 1e-12 * fmax(1.0, fabs(m)),
                          "point %zu: mean %g of %g, %g", p, m, a, b);
            }
        }
    /* frames 11-12 and 120-121 of a 110-frame cycle: points 0-1 (1.1
     * frames a point) and 99-100; Left 2's point 0 (frame 121) */
    printf("Left HipMoment: %zu points in no cycle, %zu in one, %zu in both\n", none,
           missing, both);
    CHECK(none == 1 && missing == 3 && both == np - 4);
    for (int comp = 0; comp < 3; comp++) {
        size_t base = ((size_t)hip * 3 + (size_t)comp) * np;
        CHECK(isnan(c1->curve[base]) && isnan(c1->curve[base + 1]) &&
              !isnan(c1->curve[base + 2]) && isnan(c1->curve[base + np - 1]) &&
              isnan(c1->curve[base + np - 2]) && !isnan(c1->curve[base + np - 3]));
    }

    /* the stance peak of Left 1 over frames 13-77 (its first two lack a
     * value), from the frames; the value at the strike stays undefined */
    for (int comp = 0; comp < 3; comp++) {
        double want = -INFINITY, lo = INFINITY;
        for (long f = 13; f <= 77; f++) {
            want = fmax(want, value(f, comp, 1.0));
            lo = fmin(lo, value(f, comp, 1.0));
        }
        const double *d = c1->discrete + ((size_t)hip * 3 + (size_t)comp) * OFM_DISC_N;
        CHECK_MSG(fabs(d[OFM_DISC_STANCE_MAX] - want) <= 1e-12 * fabs(want),
                  "Left 1 stance max %g, frames %g", d[OFM_DISC_STANCE_MAX], want);
        CHECK(fabs(d[OFM_DISC_STANCE_MIN] - lo) <= 1e-12 * fmax(1.0, fabs(lo)));
        CHECK(isnan(d[OFM_DISC_AT_STRIKE]));
        /* swing 77-121, its last two without a value: over 77-119 */
        double sw = -INFINITY;
        for (long f = 77; f <= 119; f++)
            sw = fmax(sw, value(f, comp, 1.0));
        CHECK(fabs(d[OFM_DISC_SWING_MAX] - sw) <= 1e-12 * fmax(1.0, fabs(sw)));
        /* an angle with a gap has none */
        const double *t = c1->discrete + ((size_t)tiba * 3 + (size_t)comp) * OFM_DISC_N;
        CHECK(isnan(t[OFM_DISC_STANCE_MAX]));
    }

    /* the band: per point the cycles that have it (none at 0, one at 1
     * and 100, two in between); the Right side adds none to HipMoment */
    ofm_band *band = NULL;
    CHECK_MSG(ofm_band_from_cycles(set, NULL, &band, &err) == 0, "%s", err.msg);
    const ofm_band_curve *bc = NULL;
    for (size_t i = 0; band && i < band->ncurves; i++)
        if (strcmp(band->curves[i].channel, "HipMoment") == 0 && band->curves[i].comp == 0)
            bc = &band->curves[i];
    CHECK(bc != NULL && bc->n != NULL);
    if (bc && bc->n) {
        CHECK_MSG(bc->n[0] == 0 && bc->n[1] == 1 && bc->n[2] == 2 && bc->n[np - 1] == 1 &&
                      bc->n[np / 2] == 2,
                  "band counts %zu %zu %zu ... %zu", bc->n[0], bc->n[1], bc->n[2],
                  bc->n[np - 1]);
        size_t j = (size_t)hip * 3 * np;
        CHECK(isnan(bc->mean[0]));
        CHECK(fabs(bc->mean[1] - c2->curve[j + 1]) <= 1e-12 * fmax(1.0, fabs(bc->mean[1])));
        CHECK(fabs(bc->mean[np - 1] - c2->curve[j + np - 1]) <=
              1e-12 * fmax(1.0, fabs(bc->mean[np - 1])));
    }
    ofm_band_free(band);
    ofm_cycles_free(set);
    for (int s = 0; s < 2; s++)
        for (size_t c = 0; c < OFM_CYCLE_NCHANNELS; c++)
            free(ch[s][c]);
    return test_finish();
}
