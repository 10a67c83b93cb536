/*
 * settings.h — subject values and options, and the readers of the files a
 * lab keeps them in: a C3D's PROCESSING group, openOFM's settings.yml,
 * Vicon's .mp subject file (src/subject/).
 *
 * Owns: nothing beyond the caller's ofm_settings (plain values, no
 * allocation).
 *
 * Conventions: lengths in mm; the static offsets in radians as Vicon
 * stores them; side index 0 = left ("L"), 1 = right ("R").
 */
#ifndef OFM_SETTINGS_H
#define OFM_SETTINGS_H

#include <stddef.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { OFM_LEFT = 0, OFM_RIGHT = 1 };

typedef enum { OFM_V1_0 = 10, OFM_V1_1 = 11 } ofm_version;

/* Whether Plug-in Gait's lower body runs beside the OFM (setting "PiG",
 * --pig): auto = when the trial has its markers and subject values, off =
 * never (the OFM alone, as before PiG existed), on = always (missing
 * markers or values are errors), only = PiG without the OFM. */
typedef enum {
    OFM_PIG_OFF = 0, OFM_PIG_ON = 1, OFM_PIG_ONLY = 2, OFM_PIG_AUTO = 3
} ofm_pig_mode;
/* "auto", "off", "on", "only" (any case; a boolean true/yes/1 is on,
 * false/no/0 off) -> the mode, else -1. */
int ofm_pig_mode_parse(const char *s);
const char *ofm_pig_mode_name(int mode);
/* The Vicon OFM plug-in whose rules v1.0 follows (docs/model-v1.0.md,
 * "Vicon's plug-in versions"): auto = from the files' parameters. */
typedef enum {
    OFM_PLUGIN_AUTO = 0,
    OFM_PLUGIN_LEGACY = 1,   /* the older one (Nexus 2.2.3's archives) */
    OFM_PLUGIN_2020 = 2020   /* 2footandlegs_Mar20 */
} ofm_plugin;

/* Whether Plug-in Gait's kinetics run (setting "Kinetics", --kinetics):
 * auto (unset) = when Plug-in Gait runs, the trial has force plates and
 * Bodymass is known; on = always (what is missing is an error); off =
 * never. */
typedef enum {
    OFM_KINETICS_OFF = 0, OFM_KINETICS_ON = 1, OFM_KINETICS_AUTO = 2
} ofm_kinetics_mode;
/* "auto", "off", "on" (any case; true/yes/1 on, false/no/0 off) -> the
 * mode, else -1. */
int ofm_kinetics_mode_parse(const char *s);
const char *ofm_kinetics_mode_name(int mode);

/* ---- settings: subject values and options ------------------------------ */

/* A lab's name for a marker: the trial's label `label` is read as the
 * marker `name` the models and the event detector know (settings.yml
 * `markers:` section, docs/settings.md). */
#define OFM_MARKER_MAP_MAX 32
typedef struct ofm_marker_alias {
    char name[32];           /* as openofm names it: "LTOE" */
    char label[64];          /* as the trial labels it: "L.TO" */
} ofm_marker_alias;

enum {
    OFM_GAP_FILL_NONE = 0,
    OFM_GAP_FILL_AUTO = 1,   /* "auto", true, 1 */
    OFM_GAP_FILL_RIGID = 2   /* "rigid", 2 */
};

/* Every field may be unset: NaN for numbers, -1 for flags. Sources are merged
 * with ofm_settings_merge() in the order C3D PROCESSING < settings file <
 * command line. */
