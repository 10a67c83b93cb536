/*
 * forceplate.h — force plates of a C3D trial: their geometry from the
 * FORCE_PLATFORM group, the ground reaction (force, moment, centre of
 * pressure, free moment) per analog sample and per point frame, contact
 * intervals, and which foot stands on which plates. Used by gait event
 * detection (src/gait/) and by the Plug-in Gait kinetics.
 *
 * Owns: an ofm_plates list and its plate array (ofm_plates_free() releases
 * it); arrays of contacts and stances returned by ofm_fp_contacts() and
 * ofm_fp_stances() (malloc'd, the caller frees them with free()). Nothing
 * here keeps a pointer to the ofm_c3d: every call that reads samples takes
 * it again, and it must be the trial the plates were read from.
 *
 * Units and frames
 *  - lengths mm, forces N, moments N mm (moment channels whose ANALOG:UNITS
 *    say N m are scaled by 1000), times s from the capture start: analog
 *    sample s of a trial whose first frame is F lies at
 *    (F - 1) / POINT:RATE + s / ANALOG:RATE, and point frame k (0-based
 *    index into the trial's frames) at (F - 1 + k) / POINT:RATE.
 *  - CORNERS and ORIGIN are in POINT:UNITS, as the markers are: a file in
 *    m or cm has them scaled to mm when read, and the markers the stance
 *    code reads too (point_mm). A type 1 plate's COP channels in m or cm
 *    (their ANALOG:UNITS) are scaled to mm.
 *  - analog values are the reader's: (raw - OFFSET) * SCALE * GEN_SCALE.
 *    spf = ANALOG:RATE / POINT:RATE samples per point frame; samples of
 *    frame k are k * spf .. k * spf + spf - 1.
 *  - plate axes from CORNERS (C3D order c1..c4): x = unit(c1 - c2),
 *    y = unit(c1 - c4), z = x cross y (for the usual corner order z points
 *    down, into the plate). The surface centre C is the corners' mean.
 *  - the channels are the reaction on the subject in plate axes (Fz < 0
 *    when loaded, with z down); lab values are R * (plate values), R the
 *    matrix whose columns are the plate axes in the lab.
 *  - ORIGIN (types 2, 4): the sensor origin relative to the surface centre
 *    in plate axes, below the surface. Vicon writes it with z > 0 (z axis
 *    down); writers that follow the other sign convention store z < 0: such
 *    a vector is negated, so origin[2] >= 0 always. Type 3 (Kistler, eight
 *    channels fx12 fx34 fy14 fy23 fz1 fz2 fz3 fz4): ORIGIN = (a, b, az0),
 *    the sensors at (+-a, +-b) and az0 the (negative) height of the surface
 *    above them. Type 1: channels Fx Fy Fz COPx COPy Tz, the COP on the
 *    surface relative to its centre. Type 4: six raw channels and
 *    CAL_MATRIX (6 x 6 per plate, column-major: value_i = sum_j
 *    cal[i + 6 j] raw_j), then as type 2.
 *  - COP on the surface: with M_c the moment about the surface centre in
 *    plate axes, p = (-M_cy / F_z, M_cx / F_z, 0) from C; COP_lab = C + R p;
 *    free moment T = M_cz - (p_x F_y - p_y F_x) about the plate normal.
 *  - the moment reported is about the surface centre, in lab axes:
 *    R (M_o + origin x F) for a moment M_o about the sensor origin.
 *
 * Per point frame, every value is made from the box average Vicon Nexus
 * uses: the mean of analog samples k spf - spf/2 .. k spf + spf/2 (integer
 * division; clipped to the trial's samples) of each channel, then the
 * formulas above.
 */
#ifndef OFM_FORCEPLATE_H
#define OFM_FORCEPLATE_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most plates read (FORCE_PLATFORM:USED beyond it: the first ones). */
#define OFM_FP_MAX_PLATES 32
/* Below this |F_z| (N) the centre of pressure is undefined (NAN). */
#define OFM_FP_COP_MIN_N 5.0

