/*
 * c3d_write.c — serialize an ofm_c3d as an Intel, float-data C3D file.
 *
 * The parameters that mirror the model (POINT:USED, FRAMES, DATA_START,
 * SCALE, RATE, LABELS.., DESCRIPTIONS.., ANALOG:USED, LABELS.., RATE and
 * TRIAL:ACTUAL_START/END_FIELD for long trials) are generated from the
 * model on the fly and replace the stored ones, so the header and the
 * parameter section always agree. The model itself is not modified.
 *
 * Memory: the header and parameter section are built in a buffer (small);
 * the file writers then encode the data section about 1 MB of frames at a
 * time straight to the FILE, so a long trial is never held twice.
 * ofm_c3d_write_with() adds point channels whose samples a callback fills
 * block by block while they are written.
 */
#include "c3d/c3d_priv.h"
#include "platform/platform.h"
#include "util/outfile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- output buffer ---------------------------------------------------------- */

typedef struct wbuf {
    uint8_t *b;
    size_t len, cap;
    int oom;
} wbuf;

static uint8_t *wb_grow(wbuf *w, size_t n)
{
    if (w->oom)
        return NULL;
    if (n > SIZE_MAX - w->len) {
        w->oom = 1;
        return NULL;
    }
    if (w->len + n > w->cap) {
        size_t nc = w->cap ? w->cap : 4096;
        while (nc < w->len + n)
            nc = nc > SIZE_MAX / 2 ? w->len + n : nc * 2;
        uint8_t *nb = realloc(w->b, nc);
        if (!nb) {
            w->oom = 1;
            return NULL;
        }
        w->b = nb;
        w->cap = nc;
    }
    uint8_t *p = w->b + w->len;
    w->len += n;
    return p;
}

static void put_u8(wbuf *w, int v)
{
    uint8_t *p = wb_grow(w, 1);
    if (p)
        *p = (uint8_t)v;
}

static void put_u16_at(uint8_t *p, unsigned v)
{
    p[0] = (uint8_t)(v & 0xff);
    p[1] = (uint8_t)(v >> 8 & 0xff);
}

static void put_f32_at(uint8_t *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    /* little-endian host (the compiler folds the test): the bytes as they
     * are, one 32-bit store; the shifts below were the encoder's largest
     * cost when the compiler did not merge them */
    const uint32_t probe = 1;
    uint8_t first;
    memcpy(&first, &probe, 1);
    if (first == 1) {
        memcpy(p, &u, sizeof u);
        return;
    }
    const uint8_t b[4] = {(uint8_t)u, (uint8_t)(u >> 8), (uint8_t)(u >> 16),
                          (uint8_t)(u >> 24)};
    memcpy(p, b, sizeof b);
}

static void put_bytes(wbuf *w, const void *s, size_t n)
{
    uint8_t *p = wb_grow(w, n);
    if (p && n)
        memcpy(p, s, n);
}

/* ---- generated parameters ----------------------------------------------------- */

typedef struct gparam {
    const char *group;
    char name[32];
    ofm_c3d_type type;
    int ndim;
    int dims[2];
    void *data;     /* owned */
    const char *desc;
} gparam;

typedef struct gen {
    gparam *p;
    size_t n, cap;
    int oom;
    size_t data_start_at; /* write_params: where POINT:DATA_START's value went (0: not written) */
    ofm_c3d_type data_start_type;
} gen;

static gparam *gen_add(gen *g, const char *group, const char *name,
                       ofm_c3d_type type, int ndim, int d0, int d1, size_t bytes)
{
    if (g->n == g->cap) {
        size_t nc = g->cap ? g->cap * 2 : 16;
        gparam *np = realloc(g->p, nc * sizeof *np);
        if (!np) {
            g->oom = 1;
            return NULL;
        }
        g->p = np;
        g->cap = nc;
    }
    gparam *p = &g->p[g->n];
    memset(p, 0, sizeof *p);
    p->data = calloc(1, bytes ? bytes : 1);
    if (!p->data) {
        g->oom = 1;
        return NULL;
    }
    g->n++;
    p->group = group;
    snprintf(p->name, sizeof p->name, "%s", name);
    p->type = type;
    p->ndim = ndim;
    p->dims[0] = d0;
    p->dims[1] = d1;
    return p;
}

static void gen_free(gen *g)
{
    for (size_t i = 0; i < g->n; i++)
        free(g->p[i].data);
    free(g->p);
}

/* A count as the stored parameter's type when it fits, else float. */
static void gen_count(gen *g, const ofm_c3d *c, const char *group,
                      const char *name, double v)
{
    const ofm_c3d_param *old = ofm_c3d_find_param(c, group, name);
    int ndim = old && old->ndim == 1 && old->count == 1 ? 1 : 0;
    int asfloat = (old && old->type == OFM_C3D_FLOAT) || v > 65535;
    gparam *p = gen_add(g, group, name, asfloat ? OFM_C3D_FLOAT : OFM_C3D_INT16,
                        ndim, 1, 0, 4);
    if (!p)
        return;
    if (asfloat) {
        float f = (float)v;
        memcpy(p->data, &f, 4);
    } else {
        /* Counts up to 65535 are stored as the unsigned bit pattern. */
        int16_t s = (int16_t)(uint16_t)v;
        memcpy(p->data, &s, 2);
    }
}

static void gen_float(gen *g, const ofm_c3d *c, const char *group,
                      const char *name, float v)
{
    const ofm_c3d_param *old = ofm_c3d_find_param(c, group, name);
    int ndim = old && old->ndim == 1 && old->count == 1 ? 1 : 0;
    gparam *p = gen_add(g, group, name, OFM_C3D_FLOAT, ndim, 1, 0, 4);
    if (p)
        memcpy(p->data, &v, 4);
}

/* 1 when the stored char parameter holds strings s[0..m) (trimmed): files
 * often carry more labels than points, or fewer descriptions (the rest
 * read as ""); both are kept as they are. */
static int same_strings(const ofm_c3d_param *p, char *const *s, size_t m)
{
    if (!p || p->type != OFM_C3D_CHAR || p->ndim < 1 || p->ndim > 2)
        return 0;
    size_t w = (size_t)p->dims[0];
    size_t sc = p->ndim == 2 ? (size_t)p->dims[1] : 1;
    if (sc > 255 && m < 255)
        return 0;
    for (size_t i = 0; i < m; i++) {
        size_t l = s[i] ? strlen(s[i]) : 0, k = 0;
        const char *d = (const char *)p->data;
        if (i < sc) {
            d += i * w;
            while (k < w && d[k] != '\0')
                k++;
            while (k > 0 && (d[k - 1] == ' ' || d[k - 1] == '\0'))
                k--;
        }
        if (k != l || (l && memcmp(d, s[i], l) != 0))
            return 0;
    }
    return 1;
}

