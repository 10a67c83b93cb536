/*
 * test_harden_gait.c — the gait commands (events, cycles, norms, report)
 * on hostile and odd inputs, as a user or an attacker gives them: the
 * documented exit codes, nothing skipped or counted twice without a word,
 * CSV cells a spreadsheet would run, nonsense cycles left out of means.
 *
 * Every input is made here from the synthetic demo trial (`ofm demo`,
 * 330 frames at 100 Hz, processed with v1.0; docs/synthetic.md), so
 * nothing needs ../shared. Expected values are set by construction (the
 * events written, the paths given), never taken from the program's output.
 */
#include "ofm/c3d.h"
#include "ofm/gait.h"
#include "platform/platform.h"
#include "testutil.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *tmp;
static char walk[1024];   /* the processed demo trial, with events */
static char stat_c3d[1100], dyn_c3d[1100];
static char out_txt[1024], err_txt[1024];

/* Run the CLI with the NULL-terminated arguments after a0 ("ofm" is
 * argv[0]); stdout to out_txt, stderr to err_txt. The exit status. */
static int ofm(const char *a0, ...)
{
    const char *argv[40];
    int n = 0;
    argv[n++] = "ofm";
    va_list ap;
    va_start(ap, a0);
    for (const char *a = a0; a && n < 39; a = va_arg(ap, const char *))
        argv[n++] = a;
    va_end(ap);
    argv[n] = NULL;
    return test_run_cli(argv, out_txt, err_txt);
}

/* 1 when the last run's stderr holds s. */
static int err_has(const char *s)
{
    char *t = test_read_file(err_txt, NULL);
    int ok = t && strstr(t, s);
    if (!ok)
        printf("  stderr: %s\n", t ? t : "(none)");
    free(t);
    return ok;
}

static const char *tpath(const char *name)
{
    static char buf[8][1024];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tmp, name);
    return buf[k];
}

/* Right strikes at 5, 115, 225, foot offs 71, 181, 291; Left strikes 60,
 * 170, 280, foot offs 126, 236 (test_cycles.c's events). */
static int good_events(ofm_c3d *c, ofm_error *err)
{
    static const int fr[11] = {5, 115, 225, 71, 181, 291, 60, 170, 280, 126, 236};
    const char *ctx[11], *lab[11];
    float times[22];
    for (int i = 0; i < 11; i++) {
        ctx[i] = i < 6 ? "Right" : "Left";
        lab[i] = (i < 6 ? i >= 3 : i >= 9) ? "Foot Off" : "Foot Strike";
        times[2 * i] = 0.0f;
        times[2 * i + 1] = (float)((fr[i] - 1) / 100.0);
    }
    return test_set_events(c, 11, ctx, lab, times, err);
}

static ofm_c3d *read_walk(void)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(walk, &c, &err) != 0) {
        CHECK_MSG(0, "%s: %s", walk, err.msg);
        return NULL;
    }
    return c;
}

/* ---- 1. an unusable EVENT group: exit 4 from every command ------------- */

/* kind 0..4: TIMES NaN, TIMES inf, TIMES beyond 1e7 s, TIMES 3 x N,
 * CONTEXTS shorter than TIMES. */
static int spoil_events(ofm_c3d *c, int kind, ofm_error *err)
{
    if (good_events(c, err))
        return -1;
    float v[33];
    for (int i = 0; i < 22; i++) {
        double d = 0;
        ofm_c3d_param_number(c, "EVENT", "TIMES", (size_t)i, &d);
        v[i] = (float)d;
    }
    if (kind == 0)
        v[5] = NAN;
    else if (kind == 1)
        v[5] = INFINITY;
    else if (kind == 2)
        v[4] = 3e5f; /* minutes: 1.8e7 s */
    if (kind <= 2) {
        int dims[2] = {2, 11};
        return ofm_c3d_set_param(c, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 2, dims, v, err);
    }
    if (kind == 3) {
        int dims[2] = {3, 11};
        for (int i = 22; i < 33; i++)
            v[i] = 0.5f;
        return ofm_c3d_set_param(c, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 2, dims, v, err);
    }
    const char *ctx[2] = {"Right", "Right"};
    return ofm_c3d_set_strings(c, "EVENT", "CONTEXTS", 2, ctx, err);
}

