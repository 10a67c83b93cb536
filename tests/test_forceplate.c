/* test_forceplate.c — the force plate module (include/ofm/forceplate.h) on
 * trials built here with a known ground reaction (always runs):
 *
 *  - types 1, 2 (ORIGIN with either sign convention), 3 (Kistler) and 4
 *    (CAL_MATRIX): channel values are made from a chosen force, centre of
 *    pressure and free moment by the plate type's definition, and the
 *    module must give them back (force and moment in lab axes, COP, free
 *    moment); for type 3 the COP is also the load-weighted mean of the
 *    four sensors' positions (horizontal forces 0), an independent truth;
 *  - the box average of a frame: channels holding their sample index give
 *    the mean of the clipped window k spf - spf/2 .. k spf + spf/2;
 *  - contacts: a half-sine load on an unloaded level of 7 N crosses 20 N
 *    at known instants; a 10 ms dip does not split the contact, a 50 ms
 *    touch is dropped, a contact running to the trial's end has no end;
 *  - feet on plates: markers standing on a plate give a clean stance of
 *    that side; a foot half over the edge, or the other foot on the same
 *    plate, give an unclean one (its foot strike still the plate's when the
 *    sole was inside as it landed); one foot across two adjacent plates gives
 *    one stance of both;
 *  - the "L=1,R=2+4" assignment parser and its refusals.
 */
#include "ofm/forceplate.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RATE 100.0
#define SPF 10
#define PI_ 3.14159265358979323846

static double rnd_state = 0.5;
static double noise(void) /* deterministic, in [-1, 1] */
{
    rnd_state = fmod(rnd_state * 9301.0 + 49297.0, 233280.0);
    return rnd_state / 116640.0 - 1.0;
}

/* A trial of nframes with na analog channels (SPF samples a frame). */
static ofm_c3d *trial(size_t nframes, size_t na)
{
    ofm_c3d *c = ofm_c3d_new(nframes, RATE, 1);
    if (!c)
        return NULL;
    c->nanalog = na;
    c->analog_per_frame = SPF;
    c->analog_rate = RATE * SPF;
    c->analog = calloc(nframes * SPF * na, sizeof *c->analog);
    c->analog_labels = calloc(na, sizeof *c->analog_labels);
    for (size_t i = 0; i < na && c->analog_labels; i++) {
        char b[16];
        snprintf(b, sizeof b, "A%u", (unsigned)(i + 1) % 1000u);
        c->analog_labels[i] = malloc(strlen(b) + 1);
        if (c->analog_labels[i])
            strcpy(c->analog_labels[i], b);
    }
    return c;
}

static void set_plates(ofm_c3d *c, int nplates, const int *types, int per, const float *corners,
                       const float *origin)
{
    ofm_error err;
    int16_t used = (int16_t)nplates, ty[8], ch[64];
    for (int p = 0; p < nplates; p++)
        ty[p] = (int16_t)types[p];
    for (int i = 0; i < per * nplates; i++)
        ch[i] = (int16_t)(i + 1);
    int d1[1] = {nplates}, d2[2] = {per, nplates}, d3[3] = {3, 4, nplates}, d4[2] = {3, nplates};
    CHECK(ofm_c3d_set_param(c, "FORCE_PLATFORM", "USED", "", OFM_C3D_INT16, 0, NULL, &used, &err) == 0);
    CHECK(ofm_c3d_set_param(c, "FORCE_PLATFORM", "TYPE", "", OFM_C3D_INT16, 1, d1, ty, &err) == 0);
    CHECK(ofm_c3d_set_param(c, "FORCE_PLATFORM", "CHANNEL", "", OFM_C3D_INT16, 2, d2, ch, &err) == 0);
    CHECK(ofm_c3d_set_param(c, "FORCE_PLATFORM", "CORNERS", "", OFM_C3D_FLOAT, 3, d3, corners, &err) == 0);
    CHECK(ofm_c3d_set_param(c, "FORCE_PLATFORM", "ORIGIN", "", OFM_C3D_FLOAT, 2, d4, origin, &err) == 0);
}

/* A 600 x 400 mm plate at x 0..600, y 0..400 listed as Vicon does, with
 * its z axis down: c1 - c2 = +X and c1 - c4 = -Y, so plate x = +X,
 * y = -Y, z = -Z; surface centre (300, 200, 0). */
