/*
 * detect_kin.c — foot strike and foot off from the markers
 * (detect_priv.h, docs/gait.md).
 *
 * Steps are found as Zeni et al. (2008) find them: foot strike candidates
 * at the maxima of the heel's position relative to the pelvis along the
 * walking direction, foot offs at the minima of the toe's. That is where
 * the marker moves over the ground as fast as the body does, before the
 * foot lands and before the toe leaves. Each is then placed where the
 * foot's speed over the ground crosses a share of the walking speed:
 *  - foot strike: the first of the heel and the toe markers whose forward
 *    speed over the ground falls below FS_SHARE of the walking speed and
 *    which then comes to rest (a heel strike: the heel; a toe-first
 *    contact: the toe);
 *  - foot off: where the toe's forward speed over the ground rises
 *    through FO_SHARE of the walking speed after it stood still.
 * Speeds are relative to the pelvis plus the speed of the ground under it
 * (the walking speed, or a treadmill's belt): the negated speed of the
 * foot that stands (the slowest foot marker relative to the pelvis, its
 * median over +-0.5 s). The walking direction is the pelvis's local
 * progression over +-0.5 s (turns), or where the pelvis stays in place (a
 * treadmill) the feet's heel-to-toe pointing. Where a step shows no
 * landing or no standing toe (no ground in the data, gaps), Zeni's time
 * stays. Near the trial's ends, a step whose extremum lies outside the
 * data but whose landing or take-off it shows is found from the crossing
 * itself.
 *
 * Owns: its working arrays and the markers' speed tables (freed before
 * det_kinematic returns).
 */
#include "gait/detect_priv.h"
#include "util/detmath.h"
#include "util/select.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROMINENCE 0.25      /* of the signal's 5-95 % range */
#define FS_SHARE 0.20     /* foot strike: the foot's speed over the ground below this
                             x walking speed (forward and vertical) */
#define FO_SHARE 0.85     /* foot off: the toe's forward speed rising through this */
#define REST_SHARE 0.15   /* a foot at rest after landing: below this */
#define STAND_SHARE 0.20  /* a toe standing before foot off: below this */
#define SWING_SHARE 1.20     /* a foot swinging: above this x walking speed */
#define MIN_WALK_MMS 150.0   /* slower is not walking: no refinement */
#define WINDOW_S 0.5         /* local direction and walking speed */
#define SAME_STEP_S 0.25     /* two events of one foot and kind closer: one step */

int det_cands_push(det_cands *l, det_cand c, ofm_error *err)
{
    if (l->n == l->cap) {
        size_t nc = l->cap ? 2 * l->cap : 32;
        det_cand *g = realloc(l->v, nc * sizeof *g);
        if (!g)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for events");
        l->v = g;
        l->cap = nc;
    }
    l->v[l->n++] = c;
    return 0;
}

void det_cands_free(det_cands *l)
{
    free(l->v);
    memset(l, 0, sizeof *l);
}

/* ---- the trial's geometry ---------------------------------------------------- */

typedef struct kin {
    const ofm_c3d *c;
    const det_markers *m;
    size_t n;
    double rate;
    long half;               /* derivative half-span, frames (about 10 ms) */
    long win;                /* WINDOW_S in frames */
    double *px, *py;         /* pelvis, horizontal (NAN where missing) */
    double *dx, *dy;         /* local walking direction (NAN where unknown) */
    double *g;               /* ground speed under the pelvis, mm/s (NAN: unknown) */
    double *tmp;
    double *floor;           /* per point: its floor height (NAN: not yet) */
    double **vrel;           /* per point: vrel_at of every frame, made at its
                                first use (NULL: not yet); NULL: none kept */
} kin;

static void hpos(const kin *k, size_t f, long p, double *x, double *y)
{
    const float *s = ofm_c3d_sample(k->c, f, (size_t)p);
    *x = s[k->m->h0];
    *y = s[k->m->h1];
}

static int ref_h(const kin *k, const det_pelvis *pv, size_t f, double *x, double *y)
{
    if (!det_valid(k->c, f, pv->a) || (pv->b >= 0 && !det_valid(k->c, f, pv->b)))
        return 0;
    hpos(k, f, pv->a, x, y);
    if (pv->b >= 0) {
        double x2, y2;
        hpos(k, f, pv->b, &x2, &y2);
        *x = 0.5 * (*x + x2);
        *y = 0.5 * (*y + y2);
    }
    return 1;
}

