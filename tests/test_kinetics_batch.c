/*
 * test_kinetics_batch.c — Plug-in Gait kinetics through `ofm batch`: a
 * session of a static and a walking trial with force plates (shared data:
 * biomechZoo_HC002D06, two plates, Vicon-processed; its own kinetic
 * channels blanked first, so that what an output holds is ours, and the
 * static made of its first frames), run with `--kinetics auto`. The
 * walking trial's output must carry all 24 kinetic channels (Vicon's
 * names), valid where the plates carry a foot, and hold the samples that
 * `ofm static` + `ofm dynamic --calib` write for the same trial, bit for
 * bit, with the same plate assignment; `--kinetics off` writes none.
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "platform/platform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHANNELS test_kinetic_channels

#define STATIC_FRAMES 20

static char *tmp_path(const char *name)
{
    static char buf[16][512];
    static int k;
    k = (k + 1) % 16;
    snprintf(buf[k], sizeof buf[k], "%s/%s", test_tmpdir(), name);
    return buf[k];
}

/* Frames of point `name` valid in c (-1: no such point). */
static long valid_frames(const ofm_c3d *c, const char *name)
{
    long p = test_point_of(c, name), nv = 0;
    if (p < 0)
        return -1;
    for (size_t f = 0; f < c->nframes; f++)
        nv += ofm_c3d_sample_valid(ofm_c3d_sample(c, f, (size_t)p));
    return nv;
}

/* The session: walk.c3d (the trial, Vicon's kinetic channels invalid) and
 * static.c3d (its first STATIC_FRAMES frames, no events). */
