/*
 * model.h — the Oxford Foot Model: trials, static calibration,
 * dynamic processing and outputs.
 *
 * Owns: ofm_trial, ofm_calib and ofm_outputs and their arrays. Each is
 * allocated by the function that returns it and released by its _free().
 *
 * Conventions
 *  - Marker coordinates are double, millimetres, lab frame; NaN marks a
 *    missing sample. A missing input makes exactly the dependent outputs
 *    NaN in exactly those frames.
 *  - Side index: 0 = left (prefix "L"), 1 = right (prefix "R").
 *  - Angles in degrees, Vicon's sign conventions for v1.0.
 */
#ifndef OFM_MODEL_H
#define OFM_MODEL_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/quality.h"
#include "ofm/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- trial ------------------------------------------------------------- */

typedef struct ofm_trial {
    size_t nframes;
    long first_frame;       /* 1-based frame number of frame 0 */
    double rate;            /* Hz */
    size_t nmarkers;
    char **names;           /* label without subject prefix */
    double *xyz;            /* nmarkers * nframes * 3, mm, NaN = missing */
    char *source;           /* file name for messages, may be NULL */
} ofm_trial;

/* Marker trajectories of a C3D file in mm (POINT:UNITS m/mm/cm handled,
 * others an OFM_EFORMAT error naming source and parameter), invalid samples
 * (residual < 0) as NaN, subject prefixes removed (SUBJECTS:LABEL_PREFIXES
 * when one matches, else up to the last ':'). Of duplicate labels the first
 * is kept. Channels listed in POINT:ANGLES, FORCES, MOMENTS, POWERS,
 * SCALARS or REACTIONS (a processed file's outputs) are not markers and are
 * skipped; modeled markers are kept. */
int ofm_trial_from_c3d(const ofm_c3d *c, const char *source, ofm_trial **out,
                       ofm_error *err);

/* The same for frames [frame0, frame0 + n) of the file only (a block of a
 * long trial, see ofm_stream); the trial's first_frame is the block's. */
int ofm_trial_from_c3d_frames(const ofm_c3d *c, const char *source,
                              size_t frame0, size_t n, ofm_trial **out,
                              ofm_error *err);

/* Where the markers names[0..n) are in c, as ofm_trial_from_c3d() names a
 * file's markers (output channels skipped, subject prefix removed, the
 * first of duplicate labels): idx[i] = the C3D point index, or -1 when c
 * has no such marker; *mm = millimetres per POINT:UNITS unit (an unknown
 * unit is an OFM_EFORMAT error naming source). */
int ofm_c3d_marker_points(const ofm_c3d *c, const char *source,
                          const char *const *names, size_t n, long *idx,
                          double *mm, ofm_error *err);

/* The lab's vertical as the markers show it: per axis the median, over
 * the frames with both (at most 64, evenly spread over the trial), of the
 * pelvis (mean of LASI, RASI, LPSI, RPSI, SACR as present) minus the feet
 * (mean of LHEE, RHEE, LTOE, RTOE, LANK, RANK), named as
 * ofm_c3d_marker_points() names them, into d (mm); a median, so that a
 * few wild frames do not decide. 0, or -1 when no frame
 * has both (d NaN); an unknown POINT:UNITS is an OFM_EFORMAT error. */
int ofm_c3d_pelvis_over_feet(const ofm_c3d *c, const char *source, double d[3],
                             ofm_error *err);

/* The models' frames (the lab frame, Plug-in Gait's progression frame,
 * gravity, the floor) take the lab's Z as up, as Nexus sets a lab up.
 * OFM_OK when it is, or when the markers do not say; an OFM_EMODEL error
 * naming source and the lab's vertical when the pelvis stands 300 to
 * 3,000 mm above the feet along another axis (or below them along Z) and
 * not over 300 mm along +Z (beyond 3,000 mm the values are no person's and
 * the markers do not say): a lab with Y up, say, whose lab-referred angles (TIBA,
 * pelvis, foot progression) and kinetics would be wrong. */
int ofm_c3d_check_z_up(const ofm_c3d *c, const char *source, ofm_error *err);

/* The same for a trial's trajectories (its source names it in the
 * message): a trial read from a C3D gives the C3D's answer, bit for bit.
 * ofm_calibrate and ofm_process_dynamic call it. */
int ofm_trial_pelvis_over_feet(const ofm_trial *t, double d[3]);
int ofm_trial_check_z_up(const ofm_trial *t, ofm_error *err);