static void check_event_codes(void)
{
    static const char *const what[5] = {"NaN time", "infinite time", "time beyond 1e7 s",
                                        "TIMES 3 x N", "CONTEXTS short"};
    for (int kind = 0; kind < 5; kind++) {
        ofm_c3d *c = read_walk();
        ofm_error err;
        if (!c)
            return;
        char name[64];
        snprintf(name, sizeof name, "badev%d.c3d", kind);
        const char *p = tpath(name);
        CHECK(spoil_events(c, kind, &err) == 0);
        CHECK(ofm_c3d_write(c, p, &err) == 0);
        ofm_c3d_free(c);
        int rc = ofm("events", p, NULL);
        CHECK_MSG(rc == 4, "%s: ofm events exit %d, want 4", what[kind], rc);
        rc = ofm("cycles", p, "-o", tpath("bad.csv"), NULL);
        CHECK_MSG(rc == 4 && err_has("EVENT:"), "%s: ofm cycles exit %d, want 4", what[kind],
                  rc);
        rc = ofm("report", p, "-o", tpath("bad.html"), NULL);
        CHECK_MSG(rc == 4 && err_has("EVENT:"), "%s: ofm report exit %d, want 4", what[kind],
                  rc);
        rc = ofm("norms", "build", p, "-o", tpath("bad_band.csv"), NULL);
        CHECK_MSG(rc == 4 && err_has("EVENT:"), "%s: ofm norms build exit %d, want 4",
                  what[kind], rc);
        CHECK(!test_exists(tpath("bad.csv")) && !test_exists(tpath("bad.html")) &&
              !test_exists(tpath("bad_band.csv")));
    }
}

/* More events than an EVENT group holds: a data limit (exit 4 and a
 * message saying so), not a usage error; `ofm process` counts the trial's
 * own events right when detection would add too many. */
static void check_event_limit(void)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(dyn_c3d, &c, &err) != 0) {
        CHECK_MSG(0, "%s: %s", dyn_c3d, err.msg);
        return;
    }
    enum { NGEN = 250 };
    static const char *ctx[NGEN], *lab[NGEN];
    static float times[2 * NGEN];
    for (int i = 0; i < NGEN; i++) {
        ctx[i] = "General";
        lab[i] = "Event";
        times[2 * i] = 0.0f;
        times[2 * i + 1] = (float)(0.01 * (i + 1));
    }
    CHECK(test_set_events(c, NGEN, ctx, lab, times, &err) == 0);
    const char *many = tpath("many_events.c3d");
    CHECK(ofm_c3d_write(c, many, &err) == 0);
    ofm_c3d_free(c);
    /* the 250 kept, the demo's 3 strides detected on top: more than 255 */
    int rc = ofm("events", many, "-o", tpath("many_out.c3d"), NULL);
    CHECK_MSG(rc == 4 && err_has("255"), "ofm events: %d events over the limit: exit %d, want 4",
              NGEN, rc);
    CHECK(!test_exists(tpath("many_out.c3d")));
    rc = ofm("process", "--static", stat_c3d, "--dynamic", many, "-o", tpath("many_proc.c3d"),
             NULL);
    CHECK_MSG(rc == 0, "ofm process with %d events: exit %d", NGEN, rc);
    CHECK_MSG(err_has("kept the trial's 250 events") && err_has("255"),
              "ofm process says how many events the trial has and why none were added");
    /* the output holds the trial's own 250 */
    c = NULL;
    if (ofm_c3d_read(tpath("many_proc.c3d"), &c, &err) == 0) {
        ofm_events ev;
        CHECK(ofm_events_read(c, &ev, &err) == 0 && ev.n == NGEN);
        ofm_events_free(&ev);
        ofm_c3d_free(c);
    } else {
        CHECK_MSG(0, "many_proc.c3d: %s", err.msg);
    }
}

