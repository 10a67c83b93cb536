/*
 * test_pig_invariance.c — Plug-in Gait does not depend on how a lab places
 * and names things (shared data). The Default subject (static and walk,
 * calibrated on its static turned alike) and Vicon-processed walks of
 * data/events/, run from their stored values, against the same trial
 *   - with the lab turned about the vertical by 90, 180, 270 and 37 deg
 *     (every marker, in double; the bones are compared turned back),
 *   - with every label prefixed "Subj:" and the first frame + 1000,
 * and with a gap of 10 frames in the middle of one PiG marker at a time;
 * the kinetics of the walks with force plates with the whole C3D turned
 * (markers and FORCE_PLATFORM:CORNERS), prefixed and moved, or in metres
 * (POINT:UNITS "m": the markers, CORNERS and ORIGIN divided by 1000), the
 * last two, rounded to float, within what one float step of noise on
 * every marker gives.
 *
 * Turned by a multiple of 90 deg every angle is the same to rounding: the
 * progression frame (Vicon's rule, pig_progression: the signed lab X or Y
 * axis of LASI's travel over 800 mm, else of the pelvis' facing in the
 * middle tenth of the trial) turns with the lab. Turned by 37 deg the rule
 * snaps to another lab axis relative to the subject, as Vicon's does, so
 * the pelvis and foot progression angles change: they are checked against
 * the lab frame that rule names (found here from the markers), from our
 * pelvis and foot bones (3.10 of the notes: the bones' axes are the
 * segments' frames, the angles Cardan YXZ with the signs of 3.8); hip,
 * knee, ankle and AbsAnkleAngle are the same to rounding.
 *
 * A gap: the outputs that need the marker are invalid in exactly the gap's
 * frames, every other sample is bitwise the complete run's, but for the
 * foot and toe bone points of that side after a heel or toe gap (their
 * length is the trial's mean |HEE - TOE|, docs/model-pig.md).
 *
 * OFM_PIG_INVARIANCE_ALL=1 runs every walk and every marker (the
 * experiment of docs/model-pig.md) and prints a line per trial and variant.
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/kinetics.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "pig/grf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Limits. Measured, worst over Default (walk and static) and the 19
 * Vicon-processed trials of data/events/ (OFM_PIG_INVARIANCE_ALL=1,
 * docs/model-pig.md), with the margin:
 *   angles and bones, lab turned by 90/180/270 deg or prefixed and moved:
 *   reached 0 (the same bits), limit 1e-12 deg;
 *   angles, lab turned by 37 deg: reached 1.0e-12 deg, limit 1e-10 (x100:
 *   double rounding of the turned markers; a lab-bound step is >= 1e-6);
 *   bones turned back: reached 5.9e-12 mm, limit 1e-10 mm;
 *   pelvis and foot progression at 37 deg against the lab frame of
 *   Vicon's rule, from our bones: reached 1.2e-13 deg, limit 1e-10;
 *   kinetics turned by 90/180/270: reached 0, limit 1e-12 of each
 *   channel's largest value;
 *   kinetics turned by 37 deg (the C3D stores float: the turned markers
 *   are rounded again, which the second derivatives magnify to 1e-4 of
 *   the hip power): reached 0.36 times what one float step of noise on
 *   the unturned markers gives, limit 1 (x2.8; a lab-bound step would be
 *   100 times that, as NormalisedGRF's 0.1). */
#define LIM_ANGLE_EXACT 1e-12
#define LIM_ANGLE 1e-10
#define LIM_MM 1e-10
#define LIM_KIN 1e-12

static const double PI = 3.14159265358979323846;

typedef struct variant {
    double deg;      /* lab turned about the vertical */
    int prefix;      /* labels "Subj:NAME", first frame + 1000 */
    int noise;       /* kinetics: one float step on every coordinate */
    const char *name;
    int metres;      /* kinetics: the lengths in m (POINT:UNITS "m") */
} variant;

typedef struct diff {
    double angle;    /* worst angle difference, deg */
    char angle_ch[40];
    double mm;       /* worst bone difference turned back, mm */
    char mm_ch[40];
    size_t validity; /* samples whose validity differs */
    char validity_ch[40];
    double prog;     /* pelvis/foot progression against the bones, deg */
    char prog_ch[40];
    int missing;     /* channels of one run missing in the other */
} diff;

typedef struct subject {
    const char *name;
    char dyn[4096];  /* the trial */
    char stat[4096]; /* its static ("" for the walks: stored values) */
    int static_out;  /* 1: the outputs of the static trial itself */
} subject;

static int all_mode(void)
{
    const char *e = getenv("OFM_PIG_INVARIANCE_ALL");
    return e && *e && strcmp(e, "0") != 0;
}

static void worst(double d, double *w, char *wch, const char *ch)
{
    if (!(d <= *w)) {
        *w = d;
        snprintf(wch, 40, "%s", ch);
    }
}

static double wrap180(double d)
{
    while (d > 180)
        d -= 360;
    while (d < -180)
        d += 360;
    return d;
}

