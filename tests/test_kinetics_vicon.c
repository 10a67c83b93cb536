/*
 * test_kinetics_vicon.c — the Plug-in Gait inverse dynamics core
 * (src/pig/kinetics.h) against Vicon's own kinetic outputs (shared data),
 * with neither the PiG kinematics module nor the force-plate module
 * involved:
 *  - kinematics: a minimal PiG written here for these trials (PIG_NOTES
 *    section 3: pelvis, Davis HJC, chord KJC/AJC, femur, tibia, corrected
 *    foot; all their rotation offsets and torsions are 0), checked against
 *    Vicon's PiG bones (HJC = xFEP, KJC = xFEO, AJC = xTIO; xxA, xxL,
 *    xxP - xxO along the segment axes); foot length = |FOP - FOO|.
 *    Vicon's bones themselves are stored as float32, and their rounding
 *    (1e-4 mm; 3e-3 mm inconsistencies in Nexus 2.10) is amplified by the
 *    second derivatives to 1e-3 N/kg, 3 N.mm/kg: with OFM_KIN_BONES=1 the
 *    test feeds the bones directly and prints that table without asserting;
 *  - ground wrench: by default from our force plates (src/pig/grf.h: the
 *    automatic assignment, Vicon's per-frame rule with the test's own AJC),
 *    so that the whole chain from the markers and the analog channels is
 *    checked; with OFM_KIN_GRF=vicon, Vicon's L/RGroundReactionForce and
 *    L/RGroundReactionMoment (per kg; the moment is about the surface
 *    centre of the plate the foot is on, lab axes) times Bodymass;
 *  - stance frames from the trial's events (ofm_kin_stance_frames).
 * Every output channel is compared frame by frame (worst max and RMS over
 * x, y, z; a frame valid on one side only is a mismatch), and
 * L/RNormalisedGRF (its x axis by grf.h's version rule), and with our plates
 * L/RGroundReactionForce and L/RGroundReactionMoment. The issue's targets
 * are forces 1e-5 N/kg, moments 5e-3 N.mm/kg, powers 1e-5 W/kg, validity
 * exact; the test asserts tighter bounds near the achieved (below). Prints
 * the per-channel table quoted in docs/kinetics.md (OFM_KIN_VERBOSE=1 or 2:
 * more detail).
 */
#include "testutil.h"

#include "geom/geom.h"
#include "ofm/c3d.h"
#include "ofm/gait.h"
#include "ofm/forceplate.h"
#include "pig/grf.h"
#include "pig/kinetics.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Accuracy asserted per quantity (force N/kg, moment N.mm/kg, power W/kg):
 * about 3x the worst achieved over the trials (table in docs/kinetics.md);
 * the issue's targets are 1e-5, 5e-3, 1e-5. */
static const double tol_max[3] = {3e-6, 2e-3, 4e-6};
#define TOL_NGRF 2.5e-5 /* % body weight */
#define TOL_GRF 2e-6    /* N/kg: our plates' GRF (test_grf_vicon) */
#define TOL_GRM 1.5e-3  /* N.mm/kg: our plates' GRM */
#define TOL_JC 3e-3     /* mm: our joint centres vs Vicon's bones */
#define TOL_AXIS 2e-5   /* rad: our segment axes vs the bones' */

typedef struct trial {
    const char *rel;
    double radius;  /* PiG marker radius, mm (PIG_NOTES 8.2, 9.1) */
    /* validity mismatches expected (see docs/kinetics.md): -1 = none */
    long known_mis_frame[2];
} trial;

static const trial trials[] = {
    {"data/events/gaitalytics_test_small.c3d", 7.0, {-1, -1}},
    {"data/events/biomechZoo_HC002D06.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC030A05.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC031A06.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC032A03.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC033A10.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC036A10.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC038A11.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC039A17.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC040A14.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC044A15.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC050A11.c3d", 5.0, {-1, -1}},
    {"data/events/biomechZoo_HC055A09.c3d", 5.0, {-1, -1}},
    {"data/openofm/Default/dynamic_processed.c3d", 7.0, {-1, -1}},
};
#define NTRIALS (sizeof trials / sizeof trials[0])

static int verbose, use_bones, vicon_grf;

/* worst over the trials, per channel */
static double worst_max[OFM_KIN_NCHANNELS], worst_rms[OFM_KIN_NCHANNELS];
static long total_mis[OFM_KIN_NCHANNELS];
static double worst_ngrf[2], worst_grf[2][2];

