/*
 * reruns.h — the heel as Vicon's older OFM plug-in leaves it after K runs
 * of its pipeline on one trial (MODEL_NOTES §8.2, docs/model-v1.0.md).
 *
 * Owns: an ofm_heel_hist and its five arrays (ofm_heel_hist_free).
 *
 * The older plug-in applies REPLACE4 to the heel marker in place and writes
 * it out as HE1; the next run of the pipeline takes that HE1 as its heel
 * and smooths it again, with LCA, STL and CPG raw each time. So after K
 * runs the stored HE1 is K passes of REPLACE4 on the raw HEE, and the
 * hindfoot of the last run is built on it, with LCA and STL as pass K
 * returned them. Each pass averages over every frame (the older plug-in's
 * REPLACE4). Passes need the whole trial's heel cluster: a trial processed
 * in blocks gathers it first (ofm_heel_hist_add, block by block).
 */
#ifndef OFM_MODEL_RERUNS_H
#define OFM_MODEL_RERUNS_H

#include <stddef.h>

#include "model/segments.h"
#include "ofm/error.h"

/* Stored HE1 within this of K passes on every frame where both exist (mm):
 * what single-precision storage leaves is 1e-4 mm; a pass more or less
 * moves the heel by 1e-2 mm or more in the trials we have. */
#define OFM_RERUNS_FIT_MM 1e-3

enum { OFM_HEEL_HEE, OFM_HEEL_LCA, OFM_HEEL_STL, OFM_HEEL_CPG, OFM_HEEL_HE1,
       OFM_HEEL_N };

/* One side's heel cluster over the whole trial: nframes * 3 each, NaN where
 * missing (an absent marker is all NaN). m[OFM_HEEL_HEE] is the raw heel
 * (HEE; HE1 when the trial has no HEE, then nothing can be detected). */
typedef struct ofm_heel_hist {
    size_t n, cap;
    double *m[OFM_HEEL_N];
    int have_raw;     /* HEE labelled */
    int have_he1;     /* HE1 labelled (a processed trial's output) */
} ofm_heel_hist;

void ofm_heel_hist_init(ofm_heel_hist *h);
void ofm_heel_hist_free(ofm_heel_hist *h);
/* Append the frames of block p (blocks in frame order). */
int ofm_heel_hist_add(ofm_heel_hist *h, const ofm_pts *p, int side,
                      ofm_error *err);

/* K passes (1..OFM_VICON_RERUNS_MAX) on the raw heel: avg[j] receives the
 * four averages of pass j + 1, which ofm_v10_prepare() applies (through
 * ofm_r4_side.heel). dev (may be NULL) receives for every pass j + 1 the
 * largest distance (mm) between the heel after it and the stored HE1 over
 * the frames where both exist (NaN when there is no HE1 or no common
 * frame). */
int ofm_heel_passes(const ofm_heel_hist *h, int K,
                    double avg[][4][3], double *dev, ofm_error *err);

/* The number of runs whose heel the stored HE1 is: the fewest passes
 * within OFM_RERUNS_FIT_MM (*k; 0 when none up to OFM_VICON_RERUNS_MAX
 * fits or there is nothing to compare) and the closest (*best; 0 when
 * there is nothing to compare); *dev: HE1's largest distance (mm) from
 * pass *k, or from pass *best when none fits (NaN: nothing compared). */
int ofm_heel_detect(const ofm_heel_hist *h, int *k, int *best, double *dev,
                    ofm_error *err);

#endif
