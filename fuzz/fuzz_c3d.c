/*
 * fuzz_c3d.c — libFuzzer target for every path `ofm c3d` takes with a file:
 * the reader from memory and from a file (info, export, copy all read a
 * file: header and parameters loaded on demand, data decoded in chunks),
 * the text views (info as text and JSON, export's CSV) and the writer.
 *
 * Any input must either be refused with a message or read; the file reader
 * must agree with the memory reader; a file that was read must describe,
 * export and write, and the written file must read back with the same
 * shape and samples. The text views must contain no control character
 * other than the newline (labels from the file are escaped).
 */
#include "ofm/c3d.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* One scratch file per process for the file reader. */
static const char *scratch_path(void)
{
    static char path[64];
    if (!path[0]) {
        snprintf(path, sizeof path, "/tmp/fuzz_c3d.%ld.c3d", (long)getpid());
    }
    return path;
}

static void read_file_too(const uint8_t *data, size_t size, const ofm_c3d *c)
{
    const char *path = scratch_path();
    FILE *f = fopen(path, "wb");
    if (!f)
        return;
    size_t w = fwrite(data, 1, size, f);
    fclose(f);
    if (w != size)
        return;
    ofm_c3d *d = NULL;
    ofm_error err;
    int rc = ofm_c3d_read(path, &d, &err);
    if ((rc == 0) != (c != NULL))
        abort();   /* the two readers disagree on whether it is a C3D */
    if (d) {
        if (d->npoints != c->npoints || d->nframes != c->nframes ||
            d->nanalog != c->nanalog || d->analog_per_frame != c->analog_per_frame ||
            (c->npoints && c->nframes &&
             memcmp(c->points, d->points, c->npoints * c->nframes * 4 * sizeof(float))))
            abort();
        ofm_c3d_free(d);
    }
    remove(path);
}

/* The text views into memory; no control byte but '\n' may appear. */
static void text_views(const ofm_c3d *c)
{
    for (int mode = 0; mode < 3; mode++) {
        char *buf = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&buf, &len);
        if (!f)
            return;
        int rc = mode < 2 ? ofm_c3d_describe(c, "fuzz\x1b]0;t\x07.c3d", mode, f)
                          : ofm_c3d_write_csv(c, f);
        fclose(f);
        if (rc != 0 && rc != OFM_ENOMEM)
            abort();
        for (size_t i = 0; i < len; i++) {
            unsigned char b = (unsigned char)buf[i];
            if ((b < 0x20 && b != '\n') || b == 0x7f)
                abort();
        }
        free(buf);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read_mem(data, size, "fuzz", &c, &err) != 0) {
        if (c != NULL || err.msg[0] == '\0')
            abort();
        read_file_too(data, size, NULL);
        return 0;
    }
    read_file_too(data, size, c);
    /* look-ups on whatever was read */
    char buf[64];
    double v;
    ofm_c3d_param_number(c, "POINT", "SCALE", 0, &v);
    ofm_c3d_param_string(c, "POINT", "LABELS", 0, buf, sizeof buf);
    if (c->npoints)
        ofm_c3d_point_index(c, c->point_labels[c->npoints - 1]);
    text_views(c);

    void *out = NULL;
    size_t len = 0;
    if (ofm_c3d_write_mem(c, &out, &len, &err) == 0) {
        ofm_c3d *d = NULL;
        if (ofm_c3d_read_mem(out, len, "fuzz-rt", &d, &err) != 0)
            abort();
        if (d->npoints != c->npoints || d->nframes != c->nframes ||
            d->nanalog != c->nanalog || d->first_frame != c->first_frame)
            abort();
        if (c->npoints && c->nframes &&
            memcmp(c->points, d->points, c->npoints * c->nframes * 4 * sizeof(float)) != 0) {
            /* NaN coordinates compare unequal bytewise only if bits changed */
            abort();
        }
        ofm_c3d_free(d);
        free(out);
    }
    ofm_c3d_free(c);
    return 0;
}
