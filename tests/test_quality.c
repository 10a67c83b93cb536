/*
 * test_quality.c — the data-quality record (ofm/quality.h): REPLACE4
 * outliers detected and named with their frames, the angles kept (they do
 * change in every frame: that is what the warning is for), REPLACE4
 * rebuilds and GapFill fills counted exactly, invalid frames per channel,
 * a stream in blocks giving the same record as the whole trial, and the
 * OFM_QUALITY group of a C3D round-tripping.
 *
 * Trials: the synthetic walking trial (0.5 mm noise, always) and Default's
 * walking trial (when ../shared is present), where the natural departure
 * of every cluster pair from its median is measured here independently
 * (doubles, its own sort) and must stay well below the bound.
 */
#include "ofm/model.h"
#include "ofm/process.h"
#include "ofm/quality.h"
#include "ofm/synth.h"
#include "robust_util.h"
#include "testutil.h"
#include "platform/platform.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const clusters[3][4] = {
    {"ANK", "HFB", "TUB", "SHN"},
    {"HEE", "LCA", "STL", "CPG"},
    {"P1M", "D5M", "TOE", "P5M"},
};

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double *marker(ofm_trial *t, const char *name)
{
    return (double *)ofm_trial_marker(t, name);
}

/* Largest |d(i) - median(d)| over every cluster pair of both feet:
 * worst[0] tibia, worst[1] hindfoot and forefoot. */
static void natural_departure(ofm_trial *t, double worst[2])
{
    worst[0] = worst[1] = 0;
    double *d = malloc(t->nframes * sizeof *d);
    for (int s = 0; s < 2; s++)
        for (int c = 0; c < 3; c++)
            for (int a = 0; a < 4; a++)
                for (int b = a + 1; b < 4; b++) {
                    char na[8], nb[8];
                    snprintf(na, sizeof na, "%c%s", s ? 'R' : 'L',
                             clusters[c][a]);
                    snprintf(nb, sizeof nb, "%c%s", s ? 'R' : 'L',
                             clusters[c][b]);
                    const double *x = marker(t, na), *y = marker(t, nb);
                    if (!x || !y)
                        continue;
                    size_t m = 0;
                    for (size_t i = 0; i < t->nframes; i++) {
                        double dx = x[3 * i] - y[3 * i],
                               dy = x[3 * i + 1] - y[3 * i + 1],
                               dz = x[3 * i + 2] - y[3 * i + 2];
                        double v = sqrt(dx * dx + dy * dy + dz * dz);
                        if (!isnan(v))
                            d[m++] = v;
                    }
                    if (!m)
                        continue;
                    double *sorted = malloc(m * sizeof *sorted);
                    memcpy(sorted, d, m * sizeof *d);
                    qsort(sorted, m, sizeof *sorted, cmp_d);
                    double med = m % 2 ? sorted[m / 2]
                                       : (sorted[m / 2 - 1] + sorted[m / 2]) / 2;
                    double pw = 0;
                    for (size_t i = 0; i < m; i++)
                        if (fabs(d[i] - med) > pw)
                            pw = fabs(d[i] - med);
                    if (pw > worst[c != 0])
                        worst[c != 0] = pw;
                    free(sorted);
                }
    free(d);
}

static size_t count_kind(const ofm_quality *q, ofm_quality_kind k)
{
    size_t n = 0;
    for (size_t i = 0; q && i < q->nentries; i++)
        n += q->entries[i].kind == k;
    return n;
}

static ofm_trial *copy_trial(const ofm_trial *t)
{
    ofm_error err;
    ofm_trial *c = ofm_trial_new(t->nframes, t->rate, t->first_frame);
    for (size_t m = 0; m < t->nmarkers; m++) {
        double *x = ofm_trial_add_marker(c, t->names[m], &err);
        memcpy(x, t->xyz + m * t->nframes * 3, t->nframes * 3 * sizeof *x);
    }
    return c;
}

