/*
 * test_kinetics_cycles.c — Plug-in Gait kinetics in `ofm cycles`,
 * `ofm norms build` and `ofm report`, on a shared Vicon walk with force
 * plates (../shared/data/events/biomechZoo_HC002D06.c3d, processed here
 * with `ofm dynamic --pig only`: our kinetics, the plates assigned
 * automatically).
 *
 * The stance-phase discrete values of `ofm cycles --discrete` (peaks of
 * the sagittal moments and of the powers between foot strike and foot off)
 * are recomputed here straight from the frames of the processed C3D and
 * the trial's EVENT group (frame = round(time * rate) + 1), without the
 * cycle library: present exactly when every stance frame is valid but the
 * first ones within 5 % of the cycle (floor(0.05 x its frames): Vicon's
 * kinetics start where the plate's load starts, a frame or two after the
 * strike event; ofm/cycles.h), and then equal to the CSV's 9 digits; and they are compared with the same peaks of
 * Vicon's own channels in the input file (Vicon's Plug-in Gait), within
 * the per-frame agreement docs/kinetics.md reports for this trial. The
 * report must draw the moment and power rows under the Plug-in Gait angle
 * rows with the band built from the trial, and give the kinetic discrete
 * table. (Trials without kinetics: test_report.)
 */
#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* channel, component, measure: the stance peaks the report tabulates */
static const struct {
    const char *channel;
    int comp;
    int max; /* 1: stance_max, 0: stance_min */
    double tol; /* |ours - Vicon's| of a peak, N.mm/kg or W/kg (reached
                 * 4.3e-4 and 4.8e-7: float32 storage of Vicon's file) */
} peaks[] = {
    {"HipMoment", 0, 1, 1e-3},  {"HipMoment", 0, 0, 1e-3},
    {"KneeMoment", 0, 1, 1e-3}, {"AnkleMoment", 0, 1, 1e-3},
    {"HipPower", 2, 1, 1e-6},   {"KneePower", 2, 0, 1e-6},
    {"AnklePower", 2, 0, 1e-6}, {"AnklePower", 2, 1, 1e-6},
};
enum { NPEAKS = sizeof peaks / sizeof peaks[0] };

/* Foot strikes and foot offs of a side ("Left"/"Right") as file frames,
 * sorted; the count. */
static size_t side_events(const ofm_c3d *c, const char *side, const char *label,
                          long *fr, size_t max)
{
    double used = 0, t;
    size_t n = 0;
    char ctx[64], lab[64];
    if (ofm_c3d_param_number(c, "EVENT", "USED", 0, &used) != 0)
        return 0;
    for (size_t i = 0; i < (size_t)used && n < max; i++) {
        if (ofm_c3d_param_string(c, "EVENT", "CONTEXTS", i, ctx, sizeof ctx) ||
            ofm_c3d_param_string(c, "EVENT", "LABELS", i, lab, sizeof lab) ||
            ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i + 1, &t))
            continue;
        if (strcmp(ctx, side) == 0 && strcmp(lab, label) == 0)
            fr[n++] = lround(t * c->point_rate) + 1;
    }
    for (size_t i = 1; i < n; i++) /* insertion sort */
        for (size_t j = i; j > 0 && fr[j] < fr[j - 1]; j--) {
            long x = fr[j];
            fr[j] = fr[j - 1];
            fr[j - 1] = x;
        }
    return n;
}

/* The peak of comp of a side's channel over frames a..b of c (file
 * frames), NAN when a frame is invalid or the channel absent; the first
 * `lead` frames may lack a value (skipped). */
static double stance_peak(const ofm_c3d *c, const char *name, int comp, int max,
                          long a, long b, long lead)
{
    ofm_error err;
    if (ofm_c3d_channel_index(c, name) < 0)
        return NAN;
    double *x = ofm_c3d_channel(c, name, &err);
    if (!x)
        return NAN;
    double v = max ? -INFINITY : INFINITY;
    int started = 0;
    for (long f = a; f <= b; f++) {
        long i = f - c->first_frame;
        double y = i >= 0 && (size_t)i < c->nframes ? x[(size_t)i * 3 + (size_t)comp] : NAN;
        if (isnan(y) && !started && f - a < lead)
            continue;
        started = 1;
        if (isnan(y)) {
            v = NAN;
            break;
        }
        v = max ? fmax(v, y) : fmin(v, y);
    }
    free(x);
    return v;
}

