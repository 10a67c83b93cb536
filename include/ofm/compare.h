/*
 * compare.h — comparing model outputs: per-channel RMSE and NRMSE, and
 * reading output channels back from a processed C3D file.
 *
 * Owns: the arrays returned by ofm_c3d_channel() (caller frees with free()).
 * Nothing else is allocated.
 *
 * Definitions (as in the openOFM paper, section 3):
 *   RMSE  = sqrt(mean over frames of (ours - reference)^2), degrees for
 *           angles, over the frames where BOTH values are valid;
 *   range = max - min of the reference over its valid frames in the same
 *           frames;
 *   NRMSE = RMSE / range (NaN when the range is 0 or no frame is common).
 * Two series are aligned by their 1-based first frame numbers, so a trial
 * and a cropped copy compare frame for frame.
 */
#ifndef OFM_COMPARE_H
#define OFM_COMPARE_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One component of one channel compared with a reference. */
typedef struct ofm_diff {
    size_t n;        /* frames where both are valid */
    double rmse;     /* NaN when n == 0 */
    double range;    /* of the reference over those frames */
    double nrmse;    /* rmse / range, NaN when undefined */
    double max_abs;  /* largest |ours - reference| */
} ofm_diff;

/* Compare component comp (0, 1, 2) of two nframes*3 series (NaN = invalid).
 * a starts at 1-based frame first_a and has na frames; b likewise. */
void ofm_diff_series(const double *a, long first_a, size_t na,
                     const double *b, long first_b, size_t nb, int comp,
                     ofm_diff *out);

/* Index of the POINT channel `name` in c, accepting a subject prefix
 * ("Subject:RHFTBA") when no exact label matches; -1 when absent. */
long ofm_c3d_channel_index(const ofm_c3d *c, const char *name);

/* Channel `name` as nframes*3 doubles in a malloc'd array (caller frees),
 * invalid samples (residual < 0) as NaN. Returns NULL with err set when the
 * channel is absent (OFM_EMODEL) or memory runs out. */
double *ofm_c3d_channel(const ofm_c3d *c, const char *name, ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