/* Turn c in place so that the lab's vertical the markers show (as
 * ofm_c3d_check_z_up finds it) is +Z: the rotation that makes it Z and
 * only permutes and negates axes (exact in float), applied to every point
 * but the channels POINT:ANGLES, FORCES, MOMENTS, POWERS, SCALARS and
 * REACTIONS list, and to FORCE_PLATFORM:CORNERS (ORIGIN and the plates'
 * channels are in the plate's own axes). *axis (0..2) and *sign: the
 * vertical found (2, +1: nothing turned). An OFM_EMODEL error when the
 * markers do not show it; OFM_EFORMAT when CORNERS is not float. */
int ofm_c3d_turn_z_up(ofm_c3d *c, const char *source, int *axis, int *sign,
                      ofm_error *err);

/* An empty trial; add markers with ofm_trial_add_marker(). */
ofm_trial *ofm_trial_new(size_t nframes, double rate, long first_frame);

/* Append a marker (all NaN); returns pointer to its nframes*3 array, valid
 * until the next append (the trial's array grows). NULL on a duplicate or
 * empty name, or out of memory. */
double *ofm_trial_add_marker(ofm_trial *t, const char *name, ofm_error *err);

/* Trajectory of a marker (nframes*3) or NULL when absent. */
const double *ofm_trial_marker(const ofm_trial *t, const char *name);

void ofm_trial_free(ofm_trial *t);

/* ---- subject values a walking trial needs ---------------------------- */

/* The subject values processing a walking trial needs (Plug-in Gait's
 * MarkerDiameter, L/RLegLength, L/RKneeWidth, L/RAnkleWidth, each a
 * positive length): 0 when all are set, else OFM_EMODEL naming the first
 * missing one and where to set it. ofm_run_static_c3d() checks the
 * calibration's settings with it. */
int ofm_settings_check_subject(const ofm_settings *s, ofm_error *err);

/* ---- calibration ------------------------------------------------------- */

/* A virtual marker fixed in a technical frame during the static trial. */
typedef struct ofm_local_point {
    char name[32];          /* Vicon's name without "%" and side: "D1M0" */
    int side;
    char segment[32];       /* technical frame: "Tibia", "Hindfoot", ... */
    double xyz[3];          /* local coordinates, mm */
} ofm_local_point;

/* Any other scalar the static trial fixes (static offsets, ...). */
typedef struct ofm_calib_value {
    char name[48];          /* e.g. "RStaticPlantFlex" */
    double value;
} ofm_calib_value;

typedef struct ofm_calib {
    ofm_version version;
    ofm_settings settings;       /* fully resolved values used */
    int side_present[2];
    double foot_length[2];       /* mm */
    size_t npoints;
    ofm_local_point *points;     /* malloc'd array, owned */
    size_t nvalues;
    ofm_calib_value *values;     /* malloc'd array, owned */
    char warning[512];           /* "" or one line: a foot was skipped, why */
    /* Plug-in Gait's calibration (ofm/pig.h: ofm_pig_calib_put/get), by
     * name, in its own units; written as `pig.NAME = value`. None (npig 0)
     * when Plug-in Gait did not run. */
    size_t npig;
    ofm_calib_value *pig;        /* malloc'd array, owned */
} ofm_calib;

/* Add or replace a local point / value (the arrays grow). */
int ofm_calib_set_point(ofm_calib *cal, int side, const char *name,
                        const char *segment, const double xyz[3],
                        ofm_error *err);
int ofm_calib_set_value(ofm_calib *cal, const char *name, double value,
                        ofm_error *err);
const ofm_local_point *ofm_calib_point(const ofm_calib *cal, int side,
                                       const char *name);
/* Returns 0 and sets *out when present, -1 otherwise. */
int ofm_calib_value_get(const ofm_calib *cal, const char *name, double *out);
/* The same for Plug-in Gait's values (ofm_calib.pig). */
int ofm_calib_set_pig(ofm_calib *cal, const char *name, double value,
                      ofm_error *err);
int ofm_calib_pig_get(const ofm_calib *cal, const char *name, double *out);
ofm_calib *ofm_calib_new(void);

int ofm_calibrate(const ofm_trial *stat, const ofm_settings *s,
                  ofm_calib **out, ofm_error *err);
