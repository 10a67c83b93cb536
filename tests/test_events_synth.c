/* test_events_synth.c — detection on synthetic walking trials whose events
 * are known (ofm/synth.h: foot strikes at the maxima of the heel's forward
 * position relative to the pelvis, foot offs at the toe's minima, from the
 * generator's own poses: Zeni's definition). The zeni method must find
 * every imposed event at least 0.15 s from the trial's ends within one
 * frame, and no event that was not imposed. auto (the default) places each
 * event where the foot lands or the toe leaves the ground (docs/gait.md),
 * which a synthetic foot that glides does not define exactly: it must give
 * one event per imposed one, of its side and kind, within 0.15 s (one to
 * one), and nothing else. Over rates 50/60/100/120 Hz, the four walking
 * directions, a first frame of 306 or 191, subject-prefixed labels, 0.3 mm
 * marker noise, and through a written C3D file (Nexus's layout read back).
 * In m and cm (POINT:UNITS) the events are those of mm. */
#include "ofm/forceplate.h"
#include "ofm/gait.h"
#include "ofm/synth.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void prefix_labels(ofm_c3d *c)
{
    for (size_t p = 0; p < c->npoints; p++) {
        char *s = malloc(strlen(c->point_labels[p]) + 6);
        if (!s)
            continue;
        sprintf(s, "Matt:%s", c->point_labels[p]);
        free(c->point_labels[p]);
        c->point_labels[p] = s;
    }
}

/* The generator's trials for o (static trials of 10 frames); NULL, the
 * check failed, when it fails. */
static ofm_synth *make(ofm_synth_opts *o)
{
    o->static_frames = 10;
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK_MSG(ofm_synth_make(o, &sy, &err) == 0, "%s", err.msg);
    return sy;
}

/* The generator's walk (stat 0) or static (1) with its default options as
 * a C3D (NULL, the check failed, when it fails); *sy receives the trials,
 * the caller frees both (ofm_c3d_free, ofm_synth_free accept NULL). */
static ofm_c3d *default_trial(ofm_synth **sy, int stat)
{
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    *sy = make(&o);
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (*sy)
        CHECK_MSG(ofm_synth_trial_to_c3d(stat ? (*sy)->stat : (*sy)->dyn, &(*sy)->settings, &c,
                                         &err) == 0,
                  "%s", err.msg);
    return c;
}

