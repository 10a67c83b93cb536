/*
 * pig.h — Vicon's Plug-in Gait lower body (src/pig/): subject values, the
 * static calibration, and the pelvis, hip, knee, ankle and foot-progression
 * angles and the segment "bones" of a static or walking trial, in Vicon's
 * names, units and signs (docs/model-pig.md).
 *
 * A model of its own beside the Oxford Foot Model: it reads the trial's
 * markers (ofm_trial, ofm/model.h) and its own values, and its outputs are
 * an ofm_outputs of its own. The OFM keeps its own Plug-in-Gait-like joint
 * centres (BodyBuilder's), which this does not change.
 *
 * Owns: the ofm_outputs and ofm_pig_stream it returns (freed by
 * ofm_outputs_free / ofm_pig_stream_close); everything else is caller
 * storage.
 *
 * Conventions: lengths in mm, stored angles (torsion, rotations, AnkleAbAdd,
 * static offsets) in radians in every struct here; output angles in degrees.
 * Side index 0 = left, 1 = right.
 */
#ifndef OFM_PIG_H
#define OFM_PIG_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/settings.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Where Plug-in Gait's marker diameter came from (the first that holds):
 * Vicon does not store the diameter its pipeline used, so it is a setting
 * of its own, not the OFM's MarkerDiameter (docs/model-pig.md). */
typedef enum {
    OFM_PIG_MD_SETTING = 1,    /* PiGMarkerDiameter: --pig-marker-diameter,
                                  --set, a settings or subject file */
    OFM_PIG_MD_PROCESSING_PIG, /* PROCESSING:PiGMarkerDiameter (openofm's) */
    OFM_PIG_MD_SEG,            /* SEG:MARKER_DIAMETER (Vicon Workstation) */
    OFM_PIG_MD_PROCESSING,     /* PROCESSING:MarkerDiameter */
    OFM_PIG_MD_DEFAULT         /* 14 mm, Plug-in Gait's default */
} ofm_pig_md_from;

/* One line naming a diameter source: "PROCESSING:MarkerDiameter". */
const char *ofm_pig_md_from_name(int from);

/* The subject values Plug-in Gait runs with, resolved. */
typedef struct ofm_pig_values {
    double marker_diameter;      /* mm */
    int marker_diameter_from;    /* ofm_pig_md_from */
    double inter_asis;           /* mm; 0 = from the static (mean LASI to
                                    mean RASI) or the trial */
    double leg_length[2];        /* mm */
    double knee_width[2];        /* mm */
    double ankle_width[2];       /* mm */
    double asis_troc[2];         /* mm; 0 = 0.1288 LegLength - 48.56 */
    double tibial_torsion[2];    /* rad */
    double thigh_rotation[2];    /* rad */
    double shank_rotation[2];    /* rad */
    double ankle_abadd[2];       /* rad */
    double static_plantflex[2];  /* rad */
    double static_rotoff[2];     /* rad */
    double sole_delta[2];        /* mm, flat-foot static only */
    int flat_foot[2];            /* 0/1, static only */
    double bodymass;             /* kg, NaN unset (kinetics only) */
    double height;               /* mm, NaN unset */
    /* which legs have values (LegLength, KneeWidth, AnkleWidth) */
    int side_values[2];
    /* a trial's own values (ofm_pig_values_resolve): per leg, bit 0
     * StaticPlantFlex, bit 1 StaticRotOff given nowhere (0 used: the foot
     * uncalibrated); always 0 in a calibration's values */
    unsigned offsets_absent[2];
} ofm_pig_values;

/* The values for trial c (may be NULL) with the caller's settings `over`
 * (may be NULL: subject file < settings files < flags) over c's PROCESSING
 * (in the unit c's software stores angles in: radians for Nexus, degrees
 * for Workstation). The marker diameter: over's PiGMarkerDiameter, else
 * c's PROCESSING:PiGMarkerDiameter, SEG:MARKER_DIAMETER,
 * PROCESSING:MarkerDiameter, else 14 mm. A leg's values are required only
 * for the legs `need` names (bit 0 left, bit 1 right); missing ones are an
 * OFM_EMODEL error naming the value and where it was looked for (source:
 * c's name). Absent angles and offsets are 0. */
