/*
 * gapfill_auto.c — the trial gap filler (ofm_gapfill_auto, see gapfill.h).
 *
 * For each gap of a lower-body marker m (frames g0..g1 missing):
 *
 *  1. Reference frame. Three or four markers visible through the gap (and
 *     at its edges) that keep the steadiest distance to m over the trial
 *     (its cluster mates when they are visible, else the nearest rigid
 *     neighbours: the forefoot for the hallux, the tibia cluster for the
 *     ankle, the other pelvis markers for a pelvis marker). Their mean
 *     shape is fitted to them in every frame (Horn, ofm_gapfill_fit), and
 *     m's path is taken in that moving frame: L(f).
 *  2. Predictors of L inside the gap, each followed by the same edge
 *     correction (the predictor's miss at the last frame before and the
 *     first after the gap, interpolated linearly across it; held at a
 *     trial end):
 *       - "rigid"      L constant (the rigid fit with edge offsets);
 *       - "regression" L as a ridge regression (two strengths) on what is
 *         visible in that frame: the positions of the nearest other markers
 *         and the lab's vertical in the same moving frame (the correlation
 *         between markers the low-rank methods use, e.g. Gloersen and
 *         Federolf 2016, here in the segment's frame);
 *       - "stride"     L from the same phase of another stride: the shift
 *         of the trial whose neighbouring markers and edge path match best;
 *       - "cubic", "lab cubic": Hermite cubics of L, or of the lab path,
 *         across a two-sided gap;
 *       - "average"    all of them weighted by 1 / (test error)^2 (those
 *                      that ran on every test gap; two at least).
 *  3. Validation. Each predictor fills gaps of the same length placed
 *     where m is visible (up to GF_TESTS, spread evenly; one-sided like the
 *     real gap when it touches a trial end), trained without them; its
 *     error there is known. The predictor with the smallest mean error is
 *     used (the ridge 1e-2 unless another beats it by GF_PREFER); the
 *     largest error over the test gaps is the gap's estimated
 *     error, and the gap is filled only when that estimate is within
 *     opts->max_error_mm and _deg and at least GF_MIN_TESTS test gaps
 *     existed (docs/robustness.md 1.5: the acceptance rule).
 *
 * Everything reads only the samples visible on entry; the fills are
 * written when every gap has been computed. So what depends on the
 * visible samples alone is computed once: the distance statistics of a
 * marker pair, and a marker's moving frame, paths and regression sums,
 * which its next gap uses when it has the same references and inputs.
 * Each rewrite for speed keeps every sum in its order: the same bits
 * (but for Horn's rotation, whose solver changed them in 2026-12,
 * docs/robustness.md).
 * Since nothing a gap computes is read by another marker's gaps, the
 * markers with gaps are filled a whole marker at a time by the calling
 * thread and, when two or more have gaps, a second thread (each taking the
 * next marker, heaviest first, with a work space of its own): the same
 * bits as one thread (opts->threads = 1; test_gaps_auto compares them). +, -, *, /, sqrt only: the
 * same bits on every platform.
 */
#include "model/gapfill.h"

#include "platform/platform.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
    GF_MAXREF = 4,     /* reference markers */
    GF_NFEAT = 8,      /* other markers as regression inputs */
    GF_P = 3 * (GF_MAXREF + GF_NFEAT) + 4, /* inputs per frame, at most */
    GF_TESTS = 6,      /* test gaps per real gap, at most (8: 20 % slower,
                          guarded medians 0.99 / 1.69 / 2.03 deg against
                          0.99 / 1.72 / 2.03; 5: pairs worse) */
    GF_MIN_TESTS = 2,  /* fewer: nothing to learn from */
    GF_CONTEXT = 10,   /* frames each side matched by the stride search */
    GF_NMETHODS = 6,
    GF_PREFERRED = 1   /* regression, ridge 1e-2 */
};
#define GF_PREFER 1.3      /* another method must beat it by this factor */

static const char *const method_names[GF_NMETHODS + 1] = {
    "rigid", "regression", "regression", "stride", "cubic", "lab cubic",
    "average"};
static const double ridge_lambda[2] = {1e-2, 1e-1};

/* The markers the filler fills and learns from: the OFM's and Plug-in
 * Gait's lower-body markers (others, e.g. a processed file's modeled
 * markers, are left alone). */
static const char *const known_sided[] = {
    "ASI", "PSI", "THI", "KNE", "TIB", "ANK", "HEE", "TOE", "HFB", "TUB",
    "SHN", "CPG", "STL", "LCA", "P1M", "P5M", "D5M", "HLX", "NAV", "MMA",
    "PCA", "D1M"};
enum { NKNOWN_SIDED = sizeof known_sided / sizeof known_sided[0] };
enum { GF_MAXK = 2 * NKNOWN_SIDED + 1 };

void ofm_gapfill_opts_init(ofm_gapfill_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_error_mm = OFM_GAPFILL_MAX_ERROR_MM;
    o->max_error_deg = OFM_GAPFILL_MAX_ERROR_DEG;
    o->max_gap = OFM_GAPFILL_MAX_GAP;
    o->method = -1;
    o->threads = 2;
}

void ofm_gap_report_free(ofm_gap_report *r)
{
    if (!r)
        return;
    free(r->gaps);
    r->gaps = NULL;
    r->ngaps = 0;
}

/* ---- the trial's known markers ------------------------------------------ */

typedef struct fill_trial {
    size_t nf, nk;
    double rate;                 /* Hz */
    const double *x[GF_MAXK];    /* trajectories (the trial's, read only) */
    size_t index[GF_MAXK];       /* marker index in the trial */
    int cluster[GF_MAXK];        /* cluster_index() */
    const char *name[GF_MAXK];   /* labels, for messages */
    char side[GF_MAXK];          /* 'L', 'R' or 0 */
    unsigned char *vis;          /* nk * nf: visible on entry */
} fill_trial;

static int vis_at(const fill_trial *ft, size_t k, size_t f)
{
    return ft->vis[k * ft->nf + f];
}

static int is_known(const char *name)
{
    if (strcmp(name, "SACR") == 0)
        return 1;
    if ((name[0] != 'L' && name[0] != 'R') || strlen(name) != 4)
        return 0;
    for (size_t i = 0; i < NKNOWN_SIDED; i++)
        if (strcmp(name + 1, known_sided[i]) == 0)
            return 1;
    return 0;
}

int ofm_gapfill_needed(const ofm_trial *t)
{
    for (size_t i = 0; t && i < t->nmarkers; i++) {
        if (!is_known(t->names[i]))
            continue;
        const double *x = t->xyz + i * t->nframes * 3;
        for (size_t j = 0; j < 3 * t->nframes; j++)
            if (isnan(x[j]))
                return 1;
    }
    return 0;
}

/* ---- small linear algebra ------------------------------------------------ */

/* Solve A x = b for a symmetric positive definite n x n A (row-major,
 * only its lower triangle read; destroyed) by Cholesky, for 3 right-hand
 * sides b (n x 3, replaced by x). Returns -1 when A is not positive
 * definite.
 *
 * The factor is computed right-looking, two columns at a time (columns j
 * and j+1, then their outer products taken out of the trailing rows),
 * which subtracts the products from each element in the same order, k =
 * 0, 1, ..., as the inner-product form does: the same bits, but the
 * updates of a row are independent of one another and run as vectors.
 * The substitutions keep their order too (forward: k = 0 .. i-1;
 * backward: k = i+1 .. n-1), the three right-hand sides side by side. */
