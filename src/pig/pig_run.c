/*
 * pig_run.c — Plug-in Gait on a trial: the static calibration, the whole
 * trial at once and the same in blocks (ofm/pig.h).
 *
 * A trial is read block by block from an ofm_trial or straight from a
 * C3D's samples (only the 17 markers PiG reads). Whole-trial quantities
 * are gathered first, in frame order, so that every block size gives the
 * same bits: the progression frame and whether SACR is used (from the
 * pelvis markers), the InterAsisDistance when it must be derived, and each
 * foot's bone length.
 */
#include "pig/pig_priv.h"

#include "util/detmath.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- where the markers come from ----------------------------------------- */

typedef struct pig_src {
    const ofm_trial *t;          /* a trial, or */
    const ofm_c3d *c;            /* a C3D file's samples (NULL once copied) */
    float *copy;                 /* or src_copy's copy of them, owned: per */
    const float *cm[PIG_NMARKERS]; /* marker x, y, z a frame, NaN invalid */
    long idx[PIG_NMARKERS];      /* c's point of each marker, -1 absent */
    double mm;                   /* mm per c's POINT:UNITS unit */
    const double *tm[PIG_NMARKERS]; /* t's trajectories (NULL absent) */
    size_t nframes;
    double *buf[PIG_NMARKERS];   /* a block of c's samples, owned */
    size_t cap;                  /* frames buf holds */
    size_t f0, n;                /* the block buf holds, */
    int loaded[PIG_NMARKERS];    /* and which markers of it are read */
} pig_src;

/* The markers the first pass reads: the pelvis, the heels and toes. */
static const int PASS_MARKERS[] = {PIG_LASI, PIG_RASI, PIG_LPSI, PIG_RPSI, PIG_SACR,
                                   PIG_LHEE, PIG_LTOE, PIG_RHEE, PIG_RTOE};

static int src_trial(pig_src *s, const ofm_trial *t)
{
    memset(s, 0, sizeof *s);
    s->t = t;
    s->nframes = t->nframes;
    for (int k = 0; k < PIG_NMARKERS; k++)
        s->tm[k] = ofm_trial_marker(t, pig_marker_name(k));
    return OFM_OK;
}

static int src_c3d(pig_src *s, const ofm_c3d *c, const char *source, ofm_error *err)
{
    const char *names[PIG_NMARKERS];
    memset(s, 0, sizeof *s);
    s->c = c;
    s->nframes = c->nframes;
    for (int k = 0; k < PIG_NMARKERS; k++)
        names[k] = pig_marker_name(k);
    return ofm_c3d_marker_points(c, source, names, PIG_NMARKERS, s->idx, &s->mm, err);
}

/* Copy c's samples of PiG's markers (x, y, z, NaN where invalid: a valid
 * sample's coordinates are finite), so that c's own samples may be freed
 * before the blocks are read; the values read are the same. */
static int src_copy(pig_src *s, ofm_error *err)
{
    size_t npresent = 0, nf = s->nframes;
    for (int k = 0; k < PIG_NMARKERS; k++)
        npresent += s->idx[k] >= 0;
    if (!npresent)
        return OFM_OK;
    if (nf > ((size_t)-1 / sizeof(float)) / 3 / npresent ||
        !(s->copy = malloc(npresent * nf * 3 * sizeof(float))))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    float *m = s->copy;
    for (int k = 0; k < PIG_NMARKERS; k++) {
        if (s->idx[k] < 0)
            continue;
        s->cm[k] = m;
        for (size_t f = 0; f < nf; f++, m += 3) {
            const float *q = ofm_c3d_sample(s->c, f, (size_t)s->idx[k]);
            if (ofm_c3d_marker_valid(q)) {
                m[0] = q[0];
                m[1] = q[1];
                m[2] = q[2];
            } else {
                m[0] = m[1] = m[2] = NAN;
            }
        }
    }
    s->c = NULL;
    return OFM_OK;
}

static void src_free(pig_src *s)
{
    free(s->copy);
    s->copy = NULL;
    for (int k = 0; k < PIG_NMARKERS; k++)
        free(s->buf[k]);
    memset(s->buf, 0, sizeof s->buf);
    s->cap = 0;
}

static void src_present(const pig_src *s, int present[PIG_NMARKERS])
{
    for (int k = 0; k < PIG_NMARKERS; k++)
        present[k] = s->t ? s->tm[k] != NULL : s->idx[k] >= 0;
}

