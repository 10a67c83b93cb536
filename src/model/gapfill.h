/*
 * gapfill.h — optional filling of marker gaps from rigid marker clusters.
 *
 * Owns: nothing but the trial ofm_gapfill_copy() returns, which the caller
 * releases with ofm_trial_free().
 *
 * Why: BodyBuilder's REPLACE4 (v1.0) fills a missing marker of a cluster of
 * four from the other three and the marker's AVERAGE position in their
 * frame. The forefoot and the shank skin are not rigid, so inside a gap the
 * filled marker drifts from where it really is (docs/robustness.md measures
 * it). This module is an alternative that runs BEFORE the model, so the
 * model (and REPLACE4) sees no gap where it could fill one:
 *
 *   for each frame where a cluster marker is missing and at least three
 *   other markers of the cluster are visible (and not collinear), the
 *   cluster's reference shape is fitted to the visible markers by least
 *   squares (Horn's unit-quaternion method, which always gives a proper
 *   rotation: no reflection can occur, so no determinant correction is
 *   needed) and the missing marker is put where the fitted shape has it.
 *
 *   With OFM_GAPFILL_EDGES the missing marker's offset from the fitted
 *   shape (in cluster coordinates), measured in the last frame before and
 *   the first frame after the gap, is interpolated linearly across the gap,
 *   which follows slow non-rigid deformation of the cluster.
 *
 * The reference shape is either given (e.g. from the static trial) or the
 * Procrustes mean of the trial's own frames in which every marker of the
 * cluster is visible. Visible samples are never changed; samples that
 * cannot be filled stay NaN.
 *
 * Clusters (per side, L/R prefix): tibia ANK HFB TUB SHN (+MMA when
 * present), hindfoot HEE LCA STL CPG (+PCA), forefoot P1M D5M TOE P5M
 * (+D1M): the REPLACE4 clusters plus the static-only markers. A cluster
 * member absent from the trial by label is simply not part of the cluster.
 */
#ifndef OFM_GAPFILL_H
#define OFM_GAPFILL_H

#include <stddef.h>

#include "ofm/model.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    OFM_GAPFILL_RIGID = 1,  /* rigid fit of the reference shape */
    OFM_GAPFILL_EDGES = 2   /* + offsets interpolated between gap edges */
};

/* The mode ofm_settings.gap_fill = 1 selects (the better of the two, see
 * docs/robustness.md). */
#define OFM_GAPFILL_DEFAULT (OFM_GAPFILL_RIGID | OFM_GAPFILL_EDGES)

enum { OFM_GAPFILL_MAX_CLUSTER = 8 };

/* Procrustes mean shape (n*3, centred) of the n markers over the frames
 * where all are visible. Returns the number of such frames (0: no shape,
 * *shape untouched), or -1 for bad arguments / absent marker. */
long ofm_gapfill_shape(const ofm_trial *t, const char *const *names,
                       size_t n, double *shape);

/* Least-squares rigid fit: R (row-major 3x3, proper rotation) and tr such
 * that x[i] ~= R*s[i] + tr over the k points with use[i] != 0. Returns 0, or
 * -1 when fewer than 3 points are used, they are collinear in s, or a value
 * is not finite. */
int ofm_gapfill_fit(const double *s, const double *x, const int *use,
                    size_t k, double R[9], double tr[3]);

/* ofm_gapfill_fit() without its checks of the shape, for a caller that
 * knows the used points of s (use NULL: all k) are 3 or more and span a
 * plane: 0, or -1 when a value is not finite. */
int ofm_gapfill_fit_points(const double *s, const double *x, const int *use, size_t k,
                           double R[9], double tr[3]);

/* out = R*p + tr (a fit's shape point into the lab), and its inverse
 * out = R^T (p - tr) (a lab point into shape coordinates). */
void ofm_gapfill_apply(const double R[9], const double tr[3], const double p[3],
                       double out[3]);
void ofm_gapfill_apply_inverse(const double R[9], const double tr[3], const double p[3],
                               double out[3]);

/* Fill the gaps of one cluster of t in place. shape: n*3 reference
 * coordinates in any frame, or NULL for the trial's own mean shape. flags:
 * OFM_GAPFILL_RIGID [| OFM_GAPFILL_EDGES]. Returns the number of marker
 * samples filled (>= 0) or -1 with err set. */
