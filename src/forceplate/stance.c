/*
 * stance.c — which foot stands on which plates (ofm_fp_stances) and a
 * user's plate assignment ("L=1,R=2+4"); include/ofm/forceplate.h.
 *
 * Owns: the working arrays of one ofm_fp_stances call (freed before it
 * returns); the stance array it returns belongs to the caller.
 */
#include "ofm/forceplate.h"
#include "util/detmath.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STAND_MARGIN_MM 30.0   /* a marker standing over a plate */
#define STAND_HEIGHT_MM 40.0   /* above the marker's lowest height */
#define STAND_SPEED_MMS 500.0  /* horizontal speed of a standing marker */
#define SOLE_TIP_MM 30.0       /* the sole beyond the toe marker */
#define SOLE_TOL_MM 10.0       /* outline tolerance for the sole */
#define COP_FOOT_MM 60.0       /* COP from the heel-tip line of the foot */
#define JOIN_GAP_S 0.02        /* contacts of adjacent plates that touch */
#define END_S 0.1              /* a stance's start: the other foot off the
                                  plates this long after it */
#define END_SOLE_S 0.02        /* the sole inside over this long there (two
                                  frames at 100 Hz, at least one) */

static int valid_at(const ofm_c3d *c, size_t f, long m)
{
    return m >= 0 && (size_t)m < c->npoints && f < c->nframes &&
           ofm_c3d_marker_valid(ofm_c3d_sample(c, f, (size_t)m));
}

/* The floor as the stance code reads it: x, y along the floor, z up.
 * The plates lie on the floor, so up is the lab axis nearest to their
 * normals; its sign is where the feet's markers are, above the plates'
 * surface (the winding of CORNERS, which sets the sign of a plate's z
 * axis, is not trusted for it). Floor coordinate i is sgn[i] times lab
 * coordinate ax[i]: a rotation that only permutes and negates axes, so a
 * lab with Z up (every Vicon lab) reads its samples unchanged and a lab
 * with Y or X up reads them exactly turned. The plates' outlines and
 * centres in these coordinates. */
typedef struct floor_view {
    const ofm_plates *ps;
    int ax[3];
    double sgn[3];
    double q[OFM_FP_MAX_PLATES][4][2]; /* corners (x, y), mm */
    double cen[OFM_FP_MAX_PLATES][2];  /* surface centre (x, y), mm */
} floor_view;

/* Lab point l (mm) in floor coordinates. */
static void to_floor(const floor_view *v, const double l[3], double x[3])
{
    for (int k = 0; k < 3; k++)
        x[k] = v->sgn[k] * l[v->ax[k]];
}

/* +1 when the feet's markers (heel and toe of each foot, their valid
 * samples) lie on average above the usable plates' surface along lab axis
 * u, -1 below, 0 when there are none. */
static int feet_side(const ofm_c3d *c, const ofm_plates *ps, const ofm_fp_foot feet[2], int u)
{
    double h = 0.0, m = 0.0;
    size_t nh = 0, nm = 0;
    for (size_t p = 0; p < ps->n && p < OFM_FP_MAX_PLATES; p++)
        if (ps->plate[p].usable) {
            h += ps->plate[p].centre[u];
            nh++;
        }
    for (int s = 0; s < 2; s++) {
        long mk[2] = {feet[s].heel, feet[s].toe};
        for (int i = 0; i < 2; i++)
            for (size_t f = 0; f < c->nframes; f++)
                if (valid_at(c, f, mk[i])) {
                    m += ofm_c3d_sample(c, f, (size_t)mk[i])[u] * ps->point_mm;
                    nm++;
                }
    }
    if (!nh || !nm || m / (double)nm == h / (double)nh)
        return 0;
    return m / (double)nm > h / (double)nh ? 1 : -1;
}

static void floor_make(floor_view *v, const ofm_c3d *c, const ofm_plates *ps,
                       const ofm_fp_foot feet[2])
{
    double w[3] = {0, 0, 0};
    for (size_t p = 0; p < ps->n && p < OFM_FP_MAX_PLATES; p++)
        if (ps->plate[p].usable)
            for (int k = 0; k < 3; k++)
                w[k] += fabs(ps->plate[p].axis[2][k]);
    int u = 2; /* no usable plate: Z up */
    for (int k = 0; k < 2; k++)
        if (w[k] > w[u])
            u = k;
    double s = feet_side(c, ps, feet, u) < 0 ? -1.0 : 1.0;
    v->ps = ps;
    v->ax[0] = (u + 1) % 3, v->ax[1] = (u + 2) % 3, v->ax[2] = u;
    v->sgn[0] = 1.0, v->sgn[1] = s, v->sgn[2] = s; /* a proper rotation */
    for (size_t p = 0; p < ps->n && p < OFM_FP_MAX_PLATES; p++) {
        double x[3];
        for (int k = 0; k < 4; k++) {
            to_floor(v, ps->plate[p].corners[k], x);
            v->q[p][k][0] = x[0], v->q[p][k][1] = x[1];
        }
        to_floor(v, ps->plate[p].centre, x);
        v->cen[p][0] = x[0], v->cen[p][1] = x[1];
    }
}

