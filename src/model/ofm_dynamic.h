/*
 * ofm_dynamic.h — extra control over ofm_process_dynamic() (model.h).
 *
 * Owns: nothing.
 *
 * The laboratory frame of TIBA/HFTFL/PELAng/FTA: x = walking direction,
 * z = up (lab Z), y = z x x. Vicon takes x along +-Y (or +-X with
 * TravelDirectionX) with the sign from PEL0 vs SACR. OFM_LAB_AXIS (default)
 * picks the lab axis (+-X or +-Y) nearest the walking direction found in
 * the data, so the angles do not change when the lab is turned by a
 * multiple of 90 degrees whatever TravelDirectionX says. OFM_LAB_FREE uses
 * the walking direction itself (any lab orientation; not Vicon's numbers
 * when the subject does not walk along an axis). OFM_LAB_AUTO (default)
 * is OFM_LAB_AXIS when the walking direction is within
 * OFM_LAB_SNAP_DEG of a lab axis, as in a lab set up for Vicon, and
 * OFM_LAB_FREE otherwise (a lab turned by an odd angle), so that neither
 * case makes TIBA's rotation absurd.
 */
#ifndef OFM_MODEL_DYNAMIC_H
#define OFM_MODEL_DYNAMIC_H

#include "ofm/model.h"

typedef enum {
    OFM_LAB_AUTO = 0,
    OFM_LAB_AXIS = 1,
    OFM_LAB_FREE = 2
} ofm_lab_mode;

#define OFM_LAB_SNAP_DEG 10.0

typedef struct ofm_process_opts {
    ofm_lab_mode lab_mode;
} ofm_process_opts;

/* ofm_process_dynamic() with options (opts may be NULL = defaults). */
int ofm_process_dynamic_ex(const ofm_trial *dyn, const ofm_calib *cal,
                           const ofm_settings *overrides,
                           const ofm_process_opts *opts, ofm_outputs **out,
                           ofm_error *err);

#endif
