/*
 * detect.c — foot strike and foot off from the markers (Zeni et al. 2008,
 * refined) and from force plates (see include/ofm/gait.h, docs/gait.md).
 *
 * Owns: the working arrays of one detection (allocated and freed inside
 * ofm_events_detect()).
 *
 * Times are seconds from the capture start: sample index i of the trial is
 * at (first_frame - 1 + i) / rate.
 */
#include "ofm/gait.h"
#include "ofm/forceplate.h"
#include "util/detmath.h"
#include "util/select.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { SIDE_L = 0, SIDE_R = 1 };

#define FORCE_THRESHOLD_N 20.0
#define MIN_CONTACT_S 0.10
#define MIN_PEAK_N 100.0
#define MATCH_S 0.15          /* plate and kinematic events of one contact */
#define PROMINENCE 0.25       /* of the signal's 5-95 % range */

/* ---- markers ----------------------------------------------------------- */

/* Index of marker `name` (e.g. "LHEE"), matching a subject prefix
 * ("Matt:LHEE") and case; -1 when absent or never valid. */
static long find_marker(const ofm_c3d *c, const char *name)
{
    size_t n = strlen(name);
    for (size_t p = 0; p < c->npoints; p++) {
        const char *l = c->point_labels[p];
        size_t m = strlen(l);
        if (m < n)
            continue;
        const char *tail = l + m - n;
        if (tail != l && tail[-1] != ':')
            continue;
        size_t k = 0;
        while (k < n && toupper((unsigned char)tail[k]) == toupper((unsigned char)name[k]))
            k++;
        if (k != n)
            continue;
        for (size_t f = 0; f < c->nframes; f++)
            if (ofm_c3d_sample_valid(ofm_c3d_sample(c, f, p)))
                return (long)p;
    }
    return -1;
}

static long find_side(const ofm_c3d *c, int side, const char *const *names,
                      const char **used)
{
    char buf[16];
    for (size_t i = 0; names[i]; i++) {
        snprintf(buf, sizeof buf, "%c%s", side == SIDE_L ? 'L' : 'R', names[i]);
        long p = find_marker(c, buf);
        if (p >= 0) {
            *used = names[i];
            return p;
        }
    }
    return -1;
}

/* The first marker of names after `after` that the side has, or -1. */
static long find_next(const ofm_c3d *c, int side, const char *const *names, const char *after)
{
    size_t i = 0;
    while (names[i] && strcmp(names[i], after) != 0)
        i++;
    if (!names[i])
        return -1;
    const char *used;
    return find_side(c, side, names + i + 1, &used);
}

static int valid(const ofm_c3d *c, size_t f, long p)
{
    return p >= 0 && ofm_c3d_sample_valid(ofm_c3d_sample(c, f, (size_t)p));
}

/* Pelvis reference of frame f into v; 0 when none. */
typedef struct pelvis {
    long a, b;              /* one marker (b < 0) or the midpoint of two */
    const char *name;
} pelvis;

static int pelvis_at(const ofm_c3d *c, const pelvis *pv, size_t f, double v[3])
{
    if (!valid(c, f, pv->a) || (pv->b >= 0 && !valid(c, f, pv->b)))
        return 0;
    const float *s = ofm_c3d_sample(c, f, (size_t)pv->a);
    for (int k = 0; k < 3; k++)
        v[k] = s[k];
    if (pv->b >= 0) {
        const float *t = ofm_c3d_sample(c, f, (size_t)pv->b);
        for (int k = 0; k < 3; k++)
            v[k] = 0.5 * (v[k] + t[k]);
    }
    return 1;
}

static int find_pelvis(const ofm_c3d *c, pelvis *pv)
{
    pv->a = find_marker(c, "SACR");
    pv->b = -1;
    pv->name = "SACR";
    if (pv->a >= 0)
        return 0;
    pv->a = find_marker(c, "LPSI");
    pv->b = find_marker(c, "RPSI");
    pv->name = "LPSI/RPSI";
    if (pv->a >= 0 && pv->b >= 0)
        return 0;
    pv->a = find_marker(c, "LASI");
    pv->b = find_marker(c, "RASI");
    pv->name = "LASI/RASI";
    return pv->a >= 0 && pv->b >= 0 ? 0 : -1;
}

