/*
 * forceplate.c — FORCE_PLATFORM geometry, the ground reaction per analog
 * sample and per point frame, contact intervals and feet on plates
 * (include/ofm/forceplate.h has the conventions).
 *
 * Owns: the plate array of an ofm_plates (ofm_plates_free), and the
 * working arrays of ofm_fp_contacts / ofm_fp_stances (freed before they
 * return; their results belong to the caller).
 */
#include "ofm/forceplate.h"
#include "util/detmath.h"
#include "util/select.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- geometry -------------------------------------------------------------- */

static int unit3(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(n > 1e-9) || !isfinite(n))
        return -1;
    for (int k = 0; k < 3; k++)
        v[k] /= n;
    return 0;
}

/* "Nm", "N.m", "N m", "N*m" (any case): moments in N m. */
static int is_newton_metre(const char *u)
{
    char s[16];
    size_t k = 0;
    for (; *u && k + 1 < sizeof s; u++)
        if (!isspace((unsigned char)*u) && *u != '.' && *u != '*' && *u != '-')
            s[k++] = (char)tolower((unsigned char)*u);
    s[k] = '\0';
    return strcmp(s, "nm") == 0;
}

static void plate_skip(ofm_plate *pl, const char *why)
{
    pl->usable = 0;
    snprintf(pl->why, sizeof pl->why, "%s", why);
}

/* Plate p of c; mm: millimetres per POINT:UNITS unit, the unit of CORNERS
 * and ORIGIN (0: a unit we do not know). */
static void read_plate(const ofm_c3d *c, size_t p, double mm, ofm_plate *pl)
{
    memset(pl, 0, sizeof *pl);
    pl->moment_scale = 1.0;
    pl->cop_scale = 1.0;
    if (mm == 0.0) {
        plate_skip(pl, "POINT:UNITS, the unit of FORCE_PLATFORM:CORNERS, is not m, cm or mm");
        return;
    }
    double type = 0.0;
    if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "TYPE", p, &type) || !(type >= 1.0) ||
        type > 4.0 || type != (double)(int)type) {
        plate_skip(pl, "FORCE_PLATFORM:TYPE is missing or not 1-4");
        return;
    }
    pl->type = (int)type;
    pl->nchan = pl->type == 3 ? 8 : 6;
    const ofm_c3d_param *ch = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CHANNEL");
    size_t per = ch && ch->ndim >= 1 && ch->dims[0] > 0 ? (size_t)ch->dims[0] : 0;
    if (per < pl->nchan) {
        plate_skip(pl, "FORCE_PLATFORM:CHANNEL has too few channels per plate");
        return;
    }
    for (size_t k = 0; k < pl->nchan; k++) {
        double v;
        if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "CHANNEL", p * per + k, &v) ||
            !(v >= 1.0) || v > (double)c->nanalog) {
            plate_skip(pl, "FORCE_PLATFORM:CHANNEL names no ANALOG channel");
            return;
        }
        pl->chan[k] = (size_t)v - 1;
    }
    if (pl->type == 4) {
        const ofm_c3d_param *m = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CAL_MATRIX");
        if (!m || m->count < 36 * (p + 1)) {
            plate_skip(pl, "FORCE_PLATFORM:CAL_MATRIX is missing for a type 4 plate");
            return;
        }
        for (size_t i = 0; i < 36; i++)
            if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "CAL_MATRIX", 36 * p + i, &pl->cal[i]) ||
                !isfinite(pl->cal[i])) {
                plate_skip(pl, "FORCE_PLATFORM:CAL_MATRIX is not numeric");
                return;
            }
    }
    if (pl->type == 1 || pl->type == 2) {
        char u[32];
        size_t mc = pl->chan[pl->type == 1 ? 5 : 3];
        if (ofm_c3d_param_string(c, "ANALOG", "UNITS", mc, u, sizeof u) == 0 && is_newton_metre(u))
            pl->moment_scale = 1000.0;
    }
    if (pl->type == 1) { /* the centre of pressure channels in m or cm */
        char u[32];
        double s;
        if (ofm_c3d_param_string(c, "ANALOG", "UNITS", pl->chan[3], u, sizeof u) == 0 &&
            (s = ofm_units_mm(u)) > 1.0)
            pl->cop_scale = s;
    }
    for (size_t k = 0; k < 4; k++)
        for (size_t j = 0; j < 3; j++)
            if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "CORNERS", 12 * p + 3 * k + j,
                                     &pl->corners[k][j]) ||
                !isfinite(pl->corners[k][j])) {
                plate_skip(pl, "FORCE_PLATFORM:CORNERS is missing or not numeric");
                return;
            } else
                pl->corners[k][j] *= mm;
    double x[3], y[3], z[3];
    for (int j = 0; j < 3; j++) {
        x[j] = pl->corners[0][j] - pl->corners[1][j];
        y[j] = pl->corners[0][j] - pl->corners[3][j];
        pl->centre[j] = 0.25 * (pl->corners[0][j] + pl->corners[1][j] + pl->corners[2][j] +
                                pl->corners[3][j]);
    }
    if (unit3(x) || unit3(y)) {
        plate_skip(pl, "FORCE_PLATFORM:CORNERS do not span a plate");
        return;
    }
    z[0] = x[1] * y[2] - x[2] * y[1];
    z[1] = x[2] * y[0] - x[0] * y[2];
    z[2] = x[0] * y[1] - x[1] * y[0];
    if (unit3(z)) {
        plate_skip(pl, "FORCE_PLATFORM:CORNERS do not span a plate");
        return;
    }
    memcpy(pl->axis[0], x, sizeof x);
    memcpy(pl->axis[1], y, sizeof y);
    memcpy(pl->axis[2], z, sizeof z);
    double o[3] = {0, 0, 0};
    for (size_t j = 0; j < 3; j++)
        if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "ORIGIN", 3 * p + j, &o[j]) ||
            !isfinite(o[j]))
            o[j] = 0.0;
        else
            o[j] *= mm;
    if (pl->type == 3) {
        pl->kistler_a = fabs(o[0]);
        pl->kistler_b = fabs(o[1]);
        pl->origin[2] = fabs(o[2]);
    } else if (pl->type != 1) {
        double s = o[2] < 0 ? -1.0 : 1.0;
        for (int j = 0; j < 3; j++)
            pl->origin[j] = s * o[j];
    }
    pl->usable = 1;
}

