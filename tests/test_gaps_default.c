/*
 * test_gaps_default.c — gaps in the Default trials (skipped without
 * ../shared).
 *
 *  v1.1 (no REPLACE4): one marker of each cluster of each side removed for
 *  20 frames (disjoint frame ranges): the outputs that depend on it are NaN
 *  in exactly those frames; every output sample is bit for bit the
 *  full-data one everywhere else.
 *  v1.0: the same gaps are filled by REPLACE4: every output valid in the
 *  full run is valid in the gapped run. (Whether the fill is BodyBuilder's
 *  REPLACE4 is checked independently by python/tests/test_gaps_replace4.py.)
 *  HLX removed for 20 frames: only the hallux outputs (HXFFA, HLX0..3) go
 *  invalid there, in both versions.
 *  A static trial with gaps still calibrates, close to the full-data one.
 *
 * It also prints "measure:" lines: how far the v1.0 outputs move when a
 * 20-frame gap is filled by REPLACE4, and by the optional rigid gap fill
 * (src/model/gapfill.h); docs/robustness.md quotes them.
 */
#include "model/gapfill.h"
#include "robust_util.h"

/* Which channel may/must go invalid when a marker of a segment is gone.
 * must: core angles whose segment is built from the marker (v1.1);
 * may: modeled markers and anything else drawn from that segment (either
 * invalid or bit-identical in the gap). Names without the side letter. */
typedef struct dep {
    const char *marker;  /* without side */
    const char *must;
    const char *may;
} dep;

static const dep deps[] = {
    {"SHN", "TIBA HFTBA FFTBA",
     "FETBA TIB0 TIB1 TIB2 TIB3 AJC KJC ANA KNA TIBA WFTBA"},
    {"LCA", "HFTFL HFTBA FFHFA", "HDF0 HDF1 HDF2 HDF3 WFTBA"},
    {"P1M", "FFTBA FFHFA HXFFA ArchHeightIndex",
     "FOF0 FOF1 FOF2 FOF3 PROXFF D1M0 HLX0 HLX1 HLX2 HLX3 ArchHeight"},
    {"HLX", "HXFFA", "HLX0 HLX1 HLX2 HLX3"},
};

typedef struct gap {
    int side;
    const dep *d;
    size_t f0, f1;
} gap;

static const char side_letter[2] = {'L', 'R'};

/* The channel's name without its side letter when it belongs to `side`. */
static const char *base_of(const char *name, int side)
{
    return name[0] == side_letter[side] ? name + 1 : NULL;
}

/* Compare gapped with full outputs. v11: NaN rules of v1.1 (must go
 * invalid); otherwise v1.0 rules (stay valid, may change in the gap). */
static void check_gaps(const ofm_outputs *full, const ofm_outputs *gapped,
                       const gap *g, size_t ng, int v11, const char *what)
{
    CHECK(full->nframes == gapped->nframes);
    CHECK(full->nchannels == gapped->nchannels);
    int must_hits = 0;
    for (size_t c = 0; c < full->nchannels; c++) {
        const ofm_channel *a = &full->channels[c];
        const ofm_channel *b = ofm_outputs_find(gapped, a->name);
        CHECK_MSG(b != NULL, "%s: channel %s missing", what, a->name);
        if (!b)
            continue;
        size_t bad = 0, badv = 0, badnan = 0;
        for (size_t f = 0; f < full->nframes; f++) {
            int in_must = 0, in_may = 0;
            for (size_t k = 0; k < ng; k++) {
                const char *base = base_of(a->name, g[k].side);
                if (!base || f < g[k].f0 || f >= g[k].f1)
                    continue;
                if (ru_in_list(g[k].d->must, base))
                    in_must = 1;
                if (ru_in_list(g[k].d->may, base))
                    in_may = 1;
            }
            int same = 1;
            for (int j = 0; j < 3; j++)
                same &= ru_same(a->xyz[3 * f + j], b->xyz[3 * f + j]);
            if (v11) {
                if (in_must && ru_frame_valid(a, f)) {
                    must_hits++;
                    if (ru_frame_valid(b, f))
                        badnan++;
                } else if (in_must || in_may) {
                    if (!same && ru_frame_valid(b, f))
                        bad++;
                } else if (!same) {
                    bad++;
                }
            } else if (ru_frame_valid(a, f) && !ru_frame_valid(b, f)) {
                badv++;
            }
        }
        CHECK_MSG(bad == 0, "%s: %s differs from the full run in %zu frames "
                  "it does not depend on", what, a->name, bad);
        CHECK_MSG(badnan == 0, "%s: %s still valid in %zu gap frames",
                  what, a->name, badnan);
        CHECK_MSG(badv == 0, "%s: %s invalid in %zu frames (REPLACE4 should "
                  "fill)", what, a->name, badv);
    }
    if (v11)
        CHECK_MSG(must_hits > 0, "%s: no dependent output was checked", what);
}

