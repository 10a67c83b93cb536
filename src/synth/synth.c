/*
 * synth.c — synthetic static and walking trials with known joint angles
 * (see ofm/synth.h and docs/synthetic.md).
 *
 * Everything is first built in "heading" coordinates (x forward, y up,
 * z to the subject's right), then turned into the lab by the walking
 * direction. A segment pose is an origin and a rotation matrix whose
 * columns are the segment's OFM v1.1 anatomical axes (x anterior, y
 * proximal/up, z to the right); markers are fixed in those coordinates.
 * The module keeps its own small matrix helpers on purpose: the truth it
 * produces must not share code with the model it is used to test.
 */
#include "ofm/synth.h"
#include "util/detmath.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* ---- small linear algebra ---------------------------------------------- */

typedef double m3[3][3];

static void m3_identity(m3 r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[i][j] = i == j;
}

static void m3_copy(m3 out, const m3 a)
{
    memcpy(out, a, sizeof(m3));
}

static void m3_mul(m3 out, const m3 a, const m3 b)
{
    m3 t;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    memcpy(out, t, sizeof t);
}

/* out = a^T b */
static void m3_tmul(m3 out, const m3 a, const m3 b)
{
    m3 t;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[i][j] = a[0][i] * b[0][j] + a[1][i] * b[1][j] + a[2][i] * b[2][j];
    memcpy(out, t, sizeof t);
}

static void m3_apply(double out[3], const m3 r, const double v[3])
{
    double t[3];
    for (int i = 0; i < 3; i++)
        t[i] = r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2];
    memcpy(out, t, sizeof t);
}

/* Right-handed rotation by deg about coordinate axis ax (0 x, 1 y, 2 z). */
static void m3_rot(m3 r, int ax, double deg)
{
    double c = dm_cos(deg * DEG), s = dm_sin(deg * DEG);
    int i = (ax + 1) % 3, j = (ax + 2) % 3;
    m3_identity(r);
    r[i][i] = c;
    r[i][j] = -s;
    r[j][i] = s;
    r[j][j] = c;
}

/* r = R_a1(d1) R_a2(d2) R_a3(d3) (intrinsic sequence a1, a2', a3''). */
static void m3_seq(m3 r, int a1, double d1, int a2, double d2, int a3,
                   double d3)
{
    m3 t;
    m3_rot(r, a1, d1);
    m3_rot(t, a2, d2);
    m3_mul(r, r, t);
    m3_rot(t, a3, d3);
    m3_mul(r, r, t);
}

/* Decompositions used for the truth (own code, not the model's). */
static void cardan_zyx(double out[3], const m3 m)
{
    out[0] = dm_atan2(m[1][0], m[0][0]) / DEG;
    double s = -m[2][0];
    out[1] = dm_asin(s > 1 ? 1 : s < -1 ? -1 : s) / DEG;
    out[2] = dm_atan2(m[2][1], m[2][2]) / DEG;
}

static void cardan_zxy(double out[3], const m3 m)
{
    out[0] = dm_atan2(-m[0][1], m[1][1]) / DEG;
    double s = m[2][1];
    out[1] = dm_asin(s > 1 ? 1 : s < -1 ? -1 : s) / DEG;
    out[2] = dm_atan2(-m[2][0], m[2][2]) / DEG;
}

const char *ofm_synth_pig_name(int j)
{
    static const char *const names[OFM_SYNTH_NPIG] = {
        "PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles", "FootProgressAngles"};
    return j >= 0 && j < OFM_SYNTH_NPIG ? names[j] : "";
}

/* ---- private noise generator (splitmix64 + Box-Muller) ----------------- */

typedef struct prng {
    uint64_t s;
    int have;
    double spare;
} prng;