long ofm_gapfill_cluster(ofm_trial *t, const char *const *names, size_t n,
                         const double *shape, int flags, ofm_error *err);

/* Fill every OFM cluster of both sides of t. ref: trial whose mean cluster
 * shapes to use (the static trial), or NULL for t's own. Returns samples
 * filled or -1. */
long ofm_gapfill_trial(ofm_trial *t, const ofm_trial *ref, int flags,
                       ofm_error *err);

/* A filled copy of t (t itself is not changed); NULL with err on failure. */
ofm_trial *ofm_gapfill_copy(const ofm_trial *t, const ofm_trial *ref,
                            int flags, ofm_error *err);

/* A copy of t (NULL with err when out of memory). */
ofm_trial *ofm_gapfill_dup(const ofm_trial *t, ofm_error *err);

/* ---- the trial filler (GapFill = auto; gapfill_auto.c) -------------------
 *
 * Fills the gaps of the lower-body markers of a trial (the OFM's and Plug-in
 * Gait's: L/R ASI PSI THI KNE TIB ANK HEE TOE HFB TUB SHN CPG STL LCA P1M
 * P5M D5M HLX NAV MMA PCA D1M, SACR) from what the rest of the trial knows,
 * before any model runs, and says per gap what it did. A gap is filled
 * only when the method chosen for it, tried on gaps of the same length cut
 * where the marker is visible, stayed within max_error_mm there; otherwise
 * it stays missing and its record says why. Visible samples never change.
 * Method and acceptance rule: gapfill_auto.c and docs/robustness.md. */

/* Acceptance: the largest marker error over the test gaps, as an angle
 * across the reference markers (est_deg below), degrees; and in mm. */
#define OFM_GAPFILL_MAX_ERROR_DEG 8.0
#define OFM_GAPFILL_MAX_ERROR_MM 10.0
/* Longest gap filled, frames (0: no limit but the test gaps'). */
#define OFM_GAPFILL_MAX_GAP 0

typedef struct ofm_gapfill_opts {
    double max_error_deg;    /* acceptance bounds (OFM_GAPFILL_MAX_ERROR_DEG */
    double max_error_mm;     /* and _MM); a gap must meet both */
    size_t max_gap;          /* frames; 0 = no limit */
    int method;              /* -1: the best on the test gaps; else force
                                one (0 rigid, 1-2 regression, 3 stride,
                                4 cubic, 5 lab cubic, 6 average), for
                                measurements */
    int debug;               /* print what it chose (measurements; one
                                thread then, so the lines keep their order) */
    int threads;             /* 2 (the default): when two or more markers
                                have gaps, a second thread fills about half
                                of them, whole markers each; 1: all on the
                                calling thread. The same bits either way */
} ofm_gapfill_opts;

void ofm_gapfill_opts_init(ofm_gapfill_opts *o);

/* What the filler did with one gap. */
typedef struct ofm_gap_record {
    char marker[32];
    long first, last;        /* C3D frame numbers, inclusive */
    size_t nframes;
    int filled;              /* 1: filled; 0: left missing (reason) */
    char method[16];         /* "rigid", "regression", "stride", "cubic",
                                "lab cubic", "average", or "" when none
                                was tried */
    double est_mm;           /* largest error over the test gaps, mm (NaN
                                when untested) */
    double est_deg;          /* the same as an angle across the reference
                                markers: est_mm / their RMS distance from
                                their centre, degrees */
    size_t ntests;           /* test gaps it was tried on */
    char reason[128];        /* why it was left missing, "" when filled */
} ofm_gap_record;

/* Every gap of the trial, in marker then frame order; gaps is malloc'd,
 * released by ofm_gap_report_free(). */
typedef struct ofm_gap_report {
    size_t ngaps;
    ofm_gap_record *gaps;
} ofm_gap_report;

void ofm_gap_report_free(ofm_gap_report *r);

/* 1 when a marker ofm_gapfill_auto() fills has a missing sample in t. */
int ofm_gapfill_needed(const ofm_trial *t);

/* Fill t in place. opts NULL = defaults; rep (may be NULL) receives one
 * record per gap. Returns the samples filled (0 with no gap: nothing is
 * computed), or -1 with err set (out of memory). */
long ofm_gapfill_auto(ofm_trial *t, const ofm_gapfill_opts *opts,
                      ofm_gap_report *rep, ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
