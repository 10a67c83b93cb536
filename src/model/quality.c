/*
 * quality.c — the data-quality record of a walking trial (ofm/quality.h)
 * and how the model fills it (model/quality_priv.h).
 */
#include "model/quality_priv.h"
#include "util/select.h"
#include "util/text.h"

#include "geom/geom.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GROUP "OFM_QUALITY"
#define MAX_C3D_ENTRIES 255 /* one C3D dimension */

/* The REPLACE4 clusters (segments.c), heel as the raw marker. */
static const char *const clusters[3][4] = {
    {"ANK", "HFB", "TUB", "SHN"},
    {"HEE", "LCA", "STL", "CPG"},
    {"P1M", "D5M", "TOE", "P5M"},
};
static const int pairs[6][2] = {{0, 1}, {0, 2}, {0, 3},
                                {1, 2}, {1, 3}, {2, 3}};
/* the three pairs each marker is in (indices into pairs) */
static const int pairs_of[4][3] = {{0, 1, 2}, {0, 3, 4}, {1, 3, 5}, {2, 4, 5}};

static const char *kind_name(ofm_quality_kind k)
{
    switch (k) {
    case OFM_QUALITY_INVALID: return "INVALID";
    case OFM_QUALITY_OUTLIER: return "OUTLIER";
    case OFM_QUALITY_REPLACE4: return "REPLACE4";
    case OFM_QUALITY_GAPFILL: return "GAPFILL";
    case OFM_QUALITY_UNFILLED: return "UNFILLED";
    }
    return "?";
}

static int kind_of(const char *s)
{
    for (int k = OFM_QUALITY_INVALID; k <= OFM_QUALITY_UNFILLED; k++)
        if (strcmp(s, kind_name((ofm_quality_kind)k)) == 0)
            return k;
    return 0;
}

/* ---- the record -------------------------------------------------------- */

ofm_quality *ofm_quality_new(size_t nframes, long first_frame)
{
    ofm_quality *q = calloc(1, sizeof *q);
    if (!q)
        return NULL;
    q->nframes = nframes;
    q->first_frame = first_frame;
    q->outlier_mm = OFM_QUALITY_OUTLIER_MM;
    q->outlier_tibia_mm = OFM_QUALITY_OUTLIER_TIBIA_MM;
    return q;
}

void ofm_quality_free(ofm_quality *q)
{
    if (!q)
        return;
    for (size_t i = 0; i < q->nentries; i++)
        free(q->entries[i].ranges);
    free(q->entries);
    free(q);
}

/* Arrays grow by doubling at powers of two: no capacity field needed. */
static int grow(void **a, size_t n, size_t size)
{
    if (n && (n & (n - 1)))
        return 0; /* room left */
    void *b = realloc(*a, (n ? 2 * n : 1) * size);
    if (!b)
        return -1;
    *a = b;
    return 0;
}

const ofm_quality_entry *ofm_quality_find(const ofm_quality *q,
                                          const char *name,
                                          ofm_quality_kind kind)
{
    for (size_t i = 0; q && name && i < q->nentries; i++)
        if (q->entries[i].kind == kind && strcmp(q->entries[i].name, name) == 0)
            return &q->entries[i];
    return NULL;
}

/* A new entry at the end (the caller knows there is none of that name). */
static ofm_quality_entry *entry_append(ofm_quality *q, const char *name,
                                       ofm_quality_kind kind, ofm_error *err)
{
    ofm_quality_entry *e;
    if (grow((void **)&q->entries, q->nentries, sizeof *q->entries)) {
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
        return NULL;
    }
    e = &q->entries[q->nentries++];
    memset(e, 0, sizeof *e);
    /* what snprintf("%s") stores (cut to fit), without its cost: about a
     * hundred entries a trial */
    size_t len = strlen(name);
    if (len >= sizeof e->name)
        len = sizeof e->name - 1;
    memcpy(e->name, name, len);
    e->kind = kind;
    return e;
}

ofm_quality_entry *ofm_quality_entry_get(ofm_quality *q, const char *name,
                                         ofm_quality_kind kind, ofm_error *err)
{
    ofm_quality_entry *e = (ofm_quality_entry *)ofm_quality_find(q, name, kind);
    return e ? e : entry_append(q, name, kind, err);
}