static uint64_t prng_next(prng *g)
{
    uint64_t z = (g->s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* uniform in (0, 1) */
static double prng_uniform(prng *g)
{
    return ((double)(prng_next(g) >> 11) + 0.5) / 9007199254740992.0;
}

static double prng_gauss(prng *g)
{
    if (g->have) {
        g->have = 0;
        return g->spare;
    }
    double u = prng_uniform(g), v = prng_uniform(g);
    double r = sqrt(-2.0 * dm_log(u));
    g->spare = r * dm_sin(2 * PI * v);
    g->have = 1;
    return r * dm_cos(2 * PI * v);
}

/* ---- the synthetic subject ---------------------------------------------
 * Dimensions in mm, segment coordinates (x anterior, y up, z right). `s`
 * below is +1 for the right side and -1 for the left: lateral = s * z. */

#define MD_DEFAULT 14.0
#define PELVIS_HEIGHT 950.0
#define IAD 250.0          /* inter-ASIS distance */
#define LEG_LENGTH 900.0
#define THIGH 420.0        /* hip centre to knee centre */
#define TIBIA 410.0        /* knee centre to midMAL */
#define KNEE_HALF 55.0     /* knee centre to KNE marker centre */
#define ANKLE_HALF 36.0    /* midMAL to ANK/MMA marker centres */

typedef struct subject {
    double md;             /* marker diameter */
    double r;              /* marker radius */
    double flat[2];        /* HindFootFlat turn of the hindfoot about its z */
    double pig_plantflex[2]; /* PiG's StaticPlantFlex of the static pose, rad */
    double pig_rotoff[2];  /* the turn about the foot x it implies, rad (=
                              LStaticRotOff, = -RStaticRotOff) */
} subject;

/* Davis' hip centre in the pelvis frame (x forward, y up, z right here):
 * by default with Plug-in Gait's constants theta = 0.5 rad, beta = 0.314
 * rad as Vicon stores them (float32 values) and marker radius md / 2
 * (docs/model-pig.md), so that PiG finds the hip where the thigh starts;
 * with bb the OFM v1.0 BodyBuilder model's 28.4 and 18 deg (0.39 mm away
 * with these subject values). */
#define PIG_THETA_RAD 0.500000178813934
#define PIG_BETA_RAD 0.314000427722931
static void davis_hip(double out[3], double md, int s, int bb)
{
    double C = LEG_LENGTH * 0.115 - 15.3;
    double atd = 0.1288 * LEG_LENGTH - 48.56;
    double beta = bb ? 18.0 * DEG : PIG_BETA_RAD, theta = bb ? 28.4 * DEG : PIG_THETA_RAD;
    double mm = md / 2;
    double fwd = C * dm_cos(theta) * dm_sin(beta) - (atd + mm) * dm_cos(beta);
    double lat = C * dm_sin(theta) - IAD / 2; /* negative: towards the midline */
    double up = -C * dm_cos(theta) * dm_cos(beta) - (atd + mm) * dm_sin(beta);
    out[0] = fwd;
    out[1] = up;
    out[2] = -s * lat; /* right hip at +z */
}

/* One side's segment poses in heading coordinates. */
typedef struct pose {
    double o_pel[3];
    m3 r_pel;
    double hjc[3];
    m3 r_thigh;
    double kjc[3];
    m3 r_tib;
    double ajc[3];         /* midMAL */
    m3 r_hf;
    double hee[3];
    m3 r_ff;
    double toe0[3];        /* projTOE, forefoot origin */
    m3 r_hx;               /* hallux frame relabelled (long axis = x) */
    double d1m[3];
} pose;

/* Gait-like series: mean + a1 sin(ph + p1) + a2 sin(2 ph + p2), degrees. */
typedef struct wave {
    double mean, a1, p1, a2, p2;
} wave;

static double wave_at(const wave *w, double ph, double amp)
{
    return amp * (w->mean + w->a1 * dm_sin(ph + w->p1) + w->a2 * dm_sin(2 * ph + w->p2));
}

/* hip flexion/adduction/rotation, knee flexion, shank rotation extra */
static const wave W_HIP[3] = {{10, 24, 0.3, 3, 0.5}, {1, 4, -0.6, 0, 0}, {-2, 6, 1.0, 0, 0}};
static const wave W_KNEE = {30, 27, -1.0, 4, 0.2};
static const wave W_SHANK_ROT = {0, 4, 0.4, 0, 0};
static const wave W_KNEE_ADD = {1, 2, 0.7, 0, 0}; /* varus (distal end medial) */
/* HFTBA, FFHFA, HXFFA in the output convention (X, Y, Z) */
static const wave W_HFTB[3] = {{2, 11, 0.5, 4, 0.1}, {3, 4, -0.8, 0, 0}, {-2, 5, 1.4, 0, 0}};
static const wave W_FFHF[3] = {{-4, 7, 2.0, 0, 0}, {5, 4, 0.2, 0, 0}, {0, 3, -0.4, 0, 0}};
static const wave W_HXFF[2] = {{15, 20, -1.0, 6, 0.3}, {-2, 4, 0.9, 0, 0}};

/* Left side: coronal and transverse raw angles carry the opposite sign of
 * the output convention (ofm/synth.h); sl = -1 on the left. */
static void build_pose(pose *p, int side, double t, double ph, int still,
                       const ofm_synth_opts *o, const subject *sj)
{
    int s = side == OFM_RIGHT ? 1 : -1;
    double sl = s, amp = still ? 0 : o->amplitude;
    m3 r;
    /* pelvis origin (mid-ASIS): moving forward with a small bob and sway */
    p->o_pel[0] = still ? 0 : o->speed * t;
    p->o_pel[1] = PELVIS_HEIGHT + (still ? 0 : 12 * dm_sin(2 * ph));
    p->o_pel[2] = still ? 0 : 15 * dm_sin(ph);
    /* pelvis: yaw about the vertical, then anterior tilt (front down:
     * about -z) about the hip centres' midpoint, so that the hips stay
     * where the yawing pelvis puts them, and a little obliquity (about x:
     * the right side down for a positive angle); the thighs follow the yaw
     * only, so the legs move in the lab as without tilt and obliquity */
    m3 r_yaw;
    m3_rot(r_yaw, 1, still ? 0 : 3 * dm_sin(ph));
    if (still || !o->pig_motion)
        m3_copy(p->r_pel, r_yaw);
    else
        m3_seq(p->r_pel, 1, 3 * dm_sin(ph), 2, -(8 + 2 * dm_sin(2 * ph + 0.4)), 0,
               3 * dm_sin(ph + 0.3));
    double h[3], hm[3], a[3], b[3];
    davis_hip(h, sj->md, s, o->bodybuilder_hip);
    hm[0] = h[0], hm[1] = h[1], hm[2] = 0;
    m3_apply(a, r_yaw, hm);
    m3_apply(b, p->r_pel, hm);
    for (int i = 0; i < 3; i++)
        p->o_pel[i] += a[i] - b[i];
    m3_apply(h, p->r_pel, h);
    for (int i = 0; i < 3; i++)
        p->hjc[i] = p->o_pel[i] + h[i];
    /* thigh: flexion about z, adduction about x, rotation about y */
    double phs = side == OFM_RIGHT ? ph : ph + PI;
    m3_seq(r, 2, wave_at(&W_HIP[0], phs, amp), 0, -sl * wave_at(&W_HIP[1], phs, amp),
           1, sl * wave_at(&W_HIP[2], phs, amp));
    m3_mul(p->r_thigh, r_yaw, r);
    double v[3] = {0, -THIGH, 0};
    m3_apply(v, p->r_thigh, v);
    for (int i = 0; i < 3; i++)
        p->kjc[i] = p->hjc[i] + v[i];
    /* shank: knee flexion (distal end backwards), a little rotation and
     * varus */
    double knee = still ? 0 : o->amplitude * (W_KNEE.mean + W_KNEE.a1 * dm_sin(phs + W_KNEE.p1) +
                                              W_KNEE.a2 * dm_sin(2 * phs + W_KNEE.p2));
    m3_seq(r, 2, -knee, 1, sl * wave_at(&W_SHANK_ROT, phs, amp), 0,
           o->pig_motion ? -sl * wave_at(&W_KNEE_ADD, phs, amp) : 0);
    m3_mul(p->r_tib, p->r_thigh, r);
    double w[3] = {0, -TIBIA, 0};
    m3_apply(w, p->r_tib, w);
    for (int i = 0; i < 3; i++)
        p->ajc[i] = p->kjc[i] + w[i];
    /* hindfoot about the ankle centre: HFTBA = zyx of tibia^T hindfoot */
    if (still)
        m3_seq(r, 2, o->static_hindfoot[0], 1, sl * o->static_hindfoot[1], 0,
               sl * o->static_hindfoot[2]);
    else
        m3_seq(r, 2, wave_at(&W_HFTB[0], phs, amp), 1, sl * wave_at(&W_HFTB[1], phs, amp),
               0, sl * wave_at(&W_HFTB[2], phs, amp));
    m3_mul(p->r_hf, p->r_tib, r);
    double a2h[3] = {-55, -60, 0}; /* HEE from the ankle centre */
    m3_apply(a2h, p->r_hf, a2h);
    for (int i = 0; i < 3; i++)
        p->hee[i] = p->ajc[i] + a2h[i];
    /* forefoot about the midtarsal point (HF (100, 15, 0)) */
    m3_seq(r, 2, wave_at(&W_FFHF[0], phs, amp), 1, sl * wave_at(&W_FFHF[1], phs, amp),
           0, sl * wave_at(&W_FFHF[2], phs, amp));
    m3_mul(p->r_ff, p->r_hf, r);
    double mt[3] = {100, 15, 0}, m2t[3] = {95, -15, 0};
    m3_apply(mt, p->r_hf, mt);
    m3_apply(m2t, p->r_ff, m2t);
    for (int i = 0; i < 3; i++)
        p->toe0[i] = p->hee[i] + mt[i] + m2t[i];
    /* hallux about D1M: flexion about the forefoot z, then about the
     * hallux's own medio-lateral axis (no third rotation: v1.1 sees none) */
    double d1[3] = {-5, 0, -s * 32.0};
    m3_apply(d1, p->r_ff, d1);
    for (int i = 0; i < 3; i++)
        p->d1m[i] = p->toe0[i] + d1[i];
    m3_seq(r, 2, wave_at(&W_HXFF[0], phs, amp), 1, sl * wave_at(&W_HXFF[1], phs, amp),
           0, 0);
    m3_mul(p->r_hx, p->r_ff, r);
}

/* Markers of one side (name without side letter, segment-local position).
 * Segment: 0 pelvis (from PEL0), 1 thigh (from HJC), 2 tibia (from midMAL),
 * 3 hindfoot (from HEE), 4 forefoot (from projTOE), 5 hallux (from D1M).
 * Local z values are multiplied by s (lateral positive). */
typedef struct mdef {
    const char *name;
    int seg;
    double x, y, z;
    int static_only;
} mdef;

/* r is added to the P5M lateral offset so that proxFF lands on the
 * forefoot axis: with projP1M at z = -25 and P5M at z = 25 + r the point
 * (d - r)/(2d) of the way from projP1M lies at z = 0 (docs/synthetic.md). */
static const mdef MARKERS[] = {
    {"THI", 1, 0, -230, 75, 0},
    {"KNE", 1, 0, -THIGH, KNEE_HALF, 0}, /* on the knee axis */
    {"TIB", 2, 0, 200, 62, 0},
    {"ANK", 2, 0, 0, ANKLE_HALF, 0},
    {"MMA", 2, 0, 0, -ANKLE_HALF, 1},
    {"HFB", 2, 0, 355, 45, 0},
    {"TUB", 2, 38, 360, 0, 0},
    {"SHN", 2, 32, 190, -12, 0},
    {"HEE", 3, 0, 0, 0, 0},
    {"PCA", 3, -6, 42, 0, 1},
    {"CPG", 3, -42, 22, 9, 0},
    {"STL", 3, 44, 26, -27, 0},
    {"LCA", 3, 44, 26, 27, 0},
    {"TOE", 4, 0, 14, 0, 0},
    {"P1M", 4, -70, 24, -25, 0},
    {"P5M", 4, -70, 0, 25, 0},  /* + marker radius laterally */
    {"D1M", 4, -5, 0, -32, 1},
    {"D5M", 4, -22, 0, 30, 0},
    {"HLX", 5, 32, 0, 0, 0},
};
#define NMARKERS (sizeof MARKERS / sizeof MARKERS[0])
static const char *const PELVIS[] = {"LASI", "RASI", "LPSI", "RPSI"};
static const double PELVIS_LOCAL[4][3] = {
    {0, 0, -IAD / 2}, {0, 0, IAD / 2}, {-160, 0, -48}, {-160, 0, 48}}; /* level: no PiG tilt */

static void marker_pos(double out[3], const mdef *d, const pose *p, int s,
                       const subject *sj)
{
    double l[3] = {d->x, d->y, d->z * s};
    if (strcmp(d->name, "P5M") == 0)
        l[2] += s * sj->r;
    const double *o;
    const double(*r)[3];
    switch (d->seg) {
    case 1: o = p->hjc; r = (const double(*)[3])p->r_thigh; break;
    case 2: o = p->ajc; r = (const double(*)[3])p->r_tib; break;
    case 3: o = p->hee; r = (const double(*)[3])p->r_hf; break;
    case 4: o = p->toe0; r = (const double(*)[3])p->r_ff; break;
    default: o = p->d1m; r = (const double(*)[3])p->r_hx; break;
    }
    m3_apply(out, r, l);
    for (int i = 0; i < 3; i++)
        out[i] += o[i];
}

static const mdef *find_mdef(const char *name)
{
    for (size_t m = 0; m < NMARKERS; m++)
        if (strcmp(MARKERS[m].name, name) == 0)
            return &MARKERS[m];
    return NULL;
}

/* ---- Plug-in Gait's frames and angles of a pose ------------------------
 * Written from PiG's published definitions (docs/model-pig.md), sharing no
 * code with src/pig. PiG's segment axes are x forward, y to the subject's
 * left, z up (the foot: z backwards); here they are columns of a matrix in
 * heading coordinates, where the synthetic segments have x forward, y up,
 * z right: PiG (x, y, z) = synthetic (x, -z, y). */

static void pig_axes(m3 out, const m3 r)
{
    for (int i = 0; i < 3; i++) {
        out[i][0] = r[i][0];
        out[i][1] = -r[i][2];
        out[i][2] = r[i][1];
    }
}

static void v_cross(double o[3], const double a[3], const double b[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    memcpy(o, t, sizeof t);
}

static void v_unit(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++)
        v[i] /= n;
}

static double v_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* PiG's uncorrected foot (origin TOE): z = unit(AJC - TOE), x = unit(y_tib
 * x z), y = z x x; or, with heel set, z = unit(HEE - TOE) (the static
 * calibration's heel-to-toe foot). Columns x, y, z of out. */
static void pig_foot_raw(m3 out, const double ajc_or_hee[3], const double toe[3],
                         const m3 tib)
{
    double z[3], x[3], y[3], ty[3] = {tib[0][1], tib[1][1], tib[2][1]};
    for (int i = 0; i < 3; i++)
        z[i] = ajc_or_hee[i] - toe[i];
    v_unit(z);
    v_cross(x, ty, z);
    v_unit(x);
    v_cross(y, z, x);
    for (int i = 0; i < 3; i++) {
        out[i][0] = x[i];
        out[i][1] = y[i];
        out[i][2] = z[i];
    }
}

/* Cardan YXZ of d in p: M = p^T d = Ry(a) Rx(b) Rz(c), degrees. */
static void pig_yxz(double out[3], const m3 p, const m3 d)
{
    m3 m;
    m3_tmul(m, p, d);
    double s = -m[1][2];
    out[0] = dm_atan2(m[0][2], m[2][2]) / DEG;
    out[1] = dm_asin(s > 1 ? 1 : s < -1 ? -1 : s) / DEG;
    out[2] = dm_atan2(m[1][0], m[1][1]) / DEG;
}


/* PiG's StaticPlantFlex and the foot's turn about its x from the static
 * pose (every static frame is that pose: the mean is the value). */
static void pig_static_offsets(const pose *p, int side, subject *sj)
{
    int s = side == OFM_RIGHT ? 1 : -1;
    double toe[3], hee[3];
    marker_pos(toe, find_mdef("TOE"), p, s, sj);
    marker_pos(hee, find_mdef("HEE"), p, s, sj);
    m3 tib, raw, cor;
    pig_axes(tib, p->r_tib);
    pig_foot_raw(raw, p->ajc, toe, tib);
    pig_foot_raw(cor, hee, toe, tib);
    double zc[3] = {cor[0][2], cor[1][2], cor[2][2]}, q[3];
    for (int k = 0; k < 3; k++) {
        double ax[3] = {raw[0][k], raw[1][k], raw[2][k]};
        q[k] = v_dot(zc, ax);
    }
    sj->pig_rotoff[side] = dm_atan2(q[1], sqrt(q[0] * q[0] + q[2] * q[2]));
    /* atan(-px / pz): pz > 0 (both z point backwards) */
    sj->pig_plantflex[side] = dm_atan2(-q[0], q[2]);
}

/* PiG's dynamic foot: the uncorrected foot turned about its y by
 * StaticPlantFlex, then about the new x by the rotation offset. */
static void pig_foot(m3 out, const pose *p, int side, const subject *sj, const m3 tib)
{
    int s = side == OFM_RIGHT ? 1 : -1;
    double toe[3];
    marker_pos(toe, find_mdef("TOE"), p, s, sj);
    m3 raw;
    pig_foot_raw(raw, p->ajc, toe, tib);
    double cb = dm_cos(sj->pig_plantflex[side]), sb = dm_sin(sj->pig_plantflex[side]);
    double ca = dm_cos(sj->pig_rotoff[side]), sa = dm_sin(sj->pig_rotoff[side]);
    for (int i = 0; i < 3; i++) {
        double x = raw[i][0], y = raw[i][1], z = raw[i][2];
        double x1 = cb * x + sb * z, z1 = -sb * x + cb * z;
        out[i][0] = x1;
        out[i][1] = ca * y - sa * z1;
        out[i][2] = sa * y + ca * z1;
    }
}

/* PiG's angles of one side's pose into truth->pig_truth (frame f), with
 * its sign table (docs/model-pig.md); sl = +1 right, -1 left. */
static void pig_angles(ofm_synth *truth, int side, size_t f, const pose *q,
                       const subject *sj)
{
    double sl = side == OFM_RIGHT ? 1 : -1, a[3];
    m3 lab, pel, fem, tib, foot, id;
    m3_identity(id);
    pig_axes(lab, id); /* progression frame: the walking direction, up */
    pig_axes(pel, q->r_pel);
    pig_axes(fem, q->r_thigh);
    pig_axes(tib, q->r_tib);
    pig_foot(foot, q, side, sj, tib);
    double *o = truth->pig_truth[side][OFM_SYNTH_PIG_PELVIS] + 3 * f;
    pig_yxz(a, lab, pel);
    o[0] = a[0], o[1] = sl * -a[1], o[2] = sl * a[2];
    o = truth->pig_truth[side][OFM_SYNTH_PIG_HIP] + 3 * f;
    pig_yxz(a, pel, fem);
    o[0] = -a[0], o[1] = sl * a[1], o[2] = sl * a[2];
    o = truth->pig_truth[side][OFM_SYNTH_PIG_KNEE] + 3 * f;
    pig_yxz(a, fem, tib);
    o[0] = a[0], o[1] = sl * a[1], o[2] = sl * a[2];
    o = truth->pig_truth[side][OFM_SYNTH_PIG_ANKLE] + 3 * f;
    pig_yxz(a, tib, foot);
    o[0] = -a[0] - 90, o[1] = sl * a[2], o[2] = sl * a[1];
    o = truth->pig_truth[side][OFM_SYNTH_PIG_FOOTPROG] + 3 * f;
    pig_yxz(a, lab, foot);
    o[0] = a[0], o[1] = -sl * a[2], o[2] = sl * a[1];
}


/* Heading -> lab: columns forward, up, right; plus an offset so that the
 * coordinates are of the size real labs have (about 1-2 m). */
static void heading_matrix(m3 h, ofm_synth_direction d)
{
    static const double fwd[4][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    const double *f = fwd[d];
    double u[3] = {0, 0, 1};
    double rt[3] = {f[1] * u[2] - f[2] * u[1], f[2] * u[0] - f[0] * u[2],
                    f[0] * u[1] - f[1] * u[0]};
    for (int i = 0; i < 3; i++) {
        h[i][0] = f[i];
        h[i][1] = u[i];
        h[i][2] = rt[i];
    }
}

static void to_lab(double out[3], const m3 h, const double off[3],
                   const double v[3])
{
    m3_apply(out, h, v);
    for (int i = 0; i < 3; i++)
        out[i] += off[i];
}

void ofm_synth_opts_init(ofm_synth_opts *o)
{
    memset(o, 0, sizeof *o);
    o->direction = OFM_SYNTH_POS_X;
    o->rate = 100;
    o->cycles = 3;
    o->stride_time = 1.1;
    o->speed = 1200;
    o->static_frames = 100;
    o->noise_mm = 0;
    o->seed = 1;
    o->marker_diameter = MD_DEFAULT;
    o->amplitude = 1;
    o->force_plates = 0;
    o->bodymass = 70;
}

const char *ofm_synth_joint_name(int joint)
{
    static const char *const names[OFM_SYNTH_NJOINTS] = {"TIBA", "HFTBA", "FFTBA",
                                                         "FFHFA", "HXFFA"};
    return joint >= 0 && joint < OFM_SYNTH_NJOINTS ? names[joint] : NULL;
}

int ofm_synth_parse_direction(const char *s, ofm_synth_direction *out)
{
    if (!s)
        return -1;
    int neg = 0;
    if (*s == '+' || *s == '-')
        neg = *s++ == '-';
    if ((s[0] == 'x' || s[0] == 'X') && !s[1])
        *out = neg ? OFM_SYNTH_NEG_X : OFM_SYNTH_POS_X;
    else if ((s[0] == 'y' || s[0] == 'Y') && !s[1])
        *out = neg ? OFM_SYNTH_NEG_Y : OFM_SYNTH_POS_Y;
    else
        return -1;
    return 0;
}

const char *ofm_synth_direction_name(ofm_synth_direction d)
{
    static const char *const n[4] = {"+X", "-X", "+Y", "-Y"};
    return (unsigned)d < 4 ? n[d] : "?";
}

void ofm_synth_free(ofm_synth *s)
{
    if (!s)
        return;
    ofm_trial_free(s->stat);
    ofm_trial_free(s->dyn);
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++) {
            free(s->truth[side][j]);
            free(s->truth_hff[side][j]);
        }
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NPIG; j++)
            free(s->pig_truth[side][j]);
    free(s->events);
    free(s->plate_analog);
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NKIN; j++)
            free(s->kin_truth[side][j]);
    for (int side = 0; side < 2; side++)
        free(s->kin_load[side]);
    free(s);
}