static int same_quality(const ofm_quality *a, const ofm_quality *b)
{
    if (!a || !b || a->nentries != b->nentries || a->nframes != b->nframes ||
        a->first_frame != b->first_frame || a->valid_frames != b->valid_frames)
        return 0;
    for (size_t i = 0; i < a->nentries; i++) {
        const ofm_quality_entry *x = &a->entries[i], *y = &b->entries[i];
        if (strcmp(x->name, y->name) || x->kind != y->kind ||
            x->nframes != y->nframes || x->nranges != y->nranges ||
            fabs(x->worst - y->worst) > 1e-3 * (1 + x->worst))
            return 0;
        for (size_t r = 0; r < x->nranges; r++)
            if (x->ranges[r].first != y->ranges[r].first ||
                x->ranges[r].last != y->ranges[r].last)
                return 0;
    }
    return 1;
}

static ofm_outputs *run(const ofm_trial *t, const ofm_calib *cal,
                        const ofm_settings *over)
{
    ofm_error err;
    ofm_outputs *o = NULL;
    if (ofm_process_dynamic(t, cal, over, &o, &err) != OFM_OK) {
        fprintf(stderr, "process: %s\n", err.msg);
        return NULL;
    }
    return o;
}

/* Max |a - b| of a channel over the frames other than skip (index). */
static double channel_change(const ofm_outputs *a, const ofm_outputs *b,
                             const char *name, size_t skip)
{
    const ofm_channel *x = ofm_outputs_find(a, name),
                      *y = ofm_outputs_find(b, name);
    double worst = 0;
    for (size_t i = 0; x && y && i < a->nframes; i++)
        for (int k = 0; i != skip && k < 3; k++) {
            double d = fabs(x->xyz[3 * i + k] - y->xyz[3 * i + k]);
            if (d > worst)
                worst = d;
        }
    return worst;
}

/* Stream in blocks of `block` frames: its quality equals `want`. */
static void check_stream(const ofm_trial *t, const ofm_calib *cal,
                         const ofm_settings *over, size_t block,
                         const ofm_quality *want)
{
    ofm_error err;
    ofm_c3d *c = NULL;
    ofm_stream *st = NULL;
    CHECK(ofm_synth_trial_to_c3d(t, &cal->settings, &c, &err) == OFM_OK);
    CHECK(ofm_stream_open_c3d(c, "t", cal, over, block, &st, &err) == OFM_OK);
    const ofm_outputs *b = NULL;
    size_t blocks = 0;
    CHECK(ofm_stream_quality(st) == NULL);
    while (ofm_stream_next(st, &b, &err) == OFM_OK && b)
        blocks++;
    CHECK(blocks > 1);
    CHECK_MSG(same_quality(ofm_stream_quality(st), want),
              "stream in blocks of %zu: same quality as the whole trial",
              block);
    ofm_stream_close(st);
    ofm_c3d_free(c);
}

/* The OFM_QUALITY group round trip, also through a file. */
static void check_c3d_round_trip(const ofm_quality *q, const ofm_trial *t,
                                 const ofm_settings *s)
{
    ofm_error err;
    ofm_c3d *c = NULL, *back = NULL;
    ofm_quality *r = NULL;
    CHECK(ofm_synth_trial_to_c3d(t, s, &c, &err) == OFM_OK);
    CHECK(ofm_quality_from_c3d(c, "x", &r, &err) == OFM_EMODEL);
    CHECK(ofm_quality_to_c3d(q, c, &err) == OFM_OK);
    CHECK(ofm_quality_to_c3d(q, c, &err) == OFM_OK); /* replaces */
    char path[512];
    snprintf(path, sizeof path, "%s/q.c3d", test_tmpdir());
    CHECK(ofm_c3d_write(c, path, &err) == OFM_OK);
    CHECK(ofm_c3d_read(path, &back, &err) == OFM_OK);
    CHECK(ofm_quality_from_c3d(back, path, &r, &err) == OFM_OK);
    CHECK(same_quality(q, r));
    ofm_quality_free(r);
    ofm_c3d_free(back);
    ofm_c3d_free(c);
}

