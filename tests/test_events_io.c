/* test_events_io.c — the event list: time <-> frame for any first frame,
 * reading the EVENT group and header events, writing Nexus's layout and
 * reading it back, other groups kept. */
#include "ofm/gait.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void check_sample09(void)
{
    if (!test_shared_dir()) {
        printf("sample_09 part skipped: set OFM_SHARED or put the shared folder beside the checkout\n");
        return;
    }
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK(ofm_c3d_read(test_shared_path("data/c3d/c3d.org/sample_09/PlugInC3D.c3d"), &c, &err) == 0);
    if (!c)
        return;
    ofm_events ev;
    CHECK(ofm_events_read(c, &ev, &err) == 0);
    /* the lab's events, as the file's EVENT group lists them */
    CHECK(ev.n == 8);
    CHECK(ofm_events_count(&ev, OFM_CONTEXT_LEFT, OFM_EVENT_FOOT_STRIKE) == 2);
    CHECK(ofm_events_count(&ev, OFM_CONTEXT_RIGHT, OFM_EVENT_FOOT_OFF) == 2);
    CHECK(ev.n > 0 && ev.ev[0].context == OFM_CONTEXT_RIGHT &&
          ofm_event_kind_of(&ev.ev[0]) == OFM_EVENT_FOOT_STRIKE);
    /* 1.11667 s at 60 Hz = frame 68 (time 0 is frame 1) */
    CHECK(ev.n > 0 && ev.ev[0].frame == 68);
    CHECK(ev.n > 0 && strcmp(ev.ev[0].subject, "42798") == 0);
    ofm_events_free(&ev);
    ofm_c3d_free(c);
}

/* ofm_events_sort orders by time, then context, keeping the order of
 * equal keys: the same order as a stable insertion sort, checked on lists
 * of 0 to 600 events with many equal times (both sides, coarse times). */
static void check_sort(void)
{
    unsigned seed = 7u;
    int bad = 0;
    for (size_t n = 0; n <= 600; n += n < 40 ? 1 : 47) {
        ofm_events e;
        ofm_events_init(&e);
        ofm_error err;
        ofm_error_clear(&err);
        for (size_t i = 0; i < n; i++) {
            ofm_event ev;
            memset(&ev, 0, sizeof ev);
            seed = seed * 1103515245u + 12345u;
            ev.time = (double)((seed >> 16) % 50) * 0.01; /* many ties */
            ev.context = (ofm_event_context)((seed >> 8) % 2);
            ev.frame = (long)i;                           /* the input order */
            CHECK(ofm_events_add(&e, &ev, &err) == 0);
        }
        ofm_event *ref = n ? malloc(n * sizeof *ref) : NULL;
        if (n && !ref)
            break;
        if (n)
            memcpy(ref, e.ev, n * sizeof *ref);
        for (size_t i = 1; i < n; i++) { /* the reference: insertion sort */
            ofm_event t = ref[i];
            size_t j = i;
            while (j > 0 && (t.time < ref[j - 1].time ||
                             (t.time == ref[j - 1].time && t.context < ref[j - 1].context))) {
                ref[j] = ref[j - 1];
                j--;
            }
            ref[j] = t;
        }
        ofm_events_sort(&e);
        for (size_t i = 0; i < n; i++)
            bad += e.ev[i].frame != ref[i].frame;
        free(ref);
        ofm_events_free(&e);
    }
    CHECK_MSG(bad == 0, "ofm_events_sort: %d events out of a stable order", bad);
}