/* Room for blocks of n frames of a C3D's markers (nothing for a trial's,
 * read in place). */
static int src_reserve(pig_src *s, size_t n, ofm_error *err)
{
    if (s->t || n <= s->cap)
        return OFM_OK;
    for (int k = 0; k < PIG_NMARKERS; k++) {
        free(s->buf[k]);
        s->buf[k] = NULL;
        s->loaded[k] = 0;
        if (s->idx[k] >= 0 && !(s->buf[k] = malloc(n * 3 * sizeof(double))))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    s->cap = n;
    return OFM_OK;
}

/* Marker arrays of frames [f0, f0 + n): arr[k] + 3 i is frame f0 + i of
 * marker k, or arr[k] NULL when absent. which: the markers needed (NULL:
 * all), read from a C3D only when not read for this block already. */
static int src_block_of(pig_src *s, size_t f0, size_t n, const int *which,
                        size_t nwhich, const double *arr[PIG_NMARKERS], ofm_error *err)
{
    if (s->t) {
        for (int k = 0; k < PIG_NMARKERS; k++)
            arr[k] = s->tm[k] ? s->tm[k] + 3 * f0 : NULL;
        return OFM_OK;
    }
    int rc = src_reserve(s, n, err);
    if (rc)
        return rc;
    if (s->f0 != f0 || s->n != n) {
        memset(s->loaded, 0, sizeof s->loaded);
        s->f0 = f0;
        s->n = n;
    }
    const ofm_c3d *c = s->c;
    for (int k = 0; k < PIG_NMARKERS; k++)
        arr[k] = s->idx[k] >= 0 ? s->buf[k] : NULL;
    for (size_t w = 0; w < (which ? nwhich : PIG_NMARKERS); w++) {
        int k = which ? which[w] : (int)w;
        if (s->idx[k] < 0 || s->loaded[k])
            continue;
        s->loaded[k] = 1;
        double *m = s->buf[k];
        size_t p = (size_t)s->idx[k];
        if (s->cm[k]) { /* src_copy's */
            const float *q = s->cm[k] + 3 * f0;
            for (size_t i = 0; i < n; i++, m += 3, q += 3) {
                if (isnan(q[0])) {
                    m[0] = m[1] = m[2] = NAN;
                    continue;
                }
                m[0] = q[0] * s->mm;
                m[1] = q[1] * s->mm;
                m[2] = q[2] * s->mm;
            }
            continue;
        }
        for (size_t i = 0; i < n; i++, m += 3) {
            const float *q = ofm_c3d_sample(c, f0 + i, p);
            if (!ofm_c3d_marker_valid(q)) {
                m[0] = m[1] = m[2] = NAN;
                continue;
            }
            m[0] = q[0] * s->mm;
            m[1] = q[1] * s->mm;
            m[2] = q[2] * s->mm;
        }
    }
    return OFM_OK;
}

static int src_block(pig_src *s, size_t f0, size_t n, const double *arr[PIG_NMARKERS],
                     ofm_error *err)
{
    return src_block_of(s, f0, n, NULL, 0, arr, err);
}

static void frame_in(const double *const arr[PIG_NMARKERS], size_t i, pig_frame_in *in)
{
    for (int k = 0; k < PIG_NMARKERS; k++)
        in->m[k] = arr[k] ? arr[k] + 3 * i : NULL;
}

/* The segments of frames [i0, i0 + m) of a block's markers arr (m at most
 * PIG_FRAMES_AT_ONCE) into out[0 .. m), computed together. */
static void frames_of(const pig_params *pp, const double *const arr[PIG_NMARKERS], size_t i0,
                      size_t m, int static_foot, pig_frame_out *out)
{
    pig_frame_in in[PIG_FRAMES_AT_ONCE];
    for (size_t i = 0; i < m; i++)
        frame_in(arr, i0 + i, &in[i]);
    pig_frames_compute(pp, in, m, static_foot, out);
}

void pig_present_in_trial(const ofm_trial *t, int present[PIG_NMARKERS])
{
    for (int k = 0; k < PIG_NMARKERS; k++)
        present[k] = ofm_trial_marker(t, pig_marker_name(k)) != NULL;
}

void pig_frame_in_trial(const ofm_trial *t, size_t i, pig_frame_in *in)
{
    for (int k = 0; k < PIG_NMARKERS; k++) {
        const double *m = ofm_trial_marker(t, pig_marker_name(k));
        in->m[k] = m ? m + 3 * i : NULL;
    }
}

static unsigned legs_of(const int present[PIG_NMARKERS], int static_trial, int *pelvis)
{
    pig_outset os;
    pig_outset_make(&os, present, 1, static_trial);
    if (pelvis)
        *pelvis = os.pelvis;
    return (os.foot[0] ? 1u : 0u) | (os.foot[1] ? 2u : 0u);
}

unsigned ofm_pig_trial_legs(const ofm_trial *t, int *pelvis)
{
    int present[PIG_NMARKERS];
    pig_present_in_trial(t, present);
    return legs_of(present, 0, pelvis);
}

unsigned ofm_pig_c3d_legs(const ofm_c3d *c, int static_trial, int *pelvis)
{
    pig_src s;
    int present[PIG_NMARKERS];
    if (pelvis)
        *pelvis = 0;
    if (!c || src_c3d(&s, c, NULL, NULL) != OFM_OK)
        return 0;
    src_present(&s, present);
    return legs_of(present, static_trial, pelvis);
}

/* ---- whole-trial quantities ---------------------------------------------- */

/* Frames a pass over a trial reads at a time: its marker buffers (17 x 24
 * bytes a frame) and the static calibration's arguments stay small, so a
 * short command's heap stays within fewer pages. */
enum { PASS_BLOCK = 256 };

typedef struct pig_whole {
    pig_prog_acc prog;
    double iad_sum;              /* sum of |LASI - RASI| */
    size_t iad_n;
    double lasi[3], rasi[3];     /* sums over frames with both (static IAD) */
    double heel_toe[2];          /* sum of |HEE - TOE| per side */
    size_t nheel_toe[2];
} pig_whole;

/* The first pass: the pelvis markers of every frame, in order. A static
 * calibration (calib) needs only whether SACR is seen and the sums of LASI
 * and RASI: the progression frame, the frames' ASIS distances and the
 * heel-toe lengths (a walking trial's) are left at 0 there. */
static int first_pass(pig_src *s, pig_whole *w, int calib, ofm_error *err)
{
    memset(w, 0, sizeof *w);
    pig_prog_init(&w->prog, s->nframes);
    for (size_t f0 = 0; f0 < s->nframes; f0 += PASS_BLOCK) {
        size_t n = s->nframes - f0 < PASS_BLOCK ? s->nframes - f0 : PASS_BLOCK;
        const double *arr[PIG_NMARKERS];
        int rc = src_block_of(s, f0, n, PASS_MARKERS,
                              sizeof PASS_MARKERS / sizeof PASS_MARKERS[0], arr, err);
        if (rc)
            return rc;
        for (size_t i = 0; i < n; i++) {
            pig_frame_in in;
            frame_in(arr, i, &in);
            const double *la = in.m[PIG_LASI], *ra = in.m[PIG_RASI];
            if (calib) {
                const double *sa = in.m[PIG_SACR];
                if (sa && !v3_isnan(sa))
                    w->prog.any_sacr = 1; /* as pig_prog_add notes it */
            } else {
                pig_prog_add(&w->prog, f0 + i, &in);
            }
            if (la && ra && !v3_isnan(la) && !v3_isnan(ra)) {
                if (!calib)
                    w->iad_sum += v3_dist(la, ra);
                w->iad_n++;
                v3_add(w->lasi, w->lasi, la);
                v3_add(w->rasi, w->rasi, ra);
            }
            for (int sd = 0; sd < 2 && !calib; sd++) {
                const double *h = in.m[PIG_LEG(sd) + PIG_HEE], *t = in.m[PIG_LEG(sd) + PIG_TOE];
                if (h && t && !v3_isnan(h) && !v3_isnan(t)) {
                    w->heel_toe[sd] += v3_dist(h, t);
                    w->nheel_toe[sd]++;
                }
            }
        }
    }
    return OFM_OK;
}

/* InterAsisDistance as used: v's, else derived from the trial (a static:
 * the distance of the mean LASI and the mean RASI, Vicon's; a walking
 * trial: the mean of the frames' distances). 0 when it cannot be. */
static double inter_asis(const ofm_pig_values *v, const pig_whole *w, int static_trial)
{
    if (v->inter_asis > 0)
        return v->inter_asis;
    if (!w->iad_n)
        return 0;
    if (static_trial) {
        double a[3], b[3];
        v3_scale(a, w->lasi, 1.0 / (double)w->iad_n);
        v3_scale(b, w->rasi, 1.0 / (double)w->iad_n);
        return v3_dist(a, b);
    }
    return w->iad_sum / (double)w->iad_n;
}

/* ---- the stream ------------------------------------------------------------ */

struct ofm_pig_stream {
    pig_src src;
    double rate;
    long first_frame;
    int static_trial;
    ofm_pig_values v;
    pig_params pp;
    pig_outset os;
    geom_frame lab;
    char prog[48];
    pig_block blk;
    double *scratch;     /* pig_outputs_fill's, for scratch_cap frames */
    size_t scratch_cap;
    /* 1 while blk holds every frame of the trial (pig_stream_whole, for
     * the kinetics): the blocks are then served from it, not computed a
     * second time (each frame is computed from its own markers alone, so
     * the values are the same) */
    int whole;
    ofm_outputs *out;
    /* the outputs of block [next_f0, next_f0 + next->nframes), declared
     * ahead by ofm_pig_stream_reserve, or NULL */
    ofm_outputs *next;
    size_t next_f0;
};

void ofm_pig_stream_close(ofm_pig_stream *st)
{
    if (!st)
        return;
    src_free(&st->src);
    pig_block_free(&st->blk);
    free(st->scratch);
    ofm_outputs_free(st->out);
    ofm_outputs_free(st->next);
    free(st);
}

/* The segments of frames [f0, f0 + n) into st->blk; arr receives the
 * block's markers. */
static int compute(ofm_pig_stream *st, size_t f0, size_t n,
                   const double *arr[PIG_NMARKERS], ofm_error *err)
{
    st->whole = 0;
    int rc = src_block(&st->src, f0, n, arr, err);
    if (rc)
        return rc;
    if (n > st->blk.cap || !st->blk.pelvis) {
        pig_block_free(&st->blk);
        if (pig_block_init(&st->blk, n) != 0)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    st->blk.n = n;
    for (size_t i0 = 0; i0 < n; i0 += PIG_FRAMES_AT_ONCE) {
        size_t m = n - i0 < PIG_FRAMES_AT_ONCE ? n - i0 : PIG_FRAMES_AT_ONCE;
        pig_frame_out f[PIG_FRAMES_AT_ONCE];
        frames_of(&st->pp, arr, i0, m, st->static_trial, f);
        for (size_t i = 0; i < m; i++)
            pig_block_put(&st->blk, i0 + i, &f[i]);
    }
    return OFM_OK;
}

/* Frames [f0, f0 + n) of the whole trial's block w as a block of their
 * own (pointers into w, nothing copied): *v. */
static const pig_block *block_view(const pig_block *w, size_t f0, size_t n, pig_block *v)
{
    *v = *w;
    v->n = v->cap = n;
    v->pelvis = w->pelvis + f0;
    for (int s = 0; s < 2; s++) {
        v->femur[s] = w->femur[s] + f0;
        v->tib_dist[s] = w->tib_dist[s] + f0;
        v->tib_prox[s] = w->tib_prox[s] + f0;
        v->foot_unc[s] = w->foot_unc[s] + f0;
        v->foot[s] = w->foot[s] + f0;
        v->hjc[s] = w->hjc[s] + 3 * f0;
        v->kjc[s] = w->kjc[s] + 3 * f0;
        v->ajc[s] = w->ajc[s] + 3 * f0;
    }
    return v;
}

/* The foot bone's length, constant over a trial as Vicon's: the mean
 * |HEE - TOE| of the trial less the marker radius (NaN without a heel). */
static void foot_lengths(pig_outset *os, const pig_whole *w, double radius)
{
    for (int s = 0; s < 2; s++)
        os->foot_len[s] = w->nheel_toe[s]
                              ? w->heel_toe[s] / (double)w->nheel_toe[s] - radius
                              : NAN;
}

static int stream_open(pig_src *src, double rate, long first_frame,
                       const ofm_pig_values *v, int static_trial,
                       ofm_pig_stream **out, ofm_error *err)
{
    *out = NULL;
    ofm_pig_stream *st = calloc(1, sizeof *st);
    if (!st) {
        src_free(src);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    st->src = *src;
    st->rate = rate;
    st->first_frame = first_frame;
    st->static_trial = static_trial;
    st->v = *v;
    pig_whole w;
    int rc = first_pass(&st->src, &w, 0, err);
    if (rc) {
        ofm_pig_stream_close(st);
        return rc;
    }
    const char *how = NULL;
    int have_lab = pig_progression(&w.prog, &st->lab, &how) == 0;
    if (have_lab)
        snprintf(st->prog, sizeof st->prog, "%s, lab x = %c%c", how,
                 st->lab.ax[0][0] + st->lab.ax[0][1] > 0 ? '+' : '-',
                 st->lab.ax[0][0] != 0 ? 'X' : 'Y');
    int present[PIG_NMARKERS];
    src_present(&st->src, present);
    double iad = inter_asis(v, &w, static_trial);
    pig_params_make(&st->pp, v, iad, pig_prog_use_sacr(&w.prog));
    if (pig_outset_make(&st->os, present, have_lab, static_trial) != 0) {
        ofm_pig_stream_close(st);
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: the trial lacks the pelvis markers "
                             "(LASI, RASI and SACR or LPSI and RPSI)");
    }
    if (!(iad > 0)) {
        ofm_pig_stream_close(st);
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: InterAsisDistance is 0 and LASI and "
                             "RASI are never both visible to measure it");
    }
    /* a leg without its values gives no outputs */
    for (int s = 0; s < 2; s++)
        if (!v->side_values[s])
            st->os.leg[s] = st->os.tibia[s] = st->os.foot[s] = 0;
    foot_lengths(&st->os, &w, st->pp.radius);
    *out = st;
    return OFM_OK;
}

int ofm_pig_stream_open_c3d(const ofm_c3d *c, const char *source,
                            const ofm_pig_values *v, int static_trial,
                            ofm_pig_stream **out, ofm_error *err)
{
    pig_src src;
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_stream_open_c3d: no output");
    *out = NULL;
    if (!c || !v)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_stream_open_c3d: no file");
    int rc = src_c3d(&src, c, source, err);
    if (rc == OFM_OK)
        rc = ofm_c3d_check_z_up(c, source, err); /* the lab's Z up */
    if (rc)
        return rc;
    return stream_open(&src, c->point_rate, c->first_frame, v, static_trial, out, err);
}

/* Room in st->scratch for a block of n frames. */
static int scratch_reserve(ofm_pig_stream *st, size_t n, ofm_error *err)
{
    if (st->scratch && n <= st->scratch_cap)
        return OFM_OK;
    free(st->scratch);
    st->scratch_cap = 0;
    if (!(st->scratch = malloc(PIG_OUTPUTS_SCRATCH(n) * sizeof *st->scratch)))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    st->scratch_cap = n;
    return OFM_OK;
}

/* Block [f0, f0 + n)'s outputs with PiG's channels declared (all NaN)
 * into *out (NULL on an error). */
static int new_outputs(ofm_pig_stream *st, size_t f0, size_t n, ofm_outputs **out,
                       ofm_error *err)
{
    ofm_outputs *o = ofm_outputs_new(n, st->rate, st->first_frame + (long)f0, OFM_V1_0);
    *out = NULL;
    if (!o)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    int rc = pig_outputs_declare(&st->os, o, err);
    if (rc) {
        ofm_outputs_free(o);
        return rc;
    }
    *out = o;
    return OFM_OK;
}

int ofm_pig_stream_reserve(ofm_pig_stream *st, size_t f0, size_t n, ofm_error *err)
{
    if (!st || f0 > st->src.nframes || n > st->src.nframes - f0)
        return ofm_error_set(err, OFM_EUSAGE,
                             "Plug-in Gait: frames %zu..%zu are not in the trial",
                             f0, f0 + n);
    int rc;
    if (!st->whole) { /* compute()'s markers and segments */
        if ((rc = src_reserve(&st->src, n, err)))
            return rc;
        if (n > st->blk.cap || !st->blk.pelvis) {
            pig_block_free(&st->blk);
            if (pig_block_init(&st->blk, n) != 0)
                return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        }
    }
    if ((rc = scratch_reserve(st, n, err)))
        return rc;
    ofm_outputs_free(st->next);
    st->next_f0 = f0;
    return new_outputs(st, f0, n, &st->next, err);
}

const ofm_outputs *ofm_pig_stream_reserved(const ofm_pig_stream *st)
{
    return st ? st->next : NULL;
}

int ofm_pig_stream_block(ofm_pig_stream *st, size_t f0, size_t n,
                         const ofm_outputs **block, ofm_error *err)
{
    if (!block)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_stream_block: no output");
    *block = NULL;
    if (!st || f0 > st->src.nframes || n > st->src.nframes - f0)
        return ofm_error_set(err, OFM_EUSAGE,
                             "Plug-in Gait: frames %zu..%zu are not in the trial",
                             f0, f0 + n);
    const double *arr[PIG_NMARKERS];
    pig_block view;
    const pig_block *b = &st->blk;
    int rc = OFM_OK;
    if (st->whole)
        b = block_view(&st->blk, f0, n, &view);
    else if ((rc = compute(st, f0, n, arr, err)))
        return rc;
    ofm_outputs_free(st->out);
    if (st->next && st->next_f0 == f0 && st->next->nframes == n) {
        st->out = st->next; /* declared by ofm_pig_stream_reserve */
        st->next = NULL;
    } else if ((rc = new_outputs(st, f0, n, &st->out, err))) {
        return rc;
    }
    if ((rc = scratch_reserve(st, n, err)))
        return rc;
    pig_outputs_fill(&st->os, &st->pp, &st->lab, b, st->out, st->scratch);
    *block = st->out;
    return OFM_OK;
}

int pig_stream_whole(ofm_pig_stream *st, const pig_block **blk, geom_frame *lab,
                     double foot_len[2], int legs[2], ofm_error *err)
{
    const double *arr[PIG_NMARKERS];
    if (!st || st->static_trial)
        return ofm_error_set(err, OFM_EUSAGE, "Plug-in Gait: no walking trial");
    int rc = compute(st, 0, st->src.nframes, arr, err);
    if (rc)
        return rc;
    st->whole = 1;
    *blk = &st->blk;
    *lab = st->lab;
    for (int s = 0; s < 2; s++) {
        foot_len[s] = st->os.foot_len[s];
        legs[s] = st->os.leg[s] && st->os.tibia[s] && st->os.foot[s];
    }
    return OFM_OK;
}

const char *ofm_pig_stream_progression(const ofm_pig_stream *st)
{
    return st ? st->prog : "";
}

int ofm_pig_process(const ofm_trial *t, const ofm_pig_values *v, int static_trial,
                    ofm_outputs **out, ofm_error *err)
{
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_process: no output");
    *out = NULL;
    if (!t || !v)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_process: no trial");
    if (t->nframes == 0)
        return ofm_error_set(err, OFM_EMODEL, "Plug-in Gait: the trial has no frames");
    pig_src src;
    src_trial(&src, t);
    ofm_pig_stream *st = NULL;
    const ofm_outputs *o = NULL;
    int rc = ofm_trial_check_z_up(t, err); /* the lab's Z up */
    if (rc == OFM_OK)
        rc = stream_open(&src, t->rate, t->first_frame, v, static_trial, &st, err);
    if (rc == OFM_OK)
        rc = ofm_pig_stream_block(st, 0, t->nframes, &o, err);
    if (rc == OFM_OK) {
        *out = st->out;
        st->out = NULL;
    }
    ofm_pig_stream_close(st);
    return rc;
}

/* ---- static calibration ---------------------------------------------------- */

/* The static offsets' arcus tangent arguments from frame f's feet, each
 * side's appended to its rows of arg (calibrate's layout; m[s] so far):
 * the corrected foot's z in the uncorrected foot, alpha = atan(py /
 * sqrt(px^2 + pz^2)), beta = atan(-px / pz). */
static void offset_args(const pig_frame_out *f, const pig_outset *os, const ofm_pig_values *v,
                        double *arg, size_t m[2])
{
    for (int s = 0; s < 2; s++) {
        if (!os->foot[s] || !v->side_values[s] || isnan(f->foot[s].ax[0][0]) ||
            isnan(f->foot_unc[s].ax[0][0]))
            continue;
        const double *zc = f->foot[s].ax[2];
        double px = v3_dot(zc, f->foot_unc[s].ax[0]);
        double py = v3_dot(zc, f->foot_unc[s].ax[1]);
        double pz = v3_dot(zc, f->foot_unc[s].ax[2]);
        double *a = arg + (s * 4) * PASS_BLOCK;
        a[m[s]] = py;
        a[PASS_BLOCK + m[s]] = sqrt(px * px + pz * pz);
        a[2 * PASS_BLOCK + m[s]] = pz >= 0 ? -px : px;
        a[3 * PASS_BLOCK + m[s]] = pz >= 0 ? pz : -pz;
        m[s]++;
    }
}

/* arg: room for 8 x PASS_BLOCK doubles, or NULL (allocated here). */
static int calibrate(pig_src *src, const ofm_pig_values *v, ofm_pig_calib *out,
                     double *arg, ofm_error *err)
{
    size_t nframes = src->nframes;
    out->v = *v;
    pig_whole w;
    int rc = first_pass(src, &w, 1, err);
    if (rc)
        return rc;
    int present[PIG_NMARKERS];
    pig_outset os;
    src_present(src, present);
    if (pig_outset_make(&os, present, 1, 1) != 0)
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: the static trial lacks the pelvis "
                             "markers (LASI, RASI and SACR or LPSI and RPSI)");
    double iad = inter_asis(v, &w, 1);
    if (!(iad > 0))
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: InterAsisDistance is 0 and LASI and "
                             "RASI are never both visible in the static trial");
    out->inter_asis_derived = !(v->inter_asis > 0);
    out->v.inter_asis = iad;
    for (int s = 0; s < 2; s++) {
        out->asis_troc_derived[s] = v->asis_troc[s] == 0;
        out->v.asis_troc[s] = pig_asis_troc(v, s);
    }
    pig_params pp;
    pig_params_make(&pp, v, iad, pig_prog_use_sacr(&w.prog));
    double alpha[2] = {0, 0}, beta[2] = {0, 0};
    size_t cnt[2] = {0, 0};
    /* per side and frame of a block: the two arcus tangents' arguments
     * (alpha: y, x; beta: y, x), taken a block at a time (dm_atan2_n) */
    double *own = NULL;
    if (!arg && !(arg = own = malloc(8 * PASS_BLOCK * sizeof *arg)))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t f0 = 0; f0 < nframes; f0 += PASS_BLOCK) {
        size_t n = nframes - f0 < PASS_BLOCK ? nframes - f0 : PASS_BLOCK, m[2] = {0, 0};
        const double *arr[PIG_NMARKERS];
        if ((rc = src_block(src, f0, n, arr, err))) {
            free(own);
            return rc;
        }
        pig_frame_out fs[PIG_FRAMES_AT_ONCE];
        for (size_t i0 = 0; i0 < n; i0 += PIG_FRAMES_AT_ONCE) {
            size_t g = n - i0 < PIG_FRAMES_AT_ONCE ? n - i0 : PIG_FRAMES_AT_ONCE;
            frames_of(&pp, arr, i0, g, 2, fs);
            for (size_t k = 0; k < g; k++) /* in frame order */
                offset_args(&fs[k], &os, v, arg, m);
        }
        for (int s = 0; s < 2; s++) {
            double *a = arg + (s * 4) * PASS_BLOCK;
            dm_atan2_n(a, a, a + PASS_BLOCK, m[s]);
            dm_atan2_n(a + 2 * PASS_BLOCK, a + 2 * PASS_BLOCK, a + 3 * PASS_BLOCK, m[s]);
            for (size_t i = 0; i < m[s]; i++) { /* in frame order */
                alpha[s] += a[i];
                beta[s] += a[2 * PASS_BLOCK + i];
            }
            cnt[s] += m[s];
        }
    }
    free(own);
    for (int s = 0; s < 2; s++) {
        if (!cnt[s])
            continue;
        out->side_present[s] = 1;
        out->v.static_plantflex[s] = beta[s] / (double)cnt[s];
        double a = alpha[s] / (double)cnt[s];
        out->v.static_rotoff[s] = s == 0 ? a : -a;
        if (cnt[s] > out->nframes)
            out->nframes = cnt[s];
    }
    if (!out->side_present[0] && !out->side_present[1])
        return ofm_error_set(err, OFM_EMODEL,
                             "Plug-in Gait: no frame of the static trial gives a "
                             "foot (the pelvis, THI, KNE, TIB, ANK, HEE and TOE "
                             "of one leg, and its LegLength, KneeWidth and "
                             "AnkleWidth)");
    return OFM_OK;
}

