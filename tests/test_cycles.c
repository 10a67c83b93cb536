/*
 * test_cycles.c — `ofm cycles`, `ofm norms build` and the cycle library
 * checked against a separate, straightforward resampling written here.
 *
 * The synthetic demo trial (330 frames at 100 Hz, three strides of 1.1 s,
 * processed with v1.0) is given events by hand: Right foot strikes at
 * frames 5, 115, 225 and foot offs at 71, 181, 291; Left strikes at 60,
 * 170, 280 and foot offs at 126, 236 (EVENT:TIMES = (minutes, seconds),
 * time 0 = frame 1). So each side has two cycles of 110 frames: 101 points
 * fall between frames (step 1.1), foot off at 60 %, stride 1.1 s,
 * cadence 120 / 1.1 steps/min. LHFTBA is made invalid in frames 200-204,
 * inside Left cycle 2 (170-280): its points next to those frames must be
 * empty (never interpolated across), the rest present, and the cycle must
 * be left out of the HFTBA mean with the count of invalid points.
 */
#include "ofm/bands.h"
#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "ofm/cycles.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const int rs[3] = {5, 115, 225}, ro[3] = {71, 181, 291};
static const int ls[3] = {60, 170, 280}, lo[2] = {126, 236};

static int add_events(ofm_c3d *c, ofm_error *err)
{
    const char *ctx[11], *lab[11];
    float times[22];
    size_t n = 0;
    for (int i = 0; i < 3; i++) {
        int fr[4] = {rs[i], ro[i], ls[i], i < 2 ? lo[i] : -1};
        for (int k = 0; k < 4; k++) {
            if (fr[k] < 0)
                continue;
            ctx[n] = k < 2 ? "Right" : "Left";
            lab[n] = k % 2 ? "Foot Off" : "Foot Strike";
            times[2 * n] = 0.0f;
            times[2 * n + 1] = (float)((fr[k] - 1) / 100.0);
            n++;
        }
    }
    return test_set_events(c, n, ctx, lab, times, err);
}

/* The expected value: a straightforward resampling at pct % of the cycle
 * from frame a to frame b (1-based numbers, x 0-based from frame 1). */
static double expect(const double *x, int a, int b, int comp, double pct)
{
    double pos = (a - 1) + (b - a) * pct / 100.0;
    double i0 = floor(pos + 1e-9);
    double w = pos - i0;
    if (w < 1e-7)
        return x[(size_t)i0 * 3 + comp];
    double v0 = x[(size_t)i0 * 3 + comp], v1 = x[((size_t)i0 + 1) * 3 + comp];
    if (isnan(v0) || isnan(v1))
        return NAN;
    return v0 * (1 - w) + v1 * w;
}

/* 1 when the files a and b hold the same bytes. */
static int same_bytes(const char *a, const char *b)
{
    size_t na = 0, nb = 0;
    char *x = test_read_file(a, &na), *y = test_read_file(b, &nb);
    int same = x && y && na == nb && memcmp(x, y, na) == 0;
    free(x);
    free(y);
    return same;
}

