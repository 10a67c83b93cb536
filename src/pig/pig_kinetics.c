/*
 * pig_kinetics.c — Plug-in Gait kinetics of a walking trial
 * (ofm_pig_kinetics_c3d, ofm/kinetics.h): the whole trial's segments from
 * the PiG stream, the ground reaction per foot from the force plates
 * (grf.h, on the PiG AJC), the stance frames from the trial's events, the
 * inverse dynamics (kinetics.h), and the channels as Vicon writes them.
 *
 * The events are read here from the EVENT group (CONTEXTS, LABELS, TIMES
 * as 2 x N or flat pairs, as the gait layer reads them): the gait layer
 * sits above this one. Only "Foot Strike" and "Foot Off" of Left and
 * Right count.
 */
#include "ofm/kinetics.h"

#include "ofm/forceplate.h"
#include "pig/grf.h"
#include "pig/kinetics.h"
#include "pig/pig_priv.h"
#include "util/text.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- stance frames from the EVENT group ---------------------------------- */

typedef struct side_event {
    double t;   /* s */
    int strike; /* 1 Foot Strike, 0 Foot Off */
} side_event;

static int cmp_event(const void *a, const void *b)
{
    const side_event *x = a, *y = b;
    return (x->t > y->t) - (x->t < y->t);
}

/* The complete stances of each side (a Foot Strike and the next Foot Off)
 * as stance flags (ofm_kin_stance_frames). flags[s]: n bytes, zeroed by the
 * caller. 0, or OFM_ENOMEM. */
static int stance_flags(const ofm_c3d *c, unsigned char *flags[2], ofm_error *err)
{
    const ofm_c3d_param *times = ofm_c3d_find_param(c, "EVENT", "TIMES");
    const ofm_c3d_param *ctx = ofm_c3d_find_param(c, "EVENT", "CONTEXTS");
    const ofm_c3d_param *lab = ofm_c3d_find_param(c, "EVENT", "LABELS");
    if (!times || !ctx || !lab || times->type == OFM_C3D_CHAR || times->count < 2)
        return OFM_OK; /* no events: no stance frames */
    size_t n = times->count / 2;
    int legacy = ofm_grf_ngrf_legacy(c, NULL, 0); /* the position rule */
    side_event *ev = malloc(n * sizeof *ev);
    double (*st)[2] = malloc((n + 1) * sizeof *st);
    if (!ev || !st) {
        free(ev);
        free(st);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for the events");
    }
    for (int s = 0; s < 2; s++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            char cx[64], lb[64];
            double mins, secs;
            if (ofm_c3d_param_string(c, "EVENT", "CONTEXTS", i, cx, sizeof cx) != 0 ||
                ofm_c3d_param_string(c, "EVENT", "LABELS", i, lb, sizeof lb) != 0 ||
                ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i, &mins) != 0 ||
                ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i + 1, &secs) != 0)
                continue;
            if (!ofm_text_eq_nocase(cx, s ? "Right" : "Left"))
                continue;
            int strike = ofm_text_eq_nocase(lb, "Foot Strike") ? 1 : ofm_text_eq_nocase(lb, "Foot Off") ? 0 : -1;
            double t = mins * 60.0 + secs;
            if (strike < 0 || !isfinite(t))
                continue;
            ev[m].t = t;
            ev[m].strike = strike;
            m++;
        }
        qsort(ev, m, sizeof *ev, cmp_event);
        size_t ns = 0;
        double open = NAN;
        for (size_t i = 0; i < m; i++) {
            double x = ofm_kin_event_position_rule(legacy, ev[i].t, c->point_rate,
                                                   c->first_frame);
            if (ev[i].strike) {
                open = x;
            } else {
                if (!isnan(open)) {
                    st[ns][0] = open;
                    st[ns][1] = x;
                    ns++;
                }
                open = NAN;
            }
        }
        ofm_kin_stance_frames(c->nframes, (const double(*)[2])st, ns, flags[s]);
    }
    free(ev);
    free(st);
    return OFM_OK;
}

/* ---- the channels --------------------------------------------------------- */

