/*
 * test_synth_compare.c — `ofm compare` on outputs whose differences are
 * known: a copy of a synthetic v1.1 result with +0.5 deg added to RHFTBA X
 * and a ramp added to RHFTBA Y, cropped to start 10 frames later (frames
 * must be matched by number, not by index). Expected per component: RMSE,
 * max |A - B| and NRMSE = RMSE / range of B computed here from the series.
 * Skipped when OFM_CLI (set by ctest) is not given.
 */
#include "ofm/c3d.h"
#include "ofm/model.h"
#include "ofm/synth.h"
#include "platform/platform.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int write_outputs(const ofm_outputs *o, const char *path)
{
    ofm_error err;
    ofm_c3d *c = ofm_c3d_new(o->nframes, o->rate, o->first_frame);
    int rc = !c || ofm_outputs_to_c3d(o, c, &err) || ofm_c3d_write(c, path, &err);
    if (rc)
        fprintf(stderr, "%s: %s\n", path, err.msg);
    ofm_c3d_free(c);
    return rc;
}

/* value of "key": after the n-th occurrence of `anchor` in s */
static double json_after(const char *s, const char *anchor, const char *key)
{
    const char *p = strstr(s, anchor);
    if (!p)
        return NAN;
    p = strstr(p, key);
    return p ? strtod(p + strlen(key), NULL) : NAN;
}

int main(void)
{
    const char *cli = getenv("OFM_CLI");
    if (!cli || !*cli)
        test_skip("OFM_CLI not set");
    ofm_synth_opts so;
    ofm_synth *sy = NULL;
    ofm_calib *cal = NULL;
    ofm_outputs *b = NULL, *a = NULL;
    ofm_error err;
    ofm_synth_opts_init(&so);
    CHECK(ofm_synth_make(&so, &sy, &err) == 0);
    ofm_settings set = sy->settings;
    set.version = OFM_V1_1;
    CHECK(ofm_calibrate(sy->stat, &set, &cal, &err) == 0);
    CHECK(ofm_process_dynamic(sy->dyn, cal, NULL, &b, &err) == 0);
    if (!b)
        return test_finish();
    /* A: frames 11.., RHFTBA X + 0.5, Y + 0.01 * (frame - 11) */
    const size_t skip = 10, n = b->nframes - skip;
    a = ofm_outputs_new(n, b->rate, b->first_frame + (long)skip, b->version);
    for (size_t k = 0; a && k < b->nchannels; k++) {
        const ofm_channel *src = &b->channels[k];
        double *x = ofm_outputs_add(a, src->name, src->kind, &err);
        CHECK(x != NULL);
        if (!x)
            break;
        memcpy(x, src->xyz + 3 * skip, 3 * n * sizeof *x);
        if (strcmp(src->name, "RHFTBA") == 0)
            for (size_t f = 0; f < n; f++) {
                x[3 * f] += 0.5;
                x[3 * f + 1] += 0.01 * (double)f;
            }
    }
    char pa[512], pb[512], cmd[2048];
    snprintf(pa, sizeof pa, "%s/a.c3d", test_tmpdir());
    snprintf(pb, sizeof pb, "%s/b.c3d", test_tmpdir());
    CHECK(write_outputs(a, pa) == 0);
    CHECK(write_outputs(b, pb) == 0);
    /* expected, over frames 11..: from B's own series (float32 as stored) */
    const ofm_channel *hb = ofm_outputs_find(b, "RHFTBA");
    double exp_rmse[3] = {0.5, 0, 0}, exp_max[3] = {0.5, 0, 0}, range[3];
    double ss = 0;
    for (size_t f = 0; f < n; f++)
        ss += (0.01 * (double)f) * (0.01 * (double)f);
    exp_rmse[1] = sqrt(ss / (double)n);
    exp_max[1] = 0.01 * (double)(n - 1);
    for (int k = 0; k < 3; k++) {
        double mn = INFINITY, mx = -INFINITY;
        for (size_t f = skip; f < b->nframes; f++) {
            double v = (float)hb->xyz[3 * f + (size_t)k];
            mn = fmin(mn, v);
            mx = fmax(mx, v);
        }
        range[k] = mx - mn;
    }
    snprintf(cmd, sizeof cmd, "%s/compare.json", test_tmpdir());
    const char *argv[] = {"ofm", "compare", pa, pb, "--channels", "RHFTBA,LHFTBA", "--json",
                          NULL};
    int status = -1;
    CHECK(plat_run(cli, argv, cmd, &status) == 0);
    CHECK_MSG(status == 0, "compare exit status %d", status);
    static char out[1 << 16];
    char *got = test_read_file(cmd, NULL);
    snprintf(out, sizeof out, "%s", got ? got : "");
    free(got);
    for (int k = 0; k < 3; k++) {
        char anchor[64];
        snprintf(anchor, sizeof anchor, "\"name\": \"RHFTBA\", \"component\": \"%c\"", "XYZ"[k]);
        double fr = json_after(out, anchor, "\"frames\": ");
        double rm = json_after(out, anchor, "\"rmse\": ");
        double mx = json_after(out, anchor, "\"max_abs\": ");
        double nr = json_after(out, anchor, "\"nrmse\": ");
        printf("RHFTBA %c: frames %.0f rmse %.6f (%.6f) max %.6f (%.6f) nrmse %.6f (%.6f)\n",
               "XYZ"[k], fr, rm, exp_rmse[k], mx, exp_max[k], nr, exp_rmse[k] / range[k]);
        CHECK_MSG(fr == (double)n, "%c: %g frames compared, want %zu", "XYZ"[k], fr, n);
        /* float32 storage of values up to ~30 deg: < 4e-6 */
        CHECK_NEAR(rm, exp_rmse[k], 1e-5);
        CHECK_NEAR(mx, exp_max[k], 1e-5);
        CHECK_NEAR(nr, exp_rmse[k] / range[k], 1e-5);
    }
    /* the other side is untouched */
    double lr = json_after(out, "\"name\": \"LHFTBA\", \"component\": \"X\"", "\"rmse\": ");
    CHECK_NEAR(lr, 0, 1e-12);
    CHECK(strstr(out, "\"worst_rmse\": {\"name\": \"RHFTBA\", \"component\": \"Y\"") != NULL);
    ofm_outputs_free(a);
    ofm_outputs_free(b);
    ofm_calib_free(cal);
    ofm_synth_free(sy);
    return test_finish();
}