/* p turned about the lab's vertical by deg (exact for multiples of 90). */
static void turn(double *p, double deg)
{
    double c, s;
    if (deg == 90) {
        c = 0, s = 1;
    } else if (deg == 180) {
        c = -1, s = 0;
    } else if (deg == 270) {
        c = 0, s = -1;
    } else if (deg == -90) {
        c = 0, s = -1;
    } else if (deg == -180) {
        c = -1, s = 0;
    } else if (deg == -270) {
        c = 0, s = 1;
    } else {
        c = cos(deg * PI / 180), s = sin(deg * PI / 180);
    }
    double x = p[0], y = p[1];
    p[0] = c * x - s * y;
    p[1] = s * x + c * y;
}

/* Read path; labels prefixed "Subj:" (in place of the file's prefix), the
 * first frame + 1000 and EVENT:TIMES moved alike when asked. */
static ofm_c3d *load(const char *path, int prefix)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_c3d_read(path, &c, &err) != 0) {
        CHECK_MSG(0, "%s: %s", path, err.msg);
        return NULL;
    }
    if (!prefix)
        return c;
    for (size_t p = 0; p < c->npoints; p++) {
        const char *l = c->point_labels[p];
        const char *colon = strrchr(l, ':');
        const char *base = colon ? colon + 1 : l;
        size_t n = strlen(base) + 6;
        char *s = malloc(n);
        if (!s) {
            CHECK(s != NULL);
            continue;
        }
        snprintf(s, n, "Subj:%s", base);
        free(c->point_labels[p]);
        c->point_labels[p] = s;
    }
    c->first_frame += 1000;
    ofm_c3d_param *pt = ofm_c3d_find_param(c, "EVENT", "TIMES");
    if (pt && pt->type == OFM_C3D_FLOAT) {
        float *v = pt->data;
        for (size_t k = 1; k < pt->count; k += 2)
            v[k] = (float)((double)v[k] + 1000.0 / c->point_rate);
    }
    return c;
}

static ofm_trial *trial_of(const ofm_c3d *c, const char *name, double deg)
{
    ofm_trial *t = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_pig_trial_from_c3d(c, name, &t, &err) != 0) {
        CHECK_MSG(0, "%s: %s", name, err.msg);
        return NULL;
    }
    if (deg != 0)
        for (size_t k = 0; k < t->nmarkers * t->nframes; k++)
            turn(t->xyz + 3 * k, deg);
    return t;
}

static const double *marker_at(const ofm_trial *t, const char *name, size_t f)
{
    for (size_t m = 0; m < t->nmarkers; m++)
        if (strcmp(t->names[m], name) == 0) {
            const double *p = t->xyz + (m * t->nframes + f) * 3;
            return isfinite(p[0]) ? p : NULL;
        }
    return NULL;
}

/* Blank marker name in frames [f0, f0 + n): 1, or 0 when it has no valid
 * sample there (absent, or no data: nothing to blank). */
static int blank(ofm_trial *t, const char *name, size_t f0, size_t n)
{
    int any = 0;
    for (size_t m = 0; m < t->nmarkers; m++) {
        if (strcmp(t->names[m], name) != 0)
            continue;
        for (size_t f = f0; f < f0 + n && f < t->nframes; f++) {
            double *p = t->xyz + (m * t->nframes + f) * 3;
            any |= isfinite(p[0]);
            p[0] = p[1] = p[2] = NAN;
        }
    }
    return any;
}

/* The lab x axis of Vicon's rule, found here from the trial's markers
 * (the Vicon FAQ's wording, not pig_progression): LASI's first to last
 * valid position if over 800 mm, else the mean facing (rear: SACR, or the
 * PSIS midpoint; front: the ASIS midpoint) over the frames of the middle
 * tenth that have all of them; the signed lab X or Y of the larger
 * component. 0, or -1. */
static int vicon_axis(const ofm_trial *t, double x[3])
{
    const double *first = NULL, *last = NULL;
    int sacr = 0;
    for (size_t f = 0; f < t->nframes; f++) {
        const double *p = marker_at(t, "LASI", f);
        if (p) {
            if (!first)
                first = p;
            last = p;
        }
        sacr |= marker_at(t, "SACR", f) != NULL;
    }
    if (!first)
        return -1;
    double d[3] = {last[0] - first[0], last[1] - first[1], last[2] - first[2]};
    if (sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) <= 800) {
        d[0] = d[1] = 0;
        for (size_t f = t->nframes * 45 / 100; f < (t->nframes * 55 + 99) / 100; f++) {
            const double *la = marker_at(t, "LASI", f), *ra = marker_at(t, "RASI", f);
            const double *sa = marker_at(t, "SACR", f), *lp = marker_at(t, "LPSI", f),
                         *rp = marker_at(t, "RPSI", f);
            if (!la || !ra || (sacr ? !sa : (!lp || !rp)))
                continue;
            for (int j = 0; j < 2; j++)
                d[j] += (la[j] + ra[j]) / 2 - (sacr ? sa[j] : (lp[j] + rp[j]) / 2);
        }
    }
    if (d[0] == 0 && d[1] == 0)
        return -1;
    x[0] = x[1] = x[2] = 0;
    if (fabs(d[0]) >= fabs(d[1]))
        x[0] = d[0] > 0 ? 1 : -1;
    else
        x[1] = d[1] > 0 ? 1 : -1;
    return 0;
}