/* LABELS, LABELS2, ...: at most 255 strings each. A stored parameter that
 * already holds the same strings is written back byte for byte. */
static void gen_strings(gen *g, const ofm_c3d *c, const char *group,
                        const char *base, char *const *s, size_t n)
{
    size_t part = 0;
    for (size_t i0 = 0; i0 < n || i0 == 0; i0 += 255, part++) {
        size_t m = n - i0 < 255 ? n - i0 : 255, w = 1;
        char name[32];
        if (part == 0)
            snprintf(name, sizeof name, "%s", base);
        else
            snprintf(name, sizeof name, "%s%zu", base, part + 1);
        const ofm_c3d_param *old = ofm_c3d_find_param(c, group, name);
        if (same_strings(old, s ? s + i0 : NULL, m)) {
            size_t bytes = old->count;
            gparam *p = gen_add(g, group, name, OFM_C3D_CHAR, old->ndim, old->dims[0],
                                old->ndim == 2 ? old->dims[1] : 0, bytes);
            if (!p)
                return;
            if (bytes)
                memcpy(p->data, old->data, bytes);
            if (n == 0)
                break;
            continue;
        }
        if (old && old->type == OFM_C3D_CHAR && old->ndim >= 1)
            w = (size_t)old->dims[0];   /* keep the file's field width */
        for (size_t i = 0; i < m; i++) {
            size_t l = s[i0 + i] ? strlen(s[i0 + i]) : 0;
            if (l > w)
                w = l;
        }
        if (w > 255)
            w = 255;
        if (w == 0)
            w = 1;
        gparam *p = gen_add(g, group, name, OFM_C3D_CHAR, 2, (int)w, (int)m, w * m);
        if (!p)
            return;
        memset(p->data, ' ', w * m);
        for (size_t i = 0; i < m; i++) {
            size_t l = s[i0 + i] ? strlen(s[i0 + i]) : 0;
            if (l)
                memcpy((char *)p->data + i * w, s[i0 + i], l > w ? w : l);
        }
        if (n == 0)
            break;
    }
}

/* 1 when name is base followed by digits >= 2 (LABELS2, ...). */
static int is_continuation(const char *name, const char *base)
{
    size_t n = strlen(base);
    for (size_t i = 0; i < n; i++) {
        char a = name[i], b = base[i];
        if (a >= 'a' && a <= 'z')
            a = (char)(a - 'a' + 'A');
        if (a != b)
            return 0;
    }
    if (!name[n])
        return 0;
    for (const char *p = name + n; *p; p++)
        if (*p < '0' || *p > '9')
            return 0;
    return 1;
}

static int same_name(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        int x = *a >= 'a' && *a <= 'z' ? *a - 32 : *a;
        int y = *b >= 'a' && *b <= 'z' ? *b - 32 : *b;
        if (x != y)
            return 0;
    }
    return *a == *b;
}

static const gparam *gen_find(const gen *g, const char *group, const char *name)
{
    for (size_t i = 0; i < g->n; i++)
        if (same_name(g->p[i].group, group) && same_name(g->p[i].name, name))
            return &g->p[i];
    return NULL;
}

/* Stored parameters the generator replaces or drops. */
static int generated_elsewhere(const gen *g, const char *group, const char *name)
{
    if (gen_find(g, group, name))
        return 1;
    if (same_name(group, "POINT") &&
        (is_continuation(name, "LABELS") || is_continuation(name, "DESCRIPTIONS")))
        return 1;
    if (same_name(group, "ANALOG") && is_continuation(name, "LABELS"))
        return 1;
    return 0;
}

static void build_generated(gen *g, const ofm_c3d *c, size_t data_start)
{
    float scale = c->point_scale == 0.0f || !isfinite(c->point_scale)
                      ? -1.0f : -fabsf(c->point_scale);
    gen_count(g, c, "POINT", "USED", (double)c->npoints);
    gen_count(g, c, "POINT", "FRAMES", (double)c->nframes);
    gen_count(g, c, "POINT", "DATA_START", (double)data_start);
    gen_float(g, c, "POINT", "SCALE", scale);
    gen_float(g, c, "POINT", "RATE", (float)c->point_rate);
    gen_strings(g, c, "POINT", "LABELS", c->point_labels, c->npoints);
    /* Without points, only a stored DESCRIPTIONS is kept, so a model with
     * none rewrites to the same bytes after a read. */
    if (c->point_descs && (c->npoints || ofm_c3d_find_param(c, "POINT", "DESCRIPTIONS")))
        gen_strings(g, c, "POINT", "DESCRIPTIONS", c->point_descs, c->npoints);
    gen_count(g, c, "ANALOG", "USED", (double)c->nanalog);
    if (c->nanalog || ofm_c3d_find_param(c, "ANALOG", "LABELS"))
        gen_strings(g, c, "ANALOG", "LABELS", c->analog_labels, c->nanalog);
    if (c->nanalog)
        gen_float(g, c, "ANALOG", "RATE", (float)c->analog_rate);
    /* Long trials: frame numbers as two 16-bit words (low, high). */
    unsigned long first = (unsigned long)(c->first_frame < 1 ? 1 : c->first_frame);
    unsigned long last = first + c->nframes - 1;   /* first - 1 when empty */
    if (last > 65535 || ofm_c3d_find_param(c, "TRIAL", "ACTUAL_START_FIELD")) {
        const char *names[2] = {"ACTUAL_START_FIELD", "ACTUAL_END_FIELD"};
        unsigned long vals[2] = {first, last};
        for (int k = 0; k < 2; k++) {
            gparam *p = gen_add(g, "TRIAL", names[k], OFM_C3D_INT16, 1, 2, 0, 4);
            if (!p)
                return;
            int16_t w[2] = {(int16_t)(uint16_t)(vals[k] & 0xffff),
                            (int16_t)(uint16_t)(vals[k] >> 16 & 0xffff)};
            memcpy(p->data, w, 4);
        }
    }
}

/* ---- parameter records ------------------------------------------------------- */

typedef struct prec {
    const char *name, *desc;
    int locked;
    ofm_c3d_type type;
    int ndim;
    const int *dims;
    size_t count;
    const void *data;
} prec;