/* Many ranges: the C3D string is cut at a whole range, the count kept. */
static void check_long_ranges(void)
{
    ofm_error err;
    ofm_quality q = {1000, 1, 25, 50, 1000, 0, NULL, ""};
    ofm_quality_entry e;
    memset(&e, 0, sizeof e);
    snprintf(e.name, sizeof e.name, "RHEE");
    e.kind = OFM_QUALITY_OUTLIER;
    e.nframes = 250;
    e.nranges = 250;
    e.ranges = malloc(250 * sizeof *e.ranges);
    for (size_t i = 0; i < 250; i++)
        e.ranges[i].first = e.ranges[i].last = 1 + 4 * (long)i;
    q.nentries = 1;
    q.entries = &e;
    char buf[64];
    size_t need = ofm_quality_ranges_text(&e, 3, buf, sizeof buf);
    CHECK(strcmp(buf, "1, 5, 9, ...") == 0);
    CHECK(need == strlen("1, 5, 9, ..."));
    ofm_trial *t = ofm_trial_new(1000, 100, 1);
    ofm_trial_add_marker(t, "X", &err);
    ofm_settings s;
    ofm_settings_init(&s);
    s.marker_diameter = 14;
    ofm_c3d *c = NULL;
    ofm_quality *r = NULL;
    CHECK(ofm_synth_trial_to_c3d(t, &s, &c, &err) == OFM_OK);
    CHECK(ofm_quality_to_c3d(&q, c, &err) == OFM_OK);
    CHECK(ofm_quality_from_c3d(c, "x", &r, &err) == OFM_OK);
    CHECK(r && r->nentries == 1 && r->entries[0].nframes == 250);
    CHECK(r && r->entries[0].nranges > 10 && r->entries[0].nranges < 250);
    for (size_t i = 0; r && i < r->entries[0].nranges; i++)
        CHECK(r->entries[0].ranges[i].first == 1 + 4 * (long)i);
    ofm_quality_free(r);
    ofm_c3d_free(c);
    ofm_trial_free(t);
    free(e.ranges);
}

/* One trial: clean, one heel sample 3 m off, a gap REPLACE4 fills, the
 * same with GapFill, and all markers missing. */
