/*
 * c3d.h — the C3D motion-capture file: an in-memory model, reading, writing.
 *
 * Owns: an ofm_c3d and every array, string, group and parameter hanging off
 * it. ofm_c3d_read*() / ofm_c3d_new() allocate one; ofm_c3d_free() releases
 * all of it. Pointers returned by look-up functions point into the ofm_c3d
 * and stay valid until the next call that modifies it or ofm_c3d_free().
 *
 * Conventions
 *  - Point samples are stored as float x, y, z in the file's POINT:UNITS,
 *    already multiplied by POINT:SCALE for integer files, plus the residual:
 *    a sample with residual < 0 is invalid (its x, y, z are 0). A valid
 *    sample always has finite x, y, z (the reader marks a NaN/infinite
 *    one invalid; the writer stores such a sample as invalid).
 *  - Analog samples are stored scaled to real units:
 *      (raw - OFFSET) * SCALE * GEN_SCALE
 *    and the raw values are kept too, so a write reproduces the file.
 *  - Frame indices in the API are 0-based; first_frame is the file's
 *    1-based number of frame 0 (header word 4 / TRIAL:ACTUAL_START_FIELD).
 *  - Group and parameter look-ups are case-insensitive.
 */
#ifndef OFM_C3D_H
#define OFM_C3D_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    OFM_C3D_INTEL = 84,  /* little-endian IEEE */
    OFM_C3D_DEC = 85,    /* little-endian DEC VAX float */
    OFM_C3D_MIPS = 86    /* big-endian IEEE (SGI) */
} ofm_c3d_processor;

typedef enum {
    OFM_C3D_CHAR = -1,
    OFM_C3D_BYTE = 1,
    OFM_C3D_INT16 = 2,
    OFM_C3D_FLOAT = 4
} ofm_c3d_type;

typedef struct ofm_c3d_param {
    char *name;          /* case as stored */
    char *desc;          /* may be "" */
    int locked;          /* negative name length in the file */
    ofm_c3d_type type;
    int ndim;            /* 0..7; 0 = scalar */
    int dims[7];
    size_t count;        /* elements = product of dims (1 for a scalar) */
    void *data;          /* count * abs(type) bytes, host byte order, floats
                            as IEEE; char data is not NUL-terminated */
} ofm_c3d_param;

typedef struct ofm_c3d_group {
    int id;              /* positive group number */
    char *name;
    char *desc;
    int locked;
    size_t nparams;
    ofm_c3d_param *params;
} ofm_c3d_group;

typedef struct ofm_c3d_event {
    char label[5];       /* header event label, NUL-terminated */
    float time;          /* seconds */
    int display;         /* display flag */
} ofm_c3d_event;

typedef struct ofm_c3d {
    /* As read (writing always produces Intel float unless told otherwise). */
    ofm_c3d_processor processor;
    int is_float;            /* data section stored as float */
    float point_scale;       /* POINT:SCALE (negative = float) */

    size_t npoints;
    size_t nframes;
    long first_frame;        /* 1-based */
    double point_rate;       /* Hz */
    char **point_labels;     /* npoints strings (trimmed), from LABELS, LABELS2.. */
    char **point_descs;      /* npoints strings (trimmed), may be "" */
    float *points;           /* nframes * npoints * 4: x, y, z, residual */

    size_t nanalog;          /* analog channels */
    size_t analog_per_frame; /* analog samples per point frame */
    double analog_rate;      /* Hz */
    char **analog_labels;    /* nanalog strings */
    double *analog;          /* nframes * analog_per_frame * nanalog, scaled */

    size_t ngroups;
    ofm_c3d_group *groups;

    size_t nevents;
    ofm_c3d_event *events;   /* header events */

    void *priv;              /* reader/writer internals; do not touch */
} ofm_c3d;

/* Pointer to sample [x, y, z, residual] of point p in frame f. */
static inline float *ofm_c3d_sample(const ofm_c3d *c, size_t f, size_t p)
{
    return c->points + (f * c->npoints + p) * 4;
}

/* 1 when sample s (from ofm_c3d_sample) is valid: a residual >= 0 and
 * finite coordinates. The reader already stores NaN/infinite samples as
 * invalid; this is the one rule for samples set through the API too. */
static inline int ofm_c3d_sample_valid(const float *s)
{
    /* v - v is 0 for a finite v, NaN for an infinite or NaN one: the
     * three coordinates finite in one test */
    return s[3] >= 0.0f && (s[0] - s[0]) + (s[1] - s[1]) + (s[2] - s[2]) == 0.0f;
}

/* 1 when s is a valid sample of a marker: valid, and not exactly at the
 * lab's origin. Some writers store a gap as (0, 0, 0) with a residual of
 * 0 (D-Flow, C3D written from NaN by some toolkits; OpenSim's C3D reader
 * takes such samples as missing); a measured marker is never at the
 * origin to the last bit of all three coordinates. Model outputs (angles,
 * powers) may well be 0: they are read with ofm_c3d_sample_valid(). */
