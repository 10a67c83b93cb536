/*
 * segments.c — point and frame storage, and the routines that evaluate the
 * segment / angle / marker tables (see segments.h).
 */
#include "model/segments.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>

/* (snprintf's "%c%s" and "%s" by hand: this runs for every look-up) */
const char *ofm_side_name(char *buf, size_t size, int side, const char *name)
{
    size_t n = 0;
    if (size == 0)
        return buf;
    if (name[0] == '@')
        name++;
    else if (size > 1)
        buf[n++] = side == OFM_LEFT ? 'L' : 'R';
    while (*name && n + 1 < size)
        buf[n++] = *name++;
    buf[n] = '\0';
    return buf;
}

/* ---- points ----------------------------------------------------------- */

void ofm_pts_init(ofm_pts *p, size_t nframes)
{
    p->nframes = nframes;
    p->n = 0;
}

void ofm_pts_free(ofm_pts *p)
{
    for (size_t i = 0; i < p->n; i++)
        free(p->xyz[i]);
    p->n = 0;
}

unsigned ofm_name_hash(const char *name)
{
    uint32_t h = 2166136261u;
    for (const unsigned char *c = (const unsigned char *)name; *c; c++)
        h = (h ^ *c) * 16777619u;
    return (unsigned)h;
}

double *ofm_pts_get(const ofm_pts *p, const char *name)
{
    unsigned h = ofm_name_hash(name);
    for (size_t i = 0; i < p->n; i++)
        if (p->hash[i] == h && strcmp(p->name[i], name) == 0)
            return p->xyz[i];
    return NULL;
}

double *ofm_pts_side(const ofm_pts *p, int side, const char *name)
{
    char buf[OFM_NAMELEN + 2];
    return ofm_pts_get(p, ofm_side_name(buf, sizeof buf, side, name));
}

double *ofm_pts_slot(ofm_pts *p, const char *name, ofm_error *err)
{
    double *x = ofm_pts_get(p, name);
    if (x)
        return x;
    if (p->n >= OFM_MAXPTS || strlen(name) >= OFM_NAMELEN) {
        ofm_error_set(err, OFM_EMODEL, "too many points or name too long: %s",
                      name);
        return NULL;
    }
    x = malloc(p->nframes * 3 * sizeof *x + 1);
    if (!x) {
        ofm_error_set(err, OFM_ENOMEM, "out of memory for point %s", name);
        return NULL;
    }
    memcpy(p->name[p->n], name, strlen(name) + 1); /* length checked */
    p->hash[p->n] = ofm_name_hash(name);
    p->xyz[p->n++] = x;
    return x;
}

double *ofm_pts_add(ofm_pts *p, const char *name, ofm_error *err)
{
    double *x = ofm_pts_slot(p, name, err);
    if (x)
        for (size_t i = 0; i < p->nframes * 3; i++)
            x[i] = NAN;
    return x;
}

double *ofm_pts_add_side(ofm_pts *p, int side, const char *name,
                         ofm_error *err)
{
    char buf[OFM_NAMELEN + 2];
    return ofm_pts_add(p, ofm_side_name(buf, sizeof buf, side, name), err);
}

int ofm_pts_load_trial(ofm_pts *p, const ofm_trial *t, ofm_error *err)
{
    return ofm_pts_load_frames(p, t, 0, err);
}

int ofm_pts_load_frames(ofm_pts *p, const ofm_trial *t, size_t frame0,
                        ofm_error *err)
{
    if (frame0 > t->nframes || p->nframes > t->nframes - frame0)
        return ofm_error_set(err, OFM_EUSAGE,
                             "frames %zu..%zu are not in the trial", frame0,
                             frame0 + p->nframes);
    for (size_t m = 0; m < t->nmarkers; m++) {
        const char *nm = t->names[m];
        if (!nm || !nm[0] || nm[0] == '*' || strlen(nm) >= OFM_NAMELEN)
            continue; /* unlabelled or foreign: not a model marker */
        if (ofm_pts_get(p, nm))
            continue; /* first of duplicate labels wins */
        double *x = ofm_pts_slot(p, nm, err); /* every sample copied in */
        if (!x)
            return err ? err->code : OFM_EMODEL;
        const double *src = t->xyz + (m * t->nframes + frame0) * 3;
        memcpy(x, src, p->nframes * 3 * sizeof *x);
    }
    return OFM_OK;
}

