/*
 * detect_markers.c — which markers of a trial are the feet's and the
 * pelvis's, whatever the lab's naming (detect_priv.h). Vicon Plug-in Gait
 * and OFM (LHEE, LTOE, LANK, SACR, LPSI, LASI), Helen Hayes / Motion
 * Analysis (L.Heel, L.Toe, L.TO, L.Ankle, V.Sacral, L.ASIS), Qualisys and
 * Visual3D-style sets (L_HEEL, L_CAL, L_FCC, L_MT2, L_FM2, L_MT5, LLM,
 * L_IAS, L_IPS, LPSIS), metatarsal heads as MTH1/MET2..., the side as a
 * prefix or a suffix; and sets of clusters without such names (Pelvis1..,
 * LFoot1..: the Kuopio gait dataset), placed by where their markers sit.
 *
 * Owns nothing (a table of the labels while det_find_markers runs).
 */
#include "gait/detect_priv.h"
#include "util/detmath.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Names of each role, in order of preference (separators removed, upper
 * case, side taken off). */
static const char *const HEEL[] = {"HEE", "HEEL", "CAL", "CALC", "FCC", "PCA", NULL};
static const char *const TOE[] = {"TOE", "TO", "TOES", "MT2", "FM2", "MH2", "MTH2", "MET2",
                                  "MT1", "FM1", "MTH1", "MET1", "D1M", "MH1", "HLX", "HAL",
                                  "MT5", "FM5", "MTH5", "MET5", "D5M", "MH5", "P1M", NULL};
static const char *const ANKLE[] = {"ANK", "ANKLE", "LM", "LMAL", "FAL", "LAT", "LMA", NULL};
static const char *const OTHER[] = {"MT5", "FM5", "MTH5", "MET5", "D5M", "MH5", "MT1", "FM1",
                                    "MTH1", "MET1", "D1M", "HLX", "MM", "MMAL", "TAM", "MED",
                                    NULL};
static const char *const SACRUM[] = {"SACR", "SACRUM", "VSAC", "VSACRAL", "SACRAL", "SAC",
                                     "MPSI", "MPSIS", NULL};
static const char *const PSIS[] = {"PSI", "PSIS", "IPS", NULL};
static const char *const ASIS[] = {"ASI", "ASIS", "IAS", NULL};

int det_valid(const ofm_c3d *c, size_t f, long p)
{
    return p >= 0 && (size_t)p < c->npoints && f < c->nframes &&
           ofm_c3d_sample_valid(ofm_c3d_sample(c, f, (size_t)p));
}

static size_t nvalid(const ofm_c3d *c, size_t p)
{
    size_t k = 0;
    for (size_t f = 0; f < c->nframes; f++)
        k += ofm_c3d_marker_valid(ofm_c3d_sample(c, f, p));
    return k;
}

/* A label's side (0, 1; -1 none) and its role name: subject prefix off,
 * upper case, separators out; the side from a prefix L/R/LEFT/RIGHT, or a
 * suffix LEFT/RIGHT or "_L"/".R" (a separator before the letter). */
static int parse_label(const char *label, char *name, size_t size)
{
    const char *l = strrchr(label, ':');
    l = l ? l + 1 : label;
    size_t n = strlen(l);
    int suffix_side = -1;
    if (n >= 3 && strchr("._- ", l[n - 2])) {
        char s = (char)toupper((unsigned char)l[n - 1]);
        if (s == 'L' || s == 'R') {
            suffix_side = s == 'L' ? DET_LEFT : DET_RIGHT;
            n -= 2;
        }
    }
    char buf[64];
    size_t k = 0;
    for (size_t i = 0; i < n && k + 1 < sizeof buf; i++)
        if (!strchr("._- ", l[i]))
            buf[k++] = (char)toupper((unsigned char)l[i]);
    buf[k] = '\0';
    int side = suffix_side;
    const char *rest = buf;
    if (side < 0) {
        size_t bl = strlen(buf);
        if (strncmp(buf, "LEFT", 4) == 0 && bl > 4)
            side = DET_LEFT, rest = buf + 4;
        else if (strncmp(buf, "RIGHT", 5) == 0 && bl > 5)
            side = DET_RIGHT, rest = buf + 5;
        else if (bl > 5 && strcmp(buf + bl - 4, "LEFT") == 0)
            side = DET_LEFT, buf[bl - 4] = '\0';
        else if (bl > 6 && strcmp(buf + bl - 5, "RIGHT") == 0)
            side = DET_RIGHT, buf[bl - 5] = '\0';
        else if (buf[0] == 'L' && bl > 1)
            side = DET_LEFT, rest = buf + 1;
        else if (buf[0] == 'R' && bl > 1)
            side = DET_RIGHT, rest = buf + 1;
    }
    snprintf(name, size, "%s", rest);
    return side;
}