int ofm_quality_mark(ofm_quality_entry *e, long frame, ofm_error *err)
{
    e->nframes++;
    if (e->nranges && e->ranges[e->nranges - 1].last + 1 == frame) {
        e->ranges[e->nranges - 1].last = frame;
        return OFM_OK;
    }
    if (grow((void **)&e->ranges, e->nranges, sizeof *e->ranges))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    e->ranges[e->nranges].first = frame;
    e->ranges[e->nranges].last = frame;
    e->nranges++;
    return OFM_OK;
}

int ofm_quality_count_block(ofm_quality *q, const ofm_outputs *o,
                            ofm_error *err)
{
    for (size_t ch = 0; ch < o->nchannels; ch++) {
        /* the channels come first and in output order */
        ofm_quality_entry *e = ch < q->nentries ? &q->entries[ch] : NULL;
        if (!e || strcmp(e->name, o->channels[ch].name) != 0) {
            if (q->nentries != ch)
                return ofm_error_set(err, OFM_EUSAGE,
                                     "quality: blocks with other channels");
            /* entries 0 .. ch - 1 are the other channels, whose names
             * differ from this one's: no search */
            e = entry_append(q, o->channels[ch].name, OFM_QUALITY_INVALID, err);
            if (!e)
                return OFM_ENOMEM;
        }
    }
    /* a channel at a time over a chunk of frames (each channel's samples
     * in order), the frames with any valid channel noted on the way */
    enum { CHUNK = 256 };
    unsigned char any[CHUNK];
    for (size_t i0 = 0; i0 < o->nframes; i0 += CHUNK) {
        size_t m = o->nframes - i0 < CHUNK ? o->nframes - i0 : CHUNK;
        memset(any, 0, m);
        for (size_t ch = 0; ch < o->nchannels; ch++) {
            const double *x = o->channels[ch].xyz + 3 * i0;
            for (size_t i = 0; i < m; i++, x += 3) {
                /* v - v is 0 for a finite v, NaN otherwise: all three at once */
                if ((x[0] - x[0]) + (x[1] - x[1]) + (x[2] - x[2]) == 0.0)
                    any[i] = 1;
                else if (ofm_quality_mark(&q->entries[ch],
                                          o->first_frame + (long)(i0 + i), err))
                    return OFM_ENOMEM;
            }
        }
        for (size_t i = 0; i < m; i++)
            q->valid_frames += any[i];
    }
    return OFM_OK;
}

int ofm_quality_append(ofm_quality *q, ofm_quality *from, ofm_error *err)
{
    if (!from)
        return OFM_OK;
    for (size_t i = 0; i < from->nentries; i++) {
        if (grow((void **)&q->entries, q->nentries, sizeof *q->entries)) {
            ofm_quality_free(from);
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        }
        q->entries[q->nentries++] = from->entries[i];
        from->entries[i].ranges = NULL; /* q's now */
    }
    ofm_quality_free(from);
    return OFM_OK;
}

/* ---- text -------------------------------------------------------------- */

size_t ofm_quality_ranges_text(const ofm_quality_entry *e, size_t max_ranges,
                               char *buf, size_t size)
{
    size_t len = 0;
    char one[64];
    if (size)
        buf[0] = '\0';
    for (size_t r = 0; e && r < e->nranges; r++) {
        const ofm_frame_range *g = &e->ranges[r];
        int n;
        if (r == max_ranges)
            n = snprintf(one, sizeof one, "%s...", r ? ", " : "");
        else if (g->first == g->last)
            n = snprintf(one, sizeof one, "%s%ld", r ? ", " : "", g->first);
        else
            n = snprintf(one, sizeof one, "%s%ld-%ld", r ? ", " : "",
                         g->first, g->last);
        if (n < 0)
            break;
        if (len + (size_t)n < size)
            memcpy(buf + len, one, (size_t)n + 1);
        else if (len < size)
            buf[len] = '\0'; /* a part would be cut: stop at the last whole */
        len += (size_t)n;
        if (r == max_ranges)
            break;
    }
    return len;
}