/* ---- 9. nonsense in, nonsense flagged ---------------------------------- */

/* The text file src with its line `line` (1-based) replaced by repl, as
 * dst. 0 on success. */
static int edit_line(const char *src, const char *dst, int line, const char *repl)
{
    size_t n = 0;
    char *t = test_read_file(src, &n);
    if (!t)
        return -1;
    char *a = t;
    for (int k = 1; k < line && a; k++) {
        a = strchr(a, '\n');
        a = a ? a + 1 : NULL;
    }
    int rc = -1;
    if (a) {
        char *b = strchr(a, '\n');
        size_t head = (size_t)(a - t), rl = strlen(repl), tail = b ? n - (size_t)(b - t) : 0;
        char *o = malloc(head + rl + tail + 1);
        if (o) {
            memcpy(o, t, head);
            memcpy(o + head, repl, rl);
            if (b)
                memcpy(o + head + rl, b, tail);
            rc = test_write_file(dst, o, head + rl + tail);
            free(o);
        }
    }
    free(t);
    return rc;
}

/* Line number (1-based) of the first line of file starting with s, or 0. */
static int line_of(const char *path, const char *s)
{
    char *t = test_read_file(path, NULL);
    int k = 1, found = 0;
    for (char *a = t; a && *a && !found; k++) {
        if (strncmp(a, s, strlen(s)) == 0)
            found = k;
        a = strchr(a, '\n');
        a = a ? a + 1 : NULL;
    }
    free(t);
    return found;
}

static void check_nonsense_cycles(void)
{
    /* Right strikes 5, 7 (a stride of 0.02 s: cadence 6000 steps/min),
     * 115, 225; Left as good_events */
    ofm_c3d *c = read_walk();
    ofm_error err;
    if (!c)
        return;
    static const int fr[12] = {5, 7, 115, 225, 71, 181, 291, 60, 170, 280, 126, 236};
    const char *ctx[12], *lab[12];
    float times[24];
    for (int i = 0; i < 12; i++) {
        ctx[i] = i < 7 ? "Right" : "Left";
        lab[i] = (i < 7 ? i >= 4 : i >= 10) ? "Foot Off" : "Foot Strike";
        times[2 * i] = 0.0f;
        times[2 * i + 1] = (float)((fr[i] - 1) / 100.0);
    }
    CHECK(test_set_events(c, 12, ctx, lab, times, &err) == 0);
    const char *p = tpath("short_stride.c3d");
    CHECK(ofm_c3d_write(c, p, &err) == 0);
    ofm_c3d_free(c);
    CHECK(ofm("cycles", p, "--json", NULL) == 0);
    char *json = test_read_file(out_txt, NULL);
    CHECK_MSG(json && strstr(json, "\"side\": \"Right\", \"cycle\": 1, \"channel\": \"TIBA\", "
                                   "\"reason\": \"stride 0.02 s"),
              "the 0.02 s stride is left out of the means, with the reason");
    CHECK_MSG(json && strstr(json, "\"Right\": {\"stride_time_s\": {\"n\": 2, \"mean\": 1.09,"),
              "the Right spatio-temporal means: its 2 real cycles, (108 + 110 frames) / 2 = "
              "1.09 s, not 3");
    free(json);
    CHECK(err_has("Right cycle 1 left out of the TIBA mean: stride 0.02 s"));
    CHECK(ofm("report", p, "-o", tpath("short_stride.html"), NULL) == 0);
    char *html = test_read_file(tpath("short_stride.html"), NULL);
    CHECK_MSG(html && strstr(html, "not a gait cycle"), "the report says why the cycle is out");
    free(html);
    /* a band: 4 cycles (2 a side), not 5 */
    CHECK(ofm("norms", "build", p, "-o", tpath("short_band.csv"), NULL) == 0);
    char *band = test_read_file(tpath("short_band.csv"), NULL);
    CHECK_MSG(band && strstr(band, "# cycles,4\n"), "the band counts 4 cycles");
    free(band);
}

