/*
 * c3d_model.c — lifetime, parameter look-up and editing of an ofm_c3d, and
 * the unit of its points (POINT:UNITS).
 * Reading is in c3d_read.c, writing in c3d_write.c.
 */
#include "c3d/c3d_priv.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int c3d_mul(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a)
        return 0;
    *out = a * b;
    return 1;
}

char *c3d_strndup_trim(const char *s, size_t n)
{
    size_t len = 0;
    while (len < n && s[len] != '\0')
        len++;
    while (len > 0 && (s[len - 1] == ' ' || s[len - 1] == '\0'))
        len--;
    char *r = malloc(len + 1);
    if (!r)
        return NULL;
    memcpy(r, s, len);
    r[len] = '\0';
    return r;
}

c3d_priv *c3d_priv_get(ofm_c3d *c)
{
    if (!c->priv)
        c->priv = calloc(1, sizeof(c3d_priv));
    return c->priv;
}

void c3d_warn(c3d_priv *pv, const char *fmt, ...)
{
    size_t n = strlen(pv->warning);
    if (n > 0 && n + 2 < sizeof pv->warning) {
        memcpy(pv->warning + n, "; ", 3);
        n += 2;
    }
    if (n + 1 >= sizeof pv->warning)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(pv->warning + n, sizeof pv->warning - n, fmt, ap);
    va_end(ap);
    pv->nwarnings++;
}

void c3d_priv_drop_point_words(ofm_c3d *c)
{
    c3d_priv *p = c->priv;
    if (p) {
        free(p->point_word);
        p->point_word = NULL;
        p->point_word_count = 0;
    }
}

static void free_param(ofm_c3d_param *p)
{
    free(p->name);
    free(p->desc);
    free(p->data);
}

static void free_group(ofm_c3d_group *g)
{
    for (size_t i = 0; i < g->nparams; i++)
        free_param(&g->params[i]);
    free(g->params);
    free(g->name);
    free(g->desc);
}

static void free_strings(char **s, size_t n)
{
    if (!s)
        return;
    for (size_t i = 0; i < n; i++)
        free(s[i]);
    free(s);
}

void ofm_c3d_free(ofm_c3d *c)
{
    if (!c)
        return;
    free_strings(c->point_labels, c->npoints);
    free_strings(c->point_descs, c->npoints);
    free_strings(c->analog_labels, c->nanalog);
    free(c->points);
    free(c->analog);
    for (size_t i = 0; i < c->ngroups; i++)
        free_group(&c->groups[i]);
    free(c->groups);
    free(c->events);
    c3d_priv *p = c->priv;
    if (p) {
        free(p->analog_raw);
        free(p->point_word);
        free(p);
    }
    free(c);
}

const char *ofm_c3d_warning(const ofm_c3d *c)
{
    const c3d_priv *p = c ? c->priv : NULL;
    return p ? p->warning : "";
}

ofm_c3d *ofm_c3d_new(size_t nframes, double point_rate, long first_frame)
{
    ofm_c3d *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->processor = OFM_C3D_INTEL;
    c->is_float = 1;
    c->point_scale = -1.0f;
    c->nframes = nframes;
    c->first_frame = first_frame < 1 ? 1 : first_frame;
    c->point_rate = point_rate;
    c->analog_per_frame = 1;
    c->analog_rate = point_rate;
    if (!c3d_priv_get(c)) {
        free(c);
        return NULL;
    }
    return c;
}

/* ---- look-up ------------------------------------------------------------ */

/* ASCII case folding without a locale call per character: C3D group and
 * parameter names are ASCII (the C3D specification); any other byte
 * compares as itself, whatever the process's locale. */
static int ascii_upper(unsigned char c)
{
    return c >= 'a' && c <= 'z' ? c - ('a' - 'A') : c;
}

