/*
 * settings.c — subject values and processing options (see ofm/settings.h).
 *
 * One table lists every value by its C3D PROCESSING name, its kind and its
 * place in ofm_settings; reading a C3D, a settings file or a command-line
 * override all go through it, so the three sources cannot disagree on names.
 */
#include "ofm/settings.h"

#include "c3d/c3d_file.h"
#include "ofm/forceplate.h"
#include "subject/subject_priv.h"
#include "subject/yaml_lite.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>

/* K_PLUGIN and K_RERUNS are ints like flags (-1 unset), with their own
 * values (settings.h); K_GAPFILL too (a method, settings.h); K_PIGMODE and
 * K_KINMODE too (ofm_pig_mode, ofm_kinetics_mode); K_PLATES is the text of
 * ForcePlates */
typedef enum {
    K_NUM, K_FLAG, K_VERSION, K_PLUGIN, K_RERUNS, K_GAPFILL, K_PIGMODE, K_KINMODE, K_PLATES
} kind;

typedef struct entry {
    const char *name;   /* PROCESSING name, as Vicon spells it */
    const char *alias;  /* another accepted spelling, or NULL */
    kind k;
    size_t off;         /* offset of the double / int in ofm_settings */
    int vicon;          /* 1 = read from C3D PROCESSING */
    int subject;        /* 1 = a subject value (subject_params:) */
    /* an angle whose unit depends on the file it came from: 1 + its bit
     * in ofm_settings.angle_deg (0: not such an angle); text_deg: its unit
     * in a settings file and on the command line is degrees (else
     * radians), docs/settings.md */
    int ang, text_deg;
} entry;

#define NUM(f, i) (offsetof(ofm_settings, f) + (i) * sizeof(double))
#define FLG(f, i) (offsetof(ofm_settings, f) + (i) * sizeof(int))

static const entry table[] = {
    {"MarkerDiameter", NULL, K_NUM, NUM(marker_diameter, 0), 1, 1, 0, 0},
    {"InterAsisDistance", NULL, K_NUM, NUM(inter_asis_distance, 0), 1, 1, 0, 0},
    {"LLegLength", NULL, K_NUM, NUM(leg_length, 0), 1, 1, 0, 0},
    {"RLegLength", NULL, K_NUM, NUM(leg_length, 1), 1, 1, 0, 0},
    {"LAsisTrocDist", "LAsisTrocanterDistance", K_NUM, NUM(asis_troch_distance, 0), 1, 1, 0, 0},
    {"RAsisTrocDist", "RAsisTrocanterDistance", K_NUM, NUM(asis_troch_distance, 1), 1, 1, 0, 0},
    {"LKneeWidth", NULL, K_NUM, NUM(knee_width, 0), 1, 1, 0, 0},
    {"RKneeWidth", NULL, K_NUM, NUM(knee_width, 1), 1, 1, 0, 0},
    {"LAnkleWidth", NULL, K_NUM, NUM(ankle_width, 0), 1, 1, 0, 0},
    {"RAnkleWidth", NULL, K_NUM, NUM(ankle_width, 1), 1, 1, 0, 0},
    {"LThighRotation", NULL, K_NUM, NUM(thigh_rotation, 0), 1, 1, 1, 1},
    {"RThighRotation", NULL, K_NUM, NUM(thigh_rotation, 1), 1, 1, 2, 1},
    {"LShankRotation", NULL, K_NUM, NUM(shank_rotation, 0), 1, 1, 3, 1},
    {"RShankRotation", NULL, K_NUM, NUM(shank_rotation, 1), 1, 1, 4, 1},
    {"LTibialTorsion", NULL, K_NUM, NUM(tibial_torsion, 0), 1, 1, 5, 1},
    {"RTibialTorsion", NULL, K_NUM, NUM(tibial_torsion, 1), 1, 1, 6, 1},
    {"LStaticPlantFlex", NULL, K_NUM, NUM(static_plantflex, 0), 1, 1, 7, 0},
    {"RStaticPlantFlex", NULL, K_NUM, NUM(static_plantflex, 1), 1, 1, 8, 0},
    {"LStaticRotOff", NULL, K_NUM, NUM(static_rotoff, 0), 1, 1, 9, 0},
    {"RStaticRotOff", NULL, K_NUM, NUM(static_rotoff, 1), 1, 1, 10, 0},
    {"LXRayOffset", NULL, K_NUM, NUM(xray_offset, 0), 1, 1, 0, 0},
    {"RXRayOffset", NULL, K_NUM, NUM(xray_offset, 1), 1, 1, 0, 0},
    {"LHindFootFlat", NULL, K_FLAG, FLG(hindfoot_flat, 0), 1, 0, 0, 0},
    {"RHindFootFlat", NULL, K_FLAG, FLG(hindfoot_flat, 1), 1, 0, 0, 0},
    {"LUseFloorFF", NULL, K_FLAG, FLG(use_floor_ff, 0), 1, 0, 0, 0},
    {"RUseFloorFF", NULL, K_FLAG, FLG(use_floor_ff, 1), 1, 0, 0, 0},
    {"TravelDirectionX", NULL, K_FLAG, FLG(travel_direction_x, 0), 1, 0, 0, 0},
    {"version", NULL, K_VERSION, offsetof(ofm_settings, version), 0, 0, 0, 0},
    {"Replace4", NULL, K_FLAG, FLG(replace4, 0), 0, 0, 0, 0},
    {"SingleTibia", NULL, K_FLAG, FLG(single_tibia, 0), 0, 0, 0, 0},
    {"NewHindFootFlat", NULL, K_FLAG, FLG(new_hindfoot_flat, 0), 0, 0, 0, 0},
    {"NewHallux", NULL, K_FLAG, FLG(new_hallux, 0), 0, 0, 0, 0},
    {"GapFill", NULL, K_GAPFILL, FLG(gap_fill, 0), 0, 0, 0, 0},
    {"Plugin", NULL, K_PLUGIN, FLG(plugin, 0), 0, 0, 0, 0},
    {"ViconReruns", NULL, K_RERUNS, FLG(vicon_reruns, 0), 0, 0, 0, 0},
    /* Plug-in Gait's own (src/pig/, docs/model-pig.md); the OFM's
     * calibration does not keep them (ofm_resolve_settings unsets them) */
    {"PiG", NULL, K_PIGMODE, FLG(pig_mode, 0), 0, 0, 0, 0},
    {"PiGMarkerDiameter", NULL, K_NUM, NUM(pig_marker_diameter, 0), 1, 1, 0, 0},
    {"LAnkleAbAdd", NULL, K_NUM, NUM(ankle_abadd, 0), 1, 1, 11, 1},
    {"RAnkleAbAdd", NULL, K_NUM, NUM(ankle_abadd, 1), 1, 1, 12, 1},
    {"LSoleDelta", NULL, K_NUM, NUM(sole_delta, 0), 1, 1, 0, 0},
    {"RSoleDelta", NULL, K_NUM, NUM(sole_delta, 1), 1, 1, 0, 0},
    {"LFlatFoot", NULL, K_FLAG, FLG(flat_foot, 0), 1, 0, 0, 0},
    {"RFlatFoot", NULL, K_FLAG, FLG(flat_foot, 1), 1, 0, 0, 0},
    {"Bodymass", NULL, K_NUM, NUM(bodymass, 0), 1, 1, 0, 0},
    {"Height", NULL, K_NUM, NUM(height, 0), 1, 1, 0, 0},
    /* kinetics (docs/kinetics.md); per trial, not kept by a calibration */
    {"Kinetics", NULL, K_KINMODE, FLG(kinetics_mode, 0), 0, 0, 0, 0},
    {"ForcePlates", NULL, K_PLATES, offsetof(ofm_settings, force_plates), 0, 0, 0, 0},
};
enum { NENTRIES = sizeof table / sizeof table[0] };