static const char *const JOINT[3] = {"Ankle", "Knee", "Hip"};
static const char *const QTY[3] = {"Force", "Moment", "Power"};

/* The 24 names in order, with where each comes from: src[i] = -1 GRF,
 * -2 NGRF, -3 GRM, else the core's channel; side[i]. */
static void channel_table(char names[OFM_KINETICS_NCHANNELS][32],
                          ofm_output_kind kinds[OFM_KINETICS_NCHANNELS],
                          int src[OFM_KINETICS_NCHANNELS], int side[OFM_KINETICS_NCHANNELS])
{
    size_t k = 0;
    for (int q = 0; q < 3; q++) {
        /* the ground's channels first, as in Vicon's lists */
        for (int g = 0; g < (q == 0 ? 2 : q == 1 ? 1 : 0); g++)
            for (int s = 0; s < 2; s++) {
                int which = q == 0 ? (g == 0 ? -1 : -2) : -3;
                snprintf(names[k], 32, "%c%s", "LR"[s],
                         which == -1 ? "GroundReactionForce"
                         : which == -2 ? "NormalisedGRF" : "GroundReactionMoment");
                kinds[k] = q == 0 ? OFM_OUT_FORCE : OFM_OUT_MOMENT;
                src[k] = which;
                side[k] = s;
                k++;
            }
        for (int j = 0; j < 3; j++)
            for (int s = 0; s < 2; s++) {
                snprintf(names[k], 32, "%c%s%s", "LR"[s], JOINT[j], QTY[q]);
                kinds[k] = q == 0 ? OFM_OUT_FORCE : q == 1 ? OFM_OUT_MOMENT : OFM_OUT_POWER;
                src[k] = (int)ofm_kin_channel(s, j, q);
                side[k] = s;
                k++;
            }
    }
}

static void note(ofm_kinetics_info *info, const char *what)
{
    if (info)
        snprintf(info->note, sizeof info->note, "%s", what);
}