static void check_trial(const char *what, const ofm_trial *dyn,
                        const ofm_calib *cal, double natural[2])
{
    ofm_settings over;
    ofm_settings_init(&over);
    ofm_trial *t = copy_trial(dyn);
    natural_departure(t, natural);
    ofm_outputs *clean = run(t, cal, NULL);
    CHECK(clean && clean->quality);
    if (!clean || !clean->quality)
        return;
    const ofm_quality *q0 = clean->quality;
    CHECK_MSG(count_kind(q0, OFM_QUALITY_OUTLIER) == 0,
              "%s: no outlier in the clean trial", what);
    CHECK(q0->nframes == t->nframes && q0->first_frame == t->first_frame);
    CHECK(count_kind(q0, OFM_QUALITY_INVALID) == clean->nchannels);
    for (size_t i = 0; i < clean->nchannels; i++)
        CHECK(strcmp(q0->entries[i].name, clean->channels[i].name) == 0);

    /* one heel sample moved 3 m */
    size_t bad = t->nframes / 3;
    long frame = t->first_frame + (long)bad;
    marker(t, "RHEE")[3 * bad] += 3000;
    ofm_outputs *o = run(t, cal, NULL);
    const ofm_quality *q = o ? o->quality : NULL;
    const ofm_quality_entry *e = ofm_quality_find(q, "RHEE",
                                                  OFM_QUALITY_OUTLIER);
    CHECK_MSG(e != NULL, "%s: RHEE flagged", what);
    CHECK(count_kind(q, OFM_QUALITY_OUTLIER) == 1); /* its mates are not */
    CHECK(e && e->nframes == 1 && e->nranges == 1 &&
          e->ranges[0].first == frame && e->ranges[0].last == frame);
    CHECK(e && e->worst > 1000 && e->worst < 3100);
    double ch = channel_change(clean, o, "RHFTBA", bad);
    double ch2 = channel_change(clean, o, "RFFHFA", bad);
    printf("%s: RHEE +3 m in frame %ld changes RHFTBA by up to %.2f deg, "
           "RFFHFA by %.2f deg in the other frames\n", what, frame, ch, ch2);
    CHECK(ch > 0.01); /* REPLACE4 spreads it: the numbers are Vicon's */
    char line[1024], fr[32];
    size_t idx = (size_t)(e - q->entries);
    snprintf(fr, sizeof fr, "%ld", frame);
    CHECK(e && ofm_quality_warning(q, idx, 1, line, sizeof line) > 0 &&
          strstr(line, "RHEE") && strstr(line, fr) &&
          strstr(line, "REPLACE4") && strstr(line, "than 25 mm"));
    CHECK(e && ofm_quality_warning(q, idx, 0, line, sizeof line) > 0 &&
          !strstr(line, "REPLACE4"));
    CHECK(ofm_quality_warning(q, 0, 1, line, sizeof line) == 0 && !line[0]);
    check_stream(t, cal, NULL, 50, q);
    check_c3d_round_trip(q, t, &cal->settings);
    ofm_outputs_free(o);
    marker(t, "RHEE")[3 * bad] -= 3000;

    /* a 12-frame gap in RLCA: REPLACE4 rebuilds exactly those frames */
    double *lca = marker(t, "RLCA");
    size_t g0 = t->nframes / 2;
    double keep[36];
    memcpy(keep, lca + 3 * g0, sizeof keep);
    for (size_t i = 0; i < 36; i++)
        lca[3 * g0 + i] = NAN;
    o = run(t, cal, NULL);
    e = ofm_quality_find(o ? o->quality : NULL, "RLCA", OFM_QUALITY_REPLACE4);
    CHECK_MSG(e && e->nframes == 12 && e->nranges == 1 &&
                  e->ranges[0].first == t->first_frame + (long)g0 &&
                  e->ranges[0].last == t->first_frame + (long)g0 + 11,
              "%s: REPLACE4 rebuilt RLCA in the 12 frames of its gap", what);
    CHECK(o && count_kind(o->quality, OFM_QUALITY_REPLACE4) == 1);
    if (o)
        check_stream(t, cal, NULL, 40, o->quality);
    ofm_outputs_free(o);
    over.replace4 = 0; /* no REPLACE4: nothing rebuilt */
    o = run(t, cal, &over);
    CHECK(o && count_kind(o->quality, OFM_QUALITY_REPLACE4) == 0);
    ofm_outputs_free(o);
    over.replace4 = -1;
    over.gap_fill = 1; /* GapFill fills it first */
    o = run(t, cal, &over);
    e = ofm_quality_find(o ? o->quality : NULL, "RLCA", OFM_QUALITY_GAPFILL);
    CHECK_MSG(e && e->nframes == 12, "%s: GapFill filled RLCA's 12 frames",
              what);
    CHECK(o && count_kind(o->quality, OFM_QUALITY_REPLACE4) == 0);
    if (o)
        check_stream(t, cal, &over, 40, o->quality);
    ofm_outputs_free(o);
    over.gap_fill = -1;
    memcpy(lca + 3 * g0, keep, sizeof keep);

    /* every marker missing: valid_frames 0, every channel in every frame */
    for (size_t i = 0; i < t->nframes * t->nmarkers * 3; i++)
        t->xyz[i] = NAN;
    o = run(t, cal, NULL);
    CHECK(o && o->quality && o->quality->valid_frames == 0);
    for (size_t i = 0; o && i < o->nchannels; i++)
        CHECK(o->quality->entries[i].nframes == t->nframes);
    CHECK(o && ofm_quality_warning(o->quality, 0, 1, line, sizeof line) > 0 &&
          strstr(line, "invalid in every frame"));
    ofm_outputs_free(o);
    ofm_outputs_free(clean);
    ofm_trial_free(t);
}

/* Run `ofm ARGV 2> err` (stdout to the file out when not NULL): the exit
 * status, and the standard error in buf. -1 when OFM_CLI is not set. */
static int run_cli(const char *const *argv, const char *out, char *buf, size_t size)
{
    char err[512];
    snprintf(err, sizeof err, "%s/err.txt", test_tmpdir());
    int st = test_run_cli(argv, out, err);
    char *text = test_read_file(err, NULL);
    snprintf(buf, size, "%s", text ? text : "");
    free(text);
    return st;
}