/* ---- reading the file ---------------------------------------------------- */

/* n * 3 doubles of a point times scale, NaN where invalid; NULL when the
 * file lacks it or memory is short. */
static double *trajectory(const ofm_c3d *c, const char *name, double scale)
{
    long p = test_point_of(c, name);
    if (p < 0)
        return NULL;
    double *x = malloc(c->nframes * 3 * sizeof *x);
    for (size_t f = 0; x && f < c->nframes; f++) {
        const float *s = ofm_c3d_sample(c, f, (size_t)p);
        for (int k = 0; k < 3; k++)
            x[3 * f + k] = ofm_c3d_sample_valid(s) ? s[k] * scale : NAN;
    }
    return x;
}

static double *side_traj(const ofm_c3d *c, int side, const char *name)
{
    char full[40];
    snprintf(full, sizeof full, "%c%s", "LR"[side], name);
    return trajectory(c, full, 1.0);
}

static double param(const ofm_c3d *c, const char *name, double dflt)
{
    double v;
    return ofm_c3d_param_number(c, "PROCESSING", name, 0, &v) == 0 ? v : dflt;
}

static double side_param(const ofm_c3d *c, int side, const char *name, double dflt)
{
    char full[48];
    snprintf(full, sizeof full, "%c%s", "LR"[side], name);
    return param(c, full, dflt);
}

/* ---- kinematics ------------------------------------------------------------ */

enum { FEMUR = 0, TIBIA = 1, FOOT = 2 };
enum { HJC = 0, KJC = 1, AJC = 2 };

typedef struct kin {
    geom_frame *pelvis;
    geom_frame *seg[2][3];
    double *jc[2][3];
    double foot_length[2];
} kin;

static void kin_free(kin *k)
{
    free(k->pelvis);
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < 3; j++) {
            free(k->seg[s][j]);
            free(k->jc[s][j]);
        }
    memset(k, 0, sizeof *k);
}

static int kin_complete(const kin *k)
{
    if (!k->pelvis)
        return 0;
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < 3; j++)
            if (!k->seg[s][j] || !k->jc[s][j])
                return 0;
    return k->foot_length[0] > 0 && k->foot_length[1] > 0;
}

/* A segment's frames from its bone (xxO, xxA, xxL, xxP). */
static geom_frame *bone_frames(const ofm_c3d *c, const char *prefix)
{
    static const char *const tag[4] = {"O", "A", "L", "P"};
    double *t[4];
    for (int k = 0; k < 4; k++) {
        char name[16];
        snprintf(name, sizeof name, "%s%s", prefix, tag[k]);
        t[k] = trajectory(c, name, 1.0);
    }
    geom_frame *f = NULL;
    if (t[0] && t[1] && t[2] && t[3])
        f = malloc(c->nframes * sizeof *f);
    for (size_t i = 0; f && i < c->nframes; i++) {
        v3_copy(f[i].o, t[0] + 3 * i);
        for (int a = 0; a < 3; a++) {
            double d[3];
            v3_sub(d, t[a + 1] + 3 * i, t[0] + 3 * i);
            v3_scale(f[i].ax[a], d, 1.0 / v3_norm(d));
        }
    }
    for (int k = 0; k < 4; k++)
        free(t[k]);
    return f;
}

/* Vicon's bones as the kinematics; the foot length of the foot bone. */
static void kin_from_bones(const ofm_c3d *c, kin *k)
{
    static const char *const segs[3] = {"FE", "TI", "FO"};
    static const char *const jcs[3] = {"FEP", "FEO", "TIO"};
    k->pelvis = bone_frames(c, "PEL");
    for (int s = 0; s < 2; s++) {
        for (int j = 0; j < 3; j++) {
            char name[16];
            snprintf(name, sizeof name, "%c%s", "LR"[s], segs[j]);
            k->seg[s][j] = bone_frames(c, name);
            k->jc[s][j] = side_traj(c, s, jcs[j]);
        }
        double *foo = side_traj(c, s, "FOO"), *fop = side_traj(c, s, "FOP");
        double len = 0;
        long nl = 0;
        for (size_t i = 0; foo && fop && i < c->nframes; i++)
            if (!isnan(foo[3 * i]) && !isnan(fop[3 * i])) {
                len += v3_dist(foo + 3 * i, fop + 3 * i);
                nl++;
            }
        k->foot_length[s] = nl ? len / (double)nl : 0;
        free(foo);
        free(fop);
    }
}