typedef struct ofm_plate {
    int usable;              /* 0: skipped (why says so); its number stays */
    char why[96];            /* "" or what made it unusable */
    int type;                /* FORCE_PLATFORM:TYPE, 1..4 */
    size_t nchan;            /* 6, or 8 for type 3 */
    size_t chan[8];          /* 0-based ANALOG channel of each plate channel */
    double cal[36];          /* type 4: CAL_MATRIX of this plate, column-major */
    double moment_scale;     /* 1, or 1000 when the moment channels are N m */
    double cop_scale;        /* type 1: 1, or mm per unit when the COP
                                channels' ANALOG:UNITS are m or cm */
    double corners[4][3];    /* lab, mm, in FORCE_PLATFORM:CORNERS order */
    double centre[3];        /* surface centre C, lab, mm */
    double axis[3][3];       /* axis[i]: plate axis i (x, y, z) in the lab */
    double origin[3];        /* types 2, 4: surface centre -> sensor origin,
                                plate axes, mm, origin[2] >= 0; type 3: the
                                vector to the sensors' plane (0, 0, -az0) */
    double kistler_a, kistler_b; /* type 3: sensor offsets a, b (mm) */
} ofm_plate;

typedef struct ofm_plates {
    size_t n;                /* FORCE_PLATFORM:USED (at most OFM_FP_MAX_PLATES) */
    ofm_plate *plate;        /* n plates, numbered 1..n in messages; owned */
    size_t nusable;          /* plates with usable = 1 */
    double point_rate;       /* POINT:RATE, Hz */
    double analog_rate;      /* point_rate * spf */
    size_t spf;              /* analog samples per point frame */
    size_t nframes;          /* point frames */
    size_t nsamples;         /* analog samples: nframes * spf */
    double t0;               /* time of frame 0 / sample 0: (first - 1) / rate */
    double point_mm;         /* mm per unit of the markers ofm_fp_stances()
                                reads: POINT:UNITS's (m 1000, cm 10, mm 1;
                                0 unknown: no plate usable). A caller that
                                gives it samples already in mm sets 1. */
} ofm_plates;

/* Read the plates of c. A trial without FORCE_PLATFORM, without analog
 * data or with USED = 0 gives n = 0 (no error); a plate whose TYPE,
 * CHANNEL, CORNERS or CAL_MATRIX is missing or out of range is kept with
 * usable = 0 and why set. Fails only when out of memory (*out is then
 * empty). *out is initialised here; free it with ofm_plates_free(). */
int ofm_plates_read(const ofm_c3d *c, ofm_plates *out, ofm_error *err);
void ofm_plates_free(ofm_plates *p);      /* and leaves it empty */

/* The ground reaction of one plate at one instant. */
typedef struct ofm_wrench {
    double force[3];         /* N, lab axes: the reaction on the subject */
    double moment[3];        /* N mm, lab axes, about the surface centre */
    double cop[3];           /* mm, lab, on the surface; NAN when |F_z| in
                                plate axes is below OFM_FP_COP_MIN_N */
    double free_moment;      /* N mm about the plate normal (plate z), at
                                the COP; NAN with the COP */
    double load;             /* N: -F_z in plate axes (> 0 when the subject
                                pushes on the plate, for the usual z down) */
} ofm_wrench;

/* The plate's raw channel values (before any formula) at analog sample s
 * into v[0..nchan-1]; non-finite samples read as 0. 0, or -1 when the
 * plate is unusable or s is out of range. */
int ofm_plate_channels(const ofm_c3d *c, const ofm_plate *pl, size_t s, double v[8]);

/* The same channels box-averaged for point frame k (see above). */
int ofm_plate_channels_frame(const ofm_c3d *c, const ofm_plates *ps, const ofm_plate *pl,
                             size_t k, double v[8]);

/* The wrench from channel values (as ofm_plate_channels gives them). */
void ofm_plate_wrench_of(const ofm_plate *pl, const double v[8], ofm_wrench *w);

/* The wrench at analog sample s, and for point frame k (box average). 0,
 * or -1 (w zeroed, cop NAN) when the plate is unusable or out of range. */
int ofm_plate_wrench_sample(const ofm_c3d *c, const ofm_plate *pl, size_t s, ofm_wrench *w);
int ofm_plate_wrench_frame(const ofm_c3d *c, const ofm_plates *ps, const ofm_plate *pl,
                           size_t k, ofm_wrench *w);

/* ---- contacts ------------------------------------------------------------ */

/* How a contact is found on one plate's load (the wrench's load less the
 * unloaded level: the median of the samples within 10 N of the lowest
 * tenth's edge; negated when the plate's loads are negative, its z up). */
typedef struct ofm_fp_contact_opts {
    double threshold_n;      /* loaded above this (default 20 N) */
    double release_n;        /* unloaded below this (default 20 N; <= threshold) */
    double min_gap_s;        /* unloaded spells shorter than this do not end
                                a contact (default 0.02 s) */
    double min_duration_s;   /* shorter contacts are dropped (default 0.1 s) */
    double min_peak_n;       /* contacts peaking lower are dropped (100 N) */
} ofm_fp_contact_opts;