int ofm_pig_values_resolve(const ofm_c3d *c, const char *source,
                           const ofm_settings *over, unsigned need,
                           ofm_pig_values *v, ofm_error *err);

/* Apply the set fields of over (may be NULL) to v: the command line's
 * values over a calibration's. */
void ofm_pig_values_override(ofm_pig_values *v, const ofm_settings *over);

/* The legs a trial's marker labels allow: bit 0 left, bit 1 right (THI,
 * KNE, TIB, ANK and TOE present), and *pelvis 1 when the pelvis markers
 * are there (LASI, RASI and SACR or LPSI + RPSI). */
unsigned ofm_pig_trial_legs(const ofm_trial *t, int *pelvis);

/* The same from a C3D file's labels (as ofm_trial_from_c3d() names its
 * markers); static_trial: a foot also needs HEE. */
unsigned ofm_pig_c3d_legs(const ofm_c3d *c, int static_trial, int *pelvis);

/* ---- static calibration ---------------------------------------------- */

typedef struct ofm_pig_calib {
    ofm_pig_values v;            /* as used: inter_asis and asis_troc
                                    filled in, the static offsets computed */
    int inter_asis_derived;      /* 1: from the static trial's markers */
    int asis_troc_derived[2];    /* 1: from the regression */
    int side_present[2];         /* the static offsets of that foot were
                                    computed (else left as given) */
    size_t nframes;              /* static frames the offsets averaged */
} ofm_pig_calib;

/* Calibrate on a static trial: InterAsisDistance when 0, the
 * AsisTrocanterDistance regression when 0, and per foot StaticPlantFlex
 * and StaticRotOff as Vicon computes them (the mean over every valid frame
 * of the corrected foot's angles in the uncorrected foot). OFM_EMODEL when
 * the pelvis or both legs cannot be built in any frame. */
int ofm_pig_calibrate(const ofm_trial *stat, const ofm_pig_values *v,
                      ofm_pig_calib *out, ofm_error *err);

/* A trial of c's Plug-in Gait markers only (LASI ... RTOE, as
 * ofm_trial_from_c3d() reads them): *out is the caller's
 * (ofm_trial_free). */
int ofm_pig_trial_from_c3d(const ofm_c3d *c, const char *source, ofm_trial **out,
                           ofm_error *err);

/* The same on a static trial's C3D samples (only PiG's markers are read;
 * source names c in messages). */
int ofm_pig_calibrate_c3d(const ofm_c3d *c, const char *source,
                          const ofm_pig_values *v, ofm_pig_calib *out,
                          ofm_error *err);

/* ofm_pig_calibrate_c3d in two steps, for a second thread that should not
 * allocate (a thread's first malloc gets a heap arena of its own, each of
 * whose fresh pages is a page fault): ofm_pig_cal_prepare makes, in the
 * calling thread, every buffer the calibration uses (*out is the
 * caller's: ofm_pig_cal_free); ofm_pig_cal_run then calibrates with them,
 * allocating nothing, with ofm_pig_calibrate_c3d's results and errors. c
 * is only read, and only by ofm_pig_cal_prepare (its samples of PiG's
 * markers are copied, 12 bytes a sample): c may be freed once it returns. */
typedef struct ofm_pig_cal_work ofm_pig_cal_work;
int ofm_pig_cal_prepare(const ofm_c3d *c, const char *source, ofm_pig_cal_work **out,
                        ofm_error *err);
int ofm_pig_cal_run(ofm_pig_cal_work *w, const ofm_pig_values *v, ofm_pig_calib *out,
                    ofm_error *err);
