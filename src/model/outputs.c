/*
 * outputs.c — the model's output channels: building, finding, CSV export and
 * storing them in a C3D the way Vicon's plug-ins do (see ofm/model.h).
 *
 * Vicon layout (checked on Default/dynamic_processed.c3d): every output is a
 * POINT channel with an empty description and residual 0 when valid (a
 * scalar as x = y = 0, z = value); its
 * label is listed in POINT:ANGLES, POINT:SCALARS or POINT:MODELED_MARKERS;
 * POINT:ANGLE_UNITS "deg", SCALAR_UNITS and MODELED_MARKER_UNITS the point
 * unit; POINT:TYPE_GROUPS pairs each list with its type name
 * ([20, 2, n] chars: "ANGLES" "ANGLE", "SCALARS" "SCALAR", ...).
 */
#include "ofm/model.h"

#include "model/model_priv.h"
#include "util/csv.h"
#include "util/fmt.h"
#include "util/outfile.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

ofm_outputs *ofm_outputs_new(size_t nframes, double rate, long first_frame,
                             ofm_version version)
{
    ofm_outputs *o = calloc(1, sizeof *o);
    if (!o)
        return NULL;
    o->nframes = nframes;
    o->rate = rate;
    o->first_frame = first_frame;
    o->version = version;
    return o;
}

static int valid_name(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n >= sizeof ((ofm_channel *)0)->name)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (!isalnum((unsigned char)s[i]) && s[i] != '_')
            return 0;
    return 1;
}

double *ofm_outputs_add(ofm_outputs *o, const char *name, ofm_output_kind kind,
                        ofm_error *err)
{
    if (!o || !valid_name(name))
        return ofm_error_set(err, OFM_EUSAGE, "outputs: bad channel name '%s'",
                             name ? name : ""), (double *)NULL;
    if (kind < OFM_OUT_ANGLE || kind > OFM_OUT_POWER)
        return ofm_error_set(err, OFM_EUSAGE, "outputs: %s: bad kind %d", name,
                             (int)kind), (double *)NULL;
    if (ofm_outputs_find(o, name))
        return ofm_error_set(err, OFM_EUSAGE, "outputs: channel %s twice", name),
               (double *)NULL;
    size_t n = o->nframes * 3;
    if (o->nframes > (size_t)-1 / 3 / sizeof(double))
        return ofm_error_set(err, OFM_ENOMEM, "outputs: too many frames"),
               (double *)NULL;
    double *xyz = malloc((n ? n : 1) * sizeof *xyz);
    ofm_channel *ch = realloc(o->channels, (o->nchannels + 1) * sizeof *ch);
    if (ch)
        o->channels = ch;
    if (!xyz || !ch) {
        free(xyz);
        return ofm_error_set(err, OFM_ENOMEM, "outputs: out of memory"),
               (double *)NULL;
    }
    for (size_t i = 0; i < n; i++)
        xyz[i] = NAN;
    ofm_channel *c = &o->channels[o->nchannels++];
    memset(c, 0, sizeof *c);
    memcpy(c->name, name, strlen(name) + 1);
    c->kind = kind;
    c->xyz = xyz;
    return xyz;
}

const ofm_channel *ofm_outputs_find(const ofm_outputs *o, const char *name)
{
    if (!o || !name)
        return NULL;
    /* the first two characters before strcmp: they differ for most pairs
     * (side, segment), and ofm_outputs_add() searches every channel so far
     * (about 3,300 comparisons a trial); name[1] is read only when name[0]
     * is not the terminator */
    const char c0 = name[0], c1 = c0 ? name[1] : '\0';
    for (size_t i = 0; i < o->nchannels; i++) {
        const char *s = o->channels[i].name;
        if (s[0] != c0 || (c0 && s[1] != c1))
            continue;
        if (strcmp(s, name) == 0)
            return &o->channels[i];
    }
    return NULL;
}

void ofm_outputs_free(ofm_outputs *o)
{
    if (!o)
        return;
    for (size_t i = 0; i < o->nchannels; i++)
        free(o->channels[i].xyz);
    free(o->channels);
    ofm_quality_free(o->quality);
    free(o);
}

/* ---- CSV ------------------------------------------------------------------ */