static int emit_param(wbuf *w, int gid, const prec *p, int last, ofm_error *err,
                      const char *gname)
{
    size_t nl = strlen(p->name), dl = strlen(p->desc);
    if (nl == 0 || nl > 127)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: parameter '%s:%s': name must have "
                             "1..127 characters", gname, p->name);
    if (dl > 255)
        dl = 255;
    for (int i = 0; i < p->ndim; i++)
        if (p->dims[i] < 0 || p->dims[i] > 255)
            return ofm_error_set(err, OFM_EUSAGE, "C3D write: parameter '%s:%s': dimension %d "
                                 "is %d, more than 255", gname, p->name, i + 1, p->dims[i]);
    size_t es = (size_t)abs((int)p->type), bytes = p->count * es;
    size_t next = 2 + 2 + (size_t)p->ndim + bytes + 1 + dl;
    if (next > 32767)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: parameter '%s:%s' is %zu bytes, more "
                             "than a record can hold (32767)", gname, p->name, next);
    uint8_t *h = wb_grow(w, 2 + nl + 2 + 2 + (size_t)p->ndim);
    if (!h)
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
    h[0] = (uint8_t)(p->locked ? -(int)nl : (int)nl);
    h[1] = (uint8_t)gid;
    memcpy(h + 2, p->name, nl);
    put_u16_at(h + 2 + nl, last ? 0 : (unsigned)next);
    h[4 + nl] = (uint8_t)(int8_t)p->type;
    h[5 + nl] = (uint8_t)p->ndim;
    for (int i = 0; i < p->ndim; i++)
        h[6 + nl + (size_t)i] = (uint8_t)p->dims[i];
    uint8_t *d = wb_grow(w, bytes);
    if (!d && bytes)
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
    if (p->type == OFM_C3D_INT16) {
        const int16_t *v = p->data;
        for (size_t i = 0; i < p->count; i++)
            put_u16_at(d + 2 * i, (uint16_t)v[i]);
    } else if (p->type == OFM_C3D_FLOAT) {
        const float *v = p->data;
        for (size_t i = 0; i < p->count; i++)
            put_f32_at(d + 4 * i, v[i]);
    } else if (bytes) {
        memcpy(d, p->data, bytes);
    }
    put_u8(w, (int)dl);
    put_bytes(w, p->desc, dl);
    return w->oom ? ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory") : 0;
}

static int emit_group(wbuf *w, int gid, const char *name, const char *desc,
                      int locked, int last, ofm_error *err)
{
    size_t nl = strlen(name), dl = strlen(desc);
    if (nl == 0 || nl > 127)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: group '%s': name must have 1..127 "
                             "characters", name);
    if (dl > 255)
        dl = 255;
    uint8_t *h = wb_grow(w, 2 + nl + 2 + 1 + dl);
    if (!h)
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
    h[0] = (uint8_t)(locked ? -(int)nl : (int)nl);
    h[1] = (uint8_t)(-gid);
    memcpy(h + 2, name, nl);
    put_u16_at(h + 2 + nl, last ? 0 : (unsigned)(3 + dl));
    h[4 + nl] = (uint8_t)dl;
    memcpy(h + 5 + nl, desc, dl);
    return 0;
}

/* The groups written: the model's, plus POINT/ANALOG/TRIAL when a generated
 * parameter needs them. A generated parameter takes the place of the stored
 * one of the same name (so the file keeps its order); the others follow
 * their group's stored parameters. Every record is written with its real
 * "next" offset; the last one is patched to 0 at the end. */
static const char *const needed_groups[] = {"POINT", "ANALOG", "TRIAL"};

/* One generated parameter; POINT:DATA_START's value offset into g. */
static int emit_generated(wbuf *w, const ofm_c3d *c, gen *g, const gparam *p, int gid,
                          const char *gname, ofm_error *err)
{
    const ofm_c3d_param *old = ofm_c3d_find_param(c, gname, p->name);
    size_t count = 1;
    for (int k = 0; k < p->ndim; k++)
        count *= (size_t)p->dims[k];
    prec r = {p->name, old && old->desc ? old->desc : "", old ? old->locked : 0,
              p->type, p->ndim, p->dims, count, p->data};
    if (same_name(p->group, "POINT") && same_name(p->name, "DATA_START")) {
        g->data_start_at = w->len + 2 + strlen(p->name) + 2 + 2 + (size_t)p->ndim;
        g->data_start_type = p->type;
    }
    return emit_param(w, gid, &r, 0, err, gname);
}

static int write_params(wbuf *w, const ofm_c3d *c, gen *g, ofm_error *err)
{
    int need[3] = {0, 0, 0};
    size_t extra_groups = 0;
    for (int k = 0; k < 3; k++) {
        int used = 0;
        for (size_t i = 0; i < g->n; i++)
            if (same_name(g->p[i].group, needed_groups[k]))
                used = 1;
        if (used && !ofm_c3d_find_group(c, needed_groups[k])) {
            need[k] = 1;
            extra_groups++;
        }
    }
    if (c->ngroups + extra_groups > 127)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: more than 127 groups");
    char *done = calloc(g->n ? g->n : 1, 1);   /* generated already written */
    if (!done)
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");

    int gid = 0, rc = 0;
    size_t last_next = 0;   /* offset of the last record's "next" word */
    for (size_t gi = 0; gi < c->ngroups + 3 && !rc; gi++) {
        const char *gname, *gdesc = "";
        int glocked = 0;
        const ofm_c3d_group *grp = NULL;
        if (gi < c->ngroups) {
            grp = &c->groups[gi];
            gname = grp->name;
            gdesc = grp->desc ? grp->desc : "";
            glocked = grp->locked;
        } else {
            if (!need[gi - c->ngroups])
                continue;
            gname = needed_groups[gi - c->ngroups];
        }
        gid++;
        last_next = w->len + 2 + strlen(gname);
        if ((rc = emit_group(w, gid, gname, gdesc, glocked, 0, err)))
            break;
        /* a group without generated parameters (PROCESSING, OFM_QUALITY
         * ...) is written as stored: no look-up for each of its params */
        int gen_here = same_name(gname, "POINT") || same_name(gname, "ANALOG");
        for (size_t i = 0; i < g->n && !gen_here; i++)
            gen_here = same_name(g->p[i].group, gname);
        for (size_t i = 0; grp && i < grp->nparams && !rc; i++) {
            const ofm_c3d_param *p = &grp->params[i];
            const gparam *gp = gen_here ? gen_find(g, gname, p->name) : NULL;
            if (gp) {
                if (done[gp - g->p])
                    continue;      /* a duplicate of a generated name */
                done[gp - g->p] = 1;
                last_next = w->len + 2 + strlen(gp->name);
                rc = emit_generated(w, c, g, gp, gid, gname, err);
                continue;
            }
            if (gen_here && generated_elsewhere(g, gname, p->name))
                continue;          /* stale LABELS2.. / DESCRIPTIONS2.. */
            prec r = {p->name, p->desc ? p->desc : "", p->locked, p->type, p->ndim, p->dims,
                      p->count, p->data};
            last_next = w->len + 2 + strlen(p->name);
            rc = emit_param(w, gid, &r, 0, err, gname);
        }
        for (size_t i = 0; i < g->n && !rc; i++) {
            if (done[i] || !same_name(g->p[i].group, gname))
                continue;
            done[i] = 1;
            last_next = w->len + 2 + strlen(g->p[i].name);
            rc = emit_generated(w, c, g, &g->p[i], gid, gname, err);
        }
    }
    free(done);
    if (rc)
        return rc;
    if (last_next)
        put_u16_at(w->b + last_next, 0);
    return 0;
}

