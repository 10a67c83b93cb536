/*
 * test_c3d_regress.c — every file under tests/data/c3d-regress/ (inputs
 * that once crashed or misbehaved, found by fuzzing or by hand) must be
 * either refused with a message or read, written and read back with the
 * same shape. Runs under ASan/UBSan in tests/check.sh.
 */
#include "platform/platform.h"
#include "testutil.h"

#include "ofm/c3d.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void one(const char *path, const char *name)
{
    FILE *f = fopen(path, "rb");
    CHECK_MSG(f != NULL, "%s: cannot open", name);
    if (!f)
        return;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    unsigned char *b = malloc(n > 0 ? (size_t)n : 1);
    size_t len = fread(b, 1, n > 0 ? (size_t)n : 0, f);
    fclose(f);
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read_mem(b, len, name, &c, &err) != 0) {
        CHECK_MSG(c == NULL && strstr(err.msg, name) != NULL, "%s: bad error record", name);
    } else {
        void *out;
        size_t ol;
        if (ofm_c3d_write_mem(c, &out, &ol, &err) == 0) {
            ofm_c3d *d = NULL;
            int rc = ofm_c3d_read_mem(out, ol, "rewritten", &d, &err);
            CHECK_MSG(rc == 0, "%s: rewritten file unreadable: %s", name, rc ? err.msg : "");
            if (d) {
                CHECK_MSG(d->npoints == c->npoints && d->nframes == c->nframes &&
                              d->nanalog == c->nanalog && d->first_frame == c->first_frame,
                          "%s: shape or first frame changed on rewrite (first %ld -> %ld)",
                          name, c->first_frame, d->first_frame);
                ofm_c3d_free(d);
            }
            free(out);
        }
        ofm_c3d_free(c);
    }
    free(b);
}

int main(void)
{
    const char *src = getenv("OFM_SOURCE_DIR");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/tests/data/c3d-regress", src && *src ? src : ".");
    plat_dir *d = plat_dir_open(dir);
    if (!d)
        test_skip("tests/data/c3d-regress not found (set OFM_SOURCE_DIR)");
    const char *e;
    int files = 0;
    while ((e = plat_dir_next(d)) != NULL) {
        if (e[0] == '.')
            continue;
        char path[8300];
        snprintf(path, sizeof path, "%s/%s", dir, e);
        one(path, e);
        files++;
    }
    plat_dir_close(d);
    CHECK(files > 0);
    return test_finish();
}
