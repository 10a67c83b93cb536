/*
 * fuzz_bands.c — libFuzzer target for the two normative band formats
 * (ofm/bands.h): our CSV and Polygon's .gcd. The first byte picks the
 * format.
 *
 * Any input must be refused with a message naming the source or accepted;
 * an accepted band must have curves of at least two points and no negative
 * SD, and survive a CSV write and read back with the same shape. Seeds: a
 * band CSV, a .gcd, a .gcd with a negative SD, a third column, text after
 * the numbers.
 */
#include "ofm/bands.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    int gcd = data[0] & 1;
    const char *text = (const char *)data + 1;
    ofm_band *b = NULL;
    ofm_error err;
    int rc = gcd ? ofm_band_parse_gcd(text, size - 1, "fuzz", &b, &err)
                 : ofm_band_parse_csv(text, size - 1, "fuzz", &b, &err);
    if (rc != 0) {
        if (b || strncmp(err.msg, "fuzz", 4) != 0)
            abort();
        return 0;
    }
    if (!b || b->ncurves == 0)
        abort();
    for (size_t i = 0; i < b->ncurves; i++) {
        if (b->curves[i].npoints < 2 || b->curves[i].comp < 0 ||
            b->curves[i].comp > 2)
            abort();
        for (size_t p = 0; p < b->curves[i].npoints; p++)
            if (b->curves[i].sd[p] < 0)
                abort(); /* a negative SD is refused with its line */
    }
    /* round trip through our CSV (a temporary file per process) */
    char path[64];
    snprintf(path, sizeof path, "/tmp/fuzz_bands_%ld.csv", (long)getpid());
    if (ofm_band_write_csv(b, path, &err) == 0) {
        ofm_band *c = NULL;
        if (ofm_band_read_csv(path, &c, &err) != 0 || c->ncurves != b->ncurves)
            abort();
        for (size_t i = 0; i < b->ncurves; i++)
            if (c->curves[i].npoints != b->curves[i].npoints)
                abort();
        ofm_band_free(c);
        remove(path);
    }
    ofm_band_free(b);
    return 0;
}
