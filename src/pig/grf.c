/*
 * grf.c — the ground reaction per foot from the force plates (grf.h).
 *
 * Owns: the working arrays of one ofm_grf_compute call (per plate and
 * frame: the box-averaged wrench; per plate: the contacts' owners), freed
 * before it returns; the ofm_grf arrays belong to the caller.
 */
#include "pig/grf.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- markers ---------------------------------------------------------- */

/* Index of marker `name` ("LHEE"), a subject prefix ("Matt:LHEE") and case
 * aside; -1 when absent or never valid. The event detection's rule. */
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
            if (ofm_c3d_marker_valid(ofm_c3d_sample(c, f, p)))
                return (long)p;
    }
    return -1;
}

static long find_side(const ofm_c3d *c, int side, const char *const *names)
{
    char buf[16];
    for (size_t i = 0; names[i]; i++) {
        snprintf(buf, sizeof buf, "%c%s", "LR"[side], names[i]);
        long p = find_marker(c, buf);
        if (p >= 0)
            return p;
    }
    return -1;
}

/* The feet as the event detection gives them to ofm_fp_stances: heel HEE
 * (else ANK), toe TOE (HLX, D1M, P1M), and the ankle. */
static void feet_of(const ofm_c3d *c, ofm_fp_foot feet[2])
{
    static const char *const heel[] = {"HEE", "ANK", NULL};
    static const char *const toe[] = {"TOE", "HLX", "D1M", "P1M", NULL};
    static const char *const ank[] = {"ANK", NULL};
    for (int s = 0; s < 2; s++) {
        memset(&feet[s], 0, sizeof feet[s]);
        feet[s].heel = find_side(c, s, heel);
        feet[s].toe = find_side(c, s, toe);
        long a = find_side(c, s, ank);
        if (a >= 0)
            feet[s].other[feet[s].nother++] = a;
    }
}

/* ---- geometry --------------------------------------------------------- */

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* (x, y) of lab point q in plate axes, from the surface centre. */
static void plate_xy(const ofm_plate *pl, const double q[3], double xy[2])
{
    double d[3] = {q[0] - pl->centre[0], q[1] - pl->centre[1], q[2] - pl->centre[2]};
    xy[0] = dot3(d, pl->axis[0]);
    xy[1] = dot3(d, pl->axis[1]);
}

/* q inside the plate's outline (its corners, in the plate's plane). */
static int inside_plate(const ofm_plate *pl, const double q[3])
{
    double p[2], v[4][2];
    plate_xy(pl, q, p);
    for (int k = 0; k < 4; k++)
        plate_xy(pl, pl->corners[k], v[k]);
    int sign = 0;
    for (int k = 0; k < 4; k++) {
        const double *a = v[k], *b = v[(k + 1) % 4];
        double cr = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        int s = cr > 0 ? 1 : cr < 0 ? -1 : 0;
        if (s == 0)
            continue;
        if (sign == 0)
            sign = s;
        else if (s != sign)
            return 0;
    }
    return sign != 0;
}

/* ---- assignment ------------------------------------------------------- */

/* Who owns plate p in frame f: per plate the contacts' windows. */
typedef struct window {
    size_t lo, hi;          /* frames [lo, hi) */
    int side;               /* -1 nobody */
} window;

/* The plates one foot stands on together: a clean stance (automatic), or
 * the foot's contacts that overlap in time (manual). */
typedef struct group {
    int side;
    unsigned plates;
    size_t f_on, f_off;     /* frames [f_on, f_off) */
    size_t primary;         /* the plate struck first */
} group;

typedef struct work {
    size_t n, np;
    ofm_wrench *w;          /* np * n box-averaged wrenches */
    double *mag;            /* np * n: |F| */
    window *win;            /* the contacts' windows, by plate */
    size_t *win0, *nwin;    /* per plate: first window, count */
    ofm_fp_contact *ct;
    size_t nct;
    ofm_fp_stance *st;
    size_t nst;
    group *grp;
    size_t ngrp;
} work;

static void work_free(work *k)
{
    free(k->w);
    free(k->mag);
    free(k->win);
    free(k->win0);
    free(k->nwin);
    free(k->ct);
    free(k->st);
    free(k->grp);
    memset(k, 0, sizeof *k);
}