static const float corners1[12] = {600, 0, 0, 0, 0, 0, 0, 400, 0, 600, 400, 0};

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* The truth of sample s: force F (plate axes, the reaction on the
 * subject: Fz < 0), COP p (plate axes from the surface centre, on the
 * surface) and free moment T. */
static void truth(size_t s, double F[3], double p[3], double *T)
{
    double u = (double)s / 50.0;
    F[0] = 30.0 * sin(u);
    F[1] = -20.0 + 5.0 * u;
    F[2] = -400.0 - 50.0 * u;
    p[0] = 100.0 - 20.0 * u;
    p[1] = -50.0 + 10.0 * u;
    p[2] = 0.0;
    *T = 800.0 - 100.0 * u;
}

/* Plate axes -> lab for corners1. */
static void lab_of(const double v[3], double o[3])
{
    o[0] = v[0];
    o[1] = -v[1];
    o[2] = -v[2];
}

static double dist3(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* Check the module's wrench of every sample against the truth. */
static void check_wrench(const ofm_c3d *c, const char *what, double tol_mm, double tol_nmm)
{
    ofm_plates ps;
    ofm_error err;
    CHECK(ofm_plates_read(c, &ps, &err) == 0);
    CHECK_MSG(ps.n == 1 && ps.nusable == 1, "%s: %zu plates, %zu usable (%s)", what, ps.n,
              ps.nusable, ps.n ? ps.plate[0].why : "");
    if (ps.nusable != 1) {
        ofm_plates_free(&ps);
        return;
    }
    double worst_f = 0, worst_cop = 0, worst_t = 0, worst_m = 0;
    for (size_t s = 0; s < ps.nsamples; s++) {
        double F[3], p[3], T, Fl[3], pl[3], cop[3], Mc[3], Ml[3];
        truth(s, F, p, &T);
        lab_of(F, Fl);
        lab_of(p, pl);
        for (int k = 0; k < 3; k++)
            cop[k] = (k == 0 ? 300.0 : k == 1 ? 200.0 : 0.0) + pl[k];
        cross(p, F, Mc);
        Mc[2] += T;
        lab_of(Mc, Ml);
        ofm_wrench w;
        CHECK(ofm_plate_wrench_sample(c, &ps.plate[0], s, &w) == 0);
        worst_f = fmax(worst_f, dist3(w.force, Fl));
        worst_cop = fmax(worst_cop, dist3(w.cop, cop));
        worst_t = fmax(worst_t, fabs(w.free_moment - T));
        worst_m = fmax(worst_m, dist3(w.moment, Ml));
        if (s == 0)
            CHECK_MSG(fabs(w.load + F[2]) < 1e-9, "%s: load %g", what, w.load);
    }
    /* the channels are exact doubles: only rounding remains */
    CHECK_MSG(worst_f < 1e-9, "%s: force off by %g N", what, worst_f);
    CHECK_MSG(worst_cop < tol_mm, "%s: COP off by %g mm", what, worst_cop);
    CHECK_MSG(worst_t < tol_nmm, "%s: free moment off by %g N mm", what, worst_t);
    CHECK_MSG(worst_m < tol_nmm, "%s: moment about the centre off by %g N mm", what, worst_m);
    ofm_plates_free(&ps);
}

static void test_types(void)
{
    const size_t nf = 20, ns = nf * SPF;
    static const float origin2[3] = {1.5f, -2.0f, 40.0f};
    for (int variant = 0; variant < 5; variant++) {
        int type = variant == 0 ? 1 : variant <= 2 ? 2 : variant == 3 ? 3 : 4;
        size_t nch = type == 3 ? 8 : 6;
        ofm_c3d *c = trial(nf, nch);
        CHECK(c && c->analog);
        if (!c || !c->analog) {
            ofm_c3d_free(c);
            continue;
        }
        /* ORIGIN: Vicon's sign (z > 0), the other convention (all negated),
         * Kistler's (a, b, az0) */
        float o[3] = {origin2[0], origin2[1], origin2[2]};
        if (variant == 2)
            for (int k = 0; k < 3; k++)
                o[k] = -o[k];
        const double a = 120.0, b = 200.0, az0 = -45.0;
        if (type == 3) {
            o[0] = (float)a;
            o[1] = (float)b;
            o[2] = (float)az0;
        }
        /* origin as the module takes it: surface centre -> sensor, z >= 0 */
        double og[3] = {origin2[0], origin2[1], origin2[2]};
        double cal[36];
        for (int i = 0; i < 36; i++) /* a permutation with scales: value_i = cal[i + 6j] raw_j */
            cal[i] = 0.0;
        for (int i = 0; i < 6; i++)
            cal[i + 6 * ((i + 2) % 6)] = 2.0 + i;
        int ty = type;
        set_plates(c, 1, &ty, (int)nch, corners1, o);
        if (type == 4) {
            float cm[36];
            for (int i = 0; i < 36; i++)
                cm[i] = (float)cal[i];
            int d[3] = {6, 6, 1};
            ofm_error err;
            CHECK(ofm_c3d_set_param(c, "FORCE_PLATFORM", "CAL_MATRIX", "", OFM_C3D_FLOAT, 3, d, cm,
                                    &err) == 0);
        }
        for (size_t s = 0; s < ns; s++) {
            double F[3], p[3], T, *v = c->analog + s * nch;
            truth(s, F, p, &T);
            double Mc[3];
            cross(p, F, Mc);
            Mc[2] += T;
            if (type == 1) {
                v[0] = F[0], v[1] = F[1], v[2] = F[2], v[3] = p[0], v[4] = p[1], v[5] = T;
            } else if (type == 3) {
                /* sensors 1 (+a, +b), 2 (-a, +b), 3 (-a, -b), 4 (+a, -b) in the
                 * plane |az0| below the surface: moments about the sensors'
                 * centre M0 = Mc - (0, 0, -az0) x F; solve for the 8 channels
                 * (fx12 = fx34 and fy14 = fy23 split Mz's force part) */
                double o3[3] = {0, 0, -az0}, oxf[3], M0[3];
                cross(o3, F, oxf);
                for (int k = 0; k < 3; k++)
                    M0[k] = Mc[k] - oxf[k];
                /* fz: Fz = s1+s2+s3+s4, Mx = b(s1+s2-s3-s4), My = a(-s1+s2+s3-s4),
                 * and a free choice s1 - s2 + s3 - s4 = 0 */
                double S = F[2], X = M0[0] / b, Y = M0[1] / a;
                v[4] = (S + X - Y) / 4.0;
                v[5] = (S + X + Y) / 4.0;
                v[6] = (S - X + Y) / 4.0;
                v[7] = (S - X - Y) / 4.0;
                /* Mz = b(-fx12 + fx34) + a(fy14 - fy23): all in fx */
                double d = M0[2] / b;
                v[0] = (F[0] - d) / 2.0;
                v[1] = (F[0] + d) / 2.0;
                v[2] = v[3] = F[1] / 2.0;
                if (s == 7) {
                    /* independent truth: with no horizontal force the COP is
                     * the load-weighted mean of the sensor positions */
                    double z[4] = {100, 250, 50, 300}, sx[4] = {a, -a, -a, a},
                           sy[4] = {b, b, -b, -b}, px = 0, py = 0, tot = 0;
                    for (int k = 0; k < 4; k++) {
                        px += sx[k] * z[k];
                        py += sy[k] * z[k];
                        tot += z[k];
                    }
                    double u[8] = {0, 0, 0, 0, -z[0], -z[1], -z[2], -z[3]};
                    ofm_plates ps;
                    ofm_error err;
                    ofm_plates_read(c, &ps, &err);
                    ofm_wrench w;
                    if (ps.nusable == 1) {
                        ofm_plate_wrench_of(&ps.plate[0], u, &w);
                        double lab[3], pp[3] = {px / tot, py / tot, 0};
                        lab_of(pp, lab);
                        CHECK_MSG(fabs(w.cop[0] - (300 + lab[0])) < 1e-9 &&
                                      fabs(w.cop[1] - (200 + lab[1])) < 1e-9,
                                  "type 3: COP (%g, %g), sensors' mean (%g, %g)", w.cop[0],
                                  w.cop[1], 300 + lab[0], 200 + lab[1]);
                        CHECK(fabs(w.load - tot) < 1e-9);
                    }
                    ofm_plates_free(&ps);
                }
            } else {
                double oxf[3], Mo[3], u[6];
                cross(og, F, oxf);
                for (int k = 0; k < 3; k++)
                    Mo[k] = Mc[k] - oxf[k];
                for (int k = 0; k < 3; k++) {
                    u[k] = F[k];
                    u[3 + k] = Mo[k];
                }
                if (type == 2)
                    memcpy(v, u, 6 * sizeof *v);
                else /* raw_j = u_i / cal[i + 6 j] for j = (i + 2) % 6 */
                    for (int i = 0; i < 6; i++) {
                        int j = (i + 2) % 6;
                        v[j] = u[i] / cal[i + 6 * j];
                    }
            }
        }
        char what[64];
        snprintf(what, sizeof what, "type %d%s", type, variant == 2 ? " (ORIGIN z < 0)" : "");
        /* ORIGIN is stored as float: the module's origin differs from og by
         * float rounding (< 4e-6 mm): COP within 1e-4 mm */
        check_wrench(c, what, type == 3 ? 1e-6 : 1e-4, 1e-6);
        /* the same plate in a trial in metres: CORNERS and ORIGIN in the
         * points' unit; a type 1 plate's COP channels in m too (their
         * ANALOG:UNITS say so), the moments still N mm: the same wrench,
         * in mm */
        ofm_error err;
        CHECK(test_c3d_rescale(c, 0.001, "m", &err) == 0);
        if (type == 1) {
            static const char *const au[6] = {"N", "N", "N", "m", "m", "Nmm"};
            CHECK(ofm_c3d_set_strings(c, "ANALOG", "UNITS", 6, au, &err) == 0);
            for (size_t s = 0; s < ns; s++)
                for (int k = 3; k < 5; k++)
                    c->analog[s * nch + (size_t)k] /= 1000.0;
        }
        snprintf(what, sizeof what, "type %d%s, in metres", type,
                 variant == 2 ? " (ORIGIN z < 0)" : "");
        /* the geometry rounded to float in metres (about 1e-5 mm on a
         * sensor 200 mm away) times 600 N: measured 9.5e-4 N mm (type 3),
         * 6.3e-5 (types 2, 4) */
        check_wrench(c, what, 1e-4, 2e-3);
        ofm_c3d_free(c);
    }
}

static void test_box(void)
{
    const size_t nf = 6;
    ofm_c3d *c = trial(nf, 6);
    if (!c || !c->analog) {
        CHECK(0);
        ofm_c3d_free(c);
        return;
    }
    int ty = 2;
    float o[3] = {0, 0, 40};
    set_plates(c, 1, &ty, 6, corners1, o);
    for (size_t s = 0; s < nf * SPF; s++)
        for (int k = 0; k < 6; k++)
            c->analog[s * 6 + k] = (double)s;
    ofm_plates ps;
    ofm_error err;
    CHECK(ofm_plates_read(c, &ps, &err) == 0 && ps.nusable == 1 && ps.spf == SPF);
    for (size_t k = 0; k < nf && ps.nusable; k++) {
        double v[8];
        long lo = (long)k * SPF - SPF / 2, hi = (long)k * SPF + SPF / 2;
        if (lo < 0)
            lo = 0;
        if (hi > (long)(nf * SPF) - 1)
            hi = (long)(nf * SPF) - 1;
        CHECK(ofm_plate_channels_frame(c, &ps, &ps.plate[0], k, v) == 0);
        CHECK_MSG(fabs(v[2] - 0.5 * (double)(lo + hi)) < 1e-12, "frame %zu: box mean %g, want %g",
                  k, v[2], 0.5 * (double)(lo + hi));
    }
    /* frame 1 of spf 10: samples 5..15, 11 of them */
    double v[8];
    if (ps.nusable && ofm_plate_channels_frame(c, &ps, &ps.plate[0], 1, v) == 0)
        CHECK(v[0] == 10.0);
    ofm_plates_free(&ps);
    ofm_c3d_free(c);
}

/* A type 2 trial whose plate i carries the vertical load load(i, s) (N,
 * pushing down: Fz = -load, COP at the plate centre). */
typedef double (*load_fn)(int plate, size_t s);

static ofm_c3d *load_trial(size_t nf, int nplates, const float *corners, load_fn fn)
{
    ofm_c3d *c = trial(nf, 6 * (size_t)nplates);
    if (!c || !c->analog) {
        ofm_c3d_free(c);
        return NULL;
    }
    int ty[4] = {2, 2, 2, 2};
    float o[12] = {0, 0, 40, 0, 0, 40, 0, 0, 40, 0, 0, 40};
    set_plates(c, nplates, ty, 6, corners, o);
    for (size_t s = 0; s < nf * SPF; s++)
        for (int p = 0; p < nplates; p++)
            c->analog[s * 6 * (size_t)nplates + 6 * (size_t)p + 2] = -fn(p, s);
    return c;
}

/* 7 N unloaded, +-1 N noise; a half sine of 600 N over samples 1000..1700
 * (1 kHz), a 10 ms dip to 0 at 1300..1309, a 50 ms touch of 300 N at 300..349,
 * and a contact from sample 2500 to the end. */
static double load1(int plate, size_t s)
{
    (void)plate;
    double v = 7.0 + noise();
    if (s >= 1000 && s <= 1700 && !(s >= 1300 && s < 1310))
        v += 600.0 * sin(PI_ * (double)(s - 1000) / 700.0);
    if (s >= 300 && s < 350)
        v += 300.0;
    if (s >= 2500)
        v += 500.0;
    return v;
}

static void test_contacts(void)
{
    ofm_c3d *c = load_trial(300, 1, corners1, load1);
    CHECK(c != NULL);
    if (!c)
        return;
    ofm_plates ps;
    ofm_error err;
    ofm_fp_contact *ct = NULL;
    size_t n = 0;
    CHECK(ofm_plates_read(c, &ps, &err) == 0);
    CHECK(ofm_fp_contacts(c, &ps, NULL, &ct, &n, &err) == 0);
    CHECK_MSG(n == 2, "%zu contacts (want 2: the touch dropped, the dip inside one)", n);
    if (n == 2) {
        /* the unloaded level (7 N) is taken off: 600 sin(pi u / 700) = 20
         * at u = 700 asin(20/600) / pi, 7.43 samples after 1000; the noise
         * (+-1 N against a slope of 2.7 N a sample) moves it < 0.4 sample */
        double u = 700.0 * asin(20.0 / 600.0) / PI_;
        double on = (1000.0 + u) / 1000.0, off = (1700.0 - u) / 1000.0;
        CHECK_MSG(fabs(ct[0].t_on - on) < 0.0012, "t_on %.5f, want %.5f", ct[0].t_on, on);
        CHECK_MSG(fabs(ct[0].t_off - off) < 0.0012, "t_off %.5f, want %.5f", ct[0].t_off, off);
        CHECK(ct[0].s_on >= 1007 && ct[0].s_on <= 1009 && !ct[0].starts_loaded);
        CHECK(ct[0].s_off >= 1692 && ct[0].s_off <= 1694 && !ct[0].ends_loaded);
        /* frames: the box average of frame 100 (samples 995..1005) is
         * below 20 N, of frame 101 above; off: frame 169 (1685..1695) above,
         * 170 below */
        CHECK_MSG(ct[0].f_on == 101 && ct[0].f_off == 170, "frames %zu..%zu", ct[0].f_on,
                  ct[0].f_off);
        CHECK(fabs(ct[0].peak_n - 600.0) < 3.0);
        CHECK(ct[1].s_on >= 2500 && ct[1].s_on <= 2501 && ct[1].ends_loaded &&
              isnan(ct[1].t_off) && ct[1].f_off == 300 && ct[1].s_off == 3000);
    }
    /* options: a 30 ms gap rule splits nothing more; min peak 700 N drops all */
    ofm_fp_contact_opts o;
    ofm_fp_contact_defaults(&o);
    o.min_peak_n = 700.0;
    free(ct);
    CHECK(ofm_fp_contacts(c, &ps, &o, &ct, &n, &err) == 0 && n == 0);
    ofm_fp_contact_defaults(&o);
    o.min_gap_s = 0.005; /* the 10 ms dip now ends the contact */
    free(ct);
    CHECK(ofm_fp_contacts(c, &ps, &o, &ct, &n, &err) == 0);
    CHECK_MSG(n == 3, "with a 5 ms gap: %zu contacts", n);
    free(ct);
    ofm_plates_free(&ps);
    ofm_c3d_free(c);
}

/* ---- feet on plates ------------------------------------------------------------ */

/* Two plates side by side along X: plate 1 x 0..600, plate 2 x 600..1200
 * (y 0..400), z down. */
static const float corners2[24] = {600, 0, 0, 0, 0, 0, 0, 400, 0, 600, 400, 0,
                                   1200, 0, 0, 600, 0, 0, 600, 400, 0, 1200, 400, 0};

static int scenario;

/* Loads: frames 50..110 on the plate(s) the scenario puts the foot on. */
static double load2(int plate, size_t s)
{
    double v = 0.0;
    int in = s >= 500 && s < 1100;
    if (scenario == 3) /* across both plates: heel on 1 first, toe on 2 later */
        v = plate == 0 ? (s >= 500 && s < 900 ? 400.0 : 0.0)
                       : (s >= 700 && s < 1100 ? 400.0 : 0.0);
    else if (plate == 0 && in)
        v = 500.0;
    return v;
}

/* Right foot heel/toe standing (z 30 mm) at x h..h+200 along +X over
 * frames 45..115, y 200; swinging high elsewhere. The left foot far away,
 * or (scenario 2) standing on plate 1 too. Scenario 4: the right foot
 * lands wholly on plate 1 and stands 300 mm further from frame 90 on, its
 * toe beyond the plate's edge. */
static void put_feet(ofm_c3d *c, double heel_x, long m[4])
{
    ofm_error err;
    const char *names[4] = {"RHEE", "RTOE", "LHEE", "LTOE"};
    for (int i = 0; i < 4; i++)
        m[i] = ofm_c3d_add_point(c, names[i], "", &err);
    for (size_t f = 0; f < c->nframes; f++)
        for (int i = 0; i < 4; i++) {
            float *x = ofm_c3d_sample(c, f, (size_t)m[i]);
            int right = i < 2, toe = i & 1;
            int stand = f >= 45 && f <= 115;
            double base = right ? heel_x : (scenario == 2 ? 300.0 : -2000.0);
            if (scenario == 4 && right && f >= 90) /* slides off the edge later */
                base += 300.0;
            x[0] = (float)(base + (toe ? 200.0 : 0.0) + (stand ? 0.0 : 1000.0 + 10.0 * (double)f));
            x[1] = (float)(right ? 200.0 : (scenario == 2 ? 100.0 : 200.0));
            x[2] = (float)(stand ? 30.0 : 150.0);
            x[3] = 1.0f;
        }
}

/* The lab turned so that its vertical is +Z (turn 0, as built), +Y (1:
 * (x, y, z) -> (x, z, -y)), +X (2: -> (z, x, y)) or -Z (3: -> (x, -y, -z)):
 * a sample or corner v in place. Exact in float. */
static void turn_lab(int turn, float *v)
{
    float x = v[0], y = v[1], z = v[2];
    if (turn == 1)
        v[1] = z, v[2] = -y;
    else if (turn == 2)
        v[0] = z, v[1] = x, v[2] = y;
    else if (turn == 3)
        v[1] = -y, v[2] = -z;
}

static void turn_trial(ofm_c3d *c, int turn)
{
    for (size_t i = 0; i < c->nframes * c->npoints; i++)
        turn_lab(turn, c->points + 4 * i);
    ofm_c3d_param *p = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    CHECK(p && p->type == OFM_C3D_FLOAT);
    for (size_t i = 0; p && p->type == OFM_C3D_FLOAT && i + 2 < p->count; i += 3)
        turn_lab(turn, (float *)p->data + i);
}

/* Which foot stands on which plates, in a lab with Z up and (the same
 * trial turned) with Y, X or -Z up: the floor is the plates' plane. */
static void test_stances(void)
{
    struct {
        int scen;
        double heel_x;
        int nstance, side, clean, strike;
        unsigned plates;
        const char *why;
    } cases[] = {
        {0, 150.0, 1, 1, 1, 1, 1u, ""},
        {1, 450.0, 1, 1, 0, 0, 1u, "not wholly"},    /* toe beyond plate 1's edge */
        {2, 150.0, 0, -1, 0, 0, 0u, ""},             /* both feet: the COP decides none */
        {3, 450.0, 1, 1, 1, 1, 3u, ""},              /* across both plates */
        {4, 150.0, 1, 1, 0, 1, 1u, "not wholly"},    /* lands inside, leaves the edge */
    };
    for (size_t kt = 0; kt < 4 * (sizeof cases / sizeof cases[0]); kt++) {
        size_t k = kt / 4;
        int turn = (int)(kt % 4);
        scenario = cases[k].scen;
        ofm_c3d *c = load_trial(160, 2, corners2, load2);
        if (!c) {
            CHECK(0);
            continue;
        }
        long m[4];
        put_feet(c, cases[k].heel_x, m);
        /* COP: under the foot's middle (type 2, M about the sensor 40 mm
         * below: for a COP p from the centre, Mx = p_y Fz + 40 Fy = p_y Fz,
         * My = -p_x Fz) */
        double foot_mid = cases[k].heel_x + 100.0;
        for (size_t s = 0; s < c->nframes * SPF; s++)
            for (int p = 0; p < 2; p++) {
                double *v = c->analog + s * 12 + 6 * (size_t)p;
                double cx = p == 0 ? 300.0 : 900.0;
                double px = foot_mid - cx, py = -(200.0 - 200.0); /* plate y = -Y */
                if (scenario == 3)
                    px = (p == 0 ? 500.0 : 700.0) - cx;
                v[3] = py * v[2];
                v[4] = -px * v[2];
            }
        turn_trial(c, turn);
        ofm_plates ps;
        ofm_error err;
        ofm_fp_contact *ct = NULL;
        ofm_fp_stance *st = NULL;
        size_t n = 0, ns = 0;
        CHECK(ofm_plates_read(c, &ps, &err) == 0 && ps.nusable == 2);
        CHECK(ofm_fp_contacts(c, &ps, NULL, &ct, &n, &err) == 0);
        ofm_fp_foot feet[2];
        memset(feet, 0, sizeof feet);
        feet[1].heel = m[0];
        feet[1].toe = m[1];
        feet[0].heel = m[2];
        feet[0].toe = m[3];
        CHECK(ofm_fp_stances(c, &ps, ct, n, feet, &st, &ns, &err) == 0);
        CHECK_MSG(ns == (size_t)cases[k].nstance, "case %zu turn %d: %zu stances", k, turn, ns);
        if (ns == 1 && cases[k].nstance == 1) {
            CHECK_MSG(st[0].side == cases[k].side && st[0].clean == cases[k].clean &&
                          st[0].strike_clean == cases[k].strike &&
                          st[0].plates == cases[k].plates && strstr(st[0].why, cases[k].why),
                      "case %zu turn %d: side %d clean %d strike %d plates %x why '%s'", k, turn,
                      st[0].side,
                      st[0].clean, st[0].strike_clean, st[0].plates, st[0].why);
            /* the load spans samples 500..1099: frame 50's box (495..505)
             * is loaded, 49's not; 110's (1095..1105) is, 111's not */
            CHECK_MSG(st[0].f_on == 50 && st[0].f_off == 111, "case %zu turn %d: frames "
                      "%zu..%zu", k, turn, st[0].f_on, st[0].f_off);
        }
        free(ct);
        free(st);
        ofm_plates_free(&ps);
        ofm_c3d_free(c);
    }
}

static void test_assignment(void)
{
    unsigned m[2];
    ofm_error err;
    CHECK(ofm_fp_assignment_parse("L=1,R=2+4", 4, m, &err) == 0 && m[0] == 1u && m[1] == 0xau);
    CHECK(ofm_fp_assignment_parse(" r = 3 ; l = - ", 4, m, &err) == 0 && m[0] == 0 && m[1] == 4u);
    CHECK(ofm_fp_assignment_parse("R=2", 0, m, &err) == 0 && m[0] == 0 && m[1] == 2u);
    CHECK(ofm_fp_assignment_parse("L=,R=1", 2, m, &err) == 0 && m[0] == 0 && m[1] == 1u);
    static const char *const bad[] = {"", "L=1,R=1", "L=5", "X=1", "L=1+", "L=1,L=2", "L=0",
                                      "L=1 2", "L:1", "L=99999999999"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int rc = ofm_fp_assignment_parse(bad[i], 4, m, &err);
        CHECK_MSG(rc == OFM_EUSAGE && strstr(err.msg, "force plate assignment") && m[0] == 0 &&
                      m[1] == 0,
                  "'%s' accepted (rc %d)", bad[i], rc);
    }
}

int main(void)
{
    test_types();
    test_box();
    test_contacts();
    test_stances();
    test_assignment();
    return test_finish();
}