static double *num_of(ofm_settings *s, const entry *e)
{
    return (double *)((char *)s + e->off);
}

static int *flag_of(ofm_settings *s, const entry *e)
{
    return (int *)((char *)s + e->off);
}

/* An int field, -1 when unset: a flag, the plug-in, the re-runs. */
static int is_int(const entry *e)
{
    return e->k == K_FLAG || e->k == K_PLUGIN || e->k == K_RERUNS || e->k == K_GAPFILL ||
           e->k == K_PIGMODE || e->k == K_KINMODE;
}

static int eq_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

static const entry *find_entry(const char *name)
{
    for (size_t i = 0; i < NENTRIES; i++)
        if (eq_nocase(table[i].name, name) ||
            (table[i].alias && eq_nocase(table[i].alias, name)))
            return &table[i];
    return NULL;
}

/* Case-insensitive edit distance, capped: enough to suggest a spelling. */
static size_t distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return (size_t)-1;
    size_t row[64];
    for (size_t j = 0; j <= lb; j++)
        row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            int same = tolower((unsigned char)a[i - 1]) ==
                       tolower((unsigned char)b[j - 1]);
            size_t best = diag + (same ? 0 : 1);
            if (row[j] + 1 < best)
                best = row[j] + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

const char *ofm_settings_suggest(const char *name)
{
    const char *best = NULL;
    size_t bestd = 4; /* suggest only close spellings */
    for (size_t i = 0; i < NENTRIES; i++) {
        size_t d = distance(name, table[i].name);
        if (d < bestd) {
            bestd = d;
            best = table[i].name;
        }
    }
    return best;
}

const char *ofm_settings_name(size_t i)
{
    return i < NENTRIES ? table[i].name : NULL;
}

long ofm_settings_index(const char *name)
{
    const entry *e = name ? find_entry(name) : NULL;
    return e ? (long)(e - table) : -1;
}

/* The subject's lengths: 5 m bounds every body length in mm. The
 * InterAsisDistance (LENGTHS[INTER_ASIS]) may be 0: measured from the
 * static, as when unset. */
enum { INTER_ASIS = 1 };
static const char *const LENGTHS[] = {"MarkerDiameter", "InterAsisDistance", "LLegLength",
                                      "RLegLength",     "LKneeWidth",        "RKneeWidth",
                                      "LAnkleWidth",    "RAnkleWidth"};