static void run(double rate, ofm_synth_direction dir, long first, int prefix, double noise,
                int cycles)
{
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.rate = rate;
    o.direction = dir;
    o.noise_mm = noise;
    o.cycles = cycles;
    ofm_synth *sy = make(&o);
    ofm_error err;
    ofm_error_clear(&err);
    if (!sy)
        return;
    ofm_c3d *c = NULL;
    CHECK(ofm_synth_trial_to_c3d(sy->dyn, &sy->settings, &c, &err) == 0);
    if (!c) {
        ofm_synth_free(sy);
        return;
    }
    double shift = (double)(first - 1) / rate;
    c->first_frame = first;
    if (prefix)
        prefix_labels(c);
    /* auto: one event per imposed one within 0.15 s, nothing else */
    {
        ofm_events av;
        CHECK_MSG(ofm_events_detect(c, OFM_DETECT_AUTO, &av, NULL, &err) == 0, "%s", err.msg);
        double total = (double)(c->nframes - 1) / rate;
        int *used = calloc(av.n + 1, sizeof *used);
        size_t nimp = 0, paired = 0;
        for (size_t i = 0; used && i < sy->nevents; i++) {
            const ofm_synth_event *t = &sy->events[i];
            if (t->time < 0.15 || t->time > total - 0.15)
                continue;
            nimp++;
            ofm_event_context ctx = t->side == OFM_RIGHT ? OFM_CONTEXT_RIGHT : OFM_CONTEXT_LEFT;
            ofm_event_kind kind = t->foot_off ? OFM_EVENT_FOOT_OFF : OFM_EVENT_FOOT_STRIKE;
            long best = -1;
            for (size_t j = 0; j < av.n; j++)
                if (!used[j] && av.ev[j].context == ctx && ofm_event_kind_of(&av.ev[j]) == kind &&
                    fabs(av.ev[j].time - shift - t->time) <= 0.15 &&
                    (best < 0 || fabs(av.ev[j].time - t->time) < fabs(av.ev[best].time - t->time)))
                    best = (long)j;
            if (best >= 0) {
                used[best] = 1;
                paired++;
            }
        }
        /* others: no imposed event of that side and kind (those near the
         * ends included) within 0.15 s */
        size_t unpaired = 0;
        for (size_t j = 0; used && j < av.n; j++) {
            if (used[j])
                continue;
            int near = 0;
            for (size_t i = 0; i < sy->nevents && !near; i++) {
                const ofm_synth_event *t = &sy->events[i];
                near = (av.ev[j].context == OFM_CONTEXT_RIGHT) == (t->side == OFM_RIGHT) &&
                       (ofm_event_kind_of(&av.ev[j]) == OFM_EVENT_FOOT_OFF) ==
                           (t->foot_off != 0) &&
                       fabs(av.ev[j].time - shift - t->time) <= 0.15;
            }
            unpaired += !near;
        }
        CHECK_MSG(paired == nimp && unpaired == 0, "auto: %zu of %zu imposed events paired "
                  "within 0.15 s, %zu others", paired, nimp, unpaired);
        /* a foot strike from the markers sits at a frame (the first one at
         * which the foot is down), in the file's frame numbers */
        size_t nfs = 0, on_frame = 0;
        for (size_t j = 0; j < av.n; j++) {
            if (av.ev[j].source != OFM_SOURCE_KINEMATIC ||
                ofm_event_kind_of(&av.ev[j]) != OFM_EVENT_FOOT_STRIKE)
                continue;
            double x = av.ev[j].time * rate;
            nfs++;
            on_frame += fabs(x - floor(x + 0.5)) < 1e-6 && av.ev[j].frame == lround(x) + 1;
        }
        CHECK_MSG(nfs > 0 && on_frame == nfs, "auto: %zu of %zu marker foot strikes at a frame",
                  on_frame, nfs);
        free(used);
        ofm_events_free(&av);
    }
    ofm_events ev;
    CHECK_MSG(ofm_events_detect(c, OFM_DETECT_ZENI, &ev, NULL, &err) == 0, "%s", err.msg);
    double total = (double)(c->nframes - 1) / rate;
    size_t nimposed = 0, nfound = 0;
    double worst = 0.0;
    for (size_t i = 0; i < sy->nevents; i++) {
        const ofm_synth_event *t = &sy->events[i];
        if (t->time < 0.15 || t->time > total - 0.15)
            continue;
        nimposed++;
        ofm_event_context ctx = t->side == OFM_RIGHT ? OFM_CONTEXT_RIGHT : OFM_CONTEXT_LEFT;
        ofm_event_kind kind = t->foot_off ? OFM_EVENT_FOOT_OFF : OFM_EVENT_FOOT_STRIKE;
        double best = INFINITY;
        for (size_t j = 0; j < ev.n; j++)
            if (ev.ev[j].context == ctx && ofm_event_kind_of(&ev.ev[j]) == kind)
                best = fmin(best, fabs(ev.ev[j].time - shift - t->time));
        if (best <= 1.0 / rate)
            nfound++;
        worst = fmax(worst, best);
    }
    size_t extra = 0;
    for (size_t j = 0; j < ev.n; j++) {
        int ok = 0;
        for (size_t i = 0; i < sy->nevents && !ok; i++) {
            const ofm_synth_event *t = &sy->events[i];
            ok = (ev.ev[j].context == OFM_CONTEXT_RIGHT) == (t->side == OFM_RIGHT) &&
                 (ofm_event_kind_of(&ev.ev[j]) == OFM_EVENT_FOOT_OFF) == (t->foot_off != 0) &&
                 fabs(ev.ev[j].time - shift - t->time) <= 1.0 / rate;
        }
        extra += !ok;
        /* inside the trial's frames */
        CHECK(ev.ev[j].frame >= first && ev.ev[j].frame < first + (long)c->nframes);
    }
    printf("%5.0f Hz %s first %ld%s noise %.1f: %zu imposed, %zu within 1 frame (worst %.1f ms), "
           "%zu extra of %zu\n",
           rate, ofm_synth_direction_name(dir), first, prefix ? " Matt:" : "", noise, nimposed,
           nfound, 1000.0 * worst, extra, ev.n);
    CHECK(nimposed >= 4u * (size_t)cycles - 4u);
    CHECK_MSG(nfound == nimposed, "%zu of %zu events within one frame", nfound, nimposed);
    CHECK(extra == 0);

    /* written in Nexus's layout and read back: the same frames */
    if (ofm_events_write(c, &ev, &err) == 0) {
        void *buf = NULL;
        size_t len = 0;
        ofm_c3d *r = NULL;
        ofm_events back;
        ofm_events_init(&back);
        CHECK(ofm_c3d_write_mem(c, &buf, &len, &err) == 0 &&
              ofm_c3d_read_mem(buf, len, "synth", &r, &err) == 0 &&
              ofm_events_read(r, &back, &err) == 0);
        CHECK(back.n == ev.n);
        for (size_t i = 0; i < back.n && i < ev.n; i++)
            CHECK(back.ev[i].frame == ev.ev[i].frame && back.ev[i].context == ev.ev[i].context &&
                  fabs(back.ev[i].time - ev.ev[i].time) < 1e-4);
        ofm_events_free(&back);
        ofm_c3d_free(r);
        free(buf);
    } else
        CHECK(0);
    ofm_events_free(&ev);
    ofm_c3d_free(c);
    ofm_synth_free(sy);
}