typedef struct ofm_settings {
    /* subject values (names as in C3D PROCESSING) */
    double marker_diameter;          /* MarkerDiameter, mm */
    double inter_asis_distance;      /* InterAsisDistance, mm */
    double leg_length[2];            /* L/RLegLength, mm */
    double asis_troch_distance[2];   /* L/RAsisTrocDist, mm */
    double knee_width[2];            /* L/RKneeWidth, mm */
    double ankle_width[2];           /* L/RAnkleWidth, mm */
    double thigh_rotation[2];        /* L/RThighRotation, deg */
    double shank_rotation[2];        /* L/RShankRotation, deg */
    double tibial_torsion[2];        /* L/RTibialTorsion, deg */
    double static_plantflex[2];      /* L/RStaticPlantFlex, rad (as Vicon stores it) */
    double static_rotoff[2];         /* L/RStaticRotOff, rad (as Vicon stores it) */
    double xray_offset[2];           /* L/RXRayOffset, deg */
    /* options */
    int hindfoot_flat[2];            /* L/RHindFootFlat */
    int use_floor_ff[2];             /* L/RUseFloorFF */
    int travel_direction_x;          /* TravelDirectionX */
    ofm_version version;             /* 0 = unset (v1.0 default) */
    /* v1.1 changes applied one at a time on v1.0 (-1 unset = version's) */
    int replace4;                    /* 1 = REPLACE4 smoothing/gap fill */
    int single_tibia;                /* 1 = v1.1 single tibia segment */
    int new_hindfoot_flat;           /* 1 = v1.1 HFPlantar definition */
    int new_hallux;                  /* 1 = v1.1 hallux definition */
    /* GapFill (not a Vicon option): how marker gaps are filled before the
     * model (src/model/gapfill.h, docs/robustness.md). OFM_GAP_FILL_NONE:
     * not at all (BodyBuilder behaviour: REPLACE4 in v1.0, NaN in v1.1);
     * AUTO: the trial filler, from the rest of the trial, gaps it cannot
     * fill well left missing; RIGID: the older rigid fit of the cluster's
     * shape to its >= 3 visible markers. -1 unset: v1.0 NONE, v1.1 AUTO. */
    int gap_fill;
    /* Plug-in Gait (src/pig/, docs/model-pig.md): values only it uses */
    int pig_mode;                    /* PiG: ofm_pig_mode, -1 unset (auto) */
    double pig_marker_diameter;      /* PiGMarkerDiameter, mm: PiG's own */
    double ankle_abadd[2];           /* L/RAnkleAbAdd (angle, see below) */
    double sole_delta[2];            /* L/RSoleDelta, mm (flat-foot static) */
    int flat_foot[2];                /* L/RFlatFoot (static trial) */
    double bodymass;                 /* Bodymass, kg (kinetics) */
    double height;                   /* Height, mm */
    /* The unit of each stored angle value (L/R ThighRotation,
     * ShankRotation, TibialTorsion, StaticPlantFlex, StaticRotOff,
     * AnkleAbAdd): a bit set = degrees, clear = radians. Vicon Nexus
     * stores them in radians, Workstation and its .mp files in degrees;
     * a settings file and the command line in the unit docs/settings.md
     * gives. Set by every reader, carried by ofm_settings_merge; read the
     * values in radians with ofm_settings_angle_rad(). The OFM itself
     * reads the fields as before (rotations degrees, offsets radians). */
    unsigned angle_deg;
    /* markers: the trial's labels renamed when a trial is read
     * (ofm_markers_apply); nmarkers entries of markers[] in use */
    size_t nmarkers;
    ofm_marker_alias markers[OFM_MARKER_MAP_MAX];
    /* Plugin (-1 unset = auto, or an ofm_plugin) and ViconReruns (-1
     * unset = 1, 0 = auto: the count found in the trial's HE1, or K =
     * 1..OFM_VICON_RERUNS_MAX): how many times the older plug-in's pipeline
     * ran on the trial, each run smoothing the heel once more (a Vicon
     * defect reproduced only to match an archive; docs/model-v1.0.md). */
    int plugin;
    int vicon_reruns;
    /* Plug-in Gait kinetics (docs/kinetics.md): Kinetics, --kinetics
     * (ofm_kinetics_mode, -1 unset = auto) and ForcePlates, --plates: the
     * plates of each foot as "L=1,R=2+4" ("" unset = the automatic
     * assignment); checked against the trial's plates when it runs. Not
     * kept by a calibration. */
    int kinetics_mode;
    char force_plates[64];
} ofm_settings;

#define OFM_VICON_RERUNS_MAX 8

void ofm_settings_init(ofm_settings *s);                 /* all unset */
/* Sets the fields found in PROCESSING (case-insensitive names; Vicon's
 * L/RAsisTrocanterDistance is accepted for L/RAsisTrocDist; flags stored as
 * floats, non-zero = 1). Returns the number of values found. */
int ofm_settings_from_c3d(const ofm_c3d *c, ofm_settings *s);
/* Fields the settings.yml file sets overwrite those of s (docs/settings.md);
 * on error s is unchanged and err names file:line. */
int ofm_settings_load(const char *path, ofm_settings *s, ofm_error *err);
/* The same from memory; name is used in messages ("name:line: ..."). */
int ofm_settings_parse(const char *text, size_t len, const char *name,
                       ofm_settings *s, ofm_error *err);
/* The same, listing in note (note_size bytes; "" when none) the names
 * accepted but not used by the model (Bodymass, Height, ...), for the
 * caller to report once. */
