/*
 * mex_reference.c — the C library's outputs for the Octave test of the MEX
 * gateway (run_octave_tests.sh): calibrate on STATIC, process DYNAMIC with
 * the given NAME=VALUE settings (ofm_settings_set names, as `ofm --set`),
 * and write every output channel exactly (binary doubles: a text number
 * read back by Octave's textscan can be a few ulps off):
 *
 *   mex_reference STATIC DYNAMIC OUT [NAME=VALUE ...]
 *   OUT.names: the channel names, one a line, in the library's order;
 *   OUT.bin:   per channel, per frame, x y z as native doubles (NaN invalid)
 *
 * It calls the library directly (ofm_run_static / ofm_run_dynamic), as the
 * ofm command does, with none of the MEX gateway's code.
 *
 *   mex_reference --nan-event IN OUT
 *   OUT: the C3D IN with the time of its second EVENT made NaN (an
 *   unusable EVENT group: the error tests of the gateway)
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ofm/capi.h"

static int nan_event(const char *in, const char *out)
{
    ofm_error err;
    ofm_c3d *c = NULL;
    int rc = ofm_c3d_read(in, &c, &err);
    ofm_c3d_param *t = rc ? NULL : ofm_c3d_find_param(c, "EVENT", "TIMES");
    if (!rc && (!t || t->type != OFM_C3D_FLOAT || t->count < 4))
        rc = ofm_error_set(&err, OFM_EFORMAT, "%s: no EVENT:TIMES of 2 events", in);
    if (!rc) {
        float nan = NAN;
        memcpy((char *)t->data + 3 * sizeof nan, &nan, sizeof nan);
        rc = ofm_c3d_write(c, out, &err);
    }
    if (rc)
        fprintf(stderr, "mex_reference: %s\n", err.msg);
    ofm_c3d_free(c);
    return rc;
}

int main(int argc, char **argv)
{
    ofm_error err;
    ofm_error_clear(&err);
    if (argc == 4 && strcmp(argv[1], "--nan-event") == 0)
        return nan_event(argv[2], argv[3]);
    if (argc < 4) {
        fprintf(stderr, "usage: mex_reference STATIC DYNAMIC OUT [NAME=VALUE ...]\n");
        return 2;
    }
    ofm_settings *over = ofm_capi_settings_new();
    int rc = over ? 0 : OFM_ENOMEM;
    for (int i = 4; i < argc && !rc; i++) {
        char buf[512];
        snprintf(buf, sizeof buf, "%s", argv[i]);
        char *eq = strchr(buf, '=');
        if (!eq) {
            fprintf(stderr, "mex_reference: '%s' is not NAME=VALUE\n", argv[i]);
            ofm_capi_settings_free(over);
            return 2;
        }
        *eq = '\0';
        rc = ofm_settings_set(over, buf, eq + 1, &err);
    }
    ofm_calib *cal = NULL;
    ofm_outputs *o = NULL;
    if (!rc)
        rc = ofm_run_static(argv[1], over, &cal, &err);
    if (!rc)
        rc = ofm_run_dynamic(argv[2], cal, NULL, &o, &err);
    if (rc) {
        fprintf(stderr, "mex_reference: %s\n", err.msg);
    } else {
        char path[4096];
        snprintf(path, sizeof path, "%s.names", argv[3]);
        FILE *names = fopen(path, "w");
        snprintf(path, sizeof path, "%s.bin", argv[3]);
        FILE *bin = fopen(path, "wb");
        size_t nf = ofm_capi_outputs_nframes(o);
        for (size_t c = 0; names && bin && c < ofm_capi_outputs_nchannels(o); c++) {
            const double *d = ofm_capi_outputs_data(o, c);
            fprintf(names, "%s\n", ofm_capi_outputs_name(o, c));
            for (size_t i = 0; i < nf * 3; i++) {
                double v = d ? d[i] : NAN;
                fwrite(&v, sizeof v, 1, bin);
            }
        }
        if (!names || !bin || ferror(names) || ferror(bin)) {
            fprintf(stderr, "mex_reference: cannot write %s.names / .bin\n", argv[3]);
            rc = 3;
        }
        if (names && fclose(names) != 0)
            rc = 3;
        if (bin && fclose(bin) != 0)
            rc = 3;
    }
    ofm_outputs_free(o);
    ofm_calib_free(cal);
    ofm_capi_settings_free(over);
    return rc;
}
