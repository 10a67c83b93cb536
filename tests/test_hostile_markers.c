/*
 * test_hostile_markers.c — trials with markers absent, prefixed or broken
 * (Default data; skipped without ../shared).
 *
 *  - One side's foot markers absent by label from static and dynamic: that
 *    side is skipped, the other processed with bit-identical outputs.
 *  - Only the dynamic trial lacks a side: the same.
 *  - Both sides absent: an EMODEL error naming the missing markers.
 *  - A static-only marker (RMMA) absent: the right side is skipped.
 *  - Labels with a subject prefix ("Subject:RHEE", "Bob_RHEE" listed in
 *    SUBJECTS:LABEL_PREFIXES, USES_PREFIXES):
 *    matched, outputs bit-identical to the unprefixed file.
 *  - Hostile samples (one +Inf, huge values, a marker never visible, a
 *    one-frame trial): an error or NaN-marked outputs, never a non-finite
 *    number or a crash. Both versions.
 */
#include "robust_util.h"

static const char *const right_foot =
    "RANK RHFB RTUB RSHN RMMA RHEE RPCA RLCA RSTL RCPG RP1M RD1M RP5M RD5M "
    "RTOE RHLX";
static const char *const left_foot =
    "LANK LHFB LTUB LSHN LMMA LHEE LPCA LLCA LSTL LCPG LP1M LD1M LP5M LD5M "
    "LTOE LHLX";

/* Outputs of `side` in b equal a's bit for bit; the other side's channels
 * in b are absent or entirely invalid. */
static void check_one_side(const ofm_outputs *a, const ofm_outputs *b,
                           int side, const char *what)
{
    char keep = side ? 'R' : 'L', drop = side ? 'L' : 'R';
    size_t kept = 0;
    for (size_t c = 0; c < a->nchannels; c++) {
        const ofm_channel *x = &a->channels[c];
        const ofm_channel *y = ofm_outputs_find(b, x->name);
        if (x->name[0] == keep) {
            CHECK_MSG(y != NULL, "%s: %s missing", what, x->name);
            if (!y)
                continue;
            size_t diff = 0;
            for (size_t k = 0; k < a->nframes * 3; k++)
                diff += !ru_same(x->xyz[k], y->xyz[k]);
            CHECK_MSG(diff == 0, "%s: %s differs in %zu samples", what,
                      x->name, diff);
            kept++;
        } else if (x->name[0] == drop && y && !strstr(x->name, "HJC")) {
            /* (the hip centres come from the pelvis, not the foot) */
            size_t valid = 0;
            for (size_t k = 0; k < b->nframes * 3; k++)
                valid += !isnan(y->xyz[k]);
            CHECK_MSG(valid == 0, "%s: %s of the skipped side has %zu valid "
                      "samples", what, x->name, valid);
        }
    }
    CHECK_MSG(kept >= 8, "%s: only %zu channels of the kept side", what, kept);
}

static void no_bad_numbers(const ofm_outputs *o, const char *what)
{
    size_t bad = 0;
    for (size_t c = 0; c < o->nchannels; c++)
        for (size_t k = 0; k < o->nframes * 3; k++) {
            double v = o->channels[c].xyz[k];
            if (!isnan(v) && (!isfinite(v) ||
                              (o->channels[c].kind == OFM_OUT_ANGLE &&
                               fabs(v) > 1e4)))
                bad++;
        }
    CHECK_MSG(bad == 0, "%s: %zu non-finite or absurd samples", what, bad);
}

/* Calibrate + process; returns the outputs or NULL (error in err). */
static ofm_outputs *pipeline(const ofm_trial *st, const ofm_trial *dy,
                             const ofm_settings *s, ofm_version v,
                             ofm_calib **calp, ofm_error *err)
{
    ofm_calib *cal = ru_calibrate(st, s, v, err);
    if (calp)
        *calp = cal;
    if (!cal)
        return NULL;
    ofm_outputs *o = ru_process(dy, cal, err);
    if (!calp)
        ofm_calib_free(cal);
    return o;
}

