/*
 * pig_values.c — Plug-in Gait's subject values: resolved from a trial's
 * PROCESSING and the caller's settings (the marker diameter by its own
 * rule), overridden, described; and the per-frame model's parameters made
 * from them (see ofm/pig.h, pig_priv.h).
 */
#include "pig/pig_priv.h"

#include "util/detmath.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PIG_DEFAULT_DIAMETER 14.0

const char *ofm_pig_md_from_name(int from)
{
    switch (from) {
    case OFM_PIG_MD_SETTING: return "PiGMarkerDiameter setting";
    case OFM_PIG_MD_PROCESSING_PIG: return "PROCESSING:PiGMarkerDiameter";
    case OFM_PIG_MD_SEG: return "SEG:MARKER_DIAMETER";
    case OFM_PIG_MD_PROCESSING: return "PROCESSING:MarkerDiameter";
    case OFM_PIG_MD_DEFAULT: return "Plug-in Gait's default";
    }
    return "unknown";
}

static double or0(double v)
{
    return isnan(v) ? 0.0 : v;
}

/* A diameter from the file: the first of c's parameters that holds a
 * positive number. */
static int file_number(const ofm_c3d *c, const char *group, const char *name,
                       double *out)
{
    double v;
    if (!c || ofm_c3d_param_number(c, group, name, 0, &v) != 0 || !isfinite(v) ||
        !(v > 0))
        return -1;
    *out = v;
    return 0;
}

static void diameter(const ofm_c3d *c, const ofm_settings *over, ofm_pig_values *v)
{
    double d;
    if (over && over->pig_marker_diameter > 0) {
        v->marker_diameter = over->pig_marker_diameter;
        v->marker_diameter_from = OFM_PIG_MD_SETTING;
    } else if (file_number(c, "PROCESSING", "PiGMarkerDiameter", &d) == 0) {
        v->marker_diameter = d;
        v->marker_diameter_from = OFM_PIG_MD_PROCESSING_PIG;
    } else if (file_number(c, "SEG", "MARKER_DIAMETER", &d) == 0) {
        v->marker_diameter = d;
        v->marker_diameter_from = OFM_PIG_MD_SEG;
    } else if (file_number(c, "PROCESSING", "MarkerDiameter", &d) == 0 ||
               file_number(c, "PROCESSING", "Marker Diameter", &d) == 0) {
        v->marker_diameter = d;
        v->marker_diameter_from = OFM_PIG_MD_PROCESSING;
    } else {
        v->marker_diameter = PIG_DEFAULT_DIAMETER;
        v->marker_diameter_from = OFM_PIG_MD_DEFAULT;
    }
}

/* Angle side+name of s (radians) into *r, 0 when s does not give it. */
static int angle_given(const ofm_settings *s, const char *side, const char *name, double *r)
{
    char full[64];
    snprintf(full, sizeof full, "%s%s", side, name);
    int given = ofm_settings_angle_rad(s, full, r) == 0 && isfinite(*r);
    if (!given)
        *r = 0.0;
    return given;
}

static double angle(const ofm_settings *s, const char *side, const char *name)
{
    double r;
    angle_given(s, side, name, &r);
    return r;
}

/* Every subject value but the diameter from s (the merged settings). */
static void values_of(const ofm_settings *s, ofm_pig_values *v)
{
    static const char *const SIDE[2] = {"L", "R"};
    v->inter_asis = s->inter_asis_distance > 0 ? s->inter_asis_distance : 0;
    for (int i = 0; i < 2; i++) {
        v->leg_length[i] = s->leg_length[i];
        v->knee_width[i] = s->knee_width[i];
        v->ankle_width[i] = s->ankle_width[i];
        v->asis_troc[i] = or0(s->asis_troch_distance[i]);
        v->tibial_torsion[i] = angle(s, SIDE[i], "TibialTorsion");
        v->thigh_rotation[i] = angle(s, SIDE[i], "ThighRotation");
        v->shank_rotation[i] = angle(s, SIDE[i], "ShankRotation");
        v->ankle_abadd[i] = angle(s, SIDE[i], "AnkleAbAdd");
        /* bit 0 StaticPlantFlex, bit 1 StaticRotOff: not given */
        v->offsets_absent[i] =
            (angle_given(s, SIDE[i], "StaticPlantFlex", &v->static_plantflex[i]) ? 0u : 1u) |
            (angle_given(s, SIDE[i], "StaticRotOff", &v->static_rotoff[i]) ? 0u : 2u);
        v->sole_delta[i] = or0(s->sole_delta[i]);
        v->flat_foot[i] = s->flat_foot[i] > 0;
        v->side_values[i] = v->leg_length[i] > 0 && v->knee_width[i] > 0 &&
                            v->ankle_width[i] > 0;
    }
    v->bodymass = s->bodymass;
    v->height = s->height;
}

