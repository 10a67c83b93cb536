/*
 * test_process_files.c — ofm_process_c3d_files() (model.h), the block-wise
 * job `ofm process` and `ofm batch` run: for every block size its C3D file
 * is byte for byte what the whole-trial calls give (ofm_process_dynamic +
 * ofm_outputs_to_c3d + ofm_calib_to_c3d + ofm_c3d_write_mem) and its CSV
 * what ofm_outputs_write_csv gives; the CSV alone works; errors name the
 * trial and leave no output behind, also when found only after the last
 * block (a trial with no valid frame, written in several blocks: its
 * quality comes late, ofm_c3d_write_with_late); that writer without extra
 * channels writes what ofm_c3d_write gives with late()'s parameters set
 * first.
 */
#include "ofm/capi.h"
#include "ofm/model.h"
#include "ofm/process.h"
#include "ofm/synth.h"
#include "platform/platform.h"
#include "testutil.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *slurp(const char *path, size_t *len)
{
    return test_read_file(path, len);
}

static int same_file_bytes(const char *path, const void *buf, size_t len)
{
    size_t n = 0;
    char *b = slurp(path, &n);
    int same = b && n == len && memcmp(b, buf, len) == 0;
    free(b);
    return same;
}

static int same_files(const char *a, const char *b)
{
    size_t n = 0;
    char *x = slurp(a, &n);
    int same = x && same_file_bytes(b, x, n);
    free(x);
    return same;
}

static int exists(const char *path)
{
    plat_stat st;
    return plat_stat_path(path, &st) == 0 && st.kind != PLAT_MISSING;
}

/* Files in dir whose name starts with prefix. */
static int count_prefixed(const char *dir, const char *prefix)
{
    plat_dir *d = plat_dir_open(dir);
    int n = 0;
    const char *e;
    while (d && (e = plat_dir_next(d)))
        n += strncmp(e, prefix, strlen(prefix)) == 0;
    if (d)
        plat_dir_close(d);
    return n;
}

/* make() returns a fresh copy of the walking trial's C3D each call. over:
 * the settings (the PiG mode: off, the OFM alone; auto, with Plug-in Gait,
 * whose channels and values then join the reference). */
static void check_job_mode(const char *what, ofm_c3d *(*make)(void),
                           const ofm_calib *cal, const ofm_settings *over)
{
    ofm_error err;
    char ref_csv[4200], out_c3d[4200], out_csv[4200];
    snprintf(ref_csv, sizeof ref_csv, "%s/pf_ref.csv", test_tmpdir());
    snprintf(out_c3d, sizeof out_c3d, "%s/pf_out.c3d", test_tmpdir());
    snprintf(out_csv, sizeof out_csv, "%s/pf_out.csv", test_tmpdir());
    /* the reference: the whole trial at once */
    ofm_c3d *c = make();
    ofm_outputs *o = NULL;
    void *ref = NULL;
    size_t ref_len = 0;
    ofm_process_info info;
    CHECK(c && ofm_process_trial_c3d(c, what, cal, over, over, 0, &o, &info, &err) ==
                   OFM_OK);
    CHECK_MSG(info.pig == (over->pig_mode != OFM_PIG_OFF), "%s: PiG ran: %d", what, info.pig);
    CHECK(o && ofm_outputs_to_c3d(o, c, &err) == OFM_OK);
    CHECK(o && ofm_session_to_c3d(cal, info.pig ? &info.pig_values : NULL, c, &err) ==
                   OFM_OK);
    CHECK(o && ofm_c3d_write_mem(c, &ref, &ref_len, &err) == OFM_OK);
    CHECK(o && ofm_outputs_write_csv(o, ref_csv, &err) == OFM_OK);
    size_t nframes = c ? c->nframes : 0;
    ofm_outputs_free(o);
    ofm_c3d_free(c);
    const size_t blocks[] = {1, 7, 64, 0, nframes, nframes + 3};
    for (size_t k = 0; k < sizeof blocks / sizeof blocks[0]; k++) {
        c = make();
        char warning[512];
        plat_remove(out_c3d);
        plat_remove(out_csv);
        int rc = ofm_process_c3d_files(c, what, cal, over, out_c3d, out_csv,
                                       blocks[k], warning, sizeof warning,
                                       &err);
        CHECK_MSG(rc == OFM_OK, "%s block %zu: %s", what, blocks[k],
                  rc ? err.msg : "");
        CHECK_MSG(same_file_bytes(out_c3d, ref, ref_len),
                  "%s block %zu: C3D differs from the whole-trial one", what,
                  blocks[k]);
        CHECK_MSG(same_files(out_csv, ref_csv),
                  "%s block %zu: CSV differs from the whole-trial one", what,
                  blocks[k]);
        ofm_c3d_free(c);
    }
    /* the CSV alone */
    c = make();
    plat_remove(out_csv);
    CHECK(ofm_process_c3d_files(c, what, cal, over, NULL, out_csv, 5, NULL, 0,
                                &err) == OFM_OK);
    CHECK(same_files(out_csv, ref_csv));
    ofm_c3d_free(c);
    /* an output folder that does not exist: an error, nothing left */
    c = make();
    plat_remove(out_csv);
    char bad[4200];
    snprintf(bad, sizeof bad, "%s/no/such/dir/x.c3d", test_tmpdir());
    CHECK(ofm_process_c3d_files(c, what, cal, NULL, bad, out_csv, 16, NULL, 0,
                                &err) == OFM_EIO);
    CHECK(strstr(err.msg, "no/such/dir") != NULL);
    CHECK(!exists(out_csv));
    CHECK(count_prefixed(test_tmpdir(), "pf_out.csv.") == 0);
    ofm_c3d_free(c);
    free(ref);
    plat_remove(ref_csv);
    plat_remove(out_c3d);
    plat_remove(out_csv);
}