static void check_band_readers(void)
{
    char csv[1100], gcd[1100];
    snprintf(csv, sizeof csv, "%s", tpath("band.csv"));
    snprintf(gcd, sizeof gcd, "%s", tpath("band.gcd"));
    CHECK(ofm("norms", "build", walk, "-o", csv, NULL) == 0);
    CHECK(ofm("norms", "build", walk, "-o", gcd, NULL) == 0);
    int row = line_of(csv, "Both,TIBA,X,");
    int var = line_of(gcd, "!LeftTIBAX");
    CHECK(row > 0 && var > 0);
    /* the demo's kinetics end where the next contact lands off the plates,
     * so a point of some kinetic curve has no cycle: the .csv band keeps
     * such a curve with the point empty, the .gcd (which cannot say so)
     * leaves it out and names it on stderr; the angles are in both */
    char name[64] = "", comp = 0;
    {
        char *t = test_read_file(csv, NULL);
        for (char *a = t; a && *a && !name[0];) {
            char nm[64], c;
            int pt, used = 0;
            if (sscanf(a, "Both,%63[A-Za-z],%c,%d,%n", nm, &c, &pt, &used) == 3 && used &&
                a[used] == ',') { /* an empty mean */
                snprintf(name, sizeof name, "%s", nm);
                comp = c;
            }
            a = strchr(a, '\n');
            a = a ? a + 1 : NULL;
        }
        free(t);
    }
    CHECK_MSG(name[0], "the demo's band has no curve with an empty point");
    if (name[0]) {
        char head[96], said[96];
        snprintf(head, sizeof head, "!Left%s%c\n", name, comp);
        snprintf(said, sizeof said, "%s %c", name, comp);
        CHECK_MSG(line_of(gcd, head) == 0, "%s is in the .gcd", head);
        CHECK_MSG(err_has("warning") && err_has("left out") && err_has(said),
                  "the .gcd's left-out %s is not named on stderr", said);
    }
    CHECK(line_of(gcd, "!LeftKneeAnglesX") > 0);
    struct {
        const char *name, *src, *line, *want;
        int edit, at; /* the line edited, the line the error names */
    } cases[] = {
        {"neg_sd.csv", csv, "Both,TIBA,X,0,1.5,-2,4", "SD -2 is negative", row, row},
        {"trailing.csv", csv, "Both,TIBA,X,0,1.5,2x,4", "expected side", row, row},
        {"columns.csv", csv, "Both,TIBA,X,0,1.5,2,4,5", "expected side", row, row},
        {"short.csv", csv, "Both,TIBA,X,0,1.5", "expected side", row, row},
        {"neg_sd.gcd", gcd, "1.5 -2", "negative", var + 1, var + 1},
        {"trailing.gcd", gcd, "1.5 2 degrees", "text after the numbers", var + 1, var + 1},
        {"columns.gcd", gcd, "1.5 2 3", "more than two numbers", var + 1, var + 1},
        /* the curve's first line one number, the next two */
        {"mixed.gcd", gcd, "1.5", "not as many numbers", var + 1, var + 2},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char dst[1100];
        snprintf(dst, sizeof dst, "%s", tpath(cases[i].name));
        CHECK(edit_line(cases[i].src, dst, cases[i].edit, cases[i].line) == 0);
        int rc = ofm("report", walk, "--norms", dst, "-o", tpath("band_report.html"), NULL);
        char where[1200];
        snprintf(where, sizeof where, "%s:%d:", dst, cases[i].at);
        CHECK_MSG(rc == 4 && err_has(where) && err_has(cases[i].want),
                  "%s: exit %d, want 4 with '%s' and '%s'", cases[i].name, rc, where,
                  cases[i].want);
    }
    /* a band without a recorded model version: drawn, with a warning on stderr */
    int vl = line_of(gcd, "!OFMVersion");
    char nov[1100];
    snprintf(nov, sizeof nov, "%s", tpath("nov0.gcd"));
    CHECK(vl > 0 && edit_line(gcd, nov, vl, "!Unused") == 0 &&
          edit_line(nov, tpath("noversion.gcd"), vl + 1, "7") == 0);
    CHECK(ofm("report", walk, "--norms", tpath("noversion.gcd"), "-o",
              tpath("band_report.html"), NULL) == 0);
    CHECK_MSG(err_has("warning") && err_has("no model version"),
              "a band without a model version is warned about on stderr");
}