static int rank_of(const char *const *names, const char *name)
{
    for (int i = 0; names[i]; i++)
        if (strcmp(names[i], name) == 0)
            return i;
    return -1;
}

/* A point label as the roles see it: its side and role name
 * (parse_label), and the whole name for the unsided roles (side letters
 * included). Made once per label for all the roles. */
typedef struct role_label {
    int side;
    char name[64], whole[64];
} role_label;

static void role_label_make(const char *label, role_label *r)
{
    r->side = parse_label(label, r->name, sizeof r->name);
    const char *l = strrchr(label, ':');
    l = l ? l + 1 : label;
    size_t k = 0;
    for (; *l && k + 1 < sizeof r->whole; l++)
        if (!strchr("._- ", *l))
            r->whole[k++] = (char)toupper((unsigned char)*l);
    r->whole[k] = '\0';
}

/* The markers of a role and side (side -1: unsided, matched on the whole
 * name), best first, at most max; a role name seen twice (two subject
 * prefixes) keeps the one with more valid samples. labels: every point's,
 * or NULL (each made here). */
static size_t find_role(const ofm_c3d *c, const role_label *labels, const char *const *names,
                        int side, long *out, size_t max)
{
    long best[32];
    size_t cnt[32];
    int nn = 0;
    while (names[nn] && nn < 32)
        nn++;
    for (int i = 0; i < nn; i++) {
        best[i] = -1;
        cnt[i] = 0;
    }
    for (size_t p = 0; p < c->npoints; p++) {
        role_label own;
        const role_label *l = labels ? &labels[p] : &own;
        if (!labels)
            role_label_make(c->point_labels[p], &own);
        int r = side < 0 ? rank_of(names, l->whole)
                         : l->side == side ? rank_of(names, l->name) : -1;
        if (r < 0)
            continue;
        size_t v = nvalid(c, p);
        if (v > cnt[r]) {
            cnt[r] = v;
            best[r] = (long)p;
        }
    }
    size_t k = 0;
    for (int i = 0; i < nn && k < max; i++)
        if (best[i] >= 0) {
            int dup = 0;
            for (size_t j = 0; j < k; j++)
                dup |= out[j] == best[i];
            if (!dup)
                out[k++] = best[i];
        }
    return k;
}

static double axis_mean(const ofm_c3d *c, long p, int axis, size_t *n)
{
    double s = 0.0;
    *n = 0;
    for (size_t f = 0; p >= 0 && (size_t)p < c->npoints && f < c->nframes; f++)
        if (ofm_c3d_marker_valid(ofm_c3d_sample(c, f, (size_t)p))) {
            s += ofm_c3d_sample(c, f, (size_t)p)[axis];
            (*n)++;
        }
    return *n ? s / (double)*n : 0.0;
}

/* The vertical: the axis along which the pelvis stands farthest above the
 * feet (more than 300 mm), else +Z. */
static void find_up(const ofm_c3d *c, det_markers *m)
{
    m->up = 2;
    m->up_sign = 1;
    long feet[4];
    size_t nf = 0;
    for (int s = 0; s < 2; s++) {
        if (m->foot[s].nheel)
            feet[nf++] = m->foot[s].heel[0];
        if (m->foot[s].ntoe)
            feet[nf++] = m->foot[s].toe[0];
    }
    if (m->have_pelvis && nf) {
        double best = 0.0;
        for (int a = 0; a < 3; a++) {
            size_t n1, n2;
            double pz = axis_mean(c, m->pelvis.a, a, &n1), fz = 0.0;
            size_t k = 0;
            for (size_t i = 0; i < nf; i++) {
                double v = axis_mean(c, feet[i], a, &n2);
                if (n2) {
                    fz += v;
                    k++;
                }
            }
            if (!n1 || !k)
                continue;
            double dz = pz - fz / (double)k;
            if (dz * dz > best * best && (dz > 300.0 || dz < -300.0)) {
                best = dz;
                m->up = a;
                m->up_sign = dz > 0 ? 1 : -1;
            }
        }
    }
    m->h0 = m->up == 0 ? 1 : 0;
    m->h1 = m->up == 2 ? 1 : 2;
}

