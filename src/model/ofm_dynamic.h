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
 * when the subject does not walk along an axis).
 */
#ifndef OFM_MODEL_DYNAMIC_H
#define OFM_MODEL_DYNAMIC_H

#include "ofm/model.h"

typedef enum { OFM_LAB_AXIS = 0, OFM_LAB_FREE = 1 } ofm_lab_mode;

typedef struct ofm_process_opts {
    ofm_lab_mode lab_mode;
} ofm_process_opts;

/* ofm_process_dynamic() with options (opts may be NULL = defaults). */
int ofm_process_dynamic_ex(const ofm_trial *dyn, const ofm_calib *cal,
                           const ofm_settings *overrides,
                           const ofm_process_opts *opts, ofm_outputs **out,
                           ofm_error *err);

#endif