static int chol_solve3(double *restrict A, double *restrict b, size_t n)
{
    double c1[GF_P + 1], c2[GF_P + 1]; /* columns j, j+1 of the factor */
    for (size_t j = 0; j < n; j += 2) {
        double d = A[j * n + j];
        if (!(d > 0.0))
            return -1;
        d = sqrt(d);
        A[j * n + j] = d;
        for (size_t i = j + 1; i < n; i++) {
            A[i * n + j] /= d;
            c1[i] = A[i * n + j];
        }
        if (j + 1 == n)
            break;
        /* column j+1: column j's terms out, then its own factor */
        size_t k = j + 1;
        for (size_t i = k; i < n; i++)
            A[i * n + k] -= c1[i] * c1[k];
        d = A[k * n + k];
        if (!(d > 0.0))
            return -1;
        d = sqrt(d);
        A[k * n + k] = d;
        for (size_t i = k + 1; i < n; i++) {
            A[i * n + k] /= d;
            c2[i] = A[i * n + k];
        }
        /* the trailing rows: column j's terms, then column j+1's */
        for (size_t i = k + 1; i < n; i++) {
            double l1 = c1[i], l2 = c2[i], *Ai = A + i * n;
            for (size_t l = k + 1; l <= i; l++)
                Ai[l] = (Ai[l] - l1 * c1[l]) - l2 * c2[l];
        }
    }
    for (size_t i = 0; i < n; i++) { /* L y = b */
        double s0 = b[3 * i], s1 = b[3 * i + 1], s2 = b[3 * i + 2];
        const double *Ai = A + i * n;
        for (size_t k = 0; k < i; k++) {
            s0 -= Ai[k] * b[3 * k];
            s1 -= Ai[k] * b[3 * k + 1];
            s2 -= Ai[k] * b[3 * k + 2];
        }
        b[3 * i] = s0 / Ai[i];
        b[3 * i + 1] = s1 / Ai[i];
        b[3 * i + 2] = s2 / Ai[i];
    }
    for (size_t i = n; i-- > 0;) { /* L^T x = y */
        double s0 = b[3 * i], s1 = b[3 * i + 1], s2 = b[3 * i + 2];
        for (size_t k = i + 1; k < n; k++) {
            double a = A[k * n + i];
            s0 -= a * b[3 * k];
            s1 -= a * b[3 * k + 1];
            s2 -= a * b[3 * k + 2];
        }
        double dii = A[i * n + i];
        b[3 * i] = s0 / dii;
        b[3 * i + 1] = s1 / dii;
        b[3 * i + 2] = s2 / dii;
    }
    return 0;
}