/* --points 10001: the report's size does not grow with the points drawn */
static void check_report_size(void)
{
    const char *r101 = tpath("r101.html"), *r10001 = tpath("r10001.html");
    CHECK(ofm("report", walk, "-o", r101, NULL) == 0);
    CHECK(ofm("report", walk, "-o", r10001, "--points", "10001", NULL) == 0);
    size_t a = 0, b = 0;
    char *x = test_read_file(r101, &a), *y = test_read_file(r10001, &b);
    printf("report: %zu bytes at 101 points, %zu at 10,001\n", a, b);
    CHECK_MSG(x && y && b < 3 * a, "report at 10,001 points %zu bytes, at 101 %zu", b, a);
    free(x);
    free(y);
    CHECK(ofm("cycles", walk, "-o", tpath("c.csv"), "--points", "10002", NULL) == 2);
    CHECK(ofm("cycles", walk, "-o", tpath("c.csv"), "--points", "1", NULL) == 2);
}

/* ---- 8. CSV cells a spreadsheet would run ------------------------------ */

/* 1 when text holds line-start or ","-preceded cell exactly. */
static int has_cell(const char *text, const char *cell)
{
    size_t n = strlen(cell);
    for (const char *p = strstr(text, cell); p; p = strstr(p + 1, cell))
        if ((p == text || p[-1] == ',' || p[-1] == '\n') &&
            (p[n] == ',' || p[n] == '\n' || p[n] == '\0'))
            return 1;
    return 0;
}

static void check_csv_cells(void)
{
    /* trials named as formulas (names Windows allows too) */
    static const char *const names[5] = {"=HYPERLINK(1).c3d", "+1.c3d", "-cmd.c3d",
                                          "@SUM(1,2).c3d", "a,b.c3d"};
    static const char *const want[5] = {"\"'=HYPERLINK(1).c3d\"", "\"'+1.c3d\"",
                                        "\"'-cmd.c3d\"", "\"'@SUM(1,2).c3d\"",
                                        "\"a,b.c3d\""};
    char dir[1100];
    snprintf(dir, sizeof dir, "%s", tpath("formulas"));
    CHECK(plat_mkdir(dir) == 0);
    char paths[5][1200];
    for (int i = 0; i < 5; i++) {
        snprintf(paths[i], sizeof paths[i], "%s/%s", dir, names[i]);
        CHECK(test_copy_file(walk, paths[i]) == 0);
    }
    const char *csv = tpath("formulas.csv"), *disc = tpath("formulas_disc.csv");
    CHECK(ofm("cycles", paths[0], paths[1], paths[2], paths[3], paths[4], "-o", csv,
              "--discrete", disc, NULL) == 0);
    char *t = test_read_file(csv, NULL), *d = test_read_file(disc, NULL);
    for (int i = 0; i < 5; i++) {
        CHECK_MSG(t && has_cell(t, want[i]), "cycles.csv: no cell %s", want[i]);
        CHECK_MSG(d && has_cell(d, want[i]), "discrete.csv: no cell %s", want[i]);
    }
    /* numbers untouched: negative values stay plain numbers */
    CHECK_MSG(t && strstr(t, ",-") && !strstr(t, "\"'-1") && !strstr(t, "\"'-0") &&
                  !strstr(t, "\"'-2"),
              "a negative value is written as a number");
    free(t);
    free(d);

    /* ofm c3d export: point labels as formulas */
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(dyn_c3d, &c, &err) != 0 || c->npoints < 7) {
        CHECK_MSG(0, "%s", err.msg);
        ofm_c3d_free(c);
        return;
    }
    static const char *const labels[7] = {"=1+2", "@A", "-LASI", "\tT", "-12", "a,b", "=1+2"};
    for (int i = 0; i < 7; i++) {
        free(c->point_labels[i]);
        c->point_labels[i] = malloc(strlen(labels[i]) + 1);
        if (c->point_labels[i])
            memcpy(c->point_labels[i], labels[i], strlen(labels[i]) + 1);
    }
    const char *lab = tpath("labels.c3d"), *exp = tpath("labels.csv");
    CHECK(ofm_c3d_write(c, lab, &err) == 0);
    ofm_c3d_free(c);
    CHECK(ofm("c3d", "export", lab, "-o", exp, NULL) == 0);
    t = test_read_file(exp, NULL);
    char *nl = t ? strchr(t, '\n') : NULL;
    if (nl)
        nl[1] = '\0'; /* the header */
    static const char *const cells[8] = {"\"'=1+2_X\"", "\"'@A_Y\"", "\"'-LASI_Z\"",
                                         "\\x09T_X", "\"'-12_X\"", "\"a,b_X\"",
                                         "\"'=1+2_2_X\"", "frame"};
    for (int i = 0; i < 8; i++)
        CHECK_MSG(t && has_cell(t, cells[i]), "c3d export header lacks %s: %.300s", cells[i],
                  t ? t : "");
    free(t);
}