size_t ofm_quality_warning(const ofm_quality *q, size_t i, int replace4,
                           char *buf, size_t size)
{
    if (size)
        buf[0] = '\0';
    if (!q || i >= q->nentries || !size)
        return 0;
    const ofm_quality_entry *e = &q->entries[i];
    char frames[160];
    ofm_quality_ranges_text(e, 8, frames, sizeof frames);
    int n = 0;
    if (e->kind == OFM_QUALITY_OUTLIER && e->nframes) {
        const char *seg = "";
        double bound = q->outlier_mm;
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 4; k++)
                if (strcmp(e->name + 1, clusters[c][k]) == 0) {
                    seg = c == 0 ? "tibia" : c == 1 ? "hindfoot" : "forefoot";
                    if (c == 0)
                        bound = q->outlier_tibia_mm;
                }
        n = snprintf(buf, size,
                     "marker %s departs from its %s cluster mates by more "
                     "than %.0f mm (up to %.0f mm) in %zu of %zu frames: "
                     "%s%s",
                     e->name, seg, bound, e->worst, e->nframes,
                     q->nframes, frames,
                     replace4 ? "; REPLACE4 averages the cluster's shape "
                                "over the trial, so this changes the "
                                "segment's angles in every frame (as in "
                                "Vicon)"
                              : "");
    } else if (e->kind == OFM_QUALITY_UNFILLED && e->nframes) {
        n = snprintf(buf, size,
                     "marker %s: gap filling left %zu frames missing (%s): "
                     "%s",
                     e->name, e->nframes, frames, e->detail);
    } else if (e->kind == OFM_QUALITY_INVALID && e->nframes == q->nframes &&
               q->nframes) {
        n = snprintf(buf, size, "output %s is invalid in every frame",
                     e->name);
    }
    return n > 0 ? (size_t)n : 0;
}

/* ---- the outlier test -------------------------------------------------- */

int ofm_qpairs_init(ofm_qpairs *qp, size_t nframes, long first_frame,
                    ofm_error *err)
{
    memset(qp, 0, sizeof *qp);
    qp->nframes = nframes;
    qp->first_frame = first_frame;
    for (int s = 0; s < 2; s++)
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 6; k++)
                if (!(qp->d[s][c][k] =
                          malloc((nframes ? nframes : 1) * sizeof(float)))) {
                    ofm_qpairs_free(qp);
                    return ofm_error_set(err, OFM_ENOMEM, "out of memory");
                }
    return OFM_OK;
}

void ofm_qpairs_free(ofm_qpairs *qp)
{
    for (int s = 0; s < 2; s++)
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 6; k++) {
                free(qp->d[s][c][k]);
                qp->d[s][c][k] = NULL;
            }
}

/* The raw heel: HE1 when an earlier run of the model left one (as
 * segments.c's HE0 is taken), else HEE. */
static const double *raw_marker(const ofm_pts *p, int side, const char *name)
{
    if (strcmp(name, "HEE") == 0) {
        const double *h = ofm_pts_side(p, side, "HE1");
        if (h)
            return h;
    }
    return ofm_pts_side(p, side, name);
}

void ofm_qpairs_add(ofm_qpairs *qp, const ofm_pts *p)
{
    size_t n = p->nframes;
    if (qp->used + n > qp->nframes)
        n = qp->nframes - qp->used;
    for (int s = 0; s < 2; s++)
        for (int c = 0; c < 3; c++) {
            const double *m[4];
            for (int k = 0; k < 4; k++)
                m[k] = raw_marker(p, s, clusters[c][k]);
            for (int k = 0; k < 6; k++) {
                const double *a = m[pairs[k][0]], *b = m[pairs[k][1]];
                float *d = qp->d[s][c][k] + qp->used;
                for (size_t i = 0; i < n; i++) {
                    double v = a && b ? v3_dist(a + 3 * i, b + 3 * i) : NAN;
                    d[i] = isfinite(v) ? (float)v : NAN;
                }
            }
        }
    qp->used += n;
}

static double median(const float *d, size_t n, float *tmp)
{
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (!isnan(d[i]))
            tmp[m++] = d[i];
    return m ? ofm_median_nonneg_f(tmp, m) : NAN; /* distances: never -0 */
}

/* For each frame, bit k of seen[i]: pair k's distance and median exist;
 * of off[i]: and the distance is more than bound from the median. */