/* Marker m of frame f in mm (the file's unit times ps->point_mm), floor
 * coordinates, into x; the marker must be valid there. */
static void at_mm(const ofm_c3d *c, const floor_view *v, size_t f, long m, double x[3])
{
    const float *s = ofm_c3d_sample(c, f, (size_t)m);
    double l[3];
    for (int k = 0; k < 3; k++)
        l[k] = s[k] * v->ps->point_mm;
    to_floor(v, l, x);
}

/* Signed distance (mm) of floor point (x, y) inside plate p's outline:
 * > 0 inside, the distance to the nearest edge; < 0 outside. */
static double inside_by(const floor_view *v, size_t p, double x, double y)
{
    const double(*q)[2] = v->q[p];
    double cx = v->cen[p][0], cy = v->cen[p][1], d = INFINITY;
    for (int k = 0; k < 4; k++) {
        const double *a = q[k], *b = q[(k + 1) % 4];
        double ex = b[0] - a[0], ey = b[1] - a[1], l = dm_hypot(ex, ey);
        if (l < 1e-9)
            return -INFINITY;
        double dc = (ex * (cy - a[1]) - ey * (cx - a[0])) / l;
        double dp = (ex * (y - a[1]) - ey * (x - a[0])) / l;
        if (dc < 0)
            dp = -dp;
        if (dp < d)
            d = dp;
    }
    return d;
}

/* Inside the union of the plates of mask, by at least -tol. */
static int inside_plates(const floor_view *v, unsigned mask, double x, double y, double tol)
{
    const ofm_plates *ps = v->ps;
    for (size_t p = 0; p < ps->n && p < 32; p++)
        if ((mask >> p & 1u) && ps->plate[p].usable && inside_by(v, p, x, y) >= -tol)
            return 1;
    return 0;
}

static double hspeed(const ofm_c3d *c, const floor_view *v, size_t f, long m)
{
    size_t a = f > 0 ? f - 1 : f, b = f + 1 < c->nframes ? f + 1 : f;
    if (a == b || !valid_at(c, a, m) || !valid_at(c, b, m))
        return INFINITY;
    double x[3], y[3];
    at_mm(c, v, a, m, x);
    at_mm(c, v, b, m, y);
    return dm_hypot(y[0] - x[0], y[1] - x[1]) * c->point_rate / (double)(b - a);
}

/* The foot's markers as one list. */
static size_t foot_list(const ofm_fp_foot *ft, long *m)
{
    size_t n = 0;
    if (ft->heel >= 0)
        m[n++] = ft->heel;
    if (ft->toe >= 0)
        m[n++] = ft->toe;
    for (size_t i = 0; i < ft->nother && i < OFM_FP_FOOT_MARKERS; i++)
        if (ft->other[i] >= 0)
            m[n++] = ft->other[i];
    return n;
}

typedef struct footinfo {
    long m[OFM_FP_FOOT_MARKERS + 2];
    size_t n;
    double zlow[OFM_FP_FOOT_MARKERS + 2];
} footinfo;

static void foot_prepare(const ofm_c3d *c, const floor_view *v, const ofm_fp_foot *ft,
                         footinfo *fi)
{
    fi->n = foot_list(ft, fi->m);
    for (size_t i = 0; i < fi->n; i++) {
        fi->zlow[i] = INFINITY;
        for (size_t f = 0; f < c->nframes; f++)
            if (valid_at(c, f, fi->m[i])) {
                double x[3];
                at_mm(c, v, f, fi->m[i], x);
                if (x[2] < fi->zlow[i])
                    fi->zlow[i] = x[2];
            }
    }
}

/* Frames of [f0, f1) in which a marker of the foot stands over the plates
 * of mask (low, nearly still, over the outline); *seen counts frames with
 * any of the foot's markers. */