static void note_add(ofm_grf_report *rep, const ofm_plates *ps, const ofm_fp_contact *ct,
                     int side, int clean, const char *why)
{
    if (!rep || rep->nnotes >= OFM_GRF_MAX_NOTES)
        return;
    ofm_grf_note *nt = &rep->note[rep->nnotes++];
    nt->plate = ct->plate;
    nt->side = side;
    nt->clean = clean;
    nt->f_on = ct->f_on;
    nt->f_off = ct->f_off;
    nt->t_on = ct->starts_loaded ? NAN : ps->t0 + (double)ct->f_on / ps->point_rate;
    nt->t_off = ct->ends_loaded ? NAN : ps->t0 + (double)ct->f_off / ps->point_rate;
    snprintf(nt->why, sizeof nt->why, "%s", why);
}

/* The stance a contact belongs to (its plate, overlapping in time). */
static size_t stance_of(const work *k, const ofm_fp_contact *ct)
{
    for (size_t i = 0; i < k->nst; i++) {
        const ofm_fp_stance *s = &k->st[i];
        if ((s->plates >> ct->plate & 1u) && s->s_on < ct->s_off && ct->s_on < s->s_off)
            return i;
    }
    return SIZE_MAX;
}

/* Windows of the contacts per plate, each given to its clean stance's
 * foot (automatic) or to the plate's foot of the mask (manual). */
static int make_windows(const ofm_plates *ps, const unsigned *mask, work *k,
                        ofm_grf_report *rep, ofm_error *err)
{
    size_t np = ps->n, n = k->n;
    k->win0 = calloc(np ? np : 1, sizeof *k->win0);
    k->nwin = calloc(np ? np : 1, sizeof *k->nwin);
    k->win = malloc((k->nct + np + 1) * sizeof *k->win);
    if (!k->win0 || !k->nwin || !k->win)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for the plate assignment");
    size_t nw = 0;
    for (size_t p = 0; p < np; p++) {
        k->win0[p] = nw;
        if (mask) {
            int side = (mask[0] >> p & 1u) ? 0 : (mask[1] >> p & 1u) ? 1 : -1;
            if (side >= 0)
                k->win[nw++] = (window){0, n, side};
            k->nwin[p] = nw - k->win0[p];
            for (size_t i = 0; i < k->nct; i++)
                if (k->ct[i].plate == p) {
                    if (rep)
                        rep->ncontacts++;
                    note_add(rep, ps, &k->ct[i], side, 0, side < 0 ? "not in the assignment" : "");
                }
            continue;
        }
        size_t prev_off = 0, first = nw;
        for (size_t i = 0; i < k->nct; i++) {
            const ofm_fp_contact *ct = &k->ct[i];
            if (ct->plate != p)
                continue;
            size_t si = stance_of(k, ct);
            int side = -1, clean = 0;
            const char *why = "neither foot, or both, stand on the plate";
            if (si != SIZE_MAX) {
                clean = k->st[si].clean;
                side = clean ? k->st[si].side : -1;
                why = clean ? "" : k->st[si].why;
            }
            size_t lo = 0;
            if (nw > first) {
                lo = (prev_off + ct->f_on) / 2;
                k->win[nw - 1].hi = lo;
            }
            k->win[nw++] = (window){lo, n, side};
            prev_off = ct->f_off;
            if (rep) {
                rep->ncontacts++;
                if (side < 0)
                    rep->nundecided++;
            }
            char buf[96];
            if (side < 0 && si != SIZE_MAX)
                snprintf(buf, sizeof buf, "%s foot: %.80s", k->st[si].side ? "right" : "left",
                         why);
            else
                snprintf(buf, sizeof buf, "%s", why);
            note_add(rep, ps, ct, side, clean, buf);
        }
        k->nwin[p] = nw - k->win0[p];
    }
    return 0;
}

static const window *window_at(const work *k, size_t p, size_t f)
{
    for (size_t i = 0; i < k->nwin[p]; i++) {
        const window *w = &k->win[k->win0[p] + i];
        if (f >= w->lo && f < w->hi)
            return w;
    }
    return NULL;
}