const char *ofm_settings_impossible(const ofm_settings *s, double *value)
{
    for (size_t i = 0; i < sizeof LENGTHS / sizeof LENGTHS[0]; i++) {
        double v;
        if (ofm_settings_get(s, LENGTHS[i], &v) != 0)
            continue; /* unset: needed later, if at all */
        if (v == 0 && i == INTER_ASIS)
            continue; /* 0: measured, as unset (Vicon writes 0 so) */
        if (!(v > 0) || !(v <= 5000)) {
            if (value)
                *value = v;
            return LENGTHS[i];
        }
    }
    return NULL;
}

const char *ofm_settings_impossible_angle(const ofm_settings *s, double *value)
{
    for (size_t i = 0; i < NENTRIES; i++) {
        const entry *e = &table[i];
        if (!e->ang || e->k != K_NUM)
            continue;
        double v = *num_of((ofm_settings *)s, e); /* read only */
        if (!isnan(v) && !(fabs(v) <= 360.0)) {
            if (value)
                *value = v;
            return e->name;
        }
    }
    return NULL;
}

/* Plug-in Gait's and the kinetics' values beside the lengths and angles:
 * the range no subject's leaves (lo..hi; a value v with 0 < |v| < tiny is
 * none either, where 0 means "none" or "the rule's"); pig: Plug-in Gait's
 * geometry uses it (else only the kinetics, or nothing: Height). */
static const struct {
    const char *name;
    double lo, hi, tiny;
    int pig;
    const char *what;
} RANGES[] = {
    {"LAsisTrocanterDistance", -5000, 5000, 0, 1,
     "a distance in mm (-5000 to 5000; 0: the regression)"},
    {"RAsisTrocanterDistance", -5000, 5000, 0, 1,
     "a distance in mm (-5000 to 5000; 0: the regression)"},
    {"LSoleDelta", -500, 500, 0, 1, "a sole thickness difference in mm (-500 to 500)"},
    {"RSoleDelta", -500, 500, 0, 1, "a sole thickness difference in mm (-500 to 500)"},
    {"PiGMarkerDiameter", 0, 100, 0, 1, "a marker diameter in mm (0 to 100; 0: the file's or 14)"},
    {"Bodymass", 0, OFM_BODYMASS_MAX_KG, OFM_BODYMASS_MIN_KG, 0,
     "a body mass in kg (0.1 to 1000; 0: none)"},
    {"Height", 0, 3000, 0, 0, "a height in mm (0 to 3000; 0: none)"},
};

/* The first of RANGES (only those Plug-in Gait's geometry uses when
 * pig_only) that s sets to an impossible value. */
static const char *impossible_range(const ofm_settings *s, int pig_only, double *value,
                                    const char **what)
{
    for (size_t i = 0; i < sizeof RANGES / sizeof RANGES[0]; i++) {
        double v;
        if ((pig_only && !RANGES[i].pig) || ofm_settings_get(s, RANGES[i].name, &v) != 0)
            continue; /* not asked, or unset */
        if (!(v >= RANGES[i].lo) || !(v <= RANGES[i].hi) ||
            (v != 0 && fabs(v) < RANGES[i].tiny)) {
            if (value)
                *value = v;
            if (what)
                *what = RANGES[i].what;
            return RANGES[i].name;
        }
    }
    return NULL;
}

/* The lengths (when asked), the angles, then RANGES (only Plug-in Gait's
 * geometry's when pig_only): the first impossible value. */
static const char *impossible_any(const ofm_settings *s, int lengths, int pig_only,
                                  double *value, const char **what)
{
    const char *bad = lengths ? ofm_settings_impossible(s, value) : NULL, *must = NULL;
    if (bad)
        must = "a length in mm (0 to 5000)";
    else if ((bad = ofm_settings_impossible_angle(s, value)))
        must = "an angle (-360 to 360, in degrees or radians as given)";
    else
        return impossible_range(s, pig_only, value, what);
    if (what)
        *what = must;
    return bad;
}

const char *ofm_settings_impossible_value(const ofm_settings *s, double *value,
                                          const char **what)
{
    return impossible_any(s, 1, 0, value, what);
}

const char *ofm_settings_impossible_pig(const ofm_settings *s, double *value,
                                        const char **what)
{
    return impossible_any(s, 0, 1, value, what);
}

const char *ofm_subject_impossible(const char *name, const char *value, double *v,
                                   const char **what)
{
    ofm_settings one;
    ofm_settings_init(&one);
    if (ofm_settings_set(&one, name, value, NULL) != 0)
        return NULL;
    return ofm_settings_impossible_value(&one, v, what);
}

void ofm_settings_init(ofm_settings *s)
{
    memset(s, 0, sizeof *s);
    for (size_t i = 0; i < NENTRIES; i++) {
        const entry *e = &table[i];
        if (e->k == K_NUM)
            *num_of(s, e) = NAN;
        else if (is_int(e))
            *flag_of(s, e) = -1;
    }
    s->version = 0;
    s->angle_deg = 0;
}

int ofm_settings_get(const ofm_settings *s, const char *name, double *out)
{
    const entry *e = name ? find_entry(name) : NULL;
    if (!e)
        return -1;
    ofm_settings *m = (ofm_settings *)s; /* read only */
    switch (e->k) {
    case K_NUM:
        if (isnan(*num_of(m, e)))
            return -1;
        *out = *num_of(m, e);
        return 0;
    case K_FLAG:
    case K_PLUGIN:
    case K_RERUNS:
    case K_GAPFILL:
        if (*flag_of(m, e) < 0)
            return -1;
        *out = *flag_of(m, e);
        return 0;
    case K_VERSION:
        if (s->version == OFM_V1_0)
            *out = 1.0;
        else if (s->version == OFM_V1_1)
            *out = 1.1;
        else
            return -1;
        return 0;
    case K_PIGMODE:
    case K_KINMODE:
        if (*flag_of(m, e) < 0)
            return -1;
        *out = *flag_of(m, e);
        return 0;
    case K_PLATES: /* text: not a number */
        return -1;
    }
    return -1;
}