/* The path of name in the temporary folder (one of four rotating buffers). */
static const char *tmp_path(const char *name)
{
    static char buf[4][600];
    static int next;
    char *p = buf[next++ % 4];
    snprintf(p, sizeof buf[0], "%s/%s", test_tmpdir(), name);
    return p;
}

static int exists(const char *name)
{
    return test_exists(tmp_path(name));
}

/* The command line: a trial with one heel sample 3 m off warns (naming
 * RHEE and the frame) and exits 0 with the OFM_QUALITY entry in its
 * output; a trial with no valid output frame exits 5 and writes nothing. */
static void check_cli(const ofm_synth *sy)
{
    ofm_error err;
    char path[600], line[8192];
    if (!getenv("OFM_CLI")) {
        printf("command line: skipped (OFM_CLI not set)\n");
        return;
    }
    snprintf(path, sizeof path, "%s/s.c3d", test_tmpdir());
    char dpath[600];
    snprintf(dpath, sizeof dpath, "%s/d.c3d", test_tmpdir());
    ofm_trial *t = copy_trial(sy->dyn);
    size_t bad = 40;
    marker(t, "RHEE")[3 * bad] += 3000;
    ofm_synth s2 = *sy;
    s2.dyn = t;
    CHECK(ofm_synth_write(&s2, path, dpath, &err) == OFM_OK);
    const char *argv1[] = {"ofm", "process", "--static", path, "--dynamic", dpath,
                           "-o", tmp_path("o.c3d"), NULL};
    int rc = run_cli(argv1, NULL, line, sizeof line);
    char fr[64], want[700];
    snprintf(fr, sizeof fr, "in 1 of %zu frames: %ld;", t->nframes,
             t->first_frame + (long)bad);
    snprintf(want, sizeof want, "warning: %s: marker RHEE departs", dpath);
    CHECK_MSG(rc == 0 && strstr(line, want) && strstr(line, fr),
              "ofm process warns of RHEE (rc %d): %s", rc, line);
    ofm_c3d *o = NULL;
    ofm_quality *q = NULL;
    snprintf(path, sizeof path, "%s/o.c3d", test_tmpdir());
    CHECK(ofm_c3d_read(path, &o, &err) == OFM_OK);
    CHECK(o && ofm_quality_from_c3d(o, path, &q, &err) == OFM_OK);
    const ofm_quality_entry *e = ofm_quality_find(q, "RHEE",
                                                  OFM_QUALITY_OUTLIER);
    CHECK(e && e->nframes == 1 &&
          e->ranges[0].first == t->first_frame + (long)bad);
    CHECK(q && q->valid_frames == t->nframes);
    ofm_quality_free(q);
    ofm_c3d_free(o);
    /* no valid frame: every marker of the walking trial missing */
    snprintf(path, sizeof path, "%s/s.c3d", test_tmpdir());
    for (size_t i = 0; i < t->nframes * t->nmarkers * 3; i++)
        t->xyz[i] = NAN;
    CHECK(ofm_synth_write(&s2, path, dpath, &err) == OFM_OK);
    const char *argv2[] = {"ofm", "process", "--static", path, "--dynamic", dpath,
                           "-o", tmp_path("none.c3d"), "--csv", tmp_path("none.csv"),
                           NULL};
    rc = run_cli(argv2, NULL, line, sizeof line);
    CHECK_MSG(rc == 5 && strstr(line, "no output frame is valid") &&
                  strstr(line, dpath),
              "ofm process: all invalid -> exit 5 (rc %d): %s", rc, line);
    CHECK(!exists("none.c3d") && !exists("none.csv"));
    /* batch: that trial fails with the reason, nothing written */
    CHECK(plat_mkdir_p(tmp_path("lab/s")) == 0 &&
          test_copy_file(path, tmp_path("lab/s/static.c3d")) == 0 &&
          test_copy_file(dpath, tmp_path("lab/s/d.c3d")) == 0);
    const char *argv3[] = {"ofm", "batch", tmp_path("lab"), NULL};
    snprintf(path, sizeof path, "%s/batch.txt", test_tmpdir());
    rc = run_cli(argv3, path, line, sizeof line);
    char *bt = test_read_file(path, NULL);
    CHECK_MSG(rc == 1 && bt && strstr(bt, "failed 1") &&
                  strstr(bt, "lab/s/d.c3d: ") &&
                  strstr(bt, "no output frame is valid") &&
                  !exists("lab/s/d.ofm.c3d"),
              "batch: the all-invalid trial fails (rc %d): %s", rc,
              bt ? bt : "");
    free(bt);
    /* the library, CSV only (as Python's dynamic_to_files(csv=...)) */
    ofm_c3d *c = NULL;
    ofm_calib *cal = NULL;
    CHECK(ofm_calibrate(sy->stat, &sy->settings, &cal, &err) == OFM_OK);
    CHECK(ofm_synth_trial_to_c3d(t, &sy->settings, &c, &err) == OFM_OK);
    snprintf(path, sizeof path, "%s/only.csv", test_tmpdir());
    q = NULL;
    rc = ofm_process_c3d_files_q(c, "d.c3d", cal, NULL, NULL, path, 0, NULL, 0,
                                 &q, &err);
    CHECK_MSG(rc == OFM_EMODEL && !exists("only.csv") && q &&
                  q->valid_frames == 0,
              "CSV only: OFM_EMODEL and no file (rc %d)", rc);
    ofm_quality_free(q);
    /* C3D and CSV outputs naming one file: refused before anything runs */
    char same[700];
    snprintf(path, sizeof path, "%s/same.out", test_tmpdir());
    snprintf(same, sizeof same, "%s/./same.out", test_tmpdir());
    rc = ofm_process_c3d_files(c, "d.c3d", cal, NULL, path, same, 0, NULL, 0,
                               &err);
    CHECK_MSG(rc == OFM_EUSAGE && strstr(err.msg, "same file") &&
                  !exists("same.out"),
              "C3D and CSV outputs the same file: rc %d", rc);
    ofm_calib_free(cal);
    ofm_c3d_free(c);
    ofm_trial_free(t);
}