/* ---- 4, 5. trials named relative to their session; one file once ------- */

/* dst: the demo trial with its events and no SUBJECTS:NAMES (subjects are
 * then told apart by folder). */
static void write_anonymous(const char *dst)
{
    ofm_c3d *c = read_walk();
    ofm_error err;
    if (!c)
        return;
    ofm_c3d_remove_param(c, "SUBJECTS", "NAMES");
    CHECK(ofm_c3d_write(c, dst, &err) == 0);
    ofm_c3d_free(c);
}

static void check_trial_names(void)
{
    char s1[1100], s2[1100], a1[1200], b1[1200], a2[1200], odd[1300];
    snprintf(s1, sizeof s1, "%s", tpath("S1"));
    snprintf(s2, sizeof s2, "%s", tpath("S2"));
    CHECK(plat_mkdir(s1) == 0 && plat_mkdir(s2) == 0);
    snprintf(a1, sizeof a1, "%s/walk.c3d", s1);
    snprintf(b1, sizeof b1, "%s/walk2.c3d", s1);
    snprintf(a2, sizeof a2, "%s/walk.c3d", s2);
    write_anonymous(a1);
    write_anonymous(b1);
    write_anonymous(a2);
    /* S1/walk2.c3d spelled through S2/.. */
    snprintf(odd, sizeof odd, "%s/../S1/walk2.c3d", s2);

    /* one name from two folders: two trials, named from the session */
    const char *csv = tpath("names.csv");
    CHECK(ofm("cycles", a1, a2, "-o", csv, "--json", NULL) == 0);
    char *t = test_read_file(csv, NULL), *j = test_read_file(out_txt, NULL);
    CHECK_MSG(t && has_cell(t, "S1/walk.c3d") && has_cell(t, "S2/walk.c3d"),
              "cycles.csv names S1/walk.c3d and S2/walk.c3d");
    CHECK_MSG(t && !strstr(t, tmp) && !has_cell(t, "walk.c3d"),
              "no absolute path, no ambiguous name in cycles.csv");
    CHECK_MSG(j && strstr(j, "\"name\": \"S1/walk.c3d\"") && strstr(j, "\"name\": \"S2/walk.c3d\""),
              "--json names the two trials apart");
    free(t);
    free(j);
    /* one folder: base names, as before */
    CHECK(ofm("cycles", a1, b1, "-o", csv, NULL) == 0);
    t = test_read_file(csv, NULL);
    CHECK(t && has_cell(t, "walk.c3d") && has_cell(t, "walk2.c3d"));
    free(t);
    /* the report: the tables name S1/..., S2/...; the session is the folder of both */
    const char *html = tpath("names.html");
    CHECK(ofm("report", a1, a2, "-o", html, NULL) == 0);
    char real[4096], want[4200];
    CHECK(plat_realpath(tmp, real, sizeof real) == 0);
    snprintf(want, sizeof want, "<dt>Session</dt><dd>%s</dd>", real);
    char *h = test_read_file(html, NULL);
    CHECK_MSG(h && strstr(h, "S1/walk.c3d") && strstr(h, "S2/walk.c3d"),
              "the report's tables name S1/walk.c3d and S2/walk.c3d");
    CHECK_MSG(h && strstr(h, want), "the report's session is %s", real);
    free(h);

    /* the same file twice, or through "..": refused, counted never twice */
    int rc = ofm("cycles", a1, a1, "-o", csv, NULL);
    CHECK_MSG(rc == 2 && err_has("given twice"), "one file twice: exit %d", rc);
    rc = ofm("norms", "build", b1, odd, "-o", tpath("twice.csv"), NULL);
    CHECK_MSG(rc == 2 && err_has("given twice"), "one file through ..: exit %d", rc);
    rc = ofm("report", a2, a2, "-o", tpath("twice.html"), NULL);
    CHECK_MSG(rc == 2 && err_has("given twice"), "report of one file twice: exit %d", rc);

    /* subjects by canonical folder: S1 (two spellings) and S2 */
    char odd_a1[1300];
    snprintf(odd_a1, sizeof odd_a1, "%s/../S1/walk.c3d", s2);
    const char *band = tpath("subjects.csv");
    CHECK(ofm("norms", "build", odd_a1, b1, a2, "-o", band, NULL) == 0);
    char *b = test_read_file(band, NULL);
    CHECK_MSG(b && strstr(b, "# subjects,2\n"), "2 subjects (S1 twice spelled, S2)");
    free(b);

    /* Windows: the same with its own separator */
    if (plat_path_is_sep('\\')) {
        char w1[1200], w2[1200];
        snprintf(w1, sizeof w1, "%s\\walk.c3d", s1);
        snprintf(w2, sizeof w2, "%s\\walk.c3d", s2);
        CHECK(ofm("norms", "build", w1, w2, "-o", band, NULL) == 0);
        b = test_read_file(band, NULL);
        CHECK_MSG(b && strstr(b, "# subjects,2\n"), "2 subjects from C:\\...\\ paths");
        free(b);
        CHECK(ofm("cycles", w1, w2, "-o", csv, NULL) == 0);
        t = test_read_file(csv, NULL);
        CHECK(t && has_cell(t, "S1/walk.c3d") && has_cell(t, "S2/walk.c3d"));
        free(t);
    }
}