size_t ofm_pts_count(const ofm_pts *p, const char *name)
{
    const double *x = ofm_pts_get(p, name);
    size_t n = 0;
    if (!x)
        return 0;
    for (size_t f = 0; f < p->nframes; f++)
        n += !v3_isnan(x + 3 * f);
    return n;
}

/* ---- frames ----------------------------------------------------------- */

void ofm_segs_init(ofm_segs *s, size_t nframes)
{
    s->nframes = nframes;
    s->n = 0;
}

void ofm_segs_free(ofm_segs *s)
{
    for (size_t i = 0; i < s->n; i++)
        free(s->f[i]);
    s->n = 0;
}

geom_frame *ofm_segs_get(const ofm_segs *s, const char *name)
{
    unsigned h = ofm_name_hash(name);
    for (size_t i = 0; i < s->n; i++)
        if (s->hash[i] == h && strcmp(s->name[i], name) == 0)
            return s->f[i];
    return NULL;
}

geom_frame *ofm_segs_side(const ofm_segs *s, int side, const char *name)
{
    char buf[OFM_NAMELEN + 2];
    return ofm_segs_get(s, ofm_side_name(buf, sizeof buf, side, name));
}

geom_frame *ofm_segs_slot_side(ofm_segs *s, int side, const char *name,
                               ofm_error *err)
{
    char buf[OFM_NAMELEN + 2];
    ofm_side_name(buf, sizeof buf, side, name);
    geom_frame *f = ofm_segs_get(s, buf);
    if (f)
        return f;
    if (s->n >= OFM_MAXSEGS || strlen(buf) >= OFM_NAMELEN) {
        ofm_error_set(err, OFM_EMODEL, "too many segments: %s", buf);
        return NULL;
    }
    f = malloc(s->nframes * sizeof *f + 1);
    if (!f) {
        ofm_error_set(err, OFM_ENOMEM, "out of memory for segment %s", buf);
        return NULL;
    }
    memcpy(s->name[s->n], buf, strlen(buf) + 1); /* length checked */
    s->hash[s->n] = ofm_name_hash(buf);
    s->f[s->n++] = f;
    return f;
}

geom_frame *ofm_segs_add_side(ofm_segs *s, int side, const char *name,
                              ofm_error *err)
{
    geom_frame *f = ofm_segs_slot_side(s, side, name, err);
    if (f)
        for (size_t i = 0; i < s->nframes; i++)
            geom_frame_nan(&f[i]);
    return f;
}

int ofm_build_segments(const ofm_pts *p, ofm_segs *s, int side,
                       const ofm_segdef *tab, size_t n, ofm_error *err)
{
    for (size_t r = 0; r < n; r++) {
        const ofm_segdef *d = &tab[r];
        const double *o = ofm_pts_side(p, side, d->origin);
        const double *l0 = ofm_pts_side(p, side, d->line_from);
        const double *l1 = ofm_pts_side(p, side, d->line_to);
        const double *p0 = ofm_pts_side(p, side, d->plane_from);
        const double *p1 = ofm_pts_side(p, side, d->plane_to);
        if (!o || !l0 || !l1 || !p0 || !p1)
            continue; /* a missing input marker: no such segment */
        if (side == OFM_LEFT && d->mirror) {
            const double *t = p0;
            p0 = p1;
            p1 = t;
        }
        /* every frame is built below (NaN where its points are missing) */
        geom_frame *f = ofm_segs_slot_side(s, side, d->name, err);
        if (!f)
            return err ? err->code : OFM_EMODEL;
        geom_order ord = geom_order_parse(d->order);
        enum { CHUNK = 64 };
        for (size_t i0 = 0; i0 < s->nframes; i0 += CHUNK) {
            size_t m = s->nframes - i0 < CHUNK ? s->nframes - i0 : CHUNK;
            double a[CHUNK][3], b[CHUNK][3];
            for (size_t j = 0, i = i0; j < m; j++, i++) {
                v3_sub(a[j], l1 + 3 * i, l0 + 3 * i);
                v3_sub(b[j], p1 + 3 * i, p0 + 3 * i);
            }
            /* a chunk at once: the same bits as one frame at a time */
            geom_frames_build_n(&f[i0], NULL, o + 3 * i0, &a[0][0], &b[0][0], m,
                                &ord);
        }
    }
    return OFM_OK;
}