static inline int ofm_c3d_marker_valid(const float *s)
{
    return ofm_c3d_sample_valid(s) && (s[0] != 0.0f || s[1] != 0.0f || s[2] != 0.0f);
}

/* ---- reading, writing, lifetime ---------------------------------------- */

/* Read a whole file. On failure returns non-zero, *out is NULL, err says what
 * is wrong and at which byte offset. Intel, DEC and MIPS files, integer or
 * float data. A corrupt parameter record or a data section cut short is
 * survived: what came before is kept and ofm_c3d_warning() says what was
 * lost. A file of up to 1 MiB is read in one go; of a larger one only the
 * header and parameter sections are held in memory while the data section
 * is decoded, a chunk at a time. Only regular files are read: a pipe, device
 * or directory is refused (OFM_EIO) before a byte is read.
 *
 * Limits, so that work and memory stay proportional to the file: at most
 * OFM_C3D_MAX_PARAMS parameter records (the rest are ignored with a
 * warning); never more frames than the data section holds (a frame of 0
 * bytes: no points and no analog channels, means 0 frames); a sample whose
 * coordinates are NaN or infinite is invalid whatever its residual word. */
enum { OFM_C3D_MAX_PARAMS = 65535 };
int ofm_c3d_read(const char *path, ofm_c3d **out, ofm_error *err);

/* Read from memory; name is used in messages. The buffer is not kept. */
int ofm_c3d_read_mem(const void *buf, size_t len, const char *name,
                     ofm_c3d **out, ofm_error *err);

/* Write as C3D (Intel, float data) to path through a temporary file in the
 * same folder, renamed into place on success. */
int ofm_c3d_write(const ofm_c3d *c, const char *path, ofm_error *err);

/* Serialize to a malloc'd buffer (caller frees). */
int ofm_c3d_write_mem(const ofm_c3d *c, void **buf, size_t *len,
                      ofm_error *err);

/* Samples of the extra channels of ofm_c3d_write_with() for frames
 * [frame0, frame0 + n): samples holds n * nextra * 4 floats laid out like
 * ofm_c3d.points (frame-major; x, y, z, residual), preset to invalid
 * (0, 0, 0, -1). Called with frame0 = 0, 0 + n, ... in order, covering
 * every frame exactly once. Returns 0, or non-zero with err set, which
 * stops the write (no file is left). */
typedef int (*ofm_c3d_fill_fn)(void *ctx, size_t frame0, size_t n,
                               float *samples, ofm_error *err);

/* Write c to path as ofm_c3d_write() does, plus nextra point channels whose
 * samples fill() supplies block by block (at most `block` frames per call;
 * 0 = a default of 1024) while the data section is written, so neither the
 * file nor the extra channels are ever held whole in memory. An extra
 * channel whose label c already has takes that channel's place (c's samples
 * of it are not written); the others are appended after c's points, in
 * order. labels: nextra distinct non-empty strings; descs may be NULL
 * (then "" for new channels; a replaced channel keeps c's description).
 * POINT:USED/LABELS/DESCRIPTIONS (and LABELS2.. past 255) are written for
 * the combined set. c is not modified. */
int ofm_c3d_write_with(const ofm_c3d *c, size_t nextra,
                       const char *const *labels, const char *const *descs,
                       size_t block, ofm_c3d_fill_fn fill, void *ctx,
                       const char *path, ofm_error *err);

/* Parameters known only once every frame has been computed (openofm's
 * OFM_QUALITY group): called after the last fill(), before the header and
 * parameter section are written. It may set, replace and remove parameters
 * and add groups, never change the points, labels, frames or analog data.
 * Returns 0, or non-zero with err set, which stops the write (no file is
 * left). */
typedef int (*ofm_c3d_late_fn)(void *ctx, ofm_c3d *c, ofm_error *err);

/* ofm_c3d_write_with() whose parameter section also holds what late() sets
 * once the data are known: the data section is written first to a second
 * temporary file beside path (removed on return), then the header, the
 * parameters and the data are written in that order, so the file is what
 * ofm_c3d_write_with() writes when c already held late()'s parameters. The
 * extra channels are still never held whole in memory; the disk holds the
 * data section twice until the file is complete. late may be NULL. c is
 * modified only by late(). */
int ofm_c3d_write_with_late(ofm_c3d *c, size_t nextra,
                            const char *const *labels, const char *const *descs,
                            size_t block, ofm_c3d_fill_fn fill, void *ctx,
                            ofm_c3d_late_fn late, void *late_ctx,
                            const char *path, ofm_error *err);

/* An empty file model with the given shape; groups POINT, ANALOG, TRIAL
 * made consistent on write. */
ofm_c3d *ofm_c3d_new(size_t nframes, double point_rate, long first_frame);

void ofm_c3d_free(ofm_c3d *c);