static void set_unit(ofm_settings *s, const entry *e, int deg)
{
    if (!e->ang)
        return;
    unsigned bit = 1u << (e->ang - 1);
    if (deg)
        s->angle_deg |= bit;
    else
        s->angle_deg &= ~bit;
}

int ofm_settings_angle_rad(const ofm_settings *s, const char *name, double *rad)
{
    const entry *e = name ? find_entry(name) : NULL;
    if (!e || !e->ang || e->k != K_NUM)
        return -1;
    double v = *num_of((ofm_settings *)s, e); /* read only */
    if (isnan(v))
        return -1;
    *rad = s->angle_deg & (1u << (e->ang - 1)) ? v * (3.14159265358979323846 / 180.0)
                                                : v;
    return 0;
}

int ofm_settings_angle_in_degrees(const ofm_settings *s, const char *name)
{
    const entry *e = name ? find_entry(name) : NULL;
    if (!e || !e->ang)
        return -1;
    return (s->angle_deg & (1u << (e->ang - 1))) != 0;
}

int ofm_settings_set_angle_unit(ofm_settings *s, const char *name, int degrees)
{
    const entry *e = name ? find_entry(name) : NULL;
    if (!e || !e->ang)
        return -1;
    set_unit(s, e, degrees);
    return 0;
}

int ofm_c3d_angles_in_degrees(const ofm_c3d *c)
{
    char sw[256];
    if (!c)
        return 0;
    if (ofm_c3d_param_string(c, "MANUFACTURER", "SOFTWARE", 0, sw, sizeof sw) == 0) {
        for (char *p = sw; *p; p++)
            *p = (char)tolower((unsigned char)*p);
        return strstr(sw, "workstation") != NULL;
    }
    /* Workstation wrote a SEG group and no MANUFACTURER group */
    return ofm_c3d_find_group(c, "SEG") && !ofm_c3d_find_group(c, "MANUFACTURER");
}

int ofm_settings_from_c3d(const ofm_c3d *c, ofm_settings *s)
{
    int found = 0, deg = ofm_c3d_angles_in_degrees(c);
    for (size_t i = 0; i < NENTRIES; i++) {
        const entry *e = &table[i];
        double v;
        if (!e->vicon)
            continue;
        if (ofm_c3d_param_number(c, "PROCESSING", e->name, 0, &v) != 0 &&
            !(e->alias &&
              ofm_c3d_param_number(c, "PROCESSING", e->alias, 0, &v) == 0))
            continue;
        if (!isfinite(v))
            continue; /* a NaN in the file says nothing */
        if (e->k == K_NUM) {
            *num_of(s, e) = v;
            set_unit(s, e, deg);
        } else {
            *flag_of(s, e) = v != 0.0;
        }
        found++;
    }
    return found;
}

void ofm_settings_merge(ofm_settings *dst, const ofm_settings *src)
{
    ofm_settings *from = (ofm_settings *)src; /* read only */
    for (size_t i = 0; i < NENTRIES; i++) {
        const entry *e = &table[i];
        if (e->k == K_NUM) {
            if (!isnan(*num_of(from, e))) {
                *num_of(dst, e) = *num_of(from, e);
                set_unit(dst, e, ofm_settings_angle_in_degrees(src, e->name) == 1);
            }
        } else if (is_int(e)) {
            if (*flag_of(from, e) >= 0)
                *flag_of(dst, e) = *flag_of(from, e);
        } else if (e->k == K_PLATES) {
            if (src->force_plates[0])
                memcpy(dst->force_plates, src->force_plates, sizeof dst->force_plates);
        } else if (src->version != 0) {
            dst->version = src->version;
        }
    }
    for (size_t i = 0; i < src->nmarkers; i++)
        ofm_settings_map_marker(dst, src->markers[i].name, src->markers[i].label, NULL);
}

/* ---- parsing values ----------------------------------------------------- */

static int parse_number(const char *v, double *out)
{
    char *end;
    if (!*v || isspace((unsigned char)*v))
        return -1;
    double d = strtod(v, &end);
    while (isspace((unsigned char)*end))
        end++;
    if (*end || !isfinite(d))
        return -1;
    *out = d;
    return 0;
}

static int parse_flag(const char *v, int *out)
{
    /* YAML 1.1's booleans, as PyYAML (openOFM's reader) resolves them: y
     * and n are strings there, so not booleans here either */
    static const char *const yes[] = {"true", "yes", "on"};
    static const char *const no[] = {"false", "no", "off"};
    for (size_t i = 0; i < 3; i++) {
        if (eq_nocase(v, yes[i]))
            return *out = 1, 0;
        if (eq_nocase(v, no[i]))
            return *out = 0, 0;
    }
    double d;
    if (parse_number(v, &d) == 0 && (d == 0.0 || d == 1.0))
        return *out = d != 0.0, 0;
    return -1;
}