/* A length that must be a positive number of mm (at most 5 m). */
static int check_length(double x, const char *name, const char *source,
                        ofm_error *err)
{
    if (isnan(x))
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: %s is missing (looked for in "
                             "PROCESSING of %s, the --subject and --settings "
                             "files and the command line): set it with --set "
                             "%s=VALUE (mm)",
                             name, source ? source : "the trial", name);
    if (!(x > 0) || !(x <= 5000))
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: %s is %g, not a length in mm (0 "
                             "to 5000); set it with --set %s=VALUE",
                             name, x, name);
    return OFM_OK;
}

static int check_values(const ofm_pig_values *v, unsigned need, const char *source,
                        ofm_error *err)
{
    static const char *const SIDE[2] = {"L", "R"};
    int rc;
    if (!(v->marker_diameter > 0) || !(v->marker_diameter <= 100))
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: marker diameter %g mm (%s) is not a "
                             "diameter in mm (0 to 100]; set --pig-marker-diameter",
                             v->marker_diameter,
                             ofm_pig_md_from_name(v->marker_diameter_from));
    for (int i = 0; i < 2; i++) {
        char name[32];
        if (!(need & (1u << i)))
            continue;
        snprintf(name, sizeof name, "%sLegLength", SIDE[i]);
        if ((rc = check_length(v->leg_length[i], name, source, err)))
            return rc;
        snprintf(name, sizeof name, "%sKneeWidth", SIDE[i]);
        if ((rc = check_length(v->knee_width[i], name, source, err)))
            return rc;
        snprintf(name, sizeof name, "%sAnkleWidth", SIDE[i]);
        if ((rc = check_length(v->ankle_width[i], name, source, err)))
            return rc;
    }
    if (v->inter_asis > 5000)
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: InterAsisDistance is %g, not a "
                             "length in mm (0 to 5000)", v->inter_asis);
    return OFM_OK;
}

int ofm_pig_values_resolve(const ofm_c3d *c, const char *source,
                           const ofm_settings *over, unsigned need,
                           ofm_pig_values *v, ofm_error *err)
{
    ofm_settings s;
    ofm_settings_init(&s);
    if (c)
        ofm_settings_from_c3d(c, &s);
    if (over)
        ofm_settings_merge(&s, over);
    memset(v, 0, sizeof *v);
    double x;
    const char *what = NULL;
    const char *bad = ofm_settings_impossible_pig(&s, &x, &what);
    if (bad)
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: %s is %g, not %s (PROCESSING of %s, the --subject "
                             "and --settings files and the command line): set it with --set "
                             "%s=VALUE", bad, x, what, source ? source : "the trial", bad);
    diameter(c, over, v);
    values_of(&s, v);
    return check_values(v, need, source, err);
}

void ofm_pig_values_override(ofm_pig_values *v, const ofm_settings *over)
{
    if (!over)
        return;
    ofm_settings s;
    ofm_pig_values o;
    ofm_settings_init(&s);
    ofm_settings_merge(&s, over);
    values_of(&s, &o);
    if (over->pig_marker_diameter > 0) {
        v->marker_diameter = over->pig_marker_diameter;
        v->marker_diameter_from = OFM_PIG_MD_SETTING;
    }
    if (over->inter_asis_distance > 0)
        v->inter_asis = o.inter_asis;
    static const char *const SIDE[2] = {"L", "R"};
    for (int i = 0; i < 2; i++) {
        char name[48];
        double r;
        if (!isnan(over->leg_length[i]))
            v->leg_length[i] = o.leg_length[i];
        if (!isnan(over->knee_width[i]))
            v->knee_width[i] = o.knee_width[i];
        if (!isnan(over->ankle_width[i]))
            v->ankle_width[i] = o.ankle_width[i];
        if (!isnan(over->asis_troch_distance[i]))
            v->asis_troc[i] = o.asis_troc[i];
        struct {
            const char *name;
            double *to;
        } a[] = {{"TibialTorsion", &v->tibial_torsion[i]},
                 {"ThighRotation", &v->thigh_rotation[i]},
                 {"ShankRotation", &v->shank_rotation[i]},
                 {"AnkleAbAdd", &v->ankle_abadd[i]},
                 {"StaticPlantFlex", &v->static_plantflex[i]},
                 {"StaticRotOff", &v->static_rotoff[i]}};
        for (size_t k = 0; k < sizeof a / sizeof a[0]; k++) {
            snprintf(name, sizeof name, "%s%s", SIDE[i], a[k].name);
            if (ofm_settings_angle_rad(over, name, &r) == 0 && isfinite(r))
                *a[k].to = r;
        }
        v->offsets_absent[i] &= o.offsets_absent[i]; /* given now */
        if (!isnan(over->sole_delta[i]))
            v->sole_delta[i] = o.sole_delta[i];
        if (over->flat_foot[i] >= 0)
            v->flat_foot[i] = o.flat_foot[i];
        v->side_values[i] = v->leg_length[i] > 0 && v->knee_width[i] > 0 &&
                            v->ankle_width[i] > 0;
    }
    if (!isnan(over->bodymass))
        v->bodymass = over->bodymass;
    if (!isnan(over->height))
        v->height = over->height;
}