int ofm_plates_read(const ofm_c3d *c, ofm_plates *out, ofm_error *err)
{
    memset(out, 0, sizeof *out);
    double used = 0.0;
    if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "USED", 0, &used) || !(used >= 1.0) ||
        c->nanalog == 0 || c->analog_per_frame == 0 || !c->analog || !(c->point_rate > 0.0))
        return 0;
    size_t n = used > OFM_FP_MAX_PLATES ? OFM_FP_MAX_PLATES : (size_t)used;
    out->plate = calloc(n, sizeof *out->plate);
    if (!out->plate)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for %zu force plates", n);
    out->n = n;
    out->point_rate = c->point_rate;
    out->spf = c->analog_per_frame;
    out->analog_rate = c->point_rate * (double)c->analog_per_frame;
    out->nframes = c->nframes;
    out->nsamples = c->nframes * c->analog_per_frame;
    out->t0 = (double)(c->first_frame - 1) / c->point_rate;
    (void)ofm_c3d_point_mm(c, &out->point_mm, NULL); /* 0 unknown: read_plate says so */
    for (size_t p = 0; p < n; p++) {
        read_plate(c, p, out->point_mm, &out->plate[p]);
        out->nusable += out->plate[p].usable;
    }
    return 0;
}

void ofm_plates_free(ofm_plates *p)
{
    free(p->plate);
    memset(p, 0, sizeof *p);
}

/* ---- the wrench ---------------------------------------------------------------- */

int ofm_plate_channels(const ofm_c3d *c, const ofm_plate *pl, size_t s, double v[8])
{
    for (size_t k = 0; k < 8; k++)
        v[k] = 0.0;
    if (!pl->usable || s >= c->nframes * c->analog_per_frame || !c->analog)
        return -1;
    const double *a = c->analog + s * c->nanalog;
    for (size_t k = 0; k < pl->nchan; k++)
        v[k] = isfinite(a[pl->chan[k]]) ? a[pl->chan[k]] : 0.0;
    return 0;
}