/* The earliest contact on a plate of `plates` overlapping samples
 * [s_on, s_off): its plate (the one struck first), or SIZE_MAX. */
static size_t first_struck(const work *k, unsigned plates, size_t s_on, size_t s_off)
{
    size_t best = SIZE_MAX, plate = SIZE_MAX;
    for (size_t i = 0; i < k->nct; i++) {
        const ofm_fp_contact *ct = &k->ct[i];
        if ((plates >> ct->plate & 1u) && ct->s_on < s_off && s_on < ct->s_off &&
            ct->s_on < best) {
            best = ct->s_on;
            plate = ct->plate;
        }
    }
    return plate;
}

/* The groups of plates a foot stands on together: the clean stances
 * (automatic); the foot's contacts joined while they overlap (manual). */
static int make_groups(const unsigned *mask, work *k, ofm_error *err)
{
    size_t cap = (mask ? k->nct : k->nst) + 1;
    k->grp = malloc(cap * sizeof *k->grp);
    if (!k->grp)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for the plate assignment");
    k->ngrp = 0;
    if (!mask) {
        for (size_t i = 0; i < k->nst; i++) {
            const ofm_fp_stance *st = &k->st[i];
            if (!st->clean)
                continue;
            group g = {st->side, st->plates, st->f_on, st->f_off,
                       first_struck(k, st->plates, st->s_on, st->s_off)};
            if (g.primary != SIZE_MAX)
                k->grp[k->ngrp++] = g;
        }
        return 0;
    }
    unsigned char *done = calloc(k->nct ? k->nct : 1, 1);
    if (!done)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory for the plate assignment");
    for (size_t i = 0; i < k->nct; i++) {
        const ofm_fp_contact *ci = &k->ct[i];
        int side = (mask[0] >> ci->plate & 1u) ? 0 : (mask[1] >> ci->plate & 1u) ? 1 : -1;
        if (done[i] || side < 0)
            continue;
        done[i] = 1;
        size_t s_on = ci->s_on, s_off = ci->s_off;
        group g = {side, 1u << ci->plate, ci->f_on, ci->f_off, ci->plate};
        for (int grew = 1; grew;) {
            grew = 0;
            for (size_t j = 0; j < k->nct; j++) {
                const ofm_fp_contact *cj = &k->ct[j];
                if (done[j] || !(mask[side] >> cj->plate & 1u) || cj->s_on >= s_off ||
                    s_on >= cj->s_off)
                    continue;
                done[j] = 1;
                grew = 1;
                g.plates |= 1u << cj->plate;
                if (cj->s_on < s_on) {
                    s_on = cj->s_on;
                    g.f_on = cj->f_on;
                }
                if (cj->s_off > s_off) {
                    s_off = cj->s_off;
                    g.f_off = cj->f_off;
                }
            }
        }
        g.primary = first_struck(k, g.plates, s_on, s_off);
        k->grp[k->ngrp++] = g;
    }
    free(done);
    return 0;
}

/* The plates foot s stands on together with plate q at frame f, and the
 * one struck first in *primary; q alone outside its groups. */
static unsigned group_at(const work *k, int s, size_t q, size_t f, size_t *primary)
{
    for (size_t i = 0; i < k->ngrp; i++) {
        const group *g = &k->grp[i];
        if (g->side == s && (g->plates >> q & 1u) && f >= g->f_on && f < g->f_off) {
            *primary = g->primary;
            return g->plates;
        }
    }
    *primary = q;
    return 1u << q;
}

/* ---- per frame -------------------------------------------------------- */

static void cross3(double out[3], const double a[3], const double b[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* The ankle point of side s at frame f into q; 0 when missing. */
static int ankle_at(const ofm_c3d *c, const ofm_plates *ps, const double *ajc, long ank, size_t f,
                    double q[3])
{
    if (ajc) {
        for (int a = 0; a < 3; a++)
            q[a] = ajc[3 * f + (size_t)a];
        return isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2]);
    }
    if (ank < 0)
        return 0;
    const float *x = ofm_c3d_sample(c, f, (size_t)ank);
    if (!ofm_c3d_marker_valid(x))
        return 0;
    for (int a = 0; a < 3; a++)
        q[a] = x[a] * ps->point_mm;
    return 1;
}