/* Horizontal walking direction: the pelvis's progression over the trial,
 * else the feet's heel -> toe pointing (treadmill). 0 or -1. */
static int walking_direction(const ofm_c3d *c, const pelvis *pv,
                             const long heel[2], const long toe[2], double d[2])
{
    double first[3] = {0, 0, 0}, last[3] = {0, 0, 0}, v[3];
    int have = 0;
    for (size_t f = 0; f < c->nframes; f++)
        if (pelvis_at(c, pv, f, v)) {
            if (!have)
                memcpy(first, v, sizeof v);
            memcpy(last, v, sizeof v);
            have = 1;
        }
    if (have) {
        double dx = last[0] - first[0], dy = last[1] - first[1];
        double n = dm_hypot(dx, dy);
        if (n >= 300.0) {
            d[0] = dx / n;
            d[1] = dy / n;
            return 0;
        }
    }
    double sx = 0.0, sy = 0.0;
    for (int s = 0; s < 2; s++)
        for (size_t f = 0; f < c->nframes; f++)
            if (valid(c, f, heel[s]) && valid(c, f, toe[s])) {
                const float *h = ofm_c3d_sample(c, f, (size_t)heel[s]);
                const float *t = ofm_c3d_sample(c, f, (size_t)toe[s]);
                double dx = t[0] - h[0], dy = t[1] - h[1], n = dm_hypot(dx, dy);
                if (n > 1e-6) {
                    sx += dx / n;
                    sy += dy / n;
                }
            }
    double n = dm_hypot(sx, sy);
    if (n < 1e-9)
        return -1;
    d[0] = sx / n;
    d[1] = sy / n;
    return 0;
}

/* ---- kinematic --------------------------------------------------------- */

/* s[f] = (marker - pelvis) . d, NAN where either is missing. */
static void relative_signal(const ofm_c3d *c, const pelvis *pv, long m,
                            const double d[2], double *s)
{
    double v[3];
    for (size_t f = 0; f < c->nframes; f++) {
        s[f] = NAN;
        if (m < 0 || !valid(c, f, m) || !pelvis_at(c, pv, f, v))
            continue;
        const float *x = ofm_c3d_sample(c, f, (size_t)m);
        s[f] = (x[0] - v[0]) * d[0] + (x[1] - v[1]) * d[1];
    }
}

/* 5-95 % range of the valid values of s (0 when fewer than 10). */
static double robust_range(const double *s, size_t n, double *tmp)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (!isnan(s[i]))
            tmp[k++] = s[i];
    if (k < 10)
        return 0.0;
    double lo = ofm_select_kth_d(tmp, k, (size_t)(0.05 * (double)(k - 1)));
    double hi = ofm_select_kth_d(tmp, k, (size_t)(0.95 * (double)(k - 1)));
    return hi - lo;
}

/* Maxima of sign*s (sign +1: maxima, -1: minima): a sample above both
 * neighbours (ties: the first), which the signal falls below by `prom` on
 * each side before rising above it again (on a side that ends at a gap or
 * the trial's end, by prom / 2), placed to a fraction of a frame by a
 * parabola through the three samples. Writes sample positions (0-based,
 * fractional) to pos; returns how many. */
static size_t extrema(const double *s, size_t n, double sign, double prom,
                      double *pos, size_t max)
{
    size_t k = 0;
    for (size_t i = 1; i + 1 < n && k < max; i++) {
        if (isnan(s[i - 1]) || isnan(s[i]) || isnan(s[i + 1]))
            continue;
        double a = sign * s[i - 1], b = sign * s[i], c = sign * s[i + 1];
        if (!(b > a && b >= c))
            continue;
        /* a plateau b == c: take it only where it ends by falling */
        size_t j = i + 1;
        while (j + 1 < n && !isnan(s[j + 1]) && sign * s[j + 1] == b)
            j++;
        if (j + 1 < n && !isnan(s[j + 1]) && sign * s[j + 1] > b)
            continue;
        int ok = 1;
        for (int dir = -1; dir <= 1 && ok; dir += 2) {
            double low = b;
            int edge = 1;
            for (long q = (long)i + dir; q >= 0 && q < (long)n; q += dir) {
                if (isnan(s[q]))
                    break;
                double v = sign * s[q];
                if (v > b) {
                    edge = 0;
                    break;
                }
                if (v < low)
                    low = v;
                if (b - low >= prom) {
                    edge = 0;
                    break;
                }
            }
            double need = edge ? 0.5 * prom : prom;
            if (b - low < need)
                ok = 0;
        }
        if (!ok)
            continue;
        double den = a - 2.0 * b + c, off = 0.0;
        if (den < 0.0)
            off = 0.5 * (a - c) / den;
        if (off > 0.5)
            off = 0.5;
        if (off < -0.5)
            off = -0.5;
        pos[k++] = (double)i + off;
        i = j;
    }
    return k;
}

