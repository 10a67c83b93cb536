/*
 * fuzz_figure.c — libFuzzer target for what `ofm plot` does with a file
 * once the reader accepted it: event look-up (EVENT:TIMES, CONTEXTS,
 * LABELS), channel extraction by name, axis ranges and SVG writing.
 *
 * Any C3D the reader accepts must plot without a crash, and the SVG must
 * be complete (ends with </svg>) and contain no NaN or inf coordinates.
 */
#include "report/figure.h"
#include "report/svg.h"
#include "ofm/compare.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read_mem(data, size, "fuzz", &c, &err) != 0)
        return 0;
    fig_spec *spec = calloc(1, sizeof *spec);
    double *owned[FIG_ROWS * 2];
    size_t nowned = 0;
    if (!spec) {
        ofm_c3d_free(c);
        return 0;
    }
    spec->title = "fuzz";
    spec->version = OFM_V1_0;
    for (int r = 0; r < FIG_ROWS; r++)
        for (int side = 0; side < 2; side++) {
            char name[32];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L',
                     fig_row_channel(r));
            double *v = ofm_c3d_channel(c, name, NULL);
            if (!v)
                continue;
            owned[nowned++] = v;
            fig_curve *cv = &spec->curves[r][spec->ncurves[r]++];
            cv->xyz = v;
            cv->first_frame = c->first_frame;
            cv->nframes = c->nframes;
            cv->side = side;
            cv->color = "#000000";
        }
    int cycles = 1;
    for (int side = 0; side < 2; side++) {
        size_t n = fig_foot_strikes(c, side, &spec->cycles[side]);
        if (n > FIG_MAX_CYCLES + 1)
            abort();
        for (size_t k = 0; k < n; k++)
            if (spec->cycles[side].strike[k] < 0 ||
                (size_t)spec->cycles[side].strike[k] >= c->nframes)
                abort();
        cycles &= n >= 2;
    }
    spec->use_cycles = cycles;
    spec->cycle_first_frame = c->first_frame;

    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (f) {
        fig_write(f, spec);
        fclose(f);
        if (len < 7 || memcmp(buf + len - 7, "</svg>\n", 7) != 0)
            abort();
        if (strstr(buf, "nan") || strstr(buf, "inf"))
            abort();
        free(buf);
    }
    for (size_t i = 0; i < nowned; i++)
        free(owned[i]);
    free(spec);
    ofm_c3d_free(c);
    return 0;
}