static void pair_flags(float *const d[6], const double med[6], double bound,
                       size_t n, unsigned char *seen, unsigned char *off)
{
    memset(seen, 0, n);
    memset(off, 0, n);
    for (int k = 0; k < 6; k++) {
        if (isnan(med[k]))
            continue;
        const float *v = d[k];
        const double mk = med[k];
        const unsigned char bit = (unsigned char)(1u << k);
        for (size_t i = 0; i < n; i++) { /* a pair per pass: vectorised */
            unsigned char sb = v[i] == v[i] ? bit : 0; /* not NaN */
            seen[i] |= sb;
            off[i] |= fabs(v[i] - mk) > bound ? sb : 0;
        }
    }
}

/* A marker is an outlier in a frame when at least two of its three pairs
 * are seen and every pair seen is off; the entry's worst is the largest,
 * over its frames, of the least departure of its pairs there. */
static int mark_outliers(ofm_qpairs *qp, ofm_quality *q, int s, int c,
                         const double med[6], const unsigned char *seen,
                         const unsigned char *off, ofm_error *err)
{
    size_t n = qp->used;
    for (int m = 0; m < 4; m++) {
        unsigned pm = 0;
        for (int j = 0; j < 3; j++)
            pm |= 1u << pairs_of[m][j];
        ofm_quality_entry *e = NULL;
        for (size_t i = 0; i < n; i++) {
            unsigned sm = seen[i] & pm;
            if ((off[i] & pm) != sm || (sm & (sm - 1)) == 0)
                continue; /* a pair seen but not off, or under two seen */
            double least = INFINITY;
            for (int j = 0; j < 3; j++) {
                int k = pairs_of[m][j];
                if (!(sm >> k & 1))
                    continue;
                double dep = fabs(qp->d[s][c][k][i] - med[k]);
                if (dep < least)
                    least = dep;
            }
            if (!e) {
                char name[40];
                snprintf(name, sizeof name, "%c%s", s ? 'R' : 'L',
                         clusters[c][m]);
                if (!(e = ofm_quality_entry_get(q, name, OFM_QUALITY_OUTLIER,
                                                err)))
                    return OFM_ENOMEM;
            }
            if (least > e->worst)
                e->worst = least;
            if (ofm_quality_mark(e, qp->first_frame + (long)i, err))
                return OFM_ENOMEM;
        }
    }
    return OFM_OK;
}

int ofm_qpairs_finish(ofm_qpairs *qp, ofm_quality *q, ofm_error *err)
{
    size_t n = qp->used;
    float *tmp = malloc((n ? n : 1) * sizeof *tmp);
    unsigned char *flags = malloc(2 * n + 1);
    if (!tmp || !flags) {
        free(tmp);
        free(flags);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    int rc = OFM_OK;
    for (int s = 0; s < 2 && rc == OFM_OK; s++)
        for (int c = 0; c < 3 && rc == OFM_OK; c++) {
            double med[6];
            double bound = c == 0 ? q->outlier_tibia_mm : q->outlier_mm;
            for (int k = 0; k < 6; k++)
                med[k] = median(qp->d[s][c][k], n, tmp);
            pair_flags(qp->d[s][c], med, bound, n, flags, flags + n);
            rc = mark_outliers(qp, q, s, c, med, flags, flags + n, err);
        }
    free(tmp);
    free(flags);
    return rc;
}

/* ---- rebuilt and filled samples ----------------------------------------- */

unsigned char *ofm_qmask_replace4(const ofm_pts *p, int side)
{
    size_t n = p->nframes;
    unsigned char *mask = malloc(12 * n + 1);
    if (!mask)
        return NULL;
    for (int c = 0; c < 3; c++)
        for (int k = 0; k < 4; k++) {
            const double *x = raw_marker(p, side, clusters[c][k]);
            unsigned char *m = mask + (size_t)(c * 4 + k) * n;
            for (size_t i = 0; i < n; i++)
                m[i] = !x || v3_isnan(x + 3 * i);
        }
    return mask;
}

int ofm_qmask_replace4_done(ofm_quality *q, const unsigned char *mask,
                            const ofm_pts *p, int side, long frame0,
                            ofm_error *err)
{
    size_t n = p->nframes;
    for (int c = 0; c < 3; c++)
        for (int k = 0; k < 4; k++) {
            /* REPLACE4 works on HE0, the heel's working copy */
            const char *now = c == 1 && k == 0 ? "HE0" : clusters[c][k];
            const double *x = ofm_pts_side(p, side, now);
            const unsigned char *m = mask + (size_t)(c * 4 + k) * n;
            ofm_quality_entry *e = NULL;
            for (size_t i = 0; x && i < n; i++) {
                if (!m[i] || v3_isnan(x + 3 * i))
                    continue;
                if (!e) {
                    char name[40];
                    snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L',
                             clusters[c][k]);
                    if (!(e = ofm_quality_entry_get(q, name,
                                                    OFM_QUALITY_REPLACE4, err)))
                        return OFM_ENOMEM;
                }
                if (ofm_quality_mark(e, frame0 + (long)i, err))
                    return OFM_ENOMEM;
            }
        }
    return OFM_OK;
}