static const char *const PIG_MODES[4] = {"off", "on", "only", "auto"};

int ofm_pig_mode_parse(const char *v)
{
    int b;
    for (int i = 0; v && i < 4; i++)
        if (eq_nocase(v, PIG_MODES[i]))
            return i;
    if (v && parse_flag(v, &b) == 0)
        return b ? OFM_PIG_ON : OFM_PIG_OFF;
    if (v && (strcmp(v, "2") == 0 || strcmp(v, "3") == 0)) /* ofm_settings_get's */
        return v[0] - '0';
    return -1;
}

const char *ofm_pig_mode_name(int mode)
{
    return mode >= 0 && mode < 4 ? PIG_MODES[mode] : "auto";
}

static const char *const KIN_MODES[3] = {"off", "on", "auto"};

int ofm_kinetics_mode_parse(const char *v)
{
    int b;
    for (int i = 0; v && i < 3; i++)
        if (eq_nocase(v, KIN_MODES[i]))
            return i;
    if (v && parse_flag(v, &b) == 0)
        return b ? OFM_KINETICS_ON : OFM_KINETICS_OFF;
    return -1;
}

const char *ofm_kinetics_mode_name(int mode)
{
    return mode >= 0 && mode < 3 ? KIN_MODES[mode] : "auto";
}

static int parse_version(const char *v, ofm_version *out)
{
    if (*v == 'v' || *v == 'V')
        v++;
    if (strcmp(v, "1.0") == 0 || strcmp(v, "1") == 0 || strcmp(v, "10") == 0)
        return *out = OFM_V1_0, 0;
    if (strcmp(v, "1.1") == 0 || strcmp(v, "11") == 0)
        return *out = OFM_V1_1, 0;
    return -1;
}

/* Plugin: 2020, legacy (1) or auto (0); ViconReruns: auto (0) or 1..8
 * (the numbers are how ofm_settings_get gives them back). */
static int parse_choice(kind k, const char *v, int *out)
{
    double d;
    if (eq_nocase(v, "auto"))
        return *out = 0, 0;
    if (k == K_PLUGIN && eq_nocase(v, "legacy"))
        return *out = OFM_PLUGIN_LEGACY, 0;
    if (parse_number(v, &d) != 0 || d != (int)d)
        return -1;
    if (k == K_PLUGIN && (d == 0 || d == OFM_PLUGIN_LEGACY || d == OFM_PLUGIN_2020))
        return *out = (int)d, 0;
    if (k == K_RERUNS && d >= 0 && d <= OFM_VICON_RERUNS_MAX)
        return *out = (int)d, 0;
    return -1;
}

/* GapFill: auto (also true/yes/on/1), rigid (2), none (also
 * false/no/off/0), include/ofm/settings.h. */
static int parse_gap_fill(const char *v, int *out)
{
    if (eq_nocase(v, "auto"))
        return *out = OFM_GAP_FILL_AUTO, 0;
    if (eq_nocase(v, "rigid") || strcmp(v, "2") == 0)
        return *out = OFM_GAP_FILL_RIGID, 0;
    if (eq_nocase(v, "none"))
        return *out = OFM_GAP_FILL_NONE, 0;
    return parse_flag(v, out);
}

static int is_null(const char *v)
{
    return !*v || strcmp(v, "~") == 0 || eq_nocase(v, "null") ||
           eq_nocase(v, "none");
}

static int set_entry(ofm_settings *s, const entry *e, const char *value,
                     ofm_error *err)
{
    if (e->k == K_GAPFILL && eq_nocase(value, "none"))
        return *flag_of(s, e) = OFM_GAP_FILL_NONE, OFM_OK; /* a method */
    if (is_null(value)) {
        /* "unset": the next source down the precedence chain decides */
        if (e->k == K_NUM)
            *num_of(s, e) = NAN;
        else if (is_int(e))
            *flag_of(s, e) = -1;
        else if (e->k == K_PLATES)
            s->force_plates[0] = '\0';
        else
            s->version = 0;
        return OFM_OK;
    }
    switch (e->k) {
    case K_NUM:
        if (parse_number(value, num_of(s, e)) != 0)
            return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not a number",
                                 e->name, value);
        set_unit(s, e, e->text_deg);
        return OFM_OK;
    case K_KINMODE: {
        int m = ofm_kinetics_mode_parse(value);
        if (m < 0)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "Kinetics: '%s' is not on, off or auto", value);
        *flag_of(s, e) = m;
        return OFM_OK;
    }
    case K_PLATES: {
        /* the syntax now; the plate numbers against the trial's plates
         * when kinetics run on it */
        unsigned mask[2];
        if (strlen(value) >= sizeof s->force_plates)
            return ofm_error_set(err, OFM_EUSAGE, "ForcePlates: '%.40s...' is too long",
                                 value);
        if (ofm_fp_assignment_parse(value, 0, mask, err) != OFM_OK) {
            ofm_error_prefix(err, "ForcePlates: ");
            return OFM_EUSAGE;
        }
        memcpy(s->force_plates, value, strlen(value) + 1);
        return OFM_OK;
    }
    case K_PIGMODE: {
        int m = ofm_pig_mode_parse(value);
        if (m < 0)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "PiG: '%s' is not on, off, only or auto", value);
        *flag_of(s, e) = m;
        return OFM_OK;
    }
    case K_FLAG:
        if (parse_flag(value, flag_of(s, e)) != 0)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "%s: '%s' is not true/false/yes/no/on/off/1/0%s",
                                 e->name, value,
                                 eq_nocase(value, "y") || eq_nocase(value, "n")
                                     ? " (y and n are strings in YAML 1.1, as "
                                       "PyYAML reads them)"
                                     : "");
        return OFM_OK;
    case K_GAPFILL:
        if (parse_gap_fill(value, flag_of(s, e)) != 0)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "%s: '%s' is not auto, rigid or none (or "
                                 "true/false)",
                                 e->name, value);
        return OFM_OK;
    case K_VERSION:
        if (parse_version(value, &s->version) != 0)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "version: '%s' is not 1.0 or 1.1", value);
        return OFM_OK;
    case K_PLUGIN:
    case K_RERUNS:
        if (parse_choice(e->k, value, flag_of(s, e)) != 0)
            return ofm_error_set(err, OFM_EUSAGE, e->k == K_PLUGIN
                                     ? "%s: '%s' is not 2020, legacy or auto"
                                     : "%s: '%s' is not auto or a count 1..8",
                                 e->name, value);
        return OFM_OK;
    }
    return OFM_OK;
}

