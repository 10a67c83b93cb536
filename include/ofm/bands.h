/*
 * bands.h — normative bands (mean +/- 1 SD per channel, component and %
 * of the gait cycle) from a lab's control trials; our CSV and Polygon's
 * .gcd text files, both read and written.
 *
 * Owns: an ofm_band and its curves and their arrays (ofm_band_free()).
 *
 * A band is tied to a model version (v1.0 and v1.1 differ in TIBA, HXFFA
 * and the hindfoot-flat case); version 0 = not recorded (a .gcd from
 * another tool). Curves of side -1 pool both sides (what a band built
 * from controls holds); a .gcd's "Left..."/"Right..." curves keep their
 * side. Formats: docs/gait.md.
 */
#ifndef OFM_BANDS_H
#define OFM_BANDS_H

#include <stddef.h>

#include "ofm/cycles.h"
#include "ofm/error.h"
#include "ofm/model.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { OFM_BAND_BOTH = -1 };

typedef struct ofm_band_curve {
    int side;                /* OFM_BAND_BOTH, OFM_LEFT, OFM_RIGHT */
    char channel[32];        /* "HFTBA" */
    int comp;                /* 0 X, 1 Y, 2 Z */
    size_t npoints;          /* at 100 * p / (npoints - 1) % */
    double *mean, *sd;       /* npoints each; NaN = none */
    size_t *n;               /* cycles per point, or NULL when unknown */
} ofm_band_curve;

typedef struct ofm_band {
    ofm_version version;     /* 0 = not recorded */
    char options[256];       /* model options of the controls, one line */
    size_t nsubjects, ntrials, ncycles;   /* 0 = not recorded */
    char source[256];        /* where it came from (file or "built") */
    size_t ncurves, cap;
    ofm_band_curve *curves;
} ofm_band;

void ofm_band_free(ofm_band *b);

/* Pool the cycles of both sides of a control set into a band: per
 * channel, component and point the mean and SD over the cycles kept in
 * that channel (ofm_cycles_compute_means' rule: no invalid point but a
 * kinetic channel's edge points; a point over the cycles that have it). Needs
 * at least one cycle. Subjects are counted by SUBJECTS:NAMES, else by the
 * trial's folder (dirs[t], may be NULL = each trial its own). */
int ofm_band_from_cycles(const ofm_cycles *s, const char *const *dirs,
                         ofm_band **out, ofm_error *err);

/* Read a band: .gcd by extension (case-insensitive), else our CSV. */
int ofm_band_read(const char *path, ofm_band **out, ofm_error *err);
int ofm_band_read_csv(const char *path, ofm_band **out, ofm_error *err);
int ofm_band_read_gcd(const char *path, ofm_band **out, ofm_error *err);

/* The same from text in memory (name: in messages and as the source). */
int ofm_band_parse_csv(const char *text, size_t len, const char *name,
                       ofm_band **out, ofm_error *err);
int ofm_band_parse_gcd(const char *text, size_t len, const char *name,
                       ofm_band **out, ofm_error *err);

/* Write through a temporary file renamed into place. */
int ofm_band_write_csv(const ofm_band *b, const char *path, ofm_error *err);
/* .gcd: "!OFMVersion", "!Subjects", "!Cycles" scalars, then per curve
 * "!<Left|Right><channel><X|Y|Z>" and npoints lines "mean sd". A pooled
 * curve is written once per side (Polygon draws a band per side). .gcd
 * has no way to say "no value", so a curve with a point that no cycle has
 * (kinetics at a cycle's edge: Plug-in Gait's moments and powers end where
 * the next contact lands off the plates) is left out; ofm_band_gcd_left_out
 * names those. A band all of whose curves are so is an OFM_EUSAGE error. */
int ofm_band_write_gcd(const ofm_band *b, const char *path, ofm_error *err);
/* 1 when the band has a curve of an OFM channel (TIBA ... ArchHeightIndex):
 * only then does its model version matter (a band of Plug-in Gait alone
 * goes with trials of either OFM version). */
int ofm_band_has_ofm(const ofm_band *b);

/* The curves ofm_band_write_gcd leaves out: their number, and in list
 * (size bytes, may be NULL) their names ("Both HipMoment X, ..."), cut
 * with "..." when they do not fit. */
size_t ofm_band_gcd_left_out(const ofm_band *b, char *list, size_t size);

/* The curve for side, channel, component: the side's own when the band
 * has one, else the pooled one; NULL when absent. */
const ofm_band_curve *ofm_band_find(const ofm_band *b, int side,
                                    const char *channel, int comp);

/* Whether a band may be drawn under trials of version v: 0 when it may
 * (same version, or the band records none); OFM_EUSAGE with a message
 * when the versions differ and allow_mismatch is 0; with allow_mismatch
 * the message is still written to msg (for the report) and 0 returned.
 * msg may be NULL. */
int ofm_band_check_version(const ofm_band *b, ofm_version v,
                           int allow_mismatch, char *msg, size_t msgsize,
                           ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