int ofm_settings_load_noted(const char *path, ofm_settings *s, char *note,
                            size_t note_size, ofm_error *err);
int ofm_settings_parse_noted(const char *text, size_t len, const char *name,
                             ofm_settings *s, char *note, size_t note_size,
                             ofm_error *err);
void ofm_settings_merge(ofm_settings *dst, const ofm_settings *src);
/* A Vicon subject file (.mp): `$Name = value` lines, `{* comments *}`,
 * vectors in braces (src/subject/subject_mp.c). Values by their PROCESSING
 * names overwrite those of s; names the model does not use (Bodymass,
 * Height, ...) and static offsets too large to be radians are described in
 * note (note_size bytes, "" when none) for the caller to report once. On
 * error s is unchanged and err names file:line. */
int ofm_settings_load_mp(const char *path, ofm_settings *s, char *note,
                         size_t note_size, ofm_error *err);
int ofm_settings_parse_mp(const char *text, size_t len, const char *name,
                          ofm_settings *s, char *note, size_t note_size,
                          ofm_error *err);
/* Vicon's XML subject file (.vsk, Nexus; src/subject/subject_vsk.c): the
 * <StaticParameter NAME="..." VALUE="..."/> elements, a Left / Right
 * prefix read as L / R (LeftLegLength = LLegLength), angles in radians
 * (Nexus'), a parameter without VALUE as 0 (not entered; 0 = derive for
 * InterAsisDistance and AsisTrocanterDistance); PRIOR and EXPRESSION
 * ignored. Names the model does not use are listed in note (as for .mp).
 * A file without a <KinematicModel> element, a tag not closed or a value
 * that is not a number is an OFM_EFORMAT error naming file:line; s is
 * then unchanged. */
int ofm_settings_load_vsk(const char *path, ofm_settings *s, char *note,
                          size_t note_size, ofm_error *err);
int ofm_settings_parse_vsk(const char *text, size_t len, const char *name,
                           ofm_settings *s, char *note, size_t note_size,
                           ofm_error *err);
/* A subject file of either kind: .vsk when its first character is '<',
 * else .mp (--subject FILE). */
int ofm_settings_load_subject(const char *path, ofm_settings *s, char *note,
                              size_t note_size, ofm_error *err);
int ofm_settings_parse_subject(const char *text, size_t len, const char *name,
                               ofm_settings *s, char *note, size_t note_size,
                               ofm_error *err);
/* Set one value by its PROCESSING name ("RHindFootFlat", "MarkerDiameter");
 * used for command-line overrides. Also "version" (1.0/1.1) and "Replace4",
 * "SingleTibia", "NewHindFootFlat", "NewHallux", "Plugin" (2020, legacy or
 * 1, auto or 0), "ViconReruns" (1..8, auto or 0). Flags take
 * true/false/yes/no/on/off/1/0; "" / "null" / "none" / "~" unset the field. */
int ofm_settings_set(ofm_settings *s, const char *name, const char *value,
                     ofm_error *err);
/* Both sides of a two-sided flag: pair "HindFootFlat" sets LHindFootFlat
 * and RHindFootFlat, "UseFloorFF" LUseFloorFF and RUseFloorFF, from value
 * "L" or "left", "R" or "right", "both" or "none", any case (the command
 * line's --hindfoot-flat and --use-floor-ff, the MEX's 'HindFootFlat' and
 * 'UseFloorFF'). Anything else: OFM_EUSAGE "WHAT: 'VALUE' is not L, R, both
 * or none" (what: the option as the caller spells it; NULL: pair), and s is
 * unchanged. */
int ofm_settings_set_sides(ofm_settings *s, const char *pair, const char *value,
                           const char *what, ofm_error *err);
/* Index i of the name (case-insensitive; Vicon's aliases give their
 * value's index) for ofm_settings_name(i), or -1 when it is none. */
long ofm_settings_index(const char *name);
/* The first value of s that no subject can have: a length (MarkerDiameter,
 * InterAsisDistance, L/RLegLength, L/RKneeWidth, L/RAnkleWidth) not more
 * than 0 or more than 5000 mm (a unit slip; InterAsisDistance may be 0,
 * which means measured, as unset). Its name, with the value in
 * *value (may be NULL); NULL when every set value is possible. The rule
 * of the file readers (a .mp or settings.yml value names its line) and of
 * the model (ofm_check_lengths). */