void ofm_bb_angles(double out[3], const geom_frame *p, const geom_frame *c)
{
    geom_bb_angles(out, p, c);
}

/* ---- OFM v1.0 tables ---------------------------------------------------
 * Read with the paper's Table 5/6 and the BodyBuilder model: [origin, line
 * from -> to, plane vector from -> to (right side), axis order]. */

#include "model/replace4.h"

const ofm_segdef ofm_v10_technical[] = {
    /* the "dummy" frames of the BodyBuilder model, order xyz */
    {"DummyTibia", "ANK", "ANK", "HFB", "TibMid", "SHN", "xyz", 0},
    {"DummyHindfoot", "HE0", "midCAL", "HE0", "LCA", "STL", "xyz", 0},
    {"DummyForefoot", "P1M", "D5M", "P1M", "P5M", "TOE", "xyz", 0},
    {"DummyLatForefoot", "P5M", "P5M", "D5M", "D5M", "TOE", "xyz", 0},
};
const size_t ofm_v10_ntechnical =
    sizeof ofm_v10_technical / sizeof ofm_v10_technical[0];

const ofm_segdef ofm_v10_anatomical[] = {
    {"TibiaLab", "midMAL", "midMAL", "PROT", "ANK", "MMA", "zxy", 1},
    {"HindFoot", "HE0", "HE0", "HFplantar", "HE0", "PCA", "zyx", 0},
    {"ForeFoot", "TOE0", "PROXFF", "TOE0", "D5M0", "D1M0", "zxy", 1},
    {"Hallux", "D1M0", "D1M0", "HLX", "D5M0", "D1M0", "zxy", 1},
    /* whole foot (openOFM's WFTBA, not Vicon's): the hindfoot frame with
     * its long axis HE0 -> TOE */
    {"WholeFoot", "HE0", "HE0", "TOE", "HE0", "PCA", "zyx", 0},
};
const size_t ofm_v10_nanatomical =
    sizeof ofm_v10_anatomical / sizeof ofm_v10_anatomical[0];

/* Output = raw[src] * sign (* lsign on the left) + offset, raw = -<P,C,yxz>.
 * Vicon's left side flips the 2nd and 3rd components of every OFM angle. */
#define L23 {1, -1, -1}
const ofm_angledef ofm_v10_angles[] = {
    {"FETBA", "Femur", "Tibia", {0, 1, 2}, {1, 1, 1}, L23, {0, 0, 0}, 0},
    {"TIBA", "@LAB", "TibiaLab", {0, 1, 2}, {1, 1, 1}, L23, {0, 0, 0},
     OFM_ANG_WRAP360},
    {"HFTFL", "@LAB", "HindFoot", {0, 1, 2}, {-1, 1, 1}, L23, {90, 0, 0}, 0},
    {"HFTBA", "Tibia", "HindFoot", {0, 1, 2}, {-1, -1, 1}, L23, {90, 0, 0}, 0},
    {"FFTBA", "Tibia", "ForeFoot", {0, 1, 2}, {-1, -1, 1}, L23, {90, 0, 0}, 0},
    {"FFHFA", "HindFoot", "ForeFoot", {0, 1, 2}, {-1, -1, 1}, L23, {0, 0, 0}, 0},
    {"HXFFA", "ForeFoot", "Hallux", {0, 1, 2}, {-1, -1, 1}, L23, {0, 0, 0}, 0},
    /* as openOFM: X, Y = the long axis' flexion and adduction (equal to the
     * openOFM Python's), no left-side flips; Z (rotation) ours */
    {"WFTBA", "Tibia", "WholeFoot", {0, 1, 2}, {-1, -1, 1}, {1, 1, 1}, {90, 0, 0}, 0},
    /* Plug-in Gait angles as the same BodyBuilder file outputs them */
    {"@PELAng", "@LAB", "@Pelvis", {0, 1, 2}, {1, 1, -1}, {1, 1, 1}, {0, 0, 0}, 0},
    {"HPA", "@Pelvis", "Femur", {0, 1, 2}, {-1, 1, 1}, L23, {0, 0, 0}, 0},
    {"KNA", "Femur", "Tibia", {0, 1, 2}, {1, 1, 1}, L23, {0, 0, 0},
     OFM_ANG_TORSION},
    {"ANA", "Tibia", "Foot", {0, 2, 1}, {-1, 1, 1}, L23, {-90, 0, 0}, 0},
    {"FTA", "@LAB", "Foot", {0, 2, 1}, {1, -1, 1}, L23, {0, 0, 0}, 0},
};
#undef L23
const size_t ofm_v10_nangles = sizeof ofm_v10_angles / sizeof ofm_v10_angles[0];