void ofm_fp_contact_defaults(ofm_fp_contact_opts *o);

/* One loaded interval of one plate. */
typedef struct ofm_fp_contact {
    size_t plate;            /* 0-based index into ofm_plates */
    size_t s_on, s_off;      /* analog samples: first loaded, first unloaded
                                after it (nsamples when loaded to the end) */
    double t_on, t_off;      /* s: the threshold crossings, interpolated
                                between samples; NAN at a trial end */
    size_t f_on, f_off;      /* point frames of the box-averaged load: first
                                loaded, first unloaded after (nframes when
                                loaded to the end) */
    int starts_loaded;       /* loaded from the first sample: no true start */
    int ends_loaded;         /* loaded at the last sample: no true end */
    double peak_n;           /* highest load, N */
} ofm_fp_contact;

/* Contacts of every usable plate, in plate then time order, into *out
 * (malloc'd, caller frees; NULL when none); count in *n. opt may be NULL
 * (defaults). 0, or -1 when out of memory. */
int ofm_fp_contacts(const ofm_c3d *c, const ofm_plates *ps, const ofm_fp_contact_opts *opt,
                    ofm_fp_contact **out, size_t *n, ofm_error *err);

/* ---- feet on plates --------------------------------------------------------- */

#define OFM_FP_FOOT_MARKERS 8

/* One foot's markers (point indices of c, -1 for none): the heel-most and
 * toe-most markers of the sole (heel: HEE, else the ankle; toe: TOE, MT2,
 * ...), and any others of the foot (ankle, MT5, ...). */
typedef struct ofm_fp_foot {
    long heel, toe;
    long other[OFM_FP_FOOT_MARKERS];
    size_t nother;
} ofm_fp_foot;

/* One foot's stance on one plate, or on adjacent plates judged together. */
typedef struct ofm_fp_stance {
    int side;                /* 0 left, 1 right */
    unsigned plates;         /* bit p set: plate p (0-based) */
    size_t s_on, s_off, f_on, f_off;   /* as in ofm_fp_contact, of the */
    double t_on, t_off;                /* plates' summed load */
    int starts_loaded, ends_loaded;
    int clean;               /* 1: the foot alone, wholly on these plates
                                through the contact: its events are the
                                plates'; 0: see why */
    char why[96];            /* "" when clean, else the reason */
    int strike_clean;        /* 1: the load's start is the foot's strike:
                                clean, or the sole wholly on these plates
                                as it lands, the other foot off them then
                                (the foot leaves the outline later: its
                                foot off is not the plates') */
} ofm_fp_stance;

/* Which foot stands on the plates in each contact (docs/gait.md): the foot
 * whose markers are low and nearly still over the plate during the
 * contact, with the centre of pressure inside its footprint; contacts of
 * one foot on adjacent plates at the same time are judged together (their
 * summed load); the stance is clean when no marker of the other foot
 * stands on those plates during it and the foot's sole (heel marker, toe
 * marker and a point 30 mm beyond the toe along the foot) lies inside the
 * plates' outlines (10 mm tolerance) through it. Contacts no foot can be
 * given (no foot's markers over the plate, or the centre of pressure under
 * neither foot) are left out. Heights and outlines are the floor's: up is
 * the lab axis nearest to the plates' normals, towards the side of the
 * plates the feet's markers are on, so a lab with Y up is judged as one
 * with Z up. Stances in time order
 * into *out (malloc'd, caller frees); count in *n. 0, or -1 when out of
 * memory. */
int ofm_fp_stances(const ofm_c3d *c, const ofm_plates *ps, const ofm_fp_contact *ct,
                   size_t nct, const ofm_fp_foot feet[2], ofm_fp_stance **out, size_t *n,
                   ofm_error *err);

/* ---- a user's assignment ----------------------------------------------------- */

/* Parse "L=1,R=2+4" (case-insensitive; plates 1-based as in FORCE_PLATFORM;
 * spaces allowed; "L=" or "L=-" for none; a side may be left out) into bit
 * masks mask[0] (left) and mask[1] (right), bit p for plate p + 1. A plate
 * given to both feet, a number outside 1..nplates (nplates 0: up to
 * OFM_FP_MAX_PLATES) or any other text is refused (OFM_EUSAGE, the message
 * quotes the text). */
int ofm_fp_assignment_parse(const char *text, size_t nplates, unsigned mask[2],
                            ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