int ofm_plate_channels_frame(const ofm_c3d *c, const ofm_plates *ps, const ofm_plate *pl,
                             size_t k, double v[8])
{
    for (size_t j = 0; j < 8; j++)
        v[j] = 0.0;
    if (!pl->usable || k >= ps->nframes || ps->nsamples == 0)
        return -1;
    long spf = (long)ps->spf, half = spf / 2;
    long lo = (long)k * spf - half, hi = (long)k * spf + half;
    if (lo < 0)
        lo = 0;
    if (hi > (long)ps->nsamples - 1)
        hi = (long)ps->nsamples - 1;
    double u[8];
    for (long s = lo; s <= hi; s++) {
        ofm_plate_channels(c, pl, (size_t)s, u);
        for (size_t j = 0; j < pl->nchan; j++)
            v[j] += u[j];
    }
    for (size_t j = 0; j < pl->nchan; j++)
        v[j] /= (double)(hi - lo + 1);
    return 0;
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void to_lab(const ofm_plate *pl, const double v[3], double o[3])
{
    for (int j = 0; j < 3; j++)
        o[j] = pl->axis[0][j] * v[0] + pl->axis[1][j] * v[1] + pl->axis[2][j] * v[2];
}

void ofm_plate_wrench_of(const ofm_plate *pl, const double v[8], ofm_wrench *w)
{
    double f[3], mc[3];
    if (pl->type == 1) {
        /* Fx Fy Fz, COP (x, y) on the surface from its centre, Tz */
        f[0] = v[0];
        f[1] = v[1];
        f[2] = v[2];
        double p[3] = {v[3] * pl->cop_scale, v[4] * pl->cop_scale, 0.0};
        cross(p, f, mc);
        mc[2] += v[5] * pl->moment_scale;
    } else {
        double m[3];
        if (pl->type == 3) {
            double a = pl->kistler_a, b = pl->kistler_b;
            f[0] = v[0] + v[1];
            f[1] = v[2] + v[3];
            f[2] = v[4] + v[5] + v[6] + v[7];
            m[0] = b * (v[4] + v[5] - v[6] - v[7]);
            m[1] = a * (-v[4] + v[5] + v[6] - v[7]);
            m[2] = b * (-v[0] + v[1]) + a * (v[2] - v[3]);
        } else if (pl->type == 4) {
            double u[6];
            for (int i = 0; i < 6; i++) {
                u[i] = 0.0;
                for (int j = 0; j < 6; j++)
                    u[i] += pl->cal[i + 6 * j] * v[j];
            }
            memcpy(f, u, sizeof f);
            memcpy(m, u + 3, sizeof m);
        } else {
            memcpy(f, v, sizeof f);
            for (int j = 0; j < 3; j++)
                m[j] = v[3 + j] * pl->moment_scale;
        }
        /* about the surface centre: M_c = M_o + origin x F */
        double oxf[3];
        cross(pl->origin, f, oxf);
        for (int j = 0; j < 3; j++)
            mc[j] = m[j] + oxf[j];
    }
    to_lab(pl, f, w->force);
    to_lab(pl, mc, w->moment);
    w->load = -f[2];
    if (fabs(f[2]) >= OFM_FP_COP_MIN_N) {
        double p[3] = {-mc[1] / f[2], mc[0] / f[2], 0.0}, pl_lab[3];
        to_lab(pl, p, pl_lab);
        for (int j = 0; j < 3; j++)
            w->cop[j] = pl->centre[j] + pl_lab[j];
        w->free_moment = mc[2] - (p[0] * f[1] - p[1] * f[0]);
    } else {
        w->cop[0] = w->cop[1] = w->cop[2] = NAN;
        w->free_moment = NAN;
    }
}

static void wrench_none(ofm_wrench *w)
{
    memset(w, 0, sizeof *w);
    w->cop[0] = w->cop[1] = w->cop[2] = NAN;
    w->free_moment = NAN;
}

int ofm_plate_wrench_sample(const ofm_c3d *c, const ofm_plate *pl, size_t s, ofm_wrench *w)
{
    double v[8];
    if (ofm_plate_channels(c, pl, s, v)) {
        wrench_none(w);
        return -1;
    }
    ofm_plate_wrench_of(pl, v, w);
    return 0;
}

int ofm_plate_wrench_frame(const ofm_c3d *c, const ofm_plates *ps, const ofm_plate *pl,
                           size_t k, ofm_wrench *w)
{
    double v[8];
    if (ofm_plate_channels_frame(c, ps, pl, k, v)) {
        wrench_none(w);
        return -1;
    }
    ofm_plate_wrench_of(pl, v, w);
    return 0;
}

/* ---- contacts --------------------------------------------------------------------- */

void ofm_fp_contact_defaults(ofm_fp_contact_opts *o)
{
    o->threshold_n = 20.0;
    o->release_n = 20.0;
    o->min_gap_s = 0.02;
    o->min_duration_s = 0.10;
    o->min_peak_n = 100.0;
}

#define UNLOADED_BAND_N 10.0

/* Plate channel k of the analog sample a, as ofm_plate_channels gives it. */
static double channel_at(const double *a, const ofm_plate *pl, size_t k)
{
    return k < pl->nchan && isfinite(a[pl->chan[k]]) ? a[pl->chan[k]] : 0.0;
}

/* The wrench's load (-F_z in plate axes, ofm_wrench.load) of analog
 * sample s alone: the normal force of ofm_plate_wrench_of by the same
 * operations in the same order (the same bits), from the channels it
 * needs, without the moments, the lab axes and the centre of pressure,
 * which finding contacts does not use (the whole wrench per sample made
 * ofm_fp_contacts 2.4 times as long). */
static double sample_load(const ofm_c3d *c, const ofm_plate *pl, size_t s)
{
    if (!pl->usable || s >= c->nframes * c->analog_per_frame || !c->analog)
        return 0.0; /* as wrench_none */
    const double *a = c->analog + s * c->nanalog;
    if (pl->type == 3)
        return -(channel_at(a, pl, 4) + channel_at(a, pl, 5) + channel_at(a, pl, 6) +
                 channel_at(a, pl, 7));
    if (pl->type == 4) {
        double u = 0.0;
        for (size_t j = 0; j < 6; j++)
            u += pl->cal[2 + 6 * j] * channel_at(a, pl, j);
        return -u;
    }
    return -channel_at(a, pl, 2); /* types 1 and 2: Fz is the third channel */
}

/* The plate's load less its unloaded level at every sample into x (count
 * ps->nsamples), oriented so that loading is positive. */
static void plate_load(const ofm_c3d *c, const ofm_plates *ps, const ofm_plate *pl, double *x,
                       double *tmp)
{
    size_t ns = ps->nsamples;
    double hi = -INFINITY, lo = INFINITY;
    for (size_t s = 0; s < ns; s++) {
        x[s] = sample_load(c, pl, s);
        hi = fmax(hi, x[s]);
        lo = fmin(lo, x[s]);
    }
    if (ns == 0)
        return;
    /* corners in the other order (the plate's z up): loads are negative */
    double sign = -lo > hi ? -1.0 : 1.0;
    for (size_t s = 0; s < ns; s++) {
        x[s] *= sign;
        tmp[s] = x[s];
    }
    /* unloaded level: the median of the samples within UNLOADED_BAND_N of
     * the lowest tenth's edge: the unloaded plate's own samples, its noise
     * on both sides (a treadmill belt is unloaded only a fifth of the
     * time, so a quarter would reach into its loads) */
    double q = ofm_select_kth_d(tmp, ns, ns / 10);
    size_t nb = 0;
    for (size_t s = 0; s < ns; s++)
        if (fabs(x[s] - q) <= UNLOADED_BAND_N)
            tmp[nb++] = x[s];
    double base = nb ? ofm_median_d(tmp, nb) : 0.0;
    for (size_t s = 0; s < ns; s++)
        x[s] -= base;
}

/* The box average of x for frame k (as ofm_plate_channels_frame). */
static double box(const double *x, const ofm_plates *ps, size_t k)
{
    long spf = (long)ps->spf, half = spf / 2;
    long lo = (long)k * spf - half, hi = (long)k * spf + half;
    if (lo < 0)
        lo = 0;
    if (hi > (long)ps->nsamples - 1)
        hi = (long)ps->nsamples - 1;
    double s = 0.0;
    for (long i = lo; i <= hi; i++)
        s += x[i];
    return hi >= lo ? s / (double)(hi - lo + 1) : 0.0;
}

static int push_contact(ofm_fp_contact **v, size_t *n, size_t *cap, const ofm_fp_contact *ct,
                        ofm_error *err)
{
    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;
        ofm_fp_contact *g = realloc(*v, nc * sizeof *g);
        if (!g)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for plate contacts");
        *v = g;
        *cap = nc;
    }
    (*v)[(*n)++] = *ct;
    return 0;
}