/* Foot s at frame f into g; returns the plates summed (0: none). */
static unsigned foot_frame(const ofm_c3d *c, const ofm_plates *ps, const work *k, int s,
                           const double *ajc, long ank, size_t f, ofm_grf *g)
{
    size_t n = k->n;
    double q[3];
    g->plate[s][f] = -1;
    if (!ankle_at(c, ps, ajc, ank, f, q))
        return 0;
    /* the plate under the ankle that this foot owns (the most loaded if
     * outlines overlap), and the plates it stands on together with it */
    size_t best = SIZE_MAX;
    for (size_t p = 0; p < k->np; p++) {
        if (!ps->plate[p].usable)
            continue;
        const window *w = window_at(k, p, f);
        if (!w || w->side != s || !inside_plate(&ps->plate[p], q))
            continue;
        if (best == SIZE_MAX || k->mag[p * n + f] > k->mag[best * n + f])
            best = p;
    }
    if (best == SIZE_MAX)
        return 0;
    size_t primary;
    unsigned grp = group_at(k, s, best, f, &primary);
    const double *cen = ps->plate[primary].centre;
    double F[3] = {0, 0, 0}, M[3] = {0, 0, 0};
    unsigned used = 0;
    for (size_t p = 0; p < k->np && p < 32; p++) {
        if (!(grp >> p & 1u) || !ps->plate[p].usable || k->mag[p * n + f] <= OFM_GRF_MIN_N)
            continue;
        const window *ow = window_at(k, p, f);
        if (!ow || ow->side != s)
            continue;
        const ofm_wrench *w = &k->w[p * n + f];
        double r[3], t[3];
        for (int a = 0; a < 3; a++)
            r[a] = ps->plate[p].centre[a] - cen[a];
        cross3(t, r, w->force);
        used |= 1u << p;
        for (int a = 0; a < 3; a++) {
            F[a] += w->force[a];
            M[a] += w->moment[a] + t[a];
        }
    }
    if (!used)
        return 0;
    for (int a = 0; a < 3; a++) {
        g->force[s][3 * f + (size_t)a] = F[a];
        g->moment[s][3 * f + (size_t)a] = M[a];
        g->at[s][3 * f + (size_t)a] = cen[a];
    }
    g->plate[s][f] = (signed char)best;
    return used;
}

/* ---- report ----------------------------------------------------------- */

static void mask_text(const unsigned mask[2], char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int s = 0; s < 2; s++) {
        len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "%s%c=", s ? "," : "",
                                "LR"[s]);
        int any = 0;
        for (unsigned p = 0; p < 32; p++)
            if (mask[s] >> p & 1u) {
                len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "%s%u",
                                        any ? "+" : "", p + 1);
                any = 1;
            }
        if (!any)
            len += (size_t)snprintf(buf + len, len < size ? size - len : 0, "-");
    }
}

static void summarise(ofm_grf_report *rep)
{
    mask_text(rep->mask, rep->assignment, sizeof rep->assignment);
    size_t len = (size_t)snprintf(rep->summary, sizeof rep->summary, "force plates %s (%s",
                                  rep->assignment, rep->manual ? "given" : "automatic");
    if (rep->ajc_marker[0] || rep->ajc_marker[1])
        len += (size_t)snprintf(rep->summary + len,
                                len < sizeof rep->summary ? sizeof rep->summary - len : 0,
                                "; ankle markers for the AJC");
    len += (size_t)snprintf(rep->summary + len,
                            len < sizeof rep->summary ? sizeof rep->summary - len : 0, ")");
    for (size_t i = 0; i < rep->nnotes; i++) {
        const ofm_grf_note *nt = &rep->note[i];
        if (nt->side >= 0)
            continue;
        if (rep->manual)
            snprintf(rep->summary + len,
                     len < sizeof rep->summary ? sizeof rep->summary - len : 0,
                     "; plate %zu, loaded at frames %zu-%zu, is in no foot's list", nt->plate + 1,
                     nt->f_on, nt->f_off);
        else
            snprintf(rep->summary + len,
                     len < sizeof rep->summary ? sizeof rep->summary - len : 0,
                     "; plate %zu undecided at frames %zu-%zu: %s (%zu undecided contact%s)",
                     nt->plate + 1, nt->f_on, nt->f_off, nt->why, rep->nundecided,
                     rep->nundecided == 1 ? "" : "s");
        break;
    }
}

