/*
 * pig_calib.c — Plug-in Gait's calibration in an OFM calibration's value
 * list (`pig.NAME = value` in the file) and its values in a C3D's
 * PROCESSING group by Vicon's names (see ofm/pig.h).
 *
 * Names are Vicon's PROCESSING names; every angle is in radians here,
 * whatever unit the values came in.
 */
#include "ofm/pig.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* A per-side value: "L" / "R" + name. */
static void side_name(char *buf, size_t size, int s, const char *name)
{
    snprintf(buf, size, "%c%s", s ? 'R' : 'L', name);
}

typedef struct field {
    const char *name;   /* without side for per-side fields */
    int sided;
    size_t off;         /* offset of the double (sided: of [0]) */
    const char *full[2]; /* the PROCESSING names: left (or the one), right */
} field;

#define F(n, m) {n, 0, offsetof(ofm_pig_values, m), {n, NULL}}
#define FS(n, m) {n, 1, offsetof(ofm_pig_values, m), {"L" n, "R" n}}
static const field FIELDS[] = {
    F("PiGMarkerDiameter", marker_diameter),
    F("InterAsisDistance", inter_asis),
    FS("LegLength", leg_length),
    FS("KneeWidth", knee_width),
    FS("AnkleWidth", ankle_width),
    FS("AsisTrocanterDistance", asis_troc),
    FS("TibialTorsion", tibial_torsion),
    FS("ThighRotation", thigh_rotation),
    FS("ShankRotation", shank_rotation),
    FS("AnkleAbAdd", ankle_abadd),
    FS("StaticPlantFlex", static_plantflex),
    FS("StaticRotOff", static_rotoff),
    FS("SoleDelta", sole_delta),
    F("Bodymass", bodymass),
    F("Height", height),
};
enum { NFIELDS = sizeof FIELDS / sizeof FIELDS[0] };

/* Which fields are angles (their unit follows the file in a C3D). */
static int is_angle(const field *f)
{
    return f->off >= offsetof(ofm_pig_values, tibial_torsion) &&
           f->off <= offsetof(ofm_pig_values, static_rotoff);
}

static double *slot(ofm_pig_values *v, const field *f, int s)
{
    return (double *)((char *)v + f->off) + (f->sided ? s : 0);
}

int ofm_pig_calib_put(const ofm_pig_calib *pc, ofm_calib *cal, ofm_error *err)
{
    char name[48];
    int rc = OFM_OK;
    ofm_pig_values v = pc->v;
    for (size_t k = 0; k < NFIELDS && !rc; k++)
        for (int s = 0; s < (FIELDS[k].sided ? 2 : 1) && !rc; s++) {
            double x = *slot(&v, &FIELDS[k], s);
            if (isnan(x))
                continue; /* Bodymass / Height unset, a leg without values */
            if (FIELDS[k].sided)
                side_name(name, sizeof name, s, FIELDS[k].name);
            else
                snprintf(name, sizeof name, "%s", FIELDS[k].name);
            rc = ofm_calib_set_pig(cal, name, x, err);
        }
    struct {
        const char *name;
        double v;
    } flags[] = {{"PiGMarkerDiameterFrom", pc->v.marker_diameter_from},
                 {"InterAsisDistanceDerived", pc->inter_asis_derived},
                 {"LAsisTrocanterDistanceDerived", pc->asis_troc_derived[0]},
                 {"RAsisTrocanterDistanceDerived", pc->asis_troc_derived[1]},
                 {"LFlatFoot", pc->v.flat_foot[0]},
                 {"RFlatFoot", pc->v.flat_foot[1]},
                 {"LCalibrated", pc->side_present[0]},
                 {"RCalibrated", pc->side_present[1]},
                 {"StaticFrames", (double)pc->nframes}};
    for (size_t k = 0; k < sizeof flags / sizeof flags[0] && !rc; k++)
        rc = ofm_calib_set_pig(cal, flags[k].name, flags[k].v, err);
    return rc;
}

