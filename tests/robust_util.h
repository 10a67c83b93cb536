/*
 * robust_util.h — helpers shared by the gap and hostile-input tests
 * (tests/test_gaps*.c, tests/test_hostile*.c): loading the Default trials,
 * copying trials with markers dropped, renamed or cut, running the model.
 * Header-only (static functions) because every test is its own program.
 */
#ifndef OFM_ROBUST_UTIL_H
#define OFM_ROBUST_UTIL_H

#include "ofm/c3d.h"
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Read shared/data/openofm/Default/<file> into *c and *t; skips the test
 * (exit 77) when the shared data is absent. */
static inline void ru_load(const char *file, ofm_c3d **c, ofm_trial **t,
                    ofm_settings *s)
{
    char rel[256];
    snprintf(rel, sizeof rel, "data/openofm/Default/%s", file);
    const char *p = test_shared_path(rel);
    if (!p)
        test_skip("../shared is absent");
    ofm_error err;
    if (ofm_c3d_read(p, c, &err) != OFM_OK) {
        fprintf(stderr, "%s\n", err.msg);
        test_skip("cannot read Default data");
    }
    if (ofm_trial_from_c3d(*c, file, t, &err) != OFM_OK) {
        fprintf(stderr, "%s\n", err.msg);
        exit(1);
    }
    if (s) {
        ofm_settings_init(s);
        ofm_settings_from_c3d(*c, s);
    }
}

/* 1 when name is a word of the space-separated list. */
static inline int ru_in_list(const char *list, const char *name)
{
    size_t n = strlen(name);
    for (const char *p = list; p && *p;) {
        while (*p == ' ')
            p++;
        const char *e = p;
        while (*e && *e != ' ')
            e++;
        if ((size_t)(e - p) == n && strncmp(p, name, n) == 0)
            return 1;
        p = e;
    }
    return 0;
}

/* Copy of t without the markers named in drop (space separated); each
 * kept name gets prefix prepended (NULL = none). */
static inline ofm_trial *ru_copy(const ofm_trial *t, const char *drop,
                          const char *prefix)
{
    ofm_trial *c = ofm_trial_new(t->nframes, t->rate, t->first_frame);
    ofm_error err;
    for (size_t i = 0; c && i < t->nmarkers; i++) {
        if (drop && ru_in_list(drop, t->names[i]))
            continue;
        char name[128];
        snprintf(name, sizeof name, "%s%s", prefix ? prefix : "", t->names[i]);
        double *m = ofm_trial_add_marker(c, name, &err);
        if (!m) {
            ofm_trial_free(c);
            return NULL;
        }
        memcpy(m, t->xyz + i * t->nframes * 3, t->nframes * 3 * sizeof(double));
    }
    return c;
}

/* Mark frames [f0, f1) of a marker missing; returns 0, -1 when absent. */
static inline int ru_gap(ofm_trial *t, const char *name, size_t f0, size_t f1)
{
    for (size_t i = 0; i < t->nmarkers; i++) {
        if (strcmp(t->names[i], name) != 0)
            continue;
        double *m = t->xyz + i * t->nframes * 3;
        for (size_t f = f0; f < f1 && f < t->nframes; f++)
            m[3 * f] = m[3 * f + 1] = m[3 * f + 2] = NAN;
        return 0;
    }
    return -1;
}

static inline ofm_calib *ru_calibrate(const ofm_trial *st, const ofm_settings *base,
                               ofm_version v, ofm_error *err)
{
    ofm_settings s = *base;
    s.version = v;
    ofm_calib *cal = NULL;
    if (ofm_calibrate(st, &s, &cal, err) != OFM_OK)
        return NULL;
    return cal;
}

static inline ofm_outputs *ru_process(const ofm_trial *dy, const ofm_calib *cal,
                               ofm_error *err)
{
    ofm_outputs *o = NULL;
    if (ofm_process_dynamic(dy, cal, NULL, &o, err) != OFM_OK)
        return NULL;
    return o;
}

/* Samples equal bit for bit (NaN equals NaN). */
static inline int ru_same(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

static inline int ru_frame_valid(const ofm_channel *ch, size_t f)
{
    return !isnan(ch->xyz[3 * f]) || !isnan(ch->xyz[3 * f + 1]) ||
           !isnan(ch->xyz[3 * f + 2]);
}

#endif