/* The peak vertical ground reaction (NormalisedGRF Z, % body weight) of a
 * side over the stance frames a..off of c, by the rule of ofm/cycles.h:
 * a frame without a value counts as no load (0) at the foot strike and
 * from the foot off on; inside the stance it makes the peak NAN. */
static double ground_peak(const ofm_c3d *c, const char *name, long a, long off)
{
    ofm_error err;
    double *x = ofm_c3d_channel_index(c, name) >= 0 ? ofm_c3d_channel(c, name, &err) : NULL;
    if (!x)
        return NAN;
    double v = -INFINITY;
    for (long f = a; f <= off; f++) {
        long i = f - c->first_frame;
        double y = i >= 0 && (size_t)i < c->nframes ? x[(size_t)i * 3 + 2] : NAN;
        if (isnan(y) && (f == a || f == off))
            y = 0.0;
        if (isnan(y)) {
            v = NAN;
            break;
        }
        v = fmax(v, y);
    }
    free(x);
    return v;
}

/* The value of a row "trial,side,cycle,channel,comp,measure," of the
 * discrete CSV: 1 and *v when present (NAN when empty), 0 when no row. */
static int csv_value(const char *csv, const char *side, int cycle, const char *channel,
                     int comp, const char *measure, double *v)
{
    char key[160];
    snprintf(key, sizeof key, ",%s,%d,%s,%c,%s,", side, cycle, channel, 'X' + comp, measure);
    const char *p = strstr(csv, key);
    if (!p)
        return 0;
    p += strlen(key);
    *v = (*p == '\n' || *p == '\r' || *p == '\0') ? NAN : strtod(p, NULL);
    return 1;
}

/* The report's panel want, after prev, with a normative band drawn in it
 * (a grey polygon before the panel's </svg>); returns where it starts. */