/* "" or one line of the reader's warnings, joined by "; ": why reading
 * stopped early (a corrupt parameter record after which the remaining
 * parameters were ignored, a data section cut short) and where the file
 * contradicts itself and the reader chose (header analog shape against
 * ANALOG:USED/RATE, ANALOG:RATE against the samples per frame, parameters
 * past the limit). The string is owned by c: valid until ofm_c3d_free(). */
const char *ofm_c3d_warning(const ofm_c3d *c);

/* ---- parameters ------------------------------------------------------- */

ofm_c3d_group *ofm_c3d_find_group(const ofm_c3d *c, const char *group);
ofm_c3d_param *ofm_c3d_find_param(const ofm_c3d *c, const char *group,
                                  const char *name);

/* Element i of a numeric parameter as double. Returns 0 on success, -1 when
 * the parameter is absent, not numeric or i is out of range. */
int ofm_c3d_param_number(const ofm_c3d *c, const char *group,
                         const char *name, size_t i, double *out);

/* String i of a char parameter (first dimension = string length), trimmed
 * of trailing blanks, copied into buf. Returns 0 on success, -1 if absent. */
int ofm_c3d_param_string(const ofm_c3d *c, const char *group,
                         const char *name, size_t i, char *buf, size_t size);
/* The same for a parameter already found (p may be NULL: -1). */
int ofm_c3d_param_string_of(const ofm_c3d_param *p, size_t i, char *buf,
                            size_t size);

/* Millimetres per unit of a POINT:UNITS string ("mm", "cm", "m", or the
 * words: "millimeters", "Metre" ...; case aside; blank = mm; leading
 * blanks ignored), or 0 for a unit we do not know. */
double ofm_units_mm(const char *units);
/* The same for c's POINT:UNITS (absent: mm, 1) into *mm: 0, or
 * OFM_EFORMAT naming the unit ("POINT:UNITS 'in' is not m, cm or mm";
 * *mm is then 0; err may be NULL). */
int ofm_c3d_point_mm(const ofm_c3d *c, double *mm, ofm_error *err);

/* Create or replace a parameter (group created when absent). data holds
 * count = product(dims) elements of the type (host order). */
int ofm_c3d_set_param(ofm_c3d *c, const char *group, const char *name,
                      const char *desc, ofm_c3d_type type, int ndim,
                      const int *dims, const void *data, ofm_error *err);
/* n float parameters of one element each (dimension [1], an empty
 * description) in group: what n calls of ofm_c3d_set_param would leave,
 * in the same order, with one pass over the group instead of n (a later
 * name of the list that equals an earlier one, case aside, gives that
 * one its value and spelling). On an error nothing is changed. */
int ofm_c3d_set_float_list(ofm_c3d *c, const char *group, size_t n,
                           const char *const *names, const float *values,
                           ofm_error *err);

/* Convenience setters. */
int ofm_c3d_set_float(ofm_c3d *c, const char *group, const char *name,
                      double value, ofm_error *err);
int ofm_c3d_set_strings(ofm_c3d *c, const char *group, const char *name,
                        size_t n, const char *const *strings, ofm_error *err);

int ofm_c3d_remove_param(ofm_c3d *c, const char *group, const char *name);

/* ---- point channels ---------------------------------------------------- */

/* Index of the point labelled `label` (exact, case-sensitive, trimmed), or
 * -1. */
long ofm_c3d_point_index(const ofm_c3d *c, const char *label);

/* Append a point channel, all samples invalid; returns its index or -1. */
long ofm_c3d_add_point(ofm_c3d *c, const char *label, const char *desc,
                       ofm_error *err);

/* Append n point channels at once (one re-layout of the samples instead of
 * n); descs may be NULL. Returns the index of the first or -1. */
long ofm_c3d_add_points(ofm_c3d *c, size_t n, const char *const *labels,
                        const char *const *descs, ofm_error *err);

/* Remove point channel p. */
int ofm_c3d_remove_point(ofm_c3d *c, size_t p);

/* ---- text views ---------------------------------------------------------- */

/* The summary `ofm c3d info` prints (name = the file's name as given):
 * shape, rates, labels, events, groups and the reader's warnings; json =
 * one JSON object instead of text. Strings from the file are escaped (text:
 * control characters as \xHH, see src/util/text.h; JSON: \u00XX). Returns
 * 0, or OFM_EIO when f has a write error. */
int ofm_c3d_describe(const ofm_c3d *c, const char *name, int json, FILE *f);

/* Wide CSV of the point samples: "frame", then <label>_X,<label>_Y,
 * <label>_Z per point in file order, one row per frame; invalid samples are
 * empty cells. Labels are escaped as in text output, "" becomes POINT<n>,
 * and repeats are made unique with _2, _3, ... (linear time). Returns 0,
 * OFM_ENOMEM, or OFM_EIO when f has a write error. */
int ofm_c3d_write_csv(const ofm_c3d *c, FILE *f);

#ifdef __cplusplus
}
#endif
#endif