/* ---- data ----------------------------------------------------------------------- */

/* The data section is encoded by one routine for frames [f0, f1), so the
 * in-memory writer (all frames at once) and the file writers (a chunk at a
 * time) produce the same bytes. Output point j comes either from c's own
 * channel src[j] >= 0 or from extra channel -1 - src[j], whose samples the
 * caller supplies for the current block. */
typedef struct denc {
    const ofm_c3d *c;        /* kept points and all analog data */
    size_t np;               /* output point channels */
    const long *src;         /* np entries, or NULL: c's channels in order */
    size_t nextra;           /* extra channels in a frame of the block buffer */
    const c3d_priv *pv;      /* raw point words matching c's shape, or NULL */
    float as;                /* |POINT:SCALE| */
    size_t na, per;          /* analog channels, samples per frame */
    const c3d_priv *ap;      /* raw analog values matching c's shape, or NULL */
    double *fac, *off, gen;  /* analog factors; fac owns the three arrays */
    double *mul;             /* c3d_analog_divisor of each channel */
    size_t frame_bytes;      /* bytes of one frame */
    size_t data_bytes;       /* bytes of all frames */
} denc;

static float point_word(const c3d_priv *pv, size_t k, const float *s, float as)
{
    if (pv && pv->point_word && k < pv->point_word_count) {
        float raw = pv->point_word[k];
        float res = c3d_residual_from_word(raw, as);
        if (memcmp(&res, &s[3], sizeof res) == 0)
            return raw;
    }
    return c3d_word_from_residual(s[3], as);
}

static void denc_free(denc *e)
{
    free(e->fac);
    e->fac = e->off = e->mul = NULL;
}

static int denc_init(denc *e, const ofm_c3d *c, size_t np, const long *src, size_t nextra,
                     ofm_error *err)
{
    memset(e, 0, sizeof *e);
    e->c = c;
    e->np = np;
    e->src = src;
    e->nextra = nextra;
    e->na = c->nanalog;
    e->per = c->nanalog ? c->analog_per_frame : 0;
    size_t fv, av, bytes;
    if (!c3d_mul(np, 4, &fv) || !c3d_mul(e->na, e->per, &av) || fv > SIZE_MAX - av ||
        !c3d_mul(fv + av, 4, &bytes) || !c3d_mul(bytes, c->nframes, &e->data_bytes))
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: data section too large");
    e->frame_bytes = bytes;
    e->as = c->point_scale == 0.0f || !isfinite(c->point_scale) ? 1.0f : fabsf(c->point_scale);
    const c3d_priv *pv = c->priv;
    size_t words;
    if (pv && pv->point_word && c3d_mul(c->nframes, c->npoints, &words) &&
        pv->point_word_count == words)
        e->pv = pv;   /* else stale: the shape changed */
    size_t total;
    if (pv && pv->analog_raw && c3d_mul(c->nframes, av, &total) &&
        pv->analog_raw_count == total)
        e->ap = pv;
    e->gen = 1.0;
    if (e->na) {
        e->fac = malloc(3 * e->na * sizeof(double));
        if (!e->fac)
            return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
        e->off = e->fac + e->na;
        e->mul = e->off + e->na;
        c3d_analog_factors(c, e->na, e->fac, e->off, &e->gen);
        for (size_t i = 0; i < e->na; i++)
            e->mul[i] = c3d_analog_divisor(e->fac[i], e->gen);
    }
    return 0;
}

/* The analog samples of frame f: the raw value read from the file when it
 * still gives the stored sample, else the sample unscaled. */
static uint8_t *encode_analog(const denc *e, size_t f, uint8_t *d)
{
    /* e's fields in locals: the stores through d may alias anything */
    const size_t na = e->na, per = e->per;
    if (na == 0 || per == 0)
        return d; /* no analog data (c->analog may be NULL) */
    const double *fac = e->fac, *off = e->off, *mul = e->mul, gen = e->gen;
    const double *v = e->c->analog + f * per * na;
    const c3d_priv *ap = e->ap;
    const void *raws = ap ? ap->analog_raw : NULL;
    const int rf = ap && ap->analog_raw_float, ru = ap && ap->analog_unsigned;
    const size_t k0 = f * per * na;
    for (size_t j = 0, ka = 0; j < per; j++) {
        for (size_t i = 0; i < na; i++, ka++, d += 4) {
            float out;
            int have = 0;
            if (raws) {
                size_t k = k0 + ka;
                double raw = rf   ? ((const float *)raws)[k]
                             : ru ? ((const uint16_t *)raws)[k]
                                  : (int16_t)((const uint16_t *)raws)[k];
                double sv = (raw - off[i]) * fac[i] * gen;
                if (memcmp(&sv, &v[ka], sizeof sv) == 0) {
                    out = (float)raw;
                    have = 1;
                }
            }
            if (!have)
                out = c3d_analog_back(v[ka], mul[i], off[i]);
            put_f32_at(d, out);
        }
    }
    return d;
}

/* Frames [f0, f1) into d (frame_bytes each). extra holds the extra
 * channels' samples of frames [x0, ...) (NULL when there are none). */
