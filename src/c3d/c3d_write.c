/*
 * c3d_write.c — serialize an ofm_c3d as an Intel, float-data C3D file.
 *
 * The parameters that mirror the model (POINT:USED, FRAMES, DATA_START,
 * SCALE, RATE, LABELS.., DESCRIPTIONS.., ANALOG:USED, LABELS.., RATE and
 * TRIAL:ACTUAL_START/END_FIELD for long trials) are generated from the
 * model on the fly and replace the stored ones, so the header and the
 * parameter section always agree. The model itself is not modified.
 */
#include "c3d/c3d_priv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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
    p[0] = (uint8_t)u;
    p[1] = (uint8_t)(u >> 8);
    p[2] = (uint8_t)(u >> 16);
    p[3] = (uint8_t)(u >> 24);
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
        if (same_strings(old, s + i0, m)) {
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
    if (c->point_descs)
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

static int emit_generated(wbuf *w, const ofm_c3d *c, const gparam *p, int gid,
                          const char *gname, ofm_error *err)
{
    const ofm_c3d_param *old = ofm_c3d_find_param(c, gname, p->name);
    size_t count = 1;
    for (int k = 0; k < p->ndim; k++)
        count *= (size_t)p->dims[k];
    prec r = {p->name, old && old->desc ? old->desc : "", old ? old->locked : 0,
              p->type, p->ndim, p->dims, count, p->data};
    return emit_param(w, gid, &r, 0, err, gname);
}

static int write_params(wbuf *w, const ofm_c3d *c, const gen *g, ofm_error *err)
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
        for (size_t i = 0; grp && i < grp->nparams && !rc; i++) {
            const ofm_c3d_param *p = &grp->params[i];
            const gparam *gp = gen_find(g, gname, p->name);
            if (gp) {
                if (done[gp - g->p])
                    continue;      /* a duplicate of a generated name */
                done[gp - g->p] = 1;
                last_next = w->len + 2 + strlen(gp->name);
                rc = emit_generated(w, c, gp, gid, gname, err);
                continue;
            }
            if (generated_elsewhere(g, gname, p->name))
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
            rc = emit_generated(w, c, &g->p[i], gid, gname, err);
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

static int write_data(wbuf *w, const ofm_c3d *c, ofm_error *err)
{
    const c3d_priv *pv = c->priv;
    size_t np = c->npoints, na = c->nanalog, per = na ? c->analog_per_frame : 0;
    size_t fv = np * 4 + na * per, bytes;
    if (!c3d_mul(fv, 4, &bytes) || !c3d_mul(bytes, c->nframes, &bytes))
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: data section too large");
    uint8_t *d = wb_grow(w, bytes);
    if (!d && bytes)
        return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory for %zu bytes", bytes);
    float as = c->point_scale == 0.0f || !isfinite(c->point_scale) ? 1.0f : fabsf(c->point_scale);
    if (pv && pv->point_word && pv->point_word_count != c->nframes * np)
        pv = NULL;   /* stale: shape changed */

    double *fac = NULL, *off = NULL, gen = 1.0;
    size_t total = c->nframes * per * na;
    int raw_ok = c->priv && ((const c3d_priv *)c->priv)->analog_raw &&
                 ((const c3d_priv *)c->priv)->analog_raw_count == total;
    const c3d_priv *ap = c->priv;
    if (na) {
        fac = malloc(2 * na * sizeof(double));
        if (!fac)
            return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
        off = fac + na;
        c3d_analog_factors(c, na, fac, off, &gen);
    }
    size_t k = 0, ka = 0;
    for (size_t f = 0; f < c->nframes; f++) {
        const float *s = c->points + f * np * 4;
        for (size_t p = 0; p < np; p++, s += 4, k++, d += 16) {
            int ok = s[3] >= 0;
            put_f32_at(d, ok ? s[0] : 0.0f);
            put_f32_at(d + 4, ok ? s[1] : 0.0f);
            put_f32_at(d + 8, ok ? s[2] : 0.0f);
            put_f32_at(d + 12, point_word(pv, k, s, as));
        }
        for (size_t j = 0; j < per; j++) {
            for (size_t i = 0; i < na; i++, ka++, d += 4) {
                double v = c->analog[ka];
                float out;
                int have = 0;
                if (raw_ok) {
                    double raw;
                    if (ap->analog_raw_float)
                        raw = ((const float *)ap->analog_raw)[ka];
                    else if (ap->analog_unsigned)
                        raw = ((const uint16_t *)ap->analog_raw)[ka];
                    else
                        raw = (int16_t)((const uint16_t *)ap->analog_raw)[ka];
                    double sv = (raw - off[i]) * fac[i] * gen;
                    if (memcmp(&sv, &v, sizeof v) == 0) {
                        out = (float)raw;
                        have = 1;
                    }
                }
                if (!have) {
                    double m = fac[i] * gen;
                    out = (float)(m != 0 && isfinite(m) ? v / m + off[i] : off[i]);
                }
                put_f32_at(d, out);
            }
        }
    }
    free(fac);
    return 0;
}

/* ---- top level -------------------------------------------------------------------- */

static int check_model(const ofm_c3d *c, ofm_error *err)
{
    if (c->npoints > 65535)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: %zu points, the header holds at most "
                             "65535", c->npoints);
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

int ofm_c3d_write_mem(const ofm_c3d *c, void **out, size_t *outlen, ofm_error *err)
{
    *out = NULL;
    *outlen = 0;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "C3D write: no model");
    int rc = check_model(c, err);
    if (rc)
        return rc;

    /* Pass 1 sizes the parameter section (DATA_START's value does not change
     * its size); pass 2 writes everything. */
    size_t data_start = 0;
    wbuf w = {0};
    for (int pass = 0; pass < 2; pass++) {
        gen g = {0};
        build_generated(&g, c, data_start ? data_start : 3);
        if (g.oom) {
            gen_free(&g);
            free(w.b);
            return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
        }
        free(w.b);
        memset(&w, 0, sizeof w);
        uint8_t *h = wb_grow(&w, 512 + 4);
        if (!h) {
            gen_free(&g);
            return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
        }
        memset(h, 0, 516);
        rc = write_params(&w, c, &g, err);
        gen_free(&g);
        if (rc) {
            free(w.b);
            return rc;
        }
        size_t pbytes = w.len - 512;
        size_t blocks = (pbytes + 511) / 512;
        if (blocks == 0)
            blocks = 1;
        data_start = 2 + blocks;
        if (data_start > 65535) {
            free(w.b);
            return ofm_error_set(err, OFM_EUSAGE, "C3D write: parameter section too large");
        }
        uint8_t *pad = wb_grow(&w, blocks * 512 - pbytes);
        if (!pad && blocks * 512 > pbytes) {
            free(w.b);
            return ofm_error_set(err, OFM_ENOMEM, "C3D write: out of memory");
        }
        if (pad)
            memset(pad, 0, blocks * 512 - pbytes);
        /* Parameter section header: key 0x50, block count, Intel. */
        uint8_t *ph = w.b + 512;
        ph[0] = 1;
        ph[1] = 0x50;
        ph[2] = (uint8_t)(blocks > 255 ? 255 : blocks);
        ph[3] = OFM_C3D_INTEL;
    }

    /* Header block. */
    uint8_t *h = w.b;
    h[0] = 2;
    h[1] = 0x50;
    unsigned long first = (unsigned long)(c->first_frame < 1 ? 1 : c->first_frame);
    unsigned long last = first + c->nframes - 1;   /* first - 1 when empty */
    put_u16_at(h + 2, (unsigned)c->npoints);
    put_u16_at(h + 4, (unsigned)(c->nanalog * c->analog_per_frame));
    put_u16_at(h + 6, (unsigned)(first > 65535 ? 65535 : first));
    put_u16_at(h + 8, (unsigned)(last > 65535 ? 65535 : last));
    const c3d_priv *pv = c->priv;
    put_u16_at(h + 10, (unsigned)(pv ? pv->max_gap : 0) & 0xffff);
    float scale = c->point_scale == 0.0f || !isfinite(c->point_scale) ? -1.0f
                                                                      : -fabsf(c->point_scale);
    put_f32_at(h + 12, scale);
    put_u16_at(h + 16, (unsigned)data_start);
    put_u16_at(h + 18, (unsigned)(c->nanalog ? c->analog_per_frame : 0));
    put_f32_at(h + 20, (float)c->point_rate);
    if (c->nevents) {
        put_u16_at(h + 298, 12345);
        put_u16_at(h + 300, (unsigned)c->nevents);
        for (size_t i = 0; i < c->nevents; i++) {
            put_f32_at(h + 304 + 4 * i, c->events[i].time);
            h[376 + i] = (uint8_t)(c->events[i].display ? 1 : 0);
            memset(h + 396 + 4 * i, ' ', 4);
            memcpy(h + 396 + 4 * i, c->events[i].label, strnlen(c->events[i].label, 4));
        }
    }
    if ((rc = write_data(&w, c, err))) {
        free(w.b);
        return rc;
    }
    /* Pad the data to a whole block, as most readers expect. */
    size_t tail = (512 - w.len % 512) % 512;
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

int ofm_c3d_write(const ofm_c3d *c, const char *path, ofm_error *err)
{
    void *buf;
    size_t len;
    int rc = ofm_c3d_write_mem(c, &buf, &len, err);
    if (rc)
        return ofm_error_prefix(err, "%s: ", path);
    size_t pl = strlen(path);
    char *tmp = malloc(pl + 16);
    if (!tmp) {
        free(buf);
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", path);
    }
    memcpy(tmp, path, pl);
    memcpy(tmp + pl, ".tmp.XXXXXX", 12);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        rc = ofm_error_set(err, OFM_EIO, "%s: cannot create temporary file: %s", path,
                           strerror(errno));
        free(tmp);
        free(buf);
        return rc;
    }
    fchmod(fd, 0644);   /* mkstemp makes 0600; outputs are ordinary files */
    FILE *f = fdopen(fd, "wb");
    int ok = f && fwrite(buf, 1, len, f) == len;
    if (f) {
        ok = fflush(f) == 0 && ok;
        ok = fclose(f) == 0 && ok;
    } else {
        close(fd);
    }
    free(buf);
    if (!ok || rename(tmp, path) != 0) {
        rc = ofm_error_set(err, OFM_EIO, "%s: cannot write: %s", path, strerror(errno));
        unlink(tmp);
        free(tmp);
        return rc;
    }
    free(tmp);
    return 0;
}