int main(void)
{
    check_sort();
    /* the convention of GAIT_NOTES section 1 */
    CHECK(ofm_event_frame(0.0, 100.0) == 1);
    CHECK(ofm_event_frame(3.05, 100.0) == 306);
    CHECK(ofm_event_frame(1.11667, 60.0) == 68);
    CHECK_NEAR(ofm_event_time(306, 100.0), 3.05, 1e-12);

    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *c = ofm_c3d_new(200, 100.0, 306);
    CHECK(c != NULL);
    if (!c)
        return test_finish();
    CHECK(ofm_c3d_add_point(c, "LHEE", "", &err) == 0);
    CHECK(ofm_c3d_set_float(c, "SUBJECTS", "KEEP", 7.0, &err) == 0);

    ofm_events ev;
    ofm_events_init(&ev);
    ofm_event a = ofm_event_make(OFM_CONTEXT_LEFT, OFM_EVENT_FOOT_STRIKE, 3.21, 100.0,
                                 OFM_SOURCE_KINEMATIC);
    ofm_event b = ofm_event_make(OFM_CONTEXT_RIGHT, OFM_EVENT_FOOT_OFF, 3.10, 100.0,
                                 OFM_SOURCE_FORCE);
    ofm_event g = ofm_event_make(OFM_CONTEXT_GENERAL, OFM_EVENT_OTHER, 75.5, 100.0,
                                 OFM_SOURCE_FILE);
    strcpy(g.label, "Marker");
    CHECK(a.frame == 322 && b.frame == 311 && a.icon_id == 1 && b.icon_id == 2);
    CHECK(ofm_events_add(&ev, &a, &err) == 0);
    CHECK(ofm_events_add(&ev, &b, &err) == 0);
    CHECK(ofm_events_add(&ev, &g, &err) == 0);
    ofm_events_sort(&ev);
    CHECK(ev.ev[0].context == OFM_CONTEXT_RIGHT);
    long fr[4];
    CHECK(ofm_events_frames(&ev, OFM_CONTEXT_LEFT, OFM_EVENT_FOOT_STRIKE, fr, 4) == 1 &&
          fr[0] == 322);
    CHECK(ofm_events_write(c, &ev, &err) == 0);
    ofm_events_free(&ev);

    void *buf = NULL;
    size_t len = 0;
    CHECK(ofm_c3d_write_mem(c, &buf, &len, &err) == 0);
    ofm_c3d *r = NULL;
    CHECK(buf && ofm_c3d_read_mem(buf, len, "events", &r, &err) == 0);
    free(buf);
    if (r) {
        double v = 0, t0 = -1, t1 = -1;
        CHECK(ofm_c3d_param_number(r, "SUBJECTS", "KEEP", 0, &v) == 0 && v == 7.0);
        CHECK(ofm_c3d_find_group(r, "EVENT_CONTEXT") != NULL);
        const ofm_c3d_param *t = ofm_c3d_find_param(r, "EVENT", "TIMES");
        CHECK(t && t->ndim == 2 && t->dims[0] == 2 && t->dims[1] == 3);
        /* 75.5 s is written as 1 minute and 15.5 s */
        CHECK(ofm_c3d_param_number(r, "EVENT", "TIMES", 4, &t0) == 0 && t0 == 1.0);
        CHECK(ofm_c3d_param_number(r, "EVENT", "TIMES", 5, &t1) == 0 && fabs(t1 - 15.5) < 1e-5);
        char s[64];
        CHECK(ofm_c3d_param_string(r, "EVENT", "LABELS", 1, s, sizeof s) == 0 &&
              strcmp(s, "Foot Strike") == 0);
        CHECK(ofm_c3d_param_string(r, "EVENT", "CONTEXTS", 0, s, sizeof s) == 0 &&
              strcmp(s, "Right") == 0);
        CHECK(ofm_events_read(r, &ev, &err) == 0);
        CHECK(ev.n == 3);
        CHECK(ev.n == 3 && ev.ev[1].frame == 322 && ev.ev[0].frame == 311 &&
              ofm_event_kind_of(&ev.ev[0]) == OFM_EVENT_FOOT_OFF &&
              strcmp(ev.ev[2].label, "Marker") == 0 && fabs(ev.ev[2].time - 75.5) < 1e-4);
        ofm_events_free(&ev);

        /* TIMES flat (6 values, not 2 x 3), as Nexus 1.4 and Workstation
         * write it: the same three events, read as (minutes, seconds) */
        {
            float flat[6];
            for (int i = 0; i < 6; i++) {
                double x = 0;
                ofm_c3d_param_number(r, "EVENT", "TIMES", (size_t)i, &x);
                flat[i] = (float)x;
            }
            int d6[1] = {6};
            CHECK(ofm_c3d_set_param(r, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 1, d6, flat, &err) == 0);
            CHECK(ofm_events_read(r, &ev, &err) == 0 && ev.n == 3);
            CHECK(ev.n == 3 && ev.ev[1].frame == 322 && ev.ev[0].frame == 311 &&
                  fabs(ev.ev[2].time - 75.5) < 1e-4);
            ofm_events_free(&ev);
        }

        /* writing zero events leaves a readable empty EVENT group */
        ofm_events_init(&ev);
        CHECK(ofm_events_write(r, &ev, &err) == 0);
        CHECK(ofm_events_read(r, &ev, &err) == 0 && ev.n == 0);
        ofm_events_free(&ev);

        /* a malformed group is refused with a message naming the parameter */
        float bad[3] = {0, 1, 2};
        int d[1] = {3};
        CHECK(ofm_c3d_set_param(r, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 1, d, bad, &err) == 0);
        int16_t used = 1;
        CHECK(ofm_c3d_set_param(r, "EVENT", "USED", "", OFM_C3D_INT16, 0, NULL, &used, &err) == 0);
        CHECK(ofm_events_read(r, &ev, &err) != 0 && strstr(err.msg, "EVENT:TIMES"));
        ofm_events_free(&ev);
        ofm_c3d_free(r);
    }

    /* header events map to sides and kinds */
    ofm_c3d_event hev[3] = {{"RHS", 0.38f, 1}, {"LTO", 0.92f, 1}, {"STRT", 0.5f, 1}};
    c->events = malloc(sizeof hev);
    if (c->events) {
        memcpy(c->events, hev, sizeof hev);
        c->nevents = 3;
        ofm_c3d_remove_param(c, "EVENT", "TIMES");
        ofm_c3d_remove_param(c, "EVENT", "USED");
        CHECK(ofm_events_read(c, &ev, &err) == 0 && ev.n == 3);
        CHECK(ev.n == 3 && ev.ev[0].context == OFM_CONTEXT_RIGHT &&
              ofm_event_kind_of(&ev.ev[0]) == OFM_EVENT_FOOT_STRIKE && ev.ev[0].frame == 39);
        CHECK(ev.n == 3 && ev.ev[1].context == OFM_CONTEXT_GENERAL &&
              strcmp(ev.ev[1].label, "STRT") == 0);
        CHECK(ev.n == 3 && ev.ev[2].context == OFM_CONTEXT_LEFT &&
              ofm_event_kind_of(&ev.ev[2]) == OFM_EVENT_FOOT_OFF);
        ofm_events_free(&ev);
    }
    ofm_c3d_free(c);
    check_sample09();
    return test_finish();
}