int ofm_outputs_csv_header(FILE *f, const ofm_outputs *o)
{
    fputs("frame", f);
    for (size_t c = 0; c < o->nchannels; c++) {
        const char *n = o->channels[c].name;
        if (o->channels[c].kind == OFM_OUT_BONE)
            continue; /* the bones are the C3D's only */
        int scalar = o->channels[c].kind == OFM_OUT_SCALAR; /* one value: one column */
        static const char *const axis[3] = {"_X", "_Y", "_Z"};
        for (int k = scalar ? 2 : 0; k < 3; k++) {
            char cell[sizeof o->channels[c].name + 4];
            snprintf(cell, sizeof cell, "%s%s", n, scalar ? "" : axis[k]);
            fputc(',', f);
            ofm_csv_cell(f, cell); /* a calibration's point names are the user's */
        }
    }
    return fputc('\n', f) == EOF ? -1 : 0;
}

/* The cells of frame i of channels [0, nch) of o (",v" each, an empty
 * cell for no value) at buf + len; returns the new length. The caller has
 * made room for every cell (ofm_outputs_csv_cells_size's bound), or room
 * is checked once a channel when f is given (the buffer flushed to f). */
static inline size_t frame_cells(FILE *f, char *buf, size_t size, size_t len,
                          const ofm_outputs *o, size_t nch, size_t i)
{
    for (size_t c = 0; c < nch; c++) {
        const ofm_channel *ch = &o->channels[c];
        int k = ch->kind == OFM_OUT_SCALAR ? 2 : ch->kind == OFM_OUT_BONE ? 3 : 0;
        if (k == 3)
            continue; /* the C3D's only */
        /* room for the channel's three cells, checked once */
        if (f && size - len < 3 * (OFM_FMT_G_SIZE + 1) + 2) {
            fwrite(buf, 1, len, f);
            len = 0;
        }
        const double *x = ch->xyz + i * 3;
        for (; k < 3; k++) {
            buf[len++] = ','; /* empty cell = no value */
            if (isfinite(x[k]))
                len += ofm_fmt_g(buf + len, x[k], 9);
        }
    }
    return len;
}

/* Rows are built in a buffer on the stack (flushed whenever fewer than a
 * cell's worth of bytes are left) with ofm_fmt_g, which writes what
 * fprintf's "%.9g" writes, several times faster. Channels [0, nown) are
 * formatted here; then frame i's cells of tail, when given. With cells:
 * only the cells of frames [i0, i0 + n), into cells (cells_end[i - i0]
 * where frame i's end; room made by the caller), and their length is
 * returned; else 0, or 1 on a write error. One function for both, so that
 * the formatting is inlined at one place. */
static size_t csv_rows(FILE *f, char *cells, size_t *cells_end, const ofm_outputs *o,
                       size_t nown, size_t i0, size_t n, const char *tail,
                       const size_t *tail_end)
{
    char stack[8192];
    char *buf = cells ? cells : stack;
    size_t len = 0;
    for (size_t i = i0; i < i0 + n && i < o->nframes; i++) {
        if (cells) {
            cells_end[i - i0] = len = frame_cells(NULL, buf, 0, len, o, nown, i);
            continue;
        }
        len += ofm_fmt_long(buf + len, o->first_frame + (long)i);
        len = frame_cells(f, buf, sizeof stack, len, o, nown, i);
        if (tail) {
            size_t t0 = i ? tail_end[i - 1] : 0, tn = tail_end[i] - t0;
            if (sizeof stack - len < tn + 1) {
                fwrite(buf, 1, len, f);
                len = 0;
            }
            if (tn + 1 > sizeof stack) {
                fwrite(tail + t0, 1, tn, f);
                tn = 0;
            } else {
                memcpy(buf + len, tail + t0, tn);
            }
            len += tn;
        }
        buf[len++] = '\n';
        if (sizeof stack - len < OFM_FMT_G_SIZE + 26) {
            fwrite(buf, 1, len, f);
            len = 0;
        }
    }
    if (cells)
        return len;
    if (len)
        fwrite(buf, 1, len, f);
    return ferror(f) ? 1 : 0;
}

int ofm_outputs_csv_rows(FILE *f, const ofm_outputs *o, size_t i0, size_t n)
{
    return csv_rows(f, NULL, NULL, o, o->nchannels, i0, n, NULL, NULL) ? -1 : 0;
}

int ofm_outputs_csv_rows_tail(FILE *f, const ofm_outputs *o, size_t nown, size_t i0,
                              size_t n, const char *tail, const size_t *tail_end)
{
    return csv_rows(f, NULL, NULL, o, nown < o->nchannels ? nown : o->nchannels, i0, n,
                    tail, tail_end) ? -1 : 0;
}

