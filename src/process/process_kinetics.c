/*
 * process_kinetics.c — Plug-in Gait kinetics in the combined pass: whether
 * they run on a trial (the settings' Kinetics, --kinetics: on, off, auto),
 * with which plates (ForcePlates, --plates), their whole-trial channels
 * computed once the PiG stream is open (ofm_pig_kinetics_c3d), served
 * block by block beside PiG's, and the plate assignment in the data
 * quality.
 */
#include "process/process_priv.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int process_kinetics_mode(const ofm_settings *over)
{
    return over && over->kinetics_mode >= 0 ? over->kinetics_mode : OFM_KINETICS_AUTO;
}

int process_kinetics_open(const ofm_c3d *c, const char *source, const ofm_settings *over,
                          ofm_pig_stream *pig, const ofm_pig_values *pv, ofm_outputs **kin,
                          ofm_kinetics_info *ki, ofm_error *err)
{
    int mode = process_kinetics_mode(over);
    const char *name = source ? source : "walking trial";
    *kin = NULL;
    memset(ki, 0, sizeof *ki);
    if (mode == OFM_KINETICS_OFF)
        return OFM_OK;
    if (!pig) {
        if (mode == OFM_KINETICS_ON)
            return ofm_error_set(err, OFM_EMODEL,
                                 "%s: --kinetics on needs Plug-in Gait, which did not run",
                                 name);
        snprintf(ki->note, sizeof ki->note, "kinetics not run: Plug-in Gait did not run");
        return OFM_OK;
    }
    double bm = pv->bodymass;
    if (isnan(bm) || bm == 0.0) {
        if (mode == OFM_KINETICS_ON)
            return ofm_error_set(err, OFM_EMODEL,
                                 "%s: --kinetics on needs Bodymass (kg): give it in the "
                                 "subject's values or --set Bodymass=KG", name);
        snprintf(ki->note, sizeof ki->note, "kinetics not run: no Bodymass");
        return OFM_OK;
    }
    if (!(bm >= OFM_BODYMASS_MIN_KG && bm <= OFM_BODYMASS_MAX_KG)) {
        if (mode == OFM_KINETICS_ON)
            return ofm_error_set(err, OFM_EMODEL,
                                 "%s: Bodymass is %g, not a body mass in kg (0.1 to 1000): "
                                 "set PROCESSING:Bodymass, the subject's values or --set "
                                 "Bodymass=KG", name, bm);
        snprintf(ki->note, sizeof ki->note,
                 "kinetics not run: Bodymass is %g, not a body mass in kg (0.1 to 1000)", bm);
        return OFM_OK;
    }
    int rc = ofm_pig_kinetics_c3d(c, source, pig, pv->bodymass,
                                  over ? over->force_plates : NULL,
                                  mode == OFM_KINETICS_ON, kin, ki, err);
    if (rc == OFM_OK && !ki->ran && !strstr(ki->note, "not run")) {
        char why[sizeof ki->note];
        snprintf(why, sizeof why, "%s", ki->note);
        snprintf(ki->note, sizeof ki->note, "kinetics not run: %.200s", why);
    }
    return rc;
}

void process_kinetics_block(const ofm_outputs *kin, size_t f0, ofm_channel *dst)
{
    for (size_t i = 0; kin && i < kin->nchannels; i++) {
        dst[i] = kin->channels[i];
        dst[i].xyz = kin->channels[i].xyz + 3 * f0;
    }
}

void process_kinetics_quality(ofm_quality *q, const ofm_kinetics_info *ki)
{
    if (q && ki && ki->ran)
        snprintf(q->force_plates, sizeof q->force_plates, "%s", ki->note);
}

int process_kinetics_trial(const ofm_c3d *c, const char *source, const ofm_settings *over,
                           const ofm_pig_values *pv, ofm_outputs *p, ofm_kinetics_info *ki,
                           ofm_error *err)
{
    memset(ki, 0, sizeof *ki);
    if (process_kinetics_mode(over) == OFM_KINETICS_OFF)
        return OFM_OK;
    ofm_pig_stream *st = NULL;
    ofm_outputs *kin = NULL;
    int rc = ofm_pig_stream_open_c3d(c, source, pv, 0, &st, err);
    if (rc == OFM_OK)
        rc = process_kinetics_open(c, source, over, st, pv, &kin, ki, err);
    ofm_pig_stream_close(st);
    if (rc == OFM_OK && kin)
        rc = process_merge_outputs(p, kin, err); /* kin consumed */
    return rc;
}