void ofm_pig_describe(const ofm_pig_values *v, char *buf, size_t size)
{
    const char *hint = "";
    if (v->marker_diameter_from == OFM_PIG_MD_PROCESSING)
        hint = " (often the OFM's; Vicon records no PiG diameter: "
               "--pig-marker-diameter)";
    else if (v->marker_diameter_from == OFM_PIG_MD_DEFAULT)
        hint = " (none in the file: --pig-marker-diameter)";
    int n = snprintf(buf, size, "marker diameter %g mm from %s%s", v->marker_diameter,
                     ofm_pig_md_from_name(v->marker_diameter_from), hint);
    /* a trial run from its own values without a static's offsets: its
     * ankle and foot angles are an uncalibrated foot's */
    static const char *const NAME[2][2] = {{"LStaticPlantFlex", "LStaticRotOff"},
                                           {"RStaticPlantFlex", "RStaticRotOff"}};
    char names[80] = "";
    size_t m = 0;
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 2; k++)
            if (v->side_values[s] && (v->offsets_absent[s] >> k & 1u) && m < sizeof names)
                m += (size_t)snprintf(names + m, sizeof names - m, "%s%s", m ? ", " : "",
                                      NAME[s][k]);
    if (m && n >= 0 && (size_t)n < size)
        snprintf(buf + n, size - (size_t)n,
                 "; warning: %s given nowhere (PROCESSING, subject, settings, --set): 0 "
                 "used, the ankle and foot angles an uncalibrated foot's",
                 names);
}

double pig_asis_troc(const ofm_pig_values *v, int side)
{
    if (v->asis_troc[side] != 0)
        return v->asis_troc[side];
    double l = v->leg_length[side] > 0 ? v->leg_length[side]
                                       : v->leg_length[1 - side];
    return 0.1288 * l - 48.56;
}

void pig_params_make(pig_params *pp, const ofm_pig_values *v, double inter_asis,
                     int use_sacr)
{
    memset(pp, 0, sizeof *pp);
    double r = v->marker_diameter / 2;
    pp->radius = r;
    pp->use_sacr = use_sacr;
    /* Davis: one mean leg length for both hips (the one given when only
     * one leg has values) */
    double l0 = v->leg_length[0], l1 = v->leg_length[1];
    double mean = l0 > 0 && l1 > 0 ? (l0 + l1) / 2 : l0 > 0 ? l0 : l1;
    double C = mean * 0.115 - 15.3;
    double ct = dm_cos(PIG_THETA), st = dm_sin(PIG_THETA);
    double cb = dm_cos(PIG_BETA), sb = dm_sin(PIG_BETA);
    double aa = inter_asis / 2;
    for (int s = 0; s < 2; s++) {
        double at = pig_asis_troc(v, s);
        double sy = s == 0 ? 1 : -1;
        pp->hjc[s][0] = -(at + r) * cb + C * ct * sb;
        pp->hjc[s][1] = sy * (aa - C * st);
        pp->hjc[s][2] = -(at + r) * sb - C * ct * cb;
        pp->knee_offset[s] = v->knee_width[s] / 2 + r;
        pp->ankle_offset[s] = v->ankle_width[s] / 2 + r;
        pp->knee_width[s] = v->knee_width[s];
        /* seen along the femur / tibia: + on the left, - on the right */
        double sg = s == 0 ? 1 : -1;
        dm_sincos(sg * v->thigh_rotation[s], &pp->thigh_s[s], &pp->thigh_c[s]);
        dm_sincos(sg * v->shank_rotation[s], &pp->shank_s[s], &pp->shank_c[s]);
        dm_sincos(v->ankle_abadd[s], &pp->abadd_s[s], &pp->abadd_c[s]);
        dm_sincos(sg * v->tibial_torsion[s], &pp->torsion_s[s], &pp->torsion_c[s]);
        dm_sincos(v->static_plantflex[s], &pp->plantflex_s[s], &pp->plantflex_c[s]);
        dm_sincos(sg * v->static_rotoff[s], &pp->rotoff_s[s], &pp->rotoff_c[s]);
        pp->flat_foot[s] = v->flat_foot[s];
        pp->sole_delta[s] = v->sole_delta[s];
    }
}
