/*
 * gait.h — gait events of a walking trial: the event list, reading and
 * writing it in a C3D, and detecting foot strike and foot off.
 *
 * Owns: an ofm_events list and its array (ofm_events_free() releases it).
 *
 * Conventions (as Vicon Nexus writes them; docs/gait.md)
 *  - time: seconds from the start of the capture, not from the file's first
 *    frame. frame: the file's own 1-based frame number,
 *    frame = round(time * POINT:RATE) + 1; a trial whose header says it
 *    starts at frame 306 has its first sample at time 305 / rate.
 *  - context: Left, Right or General. label: "Foot Strike", "Foot Off" or
 *    free text ("Event"). icon_id: 1 foot strike, 2 foot off, 0 general.
 *  - Written as the EVENT group (USED, CONTEXTS, LABELS, DESCRIPTIONS,
 *    SUBJECTS, ICON_IDS, GENERIC_FLAGS, TIMES 2 x N: minutes, seconds) and
 *    the EVENT_CONTEXT group describing the three contexts.
 */
#ifndef OFM_GAIT_H
#define OFM_GAIT_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    OFM_CONTEXT_GENERAL = 0,
    OFM_CONTEXT_LEFT = 1,
    OFM_CONTEXT_RIGHT = 2
} ofm_event_context;

/* Which of the two gait events a label names (by label, then icon id). */
typedef enum {
    OFM_EVENT_OTHER = 0,
    OFM_EVENT_FOOT_STRIKE = 1,
    OFM_EVENT_FOOT_OFF = 2
} ofm_event_kind;

typedef enum {
    OFM_SOURCE_FILE = 0,      /* read from the file (set in the lab) */
    OFM_SOURCE_KINEMATIC = 1, /* detected from the markers */
    OFM_SOURCE_FORCE = 2      /* detected from a force plate */
} ofm_event_source;

typedef struct ofm_event {
    ofm_event_context context;
    char label[64];          /* "Foot Strike", "Foot Off", free text */
    char description[96];
    char subject[64];        /* "" when the file names none */
    double time;             /* seconds from the capture start */
    long frame;              /* file frame number: round(time*rate) + 1 */
    int icon_id;             /* 1 foot strike, 2 foot off, 0 other */
    int generic_flag;
    ofm_event_source source;
} ofm_event;

/* The most events a C3D EVENT group holds (a dimension is one byte). */
#define OFM_EVENTS_MAX 255

typedef struct ofm_events {
    size_t n;
    size_t cap;
    ofm_event *ev;           /* n events; owned by the list */
} ofm_events;

/* Frame number of a time, and time of a frame number (see above). */
long ofm_event_frame(double time, double rate);
double ofm_event_time(long frame, double rate);

/* Kind of an event ("Foot Strike" / "Foot Off" by label, case-insensitive;
 * else icon 1 / 2 for a Left/Right event; else other). */
ofm_event_kind ofm_event_kind_of(const ofm_event *e);

/* "Left", "Right", "General". */
const char *ofm_event_context_name(ofm_event_context c);

/* A new event of a kind, filled with Nexus's label, description and icon. */
ofm_event ofm_event_make(ofm_event_context ctx, ofm_event_kind kind,
                         double time, double rate, ofm_event_source src);

void ofm_events_init(ofm_events *e);
void ofm_events_free(ofm_events *e);       /* and leaves it empty */
int ofm_events_add(ofm_events *e, const ofm_event *ev, ofm_error *err);
/* Sort by time, then context (stable for equal keys). */
void ofm_events_sort(ofm_events *e);
/* Remove the events of kind `kind` (OFM_EVENT_OTHER: every event) in
 * context ctx, or in every context when ctx < 0. */
void ofm_events_remove(ofm_events *e, int ctx, int kind);
/* Count of events of a context (any when ctx < 0) and kind (any when
 * kind < 0). */
size_t ofm_events_count(const ofm_events *e, int ctx, int kind);
/* Frame numbers (file numbering) of the events of context ctx and kind,
 * ascending, at most max of them; returns how many there are in all. */
size_t ofm_events_frames(const ofm_events *e, ofm_event_context ctx,
                         ofm_event_kind kind, long *frames, size_t max);

/* The events a file has: the EVENT group when it holds any, else the header
 * events (labels such as RHS/LTO/RIC/LFO map to Left/Right foot strike and
 * foot off; others stay General with their label). Sorted by time. Frames
 * follow POINT:RATE. A malformed EVENT group (TIMES not 2 x N, too few
 * CONTEXTS/LABELS) fails with a message naming the parameter. *out is
 * initialised here (the caller frees it, also on failure). */
int ofm_events_read(const ofm_c3d *c, ofm_events *out, ofm_error *err);

/* Replace the EVENT group's events of c by ev (in Nexus's layout; at most
 * OFM_EVENTS_MAX) and write EVENT_CONTEXT when c has none. Other groups, the header events and other
 * EVENT parameters are kept. */
int ofm_events_write(ofm_c3d *c, const ofm_events *ev, ofm_error *err);

/* ---- detection ----------------------------------------------------------- */

