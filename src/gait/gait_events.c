/* gait_events.c — foot strike / foot off frames per side (gait_events.h),
 * taken from the event list of ofm/gait.h. */
#include "gait/gait_events.h"

#include "ofm/gait.h"
#include "ofm/model.h"

#include <stdlib.h>
#include <string.h>

void gait_frames_free(gait_frames *g)
{
    for (int s = 0; s < 2; s++) {
        free(g->strike[s]);
        free(g->off[s]);
        g->strike[s] = g->off[s] = NULL;
        g->nstrike[s] = g->noff[s] = 0;
    }
}

/* The frames of one side and kind inside the file's frames, ascending. */
static int side_frames(const ofm_c3d *c, const ofm_events *ev,
                       ofm_event_context ctx, ofm_event_kind kind,
                       long **out, size_t *n, ofm_error *err)
{
    long dummy;
    size_t all = ofm_events_frames(ev, ctx, kind, &dummy, 0);
    long *f = malloc((all ? all : 1) * sizeof *f);
    if (!f)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    ofm_events_frames(ev, ctx, kind, f, all);
    long last = c->first_frame + (long)c->nframes - 1;
    size_t k = 0;
    for (size_t i = 0; i < all; i++)
        if (f[i] >= c->first_frame && f[i] <= last)
            f[k++] = f[i];
    *out = f;
    *n = k;
    return OFM_OK;
}

int gait_frames_read(const ofm_c3d *c, gait_frames *g, ofm_error *err)
{
    memset(g, 0, sizeof *g);
    ofm_events ev;
    int rc = ofm_events_read(c, &ev, err);
    static const ofm_event_context ctx[2] = {OFM_CONTEXT_LEFT,
                                             OFM_CONTEXT_RIGHT};
    for (int s = 0; s < 2 && rc == OFM_OK; s++) {
        rc = side_frames(c, &ev, ctx[s], OFM_EVENT_FOOT_STRIKE, &g->strike[s],
                         &g->nstrike[s], err);
        if (rc == OFM_OK)
            rc = side_frames(c, &ev, ctx[s], OFM_EVENT_FOOT_OFF, &g->off[s],
                             &g->noff[s], err);
    }
    ofm_events_free(&ev);
    if (rc != OFM_OK)
        gait_frames_free(g);
    return rc;
}