/* ---- the whole -------------------------------------------------------- */

void ofm_grf_free(ofm_grf *g)
{
    if (!g)
        return;
    for (int s = 0; s < 2; s++) {
        free(g->force[s]);
        free(g->moment[s]);
        free(g->at[s]);
        free(g->plate[s]);
    }
    memset(g, 0, sizeof *g);
}

int ofm_grf_compute(const ofm_c3d *c, const ofm_plates *ps, const double *const ajc[2],
                    const ofm_grf_opts *opt, ofm_grf *out, ofm_grf_report *rep,
                    ofm_error *err)
{
    memset(out, 0, sizeof *out);
    if (rep)
        memset(rep, 0, sizeof *rep);
    const unsigned *mask = opt ? opt->mask : NULL;
    size_t n = c->nframes, np = ps->n < OFM_FP_MAX_PLATES ? ps->n : OFM_FP_MAX_PLATES;
    if (rep) {
        rep->manual = mask != NULL;
        rep->nplates = ps->n;
        rep->nusable = ps->nusable;
    }
    if (mask)
        for (int s = 0; s < 2; s++)
            for (size_t p = 0; p < 32; p++)
                if (mask[s] >> p & 1u) {
                    if (p >= np)
                        return ofm_error_set(err, OFM_EUSAGE,
                                             "force plate %zu assigned to the %s foot: the "
                                             "trial has %zu plate%s", p + 1,
                                             s ? "right" : "left", ps->n, ps->n == 1 ? "" : "s");
                    if (!ps->plate[p].usable)
                        return ofm_error_set(err, OFM_EUSAGE,
                                             "force plate %zu assigned to the %s foot is not "
                                             "usable: %s", p + 1, s ? "right" : "left",
                                             ps->plate[p].why);
                }
    out->nframes = n;
    size_t nn = n ? n : 1;
    for (int s = 0; s < 2; s++) {
        out->force[s] = malloc(nn * 3 * sizeof(double));
        out->moment[s] = malloc(nn * 3 * sizeof(double));
        out->at[s] = malloc(nn * 3 * sizeof(double));
        out->plate[s] = malloc(nn);
        if (!out->force[s] || !out->moment[s] || !out->at[s] || !out->plate[s]) {
            ofm_grf_free(out);
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for the ground reaction");
        }
        for (size_t i = 0; i < n * 3; i++)
            out->force[s][i] = out->moment[s][i] = out->at[s][i] = NAN;
        memset(out->plate[s], -1, nn);
    }
    work k;
    memset(&k, 0, sizeof k);
    k.n = n;
    k.np = np;
    ofm_fp_foot feet[2];
    feet_of(c, feet);
    long ank[2];
    for (int s = 0; s < 2; s++) {
        ank[s] = feet[s].nother ? feet[s].other[0] : -1;
        if (rep)
            rep->ajc_marker[s] = !(ajc && ajc[s]);
    }
    int rc = 0;
    if (np == 0 || n == 0 || ps->nusable == 0)
        goto done;
    k.w = malloc(np * n * sizeof *k.w);
    k.mag = malloc(np * n * sizeof *k.mag);
    if (!k.w || !k.mag) {
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory for the plate wrenches");
        goto done;
    }
    for (size_t p = 0; p < np; p++)
        for (size_t f = 0; f < n; f++) {
            ofm_wrench *w = &k.w[p * n + f];
            if (ofm_plate_wrench_frame(c, ps, &ps->plate[p], f, w) != 0) {
                k.mag[p * n + f] = 0.0;
                continue;
            }
            k.mag[p * n + f] = sqrt(dot3(w->force, w->force));
        }
    if ((rc = ofm_fp_contacts(c, ps, opt ? opt->contact : NULL, &k.ct, &k.nct, err)) != 0)
        goto done;
    if (!mask && (rc = ofm_fp_stances(c, ps, k.ct, k.nct, feet, &k.st, &k.nst, err)) != 0)
        goto done;
    if ((rc = make_windows(ps, mask, &k, rep, err)) != 0 ||
        (rc = make_groups(mask, &k, err)) != 0)
        goto done;
    for (int s = 0; s < 2; s++)
        for (size_t f = 0; f < n; f++) {
            unsigned used = foot_frame(c, ps, &k, s, ajc ? ajc[s] : NULL, ank[s], f, out);
            if (rep && used) {
                rep->frames[s]++;
                rep->mask[s] |= used;
            }
        }
done:
    work_free(&k);
    if (rc) {
        ofm_grf_free(out);
        return rc;
    }
    if (rep)
        summarise(rep);
    return 0;
}

