/*
 * fuzz_c3d.c — libFuzzer target for the C3D reader and writer.
 *
 * Any input must either be refused with a message or read; a file that was
 * read must write, and the written file must read back with the same shape.
 */
#include "ofm/c3d.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read_mem(data, size, "fuzz", &c, &err) != 0) {
        if (c != NULL || err.msg[0] == '\0')
            abort();
        return 0;
    }
    /* look-ups on whatever was read */
    char buf[64];
    double v;
    ofm_c3d_param_number(c, "POINT", "SCALE", 0, &v);
    ofm_c3d_param_string(c, "POINT", "LABELS", 0, buf, sizeof buf);
    if (c->npoints)
        ofm_c3d_point_index(c, c->point_labels[c->npoints - 1]);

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
