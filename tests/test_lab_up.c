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
 * ofm_c3d_turn_z_up (`ofm c3d copy --z-up`) finds each turn's vertical and
 * turns it back to +Z (at most a quarter turn about Z from the trial as
 * made): the OFM's angles of the walk are then those of the walk as made,
 * bit for bit, and a trial that does not show its vertical is refused.
 * The command line ($OFM_CLI, when set): `ofm process` on the pair with Y
 * up exits 5 naming the file and +Y; `ofm c3d copy --z-up` of both and
 * `ofm process` on the copies exit 0 with the angles of the pair as made.
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/capi.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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

/* The OFM's outputs of walk c with calibration cal (NULL: the check
 * failed). */
static ofm_outputs *ofm_of(const ofm_c3d *c, const ofm_calib *cal)
{
    ofm_outputs *o = NULL;
    ofm_error err;
    CHECK_MSG(ofm_run_dynamic_c3d(c, "walk.c3d", cal, NULL, &o, &err) == OFM_OK, "%s", err.msg);
    return o;
}

/* Every angle channel of a and b the same bits (NaN where the other is). */
static void same_angles(const ofm_outputs *a, const ofm_outputs *b, const char *what)
{
    size_t nang = 0, ndiff = 0;
    for (size_t i = 0; a && b && i < a->nchannels; i++) {
        const ofm_channel *x = &a->channels[i];
        const ofm_channel *y = ofm_outputs_find(b, x->name);
        if (x->kind != OFM_OUT_ANGLE)
            continue;
        nang++;
        if (!y || b->nframes != a->nframes) {
            ndiff++;
            continue;
        }
        for (size_t k = 0; k < 3 * a->nframes; k++)
            if (!(x->xyz[k] == y->xyz[k] || (isnan(x->xyz[k]) && isnan(y->xyz[k]))))
                ndiff++;
    }
    CHECK_MSG(a && b && nang >= 10 && ndiff == 0, "%s: %zu angle channels, %zu samples differ",
              what, nang, ndiff);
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

/* The command line on the pair with Y up (files in the test's folder). */
static void check_cli(const ofm_synth *sy)
{
    if (!getenv("OFM_CLI")) {
        printf("the command line: not checked (OFM_CLI not set)\n");
        return;
    }
    char st[1024], dy[1024], stz[1024], dyz[1024], o0[1024], oy[1024], oz[1024], log[1024];
    char c0[1024], cz[1024], s0[1024];
    struct {
        char *buf;
        const char *name;
    } files[] = {{st, "static-yup.c3d"}, {dy, "walk-yup.c3d"}, {stz, "static-z.c3d"},
                 {dyz, "walk-z.c3d"},    {s0, "static.c3d"},   {o0, "walk.c3d"},
                 {oy, "out-yup.c3d"},    {oz, "out-z.c3d"},    {c0, "out0.csv"},
                 {cz, "outz.csv"},       {log, "log.txt"}};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        snprintf(files[i].buf, 1024, "%s/%s", test_tmpdir(), files[i].name);
    ofm_error err;
    const char *paths[4] = {s0, o0, st, dy};
    for (int k = 0; k < 4; k++) {
        ofm_c3d *c = trial_c3d(sy, k % 2 ? sy->dyn : sy->stat, k < 2 ? T_Z : T_Y);
        CHECK_MSG(c && ofm_c3d_write(c, paths[k], &err) == OFM_OK, "%s", paths[k]);
        ofm_c3d_free(c);
    }
    const char *p_y[] = {"ofm", "process", "--static", st, "--dynamic", dy, "-o", oy, NULL};
    int rc = test_run_cli(p_y, log, log);
    char *text = test_read_file(log, NULL);
    CHECK_MSG(rc == OFM_EMODEL && text && strstr(text, "static-yup.c3d: the lab's vertical is "
                                                       "+Y, not +Z") && !test_exists(oy),
              "ofm process with Y up: exit %d, '%s'", rc, text ? text : "");
    free(text);
    const char *t1[] = {"ofm", "c3d", "copy", st, stz, "--z-up", NULL};
    const char *t2[] = {"ofm", "c3d", "copy", dy, dyz, "--z-up", NULL};
    CHECK(test_run_cli(t1, log, log) == 0);
    text = test_read_file(log, NULL);
    CHECK_MSG(text && strstr(text, "its vertical +Y is +Z now"), "'%s'", text ? text : "");
    free(text);
    CHECK(test_run_cli(t2, log, log) == 0);
    const char *p0[] = {"ofm", "process", "--static", s0, "--dynamic", o0, "-o", oz,
                        "--csv", c0, "--pig", "off", NULL};
    const char *pz[] = {"ofm", "process", "--static", stz, "--dynamic", dyz, "-o", oy,
                        "--csv", cz, "--pig", "off", NULL};
    CHECK(test_run_cli(p0, log, log) == 0);
    CHECK(test_run_cli(pz, log, log) == 0);
    /* the CSVs: the same angle columns (the positions are turned) */
    size_t la = 0, lb = 0;
    char *a = test_read_file(c0, &la), *b = test_read_file(cz, &lb);
    CHECK(a && b);
    if (a && b) {
        ofm_c3d *ca = NULL, *cb = NULL;
        CHECK(ofm_c3d_read(oz, &ca, &err) == OFM_OK && ofm_c3d_read(oy, &cb, &err) == OFM_OK);
        size_t nang = 0, ndiff = 0;
        static const char *const ang[] = {"LTIBA", "RTIBA", "LHFTBA", "RHFTBA", "LFFTBA",
                                          "RFFTBA", "LFFHFA", "RFFHFA", "LHXFFA", "RHXFFA"};
        for (size_t k = 0; ca && cb && k < sizeof ang / sizeof ang[0]; k++) {
            long i = ofm_c3d_point_index(ca, ang[k]), j = ofm_c3d_point_index(cb, ang[k]);
            if (i < 0 || j < 0 || ca->nframes != cb->nframes) {
                ndiff++;
                continue;
            }
            nang++;
            for (size_t f = 0; f < ca->nframes; f++)
                ndiff += memcmp(ofm_c3d_sample(ca, f, (size_t)i), ofm_c3d_sample(cb, f, (size_t)j),
                                4 * sizeof(float)) != 0;
        }
        CHECK_MSG(nang == 10 && ndiff == 0, "the turned pair's angles: %zu channels, %zu "
                  "samples differ", nang, ndiff);
        ofm_c3d_free(ca);
        ofm_c3d_free(cb);
    }
    free(a);
    free(b);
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
    ofm_c3d *st0 = trial_c3d(sy, sy->stat, T_Z), *dy0 = trial_c3d(sy, sy->dyn, T_Z);
    ofm_calib *cal = NULL;
    ofm_pig_values pv;
    CHECK(st0 && ofm_run_static_c3d(st0, "static.c3d", &sy->settings, &cal, &err) == OFM_OK);
    CHECK_MSG(st0 && ofm_pig_values_resolve(st0, "static.c3d", NULL, 3, &pv, &err) == OFM_OK,
              "%s", err.msg);
    for (int turn = 0; turn < NT && st0 && dy0 && cal; turn++) {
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
        /* turned back: the vertical found, then the walk as made */
        ofm_c3d *back = trial_c3d(sy, sy->dyn, turn);
        int axis = -1, sgn = 0;
        CHECK_MSG(back && ofm_c3d_turn_z_up(back, "walk.c3d", &axis, &sgn, &err) == OFM_OK,
                  "%s up: %s", UP[turn], err.msg);
        CHECK_MSG(axis == up && sgn == (int)sign, "%s up: turned from axis %d sign %d", UP[turn],
                  axis, sgn);
        if (back) {
            CHECK(ofm_c3d_check_z_up(back, "walk.c3d", &err) == OFM_OK);
            ofm_outputs *a = ofm_of(dy0, cal), *b = ofm_of(back, cal);
            char what[64];
            snprintf(what, sizeof what, "%s up, turned back", UP[turn]);
            same_angles(a, b, what);
            ofm_outputs_free(a);
            ofm_outputs_free(b);
        }
        ofm_c3d_free(back);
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
        CHECK_MSG(ofm_c3d_turn_z_up(dy, "walk.c3d", &axis, &sgn, &err) == OFM_EMODEL &&
                      strstr(err.msg, "do not show the lab's vertical"),
                  "%s up without the pelvis, turned: '%s'", UP[turn], err.msg);
        ofm_c3d_free(st);
        ofm_c3d_free(dy);
    }
    check_cli(sy);
    ofm_calib_free(cal);
    ofm_c3d_free(st0);
    ofm_c3d_free(dy0);
    ofm_synth_free(sy);
    return test_finish();
}