void ofm_pig_cal_free(ofm_pig_cal_work *w);

/* Store cal in / read it from an OFM calibration's Plug-in Gait values
 * (ofm_calib.pig, written as `pig.NAME = value`, docs/calibration-file.md).
 * ofm_pig_calib_get returns 0, or -1 when cal holds none. */
int ofm_pig_calib_put(const ofm_pig_calib *pc, ofm_calib *cal, ofm_error *err);
int ofm_pig_calib_get(const ofm_calib *cal, ofm_pig_calib *pc);

/* Write the values to c's PROCESSING group by Vicon's names (L/RStaticPlantFlex,
 * InterAsisDistance, L/RAsisTrocanterDistance, ...; angles in the unit c's
 * software uses), and PiGMarkerDiameter / PiGMarkerDiameterFrom, so that
 * the file says which diameter PiG used and where it came from. */
int ofm_pig_values_to_c3d(const ofm_pig_values *v, ofm_c3d *c, ofm_error *err);

/* The float PROCESSING parameters ofm_pig_values_to_c3d() writes (at most
 * OFM_PIG_NPROCESSING): their names (static storage) and values, angles in
 * degrees when `degrees` (a Workstation file), else radians. Returns how
 * many. */
#define OFM_PIG_NPROCESSING 32
size_t ofm_pig_processing(const ofm_pig_values *v, int degrees, const char **names,
                          float *values);

/* ---- outputs ----------------------------------------------------------- */

/* The channels (docs/model-pig.md, docs/outputs.md), Vicon's names:
 *   angles (deg): L/RPelvisAngles, L/RHipAngles, L/RKneeAngles,
 *     L/RAnkleAngles, L/RFootProgressAngles, L/RAbsAnkleAngle (x only)
 *   bones (mm, points in no type group, as Vicon writes them): PELO PELA
 *     PELL PELP, and per side FEO FEA FEL FEP, TIO TIA TIL TIP, FOO FOA FOL
 *     FOP, TOO TOA TOL TOP (LFEO = KJC, LFEP = HJC, LTIO = AJC ...).
 * A channel is made when the trial has the markers it needs; its samples
 * are invalid (NaN) exactly in the frames where one of them is missing. */

/* Plug-in Gait on a whole walking trial (static offsets from v), or on a
 * static trial (static_trial 1: the corrected foot from the heel, as
 * Vicon's static pipeline). OFM_EMODEL when no output can be made. */
int ofm_pig_process(const ofm_trial *t, const ofm_pig_values *v,
                    int static_trial, ofm_outputs **out, ofm_error *err);

/* The same in blocks (long trials): a first pass over the trial's pelvis
 * markers (the progression frame, SACR), then each call gives frames
 * [f0, f0 + n) (in order, any block sizes), bitwise what ofm_pig_process
 * gives for those frames. c must outlive the stream; source names it. */
typedef struct ofm_pig_stream ofm_pig_stream;
int ofm_pig_stream_open_c3d(const ofm_c3d *c, const char *source,
                            const ofm_pig_values *v, int static_trial,
                            ofm_pig_stream **out, ofm_error *err);
/* The outputs of frames [f0, f0 + n), owned by the stream and valid until
 * the next call. */
int ofm_pig_stream_block(ofm_pig_stream *s, size_t f0, size_t n,
                         const ofm_outputs **block, ofm_error *err);
/* Makes, in the calling thread, the memory that the next
 * ofm_pig_stream_block(s, f0, n) uses (its markers, segments and declared
 * outputs), so that a second thread running that call allocates nothing.
 * Optional: the call makes what was not reserved; same outputs either way. */
int ofm_pig_stream_reserve(ofm_pig_stream *s, size_t f0, size_t n, ofm_error *err);
/* The outputs a reserved block is given in (its channels declared, the
 * samples NaN until ofm_pig_stream_block fills them: that call then
 * returns this very pointer), or NULL when no block is reserved. */