/* Heading -> lab of a trial: lab = h v + off. */
static void trial_lab(m3 h, double off[3], int still, const ofm_synth_opts *o)
{
    heading_matrix(h, o->direction);
    double total = still ? 0 : o->cycles * o->stride_time;
    double start = -0.5 * o->speed * total; /* walk centred on the lab */
    double lab_off[3] = {start, 0, 0};
    m3_apply(off, h, lab_off);
    off[0] += 150; /* not centred exactly on an axis */
    off[1] += -80;
}

/* Fill one trial: every frame's poses, all markers, optional noise. */
static int fill_trial(ofm_trial *t, int still, const ofm_synth_opts *o,
                      const subject *sj, prng *g, ofm_synth *truth,
                      ofm_error *err)
{
    m3 h;
    double off[3];
    trial_lab(h, off, still, o);
    /* marker arrays: names in a fixed order */
    size_t nm = 4 + 2 * NMARKERS;
    double *xyz[4 + 2 * NMARKERS];
    size_t k = 0;
    for (int i = 0; i < 4; i++)
        if (!(xyz[k++] = ofm_trial_add_marker(t, PELVIS[i], err)))
            return err ? err->code : OFM_ENOMEM;
    for (int side = 0; side < 2; side++)
        for (size_t m = 0; m < NMARKERS; m++) {
            char name[16];
            if (!still && MARKERS[m].static_only) {
                xyz[k++] = NULL;
                continue;
            }
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', MARKERS[m].name);
            if (!(xyz[k++] = ofm_trial_add_marker(t, name, err)))
                return err ? err->code : OFM_ENOMEM;
        }
    /* ofm_trial_add_marker may move the array: take the pointers again */
    k = 0;
    for (int i = 0; i < 4; i++)
        xyz[k++] = (double *)ofm_trial_marker(t, PELVIS[i]);
    for (int side = 0; side < 2; side++)
        for (size_t m = 0; m < NMARKERS; m++) {
            char name[16];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', MARKERS[m].name);
            xyz[k++] = (still || !MARKERS[m].static_only)
                           ? (double *)ofm_trial_marker(t, name) : NULL;
        }
    for (size_t f = 0; f < t->nframes; f++) {
        double tt = still ? 0 : (double)f / o->rate;
        double ph = still ? 0 : 2 * PI * tt / o->stride_time;
        pose p[2];
        for (int side = 0; side < 2; side++)
            build_pose(&p[side], side, tt, ph, still, o, sj);
        for (int i = 0; i < 4; i++) {
            double v[3];
            m3_apply(v, p[0].r_pel, PELVIS_LOCAL[i]);
            for (int c = 0; c < 3; c++)
                v[c] += p[0].o_pel[c];
            to_lab(xyz[i] + 3 * f, h, off, v);
        }
        k = 4;
        for (int side = 0; side < 2; side++) {
            int s = side == OFM_RIGHT ? 1 : -1;
            for (size_t m = 0; m < NMARKERS; m++, k++) {
                if (!xyz[k])
                    continue;
                double v[3];
                marker_pos(v, &MARKERS[m], &p[side], s, sj);
                to_lab(xyz[k] + 3 * f, h, off, v);
            }
        }
        if (truth) {
            for (int side = 0; side < 2; side++) {
                double sl = side == OFM_RIGHT ? 1 : -1, a[3];
                const pose *q = &p[side];
                m3 m, hl;
                pig_angles(truth, side, f, q, sj);
                /* TIBA: zxy of lab-heading^T tibia; X = -first (forward
                 * inclination of the long axis positive) */
                m3_identity(hl);
                m3_tmul(m, hl, q->r_tib);
                cardan_zxy(a, m);
                double *tr = truth->truth[side][OFM_SYNTH_TIBA] + 3 * f;
                tr[0] = -a[0];
                tr[1] = sl * a[1];
                tr[2] = sl * a[2];
                static const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
                static const int jn[3] = {OFM_SYNTH_HFTBA, OFM_SYNTH_FFTBA, OFM_SYNTH_FFHFA};
                const double(*rs[3])[3] = {(const double(*)[3])q->r_tib,
                                           (const double(*)[3])q->r_hf,
                                           (const double(*)[3])q->r_ff};
                for (int j = 0; j < 3; j++) {
                    m3_tmul(m, rs[pairs[j][0]], rs[pairs[j][1]]);
                    cardan_zyx(a, m);
                    tr = truth->truth[side][jn[j]] + 3 * f;
                    tr[0] = a[0];
                    tr[1] = sl * a[1];
                    tr[2] = sl * a[2];
                }
                m3_tmul(m, q->r_ff, q->r_hx);
                cardan_zyx(a, m);
                tr = truth->truth[side][OFM_SYNTH_HXFFA] + 3 * f;
                tr[0] = a[0];
                tr[1] = sl * a[1];
                tr[2] = 0; /* identically zero by construction */
                /* HindFootFlat: hindfoot frame turned about its z */
                for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
                    memcpy(truth->truth_hff[side][j] + 3 * f, truth->truth[side][j] + 3 * f,
                           3 * sizeof(double));
                m3 hf, rz;
                m3_rot(rz, 2, sj->flat[side]);
                m3_mul(hf, q->r_hf, rz);
                m3_tmul(m, q->r_tib, hf);
                cardan_zyx(a, m);
                tr = truth->truth_hff[side][OFM_SYNTH_HFTBA] + 3 * f;
                tr[0] = a[0];
                tr[1] = sl * a[1];
                tr[2] = sl * a[2];
                m3_tmul(m, hf, q->r_ff);
                cardan_zyx(a, m);
                tr = truth->truth_hff[side][OFM_SYNTH_FFHFA] + 3 * f;
                tr[0] = a[0];
                tr[1] = sl * a[1];
                tr[2] = sl * a[2];
            }
        }
    }
    if (o->noise_mm > 0)
        for (size_t i = 0; i < nm; i++)
            if (xyz[i])
                for (size_t c = 0; c < 3 * t->nframes; c++)
                    xyz[i][c] += o->noise_mm * prng_gauss(g);
    return OFM_OK;
}

