/*
 * replace4.h — BodyBuilder's REPLACE4 smoothing / gap filling of four
 * markers fixed on one segment.
 *
 * Owns: nothing; works in place on the caller's trajectories and returns
 * its scratch memory before returning.
 *
 * Each marker k is predicted from the other three through the sub-frame
 * [p(k+2), p(k+1) - p(k+2), p(k+2) - p(k+3)] (order xyz, indices mod 4)
 * and its local position averaged over the frames of this trial where both
 * exist, leaving out the trial's last frame as Vicon's BodyBuilder does
 * (see docs/model-v1.0.md: that is what reproduces Vicon's numbers). All four predictions use the original markers; then each marker
 * becomes (marker + prediction)/2, or the prediction where the marker is
 * missing, or stays as it is where the prediction is missing.
 */
#ifndef OFM_MODEL_REPLACE4_H
#define OFM_MODEL_REPLACE4_H

#include <stddef.h>

#include "ofm/error.h"

/* p[0..3]: nframes * 3 each. Returns OFM_OK or OFM_ENOMEM. If `local` is
 * not NULL it receives the four averaged local positions (for reports). */
int ofm_replace4(double *p[4], size_t nframes, double local[4][3],
                 ofm_error *err);

#endif
