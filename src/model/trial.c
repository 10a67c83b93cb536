/*
 * trial.c — marker trajectories of one trial (see ofm/model.h).
 *
 * A trial owns its name strings and one contiguous xyz array laid out
 * marker-major (marker m occupies nframes*3 doubles). Markers are appended,
 * so the array grows geometrically; a pointer returned by
 * ofm_trial_add_marker() stays valid only until the next append.
 */
#include "ofm/model.h"

#include "model/segments.h"
#include "util/select.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

ofm_trial *ofm_trial_new(size_t nframes, double rate, long first_frame)
{
    ofm_trial *t = calloc(1, sizeof *t);
    if (!t)
        return NULL;
    t->nframes = nframes;
    t->rate = rate;
    t->first_frame = first_frame;
    return t;
}

/* Capacity is not stored in the public struct: it is the smallest power of
 * two >= nmarkers (0 for an empty trial), so growth needs no extra field. */
static size_t capacity_for(size_t n)
{
    size_t cap = 0;
    if (n == 0)
        return 0;
    cap = 1;
    while (cap < n)
        cap *= 2;
    return cap;
}

double *ofm_trial_add_marker(ofm_trial *t, const char *name, ofm_error *err)
{
    if (!t || !name || !*name)
        return ofm_error_set(err, OFM_EUSAGE, "trial: marker name is empty"),
               (double *)NULL;
    if (ofm_trial_marker(t, name))
        return ofm_error_set(err, OFM_EUSAGE, "trial: marker '%s' already exists",
                             name),
               (double *)NULL;
    size_t n = t->nmarkers;
    size_t per = t->nframes * 3;
    if (t->nframes && per / 3 != t->nframes)
        return ofm_error_set(err, OFM_ENOMEM, "trial: too many frames"),
               (double *)NULL;
    if (n + 1 > capacity_for(n)) {
        size_t cap = capacity_for(n + 1);
        if (per && cap > (size_t)-1 / sizeof(double) / per)
            return ofm_error_set(err, OFM_ENOMEM, "trial: out of memory"),
                   (double *)NULL;
        char **names = realloc(t->names, cap * sizeof *names);
        if (!names)
            return ofm_error_set(err, OFM_ENOMEM, "trial: out of memory"),
                   (double *)NULL;
        t->names = names;
        /* realloc(p, 0) is implementation-defined: keep at least one double */
        size_t total = cap * per;
        double *xyz = realloc(t->xyz, (total > 0 ? total : 1) * sizeof *xyz);
        if (!xyz)
            return ofm_error_set(err, OFM_ENOMEM, "trial: out of memory"),
                   (double *)NULL;
        t->xyz = xyz;
    }
    char *copy = strdup(name);
    if (!copy)
        return ofm_error_set(err, OFM_ENOMEM, "trial: out of memory"),
               (double *)NULL;
    t->names[n] = copy;
    double *m = t->xyz + n * per;
    for (size_t i = 0; i < per; i++)
        m[i] = NAN;
    t->nmarkers = n + 1;
    return m;
}

const double *ofm_trial_marker(const ofm_trial *t, const char *name)
{
    if (!t || !name)
        return NULL;
    for (size_t i = 0; i < t->nmarkers; i++)
        if (strcmp(t->names[i], name) == 0)
            return t->xyz + i * t->nframes * 3;
    return NULL;
}

void ofm_trial_free(ofm_trial *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->nmarkers; i++)
        free(t->names[i]);
    free(t->names);
    free(t->xyz);
    free(t->source);
    free(t);
}

/* ---- reading a C3D ------------------------------------------------------ */

/* The parameters that decide which labels are markers and what their
 * names are, looked up once for all of a file's labels. */
typedef struct label_rules {
    /* POINT:ANGLES, FORCES, MOMENTS, POWERS, SCALARS, REACTIONS (NULL when
     * absent): labels of non-positional channels (angles, forces, ...) in
     * a file already processed by a model: not markers, not in mm */
    const ofm_c3d_param *lists[6];
    const ofm_c3d_param *prefixes; /* SUBJECTS:LABEL_PREFIXES, or NULL */
} label_rules;

