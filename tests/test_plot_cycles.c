/*
 * test_plot_cycles.c — `ofm plot` normalises to the gait cycle when the
 * file has foot-strike events, one curve per cycle.
 *
 * Vicon's processed Default trial (frames 191-395 at 100 Hz) is given an
 * EVENT group by hand: Right foot strikes at frames 200, 300 and Left at
 * 250, 350 (EVENT:TIMES = (minutes, seconds), time 0 = frame 1). One cycle
 * per side spans 101 frames, so each curve must have 101 points; x runs
 * over the whole panel (0 to 100 %).
 */
#include "ofm/c3d.h"
#include "platform/platform.h"
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *slurp(const char *path)
{
    return test_read_file(path, NULL);
}

/* Polylines in svg and the number of points of each (up to max). */
static size_t polylines(const char *svg, size_t *npts, size_t max)
{
    size_t n = 0;
    const char *p = svg;
    while ((p = strstr(p, "<polyline")) != NULL) {
        const char *q = strstr(p, "points=\"");
        if (!q)
            break;
        q += 8;
        size_t k = 1;
        for (; *q && *q != '"'; q++)
            k += *q == ' ';
        if (n < max)
            npts[n] = k;
        n++;
        p = q;
    }
    return n;
}

static int add_events(ofm_c3d *c, int with_left, ofm_error *err)
{
    const char *ctx[4] = {"Right", "Right", "Left", "Left"};
    const char *lab[4] = {"Foot Strike", "Foot Strike", "Foot Strike",
                          "Foot Strike"};
    int frames[4] = {200, 300, 250, 350};
    size_t n = with_left ? 4 : 2;
    float times[8];
    for (size_t i = 0; i < n; i++) {
        times[2 * i] = 0.0f;
        times[2 * i + 1] = (float)((frames[i] - 1) / 100.0);
    }
    int dims[2] = {2, (int)n};
    if (ofm_c3d_set_strings(c, "EVENT", "CONTEXTS", n, ctx, err) ||
        ofm_c3d_set_strings(c, "EVENT", "LABELS", n, lab, err) ||
        ofm_c3d_set_param(c, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 2, dims,
                          times, err))
        return -1;
    return 0;
}

static char *plot(const char *cli, const char *in, const char *out,
                  const char *extra)
{
    /* extra: "", "--flag" or "--flag VALUE" */
    char flag[64];
    const char *argv[] = {"ofm", "plot", in, "-o", out, NULL, NULL, NULL};
    const char *sp = strchr(extra, ' ');
    snprintf(flag, sizeof flag, "%.*s", sp ? (int)(sp - extra) : (int)strlen(extra), extra);
    if (*extra) {
        argv[5] = flag;
        argv[6] = sp ? sp + 1 : NULL;
    }
    int rc = -1;
    CHECK(plat_run(cli, argv, NULL, &rc) == 0);
    CHECK_MSG(rc == 0, "ofm plot %s -o %s %s -> %d", in, out, extra, rc);
    return rc == 0 ? slurp(out) : NULL;
}

int main(void)
{
    const char *cli = getenv("OFM_CLI");
    if (!cli)
        test_skip("OFM_CLI not set");
    if (!test_shared_dir())
        test_skip("shared data not found");
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(test_shared_path("data/openofm/Default/dynamic_processed.c3d"),
                     &c, &err) != 0)
        test_skip("Default/dynamic_processed.c3d not readable");
    CHECK(c->first_frame == 191 && c->nframes == 205);

    char both[4096], right[4096], out[4096];
    snprintf(both, sizeof both, "%s/both.c3d", test_tmpdir());
    snprintf(right, sizeof right, "%s/right.c3d", test_tmpdir());
    CHECK(add_events(c, 1, &err) == 0);
    CHECK_MSG(ofm_c3d_write(c, both, &err) == 0, "%s", err.msg);
    ofm_c3d_free(c);
    c = NULL;
    CHECK(ofm_c3d_read(test_shared_path("data/openofm/Default/dynamic_processed.c3d"),
                       &c, &err) == 0);
    CHECK(add_events(c, 0, &err) == 0);
    CHECK_MSG(ofm_c3d_write(c, right, &err) == 0, "%s", err.msg);
    ofm_c3d_free(c);

    size_t npts[64];
    snprintf(out, sizeof out, "%s/both.svg", test_tmpdir());
    char *svg = plot(cli, both, out, "");
    if (svg) {
        CHECK(strstr(svg, "% gait cycle") != NULL);
        size_t n = polylines(svg, npts, 64);
        CHECK_MSG(n == 30, "%zu polylines, want 5 rows x 3 planes x 2 sides", n);
        for (size_t i = 0; i < n && i < 64; i++)
            CHECK_MSG(npts[i] == 101, "polyline %zu has %zu points", i, npts[i]);
        free(svg);
    }

    /* only right strikes: both sides cannot be normalised -> frames */
    snprintf(out, sizeof out, "%s/right-both.svg", test_tmpdir());
    svg = plot(cli, right, out, "");
    if (svg) {
        CHECK(strstr(svg, "% gait cycle") == NULL);
        CHECK(strstr(svg, ">frame</text>") != NULL);
        CHECK(polylines(svg, npts, 64) == 30);
        CHECK(npts[0] == 205);
        free(svg);
    }
    /* ... but the right side alone can */
    snprintf(out, sizeof out, "%s/right-r.svg", test_tmpdir());
    svg = plot(cli, right, out, "--side R");
    if (svg) {
        CHECK(strstr(svg, "% gait cycle") != NULL);
        CHECK(polylines(svg, npts, 64) == 15);
        CHECK(npts[0] == 101);
        free(svg);
    }
    /* --frames overrides the events */
    snprintf(out, sizeof out, "%s/frames.svg", test_tmpdir());
    svg = plot(cli, both, out, "--frames");
    if (svg) {
        CHECK(strstr(svg, "% gait cycle") == NULL);
        CHECK(polylines(svg, npts, 64) == 30);
        free(svg);
    }
    return test_finish();
}
