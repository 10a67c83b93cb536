/*
 * kinetics.c — Plug-in Gait inverse dynamics (kinetics.h).
 */
#include "pig/kinetics.h"

#include "ofm/settings.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pig/spline.h"

/* ---- segment parameters (fitted to Vicon, docs/kinetics.md) ----------- */

enum { SEG_FOOT = 0, SEG_TIBIA = 1, SEG_FEMUR = 2, NSEG = 3 };

static const double seg_mass[NSEG] = {0.0145, 0.0465, 0.100};  /* / Bodymass */
static const double seg_gyration[NSEG] = {0.690, 0.528, 0.540}; /* k / L */
#define COM_FRACTION 0.567 /* tibia, femur: from the distal joint */
#define FOOT_COM 0.5       /* foot: L * 0.5 from the AJC towards the toe */

static const char *const channel_names[OFM_KIN_NCHANNELS] = {
    "LAnkleForce", "LAnkleMoment", "LAnklePower", "LKneeForce", "LKneeMoment",
    "LKneePower",  "LHipForce",    "LHipMoment",  "LHipPower",  "RAnkleForce",
    "RAnkleMoment", "RAnklePower", "RKneeForce",  "RKneeMoment", "RKneePower",
    "RHipForce",   "RHipMoment",   "RHipPower"};

size_t ofm_kin_channel(int side, int joint, int quantity)
{
    return (size_t)(side * 9 + joint * 3 + quantity);
}

const char *ofm_kin_channel_name(size_t channel)
{
    return channel < OFM_KIN_NCHANNELS ? channel_names[channel] : NULL;
}