void ofm_grf_channels(const ofm_grf *g, int side, double bodymass, double *force_out,
                      double *moment_out)
{
    double k = 1.0 / bodymass;
    for (size_t i = 0; i < g->nframes * 3; i++) {
        if (force_out)
            force_out[i] = g->force[side][i] * k;
        if (moment_out)
            moment_out[i] = g->moment[side][i] * k;
    }
}

/* ---- NormalisedGRF's axis -------------------------------------------- */

/* "2.2.3.84509h" -> 2, 2; 0 when it does not start with a number. */
static int version_of(const char *s, long *major, long *minor)
{
    char *e;
    while (*s && !isdigit((unsigned char)*s))
        s++;
    if (!*s)
        return 0;
    *major = strtol(s, &e, 10);
    *minor = *e == '.' ? strtol(e + 1, NULL, 10) : 0;
    return 1;
}

static int contains_ci(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    for (; *hay; hay++) {
        size_t k = 0;
        while (k < n && hay[k] &&
               tolower((unsigned char)hay[k]) == tolower((unsigned char)needle[k]))
            k++;
        if (k == n)
            return 1;
    }
    return 0;
}

int ofm_grf_ngrf_legacy(const ofm_c3d *c, char *why, size_t whysize)
{
    char sw[128] = "", ver[64] = "";
    long major = -1, minor = -1;
    int have_sw = ofm_c3d_param_string(c, "MANUFACTURER", "SOFTWARE", 0, sw, sizeof sw) == 0;
    int have_ver = ofm_c3d_param_string(c, "MANUFACTURER", "VERSION_LABEL", 0, ver,
                                        sizeof ver) == 0 && version_of(ver, &major, &minor);
    if (!have_ver) {
        double a, b;
        if (ofm_c3d_param_number(c, "MANUFACTURER", "VERSION", 0, &a) == 0 &&
            ofm_c3d_param_number(c, "MANUFACTURER", "VERSION", 1, &b) == 0 && a >= 0 &&
            a < 1000 && b >= 0 && b < 1000) {
            major = (long)a;
            minor = (long)b;
            have_ver = 1;
            snprintf(ver, sizeof ver, "%ld.%ld", major, minor);
        }
    }
    int legacy = 0;
    const char *rule = "not a file of Vicon's older Plug-in Gait";
    if (have_sw && contains_ci(sw, "workstation")) {
        legacy = 1;
        rule = "Vicon Workstation";
    } else if (have_sw && contains_ci(sw, "nexus") && have_ver &&
               (major < 2 || (major == 2 && minor < 3))) {
        legacy = 1;
        rule = "Nexus before 2.3";
    } else if (have_sw && contains_ci(sw, "nexus") && !have_ver) {
        rule = "Nexus of unknown version: taken as a later one";
    }
    if (why && whysize)
        snprintf(why, whysize, "%s%s%s: %s", have_sw ? sw : "no MANUFACTURER:SOFTWARE",
                 have_ver ? " " : "", have_ver ? ver : "", rule);
    return legacy;
}

void ofm_grf_ngrf_axis(const double p[3], int legacy, double x[3])
{
    x[0] = p[0];
    x[1] = legacy ? -p[1] : p[1];
    x[2] = 0.0;
}