static size_t frames_standing(const ofm_c3d *c, const floor_view *v, unsigned mask,
                              const footinfo *fi, size_t f0, size_t f1, size_t *seen)
{
    size_t nstand = 0;
    *seen = 0;
    for (size_t f = f0; f < f1 && f < c->nframes; f++) {
        int any = 0, st = 0;
        for (size_t i = 0; i < fi->n; i++) {
            if (!valid_at(c, f, fi->m[i]))
                continue;
            any = 1;
            double x[3];
            at_mm(c, v, f, fi->m[i], x);
            if (x[2] < fi->zlow[i] + STAND_HEIGHT_MM &&
                hspeed(c, v, f, fi->m[i]) < STAND_SPEED_MMS &&
                inside_plates(v, mask, x[0], x[1], STAND_MARGIN_MM))
                st = 1;
        }
        *seen += any;
        nstand += st;
    }
    return nstand;
}

/* The sole's points of frame f: heel, toe, a point SOLE_TIP_MM beyond the
 * toe along heel -> toe, and the other markers; *n of them. */
static size_t sole_points(const ofm_c3d *c, const floor_view *v, const ofm_fp_foot *ft,
                          size_t f, double pts[][2])
{
    size_t n = 0;
    double hx[3], tx[3];
    const double *hp = NULL, *tp = NULL;
    if (valid_at(c, f, ft->heel)) {
        at_mm(c, v, f, ft->heel, hx);
        hp = hx;
    }
    if (valid_at(c, f, ft->toe)) {
        at_mm(c, v, f, ft->toe, tx);
        tp = tx;
    }
    if (hp) {
        pts[n][0] = hp[0];
        pts[n++][1] = hp[1];
    }
    if (tp) {
        pts[n][0] = tp[0];
        pts[n++][1] = tp[1];
    }
    if (hp && tp) {
        double dx = tp[0] - hp[0], dy = tp[1] - hp[1], l = dm_hypot(dx, dy);
        if (l > 1.0) {
            pts[n][0] = tp[0] + SOLE_TIP_MM * dx / l;
            pts[n++][1] = tp[1] + SOLE_TIP_MM * dy / l;
        }
    }
    for (size_t i = 0; i < ft->nother && i < OFM_FP_FOOT_MARKERS; i++)
        if (valid_at(c, f, ft->other[i])) {
            double x[3];
            at_mm(c, v, f, ft->other[i], x);
            pts[n][0] = x[0];
            pts[n++][1] = x[1];
        }
    return n;
}

/* The sole of ft inside the plates of mask in every frame of [a, b), with
 * its heel and toe seen. */
static int sole_inside(const ofm_c3d *c, const floor_view *v, unsigned mask,
                       const ofm_fp_foot *ft, size_t a, size_t b)
{
    if (a >= b)
        return 0;
    for (size_t f = a; f < b; f++) {
        double pts[OFM_FP_FOOT_MARKERS + 3][2];
        if (!valid_at(c, f, ft->heel) || !valid_at(c, f, ft->toe))
            return 0;
        size_t np = sole_points(c, v, ft, f, pts);
        for (size_t k = 0; k < np; k++)
            if (!inside_plates(v, mask, pts[k][0], pts[k][1], SOLE_TOL_MM))
                return 0;
    }
    return 1;
}

/* Distance (mm) of (x, y) from the foot's heel -> tip segment in frame f;
 * INFINITY when the heel or the toe is missing. */
static double cop_from_foot(const ofm_c3d *c, const floor_view *v, const ofm_fp_foot *ft,
                            size_t f, double x, double y)
{
    if (!valid_at(c, f, ft->heel) || !valid_at(c, f, ft->toe))
        return INFINITY;
    double h[3], t[3];
    at_mm(c, v, f, ft->heel, h);
    at_mm(c, v, f, ft->toe, t);
    double dx = t[0] - h[0], dy = t[1] - h[1], l = dm_hypot(dx, dy);
    if (l < 1.0)
        return dm_hypot(x - h[0], y - h[1]);
    double ux = dx / l, uy = dy / l, len = l + SOLE_TIP_MM;
    double s = (x - h[0]) * ux + (y - h[1]) * uy;
    if (s < 0)
        s = 0;
    if (s > len)
        s = len;
    return dm_hypot(x - (h[0] + s * ux), y - (h[1] + s * uy));
}

/* The side a contact belongs to: the foot standing over the plate with
 * the COP under it; -1 when neither or both. */