size_t ofm_outputs_csv_rows_mem(char *buf, const ofm_outputs *o, size_t nown, size_t i0,
                                size_t n, const char *tail, const size_t *tail_end)
{
    size_t len = 0;
    if (nown > o->nchannels)
        nown = o->nchannels;
    for (size_t i = i0; i < i0 + n && i < o->nframes; i++) {
        len += ofm_fmt_long(buf + len, o->first_frame + (long)i);
        len = frame_cells(NULL, buf, 0, len, o, nown, i);
        if (tail) {
            size_t t0 = i ? tail_end[i - 1] : 0, tn = tail_end[i] - t0;
            memcpy(buf + len, tail + t0, tn);
            len += tn;
        }
        buf[len++] = '\n';
    }
    return len;
}

size_t ofm_outputs_csv_cells_size(const ofm_outputs *o, size_t n)
{
    size_t cells = 0;
    for (size_t c = 0; c < o->nchannels; c++) {
        ofm_output_kind k = o->channels[c].kind;
        cells += k == OFM_OUT_BONE ? 0 : k == OFM_OUT_SCALAR ? 1 : 3;
    }
    if (cells && n > (size_t)-1 / cells / (OFM_FMT_G_SIZE + 1))
        return (size_t)-1;
    return n * cells * (OFM_FMT_G_SIZE + 1);
}

size_t ofm_outputs_csv_cells(const ofm_outputs *o, size_t n, char *buf, size_t *end)
{
    return csv_rows(NULL, buf, end, o, o->nchannels, 0, n, NULL, NULL);
}

int ofm_outputs_write_csv(const ofm_outputs *o, const char *path,
                          ofm_error *err)
{
    if (!o)
        return ofm_error_set(err, OFM_EUSAGE, "%s: no outputs", path);
    outfile out;
    int rc = outfile_open(&out, path, err);
    if (rc)
        return rc;
    ofm_outputs_csv_header(out.f, o);
    ofm_outputs_csv_rows(out.f, o, 0, o->nframes);
    return outfile_commit(&out, err);
}

/* ---- C3D ------------------------------------------------------------------ */

typedef struct strlist {
    char **v;
    size_t n;
} strlist;

static void strlist_free(strlist *l)
{
    for (size_t i = 0; i < l->n; i++)
        free(l->v[i]);
    free(l->v);
    l->v = NULL;
    l->n = 0;
}

static int strlist_push(strlist *l, const char *s)
{
    char **nv = realloc(l->v, (l->n + 1) * sizeof *nv);
    if (!nv)
        return -1;
    l->v = nv;
    size_t len = strlen(s) + 1;
    char *d = malloc(len);
    if (!d)
        return -1;
    memcpy(d, s, len);
    l->v[l->n++] = d;
    return 0;
}

static long strlist_find(const strlist *l, const char *s)
{
    for (size_t i = 0; i < l->n; i++)
        if (strcmp(l->v[i], s) == 0)
            return (long)i;
    return -1;
}

/* Every string of a char parameter (any number of dimensions). */
static int read_list(const ofm_c3d *c, const char *name, strlist *l)
{
    char buf[256];
    const ofm_c3d_param *p = ofm_c3d_find_param(c, "POINT", name);
    if (!p || p->type != OFM_C3D_CHAR)
        return 0;
    if (p->ndim >= 2 && p->count == 0)
        return 0; /* [30, 0]: an empty list */
    for (size_t i = 0; ofm_c3d_param_string(c, "POINT", name, i, buf, sizeof buf) == 0; i++)
        if (strlist_push(l, buf) != 0)
            return -1;
    /* a 1-d "" parameter is an empty list, not one empty label */
    if (p->ndim <= 1 && l->n == 1 && !l->v[0][0])
        strlist_free(l);
    return 0;
}

/* (OFM_OUT_BONE, 4, is in no list, as Vicon writes its bones) */
enum { NKINDS = OFM_OUT_POWER + 1 };
static const char *const KIND_LIST[NKINDS] = {NULL, "ANGLES", "SCALARS", "MODELED_MARKERS",
                                              NULL, "FORCES", "MOMENTS", "POWERS"};
static const char *const KIND_TYPE[NKINDS] = {NULL, "ANGLE", "SCALAR", "MODELED_MARKER",
                                              NULL, "FORCE", "MOMENT", "POWER"};
/* the kinetic kinds' units are Vicon's labels (its values are per kg) */
static const char *const KIND_UNIT_VALUE[NKINDS] = {NULL, "deg", NULL, NULL,
                                                    NULL, "N", "Nmm", "W"};