unsigned char *ofm_qmask_trial(const ofm_trial *t)
{
    size_t n = t->nframes * t->nmarkers;
    unsigned char *mask = malloc(n + 1);
    if (!mask)
        return NULL;
    for (size_t j = 0; j < n; j++)
        mask[j] = v3_isnan(t->xyz + 3 * j);
    return mask;
}

int ofm_qmask_trial_done(ofm_quality *q, const unsigned char *mask,
                         const ofm_trial *t, ofm_error *err)
{
    for (size_t m = 0; m < t->nmarkers; m++) {
        ofm_quality_entry *e = NULL;
        for (size_t i = 0; i < t->nframes; i++) {
            size_t j = m * t->nframes + i;
            if (!mask[j] || v3_isnan(t->xyz + 3 * j))
                continue;
            if (!e && !(e = ofm_quality_entry_get(q, t->names[m],
                                                  OFM_QUALITY_GAPFILL, err)))
                return OFM_ENOMEM;
            if (ofm_quality_mark(e, t->first_frame + (long)i, err))
                return OFM_ENOMEM;
        }
    }
    return OFM_OK;
}

/* Append text to a detail list ("a, b") unless already in it. */
static void detail_add(char *d, size_t size, const char *text)
{
    size_t n = strlen(text), len = strlen(d);
    for (const char *p = d; (p = strstr(p, text)) != NULL; p += n)
        if ((p == d || p[-1] == ' ') && (p[n] == ',' || p[n] == '\0'))
            return;
    snprintf(d + len, size - len, "%s%s", len ? ", " : "", text);
}

int ofm_quality_add_gaps(ofm_quality *q, const ofm_gap_report *r,
                         ofm_error *err)
{
    for (size_t i = 0; r && i < r->ngaps; i++) {
        const ofm_gap_record *g = &r->gaps[i];
        ofm_quality_entry *e = ofm_quality_entry_get(
            q, g->marker, g->filled ? OFM_QUALITY_GAPFILL : OFM_QUALITY_UNFILLED,
            err);
        if (!e)
            return OFM_ENOMEM;
        if (g->filled) {
            detail_add(e->detail, sizeof e->detail, g->method);
            if (g->est_mm > e->worst)
                e->worst = g->est_mm;
        } else if (!e->detail[0]) {
            snprintf(e->detail, sizeof e->detail, "%.95s", g->reason);
        }
        for (long f = g->first; f <= g->last; f++)
            if (ofm_quality_mark(e, f, err))
                return OFM_ENOMEM;
    }
    return OFM_OK;
}

/* ---- C3D --------------------------------------------------------------- */

static int set_floats(ofm_c3d *c, const char *name, size_t n, const float *v,
                      ofm_error *err)
{
    int dims[1] = {(int)n};
    return ofm_c3d_set_param(c, GROUP, name, NULL, OFM_C3D_FLOAT, 1, dims, v,
                             err);
}