static void label_rules_of(const ofm_c3d *c, label_rules *r)
{
    static const char *const lists[6] = {"ANGLES", "FORCES", "MOMENTS",
                                         "POWERS", "SCALARS", "REACTIONS"};
    for (size_t i = 0; i < 6; i++)
        r->lists[i] = ofm_c3d_find_param(c, "POINT", lists[i]);
    r->prefixes = ofm_c3d_find_param(c, "SUBJECTS", "LABEL_PREFIXES");
}

static int listed_in(const ofm_c3d_param *p, const char *label)
{
    if (!p || p->type != OFM_C3D_CHAR || p->ndim < 1 || p->dims[0] <= 0)
        return 0;
    size_t w = (size_t)p->dims[0];
    size_t n = p->count / w;
    size_t len = strlen(label);
    /* an entry is the label padded with blanks or NULs; a label longer
     * than the entries or ending in a blank is none of them */
    if (len > w || (len > 0 && label[len - 1] == ' '))
        return 0;
    for (size_t i = 0; i < n; i++) {
        const char *s = (const char *)p->data + i * w;
        if (memcmp(s, label, len) != 0)
            continue;
        size_t k = len;
        while (k < w && (s[k] == ' ' || s[k] == '\0'))
            k++;
        if (k == w)
            return 1;
    }
    return 0;
}

static int is_output_channel(const label_rules *r, const char *label)
{
    for (size_t i = 0; i < 6; i++)
        if (listed_in(r->lists[i], label))
            return 1;
    return 0;
}

/* The label without its subject prefix: a prefix from SUBJECTS:LABEL_PREFIXES
 * when one matches, else everything up to the last ':'. */
static const char *strip_prefix(const label_rules *r, const char *label)
{
    char prefix[256];
    for (size_t i = 0;; i++) {
        if (ofm_c3d_param_string_of(r->prefixes, i, prefix, sizeof prefix) != 0)
            break;
        size_t n = strlen(prefix);
        if (n > 0 && strncmp(label, prefix, n) == 0 && label[n])
            return label + n;
        if (i > 10000)
            break;
    }
    const char *colon = strrchr(label, ':');
    return colon && colon[1] ? colon + 1 : label;
}

int ofm_trial_from_c3d(const ofm_c3d *c, const char *source, ofm_trial **out,
                       ofm_error *err)
{
    return ofm_trial_from_c3d_frames(c, source, 0, c ? c->nframes : 0, out,
                                     err);
}

/* mm per POINT:UNITS unit of c; OFM_EFORMAT (naming src) when unknown. */
static int c3d_scale(const ofm_c3d *c, const char *src, double *scale,
                     ofm_error *err)
{
    char units[64] = "";
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    /* leading blanks are as meaningless as trailing ones */
    const char *u = units;
    while (*u == ' ')
        u++;
    *scale = ofm_units_mm(u);
    if (*scale == 0.0)
        return ofm_error_set(err, OFM_EFORMAT,
                             "%s: POINT:UNITS '%s' is not m, cm or mm", src, u);
    return OFM_OK;
}

/* Marker name of point p of c, or NULL when p is not a marker (no label,
 * or a model output channel). */
static const char *marker_name(const ofm_c3d *c, const label_rules *r,
                               size_t p)
{
    const char *label = c->point_labels[p];
    if (!label || !*label || is_output_channel(r, label))
        return NULL;
    return strip_prefix(r, label);
}

int ofm_trial_from_c3d_frames(const ofm_c3d *c, const char *source,
                              size_t frame0, size_t n, ofm_trial **out,
                              ofm_error *err)
{
    const char *src = source ? source : "C3D";
    *out = NULL;
    if (!c || frame0 > c->nframes || n > c->nframes - frame0)
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s: frames %zu..%zu are not in the file", src,
                             frame0, frame0 + n);
    double scale;
    int rc = c3d_scale(c, src, &scale, err);
    if (rc)
        return rc;

    ofm_trial *t = ofm_trial_new(n, c->point_rate,
                                 c->first_frame + (long)frame0);
    if (!t || (source && !(t->source = strdup(source)))) {
        ofm_trial_free(t);
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", src);
    }
    label_rules rules;
    label_rules_of(c, &rules);
    for (size_t p = 0; p < c->npoints; p++) {
        const char *name = marker_name(c, &rules, p);
        if (!name || ofm_trial_marker(t, name))
            continue; /* not a marker, or a duplicate label: the first wins */
        ofm_error e;
        double *m = ofm_trial_add_marker(t, name, &e);
        if (!m) {
            ofm_trial_free(t);
            return ofm_error_set(err, e.code, "%s: %s", src, e.msg);
        }
        for (size_t f = 0; f < n; f++) {
            const float *s = ofm_c3d_sample(c, frame0 + f, p);
            if (!ofm_c3d_marker_valid(s))
                continue; /* stays NaN */
            m[f * 3 + 0] = s[0] * scale;
            m[f * 3 + 1] = s[1] * scale;
            m[f * 3 + 2] = s[2] * scale;
        }
    }
    *out = t;
    return OFM_OK;
}