int ofm_calib_write(const ofm_calib *cal, const char *path, ofm_error *err);
/* The text ofm_calib_write() writes, in memory: *text is malloc'd and
 * NUL-terminated (the caller frees it), *len (may be NULL) its length. */
int ofm_calib_format(const ofm_calib *cal, char **text, size_t *len, ofm_error *err);
int ofm_calib_read(const char *path, ofm_calib **out, ofm_error *err);
/* The same from memory (docs/calibration-file.md); name used in messages. */
int ofm_calib_parse(const char *text, size_t len, const char *name,
                    ofm_calib **out, ofm_error *err);
/* Store in / read from a C3D PROCESSING group as Vicon does (%RD1M0X ...). */
int ofm_calib_to_c3d(const ofm_calib *cal, ofm_c3d *c, ofm_error *err);
/* Read a calibration stored by ofm_calib_to_c3d() or by Vicon's OFM plug-in
 * (docs/calibration-file.md lists the parameters); source names the file in
 * messages. OFM_EMODEL when the file holds no calibration. */
int ofm_calib_from_c3d(const ofm_c3d *c, const char *source, ofm_calib **out,
                       ofm_error *err);
void ofm_calib_free(ofm_calib *cal);

/* ---- outputs ----------------------------------------------------------- */

typedef enum {
    OFM_OUT_ANGLE = 1,       /* POINT:ANGLES, degrees */
    OFM_OUT_SCALAR = 2,      /* POINT:SCALARS, value in Z (X, Y 0), as Vicon */
    OFM_OUT_MARKER = 3,      /* POINT:MODELED_MARKERS, mm */
    OFM_OUT_BONE = 4,        /* a point in no type group, mm: Plug-in Gait's
                                bones (PELO ...), as Vicon writes them */
    OFM_OUT_FORCE = 5,       /* POINT:FORCES, N/kg (FORCE_UNITS "N", as Vicon) */
    OFM_OUT_MOMENT = 6,      /* POINT:MOMENTS, N.mm/kg (MOMENT_UNITS "Nmm") */
    OFM_OUT_POWER = 7        /* POINT:POWERS, W/kg, value in Z (POWER_UNITS "W") */
} ofm_output_kind;

typedef struct ofm_channel {
    char name[32];           /* Vicon's label: "RHFTBA", "LArchHeightIndex" */
    ofm_output_kind kind;
    double *xyz;             /* nframes * 3, NaN = invalid */
} ofm_channel;

/* channels is a malloc'd array and every channels[i].xyz its own malloc'd
 * block; ofm_outputs_free() releases them all. Build one with
 * ofm_outputs_new() + ofm_outputs_add(). */
typedef struct ofm_outputs {
    size_t nframes;
    long first_frame;
    double rate;
    ofm_version version;
    size_t nchannels;
    ofm_channel *channels;
    char warning[512];       /* "" or one line: a foot was skipped, why */
    ofm_quality *quality;    /* the trial's data quality (ofm/quality.h),
                                owned; NULL for a stream's blocks and for
                                outputs built with ofm_outputs_new() */
} ofm_outputs;

/* An empty output set (no channels), NULL when out of memory. */
ofm_outputs *ofm_outputs_new(size_t nframes, double rate, long first_frame,
                             ofm_version version);
/* Append a channel, all NaN; returns its nframes*3 array (valid until
 * ofm_outputs_free; the channels array itself may move on the next add).
 * Names are at most 31 characters of [A-Za-z0-9_]; a duplicate is an error. */
double *ofm_outputs_add(ofm_outputs *o, const char *name, ofm_output_kind kind,
                        ofm_error *err);

/* Run the model on a walking trial. overrides may be NULL; its set fields
 * win over the calibration's settings where that is meaningful. */
int ofm_process_dynamic(const ofm_trial *dyn, const ofm_calib *cal,
                        const ofm_settings *overrides, ofm_outputs **out,
                        ofm_error *err);

const ofm_channel *ofm_outputs_find(const ofm_outputs *o, const char *name);

/* ---- long trials: processing in blocks of frames ------------------------ */

/* ofm_process_dynamic() holds the whole trial, its outputs and the model's
 * working arrays (about 7 KB per frame). An ofm_stream gives the same
 * outputs block by block, holding only one block's: a first pass over the
 * trial gathers what the model needs from the whole trial (REPLACE4's
 * averages, the walking direction), then each ofm_stream_next() processes
 * the next block. The outputs are bitwise those of ofm_process_dynamic()
 * on the whole trial, whatever the block size. With GapFill on, the stream
 * reads and fills the whole trial at open (the fill needs all of it).
 *
 * A reader supplies frames [frame0, frame0 + n) as a new n-frame trial the
 * stream frees, with the same markers in every call; it returns OFM_OK or
 * an error code with err set. */