int ofm_quality_to_c3d(const ofm_quality *q, ofm_c3d *c, ofm_error *err)
{
    if (!q || !c)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_quality_to_c3d: nothing");
    ofm_c3d_group *g = ofm_c3d_find_group(c, GROUP);
    while (g && g->nparams)
        ofm_c3d_remove_param(c, GROUP, g->params[0].name);
    size_t n = q->nentries < MAX_C3D_ENTRIES ? q->nentries : MAX_C3D_ENTRIES;
    float head[3] = {(float)q->first_frame, (float)q->nframes,
                     (float)q->valid_frames};
    float bounds[2] = {(float)q->outlier_mm, (float)q->outlier_tibia_mm};
    int rc = ofm_c3d_set_float(c, GROUP, "FIRST_FRAME", head[0], err);
    if (rc == OFM_OK)
        rc = ofm_c3d_set_float(c, GROUP, "FRAMES", head[1], err);
    if (rc == OFM_OK)
        rc = ofm_c3d_set_float(c, GROUP, "VALID_FRAMES", head[2], err);
    if (rc == OFM_OK)
        rc = set_floats(c, "OUTLIER_MM", 2, bounds, err);
    if (rc != OFM_OK || n == 0)
        return rc;
    const char **names = calloc(n, sizeof *names);
    const char **kinds = calloc(n, sizeof *kinds);
    char **ranges = calloc(n, sizeof *ranges);
    float *counts = calloc(n, sizeof *counts);
    float *worst = calloc(n, sizeof *worst);
    if (!names || !kinds || !ranges || !counts || !worst)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t i = 0; rc == OFM_OK && i < n; i++) {
        const ofm_quality_entry *e = &q->entries[i];
        names[i] = e->name;
        kinds[i] = kind_name(e->kind);
        counts[i] = (float)e->nframes;
        worst[i] = (float)e->worst;
        if (!(ranges[i] = malloc(256))) {
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
            break;
        }
        /* the most ranges that fit one C3D string (255 characters) */
        size_t max = e->nranges;
        while (ofm_quality_ranges_text(e, max, ranges[i], 256) > 255)
            max = max > 8 ? max - max / 4 : max - 1;
        if (!ranges[i][0])
            snprintf(ranges[i], 256, "-"); /* no frames */
    }
    if (rc == OFM_OK)
        rc = ofm_c3d_set_strings(c, GROUP, "NAMES", n, names, err);
    if (rc == OFM_OK)
        rc = ofm_c3d_set_strings(c, GROUP, "KINDS", n, kinds, err);
    if (rc == OFM_OK)
        rc = set_floats(c, "COUNTS", n, counts, err);
    if (rc == OFM_OK)
        rc = set_floats(c, "WORST", n, worst, err);
    if (rc == OFM_OK)
        rc = ofm_c3d_set_strings(c, GROUP, "RANGES", n,
                                 (const char *const *)ranges, err);
    if (rc == OFM_OK) { /* written only when an entry has one */
        int any = 0;
        const char **det = (const char **)kinds; /* reused: same length */
        for (size_t i = 0; i < n; i++) {
            det[i] = q->entries[i].detail[0] ? q->entries[i].detail : "-";
            any |= q->entries[i].detail[0] != '\0';
        }
        if (any)
            rc = ofm_c3d_set_strings(c, GROUP, "DETAILS", n, det, err);
    }
    if (rc == OFM_OK && q->force_plates[0]) { /* kinetics ran */
        const char *fp = q->force_plates;
        rc = ofm_c3d_set_strings(c, GROUP, "FORCE_PLATES", 1, &fp, err);
    }
    for (size_t i = 0; ranges && i < n; i++)
        free(ranges[i]);
    free(names);
    free(kinds);
    free(ranges);
    free(counts);
    free(worst);
    return rc;
}

/* "12-15, 40, ..." back into ranges (stops at "..." or anything else). */
static int parse_ranges(ofm_quality_entry *e, const char *s, ofm_error *err)
{
    while (*s) {
        while (*s == ' ' || *s == ',')
            s++;
        char *end;
        long a = strtol(s, &end, 10), b = a;
        if (end == s)
            break;
        s = end;
        if (*s == '-') {
            b = strtol(s + 1, &end, 10);
            if (end == s + 1)
                break;
            s = end;
        }
        if (b < a || (e->nranges && a <= e->ranges[e->nranges - 1].last))
            break;
        if (grow((void **)&e->ranges, e->nranges, sizeof *e->ranges))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        e->ranges[e->nranges].first = a;
        e->ranges[e->nranges].last = b;
        e->nranges++;
    }
    return OFM_OK;
}

static double number(const ofm_c3d *c, const char *name, size_t i)
{
    double v;
    return ofm_c3d_param_number(c, GROUP, name, i, &v) == 0 ? v : 0;
}

