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

#ifdef __cplusplus
}
#endif
#endif
