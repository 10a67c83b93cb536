/*
 * test_hostile_files.c — every input kept in tests/data/hostile/ (fuzzer
 * finds and other hostile files) goes through the whole pipeline as
 * fuzz/fuzz_process.c does: read, trials, calibrate, process, in v1.0,
 * v1.1 and v1.0 with GapFill. Each step must either succeed or fail with a
 * documented code and a message, never crash; outputs hold NaN or finite
 * numbers only and no angle beyond 1e4 degrees, and once added to the
 * walking trial's C3D they write and read back. Runs without ../shared.
 *
 * File forms: a C3D used as both trials, or "OFM2" + 4-byte little-endian
 * length L + L bytes of static C3D + the dynamic C3D.
 */
#include "ofm/c3d.h"
#include "ofm/model.h"
#include "platform/platform.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int code_ok(int code)
{
    return code >= OFM_EUSAGE && code <= OFM_ENOMEM;
}

static void check_outputs(const ofm_outputs *o, const char *file)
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
    CHECK_MSG(bad == 0, "%s: %zu non-finite or absurd output samples", file,
              bad);
}

/* Outputs added to the walking trial's C3D and written must read back. */
static void write_back(const ofm_outputs *o, ofm_c3d *dc, const char *file)
{
    ofm_error err;
    if (ofm_outputs_to_c3d(o, dc, &err) != OFM_OK) {
        CHECK_MSG(err.msg[0], "%s: outputs_to_c3d failed without a message",
                  file);
        return;
    }
    void *buf = NULL;
    size_t len = 0;
    int rc = ofm_c3d_write_mem(dc, &buf, &len, &err);
    CHECK_MSG(rc == OFM_OK, "%s: cannot write the result: %s", file, err.msg);
    ofm_c3d *back = NULL;
    if (rc == OFM_OK) {
        rc = ofm_c3d_read_mem(buf, len, "written.c3d", &back, &err);
        CHECK_MSG(rc == OFM_OK, "%s: our output does not read back: %s", file,
                  err.msg);
        if (back)
            CHECK(back->npoints == dc->npoints && back->nframes == dc->nframes);
    }
    ofm_c3d_free(back);
    free(buf);
}

/* One version on one pair; returns 1 when outputs were produced. */
static int run(const ofm_trial *st, const ofm_trial *dy, const ofm_c3d *sc,
               ofm_version v, int gap_fill, const char *file, ofm_c3d *dc)
{
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_settings_from_c3d(sc, &s);
    s.version = v;
    s.gap_fill = gap_fill;
    ofm_calib *cal = (ofm_calib *)1;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_calibrate(st, &s, &cal, &err);
    if (rc != OFM_OK) {
        CHECK_MSG(cal == NULL, "%s: failed calibration handed out", file);
        CHECK_MSG(code_ok(rc) && err.msg[0], "%s: calibrate code %d '%s'",
                  file, rc, err.msg);
        return 0;
    }
    ofm_outputs *o = (ofm_outputs *)1;
    rc = ofm_process_dynamic(dy, cal, NULL, &o, &err);
    int produced = 0;
    if (rc == OFM_OK) {
        CHECK(o != NULL && o->nframes == dy->nframes);
        if (o) {
            check_outputs(o, file);
            if (dc)
                write_back(o, dc, file);
        }
        ofm_outputs_free(o);
        produced = 1;
    } else {
        CHECK_MSG(o == NULL, "%s: failed processing handed out outputs", file);
        CHECK_MSG(code_ok(rc) && err.msg[0], "%s: process code %d '%s'", file,
                  rc, err.msg);
    }
    ofm_calib_free(cal);
    return produced;
}

static ofm_c3d *read_part(const unsigned char *p, size_t n, const char *file)
{
    ofm_c3d *c = (ofm_c3d *)1;
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_c3d_read_mem(p, n, file, &c, &err);
    if (rc != OFM_OK) {
        CHECK_MSG(c == NULL, "%s: failed read handed out a C3D", file);
        CHECK_MSG(code_ok(rc) && err.msg[0], "%s: read code %d '%s'", file,
                  rc, err.msg);
        return NULL;
    }
    return c;
}

static void one_file(const char *path, const char *file, size_t *produced)
{
    FILE *f = fopen(path, "rb");
    CHECK_MSG(f != NULL, "cannot open %s", path);
    if (!f)
        return;
    unsigned char *buf = malloc(1 << 20);
    size_t n = buf ? fread(buf, 1, 1 << 20, f) : 0;
    fclose(f);
    if (!buf)
        return;
    const unsigned char *sp = buf, *dp = buf;
    size_t sn = n, dn = n;
    if (n >= 8 && memcmp(buf, "OFM2", 4) == 0) {
        size_t len = (size_t)buf[4] | (size_t)buf[5] << 8 |
                     (size_t)buf[6] << 16 | (size_t)buf[7] << 24;
        if (len > n - 8) { /* the fuzz target rejects these too */
            free(buf);
            return;
        }
        sp = buf + 8;
        sn = len;
        dp = sp + len;
        dn = n - 8 - len;
    }
    ofm_c3d *sc = read_part(sp, sn, file);
    ofm_c3d *dc = dp != sp ? read_part(dp, dn, file) : NULL;
    if (sc && (dp == sp || dc)) {
        ofm_trial *st = NULL, *dy = NULL;
        ofm_error err;
        int a = ofm_trial_from_c3d(sc, "static.c3d", &st, &err);
        if (a != OFM_OK)
            CHECK_MSG(code_ok(a) && err.msg[0], "%s: trial '%s'", file, err.msg);
        int b = ofm_trial_from_c3d(dc ? dc : sc, "dynamic.c3d", &dy, &err);
        if (b != OFM_OK)
            CHECK_MSG(code_ok(b) && err.msg[0], "%s: trial '%s'", file, err.msg);
        if (a == OFM_OK && b == OFM_OK) {
            ofm_c3d *out = dc ? dc : sc;
            *produced += run(st, dy, sc, OFM_V1_0, 0, file, out);
            *produced += run(st, dy, sc, OFM_V1_1, 0, file, out);
            *produced += run(st, dy, sc, OFM_V1_0, 1, file, NULL);
        }
        ofm_trial_free(st);
        ofm_trial_free(dy);
    }
    ofm_c3d_free(sc);
    ofm_c3d_free(dc);
    free(buf);
}

int main(void)
{
    const char *src = getenv("OFM_SOURCE_DIR");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/tests/data/hostile", src && *src ? src : ".");
    plat_dir *d = plat_dir_open(dir);
    CHECK_MSG(d != NULL, "cannot open %s", dir);
    if (!d)
        return test_finish();
    size_t files = 0, produced = 0;
    const char *e;
    while ((e = plat_dir_next(d)) != NULL) {
        if (e[0] == '.' || strstr(e, ".md"))
            continue;
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, e);
        one_file(path, e, &produced);
        files++;
    }
    plat_dir_close(d);
    printf("%zu hostile files, %zu runs produced outputs\n", files, produced);
    CHECK(files >= 6);
    /* the set keeps at least one file that gets all the way through */
    CHECK(produced >= 1);
    return test_finish();
}
