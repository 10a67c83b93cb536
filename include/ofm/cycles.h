/*
 * cycles.h — gait cycles of processed walking trials: the OFM curves of
 * every cycle time-normalised to 0-100 %, discrete values, spatio-temporal
 * values, and mean +/- SD per side across the trials of a session.
 *
 * Owns: an ofm_cycles set and everything hanging off it (trials, cycles,
 * curves, exclusions, means); ofm_cycles_free() releases all of it.
 *
 * Conventions (docs/gait.md)
 *  - A gait cycle of one side runs from a foot strike to the next foot
 *    strike of the same side. Frames are the file's 1-based frame numbers.
 *  - Point p of npoints lies at frame s + p (s' - s) / (npoints - 1),
 *    s and s' the two strikes; its value is the linear interpolation in
 *    time of the two neighbouring frames (the frame itself when it falls on
 *    one). When either neighbour is invalid the point is invalid (NaN):
 *    nothing is interpolated across a gap.
 *  - Foot off is the first foot off of the side strictly between the two
 *    strikes; without one, foot off %, stance % and the foot-off and
 *    stance/swing discrete values are NaN.
 *  - Channels are the OFM angle and scalar outputs, named without the side
 *    prefix (TIBA, HFTBA, ..., ArchHeightIndex), then Plug-in Gait's angles
 *    (PelvisAngles, HipAngles, KneeAngles, AnkleAngles, FootProgressAngles:
 *    ours or Vicon's, as the file has them), then Plug-in Gait's kinetics
 *    (HipMoment, KneeMoment, AnkleMoment in N.mm/kg; HipPower, KneePower,
 *    AnklePower in W/kg, the power in Z), then the ground reaction
 *    (NormalisedGRF, % body weight in Vicon's progression frame),
 *    components X, Y, Z as in the file. The ground reaction counts as 0
 *    where the file has none at a foot strike's frame and from foot off to
 *    the next strike (no plate carries a foot in swing). The moments and
 *    powers may lack points at the cycle's two ends only (Vicon's start
 *    where the plate's load starts and end at the next contact off the
 *    plates): up to floor(5 % of the cycle) at either end they stay NaN,
 *    the cycle counts (a point's mean over the cycles that have it) and
 *    its stance and swing values skip those frames. A cycle with any other
 *    invalid point in a channel is left out of
 *    that channel's mean and listed in `excluded` with the reason.
 */
#ifndef OFM_CYCLES_H
#define OFM_CYCLES_H

#include <stddef.h>
#include <stdio.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/quality.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { OFM_CYCLE_POINTS = 101, OFM_CYCLE_MAX_POINTS = 10001 };

/* The channels cycles are cut from, in this order. */
/* The OFM's channels come first: indexes 0 .. OFM_CYCLE_OFM_CHANNELS - 1. */
enum { OFM_CYCLE_OFM_CHANNELS = 9 };
enum { OFM_CYCLE_NCHANNELS = 21 }; /* 9 OFM, 5 Plug-in Gait angles, 6 kinetics,
                                      NormalisedGRF */
const char *ofm_cycle_channel_name(size_t ch);   /* "TIBA", ... */
/* Index of a channel name (without side prefix), or -1. */
long ofm_cycle_channel_index(const char *name);

/* Discrete values per cycle, channel and component. */
typedef enum {
    OFM_DISC_AT_STRIKE = 0,  /* at foot strike */
    OFM_DISC_AT_OFF,         /* at foot off */
    OFM_DISC_STANCE_MIN,     /* over the frames from strike to foot off */
    OFM_DISC_STANCE_MAX,
    OFM_DISC_STANCE_RANGE,
    OFM_DISC_SWING_MIN,      /* over the frames from foot off to next strike */
    OFM_DISC_SWING_MAX,
    OFM_DISC_SWING_RANGE,
    OFM_DISC_N
} ofm_discrete;
/* "at_foot_strike", "at_foot_off", "stance_min", ... */
const char *ofm_discrete_name(int d);