/* The pelvis of every frame: the first reference (sacrum, PSIS, ASIS) the
 * frame has, a later one moved by its median offset from the first where
 * both exist, so the position does not jump where the sacrum is lost. */
static void pelvis_track(kin *k)
{
    const det_markers *m = k->m;
    for (size_t f = 0; f < k->n; f++)
        if (!ref_h(k, &m->refs[0], f, &k->px[f], &k->py[f]))
            k->px[f] = k->py[f] = NAN;
    for (size_t r = 1; r < m->nrefs; r++) {
        size_t nb = 0;
        double *ox = k->tmp, *oy = k->dx; /* scratch: dx is filled later */
        for (size_t f = 0; f < k->n; f++) {
            double x, y;
            if (!isnan(k->px[f]) && ref_h(k, &m->refs[r], f, &x, &y)) {
                ox[nb] = k->px[f] - x;
                oy[nb++] = k->py[f] - y;
            }
        }
        if (nb < 10)
            continue; /* no offset known: not used */
        double mx = ofm_median_d(ox, nb), my = ofm_median_d(oy, nb);
        for (size_t f = 0; f < k->n; f++) {
            double x, y;
            if (isnan(k->px[f]) && ref_h(k, &m->refs[r], f, &x, &y)) {
                k->px[f] = x + mx;
                k->py[f] = y + my;
            }
        }
    }
}

/* The feet's heel -> toe pointing summed over frames [a, b] (prefix sums
 * in cx, cy: cx[f + 1] - cx[a] ...). */
static int pointing(const double *cx, const double *cy, long a, long b, double *x, double *y)
{
    double sx = cx[b + 1] - cx[a], sy = cy[b + 1] - cy[a], l = dm_hypot(sx, sy);
    if (!(l > 1e-9))
        return 0;
    *x = sx / l;
    *y = sy / l;
    return 1;
}

/* Local walking direction of every frame. 0, or -1 when there is none at
 * all (the pelvis does not progress and no foot has heel and toe). */
static int directions(kin *k, ofm_error *err)
{
    size_t n = k->n;
    double *cx = calloc(n + 1, sizeof *cx), *cy = calloc(n + 1, sizeof *cy);
    if (!cx || !cy) {
        free(cx);
        free(cy);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for %zu frames", n);
    }
    for (size_t f = 0; f < n; f++) {
        double sx = 0.0, sy = 0.0;
        for (int s = 0; s < 2; s++) {
            const det_foot *ft = &k->m->foot[s];
            if (!ft->nheel || !ft->ntoe || !det_valid(k->c, f, ft->heel[0]) ||
                !det_valid(k->c, f, ft->toe[0]))
                continue;
            double hx, hy, tx, ty;
            hpos(k, f, ft->heel[0], &hx, &hy);
            hpos(k, f, ft->toe[0], &tx, &ty);
            double l = dm_hypot(tx - hx, ty - hy);
            if (l > 1e-6) {
                sx += (tx - hx) / l;
                sy += (ty - hy) / l;
            }
        }
        cx[f + 1] = cx[f] + sx;
        cy[f + 1] = cy[f] + sy;
    }
    /* the whole trial's, for frames that have no local one */
    double gx = NAN, gy = NAN;
    long first = -1, last = -1;
    for (size_t f = 0; f < n; f++)
        if (!isnan(k->px[f])) {
            if (first < 0)
                first = (long)f;
            last = (long)f;
        }
    if (first >= 0 && dm_hypot(k->px[last] - k->px[first], k->py[last] - k->py[first]) >= 300.0) {
        double l = dm_hypot(k->px[last] - k->px[first], k->py[last] - k->py[first]);
        gx = (k->px[last] - k->px[first]) / l;
        gy = (k->py[last] - k->py[first]) / l;
    } else if (n && !pointing(cx, cy, 0, (long)n - 1, &gx, &gy))
        gx = gy = NAN;
    int any = 0;
    for (size_t f = 0; f < n; f++) {
        long lo = (long)f - k->win, hi = (long)f + k->win;
        if (lo < 0)
            lo = 0;
        if (hi > (long)n - 1)
            hi = (long)n - 1;
        long a = -1, b = -1;
        for (long q = lo; q <= (long)f; q++)
            if (!isnan(k->px[q])) {
                a = q;
                break;
            }
        for (long q = hi; q >= (long)f; q--)
            if (!isnan(k->px[q])) {
                b = q;
                break;
            }
        double x = NAN, y = NAN;
        if (a >= 0 && b > a) {
            double vx = k->px[b] - k->px[a], vy = k->py[b] - k->py[a], l = dm_hypot(vx, vy);
            if (l * k->rate / (double)(b - a) >= MIN_WALK_MMS) {
                x = vx / l;
                y = vy / l;
            }
        }
        if (isnan(x) && !pointing(cx, cy, lo, hi, &x, &y)) {
            x = gx;
            y = gy;
        }
        k->dx[f] = x;
        k->dy[f] = y;
        any |= !isnan(x);
    }
    free(cx);
    free(cy);
    return any ? 0 : -1;
}