static void encode_frames(const denc *e, size_t f0, size_t f1, const float *extra, size_t x0,
                          uint8_t *d)
{
    const ofm_c3d *c = e->c;
    /* e's fields in locals: the byte stores through d may alias anything,
     * so the compiler would load each again for every sample */
    const size_t cnp = c->npoints, np = e->np, nextra = e->nextra;
    const long *src = e->src;
    const float *points = c->points;
    const c3d_priv *pv = e->pv && e->pv->point_word ? e->pv : NULL;
    const float as = e->as;
    for (size_t f = f0; f < f1; f++) {
        const float *row = cnp ? points + f * cnp * 4 : NULL;
        const float *xrow = extra ? extra + (f - x0) * nextra * 4 : NULL;
        for (size_t j = 0; j < np; j++, d += 16) {
            long s = src ? src[j] : (long)j;
            const float *smp;
            float word;
            if (s >= 0) {
                smp = row + (size_t)s * 4;
                word = pv ? point_word(pv, f * cnp + (size_t)s, smp, as)
                          : c3d_word_from_residual(smp[3], as);
            } else {
                smp = xrow + (size_t)(-1 - s) * 4;
                word = c3d_word_from_residual(smp[3], as);
            }
            /* a NaN/inf sample from the API is stored as invalid, as read */
            int ok = ofm_c3d_sample_valid(smp);
            if (!ok && smp[3] >= 0)
                word = -1.0f;
            put_f32_at(d, ok ? smp[0] : 0.0f);
            put_f32_at(d + 4, ok ? smp[1] : 0.0f);
            put_f32_at(d + 8, ok ? smp[2] : 0.0f);
            put_f32_at(d + 12, word);
        }
        d = encode_analog(e, f, d);
    }
}

/* ---- header and parameter section ---------------------------------------------- */

/* c's shape against what the header can hold. npoints is the number of
 * point channels written (c's plus extra ones). */
static int check_model(const ofm_c3d *c, size_t npoints, ofm_error *err)
{
    if (npoints > 65535)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: %zu points, the header holds at most "
                             "65535", npoints);
    if (c->nanalog && c->analog_per_frame == 0)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: %zu analog channels but 0 samples "
                             "per frame", c->nanalog);
    size_t per_frame;
    if (c->nanalog && (!c3d_mul(c->analog_per_frame, c->nanalog, &per_frame) ||
                       per_frame > 65535))
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: %zu analog channels x %zu samples "
                             "per frame, the header holds at most 65535", c->nanalog,
                             c->analog_per_frame);
    if ((c->npoints && (!c->points || !c->point_labels)) ||
        (c->nanalog && (!c->analog_labels || (c->nframes && !c->analog))))
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: model arrays missing");
    if (c->nevents > 18)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: %zu header events, at most 18",
                             c->nevents);
    return 0;
}

/* Header block and parameter section of v (a whole number of blocks) into
 * a fresh w. Only v's shape, labels, groups and events are used, never its
 * samples. On failure w is empty. */
static int build_head(const ofm_c3d *v, wbuf *w, ofm_error *err)
{
    /* The parameter section is written with DATA_START = 3, then that one
     * value is set once the section's size is known (its own size does not
     * depend on it: gen_count stores a value <= 65535 as the same type). */
    size_t data_start = 3;
    int rc;
    memset(w, 0, sizeof *w);
    gen g = {0};
    build_generated(&g, v, data_start);
    if (g.oom) {
        gen_free(&g);
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
    }
    uint8_t *h0 = wb_grow(w, 512 + 4);
    if (!h0) {
        gen_free(&g);
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
    }
    memset(h0, 0, 516);
    rc = write_params(w, v, &g, err);
    gen_free(&g);
    if (rc)
        goto fail;
    size_t pbytes = w->len - 512;
    size_t blocks = (pbytes + 511) / 512;
    if (blocks == 0)
        blocks = 1;
    data_start = 2 + blocks;
    if (data_start > 65535) {
        rc = ofm_error_set(err, OFM_EUSAGE, "C3D write: parameter section too large");
        goto fail;
    }
    if (g.data_start_at) {
        if (g.data_start_type == OFM_C3D_FLOAT)
            put_f32_at(w->b + g.data_start_at, (float)data_start);
        else
            put_u16_at(w->b + g.data_start_at, (unsigned)data_start);
    }
    uint8_t *pad = wb_grow(w, blocks * 512 - pbytes);
    if (!pad && blocks * 512 > pbytes) {
        rc = ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
        goto fail;
    }
    if (pad)
        memset(pad, 0, blocks * 512 - pbytes);
    /* Parameter section header: key 0x50, block count, Intel. */
    uint8_t *ph = w->b + 512;
    ph[0] = 1;
    ph[1] = 0x50;
    ph[2] = (uint8_t)(blocks > 255 ? 255 : blocks);
    ph[3] = OFM_C3D_INTEL;

    /* Header block. */
    uint8_t *h = w->b;
    h[0] = 2;
    h[1] = 0x50;
    unsigned long first = (unsigned long)(v->first_frame < 1 ? 1 : v->first_frame);
    unsigned long last = first + v->nframes - 1;   /* first - 1 when empty */
    put_u16_at(h + 2, (unsigned)v->npoints);
    put_u16_at(h + 4, (unsigned)(v->nanalog * v->analog_per_frame));
    unsigned hfirst = (unsigned)(first > 65535 ? 65535 : first);
    put_u16_at(h + 6, hfirst);
    /* an empty trial's last frame is the one before its first, also when
     * the first is cut to 16 bits (TRIAL:ACTUAL_START_FIELD holds it) */
    put_u16_at(h + 8, v->nframes == 0 ? hfirst - 1 : (unsigned)(last > 65535 ? 65535 : last));
    const c3d_priv *pv = v->priv;
    put_u16_at(h + 10, (unsigned)(pv ? pv->max_gap : 0) & 0xffff);
    float scale = v->point_scale == 0.0f || !isfinite(v->point_scale) ? -1.0f
                                                                      : -fabsf(v->point_scale);
    put_f32_at(h + 12, scale);
    put_u16_at(h + 16, (unsigned)data_start);
    put_u16_at(h + 18, (unsigned)(v->nanalog ? v->analog_per_frame : 0));
    put_f32_at(h + 20, (float)v->point_rate);
    if (v->nevents) {
        put_u16_at(h + 298, 12345);
        put_u16_at(h + 300, (unsigned)v->nevents);
        for (size_t i = 0; i < v->nevents; i++) {
            put_f32_at(h + 304 + 4 * i, v->events[i].time);
            h[376 + i] = (uint8_t)(v->events[i].display ? 1 : 0);
            memset(h + 396 + 4 * i, ' ', 4);
            memcpy(h + 396 + 4 * i, v->events[i].label, strnlen(v->events[i].label, 4));
        }
    }
    return 0;
fail:
    free(w->b);
    memset(w, 0, sizeof *w);
    return rc;
}