/* v1.0 in frames [f0, f1): every channel of `must` (right side) invalid,
 * every channel of `valid` valid as in the full run. */
static void check_v10_rule(const ofm_outputs *full, const ofm_outputs *o,
                           size_t f0, size_t f1, const char *must,
                           const char *valid, const char *what)
{
    for (size_t c = 0; c < full->nchannels; c++) {
        const ofm_channel *a = &full->channels[c];
        const char *base = base_of(a->name, OFM_RIGHT);
        if (!base)
            continue;
        int m = ru_in_list(must, base), v = ru_in_list(valid, base);
        if (!m && !v)
            continue;
        const ofm_channel *b = ofm_outputs_find(o, a->name);
        CHECK_MSG(b != NULL, "%s: %s missing", what, a->name);
        size_t wrong = 0;
        for (size_t f = f0; b && f < f1; f++)
            if (ru_frame_valid(a, f))
                wrong += m ? ru_frame_valid(b, f) : !ru_frame_valid(b, f);
        CHECK_MSG(wrong == 0, "%s: %s %s in %zu gap frames", what, a->name,
                  m ? "still valid" : "invalid", wrong);
    }
}

/* Largest |difference| over the angle components of channel `name` in
 * frames inside [f0, f1) and outside it. */
static void diff_in_out(const ofm_outputs *a, const ofm_outputs *b,
                        const char *name, size_t f0, size_t f1, double *in,
                        double *out)
{
    *in = *out = 0.0;
    const ofm_channel *x = ofm_outputs_find(a, name);
    const ofm_channel *y = ofm_outputs_find(b, name);
    if (!x || !y) {
        *in = *out = NAN;
        return;
    }
    for (size_t f = 0; f < a->nframes; f++)
        for (int j = 0; j < 3; j++) {
            double d = fabs(x->xyz[3 * f + j] - y->xyz[3 * f + j]);
            if (isnan(d))
                continue;
            double *m = f >= f0 && f < f1 ? in : out;
            if (d > *m)
                *m = d;
        }
}

/* Worst over a list of channels. */
static void worst(const ofm_outputs *a, const ofm_outputs *b,
                  const char *const *names, size_t f0, size_t f1, double *in,
                  double *out)
{
    *in = *out = 0.0;
    for (const char *const *n = names; *n; n++) {
        double i, o;
        diff_in_out(a, b, *n, f0, f1, &i, &o);
        if (i > *in)
            *in = i;
        if (o > *out)
            *out = o;
    }
}

static const char *const right_angles[] = {"RTIBA", "RHFTFL", "RHFTBA",
                                           "RFFTBA", "RFFHFA", "RHXFFA",
                                           NULL};

/* One 20-frame gap in one right-side marker: v1.0's REPLACE4 and the rigid
 * fill variants against the full-data run. */