/* ---- marker clusters without anatomical names ------------------------------------ */

/* name is stem followed by one or more digits only ("FOOT1", "PELVIS03"). */
static int stem_digits(const char *name, const char *stem)
{
    size_t n = strlen(stem);
    if (strncmp(name, stem, n) != 0 || !name[n])
        return 0;
    for (const char *q = name + n; *q; q++)
        if (!isdigit((unsigned char)*q))
            return 0;
    return 1;
}

/* A pelvis cluster's markers (PELVIS1.., PELV1.., PEL1..; the whole name,
 * side letters included, so LPELVIS1 is not one) as the pelvis: the two
 * with the most valid samples, their midpoint. 0 when there are none. */
static int cluster_pelvis(const ofm_c3d *c, const role_label *lb, det_pelvis *out)
{
    long best[2] = {-1, -1};
    size_t cnt[2] = {0, 0};
    for (size_t p = 0; lb && p < c->npoints; p++) {
        const char *w = lb[p].whole;
        if (!stem_digits(w, "PELVIS") && !stem_digits(w, "PELV") && !stem_digits(w, "PEL"))
            continue;
        size_t v = nvalid(c, p);
        if (v > cnt[0]) {
            best[1] = best[0], cnt[1] = cnt[0];
            best[0] = (long)p, cnt[0] = v;
        } else if (v > cnt[1]) {
            best[1] = (long)p, cnt[1] = v;
        }
    }
    if (best[0] < 0)
        return 0;
    *out = (det_pelvis){best[0], best[1], "pelvis cluster"};
    return 1;
}

enum { CLUSTER_MAX = DET_MAX_ALT + 2 };

/* A side's foot cluster markers (FOOT1.., after the side), at most
 * CLUSTER_MAX with a valid sample, into out; their number. */
static size_t cluster_foot(const ofm_c3d *c, const role_label *lb, int side, long *out)
{
    size_t k = 0;
    for (size_t p = 0; lb && p < c->npoints && k < CLUSTER_MAX; p++)
        if (lb[p].side == side && stem_digits(lb[p].name, "FOOT") && nvalid(c, p) > 0)
            out[k++] = (long)p;
    return k;
}

/* The heel and toe of a foot cluster: its markers' mean offsets from
 * their centroid along the foot's long axis in the horizontal plane (the
 * principal axis of the offsets), forward where the cluster moves fastest
 * (the swing). The heel is the lowest of those within 30 mm of the
 * rearmost, the toe the lowest of those within 30 mm of the foremost
 * (the sole's markers: a landing and a take-off are the floor's); the
 * rest are others. Nothing when they lie within 60 mm of each other
 * along it. */
static void cluster_heel_toe(const ofm_c3d *c, const det_markers *m, det_foot *f,
                             const long *cl, size_t n)
{
    double off[CLUSTER_MAX][3] = {{0}}, sxx = 0, sxy = 0, syy = 0;
    size_t cnt[CLUSTER_MAX] = {0};
    for (size_t fr = 0; fr < c->nframes; fr++) {
        double cx = 0, cy = 0;
        size_t k = 0;
        for (size_t i = 0; i < n; i++)
            if (ofm_c3d_marker_valid(ofm_c3d_sample(c, fr, (size_t)cl[i]))) {
                const float *s = ofm_c3d_sample(c, fr, (size_t)cl[i]);
                cx += s[m->h0], cy += s[m->h1], k++;
            }
        if (k < n)
            continue; /* the offsets of whole frames only */
        cx /= (double)k, cy /= (double)k;
        for (size_t i = 0; i < n; i++) {
            const float *s = ofm_c3d_sample(c, fr, (size_t)cl[i]);
            double dx = s[m->h0] - cx, dy = s[m->h1] - cy;
            off[i][0] += dx, off[i][1] += dy, cnt[i]++;
            off[i][2] += m->up_sign * s[m->up];
            sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
        }
    }
    if (!cnt[0])
        return;
    /* the principal axis of [sxx sxy; sxy syy] */
    double ang = 0.5 * dm_atan2(2.0 * sxy, sxx - syy), ax, ay;
    dm_sincos(ang, &ay, &ax);
    /* forward: the sign of the fastest motion of the first marker along it */
    double vmax = 0.0;
    for (size_t fr = 1; fr + 1 < c->nframes; fr++) {
        const float *a = ofm_c3d_sample(c, fr - 1, (size_t)cl[0]);
        const float *b = ofm_c3d_sample(c, fr + 1, (size_t)cl[0]);
        if (!ofm_c3d_marker_valid(a) || !ofm_c3d_marker_valid(b))
            continue;
        double v = (b[m->h0] - a[m->h0]) * ax + (b[m->h1] - a[m->h1]) * ay;
        if (fabs(v) > fabs(vmax))
            vmax = v;
    }
    if (vmax < 0)
        ax = -ax, ay = -ay;
    size_t lo = 0, hi = 0;
    double along[CLUSTER_MAX];
    for (size_t i = 0; i < n; i++) {
        along[i] = (off[i][0] * ax + off[i][1] * ay) / (double)cnt[i];
        if (along[i] < along[lo])
            lo = i;
        if (along[i] > along[hi])
            hi = i;
    }
    if (!(along[hi] - along[lo] >= 60.0))
        return;
    double rear = along[lo], front = along[hi];
    for (size_t i = 0; i < n; i++) {
        if (along[i] <= rear + 30.0 && off[i][2] < off[lo][2])
            lo = i;
        if (along[i] >= front - 30.0 && off[i][2] < off[hi][2])
            hi = i;
    }
    f->heel[0] = cl[lo], f->nheel = 1;
    f->toe[0] = cl[hi], f->ntoe = 1;
    f->nother = 0;
    for (size_t i = 0; i < n && f->nother < DET_MAX_ALT; i++)
        if (i != lo && i != hi)
            f->other[f->nother++] = cl[i];
}