/* Per-trial information taken from the file. */
typedef struct ofm_cycle_trial {
    char name[256];          /* as given (usually the file name) */
    char subject[64];        /* SUBJECTS:NAMES, "" when absent */
    ofm_version version;     /* PROCESSING:OFMVersion; when absent v1.0
                                (Vicon's plug-in) for a trial with an OFM
                                channel, 0 for Plug-in Gait alone */
    char options[256];       /* model options from PROCESSING, one line */
    long first_frame;
    size_t nframes;
    double rate;
    int has_channel[2][OFM_CYCLE_NCHANNELS]; /* [side][ch] */
    size_t invalid[2][OFM_CYCLE_NCHANNELS];  /* invalid frames per channel */
    /* the file's OFM_QUALITY group (ofm/quality.h: invalid, REPLACE4-rebuilt,
     * gap-filled and outlier frames), NULL when it has none; owned by the
     * set (ofm_cycles_add_trial() leaves it NULL) */
    ofm_quality *quality;
} ofm_cycle_trial;

typedef struct ofm_cycle {
    size_t trial;            /* index into ofm_cycles.trials */
    int side;                /* OFM_LEFT / OFM_RIGHT */
    int number;              /* 1, 2, ... per trial and side */
    long strike, next_strike;/* file frame numbers */
    long foot_off;           /* file frame number, -1 when none */
    double foot_off_pct;     /* % of the cycle, NaN when none */
    double stride_time;      /* s */
    double cadence;          /* steps per minute: 120 / stride time */
    double stance_pct;       /* = foot_off_pct */
    /* curve[(ch * 3 + comp) * npoints + p]; NaN = invalid */
    double *curve;
    /* discrete[(ch * 3 + comp) * OFM_DISC_N + d]; NaN = undefined */
    double *discrete;
} ofm_cycle;

/* A cycle left out of one channel's mean. */
typedef struct ofm_cycle_exclusion {
    size_t cycle;            /* index into ofm_cycles.cycles */
    size_t channel;
    char reason[96];
} ofm_cycle_exclusion;

typedef struct ofm_cycles {
    size_t npoints;
    ofm_version version;     /* of the trials with one (all the same); 0
                                when every trial is Plug-in Gait alone */
    size_t ntrials, cap_trials;
    ofm_cycle_trial *trials;
    size_t ncycles, cap_cycles;
    ofm_cycle *cycles;
    /* filled by ofm_cycles_compute_means() */
    size_t nexcluded, cap_excluded;
    ofm_cycle_exclusion *excluded;
    /* mean[side][(ch * 3 + comp) * npoints + p], NaN where no cycle counts;
     * nmean[side][ch] = cycles in that channel's mean */
    double *mean[2], *sd[2];
    size_t nmean[2][OFM_CYCLE_NCHANNELS];
    /* mean and SD of the discrete values over the cycles kept in each
     * channel's mean: [side][(ch * 3 + comp) * OFM_DISC_N + d] */
    double *disc_mean[2], *disc_sd[2];
    /* spatio-temporal mean and SD per side over cycles (stance over those
     * with a foot off): [side][0 stride time, 1 cadence, 2 stance %] */
    double st_mean[2][3], st_sd[2][3];
    size_t st_n[2][3];
} ofm_cycles;

/* An empty set; npoints 0 means OFM_CYCLE_POINTS. NULL on bad npoints
 * (< 2 or > OFM_CYCLE_MAX_POINTS, err set) or out of memory. */
ofm_cycles *ofm_cycles_new(size_t npoints, ofm_error *err);
void ofm_cycles_free(ofm_cycles *s);

/* Add the cycles of one processed trial (its OFM channels and its EVENT
 * group's foot strikes and foot offs). name labels it in tables. A trial
 * of another OFM version than the ones before is an error (a trial of
 * Plug-in Gait alone has none and goes with either), as is a trial
 * without any OFM or Plug-in Gait channel. A trial without two foot strikes of a
 * side simply gives no cycle of that side. */
int ofm_cycles_add_c3d(ofm_cycles *s, const ofm_c3d *c, const char *name,
                       ofm_error *err);

/* The same from arrays: channels[side][ch] is nframes*3 (NaN = invalid)
 * or NULL when absent; strikes/offs[side] ascending file frame numbers.
 * info gives name, subject, version, options, first_frame, nframes, rate
 * (has_channel and invalid are filled here). */
int ofm_cycles_add_trial(ofm_cycles *s, const ofm_cycle_trial *info,
                         const double *const channels[2][OFM_CYCLE_NCHANNELS],
                         const long *const strikes[2], const size_t nstrikes[2],
                         const long *const offs[2], const size_t noffs[2],
                         ofm_error *err);