/* A damaged POINT:RATE (0, subnormal, NaN, absurdly high) is refused with
 * a message naming it, by every method: events made from it would not fit
 * EVENT:TIMES (the fuzzer found a 6.6e-39 Hz trial). */
static void bad_rates(void)
{
    ofm_synth *sy = NULL;
    ofm_c3d *c = default_trial(&sy, 0);
    ofm_error err;
    ofm_error_clear(&err);
    static const double rates[] = {0.0, 6.6e-39, 0.5, 1e9, NAN, -100.0};
    for (size_t i = 0; c && i < sizeof rates / sizeof rates[0]; i++) {
        c->point_rate = rates[i];
        for (int m = 0; m < 4; m++) {
            ofm_events ev;
            CHECK(ofm_events_detect(c, (ofm_detect_method)m, &ev, NULL, &err) != 0);
            CHECK(strstr(err.msg, "POINT:RATE") != NULL);
            ofm_events_free(&ev);
        }
    }
    ofm_c3d_free(c);
    ofm_synth_free(sy);
}

/* The lengths in m or cm (POINT:UNITS; the plates' CORNERS and ORIGIN in
 * that unit too) give the events of mm, frame for frame, and the plates
 * read in mm where the generator put them; a unit that is not m, cm or mm
 * is refused, naming it. */