/* PiG from the markers (PIG_NOTES 3.2-3.6; ThighRotation, ShankRotation,
 * AnkleAbAdd and TibialTorsion are 0 in these trials, and the test says
 * so). The foot length stays the bone's. */
static void kin_from_markers(const ofm_c3d *c, double r, kin *k)
{
    size_t n = c->nframes;
    double *lasi = trajectory(c, "LASI", 1), *rasi = trajectory(c, "RASI", 1);
    double *sacr = trajectory(c, "SACR", 1);
    double *lpsi = trajectory(c, "LPSI", 1), *rpsi = trajectory(c, "RPSI", 1);
    int has_sacr = 0;
    for (size_t i = 0; sacr && i < n; i++)
        if (!isnan(sacr[3 * i]))
            has_sacr = 1;
    const char *zero[] = {"LThighRotation", "RThighRotation", "LShankRotation",
                          "RShankRotation", "LAnkleAbAdd",    "RAnkleAbAdd",
                          "LTibialTorsion", "RTibialTorsion"};
    for (size_t q = 0; q < sizeof zero / sizeof zero[0]; q++)
        CHECK_MSG(param(c, zero[q], 0) == 0, "%s is not 0: the test's PiG does not do it",
                  zero[q]);
    double iad = param(c, "InterAsisDistance", 0);
    double leg[2] = {side_param(c, 0, "LegLength", 0), side_param(c, 1, "LegLength", 0)};
    double mll = (leg[0] + leg[1]) / 2, cc = 0.115 * mll - 15.3;
    const double theta = 0.500000178813934, beta = 0.314000427722931;
    k->pelvis = malloc(n * sizeof *k->pelvis);
    for (int s = 0; s < 2; s++) {
        for (int j = 0; j < 3; j++) {
            k->seg[s][j] = malloc(n * sizeof(geom_frame));
            k->jc[s][j] = malloc(n * 3 * sizeof(double));
        }
    }
    double *thi[2], *kne[2], *tib[2], *ank[2], *toe[2];
    for (int s = 0; s < 2; s++) {
        thi[s] = side_traj(c, s, "THI");
        kne[s] = side_traj(c, s, "KNE");
        tib[s] = side_traj(c, s, "TIB");
        ank[s] = side_traj(c, s, "ANK");
        toe[s] = side_traj(c, s, "TOE");
    }
    int ok = lasi && rasi && (has_sacr || (lpsi && rpsi)) && k->pelvis;
    for (int s = 0; s < 2; s++)
        ok = ok && thi[s] && kne[s] && tib[s] && ank[s] && toe[s] && k->seg[s][2] &&
             k->jc[s][2] && k->seg[s][0] && k->seg[s][1] && k->jc[s][0] && k->jc[s][1];
    CHECK_MSG(ok, "PiG markers missing (or out of memory)");
    for (size_t i = 0; ok && i < n; i++) {
        geom_frame *pel = &k->pelvis[i];
        double o[3], sa[3], y[3], d[3];
        v3_mid(o, lasi + 3 * i, rasi + 3 * i);
        if (has_sacr)
            v3_copy(sa, sacr + 3 * i);
        else
            v3_mid(sa, lpsi + 3 * i, rpsi + 3 * i);
        v3_sub(d, lasi + 3 * i, rasi + 3 * i);
        v3_unit(y, d);
        v3_sub(d, o, sa);
        v3_axpy(d, d, -v3_dot(d, y), y);
        v3_copy(pel->o, o);
        v3_unit(pel->ax[0], d);
        v3_copy(pel->ax[1], y);
        v3_cross(pel->ax[2], pel->ax[0], pel->ax[1]);
        for (int s = 0; s < 2; s++) {
            double at = side_param(c, s, "AsisTrocanterDistance", 0);
            if (at == 0)
                at = 0.1288 * leg[s] - 48.56;
            double lx = -(at + r) * cos(beta) + cc * cos(theta) * sin(beta);
            double ly = (s == 0 ? 1 : -1) * (iad / 2 - cc * sin(theta));
            double lz = -(at + r) * sin(beta) - cc * cos(theta) * cos(beta);
            double *hjc = k->jc[s][HJC] + 3 * i, *kjc = k->jc[s][KJC] + 3 * i,
                   *ajc = k->jc[s][AJC] + 3 * i;
            for (int a = 0; a < 3; a++)
                hjc[a] = o[a] + lx * pel->ax[0][a] + ly * pel->ax[1][a] + lz * pel->ax[2][a];
            /* femur */
            geom_chord(kjc, side_param(c, s, "KneeWidth", 0) / 2 + r, kne[s] + 3 * i, hjc,
                       thi[s] + 3 * i);
            geom_frame *fe = &k->seg[s][FEMUR][i];
            double z[3], x[3], w[3];
            v3_sub(d, hjc, kjc);
            v3_unit(z, d);
            v3_sub(w, kne[s] + 3 * i, hjc);
            if (s == 1)
                v3_cross(x, z, w);
            else
                v3_cross(x, w, z);
            v3_copy(fe->o, kjc);
            v3_unit(fe->ax[0], x);
            v3_copy(fe->ax[2], z);
            v3_cross(fe->ax[1], z, fe->ax[0]);
            /* tibia */
            geom_chord(ajc, side_param(c, s, "AnkleWidth", 0) / 2 + r, ank[s] + 3 * i, kjc,
                       tib[s] + 3 * i);
            geom_frame *ti = &k->seg[s][TIBIA][i];
            v3_sub(d, kjc, ajc);
            v3_unit(z, d);
            v3_sub(w, tib[s] + 3 * i, ank[s] + 3 * i);
            if (s == 1)
                v3_cross(x, z, w);
            else
                v3_cross(x, w, z);
            v3_copy(ti->o, ajc);
            v3_unit(ti->ax[0], x);
            v3_copy(ti->ax[2], z);
            v3_cross(ti->ax[1], z, ti->ax[0]);
            /* uncorrected foot, then the static offsets */
            geom_frame *fo = &k->seg[s][FOOT][i];
            double fz[3], fx[3], fy[3];
            v3_sub(d, ajc, toe[s] + 3 * i);
            v3_unit(fz, d);
            v3_cross(d, ti->ax[1], fz);
            v3_unit(fx, d);
            v3_cross(fy, fz, fx);
            double pf = side_param(c, s, "StaticPlantFlex", 0);
            double ro = side_param(c, s, "StaticRotOff", 0) * (s == 0 ? 1 : -1);
            double x1[3], z1[3];
            for (int a = 0; a < 3; a++) {
                x1[a] = cos(pf) * fx[a] + sin(pf) * fz[a];
                z1[a] = -sin(pf) * fx[a] + cos(pf) * fz[a];
            }
            v3_copy(fo->o, ajc);
            v3_copy(fo->ax[0], x1);
            for (int a = 0; a < 3; a++) {
                fo->ax[1][a] = cos(ro) * fy[a] - sin(ro) * z1[a];
                fo->ax[2][a] = sin(ro) * fy[a] + cos(ro) * z1[a];
            }
        }
    }
    for (int s = 0; s < 2; s++) {
        free(thi[s]);
        free(kne[s]);
        free(tib[s]);
        free(ank[s]);
        free(toe[s]);
    }
    free(lasi);
    free(rasi);
    free(sacr);
    free(lpsi);
    free(rpsi);
}