/* (marker - pelvis) . direction at frame f; NAN where unknown. */
static double rel_at(const kin *k, long m, long f)
{
    if (f < 0 || f >= (long)k->n || !det_valid(k->c, (size_t)f, m) || isnan(k->px[f]) ||
        isnan(k->dx[f]))
        return NAN;
    double x, y;
    hpos(k, (size_t)f, m, &x, &y);
    return (x - k->px[f]) * k->dx[f] + (y - k->py[f]) * k->dy[f];
}

/* d/dt of (marker - pelvis) along frame f's direction, over +-half. */
static double vrel_calc(const kin *k, long m, long f)
{
    long a = f - k->half, b = f + k->half;
    if (a < 0 || b >= (long)k->n || isnan(k->dx[f]) || !det_valid(k->c, (size_t)a, m) ||
        !det_valid(k->c, (size_t)b, m) || isnan(k->px[a]) || isnan(k->px[b]))
        return NAN;
    double xa, ya, xb, yb;
    hpos(k, (size_t)a, m, &xa, &ya);
    hpos(k, (size_t)b, m, &xb, &yb);
    double ex = (xb - k->px[b]) - (xa - k->px[a]), ey = (yb - k->py[b]) - (ya - k->py[a]);
    return (ex * k->dx[f] + ey * k->dy[f]) * k->rate / (double)(b - a);
}

/* vrel_calc from marker m's table of every frame, made at the marker's
 * first use (the ground speed and the refinements ask for the same
 * frames many times); computed each time without the memory. */
static double vrel_at(const kin *k, long m, long f)
{
    if (!k->vrel || m < 0 || (size_t)m >= k->c->npoints || f < 0 || f >= (long)k->n)
        return vrel_calc(k, m, f);
    if (!k->vrel[m]) {
        double *t = malloc(k->n * sizeof *t);
        if (!t)
            return vrel_calc(k, m, f);
        for (size_t q = 0; q < k->n; q++)
            t[q] = vrel_calc(k, m, (long)q);
        k->vrel[m] = t;
    }
    return k->vrel[m][f];
}

/* Ground speed under the pelvis: with both feet seen, minus the slowest
 * foot marker's speed relative to the pelvis (the foot that stands),
 * median over the window; else the pelvis's own forward speed, mean
 * over the window. */