const ofm_markerdef ofm_v10_markers[] = {
    {"HJC", "HJC", NULL, 0, 0},
    {"AJC", "midMAL", NULL, 0, 0},
    {"TIB1", "midMAL", "Tibia", 0, 50},
    {"TIB2", "midMAL", "Tibia", 1, 50},
    {"TIB3", "midMAL", "Tibia", 2, 400},
    /* x axes are drawn negative "for visual purposes" as Vicon does */
    {"HDF0", "HE0", NULL, 0, 0},
    {"HDF1", "HE0", "HindFoot", 0, -50},
    {"HDF2", "HE0", "HindFoot", 1, 50},
    {"HDF3", "HE0", "HindFoot", 2, 50},
    {"FOF0", "TOE0", NULL, 0, 0},
    {"FOF1", "TOE0", "ForeFoot", 0, -50},
    {"FOF2", "TOE0", "ForeFoot", 1, 50},
    {"FOF3", "TOE0", "ForeFoot", 2, 50},
    {"PROXFF", "PROXFF", NULL, 0, 0},
    {"D1M0", "D1M0", NULL, 0, 0},
    {"HLX0", "HLX", NULL, 0, 0},
    {"HLX1", "HLX", "Hallux", 0, -50},
    {"HLX2", "HLX", "Hallux", 1, 50},
    {"HLX3", "HLX", "Hallux", 2, 50},
};
const size_t ofm_v10_nmarkers =
    sizeof ofm_v10_markers / sizeof ofm_v10_markers[0];

const ofm_localdef ofm_v10_locals[] = {
    {"MMA", "MMA", "DummyTibia", "Tibia", 1},
    {"PCA", "PCA", "DummyHindfoot", "Hindfoot", 1},
    {"HFplantar", "HFplantar", "DummyHindfoot", "Hindfoot", 1},
    {"D1M0", "D1M0", "DummyForefoot", "Forefoot", 1},
    {"D5M0", "D5M0", "DummyForefoot", "Forefoot", 1},
    /* no output uses these two: BodyBuilder carries DISTFF and, for a
     * TOE0lat it never outputs, D5Mlat (the arch plane is D1Mlat, D5M0,
     * P5M: MODEL_NOTES §7) */
    {"DISTFF", "DISTFF", "DummyForefoot", "Forefoot", 0},
    {"D1Mlat", "D1M0", "DummyLatForefoot", "LatForefoot", 1},
    {"P1Mlat", "P1M", "DummyLatForefoot", "LatForefoot", 1},
    {"D5Mlat", "D5M0", "DummyLatForefoot", "LatForefoot", 0},
};
const size_t ofm_v10_nlocals = sizeof ofm_v10_locals / sizeof ofm_v10_locals[0];

const char *const ofm_v10_static_markers[] = {
    "ANK", "HFB", "TUB", "SHN", "MMA", "HEE", "LCA", "STL", "PCA",
    "P1M", "D1M", "D5M", "P5M", "TOE", NULL};
const char *const ofm_v10_dynamic_markers[] = {
    "ANK", "HFB", "TUB", "SHN", "HEE", "LCA", "STL",
    "P1M", "D5M", "P5M", "TOE", NULL};

