/*
 * v11.c — OFM version 1.1 ("as described"). Placeholder: the v1.1 tables
 * and the switch points (single_tibia, new_hindfoot_flat, new_hallux) are
 * filled in by the v1.1 work; until then version 1.1 is refused cleanly.
 */
#include "model/model_priv.h"

int ofm_v11_calibrate(const ofm_trial *stat, const ofm_settings *s,
                      ofm_calib **out, ofm_error *err)
{
    (void)stat;
    (void)s;
    if (out)
        *out = NULL;
    return ofm_error_set(err, OFM_EUSAGE, "version 1.1 not available yet");
}

int ofm_v11_process(const ofm_trial *dyn, const ofm_calib *cal,
                    const ofm_settings *s, ofm_outputs **out, ofm_error *err)
{
    (void)dyn;
    (void)cal;
    (void)s;
    if (out)
        *out = NULL;
    return ofm_error_set(err, OFM_EUSAGE, "version 1.1 not available yet");
}