int ofm_pig_calibrate(const ofm_trial *stat, const ofm_pig_values *v,
                      ofm_pig_calib *out, ofm_error *err)
{
    memset(out, 0, sizeof *out);
    if (!stat || !v)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_calibrate: no trial");
    if (stat->nframes == 0)
        return ofm_error_set(err, OFM_EMODEL, "Plug-in Gait: the static trial has no frames");
    pig_src src;
    src_trial(&src, stat);
    int rc = ofm_trial_check_z_up(stat, err); /* the lab's Z up */
    return rc ? rc : calibrate(&src, v, out, NULL, err);
}

int ofm_pig_calibrate_c3d(const ofm_c3d *c, const char *source,
                          const ofm_pig_values *v, ofm_pig_calib *out,
                          ofm_error *err)
{
    memset(out, 0, sizeof *out);
    if (!v)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_calibrate: no trial");
    ofm_pig_cal_work *w = NULL;
    int rc = ofm_pig_cal_prepare(c, source, &w, err);
    if (rc == OFM_OK)
        rc = ofm_pig_cal_run(w, v, out, err);
    ofm_pig_cal_free(w);
    return rc;
}

struct ofm_pig_cal_work {
    pig_src src;
    double *arg; /* calibrate()'s arcus tangent arguments */
};