const ofm_outputs *ofm_pig_stream_reserved(const ofm_pig_stream *s);
/* "travel" or "facing" (Vicon's progression rule that decided the lab
 * frame) and the lab x axis as a signed axis ("+X", "-Y"), or "" when none. */
const char *ofm_pig_stream_progression(const ofm_pig_stream *s);
void ofm_pig_stream_close(ofm_pig_stream *s);

/* ---- against a Vicon-processed reference (ofm validate, ofm compare) -- */

/* The angle channels a reference is compared on, without the side letter:
 * j = 0 .. OFM_PIG_NANGLES - 1 (PelvisAngles ... FootProgressAngles, then
 * AbsAnkleAngle, a scalar in x); "" outside. */
#define OFM_PIG_NANGLES 6
const char *ofm_pig_angle_name(int j);

/* The marker diameter the reference's own bones imply (mm): the mean over
 * both sides and every valid frame of 2|xFEO - xKNE| - KneeWidth and
 * 2|xTIO - xANK| - AnkleWidth (the chord function's joint centre
 * distance), widths from v. Returns the number of samples; 0 (and NaN)
 * when ref has no bones. */
size_t ofm_pig_reference_diameter(const ofm_c3d *ref, const ofm_pig_values *v,
                                  double *diameter);

/* The static offsets the reference's own foot bones imply (rad, [0] left,
 * [1] right): the corrected foot (xFOO -> xFOA, xFOL, xFOP) in the frame
 * of the uncorrected foot built from the reference's own AJC (xTIO),
 * proximal tibia y (xTIO -> xTIL) and TOE marker, averaged over the valid
 * frames: StaticPlantFlex about its y, then StaticRotOff about the new x
 * (- on the right), as PiG applies them. n[side] = frames used (0: NaN). */
void ofm_pig_reference_offsets(const ofm_c3d *ref, double plantflex[2],
                               double rotoff[2], size_t n[2]);

/* What a comparison's largest |difference| over PiG's angles (worst_deg)
 * says about the marker diameter v used, in one line into note (say which
 * diameter and where from; suggest --pig-marker-diameter):
 *   OFM_PIG_REF_AGREES    within OFM_PIG_FLOAT_LEVEL_DEG;
 *   OFM_PIG_REF_DIAMETER  more, and the reference's bones imply a diameter
 *                         more than OFM_PIG_DIAMETER_TOL_MM from v's: the
 *                         difference is the diameter's, not the model's;
 *   OFM_PIG_REF_DIFFERS   more, and the bones agree or are absent. */
#define OFM_PIG_FLOAT_LEVEL_DEG 1e-3
#define OFM_PIG_DIAMETER_TOL_MM 0.05
/*   OFM_PIG_REF_OFFSETS   more, the diameter agrees (or no bones give it),
 *                         and the reference's foot bones imply static
 *                         offsets more than OFM_PIG_OFFSET_TOL_RAD from v's
 *                         (ofm_pig_reference_offsets): the foot's rows
 *                         (AnkleAngles, FootProgressAngles, AbsAnkleAngle;
 *                         ofm_pig_angle_uses_foot) differ by the offsets;
 *                         the note names the values used and implied. */
#define OFM_PIG_OFFSET_TOL_RAD 1e-4
enum { OFM_PIG_REF_AGREES = 0, OFM_PIG_REF_DIAMETER, OFM_PIG_REF_DIFFERS,
       OFM_PIG_REF_OFFSETS };
/* 1 when angle channel j (ofm_pig_angle_name) depends on the foot. */
int ofm_pig_angle_uses_foot(int j);
int ofm_pig_reference_check(const ofm_c3d *ref, const ofm_pig_values *v,
                            double worst_deg, char *note, size_t size);

/* "PiG marker diameter 14 mm (default: ...)" for messages. */
void ofm_pig_describe(const ofm_pig_values *v, char *buf, size_t size);

#ifdef __cplusplus
}
#endif
#endif