static void units(void)
{
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.force_plates = 1;
    ofm_synth *sy = make(&o);
    ofm_error err;
    ofm_error_clear(&err);
    if (!sy)
        return;
    static const char *const names[] = {"m", "cm", "in"};
    static const double per_mm[] = {1e-3, 0.1, 1.0};
    ofm_events base;
    ofm_events_init(&base);
    for (int u = -1; u < 3; u++) {
        ofm_c3d *c = NULL;
        CHECK(ofm_synth_trial_to_c3d(sy->dyn, &sy->settings, &c, &err) == 0);
        if (!c)
            break;
        CHECK(ofm_synth_plates_to_c3d(sy, c, &err) == 0);
        CHECK(ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS") != NULL);
        if (u >= 0)
            CHECK(test_c3d_rescale(c, per_mm[u], names[u], &err) == 0);
        ofm_events ev;
        ofm_detect_info info;
        int rc = ofm_events_detect(c, OFM_DETECT_AUTO, &ev, &info, &err);
        if (u < 0) {
            CHECK_MSG(rc == 0 && ev.n > 0 && info.nplates == 2, "mm: %s", rc ? err.msg : "");
            base = ev;
        } else if (u == 2) {
            CHECK(rc != 0 && strstr(err.msg, "POINT:UNITS 'in'") != NULL);
        } else {
            CHECK_MSG(rc == 0 && ev.n == base.n, "%s: %zu events, %zu in mm", names[u],
                      rc ? 0 : ev.n, base.n);
            for (size_t i = 0; rc == 0 && i < ev.n && i < base.n; i++)
                CHECK_MSG(ev.ev[i].frame == base.ev[i].frame &&
                              ev.ev[i].context == base.ev[i].context &&
                              ev.ev[i].source == base.ev[i].source,
                          "%s: event %zu differs", names[u], i);
            ofm_events_free(&ev);
            /* the plates in mm: their corners and sensor origin as the
             * generator placed them (to float rounding) */
            ofm_plates ps;
            CHECK(ofm_plates_read(c, &ps, &err) == 0 && ps.nusable == 2 &&
                  ps.point_mm == 1.0 / per_mm[u]);
            for (size_t p = 0; p < ps.n && p < 2; p++)
                for (int k = 0; k < 4; k++)
                    for (int j = 0; j < 3; j++) {
                        CHECK(fabs(ps.plate[p].corners[k][j] - sy->plate_corners[p][k][j]) <
                              1e-3);
                        if (k == 0) /* the generator's z is > 0, as Vicon's */
                            CHECK(fabs(ps.plate[p].origin[j] - sy->plate_origin[j]) < 1e-3);
                    }
            ofm_plates_free(&ps);
        }
        ofm_c3d_free(c);
    }
    ofm_events_free(&base);
    ofm_synth_free(sy);
}

/* A standing trial (the generator's static) has the markers and no
 * steps: every method that reads markers says so, naming why (the feet do
 * not move relative to the pelvis), not that the markers are missing. */
static void standing(void)
{
    ofm_synth *sy = NULL;
    ofm_c3d *c = default_trial(&sy, 1);
    ofm_error err;
    static const ofm_detect_method ms[] = {OFM_DETECT_AUTO, OFM_DETECT_KINEMATIC};
    for (size_t i = 0; c && i < 2; i++) {
        ofm_events ev;
        ofm_error_clear(&err);
        CHECK(ofm_events_detect(c, ms[i], &ev, NULL, &err) == OFM_EMODEL);
        CHECK_MSG(strstr(err.msg, "moves relative to the pelvis") != NULL, "method %d: '%s'",
                  (int)ms[i], err.msg);
        CHECK(ms[i] != OFM_DETECT_AUTO || strstr(err.msg, "no force plates") != NULL);
        ofm_events_free(&ev);
    }
    ofm_c3d_free(c);
    ofm_synth_free(sy);
}

int main(void)
{
    standing();
    bad_rates();
    units();
    run(100, OFM_SYNTH_POS_X, 1, 0, 0.0, 4);
    run(50, OFM_SYNTH_NEG_X, 1, 0, 0.0, 4);
    run(120, OFM_SYNTH_POS_Y, 306, 1, 0.0, 4);
    run(100, OFM_SYNTH_NEG_Y, 1, 0, 0.3, 4);
    run(60, OFM_SYNTH_POS_X, 191, 1, 0.3, 6);
    return test_finish();
}