static void ground_speed(kin *k)
{
    size_t n = k->n;
    long mk[4];
    int nm = 0, sides = 0;
    for (int s = 0; s < 2; s++) {
        const det_foot *ft = &k->m->foot[s];
        if (ft->nheel)
            mk[nm++] = ft->heel[0];
        if (ft->ntoe)
            mk[nm++] = ft->toe[0];
        sides += ft->nheel || ft->ntoe;
    }
    double *raw = k->tmp;
    for (size_t f = 0; f < n; f++) {
        raw[f] = NAN;
        if (sides == 2) {
            double mn = INFINITY;
            for (int i = 0; i < nm; i++) {
                double v = vrel_at(k, mk[i], (long)f);
                if (!isnan(v) && v < mn)
                    mn = v;
            }
            if (isfinite(mn))
                raw[f] = -mn;
        } else if (f > 0 && f + 1 < n && !isnan(k->px[f - 1]) && !isnan(k->px[f + 1]) &&
                   !isnan(k->dx[f])) {
            raw[f] = ((k->px[f + 1] - k->px[f - 1]) * k->dx[f] +
                      (k->py[f + 1] - k->py[f - 1]) * k->dy[f]) * k->rate / 2.0;
        }
    }
    double *buf = malloc((size_t)(2 * k->win + 1) * sizeof *buf);
    size_t ns = 0; /* both feet: the window's values, sorted as it slides */
    for (size_t f = 0; f < n; f++) {
        k->g[f] = NAN;
        if (!buf)
            continue;
        long lo = (long)f - k->win, hi = (long)f + k->win;
        if (sides == 2) {
            if (lo > 0 && !isnan(raw[lo - 1])) /* frame lo - 1 leaves */
                ofm_sorted_remove(buf, &ns, raw[lo - 1]);
            for (long q = f ? hi : 0; q <= hi && q < (long)n; q++)
                if (!isnan(raw[q])) /* frame hi enters (at f = 0, 0..hi) */
                    ofm_sorted_insert(buf, &ns, raw[q]);
            if (ns * 4 >= (size_t)k->win) /* an eighth of the window or more */
                k->g[f] = ofm_sorted_median(buf, ns);
            continue;
        }
        size_t m = 0;
        double sum = 0.0;
        for (long q = lo < 0 ? 0 : lo; q <= hi && q < (long)n; q++)
            if (!isnan(raw[q])) {
                m++;
                sum += raw[q];
            }
        if (m * 4 < (size_t)k->win) /* fewer than an eighth of the window */
            continue;
        k->g[f] = sum / (double)m;
    }
    free(buf);
}

/* ---- Zeni's extrema ------------------------------------------------------------ */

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
static size_t extrema(const double *s, size_t n, double sign, double prom, double *pos,
                      size_t max)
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

/* ---- the refinements ------------------------------------------------------------ */

/* The marker's forward speed over the ground at frame f (NAN unknown). */
static double ground_u(const kin *k, long m, long f)
{
    if (f < 0 || f >= (long)k->n || isnan(k->g[f]))
        return NAN;
    double v = vrel_at(k, m, f);
    return isnan(v) ? NAN : v + k->g[f];
}

/* Its speed over the ground in the walking direction and vertically
 * (the lateral part aside: a foot may sway as it lands). */
static double ground_sp(const kin *k, long m, long f)
{
    double u = ground_u(k, m, f);
    long a = f - k->half, b = f + k->half;
    if (isnan(u) || !det_valid(k->c, (size_t)a, m) || !det_valid(k->c, (size_t)b, m))
        return NAN;
    double za = ofm_c3d_sample(k->c, (size_t)a, (size_t)m)[k->m->up];
    double zb = ofm_c3d_sample(k->c, (size_t)b, (size_t)m)[k->m->up];
    double vz = (zb - za) * k->rate / (double)(b - a);
    return dm_hypot(u, vz);
}

static double walk_at(const kin *k, long f)
{
    if (f < 0)
        f = 0;
    if (f >= (long)k->n)
        f = (long)k->n - 1;
    return k->g[f];
}

/* A run of at least `need` frames in [f0, f1] where below * walking speed
 * > u > -walking speed / 2 (at rest, not sliding back). */
static int rests(const kin *k, long m, long f0, long f1, double share, long need)
{
    long run = 0;
    for (long f = f0; f <= f1 && f < (long)k->n; f++) {
        double u = ground_u(k, m, f), w = walk_at(k, f);
        if (!isnan(u) && u < share * w && u > -0.5 * w) {
            if (++run >= need)
                return 1;
        } else
            run = 0;
    }
    return 0;
}

static long frames(const kin *k, double s)
{
    return lround(s * k->rate);
}

static long need_run(const kin *k)
{
    long r = frames(k, 0.04);
    return r < 2 ? 2 : r;
}

/* The first downward crossing of share x walking speed by marker m's
 * ground speed in frames [f0, f1], followed by rest; NAN when none. */