/* Forward velocity (mm/s along d) of the heel (m >= 0) or the pelvis
 * (m < 0) at sample f by central differences; NAN where a neighbour is
 * missing. */
static double fwd_velocity(const ofm_c3d *c, const pelvis *pv, long m, const double d[2],
                           size_t f)
{
    if (f == 0 || f + 1 >= c->nframes)
        return NAN;
    double a[3], b[3];
    if (m >= 0) {
        if (!valid(c, f - 1, m) || !valid(c, f + 1, m))
            return NAN;
        const float *x = ofm_c3d_sample(c, f - 1, (size_t)m), *y = ofm_c3d_sample(c, f + 1, (size_t)m);
        for (int k = 0; k < 3; k++) {
            a[k] = x[k];
            b[k] = y[k];
        }
    } else if (!pelvis_at(c, pv, f - 1, a) || !pelvis_at(c, pv, f + 1, b))
        return NAN;
    return ((b[0] - a[0]) * d[0] + (b[1] - a[1]) * d[1]) * c->point_rate / 2.0;
}

/* Foot strike refined: the heel's position relative to the pelvis peaks
 * when the heel moves as fast as the pelvis (Zeni's event); the heel lands
 * a little later, while it sheds its speed. The foot strike is where the
 * heel's forward velocity falls through HEEL_FS_RATIO x the walking speed
 * (the pelvis's mean forward speed over +/- 0.5 s), searched over the
 * 0.2 s after the peak at sample position p0 and confirmed by the heel
 * coming to rest; p0 itself when the heel's velocity is not known there,
 * the heel does not rest, or the subject does not progress (treadmill). */
#define HEEL_FS_RATIO 0.5

/* A landing: the heel comes to rest (forward speed below `still`, a
 * quarter of the walking speed) within 0.15 s from sample f0 and stays so
 * for 0.1 s, and it does not slide backwards faster than `still` over the
 * 0.3 s from f0. A heel that swings through without stopping (no ground:
 * synthetic or shuffling data) gives no landing, and Zeni's event stays. */
static int heel_rests(const ofm_c3d *c, const pelvis *pv, long heel, const double d[2],
                      long f0, double still)
{
    long need = lround(0.1 * c->point_rate), start_by = f0 + lround(0.15 * c->point_rate);
    long end = f0 + lround(0.3 * c->point_rate), run = 0, rested = 0;
    if (need < 2)
        need = 2;
    for (long f = f0; f <= end && f + 1 < (long)c->nframes; f++) {
        double v = fwd_velocity(c, pv, heel, d, (size_t)f);
        if (!isnan(v) && v < -still)
            return 0;
        if (!isnan(v) && fabs(v) < still) {
            if (run == 0 && f > start_by && !rested)
                return 0;
            run++;
        } else
            run = 0;
        if (run >= need)
            rested = 1;
    }
    return rested;
}
static double refine_foot_strike(const ofm_c3d *c, const pelvis *pv, long heel,
                                 const double d[2], double p0)
{
    size_t n = c->nframes;
    long w = lround(0.5 * c->point_rate);
    long i0 = (long)floor(p0);
    double sum = 0.0;
    size_t k = 0;
    for (long f = i0 - w; f <= i0 + w; f++)
        if (f > 0 && f + 1 < (long)n) {
            double v = fwd_velocity(c, pv, -1, d, (size_t)f);
            if (!isnan(v)) {
                sum += v;
                k++;
            }
        }
    if (k < 3)
        return p0;
    double thr = HEEL_FS_RATIO * (sum / (double)k);
    if (thr < 100.0)
        return p0;
    long last = i0 + lround(0.2 * c->point_rate);
    for (long f = i0 < 1 ? 1 : i0; f < last && f + 2 < (long)n; f++) {
        double a = fwd_velocity(c, pv, heel, d, (size_t)f);
        double b = fwd_velocity(c, pv, heel, d, (size_t)f + 1);
        if (isnan(a) || isnan(b))
            return p0;
        if (a > thr && b <= thr) {
            double x = (double)f + (a - thr) / (a - b);
            return x > p0 && heel_rests(c, pv, heel, d, f + 1, 0.5 * thr) ? x : p0;
        }
    }
    return p0;
}