/* Forward (subject x) position of HEE (toe = 0) or TOE (toe = 1) of a
 * side relative to the PSIs' midpoint at time t. */
static double foot_forward(int side, int toe, double t, const ofm_synth_opts *o,
                           const subject *sj)
{
    pose p;
    build_pose(&p, side, t, 2 * PI * t / o->stride_time, 0, o, sj);
    const mdef *d = NULL;
    for (size_t m = 0; m < NMARKERS; m++)
        if (strcmp(MARKERS[m].name, toe ? "TOE" : "HEE") == 0)
            d = &MARKERS[m];
    double v[3], a[3], b[3];
    marker_pos(v, d, &p, side == OFM_RIGHT ? 1 : -1, sj);
    m3_apply(a, p.r_pel, PELVIS_LOCAL[2]);
    m3_apply(b, p.r_pel, PELVIS_LOCAL[3]);
    return v[0] - (p.o_pel[0] + 0.5 * (a[0] + b[0]));
}

static int cmp_event(const void *a, const void *b)
{
    const ofm_synth_event *x = a, *y = b;
    return (x->time > y->time) - (x->time < y->time);
}

/* The imposed events: extrema of foot_forward() on a 1 ms grid over the
 * trial's frames, refined by a parabola. */
static int find_events(ofm_synth *s, const ofm_synth_opts *o, const subject *sj,
                       ofm_error *err)
{
    double dt = 1e-3, total = (double)(s->dyn->nframes - 1) / o->rate;
    size_t n = (size_t)floor(total / dt), cap = 0;
    if (o->amplitude <= 0 || o->speed <= 0 || n < 3)
        return OFM_OK;
    for (int side = 0; side < 2; side++)
        for (int toe = 0; toe < 2; toe++) {
            double sign = toe ? -1.0 : 1.0;
            double a = sign * foot_forward(side, toe, 0, o, sj);
            double b = sign * foot_forward(side, toe, dt, o, sj);
            for (size_t i = 2; i <= n; i++) {
                double c = sign * foot_forward(side, toe, (double)i * dt, o, sj);
                if (b > a && b >= c) {
                    double den = a - 2 * b + c, off = den < 0 ? 0.5 * (a - c) / den : 0;
                    if (s->nevents == cap) {
                        size_t nc = cap ? 2 * cap : 32;
                        ofm_synth_event *e = realloc(s->events, nc * sizeof *e);
                        if (!e)
                            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
                        s->events = e;
                        cap = nc;
                    }
                    ofm_synth_event ev = {side, toe, ((double)(i - 1) + off) * dt};
                    s->events[s->nevents++] = ev;
                }
                a = b;
                b = c;
            }
        }
    if (s->nevents)
        qsort(s->events, s->nevents, sizeof *s->events, cmp_event);
    return OFM_OK;
}