/* ---- YAML 1.1 scalars, as PyYAML (openOFM's reader) resolves them ------- */

static int is_digits(const char *s, const char *set)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!strchr(set, *s))
            return 0;
    return 1;
}

/* A plain scalar PyYAML reads as null: nothing, ~, null, Null, NULL. */
static int yaml_null(const char *v)
{
    return !*v || !strcmp(v, "~") || !strcmp(v, "null") || !strcmp(v, "Null") ||
           !strcmp(v, "NULL");
}

/* 1 when plain scalar v is a number PyYAML reads as the decimal strtod
 * reads: an int [-+](0|[1-9][0-9]*) or a float [-+]D.[D][e(+|-)D] or
 * .D[e(+|-)D] (D digits; no '_', no ':'). */
static int yaml_decimal(const char *v)
{
    const char *p = v;
    int sign = *p == '+' || *p == '-';
    p += sign;
    size_t int_digits = strspn(p, "0123456789");
    const char *q = p + int_digits;
    if (*q == '\0') /* an int: no leading zero (octal) */
        return int_digits > 0 && !(int_digits > 1 && p[0] == '0');
    if (*q != '.' || (int_digits == 0 && sign))
        return 0; /* "-.5" is a string to PyYAML */
    q++;
    size_t frac = strspn(q, "0123456789");
    if (int_digits == 0 && frac == 0)
        return 0;
    q += frac;
    if (*q == 'e' || *q == 'E') {
        if (q[1] != '+' && q[1] != '-')
            return 0; /* YAML 1.1's exponent has its sign */
        q += 2;
        if (!is_digits(q, "0123456789"))
            return 0;
        return 1;
    }
    return *q == '\0';
}

/* Why plain scalar v is no decimal to PyYAML, into why. */
static void yaml_why(const char *v, char *why, size_t size)
{
    const char *p = v + (*v == '+' || *v == '-');
    if (strchr(v, '_'))
        snprintf(why, size, "YAML 1.1 (PyYAML) drops the '_' of '%s'", v);
    else if (p[0] == '0' && (p[1] == 'x' || p[1] == 'X') && p[2])
        snprintf(why, size, "'%s' is hexadecimal in YAML 1.1 (as PyYAML reads it)", v);
    else if (p[0] == '0' && p[1] == 'b' && p[2])
        snprintf(why, size, "'%s' is binary in YAML 1.1 (as PyYAML reads it)", v);
    else if (p[0] == '0' && is_digits(p + 1, "01234567"))
        snprintf(why, size, "'%s' is octal in YAML 1.1 (PyYAML reads %ld)", v,
                 (*v == '-' ? -1 : 1) * strtol(p, NULL, 8));
    else if (strchr(v, ':') && (p[0] >= '0' && p[0] <= '9'))
        snprintf(why, size, "'%s' is base 60 in YAML 1.1 (as PyYAML reads it)", v);
    else if (v[strspn(v, "0123456789+-.eE")] == '\0')
        snprintf(why, size, "'%s' is a string in YAML 1.1, as PyYAML reads it", v);
    else
        snprintf(why, size, "'%s' is not a number", v);
}

/* PyYAML's booleans: true/True/TRUE, yes, on and their opposites, in
 * exactly these three spellings ("tRuE" is a string). */
static int yaml_bool(const char *v, int *out)
{
    static const char *const yes[] = {"true", "True", "TRUE", "yes", "Yes", "YES",
                                      "on", "On", "ON"};
    static const char *const no[] = {"false", "False", "FALSE", "no", "No", "NO",
                                     "off", "Off", "OFF"};
    for (size_t i = 0; i < sizeof yes / sizeof yes[0]; i++) {
        if (!strcmp(v, yes[i]))
            return *out = 1, 1;
        if (!strcmp(v, no[i]))
            return *out = 0, 1;
    }
    return 0;
}