/* The bounds keep a margin of at least 2.5x over a clean trial. */
static void check_natural(const char *what, const double nat[2])
{
    printf("%s: largest natural departure %.2f mm tibia (bound %.0f), "
           "%.2f mm feet (bound %.0f)\n", what, nat[0],
           OFM_QUALITY_OUTLIER_TIBIA_MM, nat[1], OFM_QUALITY_OUTLIER_MM);
    CHECK(nat[0] < OFM_QUALITY_OUTLIER_TIBIA_MM / 2.5);
    CHECK(nat[1] < OFM_QUALITY_OUTLIER_MM / 2.5);
}

int main(void)
{
    ofm_error err;
    check_long_ranges();

    ofm_synth_opts so;
    ofm_synth_opts_init(&so);
    so.noise_mm = 0.5;
    ofm_synth *sy = NULL;
    CHECK(ofm_synth_make(&so, &sy, &err) == OFM_OK);
    ofm_calib *cal = NULL;
    CHECK(ofm_calibrate(sy->stat, &sy->settings, &cal, &err) == OFM_OK);
    double nat[2];
    check_trial("synthetic", sy->dyn, cal, nat);
    check_natural("synthetic", nat);
    check_cli(sy);
    ofm_calib_free(cal);
    ofm_synth_free(sy);

    if (!test_shared_dir()) {
        printf("Default: skipped (set OFM_SHARED or put the shared folder "
               "beside the checkout)\n");
        return test_finish();
    }
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL, *td = NULL;
    ofm_settings s;
    ru_load("static.c3d", &cs, &ts, &s);
    ru_load("dynamic.c3d", &cd, &td, NULL);
    cal = NULL;
    CHECK(ofm_calibrate(ts, &s, &cal, &err) == OFM_OK);
    if (cal) {
        check_trial("Default", td, cal, nat);
        check_natural("Default", nat);
    }
    ofm_calib_free(cal);
    ofm_trial_free(ts);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    return test_finish();
}