int main(void)
{
    if (!getenv("OFM_CLI"))
        test_skip("OFM_CLI not set");
    tmp = test_tmpdir();
    snprintf(out_txt, sizeof out_txt, "%s/out.txt", tmp);
    snprintf(err_txt, sizeof err_txt, "%s/err.txt", tmp);
    char demo[1024];
    snprintf(demo, sizeof demo, "%s/demo", tmp);
    CHECK_MSG(ofm("demo", demo, "--model", "1.0", NULL) == 0, "ofm demo %s", demo);
    snprintf(stat_c3d, sizeof stat_c3d, "%s/static.c3d", demo);
    snprintf(dyn_c3d, sizeof dyn_c3d, "%s/dynamic.c3d", demo);
    snprintf(walk, sizeof walk, "%s/walk.c3d", tmp);
    {
        ofm_c3d *c = NULL;
        ofm_error err;
        char p[1100];
        snprintf(p, sizeof p, "%s/dynamic-v1.0.c3d", demo);
        CHECK(ofm_c3d_read(p, &c, &err) == 0);
        if (!c)
            return test_finish();
        CHECK(good_events(c, &err) == 0);
        CHECK(ofm_c3d_write(c, walk, &err) == 0);
        ofm_c3d_free(c);
    }
    check_event_codes();
    check_event_limit();
    check_nonsense_cycles();
    check_band_readers();
    check_report_size();
    check_csv_cells();
    check_trial_names();
    return test_finish();
}