typedef enum {
    OFM_DETECT_AUTO = 0,      /* plates where they decide, kinematics elsewhere */
    OFM_DETECT_KINEMATIC = 1, /* markers only */
    OFM_DETECT_FORCE = 2,     /* force plates only */
    OFM_DETECT_ZENI = 3       /* plain Zeni 2008, for comparison */
} ofm_detect_method;

/* What a detection used and found. */
typedef struct ofm_detect_info {
    size_t nkinematic;       /* events from the markers */
    size_t nforce;           /* events from force plates */
    size_t nplates;          /* plates in FORCE_PLATFORM */
    double offset[2];        /* seconds added to the kinematic foot strikes
                                [0] and foot offs [1] (learnt from plates) */
    char note[512];          /* markers used, sides skipped, one line */
} ofm_detect_info;

/* Detect foot strike and foot off per side (docs/gait.md):
 *  - kinematic: foot strike at the maxima of the heel's position relative
 *    to the pelvis (SACR, else the PSIs' midpoint, else the ASISs') along
 *    the walking direction, foot off at the minima of the toe's (Zeni et
 *    al. 2008), found to a fraction of a frame, spurious extrema rejected;
 *    heel = HEE, else ANK; toe = TOE, else HLX, D1M, P1M (where the marker
 *    used is lost for a while, the next one gives the events it could
 *    not). Labels may carry a subject prefix ("Matt:LHEE").
 *  - force: vertical force above 20 N for at least 100 ms on a plate that
 *    only one foot touches (plate area vs the foot's markers).
 *    The foot strike is then refined: where the heel's forward velocity
 *    falls through half the walking speed after the peak.
 *  - zeni: the kinematic method without that refinement.
 *  - auto: the plate events, and the kinematic events elsewhere, shifted by
 *    the median difference between plate and kinematic events of the trial
 *    when plates decided any.
 * Every event lies inside the frames where the markers it needs exist.
 * *out is initialised here (the caller frees it, also on failure); info may
 * be NULL. Fails (OFM_EMODEL) when the method finds nothing to work with
 * (no plates for force; no pelvis, heel or toe for kinematic). */
int ofm_events_detect(const ofm_c3d *c, ofm_detect_method method,
                      ofm_events *out, ofm_detect_info *info, ofm_error *err);

/* The events a trial keeps and gets: the file's events, plus detected foot
 * strikes and foot offs for each side that has none (replace = 0), or the
 * file's General/other events plus all-new detected ones (replace = 1).
 * *out is initialised here (caller frees); *ndetected (may be NULL) counts
 * the events detected. Detection failing for want of markers or plates is
 * not an error when the file has events of its own. */
int ofm_events_update(const ofm_c3d *c, ofm_detect_method method, int replace,
                      ofm_events *out, size_t *ndetected, ofm_detect_info *info,
                      ofm_error *err);

/* What processing does with a walking trial's events (--events). */
typedef enum {
    OFM_EVENTS_DEFAULT = 0, /* keep the trial's; detect (auto) when it has none */
    OFM_EVENTS_KEEP = 1,    /* keep the trial's, never detect */
    OFM_EVENTS_DETECT = 2,  /* detect (auto), replacing its foot strikes/offs */
    OFM_EVENTS_NONE = 3     /* the output carries no events */
} ofm_events_mode;

/* Parse "keep", "detect", "none" (case-insensitive); 0 or -1. */
int ofm_events_mode_parse(const char *s, ofm_events_mode *out);

/* Set c's events for its processed output as mode says, in place. *nkept
 * and *ndetected (either may be NULL) count the events kept and detected.
 * With OFM_EVENTS_DEFAULT a trial from which nothing can be detected (or
 * whose EVENT group cannot be read) is not an error: c is left as it is
 * and info->note (info may be NULL) says why; with OFM_EVENTS_DETECT it
 * is an error. */
int ofm_events_prepare(ofm_c3d *c, ofm_events_mode mode, size_t *nkept, size_t *ndetected,
                       ofm_detect_info *info, ofm_error *err);

/* ---- flat accessors for language bindings (Python ctypes) -------------- */

/* The events of the C3D file at path: as the file has them (detect = 0),
 * or kept and detected as ofm_events_update() does (detect = 1) with
 * method (ofm_detect_method) and replace. A new list (free it with
 * ofm_capi_events_free()), or NULL with err set. */
ofm_events *ofm_capi_events_file(const char *path, int detect, int method, int replace,
                                 ofm_error *err);
/* The same with the trial read as every command reads it with settings s
 * (its `markers:` map, ofm_trial_c3d_read; s may be NULL), as `ofm events
 * --settings FILE`. */
struct ofm_settings;
ofm_events *ofm_capi_events_file_settings(const char *path, const struct ofm_settings *s,
                                          int detect, int method, int replace,
                                          ofm_error *err);
size_t ofm_capi_events_count(const ofm_events *e);
/* Event i: context (0 General, 1 Left, 2 Right), label (points into e),
 * time (s from the capture start), frame, icon id and source
 * (ofm_event_source); 0, or -1 when i is out of range. */
int ofm_capi_events_get(const ofm_events *e, size_t i, int *context, const char **label,
                        double *time, long *frame, int *icon_id, int *source);
void ofm_capi_events_free(ofm_events *e);

#ifdef __cplusplus
}
#endif
#endif