const char *ofm_settings_impossible(const ofm_settings *s, double *value);
/* The same for the angles (L/RTibialTorsion, ThighRotation, ShankRotation,
 * StaticPlantFlex, StaticRotOff, AnkleAbAdd ...): a value beyond +-360 in
 * the unit it was given in, degrees or radians, is no subject's (a
 * damaged or mistyped value would move an output angle by that much). */
const char *ofm_settings_impossible_angle(const ofm_settings *s, double *value);
/* Every rule at once: the lengths, the angles, and Plug-in Gait's and the
 * kinetics' own values (L/RAsisTrocanterDistance -5000 to 5000 mm,
 * L/RSoleDelta -500 to 500 mm, PiGMarkerDiameter 0 to 100 mm, Bodymass 0.1
 * to 1000 kg, Height 0 to 3000 mm; 0 where it means none or the default
 * rule). The first impossible set value's name, *value (may be NULL) and
 * *what it must be (may be NULL: "a body mass in kg (...)"); NULL when all
 * are possible. The rule of the subject-file readers (settings.yml, .mp,
 * .vsk: an impossible value names its line) and of the values a caller
 * gives Plug-in Gait (refused whenever it may run: --pig on, only, auto). */
const char *ofm_settings_impossible_value(const ofm_settings *s, double *value,
                                          const char **what);
/* The same for what Plug-in Gait's geometry uses beyond the lengths it
 * checks itself: the angles, L/RAsisTrocanterDistance, L/RSoleDelta and
 * PiGMarkerDiameter (not Bodymass or Height). */
const char *ofm_settings_impossible_pig(const ofm_settings *s, double *value,
                                        const char **what);
/* The body masses kinetics take (kg): Bodymass outside is no subject's. */
#define OFM_BODYMASS_MIN_KG 0.1
#define OFM_BODYMASS_MAX_KG 1000.0
/* Every name ofm_settings_set() accepts, i = 0, 1, ...; NULL past the end. */
const char *ofm_settings_name(size_t i);
/* A set field as a number (flags 0/1, version 1.0/1.1): 0 and *out when
 * set, -1 when unset or the name is unknown. */
int ofm_settings_get(const ofm_settings *s, const char *name, double *out);
/* An angle value (by PROCESSING name, e.g. "LTibialTorsion") in radians,
 * whatever unit it came in: 0 and *rad when set, -1 when unset or not such
 * an angle. */
int ofm_settings_angle_rad(const ofm_settings *s, const char *name, double *rad);
/* 1 when that angle value is held in degrees, 0 radians, -1 not such an
 * angle. */
int ofm_settings_angle_in_degrees(const ofm_settings *s, const char *name);
/* Say that the angle value `name` of s is in degrees (1) or radians (0),
 * for a reader whose file has its own unit (.mp: degrees; .vsk: radians).
 * -1 when name is not such an angle. */
int ofm_settings_set_angle_unit(ofm_settings *s, const char *name, int degrees);
/* 1 when c's stored angle parameters are in degrees (written by Vicon
 * Workstation: MANUFACTURER:SOFTWARE says so, or a SEG group and no
 * MANUFACTURER group), 0 for radians (Nexus and the rest). */
int ofm_c3d_angles_in_degrees(const ofm_c3d *c);

/* The known name closest to a misspelt one, or NULL. */
const char *ofm_settings_suggest(const char *name);

/* ---- markers: a lab's marker names -------------------------------------- */

/* Read the trial's marker `label` as `name` (replacing an earlier entry for
 * name). OFM_EUSAGE for an empty or too long name or label, a label given
 * to a second name, or more than OFM_MARKER_MAP_MAX entries; s unchanged. */
int ofm_settings_map_marker(ofm_settings *s, const char *name, const char *label,
                            ofm_error *err);
/* Rename c's markers as s->markers says: the point labelled `label` (a
 * subject prefix "Matt:" and case aside) gets the label `name` (the prefix
 * kept); a point that already had that name becomes "<name>_orig". Labels
 * the trial does not have are listed in note (note_size bytes; "" when
 * none; note may be NULL): not an error, one settings file serves many
 * trials. Returns the number of markers renamed, or -OFM_ENOMEM. */
int ofm_markers_apply(const ofm_settings *s, ofm_c3d *c, char *note, size_t note_size);
/* ofm_c3d_read() of a trial, then ofm_markers_apply() with s (may be NULL);
 * the unknown labels are appended to note as for ofm_markers_apply. */
int ofm_trial_c3d_read(const char *path, const ofm_settings *s, ofm_c3d **out, char *note,
                       size_t note_size, ofm_error *err);

#ifdef __cplusplus
}
#endif
#endif