/* ---- force plates and the joint kinetics they imply --------------------
 * Two type-2 plates, each under one stance of one foot, carry a ground
 * reaction chosen here (a double-humped vertical force, braking then
 * propulsion, a medial force, a free moment; the centre of pressure moving
 * from the heel to the toe along the foot's floor projection). The imposed
 * kinetics are the Newton-Euler of Plug-in Gait's segment model
 * (docs/kinetics.md: masses, centres of mass, radii of gyration, distal
 * to proximal, expressed in the distal segment with Vicon's sign table) on
 * the generator's exact segment kinematics (derivatives of its poses by
 * central differences over 0.1 ms) and the plates' per-frame load (the
 * centred mean of each frame's analog samples, as Vicon defines it). */

#define G_MS2 9.81
#define KIN_DT 1e-4
#define PLATE_SPF 10

const char *ofm_synth_kin_name(int j)
{
    static const char *const n[OFM_SYNTH_NKIN] = {
        "AnkleForce", "KneeForce", "HipForce", "AnkleMoment", "KneeMoment",
        "HipMoment", "AnklePower", "KneePower", "HipPower"};
    return j >= 0 && j < OFM_SYNTH_NKIN ? n[j] : "";
}

/* One side's PiG segments at time t (heading coordinates, metres). */
typedef struct kseg {
    m3 r[4];           /* pelvis, femur, tibia, foot (PiG axes) */
    double com[3][3];  /* femur, tibia, foot (m) */
    double hjc[3], kjc[3], ajc[3];
} kseg;

static void kin_state(kseg *k, int side, double t, const ofm_synth_opts *o,
                      const subject *sj, double foot_len)
{
    pose p;
    build_pose(&p, side, t, 2 * PI * t / o->stride_time, 0, o, sj);
    pig_axes(k->r[0], p.r_pel);
    pig_axes(k->r[1], p.r_thigh);
    pig_axes(k->r[2], p.r_tib);
    pig_foot(k->r[3], &p, side, sj, k->r[2]);
    for (int i = 0; i < 3; i++) {
        k->hjc[i] = p.hjc[i] / 1000;
        k->kjc[i] = p.kjc[i] / 1000;
        k->ajc[i] = p.ajc[i] / 1000;
        k->com[0][i] = k->kjc[i] + 0.567 * (k->hjc[i] - k->kjc[i]);
        k->com[1][i] = k->ajc[i] + 0.567 * (k->kjc[i] - k->ajc[i]);
        k->com[2][i] = k->ajc[i] - 0.5 * foot_len / 1000 * k->r[3][i][2];
    }
}

/* omega of a rotation from its neighbours at -d and +d (lab = heading). */
static void kin_omega(double w[3], const m3 a, const m3 r, const m3 b, double d)
{
    m3 dr, om;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            dr[i][j] = (b[i][j] - a[i][j]) / (2 * d);
    /* Omega = dR R^T */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            om[i][j] = dr[i][0] * r[j][0] + dr[i][1] * r[j][1] + dr[i][2] * r[j][2];
    w[0] = 0.5 * (om[2][1] - om[1][2]);
    w[1] = 0.5 * (om[0][2] - om[2][0]);
    w[2] = 0.5 * (om[1][0] - om[0][1]);
}

/* The heading-frame wrench of a plate's per-frame load about point q (m):
 * force f (N), moment m (N m). */
typedef struct kwrench {
    double f[3], m_s[3], s[3]; /* force, moment about the sensor, sensor (m) */
} kwrench;

static void kin_about(double m[3], const kwrench *w, const double q[3])
{
    double d[3] = {w->s[0] - q[0], w->s[1] - q[1], w->s[2] - q[2]}, c[3];
    v_cross(c, d, w->f);
    for (int i = 0; i < 3; i++)
        m[i] = w->m_s[i] + c[i];
}

/* The plate's axes in the lab (columns x, y, z) from its corners. */
static void plate_axes(m3 r, const double c[4][3])
{
    double x[3], y[3], z[3];
    for (int i = 0; i < 3; i++) {
        x[i] = c[0][i] - c[1][i];
        y[i] = c[0][i] - c[3][i];
    }
    v_unit(x);
    v_unit(y);
    v_cross(z, x, y);
    for (int i = 0; i < 3; i++) {
        r[i][0] = x[i];
        r[i][1] = y[i];
        r[i][2] = z[i];
    }
}

/* The imposed load of one side at time t in its stance [t0, t1]: force
 * (N), centre of pressure (mm) and free moment about the vertical (N m),
 * heading coordinates. 0 outside the stance. */
static int kin_load(double f[3], double cop[3], double *tz, int side, double t,
                    double t0, double t1, const ofm_synth_opts *o, const subject *sj)
{
    if (!(t > t0 && t < t1))
        return 0;
    double u = (t - t0) / (t1 - t0), w = o->bodymass * G_MS2;
    double sgn = side == OFM_RIGHT ? 1 : -1;
    f[0] = -0.2 * w * dm_sin(2 * PI * u);
    f[1] = w * (1.05 * dm_sin(PI * u) + 0.25 * dm_sin(3 * PI * u));
    f[2] = -sgn * 0.05 * w * dm_sin(PI * u);
    *tz = 3.0 * dm_sin(2 * PI * u);
    pose p;
    build_pose(&p, side, t, 2 * PI * t / o->stride_time, 0, o, sj);
    double hee[3], toe[3];
    marker_pos(hee, find_mdef("HEE"), &p, side == OFM_RIGHT ? 1 : -1, sj);
    marker_pos(toe, find_mdef("TOE"), &p, side == OFM_RIGHT ? 1 : -1, sj);
    for (int i = 0; i < 3; i++)
        cop[i] = hee[i] + u * (toe[i] - hee[i]);
    cop[1] = 0; /* the floor: lab Z = 0 */
    return 1;
}