static const char *const KIND_UNITS[NKINDS] = {NULL, "ANGLE_UNITS", "SCALAR_UNITS",
                                               "MODELED_MARKER_UNITS", NULL,
                                               "FORCE_UNITS", "MOMENT_UNITS",
                                               "POWER_UNITS"};

/* Update POINT:<list> for one kind: add our channels of that kind, drop our
 * channels of another kind (a label belongs to one list). */
static int update_list(ofm_c3d *c, const ofm_outputs *o, int kind, ofm_error *err)
{
    strlist l = {NULL, 0}, keep = {NULL, 0};
    int rc = OFM_OK, any = 0;
    if (read_list(c, KIND_LIST[kind], &l) != 0)
        goto oom;
    for (size_t i = 0; i < l.n; i++) {
        const ofm_channel *ch = ofm_outputs_find(o, l.v[i]);
        if (ch && (int)ch->kind != kind)
            continue;
        if (strlist_push(&keep, l.v[i]) != 0)
            goto oom;
    }
    for (size_t i = 0; i < o->nchannels; i++) {
        if ((int)o->channels[i].kind != kind)
            continue;
        any = 1;
        if (strlist_find(&keep, o->channels[i].name) < 0 &&
            strlist_push(&keep, o->channels[i].name) != 0)
            goto oom;
    }
    if (any || keep.n != l.n)
        rc = ofm_c3d_set_strings(c, "POINT", KIND_LIST[kind], keep.n,
                                 (const char *const *)keep.v, err);
    strlist_free(&l);
    strlist_free(&keep);
    return rc;
oom:
    strlist_free(&l);
    strlist_free(&keep);
    return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory");
}

/* POINT:TYPE_GROUPS: pairs (list name, type name); ours added when absent. */
static int update_type_groups(ofm_c3d *c, const int used[NKINDS], ofm_error *err)
{
    strlist l = {NULL, 0};
    if (read_list(c, "TYPE_GROUPS", &l) != 0)
        return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory");
    if (l.n % 2)
        strlist_free(&l); /* not pairs: rebuild it */
    int changed = 0;
    for (int k = 1; k < NKINDS; k++) {
        if (!used[k] || !KIND_LIST[k])
            continue;
        int found = 0;
        for (size_t i = 0; i + 1 < l.n; i += 2)
            if (strcmp(l.v[i], KIND_LIST[k]) == 0)
                found = 1;
        if (!found) {
            if (strlist_push(&l, KIND_LIST[k]) || strlist_push(&l, KIND_TYPE[k])) {
                strlist_free(&l);
                return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory");
            }
            changed = 1;
        }
    }
    int rc = OFM_OK;
    if (changed) {
        size_t w = 20; /* Vicon's width */
        for (size_t i = 0; i < l.n; i++)
            if (strlen(l.v[i]) > w)
                w = strlen(l.v[i]);
        char *buf = malloc(w * l.n);
        if (!buf) {
            strlist_free(&l);
            return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory");
        }
        memset(buf, ' ', w * l.n);
        for (size_t i = 0; i < l.n; i++)
            memcpy(buf + i * w, l.v[i], strlen(l.v[i]));
        int dims[3] = {(int)w, 2, (int)(l.n / 2)};
        rc = ofm_c3d_set_param(c, "POINT", "TYPE_GROUPS", NULL, OFM_C3D_CHAR, 3,
                               dims, buf, err);
        free(buf);
    }
    strlist_free(&l);
    return rc;
}

static int set_units_if_absent(ofm_c3d *c, const char *name, const char *units,
                               ofm_error *err)
{
    if (ofm_c3d_find_param(c, "POINT", name))
        return OFM_OK;
    const char *v[1] = {units};
    return ofm_c3d_set_strings(c, "POINT", name, 1, v, err);
}

/* Which component of a scalar channel holds the value: the one with the
 * most finite non-zero samples (Z for the model's own, as Vicon's; a
 * channel filled another way is still stored right). Ties go to X. */
static int scalar_component(const ofm_channel *ch, size_t nframes)
{
    size_t count[3] = {0, 0, 0};
    for (size_t i = 0; i < nframes; i++)
        for (int k = 0; k < 3; k++) {
            double v = ch->xyz[i * 3 + k];
            count[k] += isfinite(v) && v != 0.0;
        }
    int best = 0;
    for (int k = 1; k < 3; k++)
        if (count[k] > count[best])
            best = k;
    return best;
}