typedef int (*ofm_trial_read_fn)(void *ctx, size_t frame0, size_t n,
                                 ofm_trial **block, ofm_error *err);

typedef struct ofm_stream ofm_stream;

/* A stream over a trial of nframes frames (rate Hz, first_frame 1-based)
 * read through read(ctx, ...), which must stay usable until
 * ofm_stream_close(), as must cal. block: frames per block (0: the whole
 * trial when it has at most 4,096 frames, else 1,024).
 * Runs the first pass; errors are those ofm_process_dynamic() gives. */
int ofm_stream_open(ofm_trial_read_fn read, void *ctx, size_t nframes,
                    double rate, long first_frame, const ofm_calib *cal,
                    const ofm_settings *overrides, size_t block,
                    ofm_stream **out, ofm_error *err);

/* The same over the marker trajectories of a C3D file (as
 * ofm_trial_from_c3d() reads them; source names the file in messages). c
 * must outlive the stream. */
int ofm_stream_open_c3d(const ofm_c3d *c, const char *source,
                        const ofm_calib *cal, const ofm_settings *overrides,
                        size_t block, ofm_stream **out, ofm_error *err);

/* The outputs of the next block (first_frame is the block's; the same
 * channels in every block), owned by the stream and valid until the next
 * call or ofm_stream_close(); *block is NULL after the last one. */
int ofm_stream_next(ofm_stream *s, const ofm_outputs **block, ofm_error *err);

/* "" or one line: a foot was skipped, why (as ofm_outputs.warning). */
const char *ofm_stream_warning(const ofm_stream *s);

/* The whole trial's data quality (ofm/quality.h), owned by the stream:
 * NULL until the last block has been given. */
const ofm_quality *ofm_stream_quality(const ofm_stream *s);

void ofm_stream_close(ofm_stream *s);


/* Add every channel to c as point channels with Vicon's groups (ANGLES,
 * SCALARS, MODELED_MARKERS, TYPE_GROUPS), replacing channels of the same
 * name. Frame i of o goes to C3D frame o->first_frame + i - c->first_frame
 * (o must lie within c); C3D frames o does not cover become invalid.
 * A sample is valid (residual 0, as Vicon writes) when x, y and z are all
 * finite, else invalid (0, 0, 0, residual -1). A scalar is written as Vicon
 * does, (0, 0, value): its value is taken from the component that holds it
 * (X as above, or Z as in Vicon's files: the one with the most finite
 * non-zero samples). Markers are converted from mm to POINT:UNITS. */
int ofm_outputs_to_c3d(const ofm_outputs *o, ofm_c3d *c, ofm_error *err);
/* The parameters ofm_outputs_to_c3d() sets for o's channels (POINT:ANGLES,
 * SCALARS, MODELED_MARKERS, their units, TYPE_GROUPS), without adding
 * channels or samples: for a file written with ofm_c3d_write_with() from a
 * stream's blocks. o may be any block (the names and kinds are what
 * count). */
int ofm_outputs_declare_c3d(const ofm_outputs *o, ofm_c3d *c, ofm_error *err);
/* Frames [i0, i0 + n) of every channel of o as C3D point samples, stored
 * as ofm_outputs_to_c3d() stores them: samples[(i * nchannels + ch) * 4]
 * = x, y, z, residual; mm = millimetres per POINT:UNITS unit (markers are
 * divided by it). */
void ofm_outputs_samples(const ofm_outputs *o, size_t i0, size_t n, double mm,
                         float *samples);

/* The whole walking-trial job (the OFM and Plug-in Gait in one pass,
 * written to C3D and CSV in blocks) is ofm/process.h's
 * ofm_process_c3d_files(). */

/* Wide CSV: frame, <name>_X, _Y, _Z ... ; empty cells for NaN. Bones
 * (OFM_OUT_BONE, Plug-in Gait's PELO ...) are in the C3D only. */
int ofm_outputs_write_csv(const ofm_outputs *o, const char *path,
                          ofm_error *err);
void ofm_outputs_free(ofm_outputs *o);

#ifdef __cplusplus
}
#endif
#endif
