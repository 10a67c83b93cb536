/*
 * test_stream.c — ofm_stream (model.h): processing a walking trial in
 * blocks of frames gives bitwise the outputs of ofm_process_dynamic() on
 * the whole trial, whatever the block size, for both versions, with gaps,
 * options, a missing foot, no pelvis markers, GapFill, and from a C3D file;
 * reader errors propagate. Processing each block on its own (no first
 * pass) must differ, which shows the comparison can fail.
 *
 * Trials: the synthetic walking trial with 0.5 mm noise (always; noise
 * makes REPLACE4's averages matter) and, when ../shared is present,
 * Default's walking trial tiled three times with gaps.
 */
#include "ofm/model.h"
#include "ofm/synth.h"
#include "robust_util.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- a reader over an in-memory trial ---------------------------------- */

typedef struct slicer {
    const ofm_trial *t;
    size_t calls;
    size_t fail_at;     /* 1-based call that fails, 0 = never */
    int short_by_one;   /* give one frame fewer than asked */
    size_t next;        /* frame0 expected next (a pass restarts at 0) */
    int out_of_order;
} slicer;

static int slice(void *ctx, size_t f0, size_t n, ofm_trial **out,
                 ofm_error *err)
{
    slicer *s = ctx;
    s->calls++;
    if (f0 != 0 && f0 != s->next)
        s->out_of_order = 1;
    s->next = f0 + n;
    if (s->fail_at && s->calls == s->fail_at)
        return ofm_error_set(err, OFM_EIO, "slice: disk on fire at %zu", f0);
    size_t m = s->short_by_one && n > 1 ? n - 1 : n;
    ofm_trial *b = ofm_trial_new(m, s->t->rate, s->t->first_frame + (long)f0);
    for (size_t i = 0; b && i < s->t->nmarkers; i++) {
        double *x = ofm_trial_add_marker(b, s->t->names[i], err);
        if (!x) {
            ofm_trial_free(b);
            return OFM_ENOMEM;
        }
        memcpy(x, s->t->xyz + (i * s->t->nframes + f0) * 3,
               m * 3 * sizeof *x);
    }
    *out = b;
    return b ? OFM_OK : OFM_ENOMEM;
}

/* ---- comparing a stream with the whole-trial outputs ------------------ */

/* Number of samples of the blocks that differ from `whole` (channel set,
 * order and frame numbers must match too; -1 when they do not). */
static long compare_blocks(ofm_stream *st, const ofm_outputs *whole,
                           ofm_error *err)
{
    size_t f = 0;
    long diff = 0;
    const ofm_outputs *b;
    while (ofm_stream_next(st, &b, err) == OFM_OK && b) {
        if (b->nchannels != whole->nchannels ||
            b->first_frame != whole->first_frame + (long)f ||
            f + b->nframes > whole->nframes ||
            strcmp(b->warning, whole->warning) != 0)
            return -1;
        for (size_t c = 0; c < b->nchannels; c++) {
            const ofm_channel *x = &b->channels[c], *y = &whole->channels[c];
            if (strcmp(x->name, y->name) != 0 || x->kind != y->kind)
                return -1;
            for (size_t i = 0; i < b->nframes * 3; i++)
                diff += !ru_same(x->xyz[i], y->xyz[f * 3 + i]);
        }
        f += b->nframes;
    }
    return f == whole->nframes ? diff : -1;
}

static void check_blocks(const char *what, const ofm_trial *t,
                         const ofm_calib *cal, const ofm_settings *over)
{
    ofm_error err;
    ofm_outputs *whole = NULL;
    CHECK(ofm_process_dynamic(t, cal, over, &whole, &err) == OFM_OK);
    if (!whole) {
        fprintf(stderr, "%s: %s\n", what, err.msg);
        return;
    }
    size_t n = t->nframes;
    const size_t sizes[] = {1, 3, 50, 97, n - 1, n, n + 7};
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        slicer sl = {t, 0, 0, 0, 0, 0};
        ofm_stream *st = NULL;
        int rc = ofm_stream_open(slice, &sl, n, t->rate, t->first_frame, cal,
                                 over, sizes[k], &st, &err);
        CHECK_MSG(rc == OFM_OK, "%s block %zu: open: %s", what, sizes[k],
                  rc ? err.msg : "");
        if (rc)
            continue;
        long d = compare_blocks(st, whole, &err);
        CHECK_MSG(d == 0, "%s block %zu: %ld samples differ", what, sizes[k],
                  d);
        CHECK_MSG(!sl.out_of_order, "%s block %zu: blocks out of order",
                  what, sizes[k]);
        /* one pass to gather, one to process: every frame read twice
         * when there is more than one block, once otherwise */
        size_t nb = (n + sizes[k] - 1) / sizes[k];
        CHECK_MSG(sl.calls == (nb > 1 ? 2 * nb : 1) ||
                      (over && over->gap_fill == 1),
                  "%s block %zu: %zu reads for %zu blocks", what, sizes[k],
                  sl.calls, nb);
        ofm_stream_close(st);
    }
    ofm_outputs_free(whole);
}