/* Run s under va, with one marker (gap, may be NULL) blanked in the 10
 * middle frames (*gap0: the first; *blanked: whether it had data there);
 * lab_x (may be NULL): Vicon's axis of the trial as run. *out is the
 * caller's. 0 or -1. */
static int run(const subject *s, const variant *va, const char *gap, size_t *gap0,
               int *blanked, double lab_x[3], int *have_x, int *derived_ia,
               ofm_outputs **out)
{
    ofm_error err;
    ofm_error_clear(&err);
    *out = NULL;
    ofm_c3d *c = load(s->dyn, va->prefix);
    ofm_c3d *cs = s->stat[0] ? load(s->stat, va->prefix) : NULL;
    ofm_trial *t = c ? trial_of(c, s->name, va->deg) : NULL;
    ofm_trial *ts = cs ? trial_of(cs, "static", va->deg) : NULL;
    int rc = -1;
    ofm_pig_values v;
    ofm_pig_calib cal;
    if (!t || (s->stat[0] && !ts))
        goto done;
    if (gap) {
        *gap0 = t->nframes / 2 - 5;
        *blanked = blank(t, gap, *gap0, 10);
    }
    if (lab_x)
        *have_x = vicon_axis(t, lab_x) == 0;
    if (ts) {
        ofm_settings over;
        ofm_settings_init(&over);
        ofm_settings_set(&over, "PiGMarkerDiameter", "14", &err);
        if (ofm_pig_values_resolve(cs, "static", &over, 3, &v, &err) != 0 ||
            ofm_pig_calibrate(ts, &v, &cal, &err) != 0) {
            CHECK_MSG(0, "%s static: %s", s->name, err.msg);
            goto done;
        }
        v = cal.v;
    } else if (ofm_pig_values_resolve(c, s->name, NULL, 3, &v, &err) != 0) {
        CHECK_MSG(0, "%s: %s", s->name, err.msg);
        goto done;
    }
    if (derived_ia)
        *derived_ia = v.inter_asis == 0;
    if (ofm_pig_process(t, &v, s->static_out, out, &err) != 0) {
        CHECK_MSG(0, "%s: %s", s->name, err.msg);
        goto done;
    }
    rc = 0;
done:
    ofm_trial_free(t);
    ofm_trial_free(ts);
    ofm_c3d_free(c);
    ofm_c3d_free(cs);
    return rc;
}

static const ofm_channel *channel(const ofm_outputs *o, const char *name)
{
    for (size_t i = 0; i < o->nchannels; i++)
        if (strcmp(o->channels[i].name, name) == 0)
            return &o->channels[i];
    return NULL;
}

static int progression_channel(const char *name)
{
    return strstr(name, "PelvisAngles") || strstr(name, "FootProgressAngles");
}

/* The angles of M = P^T D (3.1 of the notes: Cardan YXZ), a b c in deg;
 * P, D with the frames' axes as columns. */