static void one_side(const ofm_trial *st, const ofm_trial *dy,
                     const ofm_settings *s, ofm_version v)
{
    ofm_error err;
    const char *vn = v == OFM_V1_1 ? "v1.1" : "v1.0";
    ofm_outputs *full = pipeline(st, dy, s, v, NULL, &err);
    CHECK_MSG(full != NULL, "%s full: %s", vn, err.msg);
    if (!full)
        return;
    for (int side = 0; side < 2; side++) {
        const char *drop = side ? left_foot : right_foot; /* keep `side` */
        ofm_trial *st1 = ru_copy(st, drop, NULL);
        ofm_trial *dy1 = ru_copy(dy, drop, NULL);
        ofm_calib *cal = NULL;
        ofm_outputs *o = pipeline(st1, dy1, s, v, &cal, &err);
        CHECK_MSG(o != NULL, "%s, %s foot absent: %s", vn,
                  side ? "left" : "right", err.msg);
        if (cal) {
            CHECK(cal->side_present[side] == 1);
            CHECK(cal->side_present[!side] == 0);
            /* the skip is said, naming a marker of the dropped foot */
            CHECK_MSG(strstr(cal->warning, side ? "left foot skipped" : "right foot skipped") &&
                          strstr(cal->warning, side ? "LP1M" : "RP1M"),
                      "%s: calibration warning '%s'", vn, cal->warning);
        }
        if (o)
            check_one_side(full, o, side, "one foot in both trials");
        ofm_outputs_free(o);
        /* only the walking trial lacks the side */
        ofm_calib *cal2 = ru_calibrate(st, s, v, &err);
        CHECK(cal2 && cal2->side_present[0] && cal2->side_present[1]);
        o = cal2 ? ru_process(dy1, cal2, &err) : NULL;
        CHECK_MSG(o != NULL, "%s, %s foot absent from dynamic: %s", vn,
                  side ? "left" : "right", err.msg);
        if (o) {
            check_one_side(full, o, side, "one foot in the walking trial");
            CHECK_MSG(strstr(o->warning, side ? "left foot skipped" : "right foot skipped") &&
                          strstr(o->warning, side ? "LTOE" : "RTOE"),
                      "%s: outputs warning '%s'", vn, o->warning);
        }
        ofm_outputs_free(o);
        ofm_calib_free(cal2);
        ofm_calib_free(cal);
        ofm_trial_free(st1);
        ofm_trial_free(dy1);
    }
    /* both feet absent: an error naming markers of both sides */
    char both[512];
    snprintf(both, sizeof both, "%s %s", left_foot, right_foot);
    ofm_trial *st0 = ru_copy(st, both, NULL);
    ofm_calib *cal = ru_calibrate(st0, s, v, &err);
    CHECK(cal == NULL);
    if (!cal) {
        CHECK(err.code == OFM_EMODEL);
        CHECK_MSG(strstr(err.msg, "LP1M") && strstr(err.msg, "RP1M"),
                  "%s: message does not name the markers: %s", vn, err.msg);
    }
    ofm_calib_free(cal);
    ofm_trial_free(st0);
    /* dynamic without feet but a good calibration: an error too */
    ofm_trial *dy0 = ru_copy(dy, both, NULL);
    ofm_calib *cal3 = ru_calibrate(st, s, v, &err);
    ofm_outputs *o = cal3 ? ru_process(dy0, cal3, &err) : NULL;
    CHECK(o == NULL);
    if (!o) {
        CHECK(err.code == OFM_EMODEL);
        CHECK_MSG(strstr(err.msg, "LTOE") && strstr(err.msg, "RTOE"),
                  "%s: message does not name the markers: %s", vn, err.msg);
    }
    ofm_outputs_free(o);
    ofm_calib_free(cal3);
    ofm_trial_free(dy0);
    /* a static-only marker absent: that side cannot be calibrated */
    ofm_trial *st2 = ru_copy(st, "RMMA", NULL);
    cal = ru_calibrate(st2, s, v, &err);
    CHECK_MSG(cal != NULL, "%s without RMMA: %s", vn, err.msg);
    if (cal)
        CHECK(cal->side_present[1] == 0 && cal->side_present[0] == 1);
    ofm_calib_free(cal);
    ofm_trial_free(st2);
    ofm_outputs_free(full);
}