/* Processing each block as a trial of its own differs from the whole
 * trial (REPLACE4's averages, angle continuity): the stream's first pass
 * is what the comparison above checks. */
static void check_naive_differs(const ofm_trial *t, const ofm_calib *cal)
{
    ofm_error err;
    ofm_outputs *whole = NULL;
    CHECK(ofm_process_dynamic(t, cal, NULL, &whole, &err) == OFM_OK);
    if (!whole)
        return;
    slicer sl = {t, 0, 0, 0, 0, 0};
    ofm_trial *b = NULL;
    ofm_outputs *o = NULL;
    size_t n = t->nframes / 2;
    CHECK(slice(&sl, 0, n, &b, &err) == OFM_OK);
    CHECK(b && ofm_process_dynamic(b, cal, NULL, &o, &err) == OFM_OK);
    long diff = 0;
    for (size_t c = 0; o && c < o->nchannels; c++)
        for (size_t i = 0; i < n * 3; i++)
            diff += !ru_same(o->channels[c].xyz[i], whole->channels[c].xyz[i]);
    CHECK_MSG(diff > 0, "half a trial on its own gave the whole trial's "
              "outputs: the block comparison could not fail");
    ofm_outputs_free(o);
    ofm_trial_free(b);
    ofm_outputs_free(whole);
}

static void check_errors(const ofm_trial *t, const ofm_calib *cal)
{
    ofm_error err;
    ofm_stream *st = NULL;
    const ofm_outputs *b;
    size_t n = t->nframes;
    /* a failing read in the first pass and in the second */
    for (size_t at = 1; at <= 6; at += 5) {
        slicer sl = {t, 0, at, 0, 0, 0};
        int rc = ofm_stream_open(slice, &sl, n, t->rate, t->first_frame, cal,
                                 NULL, n / 4 + 1, &st, &err);
        if (at == 1) {
            CHECK(rc == OFM_EIO && st == NULL);
            CHECK(strstr(err.msg, "disk on fire") != NULL);
            continue;
        }
        CHECK(rc == OFM_OK);
        int got = OFM_OK;
        while ((got = ofm_stream_next(st, &b, &err)) == OFM_OK && b)
            ;
        CHECK(got == OFM_EIO && strstr(err.msg, "disk on fire"));
        ofm_stream_close(st);
        st = NULL;
    }
    /* a reader that gives the wrong number of frames */
    slicer sh = {t, 0, 0, 1, 0, 0};
    CHECK(ofm_stream_open(slice, &sh, n, t->rate, t->first_frame, cal, NULL,
                          n / 3, &st, &err) == OFM_EUSAGE);
    CHECK(st == NULL && strstr(err.msg, "frames"));
    /* bad arguments */
    CHECK(ofm_stream_open(NULL, NULL, n, 100, 1, cal, NULL, 0, &st, &err) ==
          OFM_EUSAGE);
    slicer ok = {t, 0, 0, 0, 0, 0};
    CHECK(ofm_stream_open(slice, &ok, 0, 100, 1, cal, NULL, 0, &st, &err) ==
          OFM_EMODEL);
    CHECK(ofm_stream_open(slice, &ok, n, 100, 1, NULL, NULL, 0, &st, &err) ==
          OFM_EUSAGE);
    CHECK(ofm_stream_next(NULL, &b, &err) == OFM_OK && b == NULL);
    ofm_stream_close(NULL);
    /* neither foot: the open fails naming the markers */
    ofm_trial *none = ru_copy(t, "LHEE RHEE", NULL);
    slicer sn = {none, 0, 0, 0, 0, 0};
    CHECK(ofm_stream_open(slice, &sn, n, t->rate, 1, cal, NULL, n / 3, &st,
                          &err) == OFM_EMODEL);
    CHECK(strstr(err.msg, "LHEE") && strstr(err.msg, "RHEE"));
    ofm_trial_free(none);
}

/* The stream over a C3D file equals the whole trial read from it. */
static void check_c3d(const char *what, const ofm_c3d *c, const ofm_calib *cal)
{
    ofm_error err;
    ofm_trial *t = NULL;
    ofm_outputs *whole = NULL;
    CHECK(ofm_trial_from_c3d(c, what, &t, &err) == OFM_OK);
    CHECK(t && ofm_process_dynamic(t, cal, NULL, &whole, &err) == OFM_OK);
    ofm_stream *st = NULL;
    CHECK(whole && ofm_stream_open_c3d(c, what, cal, NULL, 64, &st, &err) ==
                       OFM_OK);
    if (st && whole)
        CHECK_MSG(compare_blocks(st, whole, &err) == 0,
                  "%s: C3D stream differs", what);
    ofm_stream_close(st);
    ofm_outputs_free(whole);
    ofm_trial_free(t);
}