/* Our kinematics against Vicon's bones: joint centres (mm) and axes (rad). */
static void check_kinematics(const char *base, const kin *k, const kin *b, size_t n)
{
    double jc = 0, ax = 0;
    if (verbose)
        for (int s = 0; s < 2; s++)
            for (int j = 0; j < 3; j++) {
                double m = 0, q = 0;
                for (size_t i = 0; i < n; i++) {
                    double d = v3_dist(k->jc[s][j] + 3 * i, b->jc[s][j] + 3 * i);
                    m = d > m ? d : m;
                    q += d * d;
                }
                printf("    %c%s: max %.2e rms %.2e mm\n", "LR"[s], j == 0 ? "HJC" : j == 1 ? "KJC" : "AJC", m, sqrt(q / (double)n));
            }
    for (size_t i = 0; i < n; i++)
        for (int s = 0; s < 2; s++)
            for (int j = 0; j < 3; j++) {
                double d = v3_dist(k->jc[s][j] + 3 * i, b->jc[s][j] + 3 * i);
                if (d > jc)
                    jc = d;
                for (int a = 0; a < 3; a++) {
                    double e[3];
                    v3_sub(e, k->seg[s][j][i].ax[a], b->seg[s][j][i].ax[a]);
                    if (v3_norm(e) > ax)
                        ax = v3_norm(e);
                }
            }
    printf("  kinematics vs Vicon's bones: joint centres %.1e mm, axes %.1e rad\n", jc, ax);
    CHECK_MSG(jc <= TOL_JC && ax <= TOL_AXIS, "%s: kinematics off Vicon's bones: %.3g mm, %.3g rad",
              base, jc, ax);
}