/* A settings.yml value of entry e, read as PyYAML reads it, into s; a
 * plain scalar PyYAML would read as something else than the number or
 * boolean it looks like is refused, saying what PyYAML makes of it. A
 * quoted value is text (docs/settings.md): a decimal number or a boolean
 * in any case. */
static int set_entry_yaml(ofm_settings *s, const entry *e, const char *value, int quoted,
                          ofm_error *err)
{
    char why[160];
    if (!quoted && e->k != K_VERSION) {
        int b;
        if (yaml_null(value))
            return set_entry(s, e, "", err);
        if (e->k == K_FLAG && yaml_bool(value, &b))
            return set_entry(s, e, b ? "1" : "0", err);
        if ((e->k == K_PLUGIN || e->k == K_RERUNS || e->k == K_GAPFILL ||
             e->k == K_PIGMODE || e->k == K_KINMODE || e->k == K_PLATES) &&
            isalpha((unsigned char)value[0]))
            return set_entry(s, e, value, err); /* a word: legacy, auto, rigid, L=1 ... */
        if (!yaml_decimal(value)) {
            if (eq_nocase(value, "null") || eq_nocase(value, "none"))
                snprintf(why, sizeof why, "'%s' is a string in YAML 1.1, not null (PyYAML's "
                         "nulls: null, Null, NULL, ~ or nothing)", value);
            else if (e->k == K_FLAG &&
                     (eq_nocase(value, "true") || eq_nocase(value, "false") ||
                      eq_nocase(value, "yes") || eq_nocase(value, "no") ||
                      eq_nocase(value, "on") || eq_nocase(value, "off")))
                snprintf(why, sizeof why, "'%s' is a string in YAML 1.1 (PyYAML's booleans "
                         "are true, True, TRUE, ...)", value);
            else if (e->k == K_FLAG && parse_flag(value, &b) != 0)
                return set_entry(s, e, value, err); /* y, n, words: its own message */
            else
                yaml_why(value, why, sizeof why);
            return ofm_error_set(err, OFM_EUSAGE, "%s: %s; write it as a decimal number%s",
                                 e->name, why, e->k == K_FLAG ? " (0 or 1) or true/false" : "");
        }
    }
    if (quoted && e->k == K_NUM && *value && strpbrk(value, "xXnN_:")) {
        /* strtod would read 0x10 as 16, "nan" and "inf" as numbers */
        return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not a decimal number", e->name,
                             value);
    }
    return set_entry(s, e, value, err);
}

static int unknown(ofm_error *err, int code, const char *what, const char *name)
{
    const char *hint = ofm_settings_suggest(name);
    if (hint)
        return ofm_error_set(err, code, "unknown %s '%s' (did you mean '%s'?)",
                             what, name, hint);
    return ofm_error_set(err, code, "unknown %s '%s'", what, name);
}

int ofm_settings_set(ofm_settings *s, const char *name, const char *value,
                     ofm_error *err)
{
    if (!name || !value)
        return ofm_error_set(err, OFM_EUSAGE, "setting name or value missing");
    const entry *e = find_entry(name);
    if (!e)
        return unknown(err, OFM_EUSAGE, "setting", name);
    return set_entry(s, e, value, err);
}

int ofm_settings_set_sides(ofm_settings *s, const char *pair, const char *value,
                           const char *what, ofm_error *err)
{
    static const struct {
        const char *name, *alias;
        int left, right;
    } sides[] = {{"L", "left", 1, 0}, {"R", "right", 0, 1}, {"both", NULL, 1, 1},
                 {"none", NULL, 0, 0}};
    if (!pair || !value)
        return ofm_error_set(err, OFM_EUSAGE, "setting name or value missing");
    for (size_t i = 0; i < sizeof sides / sizeof sides[0]; i++) {
        if (!eq_nocase(value, sides[i].name) &&
            !(sides[i].alias && eq_nocase(value, sides[i].alias)))
            continue;
        char lname[64], rname[64];
        snprintf(lname, sizeof lname, "L%s", pair);
        snprintf(rname, sizeof rname, "R%s", pair);
        if (!find_entry(lname) || !find_entry(rname))
            return unknown(err, OFM_EUSAGE, "setting", lname);
        int rc = ofm_settings_set(s, lname, sides[i].left ? "1" : "0", err);
        return rc ? rc : ofm_settings_set(s, rname, sides[i].right ? "1" : "0", err);
    }
    return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not L, R, both or none",
                         what ? what : pair, value);
}

/* ---- settings.yml ------------------------------------------------------- */

typedef struct load_ctx {
    ofm_settings *s;
    int seen[NENTRIES]; /* line where each entry was set, 0 = not yet */
    char *note;         /* names accepted but not used, or NULL */
    size_t note_size;
} load_ctx;

/* Names openOFM's settings files, and Vicon's subject values, carry that
 * the foot model does not use: accepted with a note, not rejected. */
static const char *const NOT_USED[] = {
    "HeadOffset", "ShoulderOffset", "LShoulderOffset", "RShoulderOffset",
    "LElbowWidth", "RElbowWidth", "LWristWidth", "RWristWidth", "LHandThickness",
    "RHandThickness"};

static int not_used(const char *name)
{
    for (size_t i = 0; i < sizeof NOT_USED / sizeof NOT_USED[0]; i++)
        if (eq_nocase(NOT_USED[i], name))
            return 1;
    return 0;
}