int ofm_pig_cal_prepare(const ofm_c3d *c, const char *source, ofm_pig_cal_work **out,
                        ofm_error *err)
{
    *out = NULL;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_calibrate: no trial");
    if (c->nframes == 0)
        return ofm_error_set(err, OFM_EMODEL, "Plug-in Gait: the static trial has no frames");
    ofm_pig_cal_work *w = calloc(1, sizeof *w);
    if (!w)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    int rc = src_c3d(&w->src, c, source, err);
    if (rc == OFM_OK)
        rc = ofm_c3d_check_z_up(c, source, err); /* the lab's Z up */
    if (rc == OFM_OK)
        rc = src_copy(&w->src, err);
    if (rc == OFM_OK)
        rc = src_reserve(&w->src, c->nframes < PASS_BLOCK ? c->nframes : PASS_BLOCK, err);
    if (rc == OFM_OK && !(w->arg = malloc(8 * PASS_BLOCK * sizeof *w->arg)))
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    if (rc != OFM_OK) {
        ofm_pig_cal_free(w);
        return rc;
    }
    *out = w;
    return OFM_OK;
}

int ofm_pig_cal_run(ofm_pig_cal_work *w, const ofm_pig_values *v, ofm_pig_calib *out,
                    ofm_error *err)
{
    memset(out, 0, sizeof *out);
    if (!w || !v)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_calibrate: no trial");
    return calibrate(&w->src, v, out, w->arg, err);
}