/* A landing that sinks or slides (a flat or toe-first foot): where the
 * marker stopped advancing (forward speed below FS_SHARE) within FLOOR_MM
 * of its floor height more than SINK_S before its speed (forward and
 * vertical) fell below FS_SHARE, the foot was down at the former. */
#define FLOOR_MM 10.0
#define SINK_S 0.05

/* Marker m's height above its floor: the tenth percentile of its heights
 * over the trial, where a foot marker stands (NAN unknown). */
static double above_floor(const kin *k, long m, long f)
{
    if (!det_valid(k->c, (size_t)f, m))
        return NAN;
    if (isnan(k->floor[m])) {
        size_t nv = 0;
        double *h = malloc(k->n * sizeof *h);
        if (!h)
            return NAN;
        for (size_t q = 0; q < k->n; q++)
            if (det_valid(k->c, q, m))
                h[nv++] = k->m->up_sign * ofm_c3d_sample(k->c, q, (size_t)m)[k->m->up];
        k->floor[m] = nv ? ofm_select_kth_d(h, nv, nv / 10) : INFINITY;
        free(h);
    }
    return k->m->up_sign * ofm_c3d_sample(k->c, (size_t)f, (size_t)m)[k->m->up] - k->floor[m];
}

/* Where marker m lands in frames [f0, f1]: the first downward crossing of
 * FS_SHARE x walking speed by its speed over the ground (forward and
 * vertical), followed by rest; or, for a landing that sinks or slides (see
 * FLOOR_MM), the earlier instant it stopped advancing near its floor. NAN
 * when it does not land there. */
/* The ankle marker (a foot without a heel marker) sits above the heel and
 * rolls over it after contact: it is still moving when the heel stops. */
#define ANKLE_FS_SHARE 0.35

/* FS_SHARE, or for an ankle marker ANKLE_FS_SHARE. */
static double fs_share(const kin *k, long m)
{
    for (int s = 0; s < 2; s++)
        if (m == k->m->foot[s].ankle)
            return ANKLE_FS_SHARE;
    return FS_SHARE;
}

static double landing(const kin *k, long m, long f0, long f1)
{
    if (f0 < 1)
        f0 = 1;
    double down = NAN;
    for (long f = f0; f <= f1 && f < (long)k->n; f++) {
        double a = ground_u(k, m, f - 1), b = ground_u(k, m, f), w = walk_at(k, f);
        double h = above_floor(k, m, f);
        if (isnan(a) || isnan(b) || isnan(h) || !(w >= MIN_WALK_MMS))
            continue;
        double thr = fs_share(k, m) * w;
        if (b < thr && h < FLOOR_MM) {
            down = a > thr ? (double)(f - 1) + (a - thr) / (a - b) : (double)f;
            break;
        }
    }
    for (long f = f0; f <= f1 && f < (long)k->n; f++) {
        double a = ground_sp(k, m, f - 1), b = ground_sp(k, m, f), w = walk_at(k, f);
        if (isnan(a) || isnan(b) || !(w >= MIN_WALK_MMS))
            continue;
        double thr = fs_share(k, m) * w;
        if (a > thr && b <= thr) {
            double x = (double)(f - 1) + (a - thr) / (a - b);
            if (!rests(k, m, f, f + frames(k, 0.15), REST_SHARE, need_run(k)))
                return NAN;
            return isnan(down) || x - down <= SINK_S * k->rate ? x : down;
        }
    }
    return NAN;
}

/* Foot strike of a step whose Zeni maximum is at p (marker am): the
 * earliest landing of the anchor marker and of the foot's toe. */
static double refine_fs(const kin *k, const det_foot *ft, long am, double p)
{
    long f0 = (long)floor(p), f1 = f0 + frames(k, 0.25);
    double best = landing(k, am, f0, f1);
    for (size_t i = 0; i < ft->ntoe; i++) {
        long t = ft->toe[i];
        long q = lround(p);
        if (!det_valid(k->c, (size_t)(q < 0 ? 0 : q), t))
            continue;
        double x = landing(k, t, f0 - frames(k, 0.1), f1);
        if (!isnan(x) && (isnan(best) || x < best))
            best = x;
        break;
    }
    return isnan(best) ? p : best;
}