int ofm_c3d_marker_points(const ofm_c3d *c, const char *source,
                          const char *const *names, size_t n, long *idx,
                          double *mm, ofm_error *err)
{
    const char *src = source ? source : "C3D";
    for (size_t i = 0; i < n; i++)
        idx[i] = -1;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "%s: no file", src);
    int rc = c3d_scale(c, src, mm, err);
    if (rc)
        return rc;
    label_rules rules;
    label_rules_of(c, &rules);
    for (size_t p = 0; p < c->npoints; p++) {
        const char *name = marker_name(c, &rules, p);
        if (!name)
            continue;
        for (size_t i = 0; i < n; i++)
            if (idx[i] < 0 && strcmp(name, names[i]) == 0)
                idx[i] = (long)p; /* the first of duplicates */
    }
    return OFM_OK;
}

/* ---- the lab's vertical ----------------------------------------------------- */

#define Z_UP_MIN_MM 300.0  /* the pelvis above the feet, at the least */
#define Z_UP_MAX_MM 3000.0 /* and at the most: beyond, no person's markers */
#define Z_UP_FRAMES 64     /* frames read, evenly spread over the trial */

/* The markers ofm_c3d_pelvis_over_feet reads: the pelvis's first. */
static const char *const POF_NAMES[] = {"LASI", "RASI", "LPSI", "RPSI", "SACR", "LHEE",
                                        "RHEE", "LTOE", "RTOE", "LANK", "RANK"};
enum { POF_NPEL = 5, POF_N = sizeof POF_NAMES / sizeof POF_NAMES[0] };

/* Where those markers' samples are: a C3D's points (idx, mm) or a trial's
 * trajectories (tm), which hold what ofm_trial_from_c3d reads from the
 * same file, so that both give the same bits. */
typedef struct pof_src {
    const ofm_c3d *c;
    long idx[POF_N];
    double mm;
    const double *tm[POF_N];
    size_t nframes;
} pof_src;

/* Marker i's sample of frame f in mm into x; 0 where it has none. */
static int pof_sample(const pof_src *s, size_t i, size_t f, double x[3])
{
    if (s->c) {
        if (s->idx[i] < 0)
            return 0;
        const float *v = ofm_c3d_sample(s->c, f, (size_t)s->idx[i]);
        if (!ofm_c3d_marker_valid(v))
            return 0;
        for (int j = 0; j < 3; j++)
            x[j] = v[j] * s->mm;
        return 1;
    }
    const double *v = s->tm[i] ? s->tm[i] + 3 * f : NULL;
    if (!v || isnan(v[0]) || isnan(v[1]) || isnan(v[2]))
        return 0;
    for (int j = 0; j < 3; j++)
        x[j] = v[j];
    return 1;
}

/* The median over the sampled frames of each axis of the pelvis's mean
 * minus the feet's mean: a median, so that a few frames of swapped labels
 * or wild values do not decide the lab's vertical. */