int ofm_quality_from_c3d(const ofm_c3d *c, const char *source,
                         ofm_quality **out, ofm_error *err)
{
    if (!out)
        return ofm_error_set(err, OFM_EUSAGE, "ofm_quality_from_c3d: no out");
    *out = NULL;
    const char *src = source ? source : "C3D";
    double frames, first;
    if (!c || ofm_c3d_param_number(c, GROUP, "FRAMES", 0, &frames) != 0 ||
        ofm_c3d_param_number(c, GROUP, "FIRST_FRAME", 0, &first) != 0)
        return ofm_error_set(err, OFM_EMODEL, "%s: no " GROUP " group", src);
    if (!(frames >= 0 && frames < 4e9 && fabs(first) < 4e9))
        return ofm_error_set(err, OFM_EFORMAT, "%s: " GROUP ":FRAMES is %g",
                             src, frames);
    ofm_quality *q = ofm_quality_new((size_t)frames, (long)first);
    if (!q)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    double v = number(c, "VALID_FRAMES", 0);
    q->valid_frames = v > 0 && v <= frames ? (size_t)v : 0;
    q->outlier_mm = number(c, "OUTLIER_MM", 0);
    q->outlier_tibia_mm = number(c, "OUTLIER_MM", 1);
    const ofm_c3d_param *p = ofm_c3d_find_param(c, GROUP, "NAMES");
    size_t n = p && p->ndim == 2 ? (size_t)p->dims[1] : 0;
    int rc = OFM_OK;
    for (size_t i = 0; rc == OFM_OK && i < n; i++) {
        char name[64], kind[16], ranges[256];
        if (ofm_c3d_param_string(c, GROUP, "NAMES", i, name, sizeof name) ||
            ofm_c3d_param_string(c, GROUP, "KINDS", i, kind, sizeof kind))
            break;
        int k = kind_of(kind);
        if (!k || !name[0])
            continue; /* a kind this version does not know */
        ofm_quality_entry *e = ofm_quality_entry_get(q, name,
                                                     (ofm_quality_kind)k, err);
        if (!e) {
            rc = OFM_ENOMEM;
            break;
        }
        char det[sizeof e->detail];
        if (ofm_c3d_param_string(c, GROUP, "DETAILS", i, det, sizeof det) ==
                0 &&
            strcmp(det, "-") != 0)
            snprintf(e->detail, sizeof e->detail, "%s", det);
        double cnt = number(c, "COUNTS", i);
        e->nframes = cnt > 0 && cnt <= frames ? (size_t)cnt : 0;
        e->worst = number(c, "WORST", i);
        if (ofm_c3d_param_string(c, GROUP, "RANGES", i, ranges,
                                 sizeof ranges) == 0)
            rc = parse_ranges(e, ranges, err);
    }
    if (rc != OFM_OK) {
        ofm_quality_free(q);
        return rc;
    }
    if (ofm_c3d_param_string(c, GROUP, "FORCE_PLATES", 0, q->force_plates,
                             sizeof q->force_plates) != 0)
        q->force_plates[0] = '\0';
    *out = q;
    return OFM_OK;
}

/* ---- JSON --------------------------------------------------------------- */

void ofm_quality_write_json(const ofm_quality *q, FILE *f)
{
    if (!q || !f)
        return;
    fprintf(f, "{\"first_frame\": %ld, \"frames\": %zu, \"valid_frames\": "
               "%zu, \"entries\": [",
            q->first_frame, q->nframes, q->valid_frames);
    for (size_t i = 0; i < q->nentries; i++) {
        const ofm_quality_entry *e = &q->entries[i];
        fprintf(f, "%s\n  {\"name\": ", i ? "," : "");
        ofm_json_string(f, e->name);
        fprintf(f, ", \"kind\": \"%s\", \"frames\": %zu", kind_name(e->kind),
                e->nframes);
        if (e->kind == OFM_QUALITY_OUTLIER || e->kind == OFM_QUALITY_GAPFILL)
            fprintf(f, ", \"worst_mm\": %.3f", e->worst);
        if (e->detail[0]) {
            fputs(", \"detail\": ", f);
            ofm_json_string(f, e->detail);
        }
        fputs(", \"ranges\": [", f);
        for (size_t r = 0; r < e->nranges; r++)
            fprintf(f, "%s[%ld, %ld]", r ? ", " : "", e->ranges[r].first,
                    e->ranges[r].last);
        fputs("]}", f);
    }
    fputs(q->nentries ? "\n]}\n" : "]}\n", f);
}