/* ---- ground wrench and stance ----------------------------------------------- */

/* The surface centres of the plates (mm), at most 8. */
static size_t plate_centres(const ofm_c3d *c, double centre[8][3])
{
    double used = 0;
    if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "USED", 0, &used) != 0)
        return 0;
    size_t np = used > 8 ? 8 : (size_t)used;
    for (size_t k = 0; k < np; k++)
        for (int a = 0; a < 3; a++) {
            double s = 0, v = 0;
            for (size_t q = 0; q < 4; q++) {
                CHECK(ofm_c3d_param_number(c, "FORCE_PLATFORM", "CORNERS", k * 12 + q * 3 + a,
                                           &v) == 0);
                s += v;
            }
            centre[k][a] = s / 4.0;
        }
    return np;
}

/* The point Vicon's GRM is about, per frame: each run of valid GRF frames is
 * one contact with one plate, the plate whose centre is nearest the foot's
 * centre of mass over the run (horizontally). */
static void moment_points(size_t n, const double *grf, const kin *k, int s, const double cen[8][3],
                          size_t np, double *at)
{
    for (size_t i = 0; i < n * 3; i++)
        at[i] = NAN;
    for (size_t i = 0; i < n;) {
        if (isnan(grf[3 * i])) {
            i++;
            continue;
        }
        size_t j = i;
        double m[2] = {0, 0};
        for (; j < n && !isnan(grf[3 * j]); j++)
            for (int a = 0; a < 2; a++)
                m[a] += k->jc[s][AJC][3 * j + a] -
                        0.5 * k->foot_length[s] * k->seg[s][FOOT][j].ax[2][a];
        size_t best = 0;
        double bd = INFINITY;
        for (size_t p = 0; p < np; p++) {
            double dx = m[0] / (double)(j - i) - cen[p][0], dy = m[1] / (double)(j - i) - cen[p][1];
            if (dx * dx + dy * dy < bd) {
                bd = dx * dx + dy * dy;
                best = p;
            }
        }
        if (verbose)
            printf("    %c contact frames %zu..%zu: plate %zu\n", "LR"[s], i, j - 1, best + 1);
        for (size_t q = i; q < j; q++)
            v3_copy(at + 3 * q, cen[best]);
        i = j;
    }
}

/* Complete stances (a Foot Strike and the next Foot Off) of one side as
 * event positions (ofm_kin_event_position); at most cap. */
static size_t stances(const ofm_events *ev, ofm_event_context side, const ofm_c3d *c,
                      double (*st)[2], size_t cap)
{
    size_t ns = 0;
    double open = NAN;
    for (size_t k = 0; k < ev->n; k++) {
        const ofm_event *e = &ev->ev[k];
        if (e->context != side)
            continue;
        double x = ofm_kin_event_position_rule(ofm_grf_ngrf_legacy(c, NULL, 0), e->time,
                                               c->point_rate, c->first_frame);
        ofm_event_kind kind = ofm_event_kind_of(e);
        if (kind == OFM_EVENT_FOOT_STRIKE) {
            open = x;
        } else if (kind == OFM_EVENT_FOOT_OFF) {
            if (!isnan(open) && ns < cap) {
                st[ns][0] = open;
                st[ns][1] = x;
                ns++;
            }
            open = NAN;
        }
    }
    return ns;
}

/* ---- comparison ------------------------------------------------------------- */

/* Ours against Vicon's channel (n * 3, NaN = invalid): validity mismatches
 * returned (all but the frame `known`), *mx and *rms over the frames valid
 * in both. */