static int contact_side(const ofm_c3d *c, const floor_view *v, const ofm_fp_contact *ct,
                        const ofm_fp_foot feet[2], const footinfo fi[2], int *both)
{
    const ofm_plates *ps = v->ps;
    unsigned mask = 1u << ct->plate;
    size_t f0 = ct->f_on, f1 = ct->f_off < ps->nframes ? ct->f_off : ps->nframes;
    size_t stand[2], seen[2], under[2] = {0, 0}, ncop = 0;
    for (int s = 0; s < 2; s++)
        stand[s] = frames_standing(c, v, mask, &fi[s], f0, f1, &seen[s]);
    for (size_t f = f0; f < f1; f++) {
        ofm_wrench w;
        double cop[3];
        if (ofm_plate_wrench_frame(c, ps, &ps->plate[ct->plate], f, &w) || isnan(w.cop[0]) ||
            w.load < 0.25 * ct->peak_n)
            continue;
        ncop++;
        to_floor(v, w.cop, cop);
        for (int s = 0; s < 2; s++)
            under[s] += cop_from_foot(c, v, &feet[s], f, cop[0], cop[1]) < COP_FOOT_MM;
    }
    *both = stand[0] > 0 && stand[1] > 0;
    for (int s = 0; s < 2; s++) {
        int o = 1 - s;
        /* the foot stands there, the other does not (or is not seen, but
         * then the COP must be under this foot all the time) */
        if (stand[s] == 0 || stand[o] > 0)
            continue;
        if (ncop && under[s] * 2 < ncop)
            continue;
        if (seen[o] == 0 && (ncop == 0 || under[s] < ncop))
            continue;
        return s;
    }
    return -1;
}

static int push_stance(ofm_fp_stance **v, size_t *n, size_t *cap, const ofm_fp_stance *st,
                       ofm_error *err)
{
    if (*n == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;
        ofm_fp_stance *g = realloc(*v, nc * sizeof *g);
        if (!g)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for plate stances");
        *v = g;
        *cap = nc;
    }
    (*v)[(*n)++] = *st;
    return 0;
}

static int by_time(const void *a, const void *b)
{
    const ofm_fp_stance *x = a, *y = b;
    return x->s_on < y->s_on ? -1 : x->s_on > y->s_on ? 1 : x->side - y->side;
}

int ofm_fp_stances(const ofm_c3d *c, const ofm_plates *ps, const ofm_fp_contact *ct,
                   size_t nct, const ofm_fp_foot feet[2], ofm_fp_stance **out, size_t *n,
                   ofm_error *err)
{
    *out = NULL;
    *n = 0;
    if (nct == 0)
        return 0;
    floor_view fv;
    floor_make(&fv, c, ps, feet);
    const floor_view *v = &fv;
    footinfo fi[2];
    for (int s = 0; s < 2; s++)
        foot_prepare(c, v, &feet[s], &fi[s]);
    int *side = malloc(nct * sizeof *side), *done = calloc(nct, sizeof *done);
    size_t cap = 0;
    int rc = 0;
    if (!side || !done) {
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory for plate stances");
        goto end;
    }
    for (size_t i = 0; i < nct; i++) {
        int both = 0;
        side[i] = ct[i].plate < 32 ? contact_side(c, v, &ct[i], feet, fi, &both) : -1;
    }
    size_t join = (size_t)lround(JOIN_GAP_S * ps->analog_rate);
    for (size_t i = 0; i < nct; i++) {
        if (done[i] || side[i] < 0)
            continue;
        /* this contact and those of the same foot on other plates that
         * overlap it in time (transitively): one stance */
        ofm_fp_stance st;
        memset(&st, 0, sizeof st);
        st.side = side[i];
        st.plates = 1u << ct[i].plate;
        st.s_on = ct[i].s_on;
        st.s_off = ct[i].s_off;
        done[i] = 1;
        size_t first = i, last = i;
        for (int grew = 1; grew;) {
            grew = 0;
            for (size_t j = 0; j < nct; j++) {
                if (done[j] || side[j] != st.side || (st.plates >> ct[j].plate & 1u))
                    continue;
                if (ct[j].s_on <= st.s_off + join && ct[j].s_off + join >= st.s_on) {
                    st.plates |= 1u << ct[j].plate;
                    if (ct[j].s_on < st.s_on) {
                        st.s_on = ct[j].s_on;
                        first = j;
                    }
                    if (ct[j].s_off > st.s_off) {
                        st.s_off = ct[j].s_off;
                        last = j;
                    }
                    done[j] = 1;
                    grew = 1;
                }
            }
        }
        st.t_on = ct[first].t_on;
        st.f_on = ct[first].f_on;
        st.starts_loaded = ct[first].starts_loaded;
        st.t_off = ct[last].t_off;
        st.f_off = ct[last].f_off;
        st.ends_loaded = ct[last].ends_loaded;
        /* clean: the other foot never stands on these plates, and the
         * sole lies inside their outlines through the stance */
        size_t f0 = st.f_on, f1 = st.f_off < ps->nframes ? st.f_off : ps->nframes, seen;
        st.clean = 1;
        if (frames_standing(c, v, st.plates, &fi[1 - st.side], f0, f1, &seen) > 0) {
            st.clean = 0;
            snprintf(st.why, sizeof st.why, "the other foot is on the plate");
        }
        for (size_t f = f0; f < f1 && st.clean; f++) {
            double pts[OFM_FP_FOOT_MARKERS + 3][2];
            size_t np = sole_points(c, v, &feet[st.side], f, pts);
            for (size_t k = 0; k < np && st.clean; k++)
                if (!inside_plates(v, st.plates, pts[k][0], pts[k][1], SOLE_TOL_MM)) {
                    st.clean = 0;
                    snprintf(st.why, sizeof st.why, "the foot is not wholly on the plate");
                }
        }
        st.strike_clean = st.clean && !st.starts_loaded;
        if (!st.clean) {
            size_t w = (size_t)lround(END_S * c->point_rate);
            size_t ws = (size_t)lround(END_SOLE_S * c->point_rate);
            ws = ws < 1 ? 1 : ws;
            size_t b = f0 + ws < f1 ? f0 + ws : f1;
            st.strike_clean = !st.starts_loaded &&
                              sole_inside(c, v, st.plates, &feet[st.side], f0, b) &&
                              frames_standing(c, v, st.plates, &fi[1 - st.side], f0,
                                              f0 + w < f1 ? f0 + w : f1, &seen) == 0;
        }
        if (push_stance(out, n, &cap, &st, err)) {
            rc = -1;
            goto end;
        }
    }
    if (*n > 1)
        qsort(*out, *n, sizeof **out, by_time);
end:
    free(side);
    free(done);
    if (rc) {
        free(*out);
        *out = NULL;
        *n = 0;
    }
    return rc;
}