/* Every case on one trial and its static calibration settings. */
static void check_trial(const char *what, const ofm_trial *stat,
                        const ofm_trial *dyn, const ofm_settings *base)
{
    char name[128];
    ofm_error err;
    for (int v = 0; v < 2; v++) {
        ofm_settings s = *base;
        if (v == 0) { /* v1.0 with both flat options on one side */
            s.hindfoot_flat[1] = 1;
            s.use_floor_ff[1] = 1;
        }
        ofm_calib *cal = ru_calibrate(stat, &s, v ? OFM_V1_1 : OFM_V1_0, &err);
        CHECK_MSG(cal != NULL, "%s: calibration: %s", what, err.msg);
        if (!cal)
            continue;
        snprintf(name, sizeof name, "%s v1.%d", what, v);
        check_blocks(name, dyn, cal, NULL);
        if (v == 0)
            check_naive_differs(dyn, cal);
        /* gaps in a marker of every segment, one at a block edge */
        ofm_trial *g = ru_copy(dyn, NULL, NULL);
        ru_gap(g, "RP1M", 40, 60);
        ru_gap(g, "LHEE", 45, 51);
        ru_gap(g, "RTUB", 0, 12);
        ru_gap(g, "LHLX", 90, 130);
        ru_gap(g, "RASI", 60, 70);
        ru_gap(g, "LD5M", g->nframes - 20, g->nframes);
        snprintf(name, sizeof name, "%s v1.%d gaps", what, v);
        check_blocks(name, g, cal, NULL);
        ofm_settings gf;
        ofm_settings_init(&gf);
        gf.gap_fill = 1;
        snprintf(name, sizeof name, "%s v1.%d gaps GapFill", what, v);
        check_blocks(name, g, cal, &gf);
        ofm_trial_free(g);
        /* no pelvis: the walking direction from the heels */
        g = ru_copy(dyn, "LASI RASI LPSI RPSI SACR", NULL);
        snprintf(name, sizeof name, "%s v1.%d no pelvis", what, v);
        check_blocks(name, g, cal, NULL);
        ofm_trial_free(g);
        /* the right foot lacks a marker: skipped with a warning */
        g = ru_copy(dyn, "RP5M", NULL);
        snprintf(name, sizeof name, "%s v1.%d one foot", what, v);
        check_blocks(name, g, cal, NULL);
        ofm_trial_free(g);
        if (v == 1)
            check_errors(dyn, cal);
        ofm_calib_free(cal);
    }
}

/* Default's walking trial three times over, each copy moved on by the
 * distance the pelvis travels in one, as one long trial. */
static ofm_trial *tile3(const ofm_trial *t)
{
    const double *l0 = ofm_trial_marker(t, "LASI");
    size_t n = t->nframes;
    double shift[3] = {l0[3 * (n - 1)] - l0[0], l0[3 * (n - 1) + 1] - l0[1], 0};
    ofm_trial *o = ofm_trial_new(3 * n, t->rate, t->first_frame);
    ofm_error err;
    for (size_t m = 0; o && m < t->nmarkers; m++) {
        double *x = ofm_trial_add_marker(o, t->names[m], &err);
        if (!x)
            break;
        const double *src = t->xyz + m * n * 3;
        for (size_t k = 0; k < 3; k++)
            for (size_t i = 0; i < n; i++)
                for (int j = 0; j < 3; j++)
                    x[3 * (k * n + i) + j] =
                        src[3 * i + j] + (double)k * shift[j];
    }
    return o;
}

int main(void)
{
    ofm_error err;
    ofm_synth_opts so;
    ofm_synth_opts_init(&so);
    so.noise_mm = 0.5;
    so.direction = OFM_SYNTH_NEG_Y;
    ofm_synth *sy = NULL;
    CHECK(ofm_synth_make(&so, &sy, &err) == OFM_OK);
    if (sy) {
        check_trial("synthetic", sy->stat, sy->dyn, &sy->settings);
        ofm_c3d *c = NULL;
        ofm_calib *cal = ru_calibrate(sy->stat, &sy->settings, OFM_V1_0, &err);
        CHECK(cal && ofm_synth_trial_to_c3d(sy->dyn, &sy->settings, &c,
                                            &err) == OFM_OK);
        if (c && cal)
            check_c3d("synthetic.c3d", c, cal);
        ofm_c3d_free(c);
        ofm_calib_free(cal);
        ofm_synth_free(sy);
    }
    if (test_shared_path("data/openofm/Default/dynamic.c3d")) {
        ofm_c3d *cs = NULL, *cd = NULL;
        ofm_trial *ts = NULL, *td = NULL;
        ofm_settings s;
        ru_load("static.c3d", &cs, &ts, &s);
        ru_load("dynamic.c3d", &cd, &td, NULL);
        ofm_trial *long3 = tile3(td);
        CHECK(long3 != NULL);
        if (long3)
            check_trial("Default x3", ts, long3, &s);
        ofm_calib *cal = ru_calibrate(ts, &s, OFM_V1_0, &err);
        if (cal)
            check_c3d("Default dynamic.c3d", cd, cal);
        ofm_calib_free(cal);
        ofm_trial_free(long3);
        ofm_trial_free(ts);
        ofm_trial_free(td);
        ofm_c3d_free(cs);
        ofm_c3d_free(cd);
    } else {
        fprintf(stderr, "test_stream: ../shared absent, Default cases not run\n");
    }
    return test_finish();
}
