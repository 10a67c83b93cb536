/*
 * make_event_seeds.c — writes the seed of fuzz/fuzz_events.c: the synthetic
 * walking trial (ofm/synth.h, 2 strides at 50 Hz) cut to its pelvis, heel,
 * ankle and toe markers, with its imposed events in the EVENT group (18 kB;
 * a cut of sample_09 with its plates would be ~1 MB of analog data). Not
 * built by CMake; run:
 *
 *   cc -std=c11 -D_POSIX_C_SOURCE=200809L -Iinclude -Isrc \
 *      fuzz/corpus/make_event_seeds.c build/libofm.a -lm -o /tmp/make_event_seeds
 *   /tmp/make_event_seeds fuzz/corpus/fuzz_events
 */
#include "ofm/gait.h"
#include "ofm/synth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const KEEP[] = {"SACR", "LHEE", "RHEE", "LTOE", "RTOE", "LANK", "RANK",
                                   "LPSI", "RPSI", NULL};

static int kept(const char *l)
{
    for (size_t i = 0; KEEP[i]; i++)
        if (!strcmp(l, KEEP[i]))
            return 1;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2)
        return 2;
    (void)argc;
    ofm_error err;
    ofm_c3d *c = NULL;
    char path[4096];
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.rate = 50;
    o.cycles = 2;
    o.static_frames = 2;
    ofm_synth *s = NULL;
    if (ofm_synth_make(&o, &s, &err) || ofm_synth_trial_to_c3d(s->dyn, &s->settings, &c, &err))
        return 1;
    for (size_t p = c->npoints; p-- > 0;)
        if (!kept(c->point_labels[p]))
            ofm_c3d_remove_point(c, p);
    ofm_events ev;
    ofm_events_init(&ev);
    for (size_t i = 0; i < s->nevents; i++) {
        ofm_event e = ofm_event_make(s->events[i].side == OFM_RIGHT ? OFM_CONTEXT_RIGHT
                                                                     : OFM_CONTEXT_LEFT,
                                     s->events[i].foot_off ? OFM_EVENT_FOOT_OFF
                                                           : OFM_EVENT_FOOT_STRIKE,
                                     s->events[i].time, c->point_rate, OFM_SOURCE_FILE);
        ofm_events_add(&ev, &e, &err);
    }
    ofm_events_write(c, &ev, &err);
    snprintf(path, sizeof path, "%s/synth_50hz.c3d", argv[1]);
    int rc = ofm_c3d_write(c, path, &err);
    ofm_events_free(&ev);
    ofm_c3d_free(c);
    ofm_synth_free(s);
    return rc ? 1 : 0;
}