static long compare(const double *ours, const double *vic, size_t n, long known, double *mx,
                    double *rms, const char *what)
{
    long mis = 0, nb = 0;
    double m = 0, s = 0;
    for (size_t i = 0; i < n; i++) {
        int a = !isnan(ours[3 * i]), b = vic && !isnan(vic[3 * i]);
        if (a != b) {
            if (verbose && (long)i == known)
                printf("      %s frame %zu: ours %s, Vicon's %s (known)\n", what, i,
                       a ? "valid" : "invalid", b ? "valid" : "invalid");
            if ((long)i != known) {
                if (verbose && mis < 6)
                    printf("      %s frame %zu: ours %s, Vicon's %s\n", what, i,
                           a ? "valid" : "invalid", b ? "valid" : "invalid");
                mis++;
            }
            continue;
        }
        if (!a)
            continue;
        for (int k = 0; k < 3; k++) {
            double d = fabs(ours[3 * i + k] - vic[3 * i + k]);
            if (d > m) {
                m = d;
                if (verbose > 1)
                    printf("      %s max %.3g at frame %zu, %c (ours %.7g, Vicon %.7g)\n", what,
                           d, i, "xyz"[k], ours[3 * i + k], vic[3 * i + k]);
            }
            s += d * d;
        }
        nb += 3;
    }
    *mx = m;
    *rms = nb ? sqrt(s / (double)nb) : 0.0;
    return mis;
}

/* Progression axis (PIG_NOTES 9.7): LASI travel > 800 mm: the signed lab
 * X or Y of the larger component; else the one the pelvis faces. */
static void progression(const ofm_c3d *c, const geom_frame *pelvis, double x[3])
{
    double *lasi = trajectory(c, "LASI", 1.0), d[2] = {0, 0};
    long f0 = -1, f1 = -1;
    for (size_t i = 0; lasi && i < c->nframes; i++)
        if (!isnan(lasi[3 * i])) {
            if (f0 < 0)
                f0 = (long)i;
            f1 = (long)i;
        }
    if (f0 >= 0)
        for (int k = 0; k < 2; k++)
            d[k] = lasi[3 * f1 + k] - lasi[3 * f0 + k];
    if (!(hypot(d[0], d[1]) > 800.0)) {
        d[0] = pelvis[c->nframes / 2].ax[0][0];
        d[1] = pelvis[c->nframes / 2].ax[0][1];
    }
    x[0] = x[1] = x[2] = 0;
    if (fabs(d[0]) >= fabs(d[1]))
        x[0] = d[0] > 0 ? 1 : -1;
    else
        x[1] = d[1] > 0 ? 1 : -1;
    free(lasi);
}

/* L/RNormalisedGRF from our GRF (g) or Vicon's (g NULL), the x axis by
 * grf.h's rule on the file's software version. */
static void check_normalised_grf(const trial *t, const ofm_c3d *c, const geom_frame *pelvis,
                                 const ofm_grf *g, double bm)
{
    const char *base = strrchr(t->rel, '/') + 1;
    double px[3], x[3];
    progression(c, pelvis, px);
    ofm_grf_ngrf_axis(px, ofm_grf_ngrf_legacy(c, NULL, 0), x);
    for (int side = 0; side < 2; side++) {
        double *vic = side_traj(c, side, "NormalisedGRF");
        double *f = side_traj(c, side, "GroundReactionForce");
        if (g && f)
            ofm_grf_channels(g, side, bm, f, NULL);
        if (vic && f) {
            ofm_kin_normalised_grf(c->nframes, f, x, side, f);
            double mx, rms;
            long mis = compare(f, vic, c->nframes, -1, &mx, &rms, "NormalisedGRF");
            printf("  %cNormalisedGRF max %.2e rms %.2e mismatches %ld (x = lab %+g %+g)\n",
                   "LR"[side], mx, rms, mis, x[0], x[1]);
            CHECK_MSG(mis == 0 && mx <= TOL_NGRF, "%s %cNormalisedGRF: max %.3g, %ld mismatches",
                      base, "LR"[side], mx, mis);
            if (mx > worst_ngrf[side])
                worst_ngrf[side] = mx;
        }
        free(vic);
        free(f);
    }
}

/* Our L/RGroundReactionForce and L/RGroundReactionMoment against Vicon's. */
static void check_ground(const trial *t, const ofm_c3d *c, const ofm_grf *g, double bm)
{
    const char *base = strrchr(t->rel, '/') + 1;
    size_t n = c->nframes;
    double *ours[2] = {malloc(n * 3 * sizeof(double)), malloc(n * 3 * sizeof(double))};
    for (int side = 0; side < 2 && ours[0] && ours[1]; side++) {
        ofm_grf_channels(g, side, bm, ours[0], ours[1]);
        for (int q = 0; q < 2; q++) {
            double *vic = side_traj(c, side, q ? "GroundReactionMoment" : "GroundReactionForce");
            double mx, rms;
            long mis = compare(ours[q], vic, n, -1, &mx, &rms, "GroundReaction");
            printf("  %cGroundReaction%s max %.2e rms %.2e mismatches %ld\n", "LR"[side],
                   q ? "Moment" : "Force ", mx, rms, mis);
            CHECK_MSG(vic && mis == 0 && mx <= (q ? TOL_GRM : TOL_GRF),
                      "%s %cGroundReaction%s: max %.3g, %ld mismatches", base, "LR"[side],
                      q ? "Moment" : "Force", mx, mis);
            if (mx > worst_grf[side][q])
                worst_grf[side][q] = mx;
            free(vic);
        }
    }
    free(ours[0]);
    free(ours[1]);
}