/* Zero bytes after the data so the file ends on a block, as most readers
 * expect. */
static size_t tail_bytes(size_t head, size_t data)
{
    return (512 - (head % 512 + data % 512) % 512) % 512;
}

/* ---- top level -------------------------------------------------------------------- */

int ofm_c3d_write_mem(const ofm_c3d *c, void **out, size_t *outlen, ofm_error *err)
{
    *out = NULL;
    *outlen = 0;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: no model");
    int rc = check_model(c, c->npoints, err);
    if (rc)
        return rc;
    denc e;
    if ((rc = denc_init(&e, c, c->npoints, NULL, 0, err))) {
        denc_free(&e);
        return rc;
    }
    wbuf w;
    if ((rc = build_head(c, &w, err))) {
        denc_free(&e);
        return rc;
    }
    size_t tail = tail_bytes(w.len, e.data_bytes);
    uint8_t *d = wb_grow(&w, e.data_bytes);
    if (!d && e.data_bytes) {
        denc_free(&e);
        free(w.b);
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory for %zu bytes",
                             e.data_bytes);
    }
    encode_frames(&e, 0, c->nframes, NULL, 0, d);
    denc_free(&e);
    uint8_t *pad = wb_grow(&w, tail);
    if (w.oom) {
        free(w.b);
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
    }
    if (pad && tail)
        memset(pad, 0, tail);
    *out = w.b;
    *outlen = w.len;
    return 0;
}

/* Bytes of frames encoded per write (the output is unbuffered: one
 * write(2) a chunk, no copy). A large write lets the kernel keep the file
 * in large folios (Linux 6.x ext4): 64 KiB -> 1 MiB (Default's whole data
 * section in one write) cut write(2)'s share of `ofm batch` from 15 % to
 * 6 % of its time, +3.7 % trials/s, and `ofm dynamic --calib` 4.25-4.29
 * -> 3.99 ms (docs/performance.md, "Large writes"). On the kernel of an
 * earlier measurement the smaller buffer had been 5 % faster (less fresh
 * memory to touch). */
#define CHUNK_BYTES ((size_t)1 << 20)

/* The output: the shared writer (util/outfile.h) plus the first write
 * error, so the message says why. */
typedef struct c3dout {
    outfile of;
    int eno;        /* errno of the first failed write, 0 when none */
} c3dout;

static int out_open(c3dout *o, const char *path, ofm_error *err)
{
    o->eno = 0;
    int rc = outfile_open(&o->of, path, err);
    if (rc == OFM_OK)
        outfile_unbuffered(&o->of); /* whole chunks are written */
    return rc;
}