static void measure(const ofm_trial *st, const ofm_trial *dy,
                    const ofm_calib *cal10, const ofm_calib *cal11,
                    const ofm_outputs *full10, const ofm_outputs *full11,
                    const char *marker, size_t f0)
{
    size_t f1 = f0 + 20;
    ofm_error err;
    ofm_trial *g = ru_copy(dy, NULL, NULL);
    CHECK(ru_gap(g, marker, f0, f1) == 0);
    ofm_outputs *r4 = ru_process(g, cal10, &err);
    CHECK_MSG(r4 != NULL, "%s", err.msg);
    if (!r4) {
        ofm_trial_free(g);
        return;
    }
    double in, out;
    worst(full10, r4, right_angles, f0, f1, &in, &out);
    printf("measure: %s gap frames %zu-%zu, v1.0 REPLACE4: max |change| of R "
           "angles %.3f deg inside the gap, %.3f deg outside\n",
           marker, f0, f1 - 1, in, out);
    for (const char *const *n = right_angles; *n; n++) {
        double i, o;
        diff_in_out(full10, r4, *n, f0, f1, &i, &o);
        printf("measure:   %-7s REPLACE4 in %.3f out %.3f\n", *n, i, o);
    }
    static const struct {
        const char *name;
        int flags;
        int use_static;
    } modes[] = {
        {"rigid, static shape", OFM_GAPFILL_RIGID, 1},
        {"rigid, trial shape", OFM_GAPFILL_RIGID, 0},
        {"rigid+edges, static shape", OFM_GAPFILL_DEFAULT, 1},
        {"rigid+edges, trial shape", OFM_GAPFILL_DEFAULT, 0},
    };
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        ofm_trial *fill = ofm_gapfill_copy(g, modes[m].use_static ? st : NULL,
                                           modes[m].flags, &err);
        CHECK_MSG(fill != NULL, "%s", err.msg);
        if (!fill)
            continue;
        /* marker error of the fill itself against the removed truth */
        const double *tm = ofm_trial_marker(dy, marker);
        const double *fm = ofm_trial_marker(fill, marker);
        double merr = 0.0;
        int filled = 1;
        for (size_t f = f0; f < f1; f++) {
            double d2 = 0;
            for (int j = 0; j < 3; j++)
                d2 += (fm[3 * f + j] - tm[3 * f + j]) *
                      (fm[3 * f + j] - tm[3 * f + j]);
            if (isnan(d2))
                filled = 0;
            else if (sqrt(d2) > merr)
                merr = sqrt(d2);
        }
        CHECK_MSG(filled, "gap fill (%s) left %s frames empty", modes[m].name,
                  marker);
        ofm_outputs *o10 = ru_process(fill, cal10, &err);
        ofm_outputs *o11 = ru_process(fill, cal11, &err);
        CHECK(o10 && o11);
        if (o10 && o11) {
            double i10, o10d, i11, o11d;
            worst(full10, o10, right_angles, f0, f1, &i10, &o10d);
            worst(full11, o11, right_angles, f0, f1, &i11, &o11d);
            printf("measure: %s gap, fill %-26s marker error %.2f mm; "
                   "v1.0 max |change| %.3f in / %.3f out; v1.1 %.3f in / "
                   "%.3f out\n",
                   marker, modes[m].name, merr, i10, o10d, i11, o11d);
            /* v1.1 without REPLACE4 changes nothing outside the gap */
            CHECK_NEAR(o11d, 0.0, 0.0);
        }
        ofm_outputs_free(o10);
        ofm_outputs_free(o11);
        ofm_trial_free(fill);
    }
    ofm_outputs_free(r4);
    ofm_trial_free(g);
}