int ofm_pig_calib_get(const ofm_calib *cal, ofm_pig_calib *pc)
{
    char name[48];
    double x;
    if (!cal || cal->npig == 0 ||
        ofm_calib_pig_get(cal, "PiGMarkerDiameter", &x) != 0)
        return -1;
    memset(pc, 0, sizeof *pc);
    for (size_t k = 0; k < NFIELDS; k++)
        for (int s = 0; s < (FIELDS[k].sided ? 2 : 1); s++) {
            if (FIELDS[k].sided)
                side_name(name, sizeof name, s, FIELDS[k].name);
            else
                snprintf(name, sizeof name, "%s", FIELDS[k].name);
            *slot(&pc->v, &FIELDS[k], s) =
                ofm_calib_pig_get(cal, name, &x) == 0 ? x : NAN;
        }
    for (int s = 0; s < 2; s++) {
        double *z[] = {&pc->v.asis_troc[s], &pc->v.tibial_torsion[s],
                       &pc->v.thigh_rotation[s], &pc->v.shank_rotation[s],
                       &pc->v.ankle_abadd[s], &pc->v.static_plantflex[s],
                       &pc->v.static_rotoff[s], &pc->v.sole_delta[s]};
        for (size_t k = 0; k < sizeof z / sizeof z[0]; k++)
            if (isnan(*z[k]))
                *z[k] = 0;
        pc->v.side_values[s] = pc->v.leg_length[s] > 0 && pc->v.knee_width[s] > 0 &&
                               pc->v.ankle_width[s] > 0;
    }
    if (isnan(pc->v.inter_asis))
        pc->v.inter_asis = 0;
    struct {
        const char *name;
        int *to;
    } flags[] = {{"InterAsisDistanceDerived", &pc->inter_asis_derived},
                 {"LAsisTrocanterDistanceDerived", &pc->asis_troc_derived[0]},
                 {"RAsisTrocanterDistanceDerived", &pc->asis_troc_derived[1]},
                 {"LFlatFoot", &pc->v.flat_foot[0]},
                 {"RFlatFoot", &pc->v.flat_foot[1]},
                 {"LCalibrated", &pc->side_present[0]},
                 {"RCalibrated", &pc->side_present[1]}};
    for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++)
        *flags[k].to = ofm_calib_pig_get(cal, flags[k].name, &x) == 0 && x != 0;
    pc->v.marker_diameter_from =
        ofm_calib_pig_get(cal, "PiGMarkerDiameterFrom", &x) == 0 && x >= 1 && x <= 5
            ? (int)x
            : OFM_PIG_MD_SETTING;
    pc->nframes = ofm_calib_pig_get(cal, "StaticFrames", &x) == 0 && x > 0 ? (size_t)x : 0;
    return 0;
}

size_t ofm_pig_processing(const ofm_pig_values *v, int degrees, const char **names,
                          float *values)
{
    size_t n = 0;
    for (size_t k = 0; k < NFIELDS; k++)
        for (int s = 0; s < (FIELDS[k].sided ? 2 : 1); s++) {
            double x = *slot((ofm_pig_values *)v, &FIELDS[k], s); /* read only */
            if (isnan(x))
                continue;
            if (is_angle(&FIELDS[k]) && degrees)
                x *= 180.0 / 3.14159265358979323846;
            names[n] = FIELDS[k].full[s];
            values[n++] = (float)x;
        }
    return n;
}

int ofm_pig_values_to_c3d(const ofm_pig_values *v, ofm_c3d *c, ofm_error *err)
{
    const char *names[OFM_PIG_NPROCESSING];
    float values[OFM_PIG_NPROCESSING];
    size_t n = ofm_pig_processing(v, ofm_c3d_angles_in_degrees(c), names, values);
    int rc = ofm_c3d_set_float_list(c, "PROCESSING", n, names, values, err);
    const char *from = ofm_pig_md_from_name(v->marker_diameter_from);
    if (!rc)
        rc = ofm_c3d_set_strings(c, "PROCESSING", "PiGMarkerDiameterFrom", 1, &from, err);
    return rc;
}
