/*
 * fuzz_events.c — libFuzzer target for the gait events: any C3D that reads
 * must give its events (or a one-line refusal), detection by every method
 * must either fail with a message or give events inside the trial's frames
 * with Left/Right context and a foot strike or foot off label, and the
 * events written in Nexus's layout must read back the same.
 *
 * Seed (fuzz/corpus/fuzz_events): a cut of the synthetic walking trial with
 * its events, made by fuzz/corpus/make_event_seeds.c.
 */
#include "ofm/gait.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static void check(int ok)
{
    if (!ok)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (size > (1u << 20) || ofm_c3d_read_mem(data, size, "fuzz", &c, &err) != 0)
        return 0;
    ofm_events ev;
    int rc = ofm_events_read(c, &ev, &err);
    if (rc != 0) /* a documented code, the one the message came with */
        check(err.msg[0] != '\0' && (rc == OFM_EFORMAT || rc == OFM_ENOMEM) && rc == err.code);
    ofm_events_free(&ev);
    static const ofm_detect_method m[4] = {OFM_DETECT_AUTO, OFM_DETECT_KINEMATIC,
                                           OFM_DETECT_FORCE, OFM_DETECT_ZENI};
    for (int k = 0; k < 4; k++) {
        ofm_detect_info info;
        if (ofm_events_detect(c, m[k], &ev, &info, &err) != 0) {
            check(err.msg[0] != '\0');
            ofm_events_free(&ev);
            continue;
        }
        for (size_t i = 0; i < ev.n; i++) {
            const ofm_event *e = &ev.ev[i];
            check(isfinite(e->time));
            check(e->frame >= c->first_frame &&
                  e->frame < c->first_frame + (long)c->nframes);
            check(e->context == OFM_CONTEXT_LEFT || e->context == OFM_CONTEXT_RIGHT);
            check(ofm_event_kind_of(e) != OFM_EVENT_OTHER);
        }
        /* an empty list written leaves the EVENT group empty, and then a
         * reader takes the header events (gait.h), so only a list of at
         * least one event must read back as written */
        if (k == 0 && ev.n > 0 && ev.n <= OFM_EVENTS_MAX &&
            ofm_events_write(c, &ev, &err) == 0) {
            void *buf = NULL;
            size_t len = 0;
            ofm_c3d *r = NULL;
            if (ofm_c3d_write_mem(c, &buf, &len, &err) == 0 &&
                ofm_c3d_read_mem(buf, len, "fuzz-back", &r, &err) == 0) {
                ofm_events back;
                check(ofm_events_read(r, &back, &err) == 0);
                check(back.n == ev.n);
                /* the same events (equal times may swap places once the
                 * times are floats) */
                for (size_t i = 0; i < back.n; i++) {
                    int found = 0;
                    for (size_t j = 0; j < ev.n && !found; j++)
                        found = back.ev[i].context == ev.ev[j].context &&
                                ofm_event_kind_of(&back.ev[i]) == ofm_event_kind_of(&ev.ev[j]) &&
                                fabs(back.ev[i].time - ev.ev[j].time) <=
                                    1e-3 * (1.0 + fabs(ev.ev[j].time));
                    check(found);
                }
                /* one foot, one kind: never twice within 0.25 s */
                for (size_t i = 1; i < ev.n; i++)
                    for (size_t j = 0; j < i; j++)
                        check(!(ev.ev[i].context == ev.ev[j].context &&
                                ofm_event_kind_of(&ev.ev[i]) == ofm_event_kind_of(&ev.ev[j]) &&
                                ev.ev[i].time - ev.ev[j].time <= 0.25 - 1e-9));
                ofm_events_free(&back);
            }
            ofm_c3d_free(r);
            free(buf);
        }
        ofm_events_free(&ev);
    }
    ofm_c3d_free(c);
    return 0;
}
