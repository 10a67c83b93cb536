/*
 * detect_priv.h — the parts of gait event detection (private to libofm):
 * which markers a trial's feet and pelvis have (detect_markers.c), the
 * markers as detection reads them (detect_prep.c), and the kinematic
 * detector (detect_kin.c); detect.c puts them together with the force
 * plates (include/ofm/forceplate.h) as ofm_events_detect().
 *
 * Owns: nothing beyond the caller's structs; the candidate list of
 * det_kinematic() is malloc'd and freed by the caller (det_cands_free),
 * and so is the samples' copy of det_prepare_markers() / det_smooth().
 *
 * Times are seconds from the capture start: sample index i of the trial
 * is at (first_frame - 1 + i) / rate.
 */
#ifndef OFM_DETECT_PRIV_H
#define OFM_DETECT_PRIV_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

enum { DET_LEFT = 0, DET_RIGHT = 1 };

#define DET_MAX_ALT 6

/* One foot's markers (point indices, -1 for none), each list in the order
 * of preference of its role (docs/gait.md lists the names): the heel (HEE,
 * heel, CAL, FCC ... then the ankle), the toe (TOE, TO, MT2 ... HLX), the
 * ankle (ANK, LM ...), and others of the foot (MT5 ...) for the plates. */
typedef struct det_foot {
    long heel[DET_MAX_ALT], toe[DET_MAX_ALT];
    size_t nheel, ntoe;
    long ankle;
    long other[DET_MAX_ALT];
    size_t nother;
} det_foot;

/* The pelvis reference: one marker (b < 0) or the midpoint of two. */
typedef struct det_pelvis {
    long a, b;
    const char *what;        /* "sacrum", "PSIS", "ASIS" */
} det_pelvis;

typedef struct det_markers {
    det_foot foot[2];
    det_pelvis pelvis;       /* the first of refs */
    det_pelvis refs[3];      /* sacrum, PSIS, ASIS: those the trial has */
    size_t nrefs;
    int have_pelvis;
    int up, up_sign;         /* the vertical: axis 0..2 and its sign */
    int h0, h1;              /* the two horizontal axes */
} det_markers;

/* The markers of c by name: the subject prefix ("Matt:") and case aside,
 * '.', '_', '-' and spaces ignored, the side as a prefix (L, R, Left,
 * Right) or a suffix after a separator ("Heel_L"). A marker counts only
 * when it has a valid sample. The vertical is +Z unless the pelvis stands
 * above the feet along another axis (a Y-up lab). */
void det_find_markers(const ofm_c3d *c, det_markers *m);

/* The markers as detection reads them (detect_prep.c). Each works on
 * *pts, a copy of c->points that the first change makes (malloc'd, the
 * caller frees it; NULL while nothing changed), and returns 0 or
 * OFM_ENOMEM.
 *  - det_prepare_markers: each marker of m, in one pass: a sample exactly
 *    at the origin made invalid (ofm_c3d_marker_valid), a sample whose
 *    distance from the mean of its two neighbours would need an
 *    acceleration above max_acc (mm/s^2) made invalid (a ghost or a
 *    swapped marker for a frame), then every interior gap of at most
 *    max_s seconds filled by the cubic Hermite curve between the valid
 *    samples on either side (their one-frame differences as slopes);
 *    *noise = the SD (mm) of the white noise on m's first pelvis
 *    reference, from the median |third difference|, where it is above
 *    noise_limit (else, or without a pelvis reference, 0);
 *  - det_smooth: m's markers through a zero-phase 2nd-order Butterworth
 *    low-pass at fc Hz (at most a quarter of the rate), each run of at
 *    least DET_SMOOTH_MIN_RUN valid samples on its own;
 *  - det_to_mm: every sample of c times mm (mm per POINT:UNITS unit), so
 *    that detection's lengths are in mm; nothing when mm is 1. */
#define DET_SMOOTH_MIN_RUN 12
int det_prepare_markers(const ofm_c3d *c, const det_markers *m, double max_acc, double max_s,
                        double noise_limit, float **pts, double *noise, ofm_error *err);
int det_smooth(const ofm_c3d *c, const det_markers *m, double fc, float **pts, ofm_error *err);
int det_to_mm(const ofm_c3d *c, double mm, float **pts, ofm_error *err);

/* 1 when point p of c is valid in frame f (p < 0: no). */
int det_valid(const ofm_c3d *c, size_t f, long p);

/* A detected event. */
typedef struct det_cand {
    double t;                /* s from the capture start */
    int side, kind;          /* kind: 0 foot strike, 1 foot off */
    int force;               /* from a force plate */
    int matched;             /* auto: replaced by a plate event */
    long marker;             /* kinematic: the marker it came from */
    double heading;          /* kinematic: walking direction there (rad, lab) */
    double speed;            /* kinematic: walking speed there (mm/s); NAN unknown */
} det_cand;

typedef struct det_cands {
    size_t n, cap;
    det_cand *v;
} det_cands;

int det_cands_push(det_cands *l, det_cand c, ofm_error *err);
void det_cands_free(det_cands *l);

/* Kinematic events of c into *out (appended): refine = 0 gives plain Zeni
 * 2008 (the extrema only). *sides gets bit s for every side that gave
 * events or could (its markers swing); note (note_size) says what was
 * used. 0, or an error (OFM_EMODEL: no pelvis, no walking direction, no
 * foot marker that moves; OFM_ENOMEM). */
int det_kinematic(const ofm_c3d *c, const det_markers *m, int refine, det_cands *out,
                  int *sides, char *note, size_t note_size, ofm_error *err);

#endif