int ofm_side_has(const ofm_pts *p, int side, const char *const *names,
                 char *buf, size_t size)
{
    int ok = 1;
    for (size_t i = 0; names[i]; i++) {
        if (ofm_pts_side(p, side, names[i]))
            continue;
        ok = 0;
        size_t l = strlen(buf);
        if (l + 8 < size)
            snprintf(buf + l, size - l, "%s%c%s", l ? ", " : "",
                     side == OFM_LEFT ? 'L' : 'R', names[i]);
    }
    return ok;
}

int ofm_side_seen(const ofm_pts *p, int side, const char *const *names,
                  char *buf, size_t size)
{
    int ok = 1;
    for (size_t i = 0; names[i]; i++) {
        char full[OFM_NAMELEN + 2];
        ofm_side_name(full, sizeof full, side, names[i]);
        if (!ofm_pts_get(p, full) || ofm_pts_count(p, full) > 0)
            continue;
        ok = 0;
        size_t l = strlen(buf);
        if (l + strlen(full) + 20 < size)
            snprintf(buf + l, size - l, "%s%s (never visible)", l ? ", " : "",
                     full);
    }
    return ok;
}

/* out = (a + b) / 2 over all frames */
static int add_mid(ofm_pts *p, int side, const char *name, const char *a,
                   const char *b, ofm_error *err)
{
    const double *pa = ofm_pts_side(p, side, a), *pb = ofm_pts_side(p, side, b);
    if (!pa || !pb)
        return OFM_OK;
    double *o = ofm_pts_add_side(p, side, name, err);
    if (!o)
        return err ? err->code : OFM_ENOMEM;
    pa = ofm_pts_side(p, side, a);
    pb = ofm_pts_side(p, side, b);
    for (size_t i = 0; i < p->nframes; i++)
        v3_mid(o + 3 * i, pa + 3 * i, pb + 3 * i);
    return OFM_OK;
}

static const char *const r4_clusters[3][4] = {
    {"ANK", "HFB", "TUB", "SHN"},
    {"HE0", "LCA", "STL", "CPG"},
    {"P1M", "D5M", "TOE", "P5M"},
};

/* The four sided markers of a REPLACE4 cluster; an absent marker takes
 * part as a gap (an all-NaN trajectory is added for it). */
static int cluster(ofm_pts *p, int side, const char *const names[4],
                   double *q[4], ofm_error *err)
{
    for (int k = 0; k < 4; k++) {
        q[k] = ofm_pts_side(p, side, names[k]);
        if (!q[k] && !(q[k] = ofm_pts_add_side(p, side, names[k], err)))
            return err ? err->code : OFM_ENOMEM;
    }
    return OFM_OK;
}

/* HE0: a working copy of the heel marker that REPLACE4 may change; HEE
 * stays raw. The 2020 plug-in takes HE1 when an earlier run of the model
 * left one (raw_heel 0); the older one's HE1 is its own smoothed heel, so
 * its runs are rebuilt from the raw HEE (raw_heel 1, model/reruns.h). */
static int add_he0(ofm_pts *p, int side, int raw_heel, ofm_error *err)
{
    const char *first = raw_heel ? "HEE" : "HE1", *then = raw_heel ? "HE1" : "HEE";
    const double *he = ofm_pts_side(p, side, first);
    if (!he)
        he = ofm_pts_side(p, side, then);
    if (!he)
        return OFM_OK;
    double *he0 = ofm_pts_add_side(p, side, "HE0", err);
    if (!he0)
        return err ? err->code : OFM_ENOMEM;
    he = ofm_pts_side(p, side, first);
    if (!he)
        he = ofm_pts_side(p, side, then);
    memcpy(he0, he, p->nframes * 3 * sizeof *he0);
    return OFM_OK;
}

int ofm_v10_replace4_sums(ofm_pts *p, int side, ofm_r4_sums sums[3],
                          size_t navg, int raw_heel, ofm_error *err)
{
    int rc;
    double *q[4];
    if ((rc = add_he0(p, side, raw_heel, err)))
        return rc;
    for (int c = 0; c < 3; c++) {
        if ((rc = cluster(p, side, r4_clusters[c], q, err)))
            return rc;
        ofm_replace4_accumulate(&sums[c], q, p->nframes, navg);
    }
    return OFM_OK;
}