int main(void)
{
    const char *cli = getenv("OFM_CLI");
    if (!cli)
        test_skip("OFM_CLI not set");
    const char *tmp = test_tmpdir();
    char path[1024], walk[1024], csv[1024], disc[1024], demo[1024], sink[1024];
    snprintf(demo, sizeof demo, "%s/demo", tmp);
    snprintf(sink, sizeof sink, "%s/sink.txt", tmp); /* output not looked at */
    /* the OFM alone: the counts below are the OFM's channels */
    const char *demo_argv[] = {"ofm", "demo", demo, "--version", "1.0", "--pig", "off", NULL};
    CHECK_MSG(test_run_cli(demo_argv, sink, NULL) == 0, "ofm demo %s", demo);

    ofm_error err;
    ofm_c3d *c = NULL;
    snprintf(path, sizeof path, "%s/demo/dynamic-v1.0.c3d", tmp);
    CHECK(ofm_c3d_read(path, &c, &err) == 0);
    if (!c)
        return test_finish();
    CHECK(c->first_frame == 1 && c->nframes == 330 && c->point_rate == 100.0);
    CHECK(add_events(c, &err) == 0);
    long p = ofm_c3d_channel_index(c, "LHFTBA");
    CHECK(p >= 0);
    for (size_t f = 199; f <= 203; f++) {     /* frames 200-204 */
        float *s = ofm_c3d_sample(c, f, (size_t)p);
        s[0] = s[1] = s[2] = 0.0f;
        s[3] = -1.0f;
    }
    snprintf(walk, sizeof walk, "%s/walk.c3d", tmp);
    CHECK(ofm_c3d_write(c, walk, &err) == 0);

    snprintf(csv, sizeof csv, "%s/cycles.csv", tmp);
    snprintf(disc, sizeof disc, "%s/discrete.csv", tmp);
    snprintf(path, sizeof path, "%s/cycles.json", tmp);
    const char *cycles_argv[] = {"ofm", "cycles", walk, "-o", csv, "--discrete", disc,
                                 "--json", NULL};
    CHECK_MSG(test_run_cli(cycles_argv, path, sink) == 0, "ofm cycles %s > %s", walk, path);

    /* every row against the resampling above */
    char *text = test_read_file(csv, NULL);
    CHECK(text != NULL);
    if (!text)
        return test_finish();
    CHECK(strncmp(text, "trial,side,cycle,channel,component,percent,value\n",
                  49) == 0);
    size_t rows = 0, checked = 0, empty = 0, bad = 0, hftba_gap_empty = 0;
    double worst = 0;
    char *line = strchr(text, '\n') + 1;
    while (line && *line) {
        char *nl = strchr(line, '\n');
        if (nl)
            *nl = '\0';
        char trial[256], side[16], chname[32], comp;
        int cycle;
        double pct;
        int pos = 0;
        if (sscanf(line, "%255[^,],%15[^,],%d,%31[^,],%c,%lf,%n", trial, side,
                   &cycle, chname, &comp, &pct, &pos) != 6) {
            bad++;
            break;
        }
        rows++;
        const char *val = line + pos;
        int right = strcmp(side, "Right") == 0;
        const int *st = right ? rs : ls;
        int a = st[cycle - 1], b = st[cycle];
        char label[48];
        snprintf(label, sizeof label, "%c%s", right ? 'R' : 'L', chname);
        double *x = ofm_c3d_channel(c, label, &err);
        double want = NAN;
        if (x) {
            if (strcmp(label, "LHFTBA") == 0)
                for (int f = 199; f <= 203; f++)
                    x[f * 3] = x[f * 3 + 1] = x[f * 3 + 2] = NAN;
            want = expect(x, a, b, comp - 'X', pct);
            free(x);
        }
        if (!*val) {
            empty++;
            if (!isnan(want))
                bad++;
            if (!strcmp(label, "LHFTBA") && cycle == 2 && comp == 'X')
                hftba_gap_empty++;
        } else {
            double v = atof(val);
            double d = fabs(v - want);
            if (!(d <= 1e-6 * (1 + fabs(want))))
                bad++;
            if (d > worst)
                worst = d;
            checked++;
        }
        line = nl ? nl + 1 : NULL;
    }
    printf("cycles.csv: %zu rows, %zu values checked (worst |diff| %.2g), "
           "%zu empty\n", rows, checked, worst, empty);
    /* 2 cycles per side x 9 channels (v1.0 writes all) x 3 x 101 */
    CHECK_MSG(rows == 4 * 9 * 3 * 101, "rows %zu", rows);
    CHECK_MSG(bad == 0, "%zu rows differ from the resampling", bad);
    /* frames 200-204 (0-based 199-203): points strictly between 199 and 205
     * (1-based 198 < frame < 205) are empty: positions p with
     * 169 + 1.1 p in (198, 204) exclusive of exact hits on valid frames */
    size_t want_gap = 0;
    for (int q = 0; q < 101; q++) {
        double posf = 169 + 1.1 * q;       /* 0-based frame position */
        double i0 = floor(posf + 1e-9), w = posf - i0;
        int hit = w < 1e-7;
        int inv = hit ? (i0 >= 199 && i0 <= 203)
                      : !(i0 + 1 < 199 || i0 > 203);
        want_gap += (size_t)inv;
    }
    CHECK_MSG(hftba_gap_empty == want_gap && want_gap >= 5,
              "LHFTBA cycle 2 empty points %zu, expected %zu", hftba_gap_empty,
              want_gap);
    free(text);

    /* the exclusion and the spatio-temporal values in the JSON */
    char *json = test_read_file(path, NULL);
    CHECK(json != NULL);
    char reason[128];
    snprintf(reason, sizeof reason,
             "\"side\": \"Left\", \"cycle\": 2, \"channel\": \"HFTBA\", "
             "\"reason\": \"%zu of 101 points invalid\"", want_gap);
    CHECK_MSG(json && strstr(json, reason), "no exclusion '%s'", reason);
    CHECK(json && strstr(json, "\"stance_pct\": {\"n\": 2, \"mean\": 60,"));
    CHECK(json && strstr(json, "\"stride_time_s\": {\"n\": 2, \"mean\": 1.1,"));
    free(json);

    /* discrete values against the raw frames */
    text = test_read_file(disc, NULL);
    CHECK(text != NULL);
    double *rx = ofm_c3d_channel(c, "RFFHFA", &err);
    if (text && rx) {
        double mx = -INFINITY, mn = INFINITY, sum = 0;
        for (int k = 0; k < 2; k++) {
            double hi = -INFINITY;
            for (int f = rs[k]; f <= ro[k]; f++)
                hi = fmax(hi, rx[(f - 1) * 3]);
            sum += hi;
            mx = fmax(mx, hi);
            mn = fmin(mn, hi);
        }
        char want[160];
        double hi1 = -INFINITY;
        for (int f = rs[0]; f <= ro[0]; f++)
            hi1 = fmax(hi1, rx[(f - 1) * 3]);
        snprintf(want, sizeof want, "walk.c3d,Right,1,FFHFA,X,stance_max,%.9g\n",
                 hi1);
        CHECK_MSG(strstr(text, want) != NULL, "no row '%s'", want);
        snprintf(want, sizeof want, "walk.c3d,Right,1,FFHFA,X,at_foot_off,%.9g\n",
                 rx[(ro[0] - 1) * 3]);
        CHECK_MSG(strstr(text, want) != NULL, "no row '%s'", want);
        snprintf(want, sizeof want, "all,Right,mean,FFHFA,X,stance_max,");
        const char *m = strstr(text, want);
        CHECK(m != NULL);
        if (m)
            CHECK_NEAR(atof(m + strlen(want)), sum / 2, 1e-6);
        CHECK(strstr(text, "walk.c3d,Left,1,SpatioTemporal,,stance_pct,60\n"));
    }
    free(rx);
    free(text);

    /* norms build: the band is the mean over both sides' cycles */
    snprintf(path, sizeof path, "%s/band.csv", tmp);
    const char *norms_argv[] = {"ofm", "norms", "build", walk, "-o", path, NULL};
    CHECK_MSG(test_run_cli(norms_argv, NULL, sink) == 0, "ofm norms build %s", walk);
    ofm_band *band = NULL;
    CHECK(ofm_band_read(path, &band, &err) == 0);
    if (band) {
        CHECK(band->version == OFM_V1_0 && band->ntrials == 1 &&
              band->nsubjects == 1 && band->ncycles == 4);
        const ofm_band_curve *bc = ofm_band_find(band, OFM_RIGHT, "FFHFA", 0);
        CHECK(bc && bc->side == OFM_BAND_BOTH && bc->npoints == 101);
        double *lx = ofm_c3d_channel(c, "LFFHFA", &err);
        rx = ofm_c3d_channel(c, "RFFHFA", &err);
        if (bc && lx && rx) {
            double v[4] = {expect(rx, rs[0], rs[1], 0, 37.0),
                           expect(rx, rs[1], rs[2], 0, 37.0),
                           expect(lx, ls[0], ls[1], 0, 37.0),
                           expect(lx, ls[1], ls[2], 0, 37.0)};
            double m = (v[0] + v[1] + v[2] + v[3]) / 4, ss = 0;
            for (int k = 0; k < 4; k++)
                ss += (v[k] - m) * (v[k] - m);
            CHECK_NEAR(bc->mean[37], m, 1e-6);
            CHECK_NEAR(bc->sd[37], sqrt(ss / 3), 1e-6);
            CHECK(bc->n[37] == 4);
        }
        /* HFTBA: Left cycle 2 has a gap, so 3 cycles */
        bc = ofm_band_find(band, OFM_LEFT, "HFTBA", 1);
        CHECK(bc && bc->n && bc->n[50] == 3);
        free(lx);
        free(rx);

        /* .gcd round trip: write, read, same numbers (to 9 digits) */
        snprintf(path, sizeof path, "%s/band.gcd", tmp);
        CHECK(ofm_band_write_gcd(band, path, &err) == 0);
        ofm_band *g = NULL;
        CHECK(ofm_band_read(path, &g, &err) == 0);
        if (g) {
            CHECK(g->version == OFM_V1_0 && g->ncycles == 4 &&
                  g->nsubjects == 1);
            /* each pooled curve comes back once per side */
            CHECK_MSG(g->ncurves == 2 * band->ncurves, "%zu vs %zu curves",
                      g->ncurves, band->ncurves);
            double dmax = 0;
            for (size_t i = 0; i < band->ncurves; i++)
                for (int side = 0; side < 2; side++) {
                    const ofm_band_curve *a = &band->curves[i];
                    const ofm_band_curve *b =
                        ofm_band_find(g, side, a->channel, a->comp);
                    CHECK(b && b->side == side && b->npoints == a->npoints);
                    for (size_t q = 0; b && q < a->npoints; q++) {
                        dmax = fmax(dmax, fabs(a->mean[q] - b->mean[q]) /
                                              (1 + fabs(a->mean[q])));
                        dmax = fmax(dmax, fabs(a->sd[q] - b->sd[q]) /
                                              (1 + fabs(a->sd[q])));
                    }
                }
            CHECK_MSG(dmax < 1e-8, "gcd round trip differs by %.3g", dmax);
            /* and CSV round trip of the gcd-read band */
            snprintf(path, sizeof path, "%s/band2.csv", tmp);
            CHECK(ofm_band_write_csv(g, path, &err) == 0);
            ofm_band *g2 = NULL;
            CHECK(ofm_band_read(path, &g2, &err) == 0);
            CHECK(g2 && g2->ncurves == g->ncurves && g2->version == g->version);
            for (size_t i = 0; g2 && i < g->ncurves; i++)
                for (size_t q = 0; q < g->curves[i].npoints; q++)
                    if (fabs(g->curves[i].mean[q] - g2->curves[i].mean[q]) >
                        1e-8 * (1 + fabs(g->curves[i].mean[q]))) {
                        CHECK_MSG(0, "csv round trip differs");
                        i = g->ncurves;
                        break;
                    }
            ofm_band_free(g2);
            ofm_band_free(g);
        }
        /* version check */
        char note[400];
        CHECK(ofm_band_check_version(band, OFM_V1_1, 0, note, sizeof note,
                                     &err) == OFM_EUSAGE);
        CHECK(strstr(err.msg, "--allow-version-mismatch") != NULL);
        CHECK(ofm_band_check_version(band, OFM_V1_1, 1, note, sizeof note,
                                     &err) == 0 && strstr(note, "v1.0"));
        CHECK(ofm_band_check_version(band, OFM_V1_0, 0, note, sizeof note,
                                     &err) == 0 && note[0] == '\0');
        ofm_band_free(band);
    }

    /* a band file that lies is refused with the line */
    snprintf(path, sizeof path, "%s/bad.csv", tmp);
    FILE *f = fopen(path, "w");
    if (f) {
        fputs("side,channel,component,percent,mean,sd,n\nBoth,HFTBA,X,0,1,1,3\n"
              "Both,HFTBA,X,60,1,1,3\nBoth,HFTBA,X,100,1,1,3\n", f);
        fclose(f);
    }
    band = NULL;
    CHECK(ofm_band_read(path, &band, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "equally spaced") != NULL);
    snprintf(path, sizeof path, "%s/bad.gcd", tmp);
    f = fopen(path, "w");
    if (f) {
        fputs("!LeftThoraxAnglesX\n1 2\n3 4\n", f);
        fclose(f);
    }
    CHECK(ofm_band_read(path, &band, &err) == OFM_EFORMAT);
    CHECK(strstr(err.msg, "no OFM or Plug-in Gait curves") != NULL);
    /* Plug-in Gait's angles are band curves too */
    f = fopen(path, "w");
    if (f) {
        fputs("!LeftKneeAnglesX\n1 2\n3 4\n5 6\n", f);
        fclose(f);
    }
    band = NULL;
    CHECK(ofm_band_read(path, &band, &err) == OFM_OK);
    CHECK(band && ofm_band_find(band, OFM_LEFT, "KneeAngles", 0) != NULL);
    ofm_band_free(band);
    band = NULL;

    /* -o - writes the same table to standard output */
    snprintf(path, sizeof path, "%s/stdout.csv", tmp);
    const char *stdout_argv[] = {"ofm", "cycles", walk, "-o", "-", NULL};
    CHECK_MSG(test_run_cli(stdout_argv, path, NULL) == 0 && same_bytes(path, csv),
              "ofm cycles %s -o - > %s: not the same bytes as %s", walk, path, csv);
    const char *two_argv[] = {"ofm", "cycles", walk, "-o", "-", "--json", NULL};
    CHECK(test_run_cli(two_argv, sink, sink) == 2); /* two tables on one stream */

    /* --points and bad arguments */
    snprintf(path, sizeof path, "%s/c2.csv", tmp);
    const char *points_argv[] = {"ofm", "cycles", walk, "-o", path, "--points", "1", NULL};
    CHECK(test_run_cli(points_argv, NULL, sink) == 2);
    const char *self_argv[] = {"ofm", "cycles", walk, "-o", walk, NULL};
    CHECK(test_run_cli(self_argv, NULL, sink) == 2); /* the input as output */
    snprintf(path, sizeof path, "%s/demo/static.c3d", tmp);
    snprintf(csv, sizeof csv, "%s/c3.csv", tmp);
    const char *static_argv[] = {"ofm", "cycles", path, "-o", csv, NULL};
    CHECK(test_run_cli(static_argv, NULL, sink) == 5); /* no OFM channels */

    ofm_c3d_free(c);
    return test_finish();
}