void det_find_markers(const ofm_c3d *c, det_markers *m)
{
    memset(m, 0, sizeof *m);
    /* every label parsed once for the 13 searches (without the memory:
     * by each search) */
    role_label *lb = c->npoints ? malloc(c->npoints * sizeof *lb) : NULL;
    for (size_t p = 0; lb && p < c->npoints; p++)
        role_label_make(c->point_labels[p], &lb[p]);
    long cl[2][CLUSTER_MAX];
    size_t ncl[2] = {0, 0};
    for (int s = 0; s < 2; s++) {
        det_foot *f = &m->foot[s];
        long ank[2];
        f->ankle = find_role(c, lb, ANKLE, s, ank, 1) ? ank[0] : -1;
        f->nheel = find_role(c, lb, HEEL, s, f->heel, DET_MAX_ALT - 1);
        f->ntoe = find_role(c, lb, TOE, s, f->toe, DET_MAX_ALT);
        f->nother = find_role(c, lb, OTHER, s, f->other, DET_MAX_ALT);
        /* no heel or toe by name: a foot cluster's markers, placed below
         * once the vertical is known (the first one meanwhile) */
        if (!f->nheel && !f->ntoe && (ncl[s] = cluster_foot(c, lb, s, cl[s])) >= 2) {
            f->heel[f->nheel++] = cl[s][0];
            continue;
        }
        ncl[s] = 0;
        /* the ankle stands in for a missing heel */
        if (f->ankle >= 0)
            f->heel[f->nheel++] = f->ankle;
    }
    long a[2], b[2];
    if (find_role(c, lb, SACRUM, -1, a, 1))
        m->refs[m->nrefs++] = (det_pelvis){a[0], -1, "sacrum"};
    if (find_role(c, lb, PSIS, DET_LEFT, a, 1) && find_role(c, lb, PSIS, DET_RIGHT, b, 1))
        m->refs[m->nrefs++] = (det_pelvis){a[0], b[0], "PSIS"};
    if (find_role(c, lb, ASIS, DET_LEFT, a, 1) && find_role(c, lb, ASIS, DET_RIGHT, b, 1))
        m->refs[m->nrefs++] = (det_pelvis){a[0], b[0], "ASIS"};
    if (!m->nrefs && cluster_pelvis(c, lb, &m->refs[0]))
        m->nrefs = 1;
    free(lb);
    m->have_pelvis = m->nrefs > 0;
    if (m->have_pelvis)
        m->pelvis = m->refs[0];
    else
        m->pelvis = (det_pelvis){-1, -1, ""};
    find_up(c, m);
    for (int s = 0; s < 2; s++) {
        det_foot *f = &m->foot[s];
        if (!ncl[s])
            continue;
        f->nheel = 0;
        cluster_heel_toe(c, m, f, cl[s], ncl[s]);
        if (f->ankle >= 0)
            f->heel[f->nheel++] = f->ankle;
    }
    if (ncl[0] || ncl[1])
        find_up(c, m); /* with the heels and toes placed */
}
