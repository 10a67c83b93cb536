/*
 * detect_markers.c — which markers of a trial are the feet's and the
 * pelvis's, whatever the lab's naming (detect_priv.h). Vicon Plug-in Gait
 * and OFM (LHEE, LTOE, LANK, SACR, LPSI, LASI), Helen Hayes / Motion
 * Analysis (L.Heel, L.Toe, L.TO, L.Ankle, V.Sacral, L.ASIS), Qualisys and
 * Visual3D-style sets (L_HEEL, L_CAL, L_FCC, L_MT2, L_FM2, L_MT5, LLM,
 * L_IAS, L_IPS, LPSIS), metatarsal heads as MTH1/MET2..., the side as a
 * prefix or a suffix.
 *
 * Owns nothing (a table of the labels while det_find_markers runs).
 */
#include "gait/detect_priv.h"

#include <ctype.h>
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

void det_find_markers(const ofm_c3d *c, det_markers *m)
{
    memset(m, 0, sizeof *m);
    /* every label parsed once for the 13 searches (without the memory:
     * by each search) */
    role_label *lb = c->npoints ? malloc(c->npoints * sizeof *lb) : NULL;
    for (size_t p = 0; lb && p < c->npoints; p++)
        role_label_make(c->point_labels[p], &lb[p]);
    for (int s = 0; s < 2; s++) {
        det_foot *f = &m->foot[s];
        long ank[2];
        f->ankle = find_role(c, lb, ANKLE, s, ank, 1) ? ank[0] : -1;
        f->nheel = find_role(c, lb, HEEL, s, f->heel, DET_MAX_ALT - 1);
        /* the ankle stands in for a missing heel */
        if (f->ankle >= 0)
            f->heel[f->nheel++] = f->ankle;
        f->ntoe = find_role(c, lb, TOE, s, f->toe, DET_MAX_ALT);
        f->nother = find_role(c, lb, OTHER, s, f->other, DET_MAX_ALT);
    }
    long a[2], b[2];
    if (find_role(c, lb, SACRUM, -1, a, 1))
        m->refs[m->nrefs++] = (det_pelvis){a[0], -1, "sacrum"};
    if (find_role(c, lb, PSIS, DET_LEFT, a, 1) && find_role(c, lb, PSIS, DET_RIGHT, b, 1))
        m->refs[m->nrefs++] = (det_pelvis){a[0], b[0], "PSIS"};
    if (find_role(c, lb, ASIS, DET_LEFT, a, 1) && find_role(c, lb, ASIS, DET_RIGHT, b, 1))
        m->refs[m->nrefs++] = (det_pelvis){a[0], b[0], "ASIS"};
    free(lb);
    m->have_pelvis = m->nrefs > 0;
    if (m->have_pelvis)
        m->pelvis = m->refs[0];
    else
        m->pelvis = (det_pelvis){-1, -1, ""};
    find_up(c, m);
}