static int pof_median(const pof_src *s, double d[3])
{
    double col[3][Z_UP_FRAMES];
    d[0] = d[1] = d[2] = NAN;
    size_t nf = 0, step = (s->nframes + Z_UP_FRAMES - 1) / Z_UP_FRAMES;
    for (size_t f = 0; f < s->nframes && nf < Z_UP_FRAMES; f += step) {
        double a[2][3] = {{0, 0, 0}, {0, 0, 0}}, x[3];
        size_t k[2] = {0, 0};
        for (size_t i = 0; i < POF_N; i++) {
            if (!pof_sample(s, i, f, x))
                continue;
            int g = i >= POF_NPEL;
            for (int j = 0; j < 3; j++)
                a[g][j] += x[j];
            k[g]++;
        }
        if (!k[0] || !k[1])
            continue;
        for (int j = 0; j < 3; j++)
            col[j][nf] = a[0][j] / (double)k[0] - a[1][j] / (double)k[1];
        nf++;
    }
    if (!nf)
        return -1;
    for (int j = 0; j < 3; j++)
        d[j] = ofm_median_d(col[j], nf);
    return 0;
}

int ofm_c3d_pelvis_over_feet(const ofm_c3d *c, const char *source, double d[3],
                             ofm_error *err)
{
    pof_src s;
    memset(&s, 0, sizeof s);
    d[0] = d[1] = d[2] = NAN;
    s.mm = 1.0;
    int rc = ofm_c3d_marker_points(c, source, POF_NAMES, POF_N, s.idx, &s.mm, err);
    if (rc)
        return rc;
    s.c = c;
    s.nframes = c->nframes;
    return pof_median(&s, d);
}

int ofm_trial_pelvis_over_feet(const ofm_trial *t, double d[3])
{
    pof_src s;
    memset(&s, 0, sizeof s);
    for (size_t i = 0; t && i < POF_N; i++)
        s.tm[i] = ofm_trial_marker(t, POF_NAMES[i]);
    s.nframes = t ? t->nframes : 0;
    return pof_median(&s, d);
}

/* The lab's vertical of the markers' pelvis-over-feet d: *axis 0..2
 * and *sign; 0, or -1 when they do not say (the largest axis not between
 * Z_UP_MIN_MM and Z_UP_MAX_MM: wild values are no lab's vertical). */
static int vertical_of(const double d[3], int *axis, int *sign)
{
    int up = 2;
    for (int j = 0; j < 2; j++)
        if (fabs(d[j]) > fabs(d[up]))
            up = j;
    if (!(fabs(d[up]) > Z_UP_MIN_MM && fabs(d[up]) < Z_UP_MAX_MM))
        return -1;
    *axis = up;
    *sign = d[up] > 0 ? 1 : -1;
    return 0;
}

/* The refusal of d (rc < 0: the markers do not say) for source. */
static int z_up_verdict(int rc, const double d[3], const char *source, ofm_error *err)
{
    int up, sign;
    if (rc < 0 || d[2] > Z_UP_MIN_MM || vertical_of(d, &up, &sign) != 0)
        return OFM_OK; /* Z up, or the markers do not say */
    return ofm_error_set(err, OFM_EMODEL,
                         "%s: the lab's vertical is %c%c, not +Z: the pelvis stands %.0f mm "
                         "above the feet along %c%c (%.0f mm along +Z). The models take Z as "
                         "up, as Nexus sets a lab up: turn the trial so that Z is up (ofm c3d "
                         "copy IN OUT --z-up)",
                         source ? source : "C3D", sign > 0 ? '+' : '-', "XYZ"[up],
                         fabs(d[up]), sign > 0 ? '+' : '-', "XYZ"[up], d[2]);
}

int ofm_c3d_check_z_up(const ofm_c3d *c, const char *source, ofm_error *err)
{
    double d[3];
    int rc = ofm_c3d_pelvis_over_feet(c, source, d, err);
    if (rc > 0)
        return rc;
    return z_up_verdict(rc, d, source, err);
}

int ofm_trial_check_z_up(const ofm_trial *t, ofm_error *err)
{
    double d[3];
    int rc = ofm_trial_pelvis_over_feet(t, d);
    return z_up_verdict(rc, d, t && t->source ? t->source : "trial", err);
}