static int make_plates(ofm_synth *s, const ofm_synth_opts *o, const subject *sj,
                       ofm_error *err)
{
    size_t nf = s->dyn->nframes, spf = PLATE_SPF, ns = nf * spf;
    double rate = o->rate, total = (double)(nf - 1) / rate;
    double st[2][2] = {{-1, -1}, {-1, -1}};
    /* per side the first stance (foot strike to foot off) inside the trial,
     * clear of the first and last 6 frames */
    for (size_t i = 0; i < s->nevents; i++) {
        const ofm_synth_event *e = &s->events[i];
        if (e->foot_off || st[e->side][0] >= 0 || e->time < 6 / rate)
            continue;
        for (size_t j = i + 1; j < s->nevents; j++)
            if (s->events[j].side == e->side && s->events[j].foot_off) {
                if (s->events[j].time < total - 6 / rate) {
                    st[e->side][0] = e->time;
                    st[e->side][1] = s->events[j].time;
                }
                break;
            }
    }
    if (st[0][0] < 0 || st[1][0] < 0)
        return OFM_OK; /* no whole stance of each foot: no plates */
    m3 h;
    double off[3];
    trial_lab(h, off, 0, o);
    s->nplates = 2;
    s->plate_spf = spf;
    s->plate_origin[0] = 0, s->plate_origin[1] = 0, s->plate_origin[2] = 41;
    int along_x = o->direction == OFM_SYNTH_POS_X || o->direction == OFM_SYNTH_NEG_X;
    double ha = along_x ? 300 : 200, hb = along_x ? 200 : 300; /* half X, half Y */
    for (int pl = 0; pl < 2; pl++) {
        /* centre: the mean centre of pressure of the stance, to the mm */
        double c[3] = {0, 0, 0}, f[3], cop[3], tz, lab[3];
        int n = 0;
        for (int k = 1; k < 100; k++) {
            double t = st[pl][0] + (st[pl][1] - st[pl][0]) * k / 100.0;
            if (kin_load(f, cop, &tz, pl, t, st[pl][0], st[pl][1], o, sj)) {
                to_lab(lab, h, off, cop);
                for (int i = 0; i < 3; i++)
                    c[i] += lab[i];
                n++;
            }
        }
        for (int i = 0; i < 2; i++)
            c[i] = floor(c[i] / n + 0.5);
        static const double sx[4] = {1, -1, -1, 1}, sy[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; k++) {
            s->plate_corners[pl][k][0] = c[0] + sx[k] * ha;
            s->plate_corners[pl][k][1] = c[1] + sy[k] * hb;
            s->plate_corners[pl][k][2] = 0;
        }
    }
    if (!(s->plate_analog = calloc(ns * 12, sizeof(double))))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    m3 rp[2];
    double sen[2][3];
    for (int pl = 0; pl < 2; pl++) {
        plate_axes(rp[pl], (const double(*)[3])s->plate_corners[pl]);
        double cen[3] = {0, 0, 0}, o2[3];
        for (int k = 0; k < 4; k++)
            for (int i = 0; i < 3; i++)
                cen[i] += s->plate_corners[pl][k][i] / 4;
        m3_apply(o2, rp[pl], s->plate_origin);
        for (int i = 0; i < 3; i++)
            sen[pl][i] = cen[i] + o2[i];
    }
    for (size_t j = 0; j < ns; j++) {
        double t = (double)j / (rate * (double)spf);
        for (int pl = 0; pl < 2; pl++) {
            double f[3], cop[3], tz, fl[3], cl[3], m[3], d[3], x[3];
            if (!kin_load(f, cop, &tz, pl, t, st[pl][0], st[pl][1], o, sj))
                continue;
            m3_apply(fl, h, f);
            to_lab(cl, h, off, cop);
            for (int i = 0; i < 3; i++)
                d[i] = cl[i] - sen[pl][i];
            v_cross(m, d, fl);
            m[2] += tz * 1000; /* N mm */
            double *a = s->plate_analog + j * 12 + (size_t)pl * 6;
            for (int i = 0; i < 3; i++) {
                x[i] = rp[pl][0][i] * fl[0] + rp[pl][1][i] * fl[1] + rp[pl][2][i] * fl[2];
                a[3 + i] = rp[pl][0][i] * m[0] + rp[pl][1][i] * m[1] + rp[pl][2][i] * m[2];
            }
            memcpy(a, x, sizeof x);
        }
    }
    /* PiG's foot length: the mean |HEE - TOE| over the walk minus r */
    double flen = 0;
    for (size_t fr = 0; fr < nf; fr++) {
        pose p;
        double t = (double)fr / rate, a[3], b[3];
        build_pose(&p, OFM_LEFT, t, 2 * PI * t / o->stride_time, 0, o, sj);
        marker_pos(a, find_mdef("HEE"), &p, -1, sj);
        marker_pos(b, find_mdef("TOE"), &p, -1, sj);
        flen += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
    }
    flen = flen / (double)nf - sj->r;
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NKIN; j++)
            if (!(s->kin_truth[side][j] = calloc(nf * 3, sizeof(double))))
                return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (int side = 0; side < 2; side++)
        if (!(s->kin_load[side] = calloc(nf, sizeof(double))))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    static const double mass[3] = {0.100, 0.0465, 0.0145}, kg[3] = {0.540, 0.528, 0.690};
    double M = o->bodymass, g[3] = {0, -G_MS2, 0};
    for (size_t fr = 0; fr < nf; fr++) {
        double t = (double)fr / rate;
        for (int side = 0; side < 2; side++) {
            kseg k[5];
            for (int q = 0; q < 5; q++)
                kin_state(&k[q], side, t + (q - 2) * KIN_DT, o, sj, flen);
            /* plate load of this frame: centred mean of the samples */
            kwrench gw;
            memset(&gw, 0, sizeof gw);
            long c0 = (long)(fr * spf) - (long)spf / 2, c1 = (long)(fr * spf) + (long)spf / 2;
            if (c0 < 0)
                c0 = 0;
            if (c1 > (long)ns - 1)
                c1 = (long)ns - 1;
            double av[6] = {0, 0, 0, 0, 0, 0};
            for (long j = c0; j <= c1; j++)
                for (int i = 0; i < 6; i++)
                    av[i] += s->plate_analog[(size_t)j * 12 + (size_t)side * 6 + (size_t)i];
            for (int i = 0; i < 6; i++)
                av[i] /= (double)(c1 - c0 + 1);
            double fl[3], ml[3], sl3[3];
            s->kin_load[side][fr] = sqrt(av[0] * av[0] + av[1] * av[1] + av[2] * av[2]);
            m3_apply(fl, rp[side], av);
            m3_apply(ml, rp[side], av + 3);
            for (int i = 0; i < 3; i++)
                sl3[i] = sen[side][i] - off[i];
            /* lab -> heading: h^T */
            for (int i = 0; i < 3; i++) {
                gw.f[i] = h[0][i] * fl[0] + h[1][i] * fl[1] + h[2][i] * fl[2];
                gw.m_s[i] = (h[0][i] * ml[0] + h[1][i] * ml[1] + h[2][i] * ml[2]) / 1000;
                gw.s[i] = (h[0][i] * sl3[0] + h[1][i] * sl3[1] + h[2][i] * sl3[2]) / 1000;
            }
            /* segment accelerations and rates: femur 1, tibia 2, foot 3 */
            double w[4][3], al[4][3], acc[3][3];
            for (int sg = 0; sg < 4; sg++) {
                double wa[3], wb[3];
                kin_omega(w[sg], (const double(*)[3])k[1].r[sg], (const double(*)[3])k[2].r[sg],
                          (const double(*)[3])k[3].r[sg], KIN_DT);
                kin_omega(wa, (const double(*)[3])k[0].r[sg], (const double(*)[3])k[1].r[sg],
                          (const double(*)[3])k[2].r[sg], KIN_DT);
                kin_omega(wb, (const double(*)[3])k[2].r[sg], (const double(*)[3])k[3].r[sg],
                          (const double(*)[3])k[4].r[sg], KIN_DT);
                for (int i = 0; i < 3; i++)
                    al[sg][i] = (wb[i] - wa[i]) / (2 * KIN_DT);
            }
            for (int sg = 0; sg < 3; sg++)
                for (int i = 0; i < 3; i++)
                    acc[sg][i] = (k[3].com[sg][i] - 2 * k[2].com[sg][i] + k[1].com[sg][i]) /
                                 (KIN_DT * KIN_DT);
            const kseg *c = &k[2];
            double len[3] = {0, 0, 0};
            for (int i = 0; i < 3; i++) {
                len[0] += (c->hjc[i] - c->kjc[i]) * (c->hjc[i] - c->kjc[i]);
                len[1] += (c->kjc[i] - c->ajc[i]) * (c->kjc[i] - c->ajc[i]);
            }
            len[0] = sqrt(len[0]);
            len[1] = sqrt(len[1]);
            len[2] = flen / 1000;
            /* distal to proximal: foot (2), tibia (1), femur (0) */
            const double *jp[3] = {c->hjc, c->kjc, c->ajc};
            double Fd[3] = {0, 0, 0}, Md[3] = {0, 0, 0}, Fp[3][3], Mp[3][3];
            for (int sg = 2; sg >= 0; sg--) {
                double m = mass[sg] * M, I = m * (kg[sg] * len[sg]) * (kg[sg] * len[sg]);
                const double(*R)[3] = (const double(*)[3])c->r[sg + 1];
                /* I omega and I alpha: R diag(I, I, 0) R^T v */
                double lw[3], la[3], iw[3], ia[3], wxiw[3], ma[3], rc[3], t1[3];
                for (int i = 0; i < 3; i++) {
                    lw[i] = R[0][i] * w[sg + 1][0] + R[1][i] * w[sg + 1][1] + R[2][i] * w[sg + 1][2];
                    la[i] = R[0][i] * al[sg + 1][0] + R[1][i] * al[sg + 1][1] + R[2][i] * al[sg + 1][2];
                }
                lw[0] *= I, lw[1] *= I, lw[2] = 0;
                la[0] *= I, la[1] *= I, la[2] = 0;
                m3_apply(iw, R, lw);
                m3_apply(ia, R, la);
                v_cross(wxiw, w[sg + 1], iw);
                for (int i = 0; i < 3; i++) {
                    ma[i] = m * (acc[sg][i] - g[i]);
                    rc[i] = c->com[sg][i] - jp[sg][i];
                }
                v_cross(t1, rc, ma);
                if (sg == 2) {
                    double mg[3];
                    kin_about(mg, &gw, jp[2]);
                    for (int i = 0; i < 3; i++) {
                        Fp[sg][i] = ma[i] - gw.f[i];
                        Mp[sg][i] = ia[i] + wxiw[i] + t1[i] - mg[i];
                    }
                } else {
                    double dd[3], t2[3];
                    for (int i = 0; i < 3; i++)
                        dd[i] = jp[sg + 1][i] - jp[sg][i];
                    v_cross(t2, dd, Fd);
                    for (int i = 0; i < 3; i++) {
                        Fp[sg][i] = ma[i] + Fd[i];
                        Mp[sg][i] = ia[i] + wxiw[i] + t1[i] + Md[i] + t2[i];
                    }
                }
                memcpy(Fd, Fp[sg], sizeof Fd);
                memcpy(Md, Mp[sg], sizeof Md);
            }
            /* Vicon's tables: s = +1 left, -1 right; joint 0 ankle, 1 knee,
             * 2 hip; distal segment foot, tibia, femur */
            double sgn = side == OFM_LEFT ? 1 : -1;
            for (int jn = 0; jn < 3; jn++) {
                int sg = 2 - jn; /* ankle -> foot (2) ... hip -> femur (0) */
                const double(*R)[3] = (const double(*)[3])c->r[sg + 1];
                double fx = 0, fy = 0, fz = 0, mx = 0, my = 0, mz = 0, pw = 0;
                for (int i = 0; i < 3; i++) {
                    fx += Fp[sg][i] * R[i][0];
                    fy += Fp[sg][i] * R[i][1];
                    fz += Fp[sg][i] * R[i][2];
                    mx += Mp[sg][i] * R[i][0] * 1000;
                    my += Mp[sg][i] * R[i][1] * 1000;
                    mz += Mp[sg][i] * R[i][2] * 1000;
                    pw += Mp[sg][i] * (w[sg + 1][i] - w[sg][i]);
                }
                double *F = s->kin_truth[side][OFM_SYNTH_KIN_ANKLE_F + jn] + 3 * fr;
                double *Mo = s->kin_truth[side][OFM_SYNTH_KIN_ANKLE_M + jn] + 3 * fr;
                double *P = s->kin_truth[side][OFM_SYNTH_KIN_ANKLE_P + jn] + 3 * fr;
                if (jn == 0) {
                    F[0] = -fx, F[1] = fy, F[2] = -fz;
                    Mo[0] = my, Mo[1] = -sgn * mz, Mo[2] = sgn * mx;
                } else {
                    F[0] = fx, F[1] = fy, F[2] = fz;
                    if (jn == 1)
                        Mo[0] = -my, Mo[1] = sgn * mx, Mo[2] = sgn * mz;
                    else
                        Mo[0] = my, Mo[1] = sgn * mx, Mo[2] = sgn * mz;
                }
                for (int i = 0; i < 3; i++) {
                    F[i] /= M;
                    Mo[i] /= M;
                }
                P[0] = P[1] = 0;
                P[2] = pw / M;
            }
        }
    }
    return OFM_OK;
}