static double dist3(const double *a, const double *b)
{
    double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* ---- one gap ------------------------------------------------------------ */

/* The work of one gap: the moving frame, m's path and the inputs in it. */
typedef struct gap_work {
    const fill_trial *ft;
    size_t m, g0, g1, nf;
    size_t ref[GF_MAXREF], nref;
    size_t feat[GF_NFEAT], nfeat;
    size_t p;                  /* inputs per frame */
    double shape[3 * GF_MAXREF]; /* centred */
    double radius;
    double *R, *T;             /* nf * 9, nf * 3: the moving frame */
    unsigned char *frame_ok;   /* nf */
    double *L;                 /* nf * 3: m in the moving frame */
    unsigned char *L_ok;       /* nf: m visible and frame ok */
    double *F;                 /* nf * p: inputs */
    double *Z;                 /* nf * (p+1): standardised (base_stats) */
    unsigned char *F_ok;       /* nf */
    unsigned char *avail;      /* nf: L usable for learning (L_ok, not
                                  inside the gap being tested) */
    size_t *rows;              /* nf scratch: frames for gram_rows() */
    double *ctx;               /* 2 nf + 1 scratch: predict_stride() */
    /* pair_stats() of marker pairs a, b (both orders: the same bits),
     * computed when first asked for: nk * nk, pn[] (size_t)-1 until then */
    size_t nk;
    double *pmean, *psd;
    size_t *pn;
    /* the markers the moving frame, paths and base statistics in the
     * buffers were built for (paths_ok): a marker's next gap with the same
     * references and inputs uses them as they are */
    int paths_ok;
    size_t paths_m, paths_nref, paths_nfeat;
    size_t paths_ref[GF_MAXREF], paths_feat[GF_NFEAT];
    double *pred;              /* nf * 6 scratch */
    double *A, *b;             /* p^2, p*3 scratch */
    /* learn_stats(): valid while stats_ok > 0 (-1: cannot) */
    int stats_ok;
    size_t nlearn;
    double mu[GF_P], isd[GF_P], ilsd;
    double *G0, *B0;           /* (p+1)^2, (p+1)*3 */
    /* base_stats(): all learning frames, while base_ok > 0 */
    int base_ok;
    size_t nbase;
    double *Gb, *Bb;
    /* predict_stride(): the shift found, while stride_ok > 0 */
    int stride_ok;
    long stride_shift;
} gap_work;

/* Mean and spread (standard deviation) of the distance between markers a
 * and b over the frames both are visible; count in *n. */
static void pair_stats(const fill_trial *ft, size_t a, size_t b, double *mean,
                       double *sd, size_t *n)
{
    double s = 0.0, s2 = 0.0;
    size_t k = 0;
    for (size_t f = 0; f < ft->nf; f++) {
        if (!vis_at(ft, a, f) || !vis_at(ft, b, f))
            continue;
        double d = dist3(ft->x[a] + 3 * f, ft->x[b] + 3 * f);
        s += d;
        s2 += d * d;
        k++;
    }
    *n = k;
    if (k < 2) {
        *mean = *sd = INFINITY;
        return;
    }
    *mean = s / (double)k;
    double v = s2 / (double)k - *mean * *mean;
    *sd = v > 0.0 ? sqrt(v) : 0.0;
}

/* Markers visible in every frame of [lo, hi] (edges included when inside
 * the trial). */
static int visible_over(const fill_trial *ft, size_t k, size_t lo, size_t hi)
{
    for (size_t f = lo; f <= hi; f++)
        if (!vis_at(ft, k, f))
            return 0;
    return 1;
}

/* The segment clusters: markers on one rigid-ish body (without side). */
static const char *const cluster_of[][5] = {
    {"ANK", "HFB", "TUB", "SHN", "TIB"},
    {"HEE", "LCA", "STL", "CPG", "NAV"},
    {"P1M", "D5M", "TOE", "P5M", "D1M"},
};

/* Index of the cluster of a sided name, -1 for none; the pelvis is 3. */
static int cluster_index(const char *name)
{
    if (strcmp(name, "SACR") == 0 || strcmp(name + 1, "ASI") == 0 ||
        strcmp(name + 1, "PSI") == 0)
        return 3;
    for (int c = 0; c < 3; c++)
        for (int i = 0; i < 5; i++)
            if (strcmp(name + 1, cluster_of[c][i]) == 0)
                return c;
    return -1;
}

static int same_cluster(const fill_trial *ft, size_t a, size_t b)
{
    int ca = ft->cluster[a];
    return ca >= 0 && ca == ft->cluster[b] &&
           (ca == 3 || ft->side[a] == ft->side[b]);
}

/* Choose the reference and input markers of gap w: references are the
 * marker's cluster mates visible through the gap, completed (or, with no
 * cluster, chosen) by the markers whose distance to it is steadiest.
 * Returns -1 when fewer than three references exist. */
static int choose_markers(gap_work *w)
{
    const fill_trial *ft = w->ft;
    size_t lo = w->g0 > 0 ? w->g0 - 1 : 0;
    size_t hi = w->g1 + 1 < ft->nf ? w->g1 + 1 : w->g1;
    double sd[GF_MAXK], mean[GF_MAXK];
    size_t cand[GF_MAXK], nc = 0;
    size_t need = ft->nf / 4 > 20 ? ft->nf / 4 : 20; /* frames in common */
    for (size_t k = 0; k < ft->nk; k++) {
        if (k == w->m || !visible_over(ft, k, lo, hi))
            continue;
        size_t n, ab = w->m * w->nk + k, ba = k * w->nk + w->m;
        if (w->pn[ab] == (size_t)-1) {
            pair_stats(ft, w->m, k, &w->pmean[ab], &w->psd[ab], &w->pn[ab]);
            w->pmean[ba] = w->pmean[ab];
            w->psd[ba] = w->psd[ab];
            w->pn[ba] = w->pn[ab];
        }
        mean[k] = w->pmean[ab];
        sd[k] = w->psd[ab];
        n = w->pn[ab];
        if (n < need || !isfinite(sd[k]))
            continue;
        /* cluster mates first, then the steadiest distance */
        if (same_cluster(ft, w->m, k))
            sd[k] -= 1e6;
        cand[nc++] = k;
    }
    for (size_t i = 1; i < nc; i++) /* stable insertion sort */
        for (size_t j = i; j > 0 && sd[cand[j]] < sd[cand[j - 1]]; j--) {
            size_t t = cand[j];
            cand[j] = cand[j - 1];
            cand[j - 1] = t;
        }
    if (nc < 3)
        return -1;
    size_t mates = 0;
    while (mates < nc && mates < GF_MAXREF && sd[cand[mates]] < -1e5)
        mates++;
    w->nref = mates >= 3 ? mates : 3;
    for (size_t i = 0; i < w->nref; i++)
        w->ref[i] = cand[i];
    /* inputs: the nearest of the others */
    size_t rest[GF_MAXK], nr = 0;
    for (size_t i = w->nref; i < nc; i++)
        rest[nr++] = cand[i];
    for (size_t i = 1; i < nr; i++)
        for (size_t j = i; j > 0 && mean[rest[j]] < mean[rest[j - 1]]; j--) {
            size_t t = rest[j];
            rest[j] = rest[j - 1];
            rest[j - 1] = t;
        }
    w->nfeat = nr < GF_NFEAT ? nr : GF_NFEAT;
    for (size_t i = 0; i < w->nfeat; i++)
        w->feat[i] = rest[i];
    w->p = 3 * (w->nref + w->nfeat) + 4;
    return 0;
}

/* Procrustes mean shape of the references over the frames where all are
 * visible (two passes). Returns -1 when there is none. */
static int ref_shape(gap_work *w)
{
    const fill_trial *ft = w->ft;
    size_t n = w->nref, first = (size_t)-1;
    int use[GF_MAXREF] = {1, 1, 1, 1};
    double ref[3 * GF_MAXREF], x[3 * GF_MAXREF];
    for (size_t f = 0; f < ft->nf && first == (size_t)-1; f++) {
        int all = 1;
        for (size_t i = 0; i < n && all; i++)
            all = vis_at(ft, w->ref[i], f);
        if (all)
            first = f;
    }
    if (first == (size_t)-1)
        return -1;
    for (size_t i = 0; i < n; i++)
        memcpy(ref + 3 * i, ft->x[w->ref[i]] + 3 * first, 3 * sizeof(double));
    /* about 25 frames are enough for a mean shape */
    size_t step = ft->nf / 25 > 1 ? ft->nf / 25 : 1;
    for (int pass = 0; pass < 2; pass++) {
        double acc[3 * GF_MAXREF] = {0};
        size_t used = 0;
        for (size_t f = first; f < ft->nf; f += step) {
            int all = 1;
            for (size_t i = 0; i < n && all; i++)
                all = vis_at(ft, w->ref[i], f);
            if (!all)
                continue;
            for (size_t i = 0; i < n; i++)
                memcpy(x + 3 * i, ft->x[w->ref[i]] + 3 * f, 3 * sizeof(double));
            double R[9], tr[3], p[3];
            if (ofm_gapfill_fit(ref, x, use, n, R, tr) != 0)
                continue;
            for (size_t i = 0; i < n; i++) {
                ofm_gapfill_apply_inverse(R, tr, x + 3 * i, p);
                for (int c = 0; c < 3; c++)
                    acc[3 * i + c] += p[c];
            }
            used++;
        }
        if (used == 0)
            return -1;
        for (size_t i = 0; i < 3 * n; i++)
            ref[i] = acc[i] / (double)used;
    }
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += ref[3 * i + k] / (double)n;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            w->shape[3 * i + k] = ref[3 * i + k] - c[k];
    return 0;
}

/* 1 when the reference shape spans a plane (ofm_gapfill_fit's test, on
 * the shape fitted to itself), so that every frame's fit is defined. */
static int shape_spans(const gap_work *w)
{
    int use[GF_MAXREF] = {1, 1, 1, 1};
    double R[9], tr[3];
    return ofm_gapfill_fit(w->shape, w->shape, use, w->nref, R, tr) == 0;
}

/* The moving frame, m's path and the inputs in every frame. */
static void build_paths(gap_work *w)
{
    const fill_trial *ft = w->ft;
    static const double up[3] = {0.0, 0.0, 1.0};
    for (size_t f = 0; f < w->nf; f++) {
        double x[3 * GF_MAXREF];
        int all = 1;
        for (size_t i = 0; i < w->nref && all; i++) {
            all = vis_at(ft, w->ref[i], f);
            memcpy(x + 3 * i, ft->x[w->ref[i]] + 3 * f, 3 * sizeof(double));
        }
        double *R = w->R + 9 * f, *T = w->T + 3 * f;
        w->frame_ok[f] = all && ofm_gapfill_fit_points(w->shape, x, NULL, w->nref, R, T) == 0;
        w->L_ok[f] = w->F_ok[f] = 0;
        if (!w->frame_ok[f])
            continue;
        if (vis_at(ft, w->m, f)) {
            ofm_gapfill_apply_inverse(R, T, ft->x[w->m] + 3 * f, w->L + 3 * f);
            w->L_ok[f] = 1;
        }
        double *F = w->F + w->p * f;
        int ok = 1;
        size_t j = 0;
        for (size_t i = 0; i < w->nref + w->nfeat; i++, j += 3) {
            size_t k = i < w->nref ? w->ref[i] : w->feat[i - w->nref];
            if (!vis_at(ft, k, f)) {
                ok = 0;
                break;
            }
            ofm_gapfill_apply_inverse(R, T, ft->x[k] + 3 * f, F + j);
        }
        if (!ok)
            continue;
        for (int c = 0; c < 3; c++) /* the lab's vertical, turned */
            F[j + (size_t)c] = R[3 * 2 + c] * up[2];
        F[j + 3] = T[2];
        w->F_ok[f] = 1;
    }
}

/* A predictor's L over [a, b] (inclusive) into w->pred, learning from the
 * frames w->avail marks; 0 or -1 when it cannot. */
typedef int (*predict_fn)(gap_work *w, size_t a, size_t b, int variant);

static int predict_rigid(gap_work *w, size_t a, size_t b, int variant)
{
    (void)variant;
    for (size_t f = a; f <= b; f++)
        memset(w->pred + 3 * f, 0, 3 * sizeof(double));
    return 0;
}

/* The standardised inputs of every frame with inputs, each with a leading
 * 1 (the intercept), into w->Z (p + 1 a frame), once the gap's means and
 * spreads are known. */
static void inputs_z(gap_work *w)
{
    size_t p = w->p;
    for (size_t f = 0; f < w->nf; f++) {
        if (!w->F_ok[f])
            continue;
        const double *F = w->F + p * f;
        double *z = w->Z + (p + 1) * f;
        z[0] = 1.0;
        for (size_t j = 0; j < p; j++)
            z[j + 1] = (F[j] - w->mu[j]) * w->isd[j];
    }
}

/* Add (sign +1) or take out (-1) the terms of frames fr[0..n-1], in that
 * order, to the normal equations (lower triangle of the Gram matrix of z,
 * and z * L). Frames are taken GF_BLOCK at a time, each element receiving
 * their terms one after the other as it would frame by frame: the same
 * sums, with an eighth of the loads and stores. (A zero z[i] adds zeros:
 * the sums start at +0 and a sum of finite values never becomes -0, so
 * adding them changes no bit.) */
enum { GF_BLOCK = 8 };

static void gram_rows(const gap_work *w, const size_t *fr, size_t n,
                      double sign, double *restrict A, double *restrict B)
{
    size_t q = w->p + 1;
    for (size_t r = 0; r < n; r += GF_BLOCK) {
        size_t nb = n - r < GF_BLOCK ? n - r : GF_BLOCK;
        const double *Lf[GF_BLOCK], *z[GF_BLOCK];
        for (size_t u = 0; u < nb; u++) {
            z[u] = w->Z + q * fr[r + u];
            Lf[u] = w->L + 3 * fr[r + u];
        }
        for (size_t i = 0; i < q; i++) {
            double *Ai = A + i * q, *Bi = B + 3 * i;
            if (nb == GF_BLOCK) {
                double zu[GF_BLOCK];
                for (size_t u = 0; u < GF_BLOCK; u++)
                    zu[u] = sign * z[u][i];
                for (size_t j = 0; j <= i; j++) {
                    double v = Ai[j];
                    for (size_t u = 0; u < GF_BLOCK; u++)
                        v += zu[u] * z[u][j];
                    Ai[j] = v;
                }
                for (int c = 0; c < 3; c++) {
                    double v = Bi[c];
                    for (size_t u = 0; u < GF_BLOCK; u++)
                        v += zu[u] * Lf[u][c];
                    Bi[c] = v;
                }
            } else {
                for (size_t u = 0; u < nb; u++) {
                    double zi = sign * z[u][i];
                    for (size_t j = 0; j <= i; j++)
                        Ai[j] += zi * z[u][j];
                    for (int c = 0; c < 3; c++)
                        Bi[c] += zi * Lf[u][c];
                }
            }
        }
    }
}

/* The statistics of all the learning frames of the gap (L_ok and the
 * inputs known), once per gap: the inputs' means and inverse spreads (the
 * standardisation every test shares), the path's spread, and the normal
 * equations' sums, from which each test takes out its own frames. */
static int base_stats(gap_work *w)
{
    if (w->base_ok)
        return w->base_ok > 0 ? 0 : -1;
    size_t p = w->p, nf = w->nf, n = 0, q = p + 1;
    double *mu = w->mu, *sd = w->isd, Lm[3] = {0, 0, 0};
    w->base_ok = -1;
    for (size_t j = 0; j < p; j++)
        mu[j] = sd[j] = 0.0;
    for (size_t f = 0; f < nf; f++) {
        if (!w->L_ok[f] || !w->F_ok[f])
            continue;
        const double *F = w->F + p * f;
        for (size_t j = 0; j < p; j++)
            mu[j] += F[j];
        for (int c = 0; c < 3; c++)
            Lm[c] += w->L[3 * f + c];
        n++;
    }
    if (n < 2 * p / 3 + 10)
        return -1;
    for (size_t j = 0; j < p; j++)
        mu[j] /= (double)n;
    for (int c = 0; c < 3; c++)
        Lm[c] /= (double)n;
    double lsd = 0.0;
    for (size_t f = 0; f < nf; f++) {
        if (!w->L_ok[f] || !w->F_ok[f])
            continue;
        const double *F = w->F + p * f;
        for (size_t j = 0; j < p; j++)
            sd[j] += (F[j] - mu[j]) * (F[j] - mu[j]);
        for (int c = 0; c < 3; c++)
            lsd += (w->L[3 * f + c] - Lm[c]) * (w->L[3 * f + c] - Lm[c]);
    }
    for (size_t j = 0; j < p; j++) {
        sd[j] = sqrt(sd[j] / (double)n);
        sd[j] = sd[j] > 1e-9 ? 1.0 / sd[j] : 0.0; /* a constant: no input */
    }
    lsd = sqrt(lsd / (3.0 * (double)n));
    w->ilsd = lsd > 1e-9 ? 1.0 / lsd : 0.0;
    inputs_z(w);
    memset(w->Gb, 0, q * q * sizeof *w->Gb);
    memset(w->Bb, 0, q * 3 * sizeof *w->Bb);
    size_t nr = 0;
    for (size_t f = 0; f < nf; f++)
        if (w->L_ok[f] && w->F_ok[f])
            w->rows[nr++] = f;
    gram_rows(w, w->rows, nr, 1.0, w->Gb, w->Bb);
    w->nbase = n;
    w->base_ok = 1;
    return 0;
}

/* The lower triangle of the q x q src into dst (all the normal equations
 * and chol_solve3() use). */
static void copy_lower(double *restrict dst, const double *restrict src,
                       size_t q)
{
    for (size_t i = 0; i < q; i++)
        for (size_t j = 0; j <= i; j++)
            dst[i * q + j] = src[i * q + j];
}

/* The normal equations of the frames w->avail marks (the gap's base less
 * the frames taken out), until w->avail changes. */
static int learn_stats(gap_work *w)
{
    if (w->stats_ok)
        return w->stats_ok > 0 ? 0 : -1;
    w->stats_ok = -1;
    if (base_stats(w) != 0)
        return -1;
    size_t q = w->p + 1, n = w->nbase;
    copy_lower(w->G0, w->Gb, q);
    memcpy(w->B0, w->Bb, q * 3 * sizeof *w->B0);
    size_t nr = 0;
    for (size_t f = 0; f < w->nf; f++)
        if (w->L_ok[f] && w->F_ok[f] && !w->avail[f])
            w->rows[nr++] = f;
    gram_rows(w, w->rows, nr, -1.0, w->G0, w->B0);
    n -= nr;
    w->nlearn = n;
    if (n < 2 * w->p / 3 + 10)
        return -1;
    w->stats_ok = 1;
    return 0;
}

/* Learning frames changed: frames [a, b] of L_ok taken out (none when
 * a > b). */
static void set_avail(gap_work *w, size_t a, size_t b)
{
    memcpy(w->avail, w->L_ok, w->nf);
    for (size_t f = a; f <= b && f < w->nf; f++)
        w->avail[f] = 0;
    w->stats_ok = 0;
    w->stride_ok = 0;
}

/* Ridge regression of L on the standardised inputs (the intercept not
 * penalised). */
static int predict_regression(gap_work *w, size_t a, size_t b, int variant)
{
    size_t q = w->p + 1;
    if (learn_stats(w) != 0)
        return -1;
    double *A = w->A, *B = w->b;
    copy_lower(A, w->G0, q);
    memcpy(B, w->B0, q * 3 * sizeof *B);
    double lam = ridge_lambda[variant] * (double)w->nlearn;
    for (size_t i = 1; i < q; i++) /* chol_solve3 reads the lower half */
        A[i * q + i] += lam;
    if (chol_solve3(A, B, q) != 0)
        return -1;
    for (size_t f = a; f <= b; f++) {
        if (!w->F_ok[f])
            return -1;
        const double *z = w->Z + q * f;
        double *o = w->pred + 3 * f;
        o[0] = o[1] = o[2] = 0.0;
        for (size_t j = 0; j < q; j++)
            for (int c = 0; c < 3; c++)
                o[c] += z[j] * B[3 * j + c];
    }
    return 0;
}

/* The context frames of the gap [a, b]: a-1, b+1, a-2, b+2, ... (up to
 * GF_CONTEXT each side) that are in the trial and avail, in that order,
 * into cf[] (2 GF_CONTEXT at most); their count. */
static size_t stride_frames(const gap_work *w, size_t a, size_t b, long *cf)
{
    long nf = (long)w->nf;
    size_t n = 0;
    for (long k = 1; k <= GF_CONTEXT; k++) {
        long e[2] = {(long)a - k, (long)b + k};
        for (int i = 0; i < 2; i++)
            if (e[i] >= 0 && e[i] < nf && w->avail[e[i]])
                cf[n++] = e[i];
    }
    return n;
}

/* The path around the gap matched with its shift by s: the mean
 * standardised square distance over the context frames cf[0..n-1] whose
 * shifted frame is avail too (0: none). */
static double stride_context(const gap_work *w, const long *cf, size_t n,
                             long s, double wl)
{
    long nf = (long)w->nf;
    double cc = 0.0;
    size_t ncc = 0;
    for (size_t i = 0; i < n; i++) {
        long f = cf[i], g = f + s;
        if (g < 0 || g >= nf || !w->avail[g])
            continue;
        for (int c = 0; c < 3; c++) {
            double d = w->L[3 * f + c] - w->L[3 * g + c];
            cc += d * d;
        }
        ncc++;
    }
    return ncc ? cc * wl / (double)(3 * ncc) : 0.0;
}

/* The best shift so far: its cost and shift (best = INFINITY: none). A
 * shift beats it with a smaller cost, or an equal one at a smaller
 * shift; a partial sum that cannot (the sum only grows) stops. */
typedef struct stride_best {
    double cost;
    long shift;
} stride_best;

static int stride_lost(double cost, long s, const stride_best *bs)
{
    return cost > bs->cost || (cost == bs->cost && s > bs->shift);
}

/* Cost the n (<= GF_LANES) shifts s[] (ascending) together: each one's
 * context cost ctx[s] plus the inputs' standardised square distances over
 * the gap [a, b], summed frame by frame in the same order as alone, and
 * bs updated in the order of s[]. Several shifts side by side keep
 * several independent sums going (a sum's additions wait on one another);
 * a shift drops out when it cannot be used there or has lost to bs as it
 * was when the group started. */
enum { GF_LANES = 4 };

static void stride_costs(const gap_work *w, size_t a, size_t b,
                         const long *s, size_t n, const double *ctx,
                         const double *wi, stride_best *bs)
{
    size_t p = w->p;
    double cost[GF_LANES];
    int live[GF_LANES];
    size_t nlive = 0;
    for (size_t l = 0; l < GF_LANES; l++) {
        live[l] = l < n && !stride_lost(ctx[s[l]], s[l], bs);
        cost[l] = l < n ? ctx[s[l]] : 0.0;
        nlive += (size_t)live[l];
    }
    for (size_t f = a; f <= b && nlive > 0; f++) {
        const double *x = w->F + p * f, *y[GF_LANES];
        for (size_t l = 0; l < GF_LANES; l++) {
            y[l] = x; /* a lane out of the race sums zeros */
            if (!live[l])
                continue;
            size_t g = (size_t)((long)f + s[l]);
            if (stride_lost(cost[l], s[l], bs) || !w->avail[g] ||
                !w->F_ok[g] || !w->F_ok[f]) {
                live[l] = 0;
                nlive--;
                continue;
            }
            y[l] = w->F + p * g;
        }
        if (nlive == 0)
            break;
        double c0 = cost[0], c1 = cost[1], c2 = cost[2], c3 = cost[3];
        for (size_t j = 0; j < p; j++) {
            double d0 = x[j] - y[0][j], d1 = x[j] - y[1][j];
            double d2 = x[j] - y[2][j], d3 = x[j] - y[3][j];
            c0 += d0 * d0 * wi[j];
            c1 += d1 * d1 * wi[j];
            c2 += d2 * d2 * wi[j];
            c3 += d3 * d3 * wi[j];
        }
        cost[0] = c0, cost[1] = c1, cost[2] = c2, cost[3] = c3;
    }
    for (size_t l = 0; l < n; l++)
        if (live[l] && (cost[l] < bs->cost ||
                        (cost[l] == bs->cost && s[l] < bs->shift))) {
            bs->cost = cost[l];
            bs->shift = s[l];
        }
}

/* The same phase of another stride: the shift s whose inputs over the gap
 * and whose path around it match best (standardised distances; the
 * smallest such shift when several tie). The shift whose context matches
 * best is costed first, so that the others' sums can stop as soon as they
 * pass it: the same shift as costing every one in full. */
static int predict_stride(gap_work *w, size_t a, size_t b, int variant)
{
    (void)variant;
    size_t p = w->p, nf = w->nf, G = b - a + 1;
    if (learn_stats(w) != 0)
        return -1;
    if (!w->stride_ok) {
        double wi[GF_P]; /* 1 / spread^2, over G * p terms */
        for (size_t j = 0; j < p; j++)
            wi[j] = w->isd[j] * w->isd[j] / (double)(G * p);
        double wl = w->ilsd * w->ilsd;
        double best = INFINITY, *ctx = w->ctx + nf; /* ctx[s], |s| <= nf */
        /* a stride lasts more than 0.6 s: shorter shifts are not one */
        long minshift = (long)G + 1, stride_min = (long)(0.6 * w->ft->rate);
        long bests = 0, lo = -(long)a, hi = (long)nf - 1 - (long)b;
        if (stride_min > minshift)
            minshift = stride_min;
        w->stride_ok = -1;
        long first = 0, cf[2 * GF_CONTEXT];
        size_t ncf = stride_frames(w, a, b, cf);
        int any = 0;
        for (long s = lo; s <= hi; s++) {
            if ((s < 0 ? -s : s) < minshift)
                continue;
            ctx[s] = stride_context(w, cf, ncf, s, wl);
            if (!any || ctx[s] < ctx[first])
                first = s;
            any = 1;
        }
        stride_best bs = {best, bests};
        long group[GF_LANES] = {first};
        if (any)
            stride_costs(w, a, b, group, 1, ctx, wi, &bs);
        size_t ng = 0;
        for (long s = lo; any && s <= hi; s++) {
            if ((s < 0 ? -s : s) < minshift || s == first)
                continue;
            group[ng++] = s;
            if (ng == GF_LANES) {
                stride_costs(w, a, b, group, ng, ctx, wi, &bs);
                ng = 0;
            }
        }
        if (ng > 0)
            stride_costs(w, a, b, group, ng, ctx, wi, &bs);
        best = bs.cost;
        bests = bs.shift;
        if (isfinite(best)) {
            w->stride_ok = 1;
            w->stride_shift = bests;
        }
    }
    if (w->stride_ok < 0)
        return -1;
    for (size_t f = a; f <= b; f++)
        memcpy(w->pred + 3 * f, w->L + 3 * (size_t)((long)f + w->stride_shift),
               3 * sizeof(double));
    return 0;
}

/* Cubic Hermite through the edge frames lo and hi of a gap, the slopes
 * from the frames beyond them: out[f] for lo < f < hi. v: 3 doubles a
 * frame; ok: usable frames. */
static int hermite(const double *v, const unsigned char *ok, size_t nf,
                   size_t lo, size_t hi, double *out)
{
    if (lo < 1 || hi + 1 >= nf || !ok[lo - 1] || !ok[lo] || !ok[hi] ||
        !ok[hi + 1])
        return -1;
    double span = (double)(hi - lo);
    for (size_t f = lo; f <= hi; f++) {
        double t = (double)(f - lo) / span, t2 = t * t, t3 = t2 * t;
        double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t;
        double h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
        for (int c = 0; c < 3; c++) {
            double m0 = (v[3 * lo + c] - v[3 * (lo - 1) + c]) * span;
            double m1 = (v[3 * (hi + 1) + c] - v[3 * hi + c]) * span;
            out[3 * f + c] = h00 * v[3 * lo + c] + h10 * m0 +
                             h01 * v[3 * hi + c] + h11 * m1;
        }
    }
    return 0;
}

/* The path in the moving frame, a cubic across the gap. */
static int predict_cubic(gap_work *w, size_t a, size_t b, int variant)
{
    (void)variant;
    return hermite(w->L, w->avail, w->nf, a, b, w->pred);
}

/* The lab path, a cubic across the gap, taken into the moving frame. */
static int predict_lab_cubic(gap_work *w, size_t a, size_t b, int variant)
{
    (void)variant;
    double *x = w->pred + 3 * w->nf; /* second half of the scratch */
    const double *m = w->ft->x[w->m];
    if (a < 1 || b + 1 >= w->nf || !w->avail[a - 1] || !w->avail[b + 1])
        return -1;
    /* only the four frames the cubic reads are copied */
    size_t at[4] = {a - 1, a, b, b + 1};
    for (int i = 0; i < 4; i++)
        memcpy(x + 3 * at[i], m + 3 * at[i], 3 * sizeof(double));
    if (hermite(x, w->avail, w->nf, a, b, x) != 0)
        return -1;
    for (size_t f = a; f <= b; f++) {
        if (!w->frame_ok[f])
            return -1;
        ofm_gapfill_apply_inverse(w->R + 9 * f, w->T + 3 * f, x + 3 * f, w->pred + 3 * f);
    }
    return 0;
}

/* One method of the list: its L over [a, b] into w->pred, with the edge
 * correction from frame a-1 (when before) and b+1 (when after). The
 * edge frames must be avail. */
static int predict(gap_work *w, int method, size_t a, size_t b, int before,
                   int after)
{
    size_t lo = before ? a - 1 : a, hi = after ? b + 1 : b;
    int rc;
    switch (method) {
    case 0:
        rc = predict_rigid(w, lo, hi, 0);
        break;
    case 1:
    case 2:
        rc = predict_regression(w, lo, hi, method - 1);
        break;
    case 3:
        rc = predict_stride(w, lo, hi, 0);
        break;
    case 4:
        rc = before && after ? predict_cubic(w, lo, hi, 0) : -1;
        break;
    default:
        rc = before && after ? predict_lab_cubic(w, lo, hi, 0) : -1;
        break;
    }
    if (rc != 0)
        return rc;
    double rb[3] = {0, 0, 0}, ra[3] = {0, 0, 0};
    for (int c = 0; c < 3; c++) {
        if (before)
            rb[c] = w->L[3 * (a - 1) + c] - w->pred[3 * (a - 1) + c];
        if (after)
            ra[c] = w->L[3 * (b + 1) + c] - w->pred[3 * (b + 1) + c];
    }
    /* one-sided (a trial end): the edge's miss is held (fading it out
     * across the gap was measured worse: 2.52 against 2.49 deg) */
    if (!before)
        memcpy(rb, ra, sizeof rb);
    if (!after)
        memcpy(ra, rb, sizeof ra);
    for (size_t f = a; f <= b; f++) {
        double t = (double)(f - a + 1) / (double)(b - a + 2);
        for (int c = 0; c < 3; c++)
            w->pred[3 * f + c] += (1.0 - t) * rb[c] + t * ra[c];
    }
    return 0;
}

/* The largest distance between predicted and true L over [a, b]. */
static double pred_error(const gap_work *w, size_t a, size_t b)
{
    double e = 0.0;
    for (size_t f = a; f <= b; f++) {
        double d = dist3(w->pred + 3 * f, w->L + 3 * f);
        if (d > e)
            e = d;
    }
    return e;
}

/* Test-gap starts: windows of G frames with L known in them and at the
 * edges the real gap has; up to GF_TESTS spread evenly. */
static size_t test_starts(const gap_work *w, size_t G, int before, int after,
                          size_t *starts)
{
    size_t nf = w->nf, nok = 0;
    size_t *all = w->nf ? malloc(nf * sizeof *all) : NULL;
    if (!all)
        return 0;
    /* two frames each side that the real gap has (the cubics' slopes) */
    size_t eb = before ? 2 : 0, ea = after ? 2 : 0;
    for (size_t a = eb; a + G + ea <= nf; a++) {
        size_t lo = a - eb, hi = a + G - 1 + ea;
        int ok = 1;
        for (size_t f = lo; f <= hi && ok; f++)
            ok = w->L_ok[f];
        if (ok)
            all[nok++] = a;
    }
    size_t n = nok < GF_TESTS ? nok : GF_TESTS;
    for (size_t i = 0; i < n; i++)
        starts[i] = all[n == 1 ? 0 : (i * (nok - 1)) / (n - 1)];
    free(all);
    return n;
}

static int work_alloc(gap_work *w, size_t nf, size_t nk)
{
    size_t n = nf ? nf : 1, nk2 = nk ? nk * nk : 1;
    w->nf = nf;
    w->nk = nk;
    w->pmean = malloc(nk2 * sizeof *w->pmean);
    w->psd = malloc(nk2 * sizeof *w->psd);
    w->pn = malloc(nk2 * sizeof *w->pn);
    if (w->pn)
        for (size_t i = 0; i < nk2; i++)
            w->pn[i] = (size_t)-1;
    w->R = malloc(n * 9 * sizeof(double));
    w->T = malloc(n * 3 * sizeof(double));
    w->L = malloc(n * 3 * sizeof(double));
    w->F = malloc(n * GF_P * sizeof(double));
    w->Z = malloc(n * (GF_P + 1) * sizeof(double));
    w->pred = malloc(n * 6 * sizeof(double));
    w->A = malloc((GF_P + 1) * (GF_P + 1) * sizeof(double));
    w->G0 = malloc((GF_P + 1) * (GF_P + 1) * sizeof(double));
    w->Gb = malloc((GF_P + 1) * (GF_P + 1) * sizeof(double));
    w->B0 = malloc((GF_P + 1) * 3 * sizeof(double));
    w->Bb = malloc((GF_P + 1) * 3 * sizeof(double));
    w->b = malloc((GF_P + 1) * 3 * sizeof(double));
    w->frame_ok = malloc(n);
    w->L_ok = malloc(n);
    w->F_ok = malloc(n);
    w->avail = malloc(n);
    w->rows = malloc(n * sizeof *w->rows);
    w->ctx = malloc((2 * n + 1) * sizeof *w->ctx);
    return w->R && w->T && w->L && w->F && w->Z && w->pred && w->A && w->b &&
                   w->G0 && w->B0 && w->Gb && w->Bb && w->frame_ok &&
                   w->L_ok && w->F_ok && w->avail && w->rows && w->ctx &&
                   w->pmean && w->psd && w->pn
               ? 0
               : -1;
}

static void work_free(gap_work *w)
{
    free(w->R);
    free(w->T);
    free(w->L);
    free(w->F);
    free(w->Z);
    free(w->pred);
    free(w->A);
    free(w->b);
    free(w->G0);
    free(w->B0);
    free(w->Gb);
    free(w->Bb);
    free(w->frame_ok);
    free(w->L_ok);
    free(w->F_ok);
    free(w->avail);
    free(w->rows);
    free(w->ctx);
    free(w->pmean);
    free(w->psd);
    free(w->pn);
}

/* A method's mean test-gap error, the preferred one's discounted. */
static double score(const double *sum, int k)
{
    return k == GF_PREFERRED ? sum[k] / GF_PREFER : sum[k];
}

/* An error of e mm across references of RMS radius r mm, in degrees. */
static double est_angle(double e, double r)
{
    return r > 0.0 ? e / r * (180.0 / 3.14159265358979323846) : INFINITY;
}

/* The acceptance rule: both bounds met; else the reason. */
static int accept(ofm_gap_record *rec, const ofm_gapfill_opts *o)
{
    if (rec->est_deg <= o->max_error_deg && rec->est_mm <= o->max_error_mm)
        return 1;
    snprintf(rec->reason, sizeof rec->reason,
             "estimated error %.1f mm (%.1f deg across its reference "
             "markers), over %.1f mm or %.1f deg",
             rec->est_mm, rec->est_deg, o->max_error_mm, o->max_error_deg);
    return 0;
}

/* The real gap's fill with method k, or (k == GF_NMETHODS) the weighted
 * average of every method. */
static int predict_final(gap_work *w, int k, const double *wt, int before,
                         int after)
{
    if (k < GF_NMETHODS)
        return predict(w, k, w->g0, w->g1, before, after);
    size_t G = w->g1 - w->g0 + 1;
    double *acc = calloc(G * 3, sizeof *acc);
    double wsum = 0.0;
    if (!acc)
        return -1;
    for (int m = 0; m < GF_NMETHODS; m++) {
        if (!(wt[m] > 0.0) || predict(w, m, w->g0, w->g1, before, after) != 0)
            continue;
        for (size_t j = 0; j < G * 3; j++)
            acc[j] += wt[m] * w->pred[3 * w->g0 + j];
        wsum += wt[m];
    }
    for (size_t j = 0; j < G * 3; j++)
        w->pred[3 * w->g0 + j] = acc[j] / wsum;
    free(acc);
    return wsum > 0.0 ? 0 : -1;
}

/* 1 when the buffers hold the paths of w's marker, references and inputs
 * (built for an earlier gap of the marker: they depend on the samples
 * visible on entry only, not on the gap). */
static int same_paths(const gap_work *w)
{
    if (!w->paths_ok || w->paths_m != w->m || w->paths_nref != w->nref ||
        w->paths_nfeat != w->nfeat)
        return 0;
    for (size_t i = 0; i < w->nref; i++)
        if (w->paths_ref[i] != w->ref[i])
            return 0;
    for (size_t i = 0; i < w->nfeat; i++)
        if (w->paths_feat[i] != w->feat[i])
            return 0;
    return 1;
}

static void keep_paths(gap_work *w)
{
    w->paths_ok = 1;
    w->paths_m = w->m;
    w->paths_nref = w->nref;
    w->paths_nfeat = w->nfeat;
    memcpy(w->paths_ref, w->ref, sizeof w->ref);
    memcpy(w->paths_feat, w->feat, sizeof w->feat);
}

/* Fill one gap: the record, and the filled samples into out (nf * 3, only
 * the gap's frames written) when rec->filled. */
static void fill_one(gap_work *w, const ofm_gapfill_opts *o,
                     ofm_gap_record *rec, double *out)
{
    size_t G = w->g1 - w->g0 + 1;
    int before = w->g0 > 0, after = w->g1 + 1 < w->nf;
    rec->filled = 0;
    rec->est_mm = NAN;
    if (!before && !after) {
        snprintf(rec->reason, sizeof rec->reason, "never visible");
        return;
    }
    if (o->max_gap && G > o->max_gap) {
        snprintf(rec->reason, sizeof rec->reason,
                 "gap of %zu frames, longer than %zu", G, o->max_gap);
        return;
    }
    size_t seen = 0, need = w->nf / 4 > 20 ? w->nf / 4 : 20;
    for (size_t f = 0; f < w->nf; f++)
        seen += vis_at(w->ft, w->m, f);
    if (seen < need) {
        snprintf(rec->reason, sizeof rec->reason,
                 "no stride to learn from: seen in %zu frames (< %zu)",
                 seen, need);
        return;
    }
    if (choose_markers(w) != 0) {
        snprintf(rec->reason, sizeof rec->reason,
                 "fewer than 3 markers visible nearby");
        return;
    }
    if (!same_paths(w)) {
        w->paths_ok = 0;
        if (ref_shape(w) != 0 || !shape_spans(w)) {
            snprintf(rec->reason, sizeof rec->reason,
                     "fewer than 3 markers visible nearby");
            return;
        }
        build_paths(w);
        w->base_ok = 0;
        keep_paths(w);
    }
    if ((before && !w->L_ok[w->g0 - 1]) || (after && !w->L_ok[w->g1 + 1])) {
        snprintf(rec->reason, sizeof rec->reason,
                 "no reference frame at the gap's edge");
        return;
    }
    size_t starts[GF_TESTS];
    size_t nt = test_starts(w, G, before, after, starts);
    if (nt < GF_MIN_TESTS) {
        snprintf(rec->reason, sizeof rec->reason,
                 "no stride to learn from: too few frames seen to test a "
                 "%zu-frame gap",
                 G);
        return;
    }
    double sum[GF_NMETHODS + 1], mx[GF_NMETHODS + 1];
    int okm[GF_NMETHODS + 1];
    for (int k = 0; k <= GF_NMETHODS; k++) {
        sum[k] = mx[k] = 0.0;
        okm[k] = 1;
    }
    /* every method's fill of every test gap, kept for the average */
    double *keep = malloc(nt * GF_NMETHODS * G * 3 * sizeof *keep);
    if (!keep) {
        snprintf(rec->reason, sizeof rec->reason, "out of memory");
        return;
    }
    size_t cnt[GF_NMETHODS + 1] = {0};
    unsigned char *ran = calloc(nt * GF_NMETHODS, 1);
    if (!ran) {
        free(keep);
        snprintf(rec->reason, sizeof rec->reason, "out of memory");
        return;
    }
    for (size_t i = 0; i < nt; i++) {
        size_t a = starts[i], b = a + G - 1;
        set_avail(w, a, b);
        for (int k = 0; k < GF_NMETHODS; k++) {
            if (predict(w, k, a, b, before, after) != 0)
                continue; /* e.g. no inputs there: this test skips it */
            memcpy(keep + (i * GF_NMETHODS + (size_t)k) * G * 3,
                   w->pred + 3 * a, G * 3 * sizeof *keep);
            ran[i * GF_NMETHODS + (size_t)k] = 1;
            double e = pred_error(w, a, b);
            sum[k] += e;
            cnt[k]++;
            if (e > mx[k])
                mx[k] = e;
        }
    }
    /* a method is compared on the tests it ran: at least GF_MIN_TESTS,
     * and all of them when it is to be averaged */
    for (int k = 0; k < GF_NMETHODS; k++) {
        okm[k] = cnt[k] >= GF_MIN_TESTS;
        if (okm[k])
            sum[k] /= (double)cnt[k];
    }
    /* model averaging: the methods that ran on every test, weighted by
     * 1 / (mean test error)^2 */
    double wt[GF_NMETHODS], wsum = 0.0;
    int naveraged = 0;
    for (int k = 0; k < GF_NMETHODS; k++) {
        wt[k] = okm[k] && cnt[k] == nt ? 1.0 / (sum[k] * sum[k] + 1e-6) : 0.0;
        wsum += wt[k];
        naveraged += wt[k] > 0.0;
    }
    /* the average of one method is that method: not a method of its own
     * (its score would differ from that method's only by rounding, and
     * rounding would choose between them) */
    okm[GF_NMETHODS] = naveraged >= 2;
    for (size_t i = 0; okm[GF_NMETHODS] && i < nt; i++) {
        size_t a = starts[i];
        double e = 0.0;
        for (size_t j = 0; j < G; j++) {
            double q[3] = {0, 0, 0};
            for (int k = 0; k < GF_NMETHODS; k++)
                for (int c = 0; wt[k] > 0.0 && c < 3; c++)
                    q[c] += wt[k] / wsum *
                            keep[((i * GF_NMETHODS + (size_t)k) * G + j) * 3 +
                                 (size_t)c];
            double d = dist3(q, w->L + 3 * (a + j));
            if (d > e)
                e = d;
        }
        sum[GF_NMETHODS] += e / (double)nt;
        if (e > mx[GF_NMETHODS])
            mx[GF_NMETHODS] = e;
    }
    free(ran);
    free(keep);
    /* The regression (ridge 1e-2) is the best method on average (measured
     * on the Default walk, docs/robustness.md); a few test gaps are a noisy
     * judge, so another method is taken only when it did clearly better
     * there. */
    int best = -1;
    for (int k = 0; k <= GF_NMETHODS; k++)
        if (okm[k] && (best < 0 || score(sum, k) < score(sum, best)))
            best = k;
    if (o->method >= 0 && o->method <= GF_NMETHODS)
        best = okm[o->method] ? o->method : -1;
    if (o->debug) {
        fprintf(stderr, "gap %s %zu-%zu refs", w->ft->name[w->m], w->g0,
                w->g1);
        for (size_t i = 0; i < w->nref; i++)
            fprintf(stderr, " %s", w->ft->name[w->ref[i]]);
        fprintf(stderr, " inputs");
        for (size_t i = 0; i < w->nfeat; i++)
            fprintf(stderr, " %s", w->ft->name[w->feat[i]]);
        fprintf(stderr, " tests %zu:", nt);
        for (int k = 0; k <= GF_NMETHODS; k++)
            fprintf(stderr, " %d:%.2f/%.2f", k, okm[k] ? sum[k] : -1.0, mx[k]);
        fprintf(stderr, "\n");
    }
    rec->ntests = nt;
    if (best < 0) {
        snprintf(rec->reason, sizeof rec->reason, "no method could be tested");
        return;
    }
    rec->est_mm = mx[best];
    double rad = 0.0; /* the references' RMS distance from their centre */
    for (size_t i = 0; i < 3 * w->nref; i++)
        rad += w->shape[i] * w->shape[i];
    rad = sqrt(rad / (double)w->nref);
    w->radius = rad;
    rec->est_deg = est_angle(mx[best], rad);
    snprintf(rec->method, sizeof rec->method, "%s", method_names[best]);
    if (!accept(rec, o))
        return;
    set_avail(w, 1, 0);
    /* the best method, or the next best where it cannot fill this gap
     * (a cubic needs two frames each side) */
    while (predict_final(w, best, wt, before, after) != 0) {
        okm[best] = 0;
        int next = -1;
        for (int k = 0; k <= GF_NMETHODS; k++)
            if (okm[k] && (next < 0 || sum[k] < sum[next]))
                next = k;
        if (next < 0 || o->method >= 0) {
            snprintf(rec->reason, sizeof rec->reason, "the %s fill failed",
                     method_names[best]);
            return;
        }
        best = next;
        rec->est_mm = mx[best];
        rec->est_deg = est_angle(mx[best], w->radius);
        snprintf(rec->method, sizeof rec->method, "%s", method_names[best]);
        if (!accept(rec, o))
            return;
    }
    for (size_t f = w->g0; f <= w->g1; f++) {
        if (!w->frame_ok[f]) {
            snprintf(rec->reason, sizeof rec->reason,
                     "no reference frame in frame %zu", f);
            return;
        }
        ofm_gapfill_apply(w->R + 9 * f, w->T + 3 * f, w->pred + 3 * f, out + 3 * f);
        if (!isfinite(out[3 * f]) || !isfinite(out[3 * f + 1]) ||
            !isfinite(out[3 * f + 2])) {
            snprintf(rec->reason, sizeof rec->reason, "not finite");
            return;
        }
    }
    rec->filled = 1;
}

/* ---- the trial ---------------------------------------------------------- */

static int add_record(ofm_gap_report *rep, size_t *cap, ofm_error *err)
{
    if (rep->ngaps == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;
        ofm_gap_record *g = realloc(rep->gaps, nc * sizeof *g);
        if (!g)
            return ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory");
        rep->gaps = g;
        *cap = nc;
    }
    memset(&rep->gaps[rep->ngaps], 0, sizeof rep->gaps[0]);
    rep->ngaps++;
    return OFM_OK;
}

/* The gaps of a trial, in marker and frame order. */
typedef struct fill_gap {
    size_t k, g0, g1; /* marker (in ft), first and last frame (0-based) */
} fill_gap;

/* A marker with gaps: gaps[i0 .. i1) are its, and about how much work
 * they are. */
typedef struct fill_marker {
    size_t i0, i1;
    double cost;
} fill_marker;

/* The markers with gaps, shared by the threads that fill them: each takes
 * the next marker not yet taken (one atomic counter) and fills all its
 * gaps, in order, into their records and the marker's rows of out, with
 * a work space of its own, so what a marker's next gap reuses from its
 * last is the same whichever thread fills it: the same bits. */
typedef struct fill_queue {
    const ofm_gapfill_opts *opts;
    ofm_gap_record *recs;      /* one per gap */
    const fill_gap *gaps;
    const fill_marker *mk;     /* heaviest first */
    size_t n;
    atomic_size_t next;
    double *out;
} fill_queue;

typedef struct fill_part {
    gap_work w;
    fill_queue *q;
} fill_part;

static void fill_part_run(void *arg)
{
    fill_part *p = arg;
    fill_queue *q = p->q;
    const fill_trial *ft = p->w.ft;
    for (;;) {
        size_t j = atomic_fetch_add(&q->next, 1);
        if (j >= q->n)
            return;
        for (size_t i = q->mk[j].i0; i < q->mk[j].i1; i++) {
            size_t k = q->gaps[i].k;
            p->w.m = k;
            p->w.g0 = q->gaps[i].g0;
            p->w.g1 = q->gaps[i].g1;
            fill_one(&p->w, q->opts, &q->recs[i], q->out + k * ft->nf * 3);
        }
    }
}

/* The markers with gaps into mk (at most ngaps), heaviest first; their
 * number. A marker's work is mostly the same whatever its gaps (its
 * moving frame, the regressions and the stride search run over the whole
 * trial: 0.40-0.55 ms each on the Default walk, 10 to 60 frames), plus
 * some for each further gap and its length (the test gaps). */
static size_t queue_markers(const fill_trial *ft, const fill_gap *gaps, size_t ngaps,
                            fill_marker *mk)
{
    size_t n = 0;
    for (size_t i = 0; i < ngaps; i++) {
        if (i == 0 || gaps[i].k != gaps[i - 1].k)
            mk[n++] = (fill_marker){i, i, 0.75 * (double)ft->nf};
        mk[n - 1].i1 = i + 1;
        mk[n - 1].cost += 0.25 * (double)ft->nf + (double)(gaps[i].g1 - gaps[i].g0 + 1);
    }
    for (size_t a = 1; a < n; a++) /* insertion sort, stable, heaviest first */
        for (size_t b = a; b > 0 && mk[b].cost > mk[b - 1].cost; b--) {
            fill_marker m = mk[b];
            mk[b] = mk[b - 1];
            mk[b - 1] = m;
        }
    return n;
}

long ofm_gapfill_auto(ofm_trial *t, const ofm_gapfill_opts *opts,
                      ofm_gap_report *rep, ofm_error *err)
{
    ofm_gapfill_opts dflt;
    if (!opts) {
        ofm_gapfill_opts_init(&dflt);
        opts = &dflt;
    }
    if (rep)
        rep->ngaps = 0, rep->gaps = NULL;
    if (!t)
        return ofm_error_set(err, OFM_EUSAGE, "gap fill: no trial"), -1L;
    fill_trial ft;
    memset(&ft, 0, sizeof ft);
    ft.nf = t->nframes;
    ft.rate = t->rate > 0.0 && t->rate < 1e6 ? t->rate : 100.0;
    for (size_t i = 0; i < t->nmarkers && ft.nk < GF_MAXK; i++)
        if (is_known(t->names[i])) {
            ft.index[ft.nk] = i;
            ft.cluster[ft.nk] = cluster_index(t->names[i]);
            ft.name[ft.nk] = t->names[i];
            ft.side[ft.nk] = strlen(t->names[i]) == 4 ? t->names[i][0] : 0;
            ft.x[ft.nk] = t->xyz + i * t->nframes * 3;
            ft.nk++;
        }
    /* nothing missing: no work at all */
    size_t nmiss = 0;
    for (size_t k = 0; k < ft.nk; k++)
        for (size_t f = 0; f < ft.nf; f++) {
            const double *p = ft.x[k] + 3 * f;
            nmiss += !(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])) &&
                     (isnan(p[0]) || isnan(p[1]) || isnan(p[2]));
        }
    if (nmiss == 0)
        return 0;
    ft.vis = malloc(ft.nk * ft.nf);
    double *out = malloc(ft.nk * ft.nf * 3 * sizeof(double));
    unsigned char *put = calloc(ft.nk * ft.nf, 1);
    gap_work w;
    memset(&w, 0, sizeof w);
    size_t cap = 0;
    ofm_gap_report own = {0, NULL};
    ofm_gap_report *r = rep ? rep : &own;
    long filled = -1;
    if (!ft.vis || !out || !put || work_alloc(&w, ft.nf, ft.nk) != 0) {
        ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory");
        goto done;
    }
    for (size_t k = 0; k < ft.nk; k++)
        for (size_t f = 0; f < ft.nf; f++) {
            const double *p = ft.x[k] + 3 * f;
            ft.vis[k * ft.nf + f] =
                isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
        }
    w.ft = &ft;
    filled = 0;
    /* every gap's record first, in marker and frame order */
    size_t ngaps = 0, gcap = 0;
    fill_gap *gaps = NULL;
    for (size_t k = 0; k < ft.nk; k++) {
        size_t f = 0;
        while (f < ft.nf) {
            const double *p = ft.x[k] + 3 * f;
            /* a gap: NaN samples (an infinite one is not missing) */
            if (!(isnan(p[0]) || isnan(p[1]) || isnan(p[2]))) {
                f++;
                continue;
            }
            size_t g1 = f;
            while (g1 + 1 < ft.nf) {
                const double *q = ft.x[k] + 3 * (g1 + 1);
                if (!(isnan(q[0]) || isnan(q[1]) || isnan(q[2])))
                    break;
                g1++;
            }
            if (ngaps == gcap) {
                size_t nc = gcap ? 2 * gcap : 16;
                fill_gap *g = realloc(gaps, nc * sizeof *g);
                if (!g) {
                    free(gaps);
                    ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory");
                    filled = -1;
                    goto done;
                }
                gaps = g;
                gcap = nc;
            }
            if (add_record(r, &cap, err) != OFM_OK) {
                free(gaps);
                filled = -1;
                goto done;
            }
            ofm_gap_record *rec = &r->gaps[r->ngaps - 1];
            snprintf(rec->marker, sizeof rec->marker, "%s",
                     t->names[ft.index[k]]);
            rec->first = t->first_frame + (long)f;
            rec->last = t->first_frame + (long)g1;
            rec->nframes = g1 - f + 1;
            gaps[ngaps++] = (fill_gap){k, f, g1};
            f = g1 + 1;
        }
    }
    /* the gaps, a whole marker at a time, on this thread and on a second
     * one when two or more markers have gaps */
    fill_marker *mk = ngaps ? malloc(ngaps * sizeof *mk) : NULL;
    if (ngaps && !mk) {
        free(gaps);
        ofm_error_set(err, OFM_ENOMEM, "gap fill: out of memory");
        filled = -1;
        goto done;
    }
    fill_queue q;
    q.opts = opts;
    q.recs = r->gaps;
    q.gaps = gaps;
    q.mk = mk;
    q.n = queue_markers(&ft, gaps, ngaps, mk);
    q.out = out;
    atomic_init(&q.next, 0);
    fill_part part[2];
    memset(part, 0, sizeof part);
    part[0].w = w;
    part[0].q = part[1].q = &q;
    plat_thread *th = NULL;
    /* the second thread's work space from this thread's heap (a new
     * thread's first malloc takes a fresh arena, every page a fault) */
    if (q.n > 1 && opts->threads != 1 && !opts->debug &&
        work_alloc(&part[1].w, ft.nf, ft.nk) == 0) {
        part[1].w.ft = &ft;
        if (plat_thread_start(&th, fill_part_run, &part[1]) != 0)
            th = NULL; /* all here */
    }
    fill_part_run(&part[0]);
    if (th)
        plat_thread_join(th);
    work_free(&part[1].w);
    free(mk);
    w = part[0].w; /* its caches, freed below */
    for (size_t i = 0; i < ngaps; i++)
        if (r->gaps[i].filled) {
            memset(put + gaps[i].k * ft.nf + gaps[i].g0, 1, r->gaps[i].nframes);
            filled += (long)r->gaps[i].nframes;
        }
    free(gaps);
    for (size_t k = 0; k < ft.nk; k++) { /* every gap computed: write */
        double *x = t->xyz + ft.index[k] * ft.nf * 3;
        for (size_t f = 0; f < ft.nf; f++)
            if (put[k * ft.nf + f])
                memcpy(x + 3 * f, out + (k * ft.nf + f) * 3,
                       3 * sizeof(double));
    }
done:
    work_free(&w);
    free(ft.vis);
    free(out);
    free(put);
    if (filled < 0 && rep)
        ofm_gap_report_free(rep);
    ofm_gap_report_free(&own);
    return filled;
}