/* ---- force plates ------------------------------------------------------ */

typedef struct contact {
    double t_on, t_off;     /* seconds from the capture start; <0 = none */
    int side;               /* SIDE_L / SIDE_R */
} contact;

/* The clean stances of the plates (src/forceplate/: the foot alone and
 * wholly on one plate or adjacent plates through the contact) into *out
 * (malloc'd, caller frees); count in *n, plates in *nplates. Foot strike
 * and foot off at point frames, as Nexus stores events: the first frame
 * of the box-averaged load in contact and the first frame off. */
static int force_contacts(const ofm_c3d *c, const long heel[2], const long toe[2],
                          const long other[2][4], contact **out, size_t *n, size_t *nplates,
                          ofm_error *err)
{
    *out = NULL;
    *n = 0;
    *nplates = 0;
    ofm_plates ps;
    ofm_fp_contact *ct = NULL;
    ofm_fp_stance *st = NULL;
    size_t nct = 0, nst = 0;
    int rc = ofm_plates_read(c, &ps, err);
    if (rc)
        return rc;
    *nplates = ps.n;
    ofm_fp_foot feet[2];
    for (int s = 0; s < 2; s++) {
        memset(&feet[s], 0, sizeof feet[s]);
        feet[s].heel = heel[s];
        feet[s].toe = toe[s];
        for (int k = 0; k < 4; k++)
            if (other[s][k] >= 0)
                feet[s].other[feet[s].nother++] = other[s][k];
    }
    if ((rc = ofm_fp_contacts(c, &ps, NULL, &ct, &nct, err)) ||
        (rc = ofm_fp_stances(c, &ps, ct, nct, feet, &st, &nst, err)))
        goto done;
    *out = malloc((nst ? nst : 1) * sizeof **out);
    if (!*out) {
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory for contacts");
        goto done;
    }
    for (size_t i = 0; i < nst; i++) {
        if (!st[i].clean)
            continue;
        contact k;
        k.side = st[i].side;
        k.t_on = st[i].starts_loaded ? -1.0 : ps.t0 + (double)st[i].f_on / ps.point_rate;
        k.t_off = st[i].ends_loaded ? -1.0 : ps.t0 + (double)st[i].f_off / ps.point_rate;
        (*out)[(*n)++] = k;
    }
done:
    free(ct);
    free(st);
    ofm_plates_free(&ps);
    return rc;
}

/* ---- assembling -------------------------------------------------------- */

typedef struct cand {
    double t;
    int side, kind;         /* kind: 0 foot strike, 1 foot off */
    int force;
    int matched;
    long marker;            /* kinematic: the heel or toe it comes from */
} cand;

typedef struct candlist {
    size_t n, cap;
    cand *v;
} candlist;

static int push(candlist *l, cand c, ofm_error *err)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 32;
        cand *g = realloc(l->v, nc * sizeof *g);
        if (!g)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for events");
        l->v = g;
        l->cap = nc;
    }
    l->v[l->n++] = c;
    return 0;
}

static void note_add(ofm_detect_info *info, const char *fmt, const char *a,
                     const char *b)
{
    size_t l = strlen(info->note);
    if (l + 1 >= sizeof info->note)
        return;
    snprintf(info->note + l, sizeof info->note - l, fmt, a, b);
}

/* One foot cannot strike (or leave the floor) twice within 0.25 s: of two
 * such events of one side and kind (several plates under one foot, a
 * mutilated trial) the plate's is kept, else the first. */