/* Means, SDs and the exclusion list over every cycle added so far. */
int ofm_cycles_compute_means(ofm_cycles *s, ofm_error *err);

/* 1 when any trial has channel ch on any side. */
int ofm_cycles_has_channel(const ofm_cycles *s, size_t ch);

/* Tidy long table: trial,side,cycle,channel,component,percent,value (empty
 * value where invalid), one row per point, every cycle. */
int ofm_cycles_write_csv(const ofm_cycles *s, const char *path,
                         ofm_error *err);
/* Discrete and spatio-temporal values per cycle, then mean and SD rows:
 * trial,side,cycle,channel,component,measure,value (docs/gait.md). */
int ofm_cycles_write_discrete_csv(const ofm_cycles *s, const char *path,
                                  ofm_error *err);
/* The same two tables to an open stream (standard output). */
void ofm_cycles_print_csv(const ofm_cycles *s, FILE *f);
void ofm_cycles_print_discrete_csv(const ofm_cycles *s, FILE *f);
/* Summary as JSON (trials, cycles with events and spatio-temporal values,
 * exclusions, spatio-temporal means) to f. */
int ofm_cycles_write_json(const ofm_cycles *s, FILE *f);

/* Model version a processed file says (PROCESSING:OFMVersion), 0 when it
 * says none (Vicon's files: v1.0). */
ofm_version ofm_file_version(const ofm_c3d *c);

/* ---- flat accessors for language bindings (ctypes) -------------------- */

/* Read a processed C3D file and add its cycles (name: its base name). */
int ofm_capi_cycles_add_file(ofm_cycles *s, const char *path, ofm_error *err);
/* Read the n processed C3D files of a session and add their cycles, each
 * named relative to the deepest folder holding them all, '/' between
 * folders on every platform ("walk01.c3d" when they share one folder;
 * "S1/walk01.c3d", "S2/walk01.c3d" from two): never an absolute path, and
 * two trials of one name from two folders get two names. The same file
 * given twice (another spelling, "..", a link) is refused (OFM_EUSAGE).
 * folder (may be NULL) receives that common folder, canonical. What `ofm
 * cycles`, `norms build` and `report` do. */
int ofm_cycles_add_files(ofm_cycles *s, const char *const *paths, size_t n, char *folder,
                         size_t folder_size, ofm_error *err);
size_t ofm_capi_cycles_ncycles(const ofm_cycles *s);
size_t ofm_capi_cycles_ntrials(const ofm_cycles *s);
size_t ofm_capi_cycles_npoints(const ofm_cycles *s);
int ofm_capi_cycles_version(const ofm_cycles *s);
const char *ofm_capi_cycles_trial_name(const ofm_cycles *s, size_t t);
const char *ofm_capi_cycles_trial_subject(const ofm_cycles *s, size_t t);
/* Cycle i: trial index, side, number; frames[3] = strike, next strike,
 * foot off (-1 none); st[4] = stride time, cadence, stance %, foot off %.
 * 0, or -1 for a bad index. */
int ofm_capi_cycles_info(const ofm_cycles *s, size_t i, size_t *trial,
                         int *side, int *number, long *frames, double *st);
/* Cycle i's curves (OFM_CYCLE_NCHANNELS * 3 * npoints) and discrete values
 * (OFM_CYCLE_NCHANNELS * 3 * OFM_DISC_N); NULL for a bad index. */
const double *ofm_capi_cycles_curve(const ofm_cycles *s, size_t i);
const double *ofm_capi_cycles_discrete(const ofm_cycles *s, size_t i);
/* Means (after ofm_cycles_compute_means), laid out as a curve; NULL
 * before. nmean: cycles in channel ch's mean of side. */
const double *ofm_capi_cycles_mean(const ofm_cycles *s, int side);
const double *ofm_capi_cycles_sd(const ofm_cycles *s, int side);
size_t ofm_capi_cycles_nmean(const ofm_cycles *s, int side, size_t ch);
size_t ofm_capi_cycles_nexcluded(const ofm_cycles *s);
/* Exclusion i: cycle index, channel, reason; 0 or -1. */
int ofm_capi_cycles_excluded(const ofm_cycles *s, size_t i, size_t *cycle,
                             size_t *ch, const char **reason);

#ifdef __cplusplus
}
#endif
#endif
