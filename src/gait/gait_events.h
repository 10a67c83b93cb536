/*
 * gait_events.h — foot strike and foot off frames of a C3D file, per side,
 * for the cycle code (private to libofm).
 *
 * Owns: the four frame arrays of a gait_frames (gait_frames_free()).
 *
 * Frames are the file's 1-based frame numbers, as ofm/gait.h converts
 * event times. Events outside the file's frames are dropped.
 */
#ifndef OFM_GAIT_EVENTS_H
#define OFM_GAIT_EVENTS_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

typedef struct gait_frames {
    long *strike[2], *off[2];   /* [OFM_LEFT / OFM_RIGHT], ascending */
    size_t nstrike[2], noff[2];
} gait_frames;

/* The file's foot strikes and foot offs per side (ofm_events_read(): the
 * EVENT group, else the header events). A file without events gives empty
 * lists. A malformed group fails with a message naming the parameter. */
int gait_frames_read(const ofm_c3d *c, gait_frames *out, ofm_error *err);
void gait_frames_free(gait_frames *g);

#endif