static int out_write(c3dout *o, const void *b, size_t n)
{
    if (o->eno)
        return -1;
    errno = 0;
    if (n && fwrite(b, 1, n, o->of.f) != n) {
        o->eno = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

/* Rename into place when rc is 0 and every write succeeded, else remove
 * the temporary file. rc is the error already set (0 if none). */
static int out_close(c3dout *o, int rc, ofm_error *err)
{
    if (rc == 0 && o->eno) {
        outfile_abort(&o->of);
        return ofm_error_set(err, OFM_EIO, "%s: cannot write: %s", o->of.path,
                             strerror(o->eno));
    }
    if (rc) {
        outfile_abort(&o->of);
        return rc;
    }
    return outfile_commit(&o->of, err);
}

/* One block's frames encoded CHUNK_BYTES at a time and written to o. */
typedef struct enc_job {
    c3dout *o;
    const denc *e;
    size_t b0, n, chunk;   /* frames [b0, b0 + n), chunk frames per write */
    const float *xs;       /* the block's extra channels (NULL: none) */
    uint8_t *buf;          /* chunk * frame_bytes, this job's while it runs */
    int failed;            /* a write failed: o->eno says why */
} enc_job;

static void encode_write(void *arg)
{
    enc_job *j = arg;
    for (size_t f = j->b0; f < j->b0 + j->n && !j->failed; f += j->chunk) {
        size_t m = j->b0 + j->n - f < j->chunk ? j->b0 + j->n - f : j->chunk;
        encode_frames(j->e, f, f + m, j->xs, j->b0, j->buf);
        j->failed = out_write(j->o, j->buf, m * j->e->frame_bytes) != 0;
    }
}

/* The block being encoded and written beside the next one's fill: wait for
 * it (nothing when none runs); -1 when its write failed. */
static int enc_wait(plat_thread **t, const enc_job *j)
{
    if (*t) {
        plat_thread_join(*t);
        *t = NULL;
    }
    return j->failed ? -1 : 0;
}

/* The data section of e into o: blocks of `block` frames (each filled by
 * fill when there are extra channels), encoded CHUNK_BYTES at a time. With
 * more than one block, block b is encoded and written by a second thread
 * while fill computes block b + 1 (two buffers for the extra channels,
 * taken in turn); the writes stay in frame order, as one thread makes
 * them. Where no thread starts, the block is written here. */
static int stream_data(c3dout *o, const denc *e, size_t block, ofm_c3d_fill_fn fill,
                       void *ctx, ofm_error *err)
{
    size_t nf = e->c->nframes;
    if (nf == 0)
        return 0;
    size_t chunk = e->frame_bytes ? CHUNK_BYTES / e->frame_bytes : nf;
    if (chunk == 0)
        chunk = 1;
    if (chunk > nf)
        chunk = nf;
    if (block == 0 || block > nf)
        block = nf;
    size_t xcount = 0;
    if (e->nextra && (!c3d_mul(block, e->nextra, &xcount) || !c3d_mul(xcount, 4, &xcount) ||
                      xcount > SIZE_MAX / sizeof(float)))
        return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: %zu frames x %zu extra channels "
                             "per block is too large", o->of.path, block, e->nextra);
    int two = xcount && nf > block; /* fill and write side by side */
    size_t cbytes = chunk * e->frame_bytes;   /* <= max(CHUNK_BYTES, one frame) */
    uint8_t *buf = malloc(cbytes ? cbytes : 1);
    float *xs[2] = {xcount ? malloc(xcount * sizeof(float)) : NULL,
                    two ? malloc(xcount * sizeof(float)) : NULL};
    if (!buf || (xcount && !xs[0]) || (two && !xs[1])) {
        free(buf);
        free(xs[0]);
        free(xs[1]);
        return ofm_error_set(err, OFM_ENOMEM, "%s: C3D write: out of memory for the data "
                             "section", o->of.path);
    }
    int rc = 0, cur = 0;
    plat_thread *t = NULL;
    enc_job job = {o, e, 0, 0, chunk, NULL, buf, 0};
    /* job's fields are read here only while no thread runs it */
    for (size_t b0 = 0; b0 < nf && !rc; b0 += block) {
        size_t n = nf - b0 < block ? nf - b0 : block;
        float *x = xs[cur];
        if (x) {
            size_t m = n * e->nextra;
            for (size_t i = 0; i < m; i++) {
                x[4 * i] = x[4 * i + 1] = x[4 * i + 2] = 0.0f;
                x[4 * i + 3] = -1.0f;
            }
            ofm_error fe;
            ofm_error_clear(&fe);
            int frc = fill(ctx, b0, n, x, &fe);
            if (frc) {
                if (fe.code == OFM_OK || fe.msg[0] == '\0')
                    rc = ofm_error_set(err, fe.code ? fe.code : frc, "%s: C3D write: the "
                                       "extra channels of frames %zu..%zu could not be "
                                       "computed", o->of.path, b0, b0 + n - 1);
                else
                    rc = ofm_error_set(err, fe.code, "%s: %s", o->of.path, fe.msg);
                break;
            }
        }
        if (enc_wait(&t, &job) != 0)
            break;
        job.b0 = b0;
        job.n = n;
        job.xs = x;
        if (!two || plat_thread_start(&t, encode_write, &job) != 0) {
            encode_write(&job);
            if (job.failed)
                break;
        }
        cur = two ? !cur : cur;
    }
    if (enc_wait(&t, &job) != 0 && !rc)
        rc = ofm_error_set(err, OFM_EIO, "%s: cannot write: %s", o->of.path,
                           strerror(o->eno));
    free(xs[0]);
    free(xs[1]);
    free(buf);
    return rc;
}

/* Write v's header and parameters, then the data section encoded by e
 * from c (and fill), to path through a temporary file. */
/* The spilled data section (written and flushed) appended to o. */
static int copy_spill(c3dout *o, c3dout *spill, ofm_error *err)
{
    errno = 0;
    if (spill->eno || fflush(spill->of.f) != 0) {
        int e = spill->eno ? spill->eno : errno ? errno : EIO;
        return ofm_error_set(err, OFM_EIO, "%s: cannot write the data section: %s",
                             o->of.path, strerror(e));
    }
    FILE *in = plat_fopen(spill->of.tmp, "rb");
    if (!in)
        return ofm_error_set(err, OFM_EIO, "%s: cannot read back the data section: %s",
                             o->of.path, strerror(errno));
    /* by the kernel where it can (no copy through this process) */
    errno = 0;
    int k = o->eno ? 1 : plat_copy_rest(in, o->of.f);
    if (k <= 0) {
        if (k < 0)
            o->eno = errno ? errno : EIO; /* out_close reports it */
        fclose(in);
        return 0;
    }
    uint8_t *buf = malloc(CHUNK_BYTES);
    int rc = buf ? 0 : ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", o->of.path);
    size_t n;
    while (!rc && (n = fread(buf, 1, CHUNK_BYTES, in)) > 0)
        if (out_write(o, buf, n) != 0)
            break; /* out_close reports o->eno */
    if (!rc && ferror(in))
        rc = ofm_error_set(err, OFM_EIO, "%s: cannot read back the data section",
                           o->of.path);
    free(buf);
    fclose(in);
    return rc;
}

static int write_file(ofm_c3d *c, const ofm_c3d *v_in, const long *src, size_t nextra,
                      size_t block, ofm_c3d_fill_fn fill, void *ctx, ofm_c3d_late_fn late,
                      void *late_ctx, const c3d_ready *ready, const char *path,
                      ofm_error *err)
{
    denc e;
    wbuf w = {0};
    ofm_c3d v = *v_in;
    int rc = denc_init(&e, c, v.npoints, src, nextra, err);
    if (!rc && !late)
        rc = build_head(&v, &w, err);
    if (rc) {
        denc_free(&e);
        ofm_error_prefix(err, "%s: ", path);
        return rc;
    }
    c3dout o, spill;
    if ((rc = out_open(&o, path, err))) {
        denc_free(&e);
        free(w.b);
        return rc;
    }
    static const uint8_t zeros[512];
    int spilled = 0;
    if (late) {
        /* the data section first, into a second temporary beside path;
         * then the parameters late() sets and the header and parameter
         * section, which go before the data copied after them */
        if ((rc = out_open(&spill, path, err)) == 0) {
            spilled = 1;
            rc = stream_data(&spill, &e, block, fill, ctx, err);
            if (!rc)
                rc = late(late_ctx, c, err);
            v.groups = c->groups; /* late() may have added a group */
            v.ngroups = c->ngroups;
            if (!rc && (rc = build_head(&v, &w, err)) != 0)
                ofm_error_prefix(err, "%s: ", path);
        }
    }
    if (!rc) {
        size_t tail = tail_bytes(w.len, e.data_bytes);
        outfile_reserve(&o.of, w.len + e.data_bytes + tail);
        if (out_write(&o, w.b, w.len) == 0 &&
            (rc = spilled ? copy_spill(&o, &spill, err)
                          : stream_data(&o, &e, block, fill, ctx, err)) == 0)
            out_write(&o, zeros, tail);
    }
    if (spilled)
        outfile_abort(&spill.of);
    free(w.b);
    denc_free(&e);
    if (!rc && !o.eno && ready && ready->fn)
        rc = ready->fn(ready->ctx, err); /* the last word before the rename */
    return out_close(&o, rc, err);
}

/* c's own channels only, with late() (may be NULL) setting parameters
 * once the data are written. */
static int write_whole(ofm_c3d *c, ofm_c3d_late_fn late, void *late_ctx, const char *path,
                       ofm_error *err)
{
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: no model", path);
    int rc = check_model(c, c->npoints, err);
    if (rc) {
        ofm_error_prefix(err, "%s: ", path);
        return rc;
    }
    return write_file(c, c, NULL, 0, 0, NULL, NULL, late, late_ctx, NULL, path, err);
}

int ofm_c3d_write(const ofm_c3d *c, const char *path, ofm_error *err)
{
    if (!path)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: no output path");
    /* c is only read: no late() to change it */
    return write_whole((ofm_c3d *)c, NULL, NULL, path, err);
}

/* ---- extra channels ------------------------------------------------------------- */

typedef struct lref {
    const char *s;
    size_t i;
} lref;

static int lref_cmp(const void *a, const void *b)
{
    const lref *x = a, *y = b;
    int d = strcmp(x->s, y->s);
    return d ? d : (x->i > y->i) - (x->i < y->i);
}

/* 1 when s has no character but blanks (it would read back as ""). */
static int blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ')
            return 0;
    return 1;
}