/* ---- "L=1,R=2+4" ------------------------------------------------------------------ */

int ofm_fp_assignment_parse(const char *text, size_t nplates, unsigned mask[2], ofm_error *err)
{
    mask[0] = mask[1] = 0;
    size_t lim = nplates ? nplates : OFM_FP_MAX_PLATES;
    if (lim > OFM_FP_MAX_PLATES)
        lim = OFM_FP_MAX_PLATES;
    const char *p = text ? text : "";
    int seen[2] = {0, 0};
    for (;;) {
        while (isspace((unsigned char)*p))
            p++;
        if (!*p)
            break;
        char sd = (char)toupper((unsigned char)*p);
        int s = sd == 'L' ? 0 : sd == 'R' ? 1 : -1;
        if (s < 0 || seen[s])
            goto bad;
        seen[s] = 1;
        p++;
        while (isspace((unsigned char)*p))
            p++;
        if (*p != '=')
            goto bad;
        p++;
        while (isspace((unsigned char)*p))
            p++;
        if (*p == '-') {
            p++;
        } else if (isdigit((unsigned char)*p)) {
            for (;;) {
                unsigned long v = 0;
                if (!isdigit((unsigned char)*p))
                    goto bad;
                while (isdigit((unsigned char)*p)) {
                    v = v * 10 + (unsigned long)(*p - '0');
                    if (v > 1000)
                        goto bad;
                    p++;
                }
                if (v < 1 || v > lim) {
                    mask[0] = mask[1] = 0;
                    return ofm_error_set(err, OFM_EUSAGE,
                                         "force plate assignment \"%s\": plate %lu is not one of "
                                         "1..%zu", text, v, lim);
                }
                unsigned bit = 1u << (v - 1);
                if ((mask[0] | mask[1]) & bit) {
                    mask[0] = mask[1] = 0;
                    return ofm_error_set(err, OFM_EUSAGE,
                                         "force plate assignment \"%s\": plate %lu is given twice",
                                         text, v);
                }
                mask[s] |= bit;
                while (isspace((unsigned char)*p))
                    p++;
                if (*p != '+')
                    break;
                p++;
                while (isspace((unsigned char)*p))
                    p++;
            }
        }
        while (isspace((unsigned char)*p))
            p++;
        if (*p == ',' || *p == ';') {
            p++;
            continue;
        }
        if (*p)
            goto bad;
    }
    if (!seen[0] && !seen[1])
        goto bad;
    return 0;
bad:
    mask[0] = mask[1] = 0;
    return ofm_error_set(err, OFM_EUSAGE,
                         "force plate assignment \"%s\": expected e.g. L=1,R=2+4 (plates "
                         "1-based, '+' between plates, '-' for none)", text ? text : "");
}