/* Foot off of a step whose Zeni minimum of the toe m is at p: the last
 * upward crossing of FO_SHARE x walking speed before it, after the toe
 * stood; p when there is none. */
static double refine_fo(const kin *k, long m, double p)
{
    long fp = (long)ceil(p), lo = fp - frames(k, 0.2);
    if (lo < 1)
        lo = 1;
    for (long f = fp; f >= lo; f--) {
        double a = ground_u(k, m, f - 1), b = ground_u(k, m, f), w = walk_at(k, f);
        if (isnan(a) || isnan(b) || !(w >= MIN_WALK_MMS))
            return p;
        double thr = FO_SHARE * w;
        if (a < thr && b >= thr) {
            double x = (double)(f - 1) + (thr - a) / (b - a);
            if (x > p + 1.0)
                return p;
            if (rests(k, m, f - frames(k, 0.3), f - 1, STAND_SHARE, need_run(k)))
                return x;
            return p;
        }
    }
    return p;
}

/* A kinematic event at sample position x of marker m. */
static det_cand make_cand(const kin *k, double x, int side, int kind, long m)
{
    double t0 = (double)(k->c->first_frame - 1) / k->rate;
    det_cand cd = {t0 + x / k->rate, side, kind, 0, 0, m, NAN, NAN};
    long f = lround(x);
    if (f >= 0 && f < (long)k->n) {
        if (!isnan(k->dx[f]))
            cd.heading = dm_atan2(k->dy[f], k->dx[f]);
        cd.speed = k->g[f];
    }
    return cd;
}

/* ---- steps at the trial's ends ------------------------------------------------------- */

/* The data of marker m is valid over frames [a, b] (clipped)? */
static long first_valid_before(const kin *k, long m, long f, long span)
{
    long q = f;
    while (q - 1 >= 0 && q - 1 >= f - span && !isnan(ground_u(k, m, q - 1)))
        q--;
    return q;
}

/* A swing before frame f: marker m moved over the ground faster than
 * SWING_SHARE x walking speed within span frames, or its data begins (the
 * trial's start, a gap) within them with the marker still moving forward
 * faster than FS_SHARE x walking speed. */
static int swung_before(const kin *k, long m, long f, long span)
{
    long q0 = first_valid_before(k, m, f, span);
    for (long q = q0; q < f; q++) {
        double u = ground_u(k, m, q), w = walk_at(k, q);
        if (u > SWING_SHARE * w)
            return 1;
    }
    if (q0 > f - span) { /* the data begins inside the span */
        double u = ground_u(k, m, q0), w = walk_at(k, q0);
        return q0 < f && u > FS_SHARE * w;
    }
    return 0;
}

/* A swing after frame f: faster than SWING_SHARE x walking speed within
 * span frames, or the data ends inside them with the marker speeding up. */
static int swings_after(const kin *k, long m, long f, long span)
{
    long q = f;
    for (; q <= f + span && q < (long)k->n; q++) {
        double u = ground_u(k, m, q), w = walk_at(k, q);
        if (isnan(u))
            break;
        if (u > SWING_SHARE * w)
            return 1;
    }
    if (q <= f + span) { /* the data ends inside the span */
        double a = ground_u(k, m, f), b = ground_u(k, m, q - 1);
        return q - 1 > f && b > a && b > FO_SHARE * walk_at(k, q - 1);
    }
    return 0;
}

static int near_event(const det_cands *out, size_t from, int side, int kind, double t,
                      double span)
{
    for (size_t i = from; i < out->n; i++)
        if (out->v[i].side == side && out->v[i].kind == kind && fabs(out->v[i].t - t) < span)
            return 1;
    return 0;
}

/* The speed orphans() watches cross its threshold: over the ground
 * (walking direction and vertical) for a landing, in the walking direction
 * for a take-off. */
static double orphan_speed(const kin *k, long m, long f, int kind)
{
    return kind == 0 ? ground_sp(k, m, f) : ground_u(k, m, f);
}

/* Landings and take-offs no Zeni extremum gave (its extremum lies outside
 * the data, at the trial's ends or a gap) but the data shows: a crossing
 * with the swing before it and the rest after it (foot strike), or the
 * stand before it and the swing after it (foot off). */