/* The hindfoot cluster q (HE0 LCA STL CPG) after the older plug-in's
 * avg->heel_passes runs: HE0 carried from run to run, LCA, STL and CPG
 * raw at the start of each, so they end as the last pass made them. */
static int heel_runs(ofm_pts *p, double *q[4], const ofm_r4_side *avg,
                     ofm_error *err)
{
    size_t bytes = p->nframes * 3 * sizeof(double);
    double *raw = malloc(3 * bytes + 1);
    if (!raw)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory in REPLACE4");
    for (int k = 1; k < 4; k++)
        memcpy((char *)raw + (k - 1) * bytes, q[k], bytes);
    int rc = OFM_OK;
    for (int j = 0; rc == OFM_OK && j < avg->heel_passes; j++) {
        for (int k = 1; j > 0 && k < 4; k++)
            memcpy(q[k], (char *)raw + (k - 1) * bytes, bytes);
        rc = ofm_replace4_apply(q, p->nframes, avg->heel[j], err);
    }
    free(raw);
    return rc;
}

/* The keep samples in p's frames (the trial's from `from` on) back to
 * missing (ofm_r4_keep). */
static void keep_missing(ofm_pts *p, const ofm_r4_keep *keep, size_t nkeep, size_t from)
{
    if (p->nframes == 0)
        return;
    size_t last = from + p->nframes - 1; /* p's last frame in the trial */
    for (size_t i = 0; i < nkeep; i++) {
        const ofm_r4_keep *k = &keep[i];
        const char *m = k->marker;
        if (k->f0 > k->f1 || k->f1 < from || k->f0 > last)
            continue;
        size_t f0 = (k->f0 > from ? k->f0 : from) - from;
        size_t f1 = (k->f1 < last ? k->f1 : last) - from;
        double *x[2] = {ofm_pts_get(p, m), NULL};
        size_t len = strlen(m);
        if (len >= 4 && strcmp(m + len - 3, "HEE") == 0 &&
            (m[len - 4] == 'L' || m[len - 4] == 'R'))
            x[1] = ofm_pts_side(p, m[len - 4] == 'R' ? OFM_RIGHT : OFM_LEFT, "HE0");
        for (int j = 0; j < 2; j++)
            for (size_t f = f0; x[j] && f <= f1; f++)
                x[j][3 * f] = x[j][3 * f + 1] = x[j][3 * f + 2] = NAN;
    }
}

int ofm_v10_prepare(ofm_pts *p, ofm_segs *s, int side, int replace4,
                    const ofm_r4_side *avg, ofm_error *err)
{
    return ofm_v10_prepare_keep(p, s, side, replace4, avg, NULL, 0, 0, err);
}

int ofm_v10_prepare_keep(ofm_pts *p, ofm_segs *s, int side, int replace4,
                         const ofm_r4_side *avg, const ofm_r4_keep *keep,
                         size_t nkeep, size_t from, ofm_error *err)
{
    int rc;
    double *q[4];
    int passes = avg ? avg->heel_passes : 0;
    if ((rc = add_he0(p, side, passes > 0, err)))
        return rc;
    for (int c = 0; replace4 && c < 3; c++) {
        if ((rc = cluster(p, side, r4_clusters[c], q, err)))
            return rc;
        if (c == 1 && passes > 0)
            rc = heel_runs(p, q, avg, err);
        else
            rc = avg ? ofm_replace4_apply(q, p->nframes, avg->avg[c], err)
                     : ofm_replace4(q, p->nframes, NULL, err);
        if (rc)
            return rc;
    }
    if (replace4 && keep)
        keep_missing(p, keep, nkeep, from);
    if ((rc = add_mid(p, side, "TibMid", "ANK", "HFB", err)) ||
        (rc = add_mid(p, side, "midCAL", "STL", "LCA", err)))
        return rc;
    return ofm_build_segments(p, s, side, ofm_v10_technical,
                              ofm_v10_ntechnical, err);
}