/* ---- one trial ---------------------------------------------------------------- */

static void run_trial(const trial *t)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    const char *base = strrchr(t->rel, '/') + 1;
    if (ofm_c3d_read(test_shared_path(t->rel), &c, &err) != 0) {
        CHECK_MSG(0, "%s: %s", t->rel, err.msg);
        return;
    }
    size_t n = c->nframes;
    double bm = param(c, "Bodymass", 0);
    CHECK(bm > 0);
    printf("%s: %zu frames, %g Hz, Bodymass %g kg\n", base, n, c->point_rate, bm);

    kin bones, k;
    memset(&bones, 0, sizeof bones);
    memset(&k, 0, sizeof k);
    kin_from_bones(c, &bones);
    CHECK_MSG(kin_complete(&bones), "%s: PiG bones missing", base);
    if (use_bones) {
        k = bones;
        memset(&bones, 0, sizeof bones);
    } else {
        kin_from_markers(c, t->radius, &k);
        k.foot_length[0] = bones.foot_length[0];
        k.foot_length[1] = bones.foot_length[1];
        if (kin_complete(&k) && kin_complete(&bones))
            check_kinematics(base, &k, &bones, n);
    }
    ofm_events ev;
    CHECK(ofm_events_read(c, &ev, &err) == 0);
    double centre[8][3];
    size_t nplates = plate_centres(c, centre);

    ofm_kin_input in;
    memset(&in, 0, sizeof in);
    in.nframes = n;
    in.rate = c->point_rate;
    in.bodymass = bm;
    in.pelvis = k.pelvis;
    double *grf[2] = {0}, *grm[2] = {0}, *at[2] = {0};
    unsigned char *stance[2] = {0};
    /* our ground reaction: the plates, the automatic assignment, our AJC */
    ofm_grf ground;
    memset(&ground, 0, sizeof ground);
    int have_grf = 0;
    if (!vicon_grf && nplates > 0 && kin_complete(&k)) {
        ofm_plates ps;
        ofm_grf_report rep;
        const double *ajc[2] = {k.jc[0][AJC], k.jc[1][AJC]};
        CHECK(ofm_plates_read(c, &ps, &err) == 0);
        have_grf = ofm_grf_compute(c, &ps, ajc, NULL, &ground, &rep, &err) == 0;
        CHECK_MSG(have_grf, "%s: %s", base, err.msg);
        if (have_grf)
            printf("  %s\n", rep.summary);
        CHECK_MSG(have_grf && rep.nundecided == 0, "%s: the automatic assignment left %zu "
                  "contacts undecided", base, rep.nundecided);
        ofm_plates_free(&ps);
    }
    for (int s = 0; s < 2 && kin_complete(&k); s++) {
        ofm_kin_leg *lg = &in.leg[s];
        lg->femur = k.seg[s][FEMUR];
        lg->tibia = k.seg[s][TIBIA];
        lg->foot = k.seg[s][FOOT];
        lg->hjc = k.jc[s][HJC];
        lg->kjc = k.jc[s][KJC];
        lg->ajc = k.jc[s][AJC];
        lg->foot_length = k.foot_length[s];
        if (vicon_grf) {
            char name[40];
            snprintf(name, sizeof name, "%cGroundReactionForce", "LR"[s]);
            grf[s] = trajectory(c, name, bm);
            snprintf(name, sizeof name, "%cGroundReactionMoment", "LR"[s]);
            grm[s] = trajectory(c, name, bm);
            if (grf[s] && grm[s] && nplates > 0) {
                at[s] = malloc(n * 3 * sizeof **at);
                moment_points(n, grf[s], &k, s, (const double(*)[3])centre, nplates, at[s]);
                lg->grf = grf[s];
                lg->grm = grm[s];
                lg->grm_at = at[s];
            }
        } else if (have_grf) {
            lg->grf = ground.force[s];
            lg->grm = ground.moment[s];
            lg->grm_at = ground.at[s];
        }
        double st[64][2];
        size_t ns = stances(&ev, s == 0 ? OFM_CONTEXT_LEFT : OFM_CONTEXT_RIGHT, c, st, 64);
        stance[s] = calloc(n, 1);
        ofm_kin_stance_frames(n, (const double(*)[2])st, ns, stance[s]);
        if (verbose)
            for (size_t q = 0; q < ns; q++)
                printf("    %c stance %.7f .. %.7f\n", "LR"[s], st[q][0], st[q][1]);
        lg->stance = stance[s];
    }

    double *out[OFM_KIN_NCHANNELS];
    for (size_t ch = 0; ch < OFM_KIN_NCHANNELS; ch++)
        out[ch] = malloc(n * 3 * sizeof **out);
    CHECK(kin_complete(&k) && ofm_kinetics_run(&in, out, &err) == 0);
    for (size_t ch = 0; ch < OFM_KIN_NCHANNELS && kin_complete(&k); ch++) {
        const char *name = ofm_kin_channel_name(ch);
        double *vic = trajectory(c, name, 1.0), mx, rms;
        long known = t->known_mis_frame[ch / 9];
        long mis = compare(out[ch], vic, n, known, &mx, &rms, name);
        double tol = tol_max[ch % 3];
        printf("  %-13s max %.2e rms %.2e mismatches %ld%s\n", name, mx, rms, mis,
               known >= 0 ? " (+1 known)" : "");
        CHECK_MSG(vic != NULL, "%s lacks %s", base, name);
        if (!use_bones) {
            CHECK_MSG(mis == 0, "%s %s: %ld frames valid on one side only", base, name, mis);
            CHECK_MSG(mx <= tol, "%s %s: max error %.3g > %.3g", base, name, mx, tol);
            if (known >= 0)
                CHECK_MSG(isnan(out[ch][3 * known]) != isnan(vic[3 * known]),
                          "%s %s: the known mismatch at frame %ld is gone: update the test and "
                          "docs/kinetics.md", base, name, known);
        }
        if (mx > worst_max[ch])
            worst_max[ch] = mx;
        if (rms > worst_rms[ch])
            worst_rms[ch] = rms;
        total_mis[ch] += mis;
        free(vic);
    }
    if (nplates > 0)
        check_normalised_grf(t, c, k.pelvis, have_grf ? &ground : NULL, bm);
    if (have_grf)
        check_ground(t, c, &ground, bm);
    ofm_grf_free(&ground);

    for (size_t ch = 0; ch < OFM_KIN_NCHANNELS; ch++)
        free(out[ch]);
    for (int s = 0; s < 2; s++) {
        free(grf[s]);
        free(grm[s]);
        free(at[s]);
        free(stance[s]);
    }
    kin_free(&k);
    kin_free(&bones);
    ofm_events_free(&ev);
    ofm_c3d_free(c);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("needs ../shared (Vicon-processed trials of data/events/ and "
                  "data/openofm/Default/)");
    const char *v = getenv("OFM_KIN_VERBOSE");
    verbose = v ? atoi(v) : 0;
    use_bones = getenv("OFM_KIN_BONES") != NULL;
    const char *gs = getenv("OFM_KIN_GRF");
    vicon_grf = gs && strcmp(gs, "vicon") == 0;
    for (size_t k = 0; k < NTRIALS; k++)
        run_trial(&trials[k]);
    printf("\nworst over %zu trials (max / RMS over x, y, z; N/kg, N.mm/kg, W/kg), "
           "kinematics from %s, ground reaction from %s:\n",
           NTRIALS, use_bones ? "Vicon's bones (not asserted)" : "the markers",
           vicon_grf ? "Vicon's GRF/GRM" : "our force plates");
    for (size_t ch = 0; ch < OFM_KIN_NCHANNELS; ch++)
        printf("  %-13s %.2e / %.2e  mismatches %ld\n", ofm_kin_channel_name(ch), worst_max[ch],
               worst_rms[ch], total_mis[ch]);
    for (int side = 0; side < 2; side++)
        printf("  %cNormalisedGRF %.2e\n", "LR"[side], worst_ngrf[side]);
    for (int side = 0; side < 2 && !vicon_grf; side++)
        printf("  %cGroundReactionForce %.2e  %cGroundReactionMoment %.2e\n", "LR"[side],
               worst_grf[side][0], "LR"[side], worst_grf[side][1]);
    return test_finish();
}