void ofm_pig_cal_free(ofm_pig_cal_work *w)
{
    if (!w)
        return;
    src_free(&w->src);
    free(w->arg);
    free(w);
}

int ofm_pig_trial_from_c3d(const ofm_c3d *c, const char *source, ofm_trial **out,
                           ofm_error *err)
{
    *out = NULL;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_pig_trial_from_c3d: no file");
    pig_src src;
    const double *arr[PIG_NMARKERS];
    int rc = src_c3d(&src, c, source, err);
    if (rc == OFM_OK)
        rc = ofm_c3d_check_z_up(c, source, err); /* the lab's Z up */
    if (rc == OFM_OK)
        rc = src_block(&src, 0, c->nframes, arr, err);
    ofm_trial *t = rc == OFM_OK ? ofm_trial_new(c->nframes, c->point_rate, c->first_frame)
                                : NULL;
    if (rc == OFM_OK && !t)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (int k = 0; rc == OFM_OK && k < PIG_NMARKERS; k++) {
        if (!arr[k])
            continue;
        double *m = ofm_trial_add_marker(t, pig_marker_name(k), err);
        if (!m)
            rc = err && err->code ? err->code : OFM_ENOMEM;
        else
            memcpy(m, arr[k], c->nframes * 3 * sizeof *m);
    }
    src_free(&src);
    if (rc != OFM_OK) {
        ofm_trial_free(t);
        return rc;
    }
    *out = t;
    return OFM_OK;
}