/* Sample of frame i of a channel as a C3D point sample s[4] (Vicon's
 * layout, see ofm_outputs_to_c3d); sk: the scalar's component. */
static void channel_sample(const ofm_channel *ch, size_t i, int sk,
                           double scale, float *s)
{
    const double *v = ch->xyz + i * 3;
    s[0] = s[1] = s[2] = 0.0f;
    s[3] = -1.0f;
    if (ch->kind == OFM_OUT_SCALAR) {
        if (!isfinite(v[sk]))
            return;
        s[2] = (float)v[sk]; /* Vicon: (0, 0, value) */
        s[3] = 0.0f;
        return;
    }
    if (!((v[0] - v[0]) + (v[1] - v[1]) + (v[2] - v[2]) == 0.0))
        return; /* v - v is NaN unless v is finite */
    for (int k = 0; k < 3; k++)
        s[k] = (float)(v[k] * scale);
    s[3] = 0.0f;
}

static double channel_scale(const ofm_channel *ch, double mm)
{
    return ch->kind == OFM_OUT_MARKER || ch->kind == OFM_OUT_BONE ? 1.0 / mm : 1.0;
}

static void store_channel(ofm_c3d *c, const ofm_outputs *o, const ofm_channel *ch,
                          size_t p, double mm)
{
    long shift = o->first_frame - c->first_frame;
    int sk = ch->kind == OFM_OUT_SCALAR ? scalar_component(ch, o->nframes) : 0;
    for (size_t f = 0; f < c->nframes; f++) {
        float *s = ofm_c3d_sample(c, f, p);
        long i = (long)f - shift;
        s[0] = s[1] = s[2] = 0.0f;
        s[3] = -1.0f;
        if (i >= 0 && (size_t)i < o->nframes)
            channel_sample(ch, (size_t)i, sk, channel_scale(ch, mm), s);
    }
}

/* channel_sample over frames [i0, i0 + n) of a channel, one kind per
 * loop (the kind and scale tested once, not per sample), into s with
 * `stride` floats between frames */
static void channel_samples(const ofm_channel *ch, size_t nframes, size_t i0, size_t n,
                            double mm, float *s, size_t stride)
{
    if (ch->kind == OFM_OUT_SCALAR) {
        const double *v = ch->xyz + i0 * 3 + scalar_component(ch, nframes);
        for (size_t i = 0; i < n; i++, v += 3, s += stride) {
            int ok = isfinite(*v);
            s[0] = s[1] = 0.0f;
            s[2] = ok ? (float)*v : 0.0f; /* Vicon: (0, 0, value) */
            s[3] = ok ? 0.0f : -1.0f;
        }
        return;
    }
    const double scale = channel_scale(ch, mm);
    const double *v = ch->xyz + i0 * 3;
    for (size_t i = 0; i < n; i++, v += 3, s += stride) {
        if ((v[0] - v[0]) + (v[1] - v[1]) + (v[2] - v[2]) == 0.0) { /* finite */
            s[0] = (float)(v[0] * scale);
            s[1] = (float)(v[1] * scale);
            s[2] = (float)(v[2] * scale);
            s[3] = 0.0f;
        } else {
            s[0] = s[1] = s[2] = 0.0f;
            s[3] = -1.0f;
        }
    }
}

void ofm_outputs_samples(const ofm_outputs *o, size_t i0, size_t n, double mm,
                         float *samples)
{
    if (i0 >= o->nframes)
        return;
    if (n > o->nframes - i0)
        n = o->nframes - i0;
    for (size_t c = 0; c < o->nchannels; c++)
        channel_samples(&o->channels[c], o->nframes, i0, n, mm, samples + c * 4,
                        o->nchannels * 4);
}

