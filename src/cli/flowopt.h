/*
 * flowopt.h — settings options of validate/batch until the shared parser
 * (cli_common.h) is available: --settings FILE, --set NAME=VALUE.
 *
 * Owns nothing. Precedence: command-line values > settings file; the C3D
 * PROCESSING group is applied below both by ofm_run_static().
 */
#ifndef OFM_FLOWOPT_H
#define OFM_FLOWOPT_H

#include <stdio.h>

#include "ofm/model.h"

typedef struct flow_settings {
    const char *file;        /* --settings FILE or NULL */
    ofm_settings flags;      /* --set values */
} flow_settings;

void flow_settings_begin(flow_settings *fs);
/* 1 when argv[*i] (and maybe its value, *i advanced) was a settings option,
 * 0 when not, -1 on error (err filled). */
int flow_settings_arg(flow_settings *fs, int argc, char **argv, int *i,
                      ofm_error *err);
/* Merge file then flags into *out (initialised here). */
int flow_settings_end(const flow_settings *fs, ofm_settings *out,
                      ofm_error *err);
void flow_settings_usage(FILE *f);

#endif