static void check_job(const char *what, ofm_c3d *(*make)(void), const ofm_calib *cal)
{
    ofm_settings over;
    ofm_settings_init(&over);
    over.pig_mode = OFM_PIG_OFF;
    check_job_mode(what, make, cal, &over);
    over.pig_mode = OFM_PIG_AUTO;
    check_job_mode(what, make, cal, &over);
}

/* A model error names the trial and leaves neither output. */
static void check_model_error(const char *what, ofm_c3d *(*make)(void),
                              const ofm_calib *cal)
{
    ofm_error err;
    char out_c3d[4200], out_csv[4200];
    snprintf(out_c3d, sizeof out_c3d, "%s/pe_out.c3d", test_tmpdir());
    snprintf(out_csv, sizeof out_csv, "%s/pe_out.csv", test_tmpdir());
    ofm_settings bad;
    ofm_settings_init(&bad);
    bad.marker_diameter = -3; /* reaches the model, which refuses it */
    for (size_t block = 4; block <= 4096; block *= 1024) {
        ofm_c3d *c = make();
        int rc = ofm_process_c3d_files(c, what, cal, &bad, out_c3d, out_csv,
                                       block, NULL, 0, &err);
        CHECK_MSG(rc == OFM_EMODEL, "%s block %zu: rc %d", what, block, rc);
        CHECK_MSG(strstr(err.msg, what) && strstr(err.msg, "MarkerDiameter"),
                  "%s: message '%s' does not name the trial and the value",
                  what, err.msg);
        CHECK(!exists(out_c3d) && !exists(out_csv));
        CHECK(count_prefixed(test_tmpdir(), "pe_out.") == 0);
        ofm_c3d_free(c);
    }
}

static ofm_synth *sy;
static ofm_c3d *make_synth(void)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    return ofm_synth_trial_to_c3d(sy->dyn, &sy->settings, &c, &err) == OFM_OK
               ? c : NULL;
}

static ofm_c3d *make_default(void)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    const char *p = test_shared_path("data/openofm/Default/dynamic.c3d");
    return p && ofm_c3d_read(p, &c, &err) == OFM_OK ? c : NULL;
}

/* Every marker of the walking trial missing: no output frame is valid.
 * In several blocks that is known only after the last one, once the data
 * section went to its temporary file: still an error naming the trial,
 * and neither output nor a temporary file is left. */
static void check_all_invalid(const char *what, ofm_c3d *(*make)(void),
                              const ofm_calib *cal)
{
    ofm_error err;
    char out_c3d[4200], out_csv[4200];
    snprintf(out_c3d, sizeof out_c3d, "%s/pi_out.c3d", test_tmpdir());
    snprintf(out_csv, sizeof out_csv, "%s/pi_out.csv", test_tmpdir());
    const size_t blocks[] = {7, 0};
    for (size_t k = 0; k < 2; k++) {
        ofm_c3d *c = make();
        for (size_t i = 0; c && i < c->nframes * c->npoints; i++) {
            float *x = c->points + 4 * i;
            x[0] = x[1] = x[2] = 0.0f;
            x[3] = -1.0f;
        }
        int rc = ofm_process_c3d_files(c, what, cal, NULL, out_c3d, out_csv,
                                       blocks[k], NULL, 0, &err);
        CHECK_MSG(rc == OFM_EMODEL && strstr(err.msg, "no output frame is valid") &&
                      strstr(err.msg, what),
                  "%s all invalid, block %zu: rc %d '%s'", what, blocks[k], rc,
                  err.msg);
        CHECK(!exists(out_c3d) && !exists(out_csv));
        CHECK(count_prefixed(test_tmpdir(), "pi_out.") == 0);
        ofm_c3d_free(c);
    }
}

static int late_set(void *ctx, ofm_c3d *c, ofm_error *err)
{
    (*(int *)ctx)++;
    return ofm_c3d_set_float(c, "LATE", "VALUE", 42.5, err);
}

