/*
 * quality_priv.h — how the model fills an ofm_quality (ofm/quality.h)
 * while it runs: frame ranges, the cluster-distance outlier test, and the
 * samples REPLACE4 or GapFill supplied.
 *
 * Owns: an ofm_qpairs' distance arrays (ofm_qpairs_free) and the masks
 * ofm_qmask_*() return (the caller frees them with free()).
 */
#ifndef OFM_QUALITY_PRIV_H
#define OFM_QUALITY_PRIV_H

#include <stddef.h>

#include "model/gapfill.h"
#include "model/segments.h"
#include "ofm/model.h"
#include "ofm/quality.h"

/* An empty quality record of a trial; NULL when out of memory. */
ofm_quality *ofm_quality_new(size_t nframes, long first_frame);

/* The entry of that name and kind, appended (no frames) when absent. */
ofm_quality_entry *ofm_quality_entry_get(ofm_quality *q, const char *name,
                                         ofm_quality_kind kind,
                                         ofm_error *err);

/* Add one frame (frames must come in ascending order). */
int ofm_quality_mark(ofm_quality_entry *e, long frame, ofm_error *err);

/* Count the invalid frames of every channel of a block of outputs (blocks
 * in order, the same channels in each) and the frames where some channel
 * is valid. */
int ofm_quality_count_block(ofm_quality *q, const ofm_outputs *o,
                            ofm_error *err);

/* Move every entry of from to the end of q (from is freed). */
int ofm_quality_append(ofm_quality *q, ofm_quality *from, ofm_error *err);

/* The cluster-distance outlier test over a whole trial given in blocks. */
typedef struct ofm_qpairs {
    size_t nframes;   /* of the trial */
    size_t used;      /* frames added so far */
    long first_frame;
    float *d[2][3][6]; /* per side, cluster, pair: distance, NaN = missing */
} ofm_qpairs;

int ofm_qpairs_init(ofm_qpairs *qp, size_t nframes, long first_frame,
                    ofm_error *err);
/* The raw cluster markers of the next p->nframes frames. */
void ofm_qpairs_add(ofm_qpairs *qp, const ofm_pts *p);
/* Medians, then OUTLIER entries in q (bound OFM_QUALITY_OUTLIER_MM). */
int ofm_qpairs_finish(ofm_qpairs *qp, ofm_quality *q, ofm_error *err);
void ofm_qpairs_free(ofm_qpairs *qp);

/* REPLACE4 rebuilds: the missing frames of a side's 12 cluster markers
 * before REPLACE4 (12 * p->nframes bytes, NULL when out of memory), then
 * the frames it filled as REPLACE4 entries (frame0 = the block's first
 * C3D frame). */
unsigned char *ofm_qmask_replace4(const ofm_pts *p, int side);
int ofm_qmask_replace4_done(ofm_quality *q, const unsigned char *mask,
                            const ofm_pts *p, int side, long frame0,
                            ofm_error *err);

/* GapFill: the missing samples of every marker of t (nmarkers * nframes
 * bytes), then the samples the fill supplied as GAPFILL entries. */
unsigned char *ofm_qmask_trial(const ofm_trial *t);
int ofm_qmask_trial_done(ofm_quality *q, const unsigned char *mask,
                         const ofm_trial *t, ofm_error *err);

/* GapFill = auto: its gap records as GAPFILL entries (the frames filled,
 * worst = the largest test-gap error, detail = the methods) and UNFILLED
 * entries (the frames left missing, detail = the first reason). */
int ofm_quality_add_gaps(ofm_quality *q, const ofm_gap_report *r,
                         ofm_error *err);

#endif