#define MIN_SAME_S 0.25
static void drop_close(ofm_events *e, ofm_detect_info *info)
{
    size_t k = 0;
    for (size_t i = 0; i < e->n; i++) {
        ofm_event *v = &e->ev[i];
        long prev = -1;
        for (size_t j = k; j-- > 0;) {
            const ofm_event *w = &e->ev[j];
            if (v->time - w->time > MIN_SAME_S)
                break;
            if (w->context == v->context && ofm_event_kind_of(w) == ofm_event_kind_of(v)) {
                prev = (long)j;
                break;
            }
        }
        if (prev < 0) {
            e->ev[k++] = *v;
            continue;
        }
        ofm_event *w = &e->ev[prev];
        if (v->source == OFM_SOURCE_FORCE && w->source != OFM_SOURCE_FORCE) {
            /* the plate's replaces the earlier marker event: keep order */
            for (size_t j = (size_t)prev; j + 1 < k; j++)
                e->ev[j] = e->ev[j + 1];
            e->ev[k - 1] = *v;
        }
    }
    e->n = k;
    info->nforce = info->nkinematic = 0;
    for (size_t i = 0; i < k; i++) {
        info->nforce += e->ev[i].source == OFM_SOURCE_FORCE;
        info->nkinematic += e->ev[i].source == OFM_SOURCE_KINEMATIC;
    }
}