/* A copy of c with every point label prefixed and SUBJECTS saying so. */
static ofm_c3d *prefixed_copy(const ofm_c3d *src, const char *prefix)
{
    void *buf;
    size_t len;
    ofm_error err;
    ofm_c3d *c = NULL;
    if (ofm_c3d_write_mem(src, &buf, &len, &err) != OFM_OK)
        return NULL;
    int rc = ofm_c3d_read_mem(buf, len, "copy", &c, &err);
    free(buf);
    if (rc != OFM_OK)
        return NULL;
    for (size_t p = 0; p < c->npoints; p++) {
        char lab[256];
        snprintf(lab, sizeof lab, "%s%s", prefix, c->point_labels[p]);
        char *d = malloc(strlen(lab) + 1);
        if (!d)
            continue;
        strcpy(d, lab);
        free(c->point_labels[p]);
        c->point_labels[p] = d;
    }
    const char *pre[1] = {prefix};
    char name[64];
    snprintf(name, sizeof name, "%.*s", (int)strlen(prefix) - 1, prefix);
    const char *names[1] = {name};
    ofm_c3d_set_strings(c, "SUBJECTS", "LABEL_PREFIXES", 1, pre, &err);
    ofm_c3d_set_strings(c, "SUBJECTS", "NAMES", 1, names, &err);
    int16_t one = 1;
    ofm_c3d_set_param(c, "SUBJECTS", "USES_PREFIXES", "", OFM_C3D_INT16, 0,
                      NULL, &one, &err);
    return c;
}

static void prefixes(const ofm_c3d *sc, const ofm_c3d *dc,
                     const ofm_settings *s, ofm_version v)
{
    ofm_error err;
    ofm_trial *st, *dy;
    CHECK(ofm_trial_from_c3d(sc, "static.c3d", &st, &err) == OFM_OK);
    CHECK(ofm_trial_from_c3d(dc, "dynamic.c3d", &dy, &err) == OFM_OK);
    ofm_outputs *full = pipeline(st, dy, s, v, NULL, &err);
    CHECK(full != NULL);
    static const char *const pre[] = {"Subject:", "Jane Doe 2:", "Bob_"};
    for (size_t k = 0; full && k < 3; k++) {
        ofm_c3d *ps = prefixed_copy(sc, pre[k]);
        ofm_c3d *pd = prefixed_copy(dc, pre[k]);
        CHECK(ps && pd);
        ofm_trial *pst = NULL, *pdy = NULL;
        if (ps && pd) {
            CHECK(ps->point_labels[0][0] != sc->point_labels[0][0] ||
                  strncmp(ps->point_labels[0], pre[k], strlen(pre[k])) == 0);
            CHECK(ofm_trial_from_c3d(ps, "static.c3d", &pst, &err) == OFM_OK);
            CHECK(ofm_trial_from_c3d(pd, "dynamic.c3d", &pdy, &err) == OFM_OK);
        }
        if (pst && pdy) {
            CHECK(ofm_trial_marker(pst, "RHEE") != NULL);
            ofm_outputs *o = pipeline(pst, pdy, s, v, NULL, &err);
            CHECK_MSG(o != NULL, "prefixed '%s': %s", pre[k], err.msg);
            if (o) {
                CHECK(o->nchannels == full->nchannels);
                size_t diff = 0;
                for (size_t c = 0; c < full->nchannels; c++) {
                    const ofm_channel *y =
                        ofm_outputs_find(o, full->channels[c].name);
                    if (!y) {
                        diff++;
                        continue;
                    }
                    for (size_t i = 0; i < full->nframes * 3; i++)
                        diff += !ru_same(full->channels[c].xyz[i], y->xyz[i]);
                }
                CHECK_MSG(diff == 0, "prefixed '%s': %zu samples differ",
                          pre[k], diff);
            }
            ofm_outputs_free(o);
        }
        ofm_trial_free(pst);
        ofm_trial_free(pdy);
        ofm_c3d_free(ps);
        ofm_c3d_free(pd);
    }
    ofm_outputs_free(full);
    ofm_trial_free(st);
    ofm_trial_free(dy);
}