/* For every extra label, the index of c's first channel of that label or
 * -1 (as ofm_c3d_point_index() finds it); checks the labels on the way.
 * Sorting keeps this n log n for files with thousands of channels. */
static int match_labels(const ofm_c3d *c, size_t nextra, const char *const *labels,
                        long *dst, const char *path, ofm_error *err)
{
    size_t n = c->npoints > nextra ? c->npoints : nextra;
    lref *r = malloc((n ? n : 1) * sizeof *r);
    if (!r)
        return ofm_error_set(err, OFM_ENOMEM, "%s: C3D write: out of memory", path);
    for (size_t k = 0; k < nextra; k++) {
        if (!labels[k] || blank(labels[k])) {
            free(r);
            return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: extra channel %zu has an "
                                 "empty label", path, k + 1);
        }
        r[k].s = labels[k];
        r[k].i = k;
    }
    qsort(r, nextra, sizeof *r, lref_cmp);
    for (size_t k = 1; k < nextra; k++)
        if (strcmp(r[k - 1].s, r[k].s) == 0) {
            int rc = ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: extra channels %zu and %zu "
                                   "are both labelled '%s'", path, r[k - 1].i + 1,
                                   r[k].i + 1, r[k].s);
            free(r);
            return rc;
        }
    size_t m = 0;
    for (size_t p = 0; p < c->npoints; p++)
        if (c->point_labels[p]) {
            r[m].s = c->point_labels[p];
            r[m].i = p;
            m++;
        }
    qsort(r, m, sizeof *r, lref_cmp);
    for (size_t k = 0; k < nextra; k++) {
        size_t lo = 0, hi = m;   /* first entry not below labels[k] */
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (strcmp(r[mid].s, labels[k]) < 0)
                lo = mid + 1;
            else
                hi = mid;
        }
        dst[k] = lo < m && strcmp(r[lo].s, labels[k]) == 0 ? (long)r[lo].i : -1;
    }
    free(r);
    return 0;
}

int ofm_c3d_write_with(const ofm_c3d *c, size_t nextra, const char *const *labels,
                       const char *const *descs, size_t block, ofm_c3d_fill_fn fill,
                       void *ctx, const char *path, ofm_error *err)
{
    /* c is only read: no late() to change it */
    return ofm_c3d_write_with_late((ofm_c3d *)c, nextra, labels, descs, block, fill, ctx,
                                   NULL, NULL, path, err);
}

int ofm_c3d_write_with_late(ofm_c3d *c, size_t nextra, const char *const *labels,
                            const char *const *descs, size_t block, ofm_c3d_fill_fn fill,
                            void *ctx, ofm_c3d_late_fn late, void *late_ctx,
                            const char *path, ofm_error *err)
{
    return c3d_write_with_ready(c, nextra, labels, descs, block, fill, ctx, late, late_ctx,
                                NULL, path, err);
}

int c3d_write_with_ready(ofm_c3d *c, size_t nextra, const char *const *labels,
                         const char *const *descs, size_t block, ofm_c3d_fill_fn fill,
                         void *ctx, ofm_c3d_late_fn late, void *late_ctx,
                         const c3d_ready *ready, const char *path, ofm_error *err)
{
    if (!path)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: no output path");
    if (nextra == 0)
        return write_whole(c, late, late_ctx, path, err);
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: no model", path);
    if (!labels || !fill)
        return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: %zu extra channels without %s",
                             path, nextra, !labels ? "labels" : "a fill function");
    /* Distinct labels make distinct output channels. */
    if (nextra > 65535)
        return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: %zu extra points, the header "
                             "holds at most 65535", path, nextra);
    if (c->npoints && !c->point_labels)
        return ofm_error_set(err, OFM_EUSAGE, "%s: C3D write: model arrays missing", path);
    if (block == 0)
        block = 1024;

    long *dst = malloc(nextra * sizeof *dst);
    if (!dst)
        return ofm_error_set(err, OFM_ENOMEM, "%s: C3D write: out of memory", path);
    int rc = match_labels(c, nextra, labels, dst, path, err);
    size_t np = c->npoints;
    for (size_t k = 0; !rc && k < nextra; k++)
        if (dst[k] < 0)
            np++;
    if (!rc && (rc = check_model(c, np, err)))
        ofm_error_prefix(err, "%s: ", path);
    char **lab = NULL, **dsc = NULL;
    long *src = NULL;
    if (!rc) {
        lab = malloc(np * sizeof *lab);
        dsc = malloc(np * sizeof *dsc);
        src = malloc(np * sizeof *src);
        if (!lab || !dsc || !src)
            rc = ofm_error_set(err, OFM_ENOMEM, "%s: C3D write: out of memory", path);
    }
    if (!rc) {
        /* The combined channels: c's in place (a replaced one fed by its
         * extra), then the new ones in order. The strings are borrowed. */
        for (size_t p = 0; p < c->npoints; p++) {
            lab[p] = c->point_labels[p];
            dsc[p] = c->point_descs && c->point_descs[p] ? c->point_descs[p] : (char *)"";
            src[p] = (long)p;
        }
        size_t j = c->npoints;
        for (size_t k = 0; k < nextra; k++) {
            const char *d = descs ? descs[k] : NULL;
            size_t at = dst[k] >= 0 ? (size_t)dst[k] : j++;
            if (dst[k] < 0)
                lab[at] = (char *)labels[k];
            if (d || dst[k] < 0)
                dsc[at] = (char *)(d ? d : "");
            src[at] = -1 - (long)k;
        }
        ofm_c3d v = *c;
        v.npoints = np;
        v.point_labels = lab;
        v.point_descs = dsc;
        v.points = NULL;   /* the samples come from c and fill */
        rc = write_file(c, &v, src, nextra, block, fill, ctx, late, late_ctx, ready, path,
                        err);
    }
    free(src);
    free(dsc);
    free(lab);
    free(dst);
    return rc;
}
