/*
 * test_origin_gaps.c — a marker gap stored as (0, 0, 0) with a residual of
 * 0 (as D-Flow and some toolkits write one) is a gap, the same as one
 * stored with a residual of -1 (ofm_c3d_marker_valid): the Default walk
 * (shared data) with 10 frames missing in an OFM marker, a Plug-in Gait
 * marker, a pelvis marker and a heel, written both ways, must give the
 * same OFM and Plug-in Gait outputs, bit for bit, and the same detected
 * events. So that the check can fail, the gapped walk must differ from the
 * complete one. Skipped (exit 77) without the shared data.
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/gait.h"
#include "ofm/model.h"
#include "ofm/process.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const GAPPED[] = {"LD5M", "LKNE", "RASI", "LHEE"};
#define NGAPPED (sizeof GAPPED / sizeof GAPPED[0])
#define GAP_FROM 80
#define GAP_LEN 10

static ofm_c3d *load(const char *rel)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(test_shared_path(rel), &c, &err) != OFM_OK)
        CHECK_MSG(0, "%s: %s", rel, err.msg);
    return c;
}

/* The walk, its GAPPED markers missing in GAP_LEN frames from GAP_FROM:
 * style 0 none, 1 residual -1, 2 (0, 0, 0) with residual 0. */
static ofm_c3d *walk(int style)
{
    ofm_c3d *c = load("data/openofm/Default/dynamic.c3d");
    for (size_t g = 0; c && style && g < NGAPPED; g++) {
        long p = ofm_c3d_point_index(c, GAPPED[g]);
        CHECK_MSG(p >= 0, "no %s in the Default walk", GAPPED[g]);
        for (size_t f = GAP_FROM; p >= 0 && f < GAP_FROM + GAP_LEN && f < c->nframes; f++) {
            float *s = ofm_c3d_sample(c, f, (size_t)p);
            s[0] = s[1] = s[2] = 0.0f;
            s[3] = style == 1 ? -1.0f : 0.0f;
        }
    }
    return c;
}

/* Samples of a that differ from b's (NaN equal to NaN; a channel missing
 * from b counts all its samples). */
static size_t differing(const ofm_outputs *a, const ofm_outputs *b, char *first, size_t size)
{
    size_t n = 0;
    first[0] = '\0';
    for (size_t i = 0; i < a->nchannels; i++) {
        const ofm_channel *ca = &a->channels[i], *cb = ofm_outputs_find(b, ca->name);
        for (size_t k = 0; k < 3 * a->nframes; k++) {
            double x = ca->xyz[k], y = cb && k < 3 * b->nframes ? cb->xyz[k] : NAN;
            int same = cb && ((isnan(x) && isnan(y)) || memcmp(&x, &y, sizeof x) == 0);
            if (!same && n++ == 0)
                snprintf(first, size, "%s[%zu]", ca->name, k / 3);
        }
    }
    return n;
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found (../shared or $OFM_SHARED: the Default subject)");
    ofm_error err;
    ofm_settings over;
    ofm_settings_init(&over);
    CHECK(ofm_settings_set(&over, "PiG", "on", &err) == 0);
    CHECK(ofm_settings_set(&over, "PiGMarkerDiameter", "14", &err) == 0);
    ofm_calib *cal = NULL;
    ofm_c3d *st = load("data/openofm/Default/static.c3d");
    CHECK(st && ofm_calibrate_session_c3d_opts(st, NULL, "static.c3d", &over, &cal, NULL,
                                               &err) == OFM_OK);
    ofm_c3d_free(st);
    if (!cal)
        return test_finish();
    ofm_outputs *out[3] = {NULL, NULL, NULL};
    ofm_events ev[3];
    for (int k = 0; k < 3; k++) {
        ofm_events_init(&ev[k]);
        ofm_c3d *c = walk(k);
        if (!c)
            continue;
        CHECK_MSG(ofm_process_trial_c3d(c, "dynamic.c3d", cal, &over, &over, 0, &out[k], NULL,
                                        &err) == OFM_OK,
                  "walk %d: %s", k, err.msg);
        CHECK_MSG(ofm_events_detect(c, OFM_DETECT_AUTO, &ev[k], NULL, &err) == 0, "walk %d: %s",
                  k, err.msg);
        ofm_c3d_free(c);
    }
    if (out[0] && out[1] && out[2]) {
        char at[64];
        size_t d = differing(out[0], out[1], at, sizeof at);
        printf("the gaps change %zu output samples of the complete walk (first %s)\n", d, at);
        CHECK_MSG(d > 0, "the gaps change nothing: the test could not fail");
        char at2[64];
        size_t d1 = differing(out[1], out[2], at, sizeof at);
        size_t d2 = differing(out[2], out[1], at2, sizeof at2);
        printf("gaps as (0, 0, 0) against residual -1: %zu and %zu samples differ\n", d1, d2);
        CHECK_MSG(d1 == 0 && d2 == 0,
                  "a gap stored as (0, 0, 0) gives other outputs than one stored as invalid "
                  "(%zu / %zu samples, first %s%s)", d1, d2, at, at2);
    }
    CHECK_MSG(ev[1].n == ev[2].n && ev[1].n > 0, "events: %zu with residual -1, %zu as zeros",
              ev[1].n, ev[2].n);
    for (size_t i = 0; i < ev[1].n && i < ev[2].n; i++)
        CHECK_MSG(ev[1].ev[i].frame == ev[2].ev[i].frame &&
                      ev[1].ev[i].context == ev[2].ev[i].context &&
                      ofm_event_kind_of(&ev[1].ev[i]) == ofm_event_kind_of(&ev[2].ev[i]),
                  "event %zu differs with the gaps as zeros", i);
    for (int k = 0; k < 3; k++) {
        ofm_outputs_free(out[k]);
        ofm_events_free(&ev[k]);
    }
    ofm_calib_free(cal);
    return test_finish();
}