/* ---- small vector helpers ---------------------------------------------- */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(double out[3], const double a[3], const double b[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

static int finite3(const double *a)
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

static int frame_ok(const geom_frame *f)
{
    return finite3(f->ax[0]) && finite3(f->ax[1]) && finite3(f->ax[2]);
}

/* ---- angular velocity and acceleration ---------------------------------- */

/* PiG's +-2-frame angular velocity of segment s at frame i (lab, rad/s). */
static void omega_pig(const geom_frame *s, size_t i, double rate, double w[3])
{
    const double(*p)[3] = s[i + 2].ax, (*q)[3] = s[i - 2].ax;
    double wl[3] = {dot3(p[1], q[2]), dot3(p[2], q[0]), dot3(p[0], q[1])};
    const double(*r)[3] = s[i].ax;
    double k = rate / 4.0;
    for (int c = 0; c < 3; c++)
        w[c] = k * (r[0][c] * wl[0] + r[1][c] * wl[1] + r[2][c] * wl[2]);
}

/* ---- one leg ------------------------------------------------------------ */

/* Segments of the leg whose angular velocity is needed. */
enum { W_PELVIS = 0, W_FEMUR, W_TIBIA, W_TIBIA_PROX, W_FOOT, NW };

typedef struct leg_scratch {
    unsigned char *ok; /* n: every input of the leg finite */
    double *com;       /* n * 9: foot, tibia, femur centres of mass (m) */
    double *smooth;    /* n * 9: the centres of mass smoothed by GCV (m) */
    double *acc;       /* n * 9: their accelerations (m/s^2) */
    double *w;         /* NW * n * 3: angular velocities (rad/s, lab) */
    double *work;      /* spline scratch for the longest run */
    double *gcv_work;  /* GCV smoothing scratch for the longest run */
} leg_scratch;

/* The load (force F, moment M about P) the proximal neighbour exerts on a
 * segment (mass m, inertia m (kL)^2 (E - z z^T), angular velocity w and
 * acceleration al, centre of mass c with acceleration a) that also carries
 * the distal load Fd with moment Md about P. SI units. */
static void newton_euler(double m, double kl2, const double z[3], const double w[3],
                         const double al[3], const double c[3], const double a[3],
                         const double P[3], const double Fd[3], const double Md[3],
                         double F[3], double M[3])
{
    double ma[3], iw[3], hw[3], ial[3], cp[3], t[3];
    for (int k = 0; k < 3; k++)
        ma[k] = m * (a[k] - (k == 2 ? -OFM_KIN_GRAVITY : 0.0));
    double zw = dot3(z, w), za = dot3(z, al);
    for (int k = 0; k < 3; k++) {
        iw[k] = m * kl2 * (w[k] - zw * z[k]);
        ial[k] = m * kl2 * (al[k] - za * z[k]);
        cp[k] = c[k] - P[k];
    }
    cross3(hw, w, iw);
    cross3(t, cp, ma);
    for (int k = 0; k < 3; k++) {
        F[k] = ma[k] - Fd[k];
        M[k] = ial[k] + hw[k] + t[k] - Md[k];
    }
}

/* Components of v on the axes of frame f. */
static void to_local(const geom_frame *f, const double v[3], double out[3])
{
    out[0] = dot3(f->ax[0], v);
    out[1] = dot3(f->ax[1], v);
    out[2] = dot3(f->ax[2], v);
}

static void put3(double *const out[OFM_KIN_NCHANNELS], size_t ch, size_t i, double x,
                 double y, double z)
{
    if (out[ch]) {
        out[ch][3 * i] = x;
        out[ch][3 * i + 1] = y;
        out[ch][3 * i + 2] = z;
    }
}

/* Outputs of leg `side` in frame i (all inputs valid there). */
static void leg_frame(const ofm_kin_input *in, int side, size_t i, const leg_scratch *s,
                      double *const out[OFM_KIN_NCHANNELS])
{
    const ofm_kin_leg *lg = &in->leg[side];
    size_t n = in->nframes;
    double rate = in->rate, bm = in->bodymass, sg = side == 0 ? 1.0 : -1.0;
    const geom_frame *tprox = lg->tibia_prox ? lg->tibia_prox : lg->tibia;
    const double *w[NW], *wm[NW], *wp[NW];
    for (int k = 0; k < NW; k++) {
        w[k] = s->w + (k * n + i) * 3;
        wm[k] = s->w + (k * n + i - 2) * 3;
        wp[k] = s->w + (k * n + i + 2) * 3;
    }
    double ajc[3], kjc[3], hjc[3];
    for (int k = 0; k < 3; k++) {
        ajc[k] = lg->ajc[3 * i + k] * 1e-3;
        kjc[k] = lg->kjc[3 * i + k] * 1e-3;
        hjc[k] = lg->hjc[3 * i + k] * 1e-3;
    }
    /* the ground on the foot, moment about the AJC */
    double fd[3] = {0, 0, 0}, md[3] = {0, 0, 0};
    if (lg->grf && finite3(lg->grf + 3 * i)) {
        const double *g = lg->grf + 3 * i, *gm = lg->grm + 3 * i, *at = lg->grm_at + 3 * i;
        double r[3], t[3];
        for (int k = 0; k < 3; k++)
            r[k] = at[k] * 1e-3 - ajc[k];
        cross3(t, r, g);
        for (int k = 0; k < 3; k++) {
            fd[k] = g[k];
            md[k] = gm[k] * 1e-3 + t[k];
        }
    }
    static const int wseg[NSEG] = {W_FOOT, W_TIBIA, W_FEMUR};
    const geom_frame *frames[NSEG] = {&lg->foot[i], &lg->tibia[i], &lg->femur[i]};
    const double *prox[NSEG] = {ajc, kjc, hjc};
    double len[NSEG];
    len[SEG_FOOT] = lg->foot_length * 1e-3;
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = kjc[k] - ajc[k];
    len[SEG_TIBIA] = sqrt(dot3(d, d));
    for (int k = 0; k < 3; k++)
        d[k] = hjc[k] - kjc[k];
    len[SEG_FEMUR] = sqrt(dot3(d, d));

    double F[NSEG][3], M[NSEG][3];
    for (int sgm = 0; sgm < NSEG; sgm++) {
        int ws = wseg[sgm];
        double al[3];
        for (int k = 0; k < 3; k++)
            al[k] = (wp[ws][k] - wm[ws][k]) * rate / 4.0;
        double kl = seg_gyration[sgm] * len[sgm];
        newton_euler(seg_mass[sgm] * bm, kl * kl, frames[sgm]->ax[2], w[ws], al,
                     s->com + 9 * i + 3 * sgm, s->acc + 9 * i + 3 * sgm, prox[sgm], fd, md,
                     F[sgm], M[sgm]);
        if (sgm + 1 < NSEG) {
            /* this segment's load on its parent, moment about the parent's
             * proximal joint */
            const double *P = prox[sgm + 1], *D = prox[sgm];
            double r[3], t[3];
            for (int k = 0; k < 3; k++)
                r[k] = D[k] - P[k];
            cross3(t, r, F[sgm]);
            for (int k = 0; k < 3; k++) {
                fd[k] = -F[sgm][k];
                md[k] = -M[sgm][k] - t[k];
            }
        }
    }
    /* expressed in the distal segment, Vicon's signs, per kg */
    const geom_frame *dist[NSEG] = {&lg->foot[i], &tprox[i], &lg->femur[i]};
    static const int wdist[NSEG] = {W_FOOT, W_TIBIA_PROX, W_FEMUR};
    static const int wprox[NSEG] = {W_TIBIA, W_FEMUR, W_PELVIS};
    for (int j = 0; j < NSEG; j++) {
        double f[3], m[3];
        to_local(dist[j], F[j], f);
        to_local(dist[j], M[j], m);
        for (int k = 0; k < 3; k++) {
            f[k] /= bm;
            m[k] *= 1000.0 / bm;
        }
        double rel[3];
        for (int k = 0; k < 3; k++)
            rel[k] = w[wdist[j]][k] - w[wprox[j]][k];
        double pw = dot3(M[j], rel) / bm;
        size_t cf = ofm_kin_channel(side, j, OFM_KIN_FORCE);
        size_t cm = ofm_kin_channel(side, j, OFM_KIN_MOMENT);
        size_t cp = ofm_kin_channel(side, j, OFM_KIN_POWER);
        if (j == OFM_KIN_ANKLE) {
            put3(out, cf, i, -f[0], f[1], -f[2]);
            put3(out, cm, i, m[1], -sg * m[2], sg * m[0]);
        } else if (j == OFM_KIN_KNEE) {
            put3(out, cf, i, f[0], f[1], f[2]);
            put3(out, cm, i, -m[1], sg * m[0], sg * m[2]);
        } else {
            put3(out, cf, i, f[0], f[1], f[2]);
            put3(out, cm, i, m[1], sg * m[0], sg * m[2]);
        }
        put3(out, cp, i, 0.0, 0.0, pw);
    }
}

/* Validity of the leg's kinematic inputs per frame. */
static void leg_ok(const ofm_kin_input *in, int side, unsigned char *ok)
{
    const ofm_kin_leg *lg = &in->leg[side];
    const geom_frame *tprox = lg->tibia_prox ? lg->tibia_prox : lg->tibia;
    for (size_t i = 0; i < in->nframes; i++) {
        ok[i] = (unsigned char)(frame_ok(&in->pelvis[i]) && frame_ok(&lg->femur[i]) &&
                                frame_ok(&lg->tibia[i]) && frame_ok(&tprox[i]) &&
                                frame_ok(&lg->foot[i]) && finite3(lg->hjc + 3 * i) &&
                                finite3(lg->kjc + 3 * i) && finite3(lg->ajc + 3 * i));
    }
}

/* Centres of mass (m) of frame i into com[9]. */
static void leg_com(const ofm_kin_leg *lg, size_t i, double *com)
{
    const double *a = lg->ajc + 3 * i, *k = lg->kjc + 3 * i, *h = lg->hjc + 3 * i;
    const double *z = lg->foot[i].ax[2];
    for (int c = 0; c < 3; c++) {
        com[c] = (a[c] - FOOT_COM * lg->foot_length * z[c]) * 1e-3;
        com[3 + c] = (a[c] + COM_FRACTION * (k[c] - a[c])) * 1e-3;
        com[6 + c] = (k[c] + COM_FRACTION * (h[c] - k[c])) * 1e-3;
    }
}

/* One run [a, b] of valid frames. */
static void leg_run(const ofm_kin_input *in, int side, size_t a, size_t b,
                    const leg_scratch *s, double *const out[OFM_KIN_NCHANNELS])
{
    const ofm_kin_leg *lg = &in->leg[side];
    size_t n = in->nframes, len = b - a + 1;
    if (len < 9)
        return;
    for (size_t i = a; i <= b; i++)
        leg_com(lg, i, s->com + 9 * i);
    /* each segment's centre of mass smoothed by GCV (x, y, z together),
     * then the interpolating spline's second derivative */
    ofm_spline5_gcv_groups(len, NSEG, 3, 9, s->com + 9 * a, s->smooth + 9 * a, NULL,
                           s->gcv_work);
    ofm_spline5_d2(len, 9, s->smooth + 9 * a, s->acc + 9 * a, s->work);
    double r2 = in->rate * in->rate;
    for (size_t k = 9 * a; k < 9 * (b + 1); k++)
        s->acc[k] *= r2;
    const geom_frame *segs[NW] = {in->pelvis, lg->femur, lg->tibia,
                                  lg->tibia_prox ? lg->tibia_prox : lg->tibia, lg->foot};
    for (int k = 0; k < NW; k++)
        for (size_t i = a + 2; i + 2 <= b; i++)
            omega_pig(segs[k], i, in->rate, s->w + (k * n + i) * 3);
    for (size_t i = a + 4; i + 4 <= b; i++) {
        int load = lg->grf && finite3(lg->grf + 3 * i);
        /* a load given in part is no load we can use: no kinetics there */
        if (load && !(lg->grm && lg->grm_at && finite3(lg->grm + 3 * i) &&
                      finite3(lg->grm_at + 3 * i)))
            continue;
        /* in stance without a load (on no plate): none either, as Vicon */
        if (!load && lg->stance && lg->stance[i])
            continue;
        leg_frame(in, side, i, s, out);
    }
}

int ofm_kinetics_run(const ofm_kin_input *in, double *const out[OFM_KIN_NCHANNELS],
                     ofm_error *err)
{
    size_t n = in->nframes;
    if (!(in->rate > 0.0) || !isfinite(in->rate))
        return ofm_error_set(err, OFM_EUSAGE, "kinetics: the point rate (%g Hz) is not positive",
                             in->rate);
    if (!(in->bodymass >= OFM_BODYMASS_MIN_KG && in->bodymass <= OFM_BODYMASS_MAX_KG))
        return ofm_error_set(err, OFM_EUSAGE,
                             "kinetics: Bodymass (%g kg) is not a body mass in kg (0.1 to "
                             "1000): set PROCESSING:Bodymass", in->bodymass);
    for (size_t c = 0; c < OFM_KIN_NCHANNELS; c++)
        if (out[c])
            for (size_t k = 0; k < 3 * n; k++)
                out[c][k] = NAN;
    int present[2];
    for (int side = 0; side < 2; side++) {
        const ofm_kin_leg *lg = &in->leg[side];
        present[side] = in->pelvis && lg->femur && lg->tibia && lg->foot && lg->hjc &&
                        lg->kjc && lg->ajc;
        if (present[side] && !(lg->foot_length > 0.0 && isfinite(lg->foot_length)))
            return ofm_error_set(err, OFM_EUSAGE,
                                 "kinetics: %s foot length (%g mm) is not positive",
                                 side == 0 ? "left" : "right", lg->foot_length);
    }
    if (n == 0 || (!present[0] && !present[1]))
        return 0;
    leg_scratch s;
    memset(&s, 0, sizeof s);
    s.ok = malloc(n);
    s.com = malloc(n * 9 * sizeof *s.com);
    s.acc = malloc(n * 9 * sizeof *s.acc);
    s.smooth = malloc(n * 9 * sizeof *s.smooth);
    s.w = malloc((size_t)NW * n * 3 * sizeof *s.w);
    int rc = 0;
    if (!s.ok || !s.com || !s.acc || !s.smooth || !s.w) {
        rc = ofm_error_set(err, OFM_ENOMEM, "kinetics: out of memory (%zu frames)", n);
        goto done;
    }
    for (int side = 0; side < 2 && rc == 0; side++) {
        if (!present[side])
            continue;
        leg_ok(in, side, s.ok);
        /* the longest run sizes the spline's scratch */
        size_t longest = 0;
        for (size_t i = 0; i < n;) {
            size_t j = i;
            while (j < n && s.ok[j])
                j++;
            if (j - i > longest)
                longest = j - i;
            i = j + 1;
        }
        free(s.work);
        free(s.gcv_work);
        s.work = longest >= 9 ? malloc(ofm_spline5_work_size(longest, 9) * sizeof *s.work)
                              : NULL;
        s.gcv_work = longest >= 9
                         ? malloc(ofm_spline5_gcv_work_size(longest, 3) * sizeof *s.gcv_work)
                         : NULL;
        if (longest >= 9 && (!s.work || !s.gcv_work)) {
            rc = ofm_error_set(err, OFM_ENOMEM, "kinetics: out of memory (%zu frames)", n);
            break;
        }
        for (size_t i = 0; i < n;) {
            size_t j = i;
            while (j < n && s.ok[j])
                j++;
            if (j > i)
                leg_run(in, side, i, j - 1, &s, out);
            i = j + 1;
        }
    }
done:
    free(s.ok);
    free(s.com);
    free(s.acc);
    free(s.smooth);
    free(s.w);
    free(s.work);
    free(s.gcv_work);
    return rc;
}

void ofm_kin_stance_frames(size_t nframes, const double (*stance)[2], size_t nstance,
                           unsigned char *in_stance)
{
    for (size_t s = 0; s < nstance; s++) {
        double a = stance[s][0], b = stance[s][1];
        if (!(a < b))
            continue;
        /* the first frame after a, clipped to the trial */
        double f = floor(a) + 1.0;
        if (f < 0.0)
            f = 0.0;
        for (double i = f; i <= b && i < (double)nframes; i += 1.0)
            in_stance[(size_t)i] = 1;
    }
}

double ofm_kin_event_position(double time, double rate, long first_frame)
{
    return time * rate + (double)(1 - first_frame);
}

double ofm_kin_event_position_single(double time, double rate, long first_frame)
{
    volatile float t = (float)time, r = (float)rate;
    volatile float x = t * r; /* volatile: rounded to float, never kept wider */
    /* An event stored as the float nearest a frame's time is on that
     * frame, however large the time (a trial's first frame numbers it):
     * within one float step of the stored time from the frame. The single
     * product alone leaves such an event a hair off its frame once the
     * time reaches ~10 s (11.74 s at 100 Hz: 1173.9999). */
    float at = t < 0 ? -t : t;
    double step = ((double)nextafterf(at, INFINITY) - (double)at) * rate;
    double xd = (double)t * rate, k = floor(xd + 0.5);
    if (fabs(xd - k) <= step)
        return k + (double)(1 - first_frame);
    return (double)x + (double)(1 - first_frame);
}

double ofm_kin_event_position_rule(int legacy, double time, double rate, long first_frame)
{
    return legacy ? ofm_kin_event_position(time, rate, first_frame)
                  : ofm_kin_event_position_single(time, rate, first_frame);
}

void ofm_kin_normalised_grf(size_t nframes, const double *grf, const double prog_x[3],
                            int side, double *out)
{
    /* x = prog_x, z = up, y = z x x = (-x_y, x_x, 0) */
    double y[3] = {-prog_x[1], prog_x[0], 0.0};
    double k = 100.0 / OFM_KIN_GRAVITY, sy = side == 0 ? -1.0 : 1.0;
    for (size_t i = 0; i < nframes; i++) {
        const double *g = grf + 3 * i;
        double a = dot3(g, prog_x), b = dot3(g, y), c = g[2];
        out[3 * i] = a * k;
        out[3 * i + 1] = sy * b * k;
        out[3 * i + 2] = c * k;
    }
}