static int name_eq(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (ascii_upper((unsigned char)*a) != ascii_upper((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* name_eq(a, b) where fb0 = ascii_upper(b[0]): most names of a group
 * differ in their first letter, so this test decides without a call */
static inline int name_eq_f(const char *a, const char *b, int fb0)
{
    return ascii_upper((unsigned char)a[0]) == fb0 && name_eq(a, b);
}

ofm_c3d_group *ofm_c3d_find_group(const ofm_c3d *c, const char *group)
{
    if (!c || !group)
        return NULL;
    int f0 = ascii_upper((unsigned char)group[0]);
    for (size_t i = 0; i < c->ngroups; i++)
        if (c->groups[i].name && name_eq_f(c->groups[i].name, group, f0))
            return &c->groups[i];
    return NULL;
}

ofm_c3d_param *ofm_c3d_find_param(const ofm_c3d *c, const char *group,
                                  const char *name)
{
    ofm_c3d_group *g = ofm_c3d_find_group(c, group);
    if (!g || !name)
        return NULL;
    int f0 = ascii_upper((unsigned char)name[0]);
    for (size_t i = 0; i < g->nparams; i++)
        if (name_eq_f(g->params[i].name, name, f0))
            return &g->params[i];
    return NULL;
}

int ofm_c3d_param_number(const ofm_c3d *c, const char *group,
                         const char *name, size_t i, double *out)
{
    const ofm_c3d_param *p = ofm_c3d_find_param(c, group, name);
    if (!p || i >= p->count || !p->data)
        return -1;
    switch (p->type) {
    case OFM_C3D_BYTE:
        *out = ((const int8_t *)p->data)[i];
        return 0;
    case OFM_C3D_INT16:
        *out = ((const int16_t *)p->data)[i];
        return 0;
    case OFM_C3D_FLOAT:
        *out = ((const float *)p->data)[i];
        return 0;
    default:
        return -1;
    }
}

int ofm_c3d_param_string(const ofm_c3d *c, const char *group,
                         const char *name, size_t i, char *buf, size_t size)
{
    return ofm_c3d_param_string_of(ofm_c3d_find_param(c, group, name), i, buf,
                                   size);
}

int ofm_c3d_param_string_of(const ofm_c3d_param *p, size_t i, char *buf,
                            size_t size)
{
    if (!p || p->type != OFM_C3D_CHAR || size == 0)
        return -1;
    size_t len = p->ndim == 0 ? p->count : (size_t)p->dims[0];
    size_t n = len ? p->count / len : 0;
    if (p->ndim <= 1)
        n = 1;          /* a scalar or 1-d char parameter is one string */
    if (i >= n)
        return -1;
    const char *s = (const char *)p->data + i * len;
    size_t k = 0;
    while (k < len && s[k] != '\0')
        k++;
    while (k > 0 && (s[k - 1] == ' ' || s[k - 1] == '\0'))
        k--;
    if (k >= size)
        k = size - 1;
    if (k)
        memcpy(buf, s, k);
    buf[k] = '\0';
    return 0;
}

int c3d_analog_is_unsigned(const ofm_c3d *c)
{
    char buf[32];
    if (ofm_c3d_param_string(c, "ANALOG", "FORMAT", 0, buf, sizeof buf) != 0)
        return 0;
    return name_eq(buf, "UNSIGNED");
}

void c3d_analog_factors(const ofm_c3d *c, size_t na, double *fac, double *off,
                        double *gen)
{
    double v;
    *gen = 1.0;
    int uns = c3d_analog_is_unsigned(c);
    const ofm_c3d_param *po = ofm_c3d_find_param(c, "ANALOG", "OFFSET");
    if (ofm_c3d_param_number(c, "ANALOG", "GEN_SCALE", 0, &v) == 0)
        *gen = v;
    for (size_t i = 0; i < na; i++) {
        fac[i] = ofm_c3d_param_number(c, "ANALOG", "SCALE", i, &v) == 0 ? v : 1.0;
        off[i] = 0.0;
        if (ofm_c3d_param_number(c, "ANALOG", "OFFSET", i, &v) == 0) {
            if (uns && po->type == OFM_C3D_INT16)
                v = (uint16_t)((const int16_t *)po->data)[i];
            off[i] = v;
        }
    }
}

long ofm_c3d_point_index(const ofm_c3d *c, const char *label)
{
    if (!c || !label || !c->point_labels)
        return -1;
    for (size_t i = 0; i < c->npoints; i++)
        if (c->point_labels[i] && strcmp(c->point_labels[i], label) == 0)
            return (long)i;
    return -1;
}

/* ---- editing ------------------------------------------------------------ */

static char *dupstr(const char *s)
{
    if (!s)
        s = "";
    size_t n = strlen(s);
    char *r = malloc(n + 1);
    if (r)
        memcpy(r, s, n + 1);
    return r;
}

static ofm_c3d_group *add_group(ofm_c3d *c, const char *name, ofm_error *err)
{
    int id = 0;
    for (size_t i = 0; i < c->ngroups; i++)
        if (c->groups[i].id > id)
            id = c->groups[i].id;
    if (id >= 127) {
        ofm_error_set(err, OFM_EUSAGE, "C3D: no group number left for '%s'", name);
        return NULL;
    }
    ofm_c3d_group *ng = realloc(c->groups, (c->ngroups + 1) * sizeof *ng);
    if (!ng) {
        ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory adding group '%s'", name);
        return NULL;
    }
    c->groups = ng;
    ofm_c3d_group *g = &ng[c->ngroups];
    memset(g, 0, sizeof *g);
    g->id = id + 1;
    g->name = dupstr(name);
    g->desc = dupstr("");
    if (!g->name || !g->desc) {
        free(g->name);
        free(g->desc);
        ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory adding group '%s'", name);
        return NULL;
    }
    c->ngroups++;
    return g;
}

static int valid_name(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    return n > 0 && n <= 127;
}

int ofm_c3d_set_param(ofm_c3d *c, const char *group, const char *name,
                      const char *desc, ofm_c3d_type type, int ndim,
                      const int *dims, const void *data, ofm_error *err)
{
    if (!c || !valid_name(group) || !valid_name(name))
        return ofm_error_set(err, OFM_EUSAGE, "C3D: invalid group or parameter name");
    if (type != OFM_C3D_CHAR && type != OFM_C3D_BYTE && type != OFM_C3D_INT16 &&
        type != OFM_C3D_FLOAT)
        return ofm_error_set(err, OFM_EUSAGE, "C3D: parameter '%s:%s': bad type %d",
                             group, name, (int)type);
    if (ndim < 0 || ndim > 7 || (ndim > 0 && !dims))
        return ofm_error_set(err, OFM_EUSAGE, "C3D: parameter '%s:%s': bad dimensions",
                             group, name);
    size_t count = 1;
    for (int i = 0; i < ndim; i++) {
        if (dims[i] < 0 || !c3d_mul(count, (size_t)dims[i], &count))
            return ofm_error_set(err, OFM_EUSAGE, "C3D: parameter '%s:%s': bad dimensions",
                                 group, name);
    }
    size_t esize = (size_t)abs((int)type), bytes;
    if (!c3d_mul(count, esize, &bytes))
        return ofm_error_set(err, OFM_EUSAGE, "C3D: parameter '%s:%s': too large", group, name);
    if (bytes && !data)
        return ofm_error_set(err, OFM_EUSAGE, "C3D: parameter '%s:%s': no data", group, name);

    void *copy = malloc(bytes ? bytes : 1);
    char *nm = dupstr(name), *ds = dupstr(desc);
    if (!copy || !nm || !ds) {
        free(copy);
        free(nm);
        free(ds);
        return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory setting '%s:%s'", group, name);
    }
    if (bytes)
        memcpy(copy, data, bytes);

    ofm_c3d_group *g = ofm_c3d_find_group(c, group);
    if (!g && !(g = add_group(c, group, err))) {
        free(copy);
        free(nm);
        free(ds);
        return err ? err->code : OFM_ENOMEM;
    }
    /* the first of that name is the one ofm_c3d_find_param() and so every
     * reader sees: replace it, and drop later namesakes a file may carry,
     * so what is set is what is read back */
    ofm_c3d_param *p = NULL;
    size_t kept = 0;
    int f0 = ascii_upper((unsigned char)name[0]);
    for (size_t i = 0; i < g->nparams; i++) {
        if (name_eq_f(g->params[i].name, name, f0)) {
            if (!p) {
                p = &g->params[kept];
            } else {
                free_param(&g->params[i]);
                continue;
            }
        }
        if (kept != i)
            g->params[kept] = g->params[i];
        kept++;
    }
    g->nparams = kept;
    int locked = 0;
    if (p) {
        locked = p->locked;
        if (!desc) {            /* keep the old description */
            free(ds);
            ds = p->desc;
            p->desc = NULL;
        }
        free_param(p);
    } else {
        ofm_c3d_param *np = realloc(g->params, (g->nparams + 1) * sizeof *np);
        if (!np) {
            free(copy);
            free(nm);
            free(ds);
            return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory setting '%s:%s'", group, name);
        }
        g->params = np;
        p = &np[g->nparams++];
    }
    memset(p, 0, sizeof *p);
    p->name = nm;
    p->desc = ds;
    p->locked = locked;
    p->type = type;
    p->ndim = ndim;
    for (int i = 0; i < ndim; i++)
        p->dims[i] = dims[i];
    p->count = count;
    p->data = copy;
    return OFM_OK;
}

/* Hash of a name with ASCII letters upper-cased (names compare so). */
static uint32_t name_hash(const char *s)
{
    uint32_t h = 2166136261u;
    for (; *s; s++)
        h = (h ^ (uint32_t)ascii_upper((unsigned char)*s)) * 16777619u;
    return h;
}

/* The list's entry of name: the first index i with names[i] equal to it
 * (ASCII case folded), or -1; slot is an open-addressing table of cap
 * (a power of two) list indexes, -1 for an empty slot. */
static long list_find(const long *slot, size_t cap, const char *const *names,
                      const char *name)
{
    for (size_t k = name_hash(name) & (cap - 1);; k = (k + 1) & (cap - 1)) {
        if (slot[k] < 0)
            return -1;
        if (name_eq(names[slot[k]], name))
            return slot[k];
    }
}

/* Fill p (already freed or fresh) as ofm_c3d_set_param does for a float
 * of dimension [1] with an empty description; nm, ds and data are owned
 * by p from here. */
static void float1_fill(ofm_c3d_param *p, char *nm, char *ds, float *data, int locked)
{
    memset(p, 0, sizeof *p);
    p->name = nm;
    p->desc = ds;
    p->locked = locked;
    p->type = OFM_C3D_FLOAT;
    p->ndim = 1;
    p->dims[0] = 1;
    p->count = 1;
    p->data = data;
}

#define NOT_FIRST SIZE_MAX

int ofm_c3d_set_float_list(ofm_c3d *c, const char *group, size_t n,
                           const char *const *names, const float *values,
                           ofm_error *err)
{
    if (!c || !valid_name(group))
        return ofm_error_set(err, OFM_EUSAGE, "C3D: invalid group or parameter name");
    for (size_t i = 0; i < n; i++)
        if (!valid_name(names[i]))
            return ofm_error_set(err, OFM_EUSAGE, "C3D: invalid group or parameter name");
    if (n == 0)
        return OFM_OK;
    size_t cap = 16;
    while (cap < 2 * n)
        cap *= 2;
    long *slot = malloc(cap * sizeof *slot);
    /* last[i]: for a name's first index, the index of its last
     * occurrence; NOT_FIRST for a later namesake */
    size_t *last = malloc(n * sizeof *last);
    unsigned char *placed = calloc(n, 1);
    char **nm = calloc(n, sizeof *nm), **ds = calloc(n, sizeof *ds);
    float **dt = calloc(n, sizeof *dt);
    int rc = slot && last && placed && nm && ds && dt ? OFM_OK : OFM_ENOMEM;
    size_t nnew = 0;
    if (rc == OFM_OK) {
        for (size_t k = 0; k < cap; k++)
            slot[k] = -1;
        for (size_t i = 0; i < n; i++) {
            long j = list_find(slot, cap, names, names[i]);
            if (j >= 0) {
                last[j] = i;
                last[i] = NOT_FIRST;
                continue;
            }
            size_t k = name_hash(names[i]) & (cap - 1);
            while (slot[k] >= 0)
                k = (k + 1) & (cap - 1);
            slot[k] = (long)i;
            last[i] = i;
        }
        /* every copy first, so that a failure changes nothing */
        for (size_t i = 0; i < n && rc == OFM_OK; i++) {
            if (last[i] == NOT_FIRST)
                continue; /* a later namesake: its values go to the first */
            nm[i] = dupstr(names[last[i]]);
            ds[i] = dupstr("");
            dt[i] = malloc(sizeof(float));
            if (!nm[i] || !ds[i] || !dt[i])
                rc = OFM_ENOMEM;
            else
                *dt[i] = values[last[i]];
            nnew++;
        }
    }
    ofm_c3d_group *g = NULL;
    if (rc == OFM_OK && !(g = ofm_c3d_find_group(c, group)) && !(g = add_group(c, group, err)))
        rc = err ? err->code : OFM_ENOMEM;
    if (rc == OFM_OK && nnew) { /* room for all of them at the end */
        ofm_c3d_param *np = realloc(g->params, (g->nparams + nnew) * sizeof *np);
        if (np)
            g->params = np;
        else
            rc = OFM_ENOMEM;
    }
    if (rc == OFM_OK) {
        /* the stored ones: the first of a listed name takes its values in
         * its place, later namesakes go (as ofm_c3d_set_param does) */
        size_t kept = 0;
        for (size_t i = 0; i < g->nparams; i++) {
            long j = list_find(slot, cap, names, g->params[i].name);
            if (j >= 0 && placed[j]) {
                free_param(&g->params[i]);
                continue;
            }
            if (j >= 0) {
                int locked = g->params[i].locked;
                free_param(&g->params[i]);
                float1_fill(&g->params[i], nm[j], ds[j], dt[j], locked);
                nm[j] = ds[j] = NULL;
                dt[j] = NULL;
                placed[j] = 1;
            }
            if (kept != i)
                g->params[kept] = g->params[i];
            kept++;
        }
        g->nparams = kept;
        /* the new ones at the end, in the order of the list */
        for (size_t i = 0; i < n; i++) {
            if (!nm[i] || placed[i])
                continue;
            float1_fill(&g->params[g->nparams++], nm[i], ds[i], dt[i], 0);
            nm[i] = ds[i] = NULL;
            dt[i] = NULL;
        }
    }
    for (size_t i = 0; nm && ds && dt && i < n; i++) {
        free(nm[i]);
        free(ds[i]);
        free(dt[i]);
    }
    free(slot);
    free(last);
    free(placed);
    free(nm);
    free(ds);
    free(dt);
    if (rc == OFM_ENOMEM && err && err->code == OFM_OK)
        ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory setting %zu parameters of '%s'", n,
                      group);
    return rc;
}

int ofm_c3d_set_float(ofm_c3d *c, const char *group, const char *name,
                      double value, ofm_error *err)
{
    float f = (float)value;
    return ofm_c3d_set_param(c, group, name, NULL, OFM_C3D_FLOAT, 0, NULL, &f, err);
}

int ofm_c3d_set_strings(ofm_c3d *c, const char *group, const char *name,
                        size_t n, const char *const *strings, ofm_error *err)
{
    size_t w = 1;
    for (size_t i = 0; i < n; i++) {
        size_t l = strings[i] ? strlen(strings[i]) : 0;
        if (l > w)
            w = l;
    }
    if (w > 255 || n > 32767)
        return ofm_error_set(err, OFM_EUSAGE, "C3D: parameter '%s:%s': strings too long or too many",
                             group, name);
    size_t bytes = w * n;
    char *buf = malloc(bytes ? bytes : 1);
    if (!buf)
        return ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory setting '%s:%s'", group, name);
    memset(buf, ' ', bytes);
    for (size_t i = 0; i < n; i++)
        if (strings[i])
            memcpy(buf + i * w, strings[i], strlen(strings[i]));
    int dims[2] = {(int)w, (int)n};
    int rc = ofm_c3d_set_param(c, group, name, NULL, OFM_C3D_CHAR, 2, dims, buf, err);
    free(buf);
    return rc;
}

int ofm_c3d_remove_param(ofm_c3d *c, const char *group, const char *name)
{
    ofm_c3d_group *g = ofm_c3d_find_group(c, group);
    if (!g || !name)
        return -1;
    for (size_t i = 0; i < g->nparams; i++) {
        if (name_eq(g->params[i].name, name)) {
            free_param(&g->params[i]);
            memmove(&g->params[i], &g->params[i + 1],
                    (g->nparams - i - 1) * sizeof g->params[0]);
            g->nparams--;
            return 0;
        }
    }
    return -1;
}

/* ---- point channels ------------------------------------------------------ */

long ofm_c3d_add_points(ofm_c3d *c, size_t n, const char *const *labels,
                        const char *const *descs, ofm_error *err)
{
    if (!c || n == 0 || !labels)
        return -1;
    size_t np = c->npoints + n, cells;
    if (np < n || !c3d_mul(c->nframes, np, &cells) ||
        !c3d_mul(cells, 4 * sizeof(float), &cells)) {
        ofm_error_set(err, OFM_ENOMEM, "C3D: too many samples adding point '%s'",
                      labels[0] ? labels[0] : "");
        return -1;
    }
    char **nl = realloc(c->point_labels, np * sizeof *nl);
    if (nl)
        c->point_labels = nl;
    char **nd = realloc(c->point_descs, np * sizeof *nd);
    if (nd)
        c->point_descs = nd;
    float *pts = nl && nd ? malloc(cells ? cells : 1) : NULL;
    int ok = pts != NULL;
    size_t k = 0;
    for (; ok && k < n; k++) {
        nl[c->npoints + k] = dupstr(labels[k]);
        nd[c->npoints + k] = dupstr(descs ? descs[k] : "");
        ok = nl[c->npoints + k] && nd[c->npoints + k];
    }
    if (!ok) {
        for (size_t j = 0; j < k; j++) {
            free(nl[c->npoints + j]);
            free(nd[c->npoints + j]);
        }
        free(pts);
        ofm_error_set(err, OFM_ENOMEM, "C3D: out of memory adding point '%s'",
                      labels[0] ? labels[0] : "");
        return -1;
    }
    /* Re-lay the frames once with the new channels; their samples are
     * invalid. */
    for (size_t f = 0; f < c->nframes; f++) {
        float *dst = pts + f * np * 4;
        if (c->npoints)
            memcpy(dst, c->points + f * c->npoints * 4, c->npoints * 4 * sizeof(float));
        for (size_t j = c->npoints; j < np; j++) {
            float *s = dst + j * 4;
            s[0] = s[1] = s[2] = 0.0f;
            s[3] = -1.0f;
        }
    }
    free(c->points);
    c->points = pts;
    long first = (long)c->npoints;
    c->npoints = np;
    c3d_priv_drop_point_words(c);
    return first;
}

long ofm_c3d_add_point(ofm_c3d *c, const char *label, const char *desc,
                       ofm_error *err)
{
    return ofm_c3d_add_points(c, 1, &label, &desc, err);
}

int ofm_c3d_remove_point(ofm_c3d *c, size_t p)
{
    if (!c || p >= c->npoints)
        return -1;
    size_t np = c->npoints - 1;
    for (size_t f = 0; f < c->nframes; f++) {
        const float *src = c->points + f * c->npoints * 4;
        float *dst = c->points + f * np * 4;
        memmove(dst, src, p * 4 * sizeof(float));
        memmove(dst + p * 4, src + (p + 1) * 4, (np - p) * 4 * sizeof(float));
    }
    free(c->point_labels[p]);
    free(c->point_descs[p]);
    memmove(&c->point_labels[p], &c->point_labels[p + 1], (np - p) * sizeof(char *));
    memmove(&c->point_descs[p], &c->point_descs[p + 1], (np - p) * sizeof(char *));
    c->npoints = np;
    c3d_priv_drop_point_words(c);
    return 0;
}

/* ---- units -------------------------------------------------------------- */

/* u equals one of the names (NULL-ended), case aside. */
static int unit_is(const char *u, const char *const *names)
{
    for (; *names; names++) {
        const char *a = u, *b = *names;
        while (*a && tolower((unsigned char)*a) == *b)
            a++, b++;
        if (!*a && !*b)
            return 1;
    }
    return 0;
}

double ofm_units_mm(const char *u)
{
    static const char *const mm[] = {"mm", "millimeter", "millimeters", "millimetre",
                                     "millimetres", NULL};
    static const char *const cm[] = {"cm", "centimeter", "centimeters", "centimetre",
                                     "centimetres", NULL};
    static const char *const m[] = {"m", "meter", "meters", "metre", "metres", NULL};
    while (*u == ' ')
        u++;
    if (!*u || unit_is(u, mm))
        return 1.0;
    if (unit_is(u, m))
        return 1000.0;
    if (unit_is(u, cm))
        return 10.0;
    return 0.0;
}

int ofm_c3d_point_mm(const ofm_c3d *c, double *mm, ofm_error *err)
{
    char units[64];
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    if ((*mm = ofm_units_mm(units)) == 0.0)
        return ofm_error_set(err, OFM_EFORMAT, "POINT:UNITS '%s' is not m, cm or mm", units);
    return OFM_OK;
}
