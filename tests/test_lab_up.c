/*
 * test_lab_up.c — the models take the lab's Z as up (their lab frame,
 * Plug-in Gait's progression frame, gravity, the floor), as Nexus sets a
 * lab up. A trial whose markers show another vertical (a lab with Y up,
 * as some other systems set theirs) must be refused with a message naming
 * the file and the vertical found, never processed into wrong lab-referred
 * angles and kinetics with success. The demo's synthetic subject (no
 * shared data needed): its static and walk as made (Z up) pass; turned so
 * that +Y, +X or -Z is up they are refused by the OFM's calibration and
 * stream and by Plug-in Gait's calibration and stream; a turned trial
 * without the pelvis markers is not refused (its markers do not say).
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/capi.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/synth.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

enum { T_Z, T_Y, T_X, T_ZDOWN, NT };
static const char *const UP[NT] = {"+Z", "+Y", "+X", "-Z"};

/* (x, y, z) turned so that the lab's old +Z points along UP[turn]: a
 * rotation that only permutes and negates the axes (exact in float). */
static void turn_sample(int turn, float *v)
{
    float x = v[0], y = v[1], z = v[2];
    if (turn == T_Y)
        v[1] = z, v[2] = -y;
    else if (turn == T_X)
        v[0] = z, v[1] = x, v[2] = y;
    else if (turn == T_ZDOWN)
        v[1] = -y, v[2] = -z;
}

static void turn_trial(ofm_c3d *c, int turn)
{
    for (size_t i = 0; i < c->nframes * c->npoints; i++)
        if (ofm_c3d_sample_valid(c->points + 4 * i))
            turn_sample(turn, c->points + 4 * i);
}

static ofm_c3d *trial_c3d(const ofm_synth *sy, const ofm_trial *t, int turn)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    CHECK_MSG(ofm_synth_trial_to_c3d(t, &sy->settings, &c, &err) == OFM_OK, "%s", err.msg);
    if (c)
        turn_trial(c, turn);
    return c;
}

/* rc is OFM_EMODEL and err names the file and the vertical, or (turn Z)
 * rc is OFM_OK. */
static void expect(int rc, const ofm_error *err, int turn, const char *what, const char *file)
{
    if (turn == T_Z) {
        CHECK_MSG(rc == OFM_OK, "%s as made: %s", what, err->msg);
        return;
    }
    char want[64];
    snprintf(want, sizeof want, "the lab's vertical is %s, not +Z", UP[turn]);
    CHECK_MSG(rc == OFM_EMODEL && strstr(err->msg, want) && strstr(err->msg, file),
              "%s with %s up: rc %d, '%s'", what, UP[turn], rc, err->msg);
}

int main(void)
{
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.static_frames = 10;
    ofm_synth *sy = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_synth_make(&o, &sy, &err) != OFM_OK) {
        CHECK_MSG(0, "%s", err.msg);
        return test_finish();
    }
    /* the calibration the walks are processed with: of the static as made */
    ofm_c3d *st0 = trial_c3d(sy, sy->stat, T_Z);
    ofm_calib *cal = NULL;
    ofm_pig_values pv;
    CHECK(st0 && ofm_run_static_c3d(st0, "static.c3d", &sy->settings, &cal, &err) == OFM_OK);
    CHECK_MSG(st0 && ofm_pig_values_resolve(st0, "static.c3d", NULL, 3, &pv, &err) == OFM_OK,
              "%s", err.msg);
    for (int turn = 0; turn < NT && st0 && cal; turn++) {
        ofm_c3d *st = trial_c3d(sy, sy->stat, turn), *dy = trial_c3d(sy, sy->dyn, turn);
        if (!st || !dy) {
            ofm_c3d_free(st);
            ofm_c3d_free(dy);
            continue;
        }
        /* what the markers show: the pelvis about 0.9 m above the feet
         * along the turned +Z, little along the others */
        double d[3];
        CHECK(ofm_c3d_pelvis_over_feet(dy, "walk.c3d", d, &err) == 0);
        int up = turn == T_X ? 0 : turn == T_Y ? 1 : 2;
        double sign = turn == T_ZDOWN ? -1.0 : 1.0;
        CHECK_MSG(sign * d[up] > 700.0 && fabs(d[(up + 1) % 3]) < 300.0 &&
                      fabs(d[(up + 2) % 3]) < 300.0,
                  "%s up: pelvis over feet %.0f %.0f %.0f mm", UP[turn], d[0], d[1], d[2]);
        expect(ofm_c3d_check_z_up(dy, "walk.c3d", &err), &err, turn, "the check", "walk.c3d");
        ofm_calib *c2 = NULL;
        expect(ofm_run_static_c3d(st, "static.c3d", &sy->settings, &c2, &err), &err, turn,
               "the OFM's calibration", "static.c3d");
        ofm_calib_free(c2);
        ofm_stream *s = NULL;
        expect(ofm_stream_open_c3d(dy, "walk.c3d", cal, NULL, 64, &s, &err), &err, turn,
               "the OFM's stream", "walk.c3d");
        ofm_stream_close(s);
        ofm_pig_calib pc;
        expect(ofm_pig_calibrate_c3d(st, "static.c3d", &pv, &pc, &err), &err, turn,
               "Plug-in Gait's calibration", "static.c3d");
        ofm_pig_stream *ps = NULL;
        expect(ofm_pig_stream_open_c3d(dy, "walk.c3d", &pv, 0, &ps, &err), &err, turn,
               "Plug-in Gait's stream", "walk.c3d");
        ofm_pig_stream_close(ps);
        /* without the pelvis markers nothing says where up is: not refused */
        static const char *const pelvis[] = {"LASI", "RASI", "LPSI", "RPSI", "SACR"};
        for (size_t p = 0; p < dy->npoints; p++)
            for (size_t k = 0; k < 5; k++)
                if (strcmp(dy->point_labels[p], pelvis[k]) == 0)
                    dy->point_labels[p][0] = 'x';
        CHECK_MSG(ofm_c3d_pelvis_over_feet(dy, "walk.c3d", d, &err) < 0 && isnan(d[0]),
                  "%s up without the pelvis: %.0f %.0f %.0f", UP[turn], d[0], d[1], d[2]);
        CHECK_MSG(ofm_c3d_check_z_up(dy, "walk.c3d", &err) == OFM_OK, "%s up without the "
                  "pelvis: %s", UP[turn], err.msg);
        ofm_c3d_free(st);
        ofm_c3d_free(dy);
    }
    ofm_calib_free(cal);
    ofm_c3d_free(st0);
    ofm_synth_free(sy);
    return test_finish();
}