static const char *panel_with_band(const char *text, const char *want, const char *prev)
{
    const char *at = strstr(text, want);
    CHECK_MSG(at && prev && at > prev, "panel %s absent or out of order", want);
    const char *end = at ? strstr(at, "</svg>") : NULL;
    const char *grey = at ? strstr(at, "fill=\"#9a9a9a\"") : NULL;
    CHECK_MSG(grey && end && grey < end, "no band in %s", want);
    return at;
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("needs ../shared (data/events/biomechZoo_HC002D06.c3d: a Vicon walk "
                  "with force plates and Plug-in Gait kinetics)");
    if (!getenv("OFM_CLI"))
        test_skip("needs OFM_CLI (run through ctest)");
    const char *tmp = test_tmpdir();
    char input[1024], k[1024], disc[1024], cyc[1024], band[1024], html[1024],
        sink[1024];
    snprintf(input, sizeof input, "%s",
             test_shared_path("data/events/biomechZoo_HC002D06.c3d"));
    snprintf(k, sizeof k, "%s/k.c3d", tmp);
    snprintf(disc, sizeof disc, "%s/disc.csv", tmp);
    snprintf(cyc, sizeof cyc, "%s/cycles.csv", tmp);
    snprintf(band, sizeof band, "%s/band.csv", tmp);
    snprintf(html, sizeof html, "%s/k.html", tmp);
    snprintf(sink, sizeof sink, "%s/sink.txt", tmp);

    const char *d_argv[] = {"ofm", "dynamic", input, "--pig", "only", "-o", k, NULL};
    CHECK_MSG(test_run_cli(d_argv, sink, sink) == 0, "ofm dynamic %s --pig only", input);
    const char *c_argv[] = {"ofm", "cycles", k, "--discrete", disc, "-o", cyc, NULL};
    CHECK_MSG(test_run_cli(c_argv, sink, sink) == 0, "ofm cycles %s --discrete %s", k, disc);

    ofm_c3d *ours = NULL, *vicon = NULL;
    ofm_error err;
    CHECK(ofm_c3d_read(k, &ours, &err) == 0);
    CHECK(ofm_c3d_read(input, &vicon, &err) == 0);
    char *csv = test_read_file(disc, NULL);
    CHECK(csv != NULL);
    if (!ours || !vicon || !csv) {
        ofm_c3d_free(ours);
        ofm_c3d_free(vicon);
        free(csv);
        return test_finish();
    }
    size_t present = 0, absent = 0, grf_present = 0, grf_only = 0, edged = 0;
    double worst[NPEAKS] = {0};
    long last = ours->first_frame + (long)ours->nframes - 1;
    for (int s = 0; s < 2; s++) {
        const char *side = s ? "Right" : "Left";
        long fs[64], fo[64];
        size_t nfs = side_events(ours, side, "Foot Strike", fs, 64);
        size_t nfo = side_events(ours, side, "Foot Off", fo, 64);
        int number = 0;
        for (size_t i = 0; i + 1 < nfs; i++) {
            long a = fs[i], b = fs[i + 1], off = -1;
            if (a < ours->first_frame || b > last || b <= a)
                continue;
            number++;
            for (size_t j = 0; j < nfo && off < 0; j++)
                if (fo[j] > a && fo[j] < b)
                    off = fo[j];
            if (off < 0)
                continue;
            /* the ground reaction: present where the stance is on the
             * plates, the strike frame without load included */
            char gname[64];
            snprintf(gname, sizeof gname, "%cNormalisedGRF", side[0]);
            double gwant = ground_peak(ours, gname, a, off), ggot = NAN, amom = NAN;
            CHECK_MSG(csv_value(csv, side, number, "NormalisedGRF", 2, "stance_max", &ggot),
                      "%s cycle %d: no NormalisedGRF row", side, number);
            csv_value(csv, side, number, "AnkleMoment", 0, "stance_max", &amom);
            CHECK_MSG(isnan(gwant) ? isnan(ggot)
                                   : fabs(ggot - gwant) <= 1e-8 * fmax(1.0, fabs(gwant)),
                      "%s cycle %d NormalisedGRF Z stance_max: CSV %.9g, frames %.9g", side,
                      number, ggot, gwant);
            if (!isnan(gwant)) {
                grf_present++;
                grf_only += isnan(amom);
                /* a walk's vertical peak: 100-150 % of body weight */
                CHECK_MSG(gwant > 100 && gwant < 150, "%s cycle %d peak vertical GRF %g %%",
                          side, number, gwant);
            }
            for (size_t p = 0; p < NPEAKS; p++) {
                char name[64];
                snprintf(name, sizeof name, "%c%s", side[0], peaks[p].channel);
                long lead = (long)floor(0.05 * (double)(b - a));
                double want = stance_peak(ours, name, peaks[p].comp, peaks[p].max, a, off, lead);
                /* a stance whose strike frame has no value yet: the edge rule's */
                edged += !isnan(want) &&
                         isnan(stance_peak(ours, name, peaks[p].comp, peaks[p].max, a, off, 0));
                double got = NAN;
                int row = csv_value(csv, side, number, peaks[p].channel, peaks[p].comp,
                                    peaks[p].max ? "stance_max" : "stance_min", &got);
                CHECK_MSG(row, "%s cycle %d: no %s row", side, number, name);
                if (isnan(want)) {
                    CHECK_MSG(isnan(got), "%s cycle %d %s: %g, but a stance frame is "
                              "invalid", side, number, name, got);
                    absent++;
                    continue;
                }
                present++;
                CHECK_MSG(fabs(got - want) <= 1e-8 * fmax(1.0, fabs(want)),
                          "%s cycle %d %s %s: CSV %.9g, frames %.9g", side, number, name,
                          peaks[p].max ? "stance_max" : "stance_min", got, want);
                double v = stance_peak(vicon, name, peaks[p].comp, peaks[p].max, a, off, lead);
                CHECK_MSG(isfinite(v), "%s cycle %d: Vicon's %s invalid in stance", side,
                          number, name);
                if (isfinite(v))
                    worst[p] = fmax(worst[p], fabs(v - want));
                if (strcmp(peaks[p].channel, "AnklePower") == 0 && peaks[p].max)
                    /* push-off of a healthy walk: 2-6 W/kg (clinical
                     * knowledge, not this program's output) */
                    CHECK_MSG(want > 2 && want < 6, "%s peak ankle power %g W/kg", side,
                              want);
            }
        }
    }
    for (size_t p = 0; p < NPEAKS; p++) {
        printf("%s %c stance_%s: |ours - Vicon| %.3g\n", peaks[p].channel,
               'X' + peaks[p].comp, peaks[p].max ? "max" : "min", worst[p]);
        CHECK_MSG(worst[p] <= peaks[p].tol, "%s: %g from Vicon's stance peak",
                  peaks[p].channel, worst[p]);
    }
    /* this trial: Right cycle 1 stands on a plate in full, Left cycle 2
     * too but for its strike frame, before the plate's load (the edge
     * rule keeps it); the others miss a plate */
    printf("stance peaks: %zu present (%zu by the edge rule), %zu absent\n", present, edged,
           absent);
    CHECK_MSG(present >= 2 * NPEAKS, "only %zu stance peaks with kinetics", present);
    CHECK_MSG(edged >= NPEAKS, "%zu stance peaks by the edge rule", edged);
    CHECK(absent > 0);
    /* the ground reaction and the joint kinetics keep the same stances */
    printf("ground reaction: %zu stances on the plates, %zu without joint kinetics\n",
           grf_present, grf_only);
    CHECK_MSG(grf_present >= 2 && grf_only == 0, "ground reaction stances: %zu, %zu",
              grf_present, grf_only);
    ofm_c3d_free(ours);
    ofm_c3d_free(vicon);
    free(csv);

    /* the band and the report */
    const char *n_argv[] = {"ofm", "norms", "build", k, "-o", band, NULL};
    CHECK_MSG(test_run_cli(n_argv, sink, sink) == 0, "ofm norms build %s -o %s", k, band);
    char *text = test_read_file(band, NULL);
    CHECK(text && strstr(text, "AnklePower") && strstr(text, "KneeMoment") &&
          strstr(text, "HipMoment") && strstr(text, "NormalisedGRF"));
    free(text);
    const char *r_argv[] = {"ofm", "report", k, "--norms", band, "-o", html, NULL};
    CHECK_MSG(test_run_cli(r_argv, sink, sink) == 0, "ofm report %s -o %s", k, html);
    text = test_read_file(html, NULL);
    CHECK(text != NULL);
    static const char *const rows[] = {"HipMoment", "KneeMoment", "AnkleMoment"};
    static const char *const planes[] = {"sagittal", "coronal", "transverse"};
    const char *prev = text ? strstr(text, "id=\"panel-FootProgressAngles-transverse\"") : NULL;
    CHECK_MSG(prev != NULL, "no Plug-in Gait angle rows");
    for (size_t r = 0; text && r < 3; r++)
        for (size_t c = 0; c < 3; c++) {
            char want[96];
            snprintf(want, sizeof want, "id=\"panel-%s-%s\"", rows[r], planes[c]);
            const char *at = strstr(text, want);
            CHECK_MSG(at && prev && at > prev, "panel %s absent or out of order", want);
            prev = at;
        }
    static const char *const powers[] = {"HipPower", "KneePower", "AnklePower"};
    for (size_t r = 0; text && r < 3; r++) {
        char want[96];
        snprintf(want, sizeof want, "id=\"panel-%s\"", powers[r]);
        prev = panel_with_band(text, want, prev);
    }
    /* the ground reaction row after the powers, with its band */
    static const char *const grf_panels[] = {"X", "Y", "Z"};
    for (size_t r = 0; text && r < 3; r++) {
        char want[96];
        snprintf(want, sizeof want, "id=\"panel-NormalisedGRF-%s\"", grf_panels[r]);
        prev = panel_with_band(text, want, prev);
    }
    CHECK(text && strstr(text, "Up(+) %BW") && strstr(text, "Ground reaction vertical"));
    CHECK(text && strstr(text, "id=\"kinetic-discrete\"") &&
          strstr(text, "Peak knee extensor moment in stance") &&
          strstr(text, "Peak hip extensor moment in stance") &&
          strstr(text, "Ext(+)/Flex N.mm/kg") && strstr(text, "Gen(+)/Abs W/kg"));
    /* the table's Right value is the one cycle's push-off (n=1) */
    const char *pk = text ? strstr(text, "Peak ankle power generation in stance") : NULL;
    const char *td = pk ? strstr(pk, "<td>") : NULL;
    td = td ? strstr(td + 4, "<td>") : NULL; /* Left, then Right */
    double right = td ? strtod(td + 4, NULL) : NAN;
    csv = test_read_file(disc, NULL);
    double want = NAN;
    CHECK(csv && csv_value(csv, "Right", 1, "AnklePower", 2, "stance_max", &want));
    CHECK_MSG(fabs(right - want) < 0.06, "report: Right peak ankle power %g, cycle %g",
              right, want);
    free(csv);
    free(text);

    return test_finish();
}