static void cardan_yxz(const double P[3][3], const double D[3][3], double abc[3])
{
    double M[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[i][j] = P[0][i] * D[0][j] + P[1][i] * D[1][j] + P[2][i] * D[2][j];
    abc[1] = asin(-M[1][2]) * 180 / PI;
    abc[0] = atan2(M[0][2], M[2][2]) * 180 / PI;
    abc[2] = atan2(M[1][0], M[1][1]) * 180 / PI;
}

/* The frame of a bone (xxO, xxA, xxL, xxP) in frame f as columns of F. */
static int bone_frame(const ofm_outputs *o, const char *bone, size_t f, double F[3][3])
{
    static const char *const end[4] = {"O", "A", "L", "P"};
    const double *q[4];
    for (int k = 0; k < 4; k++) {
        char name[32];
        snprintf(name, sizeof name, "%s%s", bone, end[k]);
        const ofm_channel *ch = channel(o, name);
        if (!ch || !isfinite(ch->xyz[3 * f]))
            return -1;
        q[k] = ch->xyz + 3 * f;
    }
    for (int a = 0; a < 3; a++) {
        double v[3], n = 0;
        for (int i = 0; i < 3; i++) {
            v[i] = q[a + 1][i] - q[0][i];
            n += v[i] * v[i];
        }
        n = sqrt(n);
        for (int i = 0; i < 3; i++)
            F[i][a] = v[i] / n;
    }
    return 0;
}

/* Pelvis and foot progression angles of o against the lab frame of axis x
 * (z up), from o's bones with the signs of 3.8; the worst into d. */
static void check_progression(const ofm_outputs *o, const double x[3], diff *d)
{
    double P[3][3] = {{x[0], -x[1], 0}, {x[1], x[0], 0}, {0, 0, 1}};
    static const char sides[] = "LR";
    for (int s = 0; s < 2; s++) {
        char pname[32], fname[32], bone[8];
        snprintf(pname, sizeof pname, "%cPelvisAngles", sides[s]);
        snprintf(fname, sizeof fname, "%cFootProgressAngles", sides[s]);
        snprintf(bone, sizeof bone, "%cFO", sides[s]);
        const ofm_channel *pa = channel(o, pname), *fa = channel(o, fname);
        for (size_t f = 0; f < o->nframes; f++) {
            double D[3][3], abc[3], want[3];
            if (pa && isfinite(pa->xyz[3 * f]) && bone_frame(o, "PEL", f, D) == 0) {
                cardan_yxz(P, D, abc);
                want[0] = abc[0];
                want[1] = s ? -abc[1] : abc[1];
                want[2] = s ? abc[2] : -abc[2];
                for (int j = 0; j < 3; j++)
                    worst(fabs(wrap180(pa->xyz[3 * f + j] - want[j])), &d->prog, d->prog_ch,
                          pname);
            }
            if (fa && isfinite(fa->xyz[3 * f]) && bone_frame(o, bone, f, D) == 0) {
                cardan_yxz(P, D, abc);
                want[0] = abc[0];
                want[1] = s ? -abc[2] : abc[2];
                want[2] = s ? abc[1] : -abc[1];
                for (int j = 0; j < 3; j++)
                    worst(fabs(wrap180(fa->xyz[3 * f + j] - want[j])), &d->prog, d->prog_ch,
                          fname);
            }
        }
    }
}

/* a (as is) against b (turned by deg): angles (but the progression ones
 * when skip_prog), bones turned back, validity. */
static void compare(const ofm_outputs *a, const ofm_outputs *b, double deg, int skip_prog,
                    diff *d)
{
    memset(d, 0, sizeof *d);
    if (a->nframes != b->nframes || a->nchannels != b->nchannels)
        d->missing++;
    for (size_t i = 0; i < a->nchannels; i++) {
        const ofm_channel *ca = &a->channels[i];
        const ofm_channel *cb = channel(b, ca->name);
        if (!cb || cb->kind != ca->kind) {
            d->missing++;
            continue;
        }
        int is_angle = ca->kind == OFM_OUT_ANGLE;
        int is_point = ca->kind == OFM_OUT_BONE || ca->kind == OFM_OUT_MARKER;
        for (size_t f = 0; f < a->nframes && f < b->nframes; f++) {
            const double *pa = ca->xyz + 3 * f;
            double pb[3] = {cb->xyz[3 * f], cb->xyz[3 * f + 1], cb->xyz[3 * f + 2]};
            if (isfinite(pa[0]) != isfinite(pb[0])) {
                d->validity++;
                snprintf(d->validity_ch, 40, "%s", ca->name);
                continue;
            }
            if (!isfinite(pa[0]))
                continue;
            if (is_point && deg != 0)
                turn(pb, -deg);
            for (int j = 0; j < 3; j++) {
                double e = is_angle ? fabs(wrap180(pa[j] - pb[j])) : fabs(pa[j] - pb[j]);
                if (is_angle && !(skip_prog && progression_channel(ca->name)))
                    worst(e, &d->angle, d->angle_ch, ca->name);
                else if (is_point)
                    worst(e, &d->mm, d->mm_ch, ca->name);
            }
        }
    }
}

static const variant VARIANTS[] = {
    {90, 0, 0, "turned 90", 0},   {180, 0, 0, "turned 180", 0},  {270, 0, 0, "turned 270", 0},
    {37, 0, 0, "turned 37", 0},   {0, 1, 0, "Subj: +1000", 0},   {37, 1, 0, "37, Subj: +1000", 0},
};
#define NVARIANTS (sizeof VARIANTS / sizeof VARIANTS[0])

/* The worst over the trials, per variant; [NVARIANTS]: the unturned runs
 * against their own bones. */
static diff g_worst[NVARIANTS + 1];

static void summarise(size_t k, const diff *d)
{
    worst(d->angle, &g_worst[k].angle, g_worst[k].angle_ch, d->angle_ch);
    worst(d->mm, &g_worst[k].mm, g_worst[k].mm_ch, d->mm_ch);
    worst(d->prog, &g_worst[k].prog, g_worst[k].prog_ch, d->prog_ch);
    g_worst[k].validity += d->validity;
    g_worst[k].missing += d->missing;
}

static void invariance(const subject *s)
{
    static const variant plain = {0, 0, 0, "as is", 0};
    ofm_outputs *a = NULL;
    double x0[3];
    int have_x0 = 0;
    if (run(s, &plain, NULL, NULL, NULL, x0, &have_x0, NULL, &a) != 0)
        return;
    /* the check of the 37 deg runs is sound: the unturned run against its
     * own bones and the axis found here */
    CHECK_MSG(have_x0, "%s: no progression axis from the markers", s->name);
    if (have_x0) {
        diff d;
        memset(&d, 0, sizeof d);
        check_progression(a, x0, &d);
        CHECK_MSG(d.prog <= LIM_ANGLE, "%s: progression against the bones %.3g deg (%s)",
                  s->name, d.prog, d.prog_ch);
        summarise(NVARIANTS, &d);
    }
    for (size_t k = 0; k < NVARIANTS; k++) {
        const variant *va = &VARIANTS[k];
        ofm_outputs *b = NULL;
        double x[3];
        int have_x = 0;
        if (run(s, va, NULL, NULL, NULL, x, &have_x, NULL, &b) != 0)
            continue;
        /* off the lab's axes Vicon's rule keeps a lab axis: the
         * progression angles are checked against it instead */
        int exact = fmod(va->deg, 90) == 0;
        diff d;
        compare(a, b, va->deg, !exact, &d);
        if (!exact && have_x)
            check_progression(b, x, &d);
        CHECK_MSG(exact || have_x, "%s %s: no progression axis", s->name, va->name);
        double lim = exact ? LIM_ANGLE_EXACT : LIM_ANGLE;
        if (all_mode() || d.angle > lim || d.mm > LIM_MM || d.validity || d.missing ||
            d.prog > LIM_ANGLE)
            printf("%-24s %-16s angles %.2e (%s)  bones %.2e mm (%s)  progression %.2e "
                   "(%s)  validity %zu %s  missing %d\n",
                   s->name, va->name, d.angle, d.angle_ch, d.mm, d.mm_ch, d.prog, d.prog_ch,
                   d.validity, d.validity_ch, d.missing);
        CHECK_MSG(d.angle <= lim, "%s %s: angle %.3g deg (%s)", s->name, va->name, d.angle,
                  d.angle_ch);
        CHECK_MSG(d.mm <= LIM_MM, "%s %s: bone %.3g mm (%s)", s->name, va->name, d.mm, d.mm_ch);
        CHECK_MSG(d.prog <= LIM_ANGLE, "%s %s: progression %.3g deg (%s)", s->name, va->name,
                  d.prog, d.prog_ch);
        CHECK_MSG(d.validity == 0 && d.missing == 0, "%s %s: validity %zu (%s), missing %d",
                  s->name, va->name, d.validity, d.validity_ch, d.missing);
        summarise(k, &d);
        ofm_outputs_free(b);
    }
    ofm_outputs_free(a);
}

/* ---- gaps ---------------------------------------------------------------- */

/* A foot or toe bone point of the side of marker m (L/R + FO or TO). */
static int foot_bone_of(const char *ch, const char *m)
{
    return ch[0] == m[0] && (strncmp(ch + 1, "FO", 2) == 0 || strncmp(ch + 1, "TO", 2) == 0) &&
           strlen(ch) == 4;
}

static void gaps(const subject *s, const char *const *markers)
{
    static const variant plain = {0, 0, 0, "as is", 0};
    ofm_outputs *a = NULL;
    if (run(s, &plain, NULL, NULL, NULL, NULL, NULL, NULL, &a) != 0)
        return;
    for (size_t k = 0; markers[k]; k++) {
        ofm_outputs *b = NULL;
        size_t g0 = 0;
        int blanked = 0, derived_ia = 0;
        const char *m = markers[k];
        if (run(s, &plain, m, &g0, &blanked, NULL, NULL, &derived_ia, &b) != 0)
            continue;
        if (!blanked) {
            if (all_mode())
                printf("%-24s gap %-5s: no data there\n", s->name, m);
            ofm_outputs_free(b);
            continue;
        }
        int heel_toe = strcmp(m + 1, "HEE") == 0 || strcmp(m + 1, "TOE") == 0;
        /* InterAsisDistance absent and no static: the trial's mean ASIS
         * distance, which an ASIS gap moves (every output a little) */
        int asis_mean = derived_ia && strcmp(m + 1, "ASI") == 0;
        char invalid[1024] = "";
        size_t wider = 0, narrower = 0, changed = 0;
        char wider_ch[40] = "", narrower_ch[40] = "", changed_ch[40] = "";
        double foot_mm = 0;
        for (size_t i = 0; i < a->nchannels; i++) {
            const ofm_channel *ca = &a->channels[i], *cb = channel(b, ca->name);
            if (!cb) {
                changed++;
                continue;
            }
            int length_only = (heel_toe && foot_bone_of(ca->name, m)) || asis_mean;
            int lost = 0;
            for (size_t f = 0; f < a->nframes; f++) {
                const double *pa = ca->xyz + 3 * f, *pb = cb->xyz + 3 * f;
                int in_gap = f >= g0 && f < g0 + 10;
                if (isfinite(pa[0]) && !isfinite(pb[0])) {
                    if (in_gap) {
                        lost = 1;
                    } else {
                        wider++;
                        snprintf(wider_ch, 40, "%s", ca->name);
                    }
                } else if (isfinite(pa[0]) != isfinite(pb[0]) ||
                           (isfinite(pa[0]) && memcmp(pa, pb, 3 * sizeof *pa) != 0)) {
                    if (length_only && isfinite(pb[0])) {
                        for (int j = 0; j < 3; j++)
                            if (fabs(pa[j] - pb[j]) > foot_mm)
                                foot_mm = fabs(pa[j] - pb[j]);
                        continue;
                    }
                    changed++;
                    snprintf(changed_ch, 40, "%s", ca->name);
                }
            }
            /* a channel that loses a frame of the gap loses all of them
             * (where it was valid) */
            if (lost) {
                for (size_t f = g0; f < g0 + 10; f++)
                    if (isfinite(ca->xyz[3 * f]) && isfinite(cb->xyz[3 * f])) {
                        narrower++;
                        snprintf(narrower_ch, 40, "%s", ca->name);
                    }
                size_t n = strlen(invalid);
                snprintf(invalid + n, sizeof invalid - n, "%s%s", n ? " " : "", ca->name);
            }
        }
        if (all_mode() || wider || narrower || changed)
            printf("%-24s gap %-5s: invalid [%s]; wider %zu %s, narrower %zu %s, changed %zu "
                   "%s; %s moved %.3g\n",
                   s->name, m, invalid, wider, wider_ch, narrower, narrower_ch, changed,
                   changed_ch, asis_mean ? "all (the trial's InterAsisDistance)" : "foot bones",
                   foot_mm);
        CHECK_MSG(wider == 0 && narrower == 0 && changed == 0,
                  "%s gap in %s: %zu samples invalid outside the gap (%s), %zu valid in it "
                  "(%s), %zu changed (%s)",
                  s->name, m, wider, wider_ch, narrower, narrower_ch, changed, changed_ch);
        /* the dynamic model does not use the heel: nothing goes invalid */
        int heel = strcmp(m + 1, "HEE") == 0 && !s->static_out;
        CHECK_MSG(heel ? invalid[0] == 0 : invalid[0] != 0, "%s gap in %s: invalid [%s]",
                  s->name, m, invalid);
        ofm_outputs_free(b);
    }
    ofm_outputs_free(a);
}

/* ---- kinetics ------------------------------------------------------------ */

/* Turn a C3D's markers and FORCE_PLATFORM:CORNERS (the one plate parameter
 * in lab coordinates: ORIGIN and the channels are the plate's) by deg:
 * exact for multiples of 90 deg, rounded to float else; noise: one float
 * step up or down on every marker coordinate instead (a fixed
 * pseudo-random rule). 0, or -1 when the corners are not float. */
static int turn_c3d(ofm_c3d *c, double deg, int noise)
{
    for (size_t f = 0; f < c->nframes; f++)
        for (size_t p = 0; p < c->npoints; p++) {
            float *s = ofm_c3d_sample(c, f, p);
            if (noise) {
                for (int j = 0; j < 3; j++) {
                    unsigned h = (unsigned)f * 2654435761u ^ ((unsigned)p * 40503u + (unsigned)j);
                    h ^= h >> 13;
                    h *= 0x5bd1e995u;
                    h ^= h >> 15;
                    s[j] = nextafterf(s[j], (h & 1) ? INFINITY : -INFINITY);
                }
                continue;
            }
            double q[3] = {s[0], s[1], s[2]};
            turn(q, deg);
            s[0] = (float)q[0];
            s[1] = (float)q[1];
        }
    ofm_c3d_param *pc = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    if (pc && deg != 0) {
        if (pc->type != OFM_C3D_FLOAT)
            return -1;
        float *v = pc->data;
        for (size_t k = 0; k + 2 < pc->count; k += 3) {
            double q[3] = {v[k], v[k + 1], v[k + 2]};
            turn(q, deg);
            v[k] = (float)q[0];
            v[k + 1] = (float)q[1];
        }
    }
    return 0;
}

/* Kinetics of walk s under va; *out the caller's (NULL: no plates). */
static int run_kinetics(const subject *s, const variant *va, ofm_outputs **out,
                        ofm_kinetics_info *info, int *legacy)
{
    ofm_error err;
    ofm_error_clear(&err);
    *out = NULL;
    memset(info, 0, sizeof *info);
    ofm_c3d *c = load(s->dyn, va->prefix);
    ofm_pig_stream *st = NULL;
    ofm_pig_values v;
    int rc = -1;
    if (!c || turn_c3d(c, va->deg, va->noise) != 0 ||
        (va->metres && test_c3d_rescale(c, 0.001, "m", &err) != 0))
        goto done;
    *legacy = ofm_grf_ngrf_legacy(c, NULL, 0);
    if (ofm_pig_values_resolve(c, s->name, NULL, 3, &v, &err) != 0 ||
        ofm_pig_stream_open_c3d(c, s->name, &v, 0, &st, &err) != 0 ||
        ofm_pig_kinetics_c3d(c, s->name, st, v.bodymass, NULL, 0, out, info, &err) != 0) {
        CHECK_MSG(0, "%s %s kinetics: %s", s->name, va->name, err.msg);
        goto done;
    }
    rc = 0;
done:
    ofm_pig_stream_close(st);
    ofm_c3d_free(c);
    return rc;
}

/* The frame f of ch is at the edge of a valid run. */
static int run_edge(const ofm_channel *ch, size_t f, size_t n)
{
    int v = isfinite(ch->xyz[3 * f]);
    return (f > 0 && isfinite(ch->xyz[3 * (f - 1)]) != v) ||
           (f + 1 < n && isfinite(ch->xyz[3 * (f + 1)]) != v);
}

typedef struct kdiff {
    double rel, ngrf;     /* worst |a - b| / the channel's largest |a| */
    char rel_ch[40], ngrf_ch[40];
    size_t validity;      /* samples whose validity differs */
    size_t off_edge;      /* ... of them not at the edge of a valid run */
} kdiff;

static void kin_compare(const ofm_outputs *a, const ofm_outputs *b, double deg, kdiff *d)
{
    memset(d, 0, sizeof *d);
    for (size_t i = 0; i < a->nchannels; i++) {
        const ofm_channel *ca = &a->channels[i], *cb = channel(b, ca->name);
        if (!cb) {
            d->validity++;
            d->off_edge++;
            continue;
        }
        int lab = strstr(ca->name, "GroundReaction") != NULL;
        int ng = strstr(ca->name, "NormalisedGRF") != NULL;
        double big = 0;
        for (size_t f = 0; f < 3 * a->nframes; f++)
            if (fabs(ca->xyz[f]) > big)
                big = fabs(ca->xyz[f]);
        for (size_t f = 0; f < a->nframes && f < b->nframes; f++) {
            const double *pa = ca->xyz + 3 * f;
            double pb[3] = {cb->xyz[3 * f], cb->xyz[3 * f + 1], cb->xyz[3 * f + 2]};
            if (isfinite(pa[0]) != isfinite(pb[0])) {
                d->validity++;
                if (!run_edge(ca, f, a->nframes) && !run_edge(cb, f, b->nframes))
                    d->off_edge++;
                continue;
            }
            if (!isfinite(pa[0]))
                continue;
            if (lab && deg != 0)
                turn(pb, -deg);
            for (int j = 0; j < 3; j++) {
                double e = fabs(pa[j] - pb[j]) / (big > 0 ? big : 1);
                if (ng)
                    worst(e, &d->ngrf, d->ngrf_ch, ca->name);
                else
                    worst(e, &d->rel, d->rel_ch, ca->name);
            }
        }
    }
}

static double g_kin_ratio; /* worst (37 deg, metres) / one-float-step, over the walks */
static char g_kin_ratio_at[40];

/* The ground reaction (lab) is compared turned back, the joint loads
 * (segment frames) as they are; NormalisedGRF on its own (Vicon's older
 * x axis is lab-bound: mirrored in lab X, docs/kinetics.md). */
static void kinetics(const subject *s)
{
    static const variant kv[] = {
        {90, 0, 0, "turned 90", 0},  {180, 0, 0, "turned 180", 0}, {270, 0, 0, "turned 270", 0},
        {0, 1, 0, "Subj: +1000", 0}, {0, 0, 1, "1 float step", 0}, {37, 0, 0, "turned 37 (float)", 0},
        {0, 0, 0, "in metres (float)", 1},
    };
    static const variant plain = {0, 0, 0, "as is", 0};
    ofm_outputs *a = NULL;
    ofm_kinetics_info ia;
    int legacy = 0;
    if (run_kinetics(s, &plain, &a, &ia, &legacy) != 0 || !a) {
        if (all_mode())
            printf("%-24s kinetics: none (%s)\n", s->name, ia.note);
        ofm_outputs_free(a);
        return;
    }
    double noise = NAN;
    for (size_t k = 0; k < sizeof kv / sizeof kv[0]; k++) {
        const variant *va = &kv[k];
        ofm_outputs *b = NULL;
        ofm_kinetics_info ib;
        int lg = 0;
        if (run_kinetics(s, va, &b, &ib, &lg) != 0 || !b) {
            CHECK_MSG(b != NULL, "%s %s: no kinetics (%s)", s->name, va->name, ib.note);
            continue;
        }
        kdiff d;
        kin_compare(a, b, va->noise ? 0 : va->deg, &d);
        if (all_mode())
            printf("%-24s kinetics %-17s %.2e of the largest (%s)  NormalisedGRF %.2e  "
                   "validity %zu (%zu off a run's edge)  plates %s%s\n",
                   s->name, va->name, d.rel, d.rel_ch, d.ngrf, d.validity, d.off_edge,
                   ib.assignment, legacy ? "  (older Plug-in Gait)" : "");
        CHECK_MSG(strcmp(ia.assignment, ib.assignment) == 0, "%s %s: plates %s, not %s",
                  s->name, va->name, ib.assignment, ia.assignment);
        int exact = fmod(va->deg, 90) == 0 && !va->noise && !va->metres;
        if (exact) {
            /* NormalisedGRF: lab-bound in the older Plug-in Gait, which
             * mirrors a walk along Y */
            int ngrf_free = !legacy || fmod(va->deg, 180) == 0;
            CHECK_MSG(d.rel <= LIM_KIN && (!ngrf_free || d.ngrf <= LIM_KIN),
                      "%s %s kinetics: %.3g of the largest value (%s), NormalisedGRF %.3g",
                      s->name, va->name, d.rel, d.rel_ch, d.ngrf);
            /* a first frame + 1000 moves the float event times: the older
             * Plug-in Gait follows their hair (docs/kinetics.md), which can
             * move a stance's end by a frame; nothing else */
            CHECK_MSG(d.validity == 0 || (va->prefix && legacy && d.off_edge == 0),
                      "%s %s kinetics: validity differs in %zu samples (%zu off a run's "
                      "edge)", s->name, va->name, d.validity, d.off_edge);
        } else if (va->noise) {
            noise = d.rel;
        } else {
            double ratio = d.rel / noise;
            worst(ratio, &g_kin_ratio, g_kin_ratio_at, s->name);
            CHECK_MSG(ratio <= 1 && d.validity == 0,
                      "%s %s kinetics: %.3g of the largest value (%s), %.3g times what one "
                      "float step gives; validity %zu",
                      s->name, va->name, d.rel, d.rel_ch, ratio, d.validity);
        }
        ofm_outputs_free(b);
    }
    ofm_outputs_free(a);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("shared data not found (../shared or $OFM_SHARED: the Default "
                  "subject and the Vicon-processed walks of data/events/)");
    static const char *const all_walks[] = {
        "biomechZoo_HC002D06", "biomechZoo_HC030A05", "biomechZoo_HC031A06",
        "biomechZoo_HC032A03", "biomechZoo_HC033A10", "biomechZoo_HC036A10",
        "biomechZoo_HC038A11", "biomechZoo_HC039A17", "biomechZoo_HC040A14",
        "biomechZoo_HC044A15", "biomechZoo_HC050A11", "biomechZoo_HC055A09",
        "gaitalytics_test_small", "BTKData_FunctionalWalk",
        /* and the other Vicon-processed trials: a treadmill (the facing
         * rule), Nexus 1.4 */
        "gaitalytics_treadmill_events", "BTKData_PiG_Motion3_FF",
        "BTKData_PiG_Motion-FlatFoot-Full", "BTKData_PiG_Motion-FlatFoot-Hole",
        "BTKData_PiG_Motion-FlatFoot-One", NULL};
    /* walks of other labs and software: Nexus 2.2.3 along Y with SACR,
     * Workstation along X with PSIS, and a Nexus 2.14 treadmill (the
     * facing rule; the later event rule, whose stance frames a first
     * frame + 1000 moved before the fix of ofm_kin_event_position_single) */
    static const char *const some_walks[] = {"biomechZoo_HC036A10", "BTKData_FunctionalWalk",
                                             "gaitalytics_treadmill_events", NULL};
    static const char *const all_gaps[] = {"LASI", "RPSI", "SACR", "LTHI", "LKNE",
                                           "LTIB", "LANK", "LHEE", "LTOE", NULL};
    static const char *const some_gaps[] = {"LASI", "RPSI", "SACR", "LKNE", "LHEE", "LTOE",
                                            NULL};
    int every = all_mode();
    const char *const *walks = every ? all_walks : some_walks;
    const char *const *markers = every ? all_gaps : some_gaps;

    subject def;
    def.name = "Default";
    snprintf(def.dyn, sizeof def.dyn, "%s", test_shared_path("data/openofm/Default/dynamic.c3d"));
    snprintf(def.stat, sizeof def.stat, "%s",
             test_shared_path("data/openofm/Default/static.c3d"));
    def.static_out = 0;
    invariance(&def);
    gaps(&def, markers);
    subject defs = def;
    defs.name = "Default static";
    snprintf(defs.dyn, sizeof defs.dyn, "%s", def.stat);
    defs.static_out = 1;
    invariance(&defs);
    gaps(&defs, markers);
    for (size_t i = 0; walks[i]; i++) {
        subject s;
        s.name = walks[i];
        snprintf(s.dyn, sizeof s.dyn, "%s%s.c3d", test_shared_path("data/events/"), walks[i]);
        s.stat[0] = 0;
        s.static_out = 0;
        invariance(&s);
        gaps(&s, markers);
        kinetics(&s);
    }
    printf("worst over the trials:\n");
    for (size_t k = 0; k < NVARIANTS; k++)
        printf("  %-16s angles %.2e deg (%s)  bones %.2e mm (%s)  progression %.2e (%s)  "
               "validity %zu  missing %d\n",
               VARIANTS[k].name, g_worst[k].angle, g_worst[k].angle_ch, g_worst[k].mm,
               g_worst[k].mm_ch, g_worst[k].prog, g_worst[k].prog_ch, g_worst[k].validity,
               g_worst[k].missing);
    printf("  as is, progression against the bones %.2e (%s)\n", g_worst[NVARIANTS].prog,
           g_worst[NVARIANTS].prog_ch);
    printf("  kinetics turned 37 or in metres: at most %.2f times what one float step of noise "
           "gives (%s)\n",
           g_kin_ratio, g_kin_ratio_at);
    return test_finish();
}