static int late_fail(void *ctx, ofm_c3d *c, ofm_error *err)
{
    (void)ctx;
    (void)c;
    return ofm_error_set(err, OFM_EMODEL, "late refuses");
}

/* ofm_c3d_write_with_late without extra channels: late() runs once and
 * the file is ofm_c3d_write's with its parameter set first; a failing
 * late() leaves nothing. */
static void check_late_writer(void)
{
    ofm_error err;
    char path[4200], ref[4200];
    snprintf(path, sizeof path, "%s/pl_out.c3d", test_tmpdir());
    snprintf(ref, sizeof ref, "%s/pl_ref.c3d", test_tmpdir());
    ofm_c3d *c = make_synth();
    int calls = 0;
    CHECK(c && ofm_c3d_write_with_late(c, 0, NULL, NULL, 0, NULL, NULL, late_set, &calls,
                                       path, &err) == OFM_OK);
    CHECK(calls == 1);
    ofm_c3d_free(c);
    c = make_synth();
    CHECK(c && ofm_c3d_set_float(c, "LATE", "VALUE", 42.5, &err) == OFM_OK);
    CHECK(c && ofm_c3d_write(c, ref, &err) == OFM_OK);
    CHECK_MSG(same_files(path, ref), "write_with_late: not ofm_c3d_write's bytes");
    ofm_c3d_free(c);
    plat_remove(path);
    c = make_synth();
    CHECK(c && ofm_c3d_write_with_late(c, 0, NULL, NULL, 0, NULL, NULL, late_fail, NULL,
                                       path, &err) == OFM_EMODEL);
    CHECK(!exists(path) && count_prefixed(test_tmpdir(), "pl_out.") == 0);
    ofm_c3d_free(c);
    plat_remove(ref);
}

/* ofm_run_static_c3d_consume gives the calibration ofm_run_static_c3d
 * gives, byte for byte as written, and leaves c without its samples. */
static void check_consume(const char *static_path, int gap_fill)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_settings over;
    ofm_settings_init(&over);
    over.gap_fill = gap_fill;
    ofm_c3d *c = NULL;
    ofm_calib *a = NULL, *b = NULL;
    CHECK(ofm_c3d_read(static_path, &c, &err) == OFM_OK);
    if (!c)
        return;
    CHECK(ofm_run_static_c3d(c, static_path, &over, &a, &err) == OFM_OK);
    CHECK(c->points != NULL); /* the const one leaves c as it was */
    CHECK(ofm_run_static_c3d_consume(c, static_path, &over, &b, &err) == OFM_OK);
    CHECK(c->points == NULL);
    char pa[4200], pb[4200];
    snprintf(pa, sizeof pa, "%s/consume_a.txt", test_tmpdir());
    snprintf(pb, sizeof pb, "%s/consume_b.txt", test_tmpdir());
    if (a && b) {
        CHECK(ofm_calib_write(a, pa, &err) == OFM_OK);
        CHECK(ofm_calib_write(b, pb, &err) == OFM_OK);
        size_t na = 0, nb = 0;
        char *x = test_read_file(pa, &na), *y = test_read_file(pb, &nb);
        CHECK_MSG(x && y && na > 1000 && na == nb && memcmp(x, y, na) == 0,
                  "consume (gap fill %d): a different calibration (%zu vs %zu bytes)",
                  gap_fill, na, nb);
        free(x);
        free(y);
    }
    ofm_calib_free(a);
    ofm_calib_free(b);
    ofm_c3d_free(c);
}

int main(void)
{
    ofm_error err;
    ofm_synth_opts so;
    ofm_synth_opts_init(&so);
    so.noise_mm = 0.5; /* REPLACE4's whole-trial averages then matter */
    CHECK(ofm_synth_make(&so, &sy, &err) == OFM_OK);
    ofm_calib *cal = NULL;
    if (sy) {
        ofm_settings s = sy->settings;
        CHECK(ofm_calibrate(sy->stat, &s, &cal, &err) == OFM_OK);
        if (cal) {
            check_job("synthetic.c3d", make_synth, cal);
            check_model_error("synthetic.c3d", make_synth, cal);
            check_all_invalid("synthetic.c3d", make_synth, cal);
            check_late_writer();
        }
        ofm_calib_free(cal);
        cal = NULL;
    }
    const char *st = test_shared_path("data/openofm/Default/static.c3d");
    if (st) {
        check_consume(st, 0);
        check_consume(st, 1); /* GapFill: through a trial */
    }
    if (st && ofm_run_static(st, NULL, &cal, &err) == OFM_OK) {
        check_job("dynamic.c3d", make_default, cal);
        ofm_calib_free(cal);
    } else {
        fprintf(stderr, "test_process_files: ../shared absent, Default not run\n");
    }
    ofm_synth_free(sy);
    return test_finish();
}