static int orphans(const kin *k, int side, int kind, size_t from, det_cands *out,
                   ofm_error *err)
{
    const det_foot *ft = &k->m->foot[side];
    long span = frames(k, 0.3);
    const long *list = kind == 0 ? ft->heel : ft->toe;
    size_t nl = kind == 0 ? ft->nheel : ft->ntoe;
    for (size_t li = 0; li < nl; li++) {
    long m = list[li];
    /* the speed at frame f, kept for the next frame's f - 1 */
    long have = -1;
    double last = NAN;
    for (long f = 1; f < (long)k->n; f++) {
        double w = walk_at(k, f);
        if (!(w >= MIN_WALK_MMS))
            continue;
        double x = NAN;
        double a = have == f - 1 ? last : orphan_speed(k, m, f - 1, kind);
        double b = orphan_speed(k, m, f, kind);
        have = f;
        last = b;
        if (kind == 0) {
            double thr = fs_share(k, m) * w;
            if (isnan(a) || isnan(b) || !(a > thr && b <= thr))
                continue;
            if (!swung_before(k, m, f - 1, span) ||
                !rests(k, m, f, f + frames(k, 0.15), REST_SHARE, need_run(k)))
                continue;
            x = (double)(f - 1) + (a - thr) / (a - b);
            /* a toe that landed first */
            for (size_t i = 0; i < ft->ntoe; i++) {
                double y = landing(k, ft->toe[i], f - frames(k, 0.1), f);
                if (!isnan(y) && y < x)
                    x = y;
                break;
            }
        } else {
            double thr = FO_SHARE * w;
            if (isnan(a) || isnan(b) || !(a < thr && b >= thr))
                continue;
            if (!rests(k, m, f - span, f - 1, STAND_SHARE, need_run(k)) ||
                !swings_after(k, m, f, frames(k, 0.25)))
                continue;
            x = (double)(f - 1) + (thr - a) / (b - a);
        }
        det_cand cd = make_cand(k, x, side, kind, m);
        if (near_event(out, from, side, kind, cd.t, 2.0 * SAME_STEP_S))
            continue;
        if (det_cands_push(out, cd, err))
            return -1;
    }
    }
    return 0;
}

/* ---- per side ---------------------------------------------------------------------- */

static void note_cat(char *note, size_t size, const char *fmt, const char *a, const char *b)
{
    size_t l = strlen(note);
    if (l + 1 < size)
        snprintf(note + l, size - l, fmt, a, b);
}

/* A better marker lost this close to a later one's extremum lets the later
 * one give the event (0.02 s: two frames at 100 Hz; in frames, the rule
 * took a wider span at 50 Hz and a narrower one at 200 Hz). */
#define LOST_S 0.02

static long lost_span(const kin *k)
{
    long w = frames(k, LOST_S);
    return w < 1 ? 1 : w;
}

/* Events of one side and kind from its marker list into out. */
static int side_events(kin *k, int side, int kind, int refine, double *sig, double *sig0,
                       double *pos, det_cands *out, int *moved, ofm_error *err)
{
    const det_foot *ft = &k->m->foot[side];
    const long *list = kind == 0 ? ft->heel : ft->toe;
    size_t nl = kind == 0 ? ft->nheel : ft->ntoe;
    size_t n = k->n;
    /* sig0: frames where a better marker of the list exists */
    for (size_t f = 0; f < n; f++)
        sig0[f] = NAN;
    for (size_t li = 0; li < nl; li++) {
        long m = list[li];
        for (size_t f = 0; f < n; f++)
            sig[f] = rel_at(k, m, (long)f);
        double range = robust_range(sig, n, k->tmp);
        if (range >= 50.0) { /* the foot swings: steps */
            *moved = 1;
            size_t np = extrema(sig, n, kind == 0 ? 1.0 : -1.0, PROMINENCE * range, pos, n);
            for (size_t i = 0; i < np; i++) {
                /* a later marker of the list gives only the events the
                 * better ones could not: where they are lost within
                 * LOST_S of its extremum */
                if (li > 0) {
                    long f = lround(pos[i]), lost = 0, w = lost_span(k);
                    for (long q = f - w; q <= f + w; q++)
                        lost |= q < 0 || q >= (long)n || isnan(sig0[q]);
                    if (!lost)
                        continue;
                }
                double x = pos[i];
                if (refine)
                    x = kind == 0 ? refine_fs(k, ft, m, x) : refine_fo(k, m, x);
                det_cand cd = make_cand(k, x, side, kind, m);
                if (det_cands_push(out, cd, err))
                    return -1;
            }
        }
        for (size_t f = 0; f < n; f++)
            if (!isnan(sig[f]))
                sig0[f] = sig[f];
    }
    return 0;
}