int ofm_pig_kinetics_c3d(const ofm_c3d *c, const char *source, ofm_pig_stream *st,
                         double bodymass, const char *plates, int required,
                         ofm_outputs **out, ofm_kinetics_info *info, ofm_error *err)
{
    if (info)
        memset(info, 0, sizeof *info);
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_kinetics_c3d: no output");
    *out = NULL;
    if (!c || !st)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_kinetics_c3d: no trial");
    const char *name = source ? source : "walking trial";
    if (!(bodymass >= OFM_BODYMASS_MIN_KG && bodymass <= OFM_BODYMASS_MAX_KG))
        return ofm_error_set(err, OFM_EUSAGE, "%s: kinetics need Bodymass, a body mass in "
                             "kg (0.1 to 1000), not %g", name, bodymass);
    size_t n = c->nframes;
    ofm_plates ps;
    memset(&ps, 0, sizeof ps);
    ofm_grf g;
    memset(&g, 0, sizeof g);
    unsigned char *flags[2] = {NULL, NULL};
    ofm_outputs *o = NULL;
    int rc = ofm_plates_read(c, &ps, err);
    if (rc)
        goto done;
    if (ps.nusable == 0) {
        char why[160];
        snprintf(why, sizeof why, "no usable force plate (FORCE_PLATFORM:USED %zu)", ps.n);
        if (required) {
            rc = ofm_error_set(err, OFM_EMODEL, "%s: kinetics: %s", name, why);
            goto done;
        }
        note(info, why);
        goto done;
    }
    unsigned mask[2];
    ofm_grf_opts opt = {mask, NULL};
    int manual = plates && plates[0];
    if (manual && (rc = ofm_fp_assignment_parse(plates, ps.n, mask, err)) != 0) {
        ofm_error_prefix(err, "%s: --plates / ForcePlates: ", name);
        goto done;
    }
    const pig_block *blk;
    geom_frame lab;
    double foot_len[2];
    int legs[2];
    if ((rc = pig_stream_whole(st, &blk, &lab, foot_len, legs, err)) != 0)
        goto done;
    ofm_grf_report rep;
    const double *ajc[2] = {blk->ajc[0], blk->ajc[1]};
    if ((rc = ofm_grf_compute(c, &ps, ajc, manual ? &opt : NULL, &g, &rep, err)) != 0) {
        if (rc == OFM_EUSAGE)
            ofm_error_prefix(err, "%s: --plates / ForcePlates: ", name);
        goto done;
    }
    for (int s = 0; s < 2; s++)
        if (!(flags[s] = calloc(n ? n : 1, 1))) {
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
            goto done;
        }
    if ((rc = stance_flags(c, flags, err)) != 0)
        goto done;

    if (!(o = ofm_outputs_new(n, c->point_rate, c->first_frame, OFM_V1_0))) {
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
        goto done;
    }
    char names[OFM_KINETICS_NCHANNELS][32];
    ofm_output_kind kinds[OFM_KINETICS_NCHANNELS];
    int src[OFM_KINETICS_NCHANNELS], side[OFM_KINETICS_NCHANNELS];
    double *arr[OFM_KINETICS_NCHANNELS];
    double *core[OFM_KIN_NCHANNELS];
    channel_table(names, kinds, src, side);
    memset(core, 0, sizeof core);
    for (size_t k = 0; k < OFM_KINETICS_NCHANNELS; k++) {
        if (!(arr[k] = ofm_outputs_add(o, names[k], kinds[k], err))) {
            rc = err ? err->code : OFM_ENOMEM;
            goto done;
        }
        if (src[k] >= 0)
            core[src[k]] = arr[k];
    }

    ofm_kin_input in;
    memset(&in, 0, sizeof in);
    in.nframes = n;
    in.rate = c->point_rate;
    in.bodymass = bodymass;
    in.pelvis = blk->pelvis;
    for (int s = 0; s < 2; s++) {
        if (!legs[s] || !(foot_len[s] > 0.0))
            continue; /* that leg has no kinetics */
        ofm_kin_leg *lg = &in.leg[s];
        lg->femur = blk->femur[s];
        lg->tibia = blk->tib_dist[s];
        lg->tibia_prox = blk->tib_prox[s];
        lg->foot = blk->foot[s];
        lg->hjc = blk->hjc[s];
        lg->kjc = blk->kjc[s];
        lg->ajc = blk->ajc[s];
        lg->foot_length = foot_len[s];
        lg->grf = g.force[s];
        lg->grm = g.moment[s];
        lg->grm_at = g.at[s];
        lg->stance = flags[s];
    }
    if ((rc = ofm_kinetics_run(&in, core, err)) != 0) {
        ofm_error_prefix(err, "%s: ", name);
        goto done;
    }
    /* the ground's channels; NormalisedGRF along the progression (grf.h's
     * axis by the file's software version) */
    double x[3] = {NAN, NAN, NAN};
    if (!isnan(lab.ax[0][0]))
        ofm_grf_ngrf_axis(lab.ax[0], ofm_grf_ngrf_legacy(c, NULL, 0), x);
    for (size_t k = 0; k < OFM_KINETICS_NCHANNELS; k++) {
        int s = side[k];
        if (src[k] >= 0)
            continue;
        if (!legs[s]) {
            continue; /* NaN, as the kinetics of that leg */
        } else if (src[k] == -1) {
            ofm_grf_channels(&g, s, bodymass, arr[k], NULL);
        } else if (src[k] == -3) {
            ofm_grf_channels(&g, s, bodymass, NULL, arr[k]);
        } else if (!isnan(x[0])) {
            ofm_grf_channels(&g, s, bodymass, arr[k], NULL);
            ofm_kin_normalised_grf(n, arr[k], x, s, arr[k]);
        }
    }
    if (info) {
        info->ran = 1;
        info->manual = manual;
        info->nundecided = rep.nundecided;
        snprintf(info->assignment, sizeof info->assignment, "%s", rep.assignment);
        snprintf(info->note, sizeof info->note, "%s", rep.summary);
    }
    *out = o;
    o = NULL;
done:
    ofm_outputs_free(o);
    free(flags[0]);
    free(flags[1]);
    ofm_grf_free(&g);
    ofm_plates_free(&ps);
    return rc;
}