int ofm_events_detect(const ofm_c3d *c, ofm_detect_method method,
                      ofm_events *out, ofm_detect_info *info_out, ofm_error *err)
{
    static const char *const heel_names[] = {"HEE", "ANK", NULL};
    static const char *const toe_names[] = {"TOE", "HLX", "D1M", "P1M", NULL};
    ofm_detect_info info_local, *info = info_out ? info_out : &info_local;
    memset(info, 0, sizeof *info);
    ofm_events_init(out);
    /* Gait is captured at tens to a few thousand frames per second; a rate
     * outside [1, 100000] Hz is a damaged header, and event times made from
     * it would not fit EVENT:TIMES (float seconds). */
    if (!(c->point_rate >= 1.0 && c->point_rate <= 100000.0))
        return ofm_error_set(err, OFM_EFORMAT,
                             "POINT:RATE is %g Hz, not a capture rate (1 to 100000 Hz)",
                             c->point_rate);
    double rate = c->point_rate;
    double t0 = (double)(c->first_frame - 1) / rate;

    long heel[2], toe[2];
    const char *hname[2] = {"", ""}, *tname[2] = {"", ""};
    for (int s = 0; s < 2; s++) {
        heel[s] = find_side(c, s, heel_names, &hname[s]);
        toe[s] = find_side(c, s, toe_names, &tname[s]);
    }
    pelvis pv;
    int have_pelvis = find_pelvis(c, &pv) == 0;

    candlist kin = {0, 0, NULL}, frc = {0, 0, NULL};
    double *sig = NULL, *sig0 = NULL, *tmp = NULL, *pos = NULL;
    contact *ct = NULL;
    size_t nct = 0;
    int rc = -1;

    int sides = 0;
    int refine = method != OFM_DETECT_ZENI;
    if (method == OFM_DETECT_ZENI)
        method = OFM_DETECT_KINEMATIC;
    if (method != OFM_DETECT_FORCE) {
        double d[2];
        if (!have_pelvis) {
            if (method == OFM_DETECT_KINEMATIC) {
                ofm_error_set(err, OFM_EMODEL,
                              "no pelvis marker (SACR, LPSI+RPSI or LASI+RASI) for kinematic events");
                goto done;
            }
        } else if (walking_direction(c, &pv, heel, toe, d)) {
            if (method == OFM_DETECT_KINEMATIC) {
                ofm_error_set(err, OFM_EMODEL, "no walking direction: the pelvis does not "
                                               "progress and no foot has heel and toe");
                goto done;
            }
        } else {
            size_t n = c->nframes;
            sig = malloc((n ? n : 1) * sizeof *sig);
            sig0 = malloc((n ? n : 1) * sizeof *sig0);
            tmp = malloc((n ? n : 1) * sizeof *tmp);
            pos = malloc((n ? n : 1) * sizeof *pos);
            if (!sig || !sig0 || !tmp || !pos) {
                ofm_error_set(err, OFM_ENOMEM, "out of memory for %zu frames", n);
                goto done;
            }
            note_add(info, "pelvis %s%s", pv.name, "");
            for (int s = 0; s < 2; s++) {
                const char *sn = s == SIDE_L ? "left" : "right";
                for (int kind = 0; kind < 2; kind++) {
                    long m = kind == 0 ? heel[s] : toe[s];
                    if (m < 0) {
                        note_add(info, "; %s: no %s marker", sn, kind == 0 ? "heel (HEE/ANK)" : "toe (TOE/HLX/D1M/P1M)");
                        continue;
                    }
                    relative_signal(c, &pv, m, d, sig);
                    double range = robust_range(sig, n, tmp);
                    if (range < 50.0) /* the foot does not swing: no steps */
                        continue;
                    size_t k = extrema(sig, n, kind == 0 ? 1.0 : -1.0, PROMINENCE * range, pos, n);
                    for (size_t i = 0; i < k; i++) {
                        if (kind == 0 && refine)
                            pos[i] = refine_foot_strike(c, &pv, m, d, pos[i]);
                        cand cd = {t0 + pos[i] / rate, s, kind, 0, 0, m};
                        if (push(&kin, cd, err))
                            goto done;
                    }
                    /* where the marker is lost for a while (the heel for
                     * a whole phase), the next one of the list (ANK for
                     * HEE) gives the events it could not */
                    long fb = find_next(c, s, kind == 0 ? heel_names : toe_names,
                                        kind == 0 ? hname[s] : tname[s]);
                    if (fb >= 0) {
                        memcpy(sig0, sig, n * sizeof *sig);
                        relative_signal(c, &pv, fb, d, sig);
                        double r2 = robust_range(sig, n, tmp);
                        size_t k2 = r2 >= 50.0 ? extrema(sig, n, kind == 0 ? 1.0 : -1.0,
                                                         PROMINENCE * r2, pos, n) : 0;
                        for (size_t i = 0; i < k2; i++) {
                            long f = lround(pos[i]), lost = 0;
                            for (long q = f - 2; q <= f + 2; q++)
                                lost |= q < 0 || q >= (long)n || isnan(sig0[q]);
                            if (!lost)
                                continue;
                            if (kind == 0 && refine)
                                pos[i] = refine_foot_strike(c, &pv, fb, d, pos[i]);
                            cand cd = {t0 + pos[i] / rate, s, kind, 0, 0, fb};
                            if (push(&kin, cd, err))
                                goto done;
                        }
                    }
                    sides |= 1 << s;
                }
                note_add(info, "; %s %s", sn, heel[s] >= 0 ? c->point_labels[heel[s]] : "-");
                note_add(info, "/%s%s", toe[s] >= 0 ? c->point_labels[toe[s]] : "-", "");
            }
            if (!sides && method == OFM_DETECT_KINEMATIC) {
                ofm_error_set(err, OFM_EMODEL, "no heel (HEE/ANK) or toe (TOE) marker moves "
                                               "relative to the pelvis: no steps to detect");
                goto done;
            }
        }
    }

    if (method != OFM_DETECT_KINEMATIC) {
        long other[2][4];
        for (int s = 0; s < 2; s++) {
            static const char *const ank[] = {"ANK", NULL};
            const char *u;
            other[s][0] = find_side(c, s, ank, &u);
            other[s][1] = other[s][2] = other[s][3] = -1;
        }
        if (force_contacts(c, heel, toe, other, &ct, &nct, &info->nplates, err))
            goto done;
        if (info->nplates == 0 && method == OFM_DETECT_FORCE) {
            ofm_error_set(err, OFM_EMODEL, "no force plates (FORCE_PLATFORM:USED) for force events");
            goto done;
        }
        for (size_t i = 0; i < nct; i++) {
            if (ct[i].t_on >= 0.0) {
                cand cd = {ct[i].t_on, ct[i].side, 0, 1, 0, -1};
                if (push(&frc, cd, err))
                    goto done;
            }
            if (ct[i].t_off >= 0.0) {
                cand cd = {ct[i].t_off, ct[i].side, 1, 1, 0, -1};
                if (push(&frc, cd, err))
                    goto done;
            }
        }
    }

    if (method == OFM_DETECT_AUTO && !sides && info->nplates == 0) {
        ofm_error_set(err, OFM_EMODEL, "nothing to detect events from: no pelvis (SACR, "
                                       "LPSI+RPSI, LASI+RASI) with heel (HEE/ANK) or toe "
                                       "(TOE) markers, and no force plates");
        goto done;
    }

    /* auto: pair plate and kinematic events of one contact; the plate
     * event replaces the kinematic one, and the median difference shifts
     * the kinematic events the plates did not decide. */
    if (method == OFM_DETECT_AUTO && frc.n && kin.n) {
        double diff_sk[2][2][16], diff_k[2][32];
        size_t nsk[2][2] = {{0, 0}, {0, 0}}, nk[2] = {0, 0};
        for (size_t i = 0; i < frc.n; i++) {
            cand *f = &frc.v[i];
            cand *best = NULL;
            for (size_t j = 0; j < kin.n; j++) {
                cand *k = &kin.v[j];
                if (k->side == f->side && k->kind == f->kind && fabs(k->t - f->t) <= MATCH_S &&
                    (!best || fabs(k->t - f->t) < fabs(best->t - f->t)))
                    best = k;
            }
            if (!best)
                continue;
            best->matched = 1;
            double dt = f->t - best->t;
            if (nsk[f->side][f->kind] < 16)
                diff_sk[f->side][f->kind][nsk[f->side][f->kind]++] = dt;
            if (nk[f->kind] < 32)
                diff_k[f->kind][nk[f->kind]++] = dt;
        }
        for (int kind = 0; kind < 2; kind++) {
            double all = nk[kind] ? ofm_median_d(diff_k[kind], nk[kind]) : 0.0;
            info->offset[kind] = all;
            double per_side[2];
            for (int s = 0; s < 2; s++)
                per_side[s] = nsk[s][kind] ? ofm_median_d(diff_sk[s][kind], nsk[s][kind]) : all;
            for (size_t j = 0; j < kin.n; j++) {
                cand *k = &kin.v[j];
                if (k->kind != kind || k->matched)
                    continue;
                /* shifted only where the markers still exist */
                double fi = (k->t + per_side[k->side] - t0) * rate;
                long f = lround(fi);
                double v[3];
                if (f >= 0 && f < (long)c->nframes && valid(c, (size_t)f, k->marker) &&
                    pelvis_at(c, &pv, (size_t)f, v))
                    k->t += per_side[k->side];
            }
        }
    }

    /* the output: plate events, then kinematic events not replaced */
    for (int pass = 0; pass < 2; pass++) {
        candlist *l = pass == 0 ? &frc : &kin;
        for (size_t i = 0; i < l->n; i++) {
            const cand *cd = &l->v[i];
            if (pass == 1 && cd->matched)
                continue;
            if (pass == 1 && method == OFM_DETECT_AUTO) {
                /* a kinematic event close to a plate event of that foot and
                 * kind that was not paired is a duplicate */
                int dup = 0;
                for (size_t j = 0; j < frc.n && !dup; j++)
                    dup = frc.v[j].side == cd->side && frc.v[j].kind == cd->kind &&
                          fabs(frc.v[j].t - cd->t) <= MATCH_S;
                if (dup)
                    continue;
            }
            /* inside the frames where the markers exist: the trial's */
            double fi = (cd->t - t0) * rate;
            if (fi < 0.0)
                fi = 0.0;
            if (fi > (double)c->nframes - 1)
                continue;
            ofm_event e = ofm_event_make(cd->side == SIDE_L ? OFM_CONTEXT_LEFT : OFM_CONTEXT_RIGHT,
                                         cd->kind == 0 ? OFM_EVENT_FOOT_STRIKE : OFM_EVENT_FOOT_OFF,
                                         cd->t, rate,
                                         cd->force ? OFM_SOURCE_FORCE : OFM_SOURCE_KINEMATIC);
            if (e.frame < c->first_frame)
                e.frame = c->first_frame;
            if (e.frame > c->first_frame + (long)c->nframes - 1)
                e.frame = c->first_frame + (long)c->nframes - 1;
            if (ofm_events_add(out, &e, err))
                goto done;
            if (cd->force)
                info->nforce++;
            else
                info->nkinematic++;
        }
    }
    ofm_events_sort(out);
    drop_close(out, info);
    rc = 0;
done:
    free(kin.v);
    free(frc.v);
    free(sig);
    free(sig0);
    free(tmp);
    free(pos);
    free(ct);
    return rc;
}