int ofm_c3d_turn_z_up(ofm_c3d *c, const char *source, int *axis, int *sign, ofm_error *err)
{
    const char *src = source ? source : "C3D";
    double d[3];
    int rc = ofm_c3d_pelvis_over_feet(c, source, d, err);
    if (rc > 0)
        return rc;
    if (rc == 0 && d[2] > Z_UP_MIN_MM) { /* as ofm_c3d_check_z_up: Z is up */
        *axis = 2;
        *sign = 1;
        return OFM_OK;
    }
    if (rc < 0 || vertical_of(d, axis, sign) != 0)
        return ofm_error_set(err, OFM_EMODEL,
                             "%s: the markers do not show the lab's vertical (the pelvis LASI, "
                             "RASI, LPSI, RPSI or SACR at least %.0f mm above the feet LHEE, "
                             "RHEE, LTOE, RTOE, LANK or RANK along an axis)",
                             src, Z_UP_MIN_MM);
    ofm_c3d_param *corners = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    if (corners && corners->count && corners->type != OFM_C3D_FLOAT)
        return ofm_error_set(err, OFM_EFORMAT, "%s: FORCE_PLATFORM:CORNERS is not float: "
                             "not turned", src);
    /* new z = old up; (x, y) the other two in cyclic order, the second
     * negated with z when up was negative: a proper rotation */
    int u = *axis, a0 = (u + 1) % 3, a1 = (u + 2) % 3;
    float s = *sign > 0 ? 1.0f : -1.0f;
    label_rules rules;
    label_rules_of(c, &rules);
    for (size_t p = 0; p < c->npoints; p++) {
        const char *label = c->point_labels[p];
        if (label && is_output_channel(&rules, label))
            continue; /* angles, moments ...: not positions in the lab */
        for (size_t f = 0; f < c->nframes; f++) {
            float *v = ofm_c3d_sample(c, f, p);
            float x = v[a0], y = v[a1], z = v[u];
            v[0] = x, v[1] = s * y, v[2] = s * z;
        }
    }
    for (size_t i = 0; corners && i + 2 < corners->count; i += 3) {
        float *v = (float *)corners->data + i;
        float x = v[a0], y = v[a1], z = v[u];
        v[0] = x, v[1] = s * y, v[2] = s * z;
    }
    return OFM_OK;
}

/* ---- a C3D straight into the model's point arrays ------------------------ */

int ofm_pts_load_c3d(ofm_pts *p, const ofm_c3d *c, const char *source,
                     size_t frame0, ofm_error *err)
{
    const char *src = source ? source : "C3D";
    size_t n = p->nframes;
    if (!c || frame0 > c->nframes || n > c->nframes - frame0)
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s: frames %zu..%zu are not in the file", src,
                             frame0, frame0 + n);
    double scale;
    int rc = c3d_scale(c, src, &scale, err);
    if (rc)
        return rc;
    /* which C3D point feeds which trajectory: the markers in file order
     * with the names ofm_pts_load_frames keeps (not unlabelled '*N',
     * shorter than OFM_NAMELEN); a repeated name finds the first one's
     * trajectory in p, as the trial's "first wins" does */
    size_t *from = malloc((c->npoints ? c->npoints : 1) * sizeof *from);
    double **to = malloc((c->npoints ? c->npoints : 1) * sizeof *to);
    size_t k = 0;
    if (!from || !to) {
        free(from);
        free(to);
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", src);
    }
    label_rules rules;
    label_rules_of(c, &rules);
    for (size_t q = 0; q < c->npoints; q++) {
        const char *name = marker_name(c, &rules, q);
        if (!name || name[0] == '*' || strlen(name) >= OFM_NAMELEN ||
            ofm_pts_get(p, name))
            continue;
        double *x = ofm_pts_slot(p, name, err); /* every sample set below */
        if (!x) {
            free(from);
            free(to);
            return err ? err->code : OFM_EMODEL;
        }
        from[k] = q;
        to[k++] = x;
    }
    /* frame by frame, so the samples are read in file order */
    for (size_t f = 0; f < n; f++) {
        const float *row = ofm_c3d_sample(c, frame0 + f, 0);
        for (size_t j = 0; j < k; j++) {
            const float *s = row + from[j] * 4;
            double *m = to[j] + f * 3;
            if (!ofm_c3d_marker_valid(s)) {
                m[0] = m[1] = m[2] = NAN;
                continue;
            }
            m[0] = s[0] * scale;
            m[1] = s[1] * scale;
            m[2] = s[2] * scale;
        }
    }
    free(from);
    free(to);
    return OFM_OK;
}