static double calib_point_diff(const ofm_calib *a, const ofm_calib *b,
                               char *worst_name, size_t wn)
{
    double w = 0.0;
    CHECK(a->npoints == b->npoints);
    for (size_t i = 0; i < a->npoints; i++) {
        const ofm_local_point *p = &a->points[i];
        const ofm_local_point *q = ofm_calib_point(b, p->side, p->name);
        CHECK_MSG(q != NULL, "point %s missing", p->name);
        if (!q)
            continue;
        for (int j = 0; j < 3; j++) {
            double d = fabs(p->xyz[j] - q->xyz[j]);
            CHECK_MSG(!isnan(d), "point %c%s not finite", side_letter[p->side],
                      p->name);
            if (d > w) {
                w = d;
                snprintf(worst_name, wn, "%c%s", side_letter[p->side],
                         p->name);
            }
        }
    }
    return w;
}

int main(void)
{
    ofm_c3d *sc, *dc;
    ofm_trial *st, *dy;
    ofm_settings s;
    ru_load("static.c3d", &sc, &st, &s);
    ru_load("dynamic.c3d", &dc, &dy, NULL);
    ofm_error err;
    ofm_calib *cal10 = ru_calibrate(st, &s, OFM_V1_0, &err);
    CHECK_MSG(cal10 != NULL, "%s", err.msg);
    ofm_calib *cal11 = ru_calibrate(st, &s, OFM_V1_1, &err);
    CHECK_MSG(cal11 != NULL, "%s", err.msg);
    if (!cal10 || !cal11)
        return test_finish();
    ofm_outputs *full10 = ru_process(dy, cal10, &err);
    ofm_outputs *full11 = ru_process(dy, cal11, &err);
    CHECK(full10 && full11);
    if (!full10 || !full11)
        return test_finish();

    /* one marker of each cluster of each side, disjoint 20-frame gaps */
    gap g[6] = {
        {OFM_RIGHT, &deps[0], 30, 50}, {OFM_RIGHT, &deps[1], 70, 90},
        {OFM_RIGHT, &deps[2], 110, 130}, {OFM_LEFT, &deps[0], 50, 70},
        {OFM_LEFT, &deps[1], 90, 110}, {OFM_LEFT, &deps[2], 130, 150},
    };
    ofm_trial *gt = ru_copy(dy, NULL, NULL);
    for (size_t k = 0; k < 6; k++) {
        char name[8];
        snprintf(name, sizeof name, "%c%s", side_letter[g[k].side],
                 g[k].d->marker);
        CHECK(ru_gap(gt, name, g[k].f0, g[k].f1) == 0);
    }
    ofm_outputs *o11 = ru_process(gt, cal11, &err);
    CHECK_MSG(o11 != NULL, "v1.1 with gaps: %s", err.msg);
    if (o11)
        check_gaps(full11, o11, g, 6, 1, "v1.1 cluster gaps");
    ofm_outputs *o10 = ru_process(gt, cal10, &err);
    CHECK_MSG(o10 != NULL, "v1.0 with gaps: %s", err.msg);
    if (o10) {
        check_gaps(full10, o10, g, 6, 0, "v1.0 cluster gaps");
        /* REPLACE4 really used the gap: the filled frames differ */
        double in, out;
        diff_in_out(full10, o10, "RFFHFA", 110, 130, &in, &out);
        CHECK_MSG(in > 0.0, "RFFHFA unchanged in the RP1M gap");
    }
    ofm_outputs_free(o11);
    ofm_outputs_free(o10);
    ofm_trial_free(gt);

    /* HLX: only the hallux outputs, both versions; nothing else moves */
    gap h[2] = {{OFM_RIGHT, &deps[3], 60, 80}, {OFM_LEFT, &deps[3], 100, 120}};
    gt = ru_copy(dy, NULL, NULL);
    CHECK(ru_gap(gt, "RHLX", 60, 80) == 0 && ru_gap(gt, "LHLX", 100, 120) == 0);
    o11 = ru_process(gt, cal11, &err);
    o10 = ru_process(gt, cal10, &err);
    CHECK(o11 && o10);
    if (o11)
        check_gaps(full11, o11, h, 2, 1, "v1.1 HLX gaps");
    if (o10)
        check_gaps(full10, o10, h, 2, 1, "v1.0 HLX gaps");
    ofm_outputs_free(o11);
    ofm_outputs_free(o10);
    ofm_trial_free(gt);

    /* v1.0's other rule: what REPLACE4 cannot fill stays missing. Plug-in
     * Gait takes the RAW ANK and TOE (BodyBuilder runs it before REPLACE4),
     * so their gaps invalidate the PiG-tibia and PiG-foot outputs while the
     * OFM-only ones stay valid; two forefoot markers missing together leave
     * REPLACE4 nothing to predict from. */
    static const struct {
        const char *markers, *must, *valid;
    } rules[] = {
        {"RANK", "HFTBA FFTBA FETBA KNA ANA", "TIBA HFTFL FFHFA HXFFA"},
        {"RTOE", "ANA FTA", "TIBA HFTFL HFTBA FFTBA FFHFA HXFFA"},
        {"RP1M RD5M", "FFTBA FFHFA HXFFA ArchHeightIndex",
         "TIBA HFTFL HFTBA FETBA"},
    };
    for (size_t k = 0; k < sizeof rules / sizeof rules[0]; k++) {
        gt = ru_copy(dy, NULL, NULL);
        for (size_t i = 0; i < gt->nmarkers; i++)
            if (ru_in_list(rules[k].markers, gt->names[i]))
                CHECK(ru_gap(gt, gt->names[i], 60, 70) == 0);
        o10 = ru_process(gt, cal10, &err);
        CHECK_MSG(o10 != NULL, "%s gap: %s", rules[k].markers, err.msg);
        if (o10)
            check_v10_rule(full10, o10, 60, 70, rules[k].must, rules[k].valid,
                           rules[k].markers);
        ofm_outputs_free(o10);
        ofm_trial_free(gt);
    }

    /* what REPLACE4 and the rigid fills do to one gap */
    measure(st, dy, cal10, cal11, full10, full11, "RP1M", 110);
    measure(st, dy, cal10, cal11, full10, full11, "RSHN", 30);
    measure(st, dy, cal10, cal11, full10, full11, "RLCA", 70);
    measure(st, dy, cal10, cal11, full10, full11, "RD5M", 110);

    /* GapFill = rigid only touches gaps: on complete data it changes nothing,
     * bit for bit, in either version */
    for (int v = 0; v < 2; v++) {
        ofm_settings sg = s;
        sg.gap_fill = OFM_GAP_FILL_RIGID;
        ofm_calib *cg = ru_calibrate(st, &sg, v ? OFM_V1_1 : OFM_V1_0, &err);
        ofm_outputs *a = cg ? ru_process(dy, cg, &err) : NULL;
        const ofm_outputs *b = v ? full11 : full10;
        CHECK_MSG(a != NULL, "GapFill on complete data: %s", err.msg);
        size_t diff = 0;
        for (size_t c = 0; a && c < b->nchannels; c++) {
            const ofm_channel *x = ofm_outputs_find(a, b->channels[c].name);
            for (size_t k = 0; k < b->nframes * 3; k++)
                diff += !x || !ru_same(x->xyz[k], b->channels[c].xyz[k]);
        }
        CHECK_MSG(diff == 0, "v1.%d: GapFill on complete data changed %zu "
                  "samples", v, diff);
        ofm_outputs_free(a);
        ofm_calib_free(cg);
    }

    /* GapFill = rigid in the settings is the same as filling by hand with
     * OFM_GAPFILL_DEFAULT and the trial's own shapes, in both versions */
    for (int v = 0; v < 2; v++) {
        ofm_settings sg = s;
        sg.gap_fill = OFM_GAP_FILL_RIGID;
        ofm_calib *cg = ru_calibrate(st, &sg, v ? OFM_V1_1 : OFM_V1_0, &err);
        CHECK_MSG(cg != NULL, "GapFill calibration: %s", err.msg);
        ofm_trial *g1 = ru_copy(dy, NULL, NULL);
        CHECK(ru_gap(g1, "RP1M", 110, 130) == 0 &&
              ru_gap(g1, "LLCA", 90, 110) == 0);
        ofm_trial *manual = ofm_gapfill_copy(g1, NULL, OFM_GAPFILL_DEFAULT,
                                             &err);
        ofm_outputs *a = cg ? ru_process(g1, cg, &err) : NULL;
        ofm_outputs *b =
            manual ? ru_process(manual, v ? cal11 : cal10, &err) : NULL;
        CHECK(a && b);
        if (a && b) {
            size_t diff = 0, nan_in_gap = 0;
            for (size_t c = 0; c < a->nchannels; c++) {
                const ofm_channel *y = ofm_outputs_find(b, a->channels[c].name);
                for (size_t k = 0; y && k < a->nframes * 3; k++)
                    diff += !ru_same(a->channels[c].xyz[k], y->xyz[k]);
            }
            const ofm_channel *ff = ofm_outputs_find(a, "RFFHFA");
            for (size_t f = 110; ff && f < 130; f++)
                nan_in_gap += !ru_frame_valid(ff, f);
            CHECK_MSG(diff == 0, "v1.%d GapFill setting differs from the "
                      "manual fill in %zu samples", v, diff);
            CHECK_MSG(ff && nan_in_gap == 0, "v1.%d GapFill: RFFHFA invalid "
                      "in %zu gap frames", v, nan_in_gap);
        }
        ofm_outputs_free(a);
        ofm_outputs_free(b);
        ofm_trial_free(manual);
        ofm_trial_free(g1);
        ofm_calib_free(cg);
    }

    /* static trial with gaps, cluster and static-only markers */
    ofm_trial *sg = ru_copy(st, NULL, NULL);
    CHECK(ru_gap(sg, "RP1M", 100, 120) == 0);
    CHECK(ru_gap(sg, "LLCA", 300, 320) == 0);
    CHECK(ru_gap(sg, "RSHN", 500, 520) == 0);
    CHECK(ru_gap(sg, "RMMA", 200, 220) == 0);
    CHECK(ru_gap(sg, "LPCA", 600, 620) == 0);
    CHECK(ru_gap(sg, "RD1M", 700, 720) == 0);
    CHECK(ru_gap(sg, "RHEE", 800, 820) == 0);
    for (int v = 0; v < 2; v++) {
        ofm_calib *cg = ru_calibrate(sg, &s, v ? OFM_V1_1 : OFM_V1_0, &err);
        CHECK_MSG(cg != NULL, "static with gaps (v1.%d): %s", v, err.msg);
        if (!cg)
            continue;
        char wn[40] = "";
        double w = calib_point_diff(v ? cal11 : cal10, cg, wn, sizeof wn);
        printf("measure: static with 7 20-frame gaps, v1.%d: calibration "
               "points move by at most %.4f mm (%s)\n", v, w, wn);
        /* the subject stands still: 20 of 912 frames cannot move an
         * average by more than a fraction of a millimetre */
        CHECK_MSG(w < 0.25, "static calibration moved %.3f mm (%s)", w, wn);
        CHECK_NEAR(cg->foot_length[0], (v ? cal11 : cal10)->foot_length[0],
                   0.25);
        CHECK_NEAR(cg->foot_length[1], (v ? cal11 : cal10)->foot_length[1],
                   0.25);
        ofm_calib_free(cg);
    }
    ofm_trial_free(sg);

    ofm_outputs_free(full10);
    ofm_outputs_free(full11);
    ofm_calib_free(cal10);
    ofm_calib_free(cal11);
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(sc);
    ofm_c3d_free(dc);
    return test_finish();
}