int ofm_synth_make(const ofm_synth_opts *opts, ofm_synth **out, ofm_error *err)
{
    ofm_synth_opts o;
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_synth_make: no output");
    *out = NULL;
    if (opts)
        o = *opts;
    else
        ofm_synth_opts_init(&o);
    if ((unsigned)o.direction > 3)
        return ofm_error_set(err, OFM_EUSAGE, "synthetic trial: bad walking direction");
    if (!(o.rate >= 10 && o.rate <= 10000) || o.cycles < 1 || o.cycles > 1000 ||
        !(o.stride_time >= 0.2 && o.stride_time <= 10) || !(o.speed >= 0 && o.speed <= 10000) ||
        o.static_frames < 1 || o.static_frames > 1000000 || !(o.noise_mm >= 0 && o.noise_mm <= 100) ||
        !(o.marker_diameter > 0 && o.marker_diameter <= 40) ||
        !(o.amplitude >= 0 && o.amplitude <= 2) || !(o.bodymass >= 10 && o.bodymass <= 500) || !(fabs(o.static_hindfoot[0]) <= 30) ||
        !(fabs(o.static_hindfoot[1]) <= 30) || !(fabs(o.static_hindfoot[2]) <= 30))
        return ofm_error_set(err, OFM_EUSAGE,
                             "synthetic trial: option out of range (rate 10-10000 Hz, "
                             "cycles 1-1000, stride 0.2-10 s, speed 0-10000 mm/s, noise "
                             "0-100 mm, marker diameter 0-40 mm, amplitude 0-2, static hindfoot "
                             "angles within 30 deg, body mass 10-500 kg)");
    double nd = floor(o.cycles * o.stride_time * o.rate + 0.5);
    if (nd < 2 || nd > 10000000)
        return ofm_error_set(err, OFM_EUSAGE, "synthetic trial: %.0f frames", nd);
    size_t nf = (size_t)nd;
    ofm_synth *s = calloc(1, sizeof *s);
    if (!s)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    subject sj;
    sj.md = o.marker_diameter;
    sj.r = o.marker_diameter / 2;
    for (int side = 0; side < 2; side++) {
        /* the static hindfoot's z (medio-lateral) and the horizontal line
         * of its mid-sagittal plane, x_flat = up x z (heading y is up):
         * HindFootFlat's hindfoot is the real one turned about z by flat */
        pose p;
        build_pose(&p, side, 0, 0, 1, &o, &sj);
        double z[3] = {p.r_hf[0][2], p.r_hf[1][2], p.r_hf[2][2]};
        double xf[3] = {z[2], 0, -z[0]}; /* (0,1,0) x z */
        double n = sqrt(xf[0] * xf[0] + xf[2] * xf[2]);
        double cx = (xf[0] * p.r_hf[0][0] + xf[2] * p.r_hf[2][0]) / n;
        double cy = (xf[0] * p.r_hf[0][1] + xf[2] * p.r_hf[2][1]) / n;
        sj.flat[side] = dm_atan2(cy, cx) / DEG;
        pig_static_offsets(&p, side, &sj);
    }
    s->stat = ofm_trial_new(o.static_frames, o.rate, 1);
    s->dyn = ofm_trial_new(nf, o.rate, 1);
    int rc = OFM_OK;
    if (!s->stat || !s->dyn) {
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
        goto fail;
    }
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
            if (!(s->truth[side][j] = calloc(nf * 3, sizeof(double))) ||
                !(s->truth_hff[side][j] = calloc(nf * 3, sizeof(double)))) {
                rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
                goto fail;
            }
    for (int side = 0; side < 2; side++)
        for (int j = 0; j < OFM_SYNTH_NPIG; j++)
            if (!(s->pig_truth[side][j] = calloc(nf * 3, sizeof(double)))) {
                rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
                goto fail;
            }
    prng g = {o.seed ^ 0x5DEECE66DULL, 0, 0};
    if ((rc = fill_trial(s->stat, 1, &o, &sj, &g, NULL, err)) ||
        (rc = fill_trial(s->dyn, 0, &o, &sj, &g, s, err)) ||
        (rc = find_events(s, &o, &sj, err)) ||
        (o.force_plates && (rc = make_plates(s, &o, &sj, err))))
        goto fail;
    /* subject values: Plug-in Gait's chord centres fall on the synthetic
     * knee and ankle centres with these widths */
    ofm_settings *st = &s->settings;
    ofm_settings_init(st);
    st->marker_diameter = o.marker_diameter;
    st->inter_asis_distance = IAD;
    for (int side = 0; side < 2; side++) {
        st->leg_length[side] = LEG_LENGTH;
        st->asis_troch_distance[side] = 0.1288 * LEG_LENGTH - 48.56;
        st->knee_width[side] = 2 * KNEE_HALF - o.marker_diameter;
        st->ankle_width[side] = 2 * ANKLE_HALF - o.marker_diameter;
        st->thigh_rotation[side] = 0;
        st->shank_rotation[side] = 0;
        st->tibial_torsion[side] = 0;
        st->static_plantflex[side] = 0;
        st->static_rotoff[side] = 0;
        st->xray_offset[side] = 0;
        st->hindfoot_flat[side] = 0;
        st->use_floor_ff[side] = 0;
        /* TOE at (0, 14, 0) in the forefoot; HEE-TOE in the hindfoot:
         * midtarsal (100, 15) + (95, -15) = (195, 0) plus TOE's 14 up */
        s->foot_length[side] = sqrt(195.0 * 195.0 + 14.0 * 14.0);
        s->arch_height_index[side] = 24.0 / s->foot_length[side] * 100.0;
    }
    if (o.force_plates)
        st->bodymass = o.bodymass;
    st->travel_direction_x = o.direction == OFM_SYNTH_POS_X || o.direction == OFM_SYNTH_NEG_X;
    /* shortest lever defining an axis: HEE->HFPlantar 125 mm is long; the
     * short ones are the hallux (D1M->HLX 32 mm) and malleoli (72 mm) */
    s->lever_min = 32.0;
    *out = s;
    return OFM_OK;
fail:
    ofm_synth_free(s);
    return rc;
}