static void note_name(load_ctx *ctx, const char *name)
{
    if (!ctx->note || !ctx->note_size)
        return;
    size_t n = strlen(ctx->note);
    if (n + 2 < ctx->note_size)
        snprintf(ctx->note + n, ctx->note_size - n, "%s%s", n ? ", " : "", name);
}

static int is_section(const char *name)
{
    return eq_nocase(name, "subject_params") || eq_nocase(name, "processing") ||
           eq_nocase(name, "markers");
}

static int on_entry(void *vctx, const char *section, const char *key,
                    const char *value, int quoted, int line, ofm_error *err)
{
    load_ctx *ctx = vctx;
    const char *what = "key";
    /* markers: NAME: LABEL (the trial's LABEL read as NAME) */
    if (section && eq_nocase(section, "markers")) {
        (void)line;
        if (!key)
            return OFM_OK;
        if (ofm_settings_map_marker(ctx->s, key, value, err) != OFM_OK) {
            if (err)
                err->code = OFM_EFORMAT;
            return OFM_EFORMAT;
        }
        return OFM_OK;
    }
    if (section && !key) {
        if (eq_nocase(section, "nexus") || eq_nocase(section, "subject_params") ||
            eq_nocase(section, "processing"))
            return OFM_OK;
        if (find_entry(section))
            return OFM_OK; /* `Name:` with a null value, reported later */
        return ofm_error_set(err, OFM_EFORMAT,
                             "unknown section '%s' (expected subject_params, "
                             "processing or markers)", section);
    }
    if (section) {
        if (eq_nocase(section, "nexus"))
            return OFM_OK;
        if (eq_nocase(section, "subject_params"))
            what = "subject value";
        else if (eq_nocase(section, "processing"))
            what = "processing option";
        else
            return ofm_error_set(err, OFM_EFORMAT,
                                 "unknown section '%s' (expected subject_params, "
                                 "processing or markers)", section);
    } else if (eq_nocase(key, "nexus")) {
        return OFM_OK; /* openOFM's switch for running inside Nexus */
    } else if (is_section(key)) {
        /* `subject_params:` with no entries, or `subject_params: null`:
         * an empty section (PyYAML: None), nothing set */
        if (!quoted && yaml_null(value))
            return OFM_OK;
        return ofm_error_set(err, OFM_EFORMAT, "'%s' is a section: 'Name: value' lines "
                             "indented under it, not '%s'", key, value);
    }
    const entry *e = find_entry(key);
    if (!e && not_used(key)) {
        note_name(ctx, key);
        return OFM_OK;
    }
    if (!e)
        return unknown(err, OFM_EFORMAT, what, key);
    size_t idx = (size_t)(e - table);
    if (ctx->seen[idx])
        return ofm_error_set(err, OFM_EFORMAT, "'%s' is set twice (first on "
                             "line %d)", key, ctx->seen[idx]);
    ctx->seen[idx] = line;
    if (set_entry_yaml(ctx->s, e, value, quoted, err) != OFM_OK) {
        if (err)
            err->code = OFM_EFORMAT; /* a bad value makes a bad file */
        return OFM_EFORMAT;
    }
    /* an impossible value names this line, not the trial it would fail on */
    double v;
    const char *must = NULL;
    const char *bad = ofm_subject_impossible(e->name, value, &v, &must);
    if (bad)
        return ofm_error_set(err, OFM_EMODEL, "%s is %g, not %s", bad, v, must);
    return OFM_OK;
}

enum { SETTINGS_MAX_BYTES = 1 << 20 };

int ofm_settings_parse(const char *text, size_t len, const char *name,
                       ofm_settings *s, ofm_error *err)
{
    return ofm_settings_parse_noted(text, len, name, s, NULL, 0, err);
}

int ofm_settings_parse_noted(const char *text, size_t len, const char *name,
                             ofm_settings *s, char *note, size_t note_size,
                             ofm_error *err)
{
    if (note && note_size)
        note[0] = '\0';
    if (len > SETTINGS_MAX_BYTES)
        return ofm_error_set(err, OFM_EFORMAT, "%s: larger than 1 MiB, not a "
                             "settings file", name);
    /* parse into a scratch copy so a failing file changes nothing */
    load_ctx ctx;
    memset(&ctx, 0, sizeof ctx);
    ofm_settings tmp = *s;
    ctx.s = &tmp;
    ctx.note = note;
    ctx.note_size = note_size;
    int rc = yaml_lite_parse(text, len, name, on_entry, &ctx, err);
    if (rc == OFM_OK)
        *s = tmp;
    return rc;
}

int ofm_settings_load(const char *path, ofm_settings *s, ofm_error *err)
{
    return ofm_settings_load_noted(path, s, NULL, 0, err);
}

int ofm_settings_load_noted(const char *path, ofm_settings *s, char *note,
                            size_t note_size, ofm_error *err)
{
    if (note && note_size)
        note[0] = '\0';
    char *buf;
    size_t n;
    int rc = ofm_input_read(path, SETTINGS_MAX_BYTES, "settings", &buf, &n, err);
    if (rc)
        return rc;
    rc = ofm_settings_parse_noted(buf, n, path, s, note, note_size, err);
    free(buf);
    return rc;
}