int det_kinematic(const ofm_c3d *c, const det_markers *m, int refine, det_cands *out,
                  int *sides, char *note, size_t note_size, ofm_error *err)
{
    *sides = 0;
    if (!m->have_pelvis)
        return ofm_error_set(err, OFM_EMODEL, "no pelvis marker (sacrum SACR/VSAC/V.Sacral, "
                                              "LPSI+RPSI or LASI+RASI) for kinematic events");
    kin k;
    memset(&k, 0, sizeof k);
    k.c = c;
    k.m = m;
    k.n = c->nframes;
    k.rate = c->point_rate;
    k.half = lround(c->point_rate / 100.0);
    if (k.half < 1)
        k.half = 1;
    k.win = lround(WINDOW_S * c->point_rate);
    if (k.win < 2)
        k.win = 2;
    size_t n = k.n ? k.n : 1;
    double *mem = malloc((10 * n + c->npoints + 1) * sizeof *mem);
    if (!mem)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for %zu frames", k.n);
    k.px = mem;
    k.py = mem + n;
    k.dx = mem + 2 * n;
    k.dy = mem + 3 * n;
    k.g = mem + 4 * n;
    k.tmp = mem + 5 * n;
    double *sig = mem + 6 * n, *sig0 = mem + 7 * n, *pos = mem + 8 * n;
    k.floor = mem + 10 * n;
    for (size_t p = 0; p < c->npoints; p++)
        k.floor[p] = NAN;
    /* after the pelvis and the directions are known (vrel_at's tables) */
    double **vrel = c->npoints ? calloc(c->npoints, sizeof *vrel) : NULL;
    int rc = 0;
    pelvis_track(&k);
    int dr = directions(&k, err);
    if (dr) {
        rc = dr > 0 ? dr
                    : ofm_error_set(err, OFM_EMODEL, "no walking direction: the pelvis does not "
                                                     "progress and no foot has heel and toe");
        goto done;
    }
    k.vrel = vrel;
    ground_speed(&k);
    snprintf(note, note_size, "pelvis %s", c->point_labels[m->pelvis.a]);
    if (m->pelvis.b >= 0)
        note_cat(note, note_size, "/%s%s", c->point_labels[m->pelvis.b], "");
    for (int s = 0; s < 2; s++) {
        const det_foot *ft = &m->foot[s];
        const char *sn = s == DET_LEFT ? "left" : "right";
        int moved = 0;
        for (int kind = 0; kind < 2; kind++) {
            size_t nl = kind == 0 ? ft->nheel : ft->ntoe;
            if (!nl) {
                note_cat(note, note_size, "; %s: no %s marker", sn,
                         kind == 0 ? "heel (HEE/CAL/ANK...)" : "toe (TOE/MT2/HLX...)");
                continue;
            }
            size_t from = out->n;
            if (side_events(&k, s, kind, refine, sig, sig0, pos, out, &moved, err) ||
                (refine && moved && orphans(&k, s, kind, from, out, err))) {
                rc = OFM_ENOMEM;
                goto done;
            }
        }
        if (moved)
            *sides |= 1 << s;
        note_cat(note, note_size, "; %s %s", sn, ft->nheel ? c->point_labels[ft->heel[0]] : "-");
        note_cat(note, note_size, "/%s%s", ft->ntoe ? c->point_labels[ft->toe[0]] : "-", "");
    }
done:
    for (size_t p = 0; vrel && p < c->npoints; p++)
        free(vrel[p]);
    free(vrel);
    free(mem);
    return rc;
}
