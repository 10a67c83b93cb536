/*
 * model_priv.h — what ofm_static.c, ofm_dynamic.c and v11.c share: settings
 * resolution and the version dispatch.
 *
 * Owns: nothing.
 */
#ifndef OFM_MODEL_PRIV_H
#define OFM_MODEL_PRIV_H

#include "ofm/model.h"

/* Copy s (may be NULL) with every option the version fixes filled in:
 * version (default 1.0), replace4/single_tibia/new_hindfoot_flat/new_hallux
 * from the version, per-side flags 0 when unset, angles 0 when unset. */
void ofm_resolve_settings(ofm_settings *out, const ofm_settings *s);

#endif