static int make_session(const char *dir)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    char path[600];
    int rc = ofm_c3d_read(test_shared_path("data/events/biomechZoo_HC002D06.c3d"), &c, &err);
    for (size_t ch = 0; rc == 0 && ch < 24; ch++) {
        long p = test_point_of(c, CHANNELS[ch]);
        CHECK_MSG(p >= 0, "the trial lacks Vicon's %s", CHANNELS[ch]);
        for (size_t f = 0; p >= 0 && f < c->nframes; f++) {
            float *s = ofm_c3d_sample(c, f, (size_t)p);
            s[0] = s[1] = s[2] = 0.0f;
            s[3] = -1.0f;
        }
    }
    snprintf(path, sizeof path, "%s/walk.c3d", dir);
    if (rc == 0)
        rc = ofm_c3d_write(c, path, &err);
    /* the static: the first frames (point and analog data are frame-major,
     * so fewer frames is a prefix of both) */
    if (rc == 0 && c->nframes > STATIC_FRAMES) {
        c->nframes = STATIC_FRAMES;
        ofm_c3d_remove_param(c, "EVENT", "USED");
        ofm_c3d_remove_param(c, "EVENT", "TIMES");
        ofm_c3d_remove_param(c, "EVENT", "CONTEXTS");
        ofm_c3d_remove_param(c, "EVENT", "LABELS");
        snprintf(path, sizeof path, "%s/static.c3d", dir);
        rc = ofm_c3d_write(c, path, &err);
    }
    CHECK_MSG(rc == 0, "making the session: %s", err.msg);
    ofm_c3d_free(c);
    return rc;
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("needs ../shared (data/events/biomechZoo_HC002D06.c3d, a Vicon-processed "
                  "walk with force plates)");
    const char *root = tmp_path("root"), *sdir = tmp_path("root/session");
    CHECK(plat_mkdir_p(sdir) == 0);
    if (make_session(sdir) != 0)
        return test_finish();
    char walk[600], stat[600], out_batch[600];
    snprintf(walk, sizeof walk, "%s/walk.c3d", sdir);
    snprintf(stat, sizeof stat, "%s/static.c3d", sdir);
    snprintf(out_batch, sizeof out_batch, "%s/walk.ofm.c3d", sdir);
    /* the commands' stdout to a file: batch's summary line ("skipped 0")
     * would read as a skip in the check's summary */
    const char *oout = tmp_path("k.out"), *oerr = tmp_path("k.err"),
               *cal = tmp_path("session.calib"), *out_dyn = tmp_path("dynamic.c3d");

    /* the batch, kinetics automatic (the trial has plates and Bodymass) */
    const char *batch[] = {"ofm", "batch", root, "--pig", "only", "--kinetics", "auto",
                           "-j", "1", "-q", NULL};
    int rc = test_run_cli(batch, oout, oerr);
    CHECK_MSG(rc == 0, "ofm batch --kinetics auto: exit %d", rc);
    /* the same trial by hand: its static, then the walk with that calibration */
    const char *st[] = {"ofm", "static", stat, "--pig", "only", "-o", cal, NULL};
    CHECK(test_run_cli(st, oout, oerr) == 0);
    const char *dy[] = {"ofm", "dynamic", walk, "--calib", cal, "--pig", "only",
                        "--kinetics", "auto", "-o", out_dyn, NULL};
    CHECK(test_run_cli(dy, oout, oerr) == 0);

    ofm_c3d *b = NULL, *d = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_c3d_read(out_batch, &b, &err) != 0 || ofm_c3d_read(out_dyn, &d, &err) != 0) {
        CHECK_MSG(0, "%s", err.msg);
        ofm_c3d_free(b);
        return test_finish();
    }
    CHECK(b->nframes == d->nframes && b->nframes > STATIC_FRAMES);
    size_t same = 0;
    for (size_t ch = 0; ch < 24; ch++) {
        long pb = test_point_of(b, CHANNELS[ch]), pd = test_point_of(d, CHANNELS[ch]);
        long nv = valid_frames(b, CHANNELS[ch]);
        /* written, and ours: the input's were blanked */
        CHECK_MSG(pb >= 0 && nv > 40, "batch output: %s with %ld valid frames", CHANNELS[ch],
                  nv);
        int eq = pb >= 0 && pd >= 0;
        for (size_t f = 0; eq && f < b->nframes; f++)
            eq = memcmp(ofm_c3d_sample(b, f, (size_t)pb), ofm_c3d_sample(d, f, (size_t)pd),
                        4 * sizeof(float)) == 0;
        CHECK_MSG(eq, "%s: batch and ofm dynamic differ", CHANNELS[ch]);
        same += (size_t)eq;
    }
    char fb[256] = "", fd[256] = "";
    ofm_c3d_param_string(b, "OFM_QUALITY", "FORCE_PLATES", 0, fb, sizeof fb);
    ofm_c3d_param_string(d, "OFM_QUALITY", "FORCE_PLATES", 0, fd, sizeof fd);
    printf("batch: %zu of 24 kinetic channels equal to ofm dynamic's; %s\n", same, fb);
    CHECK_MSG(strcmp(fb, "force plates L=1,R=2 (automatic)") == 0 && strcmp(fb, fd) == 0,
              "FORCE_PLATES: batch '%s', dynamic '%s'", fb, fd);
    ofm_c3d_free(b);
    ofm_c3d_free(d);

    /* --kinetics off: the blanked channels stay blank, no assignment */
    const char *off[] = {"ofm", "batch", root, "--pig", "only", "--kinetics", "off",
                         "-j", "1", "-q", NULL};
    CHECK(test_run_cli(off, oout, oerr) == 0);
    if (ofm_c3d_read(out_batch, &b, &err) == 0) {
        long nv = 0;
        for (size_t ch = 0; ch < 24; ch++)
            nv += valid_frames(b, CHANNELS[ch]) > 0;
        char f2[256] = "";
        ofm_c3d_param_string(b, "OFM_QUALITY", "FORCE_PLATES", 0, f2, sizeof f2);
        CHECK_MSG(nv == 0 && f2[0] == '\0', "--kinetics off: %ld channels valid, '%s'", nv, f2);
        ofm_c3d_free(b);
    } else {
        CHECK_MSG(0, "%s", err.msg);
    }
    return test_finish();
}