static double *marker_rw(ofm_trial *t, const char *name)
{
    for (size_t i = 0; i < t->nmarkers; i++)
        if (strcmp(t->names[i], name) == 0)
            return t->xyz + i * t->nframes * 3;
    return NULL;
}

static void hostile_samples(const ofm_trial *st, const ofm_trial *dy,
                            const ofm_settings *s, ofm_version v)
{
    ofm_error err;
    const char *vn = v == OFM_V1_1 ? "v1.1" : "v1.0";
    /* one infinite sample in each trial (an API caller can do this) */
    ofm_trial *a = ru_copy(st, NULL, NULL), *b = ru_copy(dy, NULL, NULL);
    marker_rw(a, "RP1M")[3 * 5] = INFINITY;
    marker_rw(b, "RTOE")[3 * 7 + 1] = -INFINITY;
    marker_rw(b, "LHEE")[3 * 9 + 2] = 1e300;
    ofm_outputs *o = pipeline(a, b, s, v, NULL, &err);
    if (o) {
        no_bad_numbers(o, "inf samples");
    } else {
        CHECK_MSG(err.msg[0] != '\0', "%s: error without a message", vn);
    }
    ofm_outputs_free(o);
    ofm_trial_free(a);
    ofm_trial_free(b);
    /* a marker with a label but no visible sample in the static trial */
    a = ru_copy(st, NULL, NULL);
    double *m = marker_rw(a, "RP1M");
    for (size_t f = 0; f < a->nframes * 3; f++)
        m[f] = NAN;
    ofm_calib *cal = ru_calibrate(a, s, v, &err);
    /* the right foot is skipped, saying which marker was never seen, and
     * the left foot is calibrated */
    CHECK_MSG(cal != NULL, "%s: RP1M never visible: %s", vn, err.msg);
    if (cal) {
        CHECK(cal->side_present[1] == 0 && cal->side_present[0] == 1);
        CHECK_MSG(strstr(cal->warning, "RP1M (never visible)") != NULL,
                  "%s: warning '%s'", vn, cal->warning);
    }
    ofm_calib_free(cal);
    ofm_trial_free(a);
    /* one-frame trials */
    a = ofm_trial_new(1, 100, 1);
    b = ofm_trial_new(1, 100, 1);
    for (size_t i = 0; i < st->nmarkers; i++)
        memcpy(ofm_trial_add_marker(a, st->names[i], &err),
               st->xyz + i * st->nframes * 3 + 3 * 400, 3 * sizeof(double));
    for (size_t i = 0; i < dy->nmarkers; i++)
        memcpy(ofm_trial_add_marker(b, dy->names[i], &err),
               dy->xyz + i * dy->nframes * 3 + 3 * 100, 3 * sizeof(double));
    o = pipeline(a, b, s, v, NULL, &err);
    CHECK_MSG(o != NULL || err.msg[0], "%s: one frame: error without message",
              vn);
    if (o) {
        CHECK(o->nframes == 1);
        no_bad_numbers(o, "one frame");
    }
    ofm_outputs_free(o);
    ofm_trial_free(a);
    ofm_trial_free(b);
    /* zero frames: an error, not a crash */
    a = ofm_trial_new(0, 100, 1);
    cal = ru_calibrate(a, s, v, &err);
    CHECK(cal == NULL && err.code != OFM_OK && err.msg[0]);
    ofm_trial_free(a);
}

int main(void)
{
    ofm_c3d *sc, *dc;
    ofm_trial *st, *dy;
    ofm_settings s;
    ru_load("static.c3d", &sc, &st, &s);
    ru_load("dynamic.c3d", &dc, &dy, NULL);
    for (int k = 0; k < 2; k++) {
        ofm_version v = k ? OFM_V1_1 : OFM_V1_0;
        one_side(st, dy, &s, v);
        prefixes(sc, dc, &s, v);
        hostile_samples(st, dy, &s, v);
    }
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(sc);
    ofm_c3d_free(dc);
    return test_finish();
}