static int cmp_name_ptr(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* Every kind valid and no name twice (names sorted: n log n, where
 * comparing every pair was 11,000 strcmp calls a walking trial). */
static int check_channels(const ofm_outputs *o, ofm_error *err)
{
    for (size_t i = 0; i < o->nchannels; i++) {
        const ofm_channel *ch = &o->channels[i];
        if (ch->kind < OFM_OUT_ANGLE || ch->kind > OFM_OUT_POWER)
            return ofm_error_set(err, OFM_EUSAGE, "outputs: %s: bad kind %d",
                                 ch->name, (int)ch->kind);
    }
    if (o->nchannels < 2)
        return OFM_OK;
    const char **names = malloc(o->nchannels * sizeof *names);
    if (!names)
        return ofm_error_set(err, OFM_ENOMEM, "outputs: out of memory");
    for (size_t i = 0; i < o->nchannels; i++)
        names[i] = o->channels[i].name;
    qsort(names, o->nchannels, sizeof *names, cmp_name_ptr);
    int rc = OFM_OK;
    for (size_t i = 1; i < o->nchannels && rc == OFM_OK; i++)
        if (strcmp(names[i - 1], names[i]) == 0)
            rc = ofm_error_set(err, OFM_EUSAGE, "outputs: %s: duplicate name",
                               names[i]);
    free(names);
    return rc;
}

/* Append every channel the C3D lacks in one go (each append re-lays all
 * samples, so one call instead of one per channel). */
static int add_missing_channels(ofm_c3d *c, const ofm_outputs *o,
                                ofm_error *err)
{
    const char **names = malloc((o->nchannels ? o->nchannels : 1) * sizeof *names);
    if (!names)
        return ofm_error_set(err, OFM_ENOMEM, "outputs: out of memory");
    size_t n = 0;
    int rc = OFM_OK;
    for (size_t i = 0; i < o->nchannels; i++)
        if (ofm_c3d_point_index(c, o->channels[i].name) < 0)
            names[n++] = o->channels[i].name;
    if (n && ofm_c3d_add_points(c, n, names, NULL, err) < 0)
        rc = err ? err->code : OFM_ENOMEM;
    free(names);
    return rc;
}

int ofm_outputs_declare_c3d(const ofm_outputs *o, ofm_c3d *c, ofm_error *err)
{
    int rc;
    double mm;
    char units[64];
    if (!o || !c)
        return ofm_error_set(err, OFM_EUSAGE, "outputs_to_c3d: nothing to store");
    if ((rc = check_channels(o, err)) || (rc = ofm_c3d_point_mm(c, &mm, err)))
        return rc;
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    int used[NKINDS] = {0};
    for (size_t i = 0; i < o->nchannels; i++)
        used[o->channels[i].kind] = 1;
    /* the kinetic lists only when the outputs hold such channels: an
     * output without them keeps its bytes */
    for (int k = 1; k < NKINDS; k++)
        if (KIND_LIST[k] && (k <= OFM_OUT_MARKER || used[k]) &&
            (rc = update_list(c, o, k, err)) != 0)
            return rc;
    const char *pu = units[0] ? units : "mm";
    for (int k = 1; k < NKINDS; k++)
        if (used[k] && KIND_UNITS[k] &&
            (rc = set_units_if_absent(c, KIND_UNITS[k],
                                      KIND_UNIT_VALUE[k] ? KIND_UNIT_VALUE[k] : pu,
                                      err)) != 0)
            return rc;
    if (!units[0] && (rc = set_units_if_absent(c, "UNITS", "mm", err)) != 0)
        return rc;
    return update_type_groups(c, used, err);
}

int ofm_outputs_to_c3d(const ofm_outputs *o, ofm_c3d *c, ofm_error *err)
{
    if (!o || !c)
        return ofm_error_set(err, OFM_EUSAGE, "outputs_to_c3d: nothing to store");
    long last = o->first_frame + (long)o->nframes - 1;
    long clast = c->first_frame + (long)c->nframes - 1;
    if (o->nframes && (o->first_frame < c->first_frame || last > clast))
        return ofm_error_set(err, OFM_EUSAGE,
                             "outputs cover frames %ld-%ld but the C3D holds "
                             "frames %ld-%ld", o->first_frame, last,
                             c->first_frame, clast);
    if (o->rate > 0 && c->point_rate > 0 &&
        fabs(o->rate - c->point_rate) > 1e-6 * c->point_rate)
        return ofm_error_set(err, OFM_EUSAGE, "outputs at %g Hz cannot go into a "
                             "C3D at %g Hz", o->rate, c->point_rate);
    int rc;
    double mm;
    if ((rc = ofm_c3d_point_mm(c, &mm, err)) ||
        (rc = check_channels(o, err)) || (rc = add_missing_channels(c, o, err)))
        return rc;
    for (size_t i = 0; i < o->nchannels; i++) {
        const ofm_channel *ch = &o->channels[i];
        store_channel(c, o, ch, (size_t)ofm_c3d_point_index(c, ch->name), mm);
    }
    rc = ofm_outputs_declare_c3d(o, c, err);
    if (rc == OFM_OK && o->quality)
        rc = ofm_quality_to_c3d(o->quality, c, err);
    return rc;
}
