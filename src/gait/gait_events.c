/* gait_events.c — foot strike / foot off frames per side (gait_events.h). */
#include "gait/gait_events.h"

#include "ofm/model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

void gait_frames_free(gait_frames *g)
{
    for (int s = 0; s < 2; s++) {
        free(g->strike[s]);
        free(g->off[s]);
        g->strike[s] = g->off[s] = NULL;
        g->nstrike[s] = g->noff[s] = 0;
    }
}

static int same_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a >= 'A' && *a <= 'Z' ? (char)(*a + 32) : *a;
        char y = *b >= 'A' && *b <= 'Z' ? (char)(*b + 32) : *b;
        if (x != y)
            return 0;
    }
    return *a == *b;
}

int gait_frames_read(const ofm_c3d *c, gait_frames *g, ofm_error *err)
{
    memset(g, 0, sizeof *g);
    const ofm_c3d_param *times = ofm_c3d_find_param(c, "EVENT", "TIMES");
    if (!times)
        return OFM_OK;
    if (times->ndim < 1 || times->dims[0] != 2)
        return ofm_error_set(err, OFM_EFORMAT,
                             "EVENT:TIMES is not 2 x N (minutes, seconds)");
    if (!(c->point_rate > 0.0))
        return ofm_error_set(err, OFM_EFORMAT, "POINT:RATE is not positive");
    size_t nev = times->count / 2;
    for (int s = 0; s < 2; s++) {
        g->strike[s] = malloc((nev ? nev : 1) * sizeof(long));
        g->off[s] = malloc((nev ? nev : 1) * sizeof(long));
        if (!g->strike[s] || !g->off[s]) {
            gait_frames_free(g);
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        }
    }
    long last = c->first_frame + (long)c->nframes - 1;
    for (size_t i = 0; i < nev; i++) {
        char ctx[64], label[64];
        if (ofm_c3d_param_string(c, "EVENT", "CONTEXTS", i, ctx, sizeof ctx) ||
            ofm_c3d_param_string(c, "EVENT", "LABELS", i, label,
                                 sizeof label)) {
            gait_frames_free(g);
            return ofm_error_set(err, OFM_EFORMAT,
                                 "EVENT:CONTEXTS or LABELS has fewer than "
                                 "the %zu events of EVENT:TIMES", nev);
        }
        int side = same_nocase(ctx, "Left") ? OFM_LEFT
                   : same_nocase(ctx, "Right") ? OFM_RIGHT : -1;
        int kind = same_nocase(label, "Foot Strike") ? 1
                   : same_nocase(label, "Foot Off") ? 2 : 0;
        double mins, secs;
        if (side < 0 || !kind ||
            ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i, &mins) ||
            ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i + 1, &secs))
            continue;
        double fr = (mins * 60.0 + secs) * c->point_rate;
        if (!isfinite(fr) || fr < -1e9 || fr > 1e12)
            continue;
        long frame = lround(fr) + 1;
        if (frame < c->first_frame || frame > last)
            continue;
        if (kind == 1)
            g->strike[side][g->nstrike[side]++] = frame;
        else
            g->off[side][g->noff[side]++] = frame;
    }
    for (int s = 0; s < 2; s++) {
        qsort(g->strike[s], g->nstrike[s], sizeof(long), cmp_long);
        qsort(g->off[s], g->noff[s], sizeof(long), cmp_long);
    }
    return OFM_OK;
}