/* The contacts of plate p on its load x. */
static int contacts_of(const ofm_plates *ps, size_t p, const double *x,
                       const ofm_fp_contact_opts *o, ofm_fp_contact **out, size_t *n,
                       size_t *cap, ofm_error *err)
{
    size_t ns = ps->nsamples;
    size_t gap = (size_t)lround(o->min_gap_s * ps->analog_rate);
    double arate = ps->analog_rate;
    size_t s = 0;
    while (s < ns) {
        if (!(x[s] > o->threshold_n)) {
            s++;
            continue;
        }
        size_t on = s, off = ns;
        double peak = 0.0;
        size_t q = s;
        while (q < ns) {
            if (x[q] > peak)
                peak = x[q];
            if (x[q] < o->release_n) {
                /* unloaded for at least min_gap, or to the end: the end */
                size_t r = q;
                while (r < ns && x[r] < o->threshold_n && r - q < gap)
                    r++;
                if (r - q >= gap || r == ns) {
                    off = q;
                    break;
                }
                q = r;
                continue;
            }
            q++;
        }
        s = off < ns ? off + 1 : ns;
        double dur = (double)(off - on) / arate;
        if (dur < o->min_duration_s || peak < o->min_peak_n)
            continue;
        ofm_fp_contact ct;
        memset(&ct, 0, sizeof ct);
        ct.plate = p;
        ct.s_on = on;
        ct.s_off = off;
        ct.peak_n = peak;
        ct.starts_loaded = on == 0;
        ct.ends_loaded = off >= ns;
        if (ct.starts_loaded)
            ct.t_on = NAN;
        else {
            double a = x[on - 1], b = x[on];
            double fr = b > a ? (o->threshold_n - a) / (b - a) : 1.0;
            ct.t_on = ps->t0 + ((double)(on - 1) + fr) / arate;
        }
        if (ct.ends_loaded)
            ct.t_off = NAN;
        else {
            double a = x[off - 1], b = x[off];
            double fr = a > b ? (a - o->release_n) / (a - b) : 1.0;
            ct.t_off = ps->t0 + ((double)(off - 1) + fr) / arate;
        }
        /* at point frames, on the box-averaged load */
        size_t spf = ps->spf, k0 = on / spf >= 2 ? on / spf - 2 : 0;
        size_t k1 = off / spf + 2 < ps->nframes ? off / spf + 2 : ps->nframes - 1;
        ct.f_on = ct.starts_loaded ? 0 : k1 + 1;
        for (size_t k = k0; k <= k1 && !ct.starts_loaded; k++)
            if (box(x, ps, k) > o->threshold_n) {
                ct.f_on = k;
                break;
            }
        if (ct.f_on > k1)
            ct.f_on = on / spf;
        ct.f_off = ps->nframes;
        if (!ct.ends_loaded) {
            size_t last = ct.f_on;
            for (size_t k = ct.f_on; k <= k1; k++)
                if (box(x, ps, k) >= o->release_n)
                    last = k;
            ct.f_off = last + 1;
        }
        if (push_contact(out, n, cap, &ct, err))
            return -1;
    }
    return 0;
}

int ofm_fp_contacts(const ofm_c3d *c, const ofm_plates *ps, const ofm_fp_contact_opts *opt,
                    ofm_fp_contact **out, size_t *n, ofm_error *err)
{
    *out = NULL;
    *n = 0;
    ofm_fp_contact_opts o;
    if (opt)
        o = *opt;
    else
        ofm_fp_contact_defaults(&o);
    if (!(o.release_n <= o.threshold_n))
        o.release_n = o.threshold_n;
    if (ps->nusable == 0 || ps->nsamples < 2)
        return 0;
    double *x = malloc(ps->nsamples * sizeof *x), *tmp = malloc(ps->nsamples * sizeof *tmp);
    size_t cap = 0;
    int rc = 0;
    if (!x || !tmp)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory for the force plates");
    for (size_t p = 0; p < ps->n && rc == 0; p++) {
        if (!ps->plate[p].usable)
            continue;
        plate_load(c, ps, &ps->plate[p], x, tmp);
        rc = contacts_of(ps, p, x, &o, out, n, &cap, err);
    }
    free(x);
    free(tmp);
    if (rc) {
        free(*out);
        *out = NULL;
        *n = 0;
    }
    return rc;
}