/* ---- C3D ------------------------------------------------------------- */

static const char *const PROC_NAMES[] = {
    "MarkerDiameter", "InterAsisDistance", "LLegLength", "RLegLength",
    "LAsisTrocDist", "RAsisTrocDist", "LKneeWidth", "RKneeWidth",
    "LAnkleWidth", "RAnkleWidth", "LThighRotation", "RThighRotation",
    "LShankRotation", "RShankRotation", "LTibialTorsion", "RTibialTorsion",
    "LStaticPlantFlex", "RStaticPlantFlex", "LStaticRotOff", "RStaticRotOff",
    "LXRayOffset", "RXRayOffset", "LHindFootFlat", "RHindFootFlat",
    "LUseFloorFF", "RUseFloorFF", "TravelDirectionX", "Bodymass"};

int ofm_synth_trial_to_c3d(const ofm_trial *t, const ofm_settings *s,
                           ofm_c3d **out, ofm_error *err)
{
    if (!out || !t)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_synth_trial_to_c3d: no trial");
    *out = NULL;
    ofm_c3d *c = ofm_c3d_new(t->nframes, t->rate, t->first_frame);
    if (!c)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    int rc = OFM_OK;
    for (size_t m = 0; m < t->nmarkers; m++)
        if (ofm_c3d_add_point(c, t->names[m], "", err) < 0) {
            rc = err && err->code ? err->code : OFM_ENOMEM;
            goto fail;
        }
    for (size_t m = 0; m < t->nmarkers; m++)
        for (size_t f = 0; f < t->nframes; f++) {
            const double *x = t->xyz + (m * t->nframes + f) * 3;
            float *smp = ofm_c3d_sample(c, f, m);
            if (isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2])) {
                smp[0] = (float)x[0];
                smp[1] = (float)x[1];
                smp[2] = (float)x[2];
                smp[3] = 0.0f;
            } else {
                smp[0] = smp[1] = smp[2] = 0.0f;
                smp[3] = -1.0f;
            }
        }
    const char *units = "mm";
    if ((rc = ofm_c3d_set_strings(c, "POINT", "UNITS", 1, &units, err)))
        goto fail;
    for (size_t i = 0; s && i < sizeof PROC_NAMES / sizeof PROC_NAMES[0]; i++) {
        double v;
        if (ofm_settings_get(s, PROC_NAMES[i], &v) != 0)
            continue;
        if ((rc = ofm_c3d_set_float(c, "PROCESSING", PROC_NAMES[i], v, err)))
            goto fail;
    }
    *out = c;
    return OFM_OK;
fail:
    ofm_c3d_free(c);
    return rc ? rc : OFM_EFORMAT;
}

int ofm_synth_plates_to_c3d(const ofm_synth *s, ofm_c3d *c, ofm_error *err)
{
    if (!s || !c || !s->nplates)
        return OFM_OK;
    if (c->nframes != s->dyn->nframes || c->nanalog)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_synth_plates_to_c3d: not the walking trial");
    size_t na = 12, ns = c->nframes * s->plate_spf;
    c->analog = calloc(ns * na, sizeof *c->analog);
    c->analog_labels = calloc(na, sizeof *c->analog_labels);
    if (!c->analog || !c->analog_labels)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    c->nanalog = na;
    c->analog_per_frame = s->plate_spf;
    c->analog_rate = c->point_rate * (double)s->plate_spf;
    static const char *const lab[6] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz"};
    for (size_t i = 0; i < na; i++) {
        char b[16];
        snprintf(b, sizeof b, "%s%u", lab[i % 6], (unsigned)(i / 6 + 1));
        if (!(c->analog_labels[i] = malloc(strlen(b) + 1)))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        strcpy(c->analog_labels[i], b);
    }
    memcpy(c->analog, s->plate_analog, ns * na * sizeof *c->analog);
    const char *units[12];
    for (size_t i = 0; i < na; i++)
        units[i] = i % 6 < 3 ? "N" : "Nmm";
    int16_t used = 2, ty[2] = {2, 2}, ch[12];
    for (int i = 0; i < 12; i++)
        ch[i] = (int16_t)(i + 1);
    float corners[24], origin[6];
    for (int pl = 0; pl < 2; pl++)
        for (int k = 0; k < 4; k++)
            for (int i = 0; i < 3; i++)
                corners[pl * 12 + k * 3 + i] = (float)s->plate_corners[pl][k][i];
    for (int pl = 0; pl < 2; pl++)
        for (int i = 0; i < 3; i++)
            origin[pl * 3 + i] = (float)s->plate_origin[i];
    int d1[1] = {2}, d2[2] = {6, 2}, d3[3] = {3, 4, 2}, d4[2] = {3, 2};
    int rc;
    if ((rc = ofm_c3d_set_strings(c, "ANALOG", "UNITS", na, units, err)) ||
        (rc = ofm_c3d_set_param(c, "FORCE_PLATFORM", "USED", "", OFM_C3D_INT16, 0, NULL, &used,
                                err)) ||
        (rc = ofm_c3d_set_param(c, "FORCE_PLATFORM", "TYPE", "", OFM_C3D_INT16, 1, d1, ty, err)) ||
        (rc = ofm_c3d_set_param(c, "FORCE_PLATFORM", "CHANNEL", "", OFM_C3D_INT16, 2, d2, ch,
                                err)) ||
        (rc = ofm_c3d_set_param(c, "FORCE_PLATFORM", "CORNERS", "", OFM_C3D_FLOAT, 3, d3, corners,
                                err)) ||
        (rc = ofm_c3d_set_param(c, "FORCE_PLATFORM", "ORIGIN", "", OFM_C3D_FLOAT, 2, d4, origin,
                                err)))
        return rc;
    return OFM_OK;
}

static int write_one(const ofm_trial *t, const ofm_settings *s,
                     const char *path, const ofm_synth *plates, ofm_error *err)
{
    ofm_c3d *c = NULL;
    int rc = ofm_synth_trial_to_c3d(t, s, &c, err);
    if (!rc && plates)
        rc = ofm_synth_plates_to_c3d(plates, c, err);
    if (rc) {
        ofm_c3d_free(c);
        return rc;
    }
    rc = ofm_c3d_write(c, path, err);
    ofm_c3d_free(c);
    return rc;
}

int ofm_synth_write(const ofm_synth *s, const char *static_path,
                    const char *dynamic_path, ofm_error *err)
{
    int rc;
    if (!s)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_synth_write: no trials");
    if (static_path && (rc = write_one(s->stat, &s->settings, static_path, NULL, err)))
        return rc;
    if (dynamic_path && (rc = write_one(s->dyn, &s->settings, dynamic_path, s, err)))
        return rc;
    return OFM_OK;
}
