/*
 * c3d_read.c — parse a C3D file held in memory into an ofm_c3d.
 *
 * One pass over the buffer: header (block 1), parameter records (chained by
 * their "offset to next" word), then the data section decoded straight into
 * the float/double arrays. Every size and offset is checked against the
 * buffer length before it is used; errors name the byte offset.
 */
#include "c3d/c3d_priv.h"
#include "c3d/c3d_file.h"
#include "platform/platform.h"
#include "util/fmt.h"
#include "util/paths.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The input: bytes [0, len) are in memory at b; the file is flen bytes.
 * From memory len == flen. From a file (f != NULL) only the header and
 * parameter sections are loaded (ensure()); the data section is decoded
 * in chunks straight into the model, so a file over C3D_READ_WHOLE is never
 * held whole. */
typedef struct rd {
    const uint8_t *b;
    size_t len;
    const char *name;     /* for messages */
    int proc;             /* ofm_c3d_processor */
    ofm_error *err;
    size_t flen;
    FILE *f;
    uint8_t *own;         /* file mode: the loaded prefix (b = own + base) */
    size_t base;          /* leading bytes skipped before the header */
} rd;

/* Files up to this size are read whole, in one read(2); larger ones in
 * file mode, their data section a chunk at a time. */
#define C3D_READ_WHOLE (1024 * 1024)

/* File mode: make bytes [0, n) available (n <= flen). */
static int ensure(rd *r, size_t n)
{
    if (!r->f || n <= r->len)
        return 0;
    if (n > r->flen)
        n = r->flen;
    uint8_t *nb = realloc(r->own, r->base + n + 1);
    if (!nb)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    r->own = nb;
    size_t want = n - r->len;
    if (fseek(r->f, (long)(r->base + r->len), SEEK_SET) != 0 ||
        fread(nb + r->base + r->len, 1, want, r->f) != want)
        return ofm_error_set(r->err, OFM_EIO, "%s: read error at byte %zu", r->name, r->len);
    r->b = nb + r->base;
    r->len = n;
    return 0;
}

/* ---- scalar decoding (caller has checked the bounds) --------------------- */

static uint16_t get_u16(const rd *r, size_t off)
{
    const uint8_t *p = r->b + off;
    if (r->proc == OFM_C3D_MIPS)
        return (uint16_t)(p[0] << 8 | p[1]);
    return (uint16_t)(p[0] | p[1] << 8);
}

static int16_t get_i16(const rd *r, size_t off)
{
    return (int16_t)get_u16(r, off);
}

static float bits_to_float(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* DEC VAX F_floating: two little-endian 16-bit words, the first holding
 * sign, 8-bit exponent (bias 128) and the high fraction bits; the value is
 * 0.1f x 2^(e-128), i.e. the IEEE bit pattern after swapping the words has
 * an exponent two too large. */
static float dec_to_float(const uint8_t *p)
{
    uint32_t u = (uint32_t)p[2] | (uint32_t)p[3] << 8 | (uint32_t)p[0] << 16 |
                 (uint32_t)p[1] << 24;
    uint32_t e = (u >> 23) & 0xff;
    if (e == 0)   /* zero; with the sign set a "reserved operand": keep the
                   * sign so a residual word reads as negative (invalid) */
        return (u >> 31) ? -0.0f : 0.0f;
    if (e > 2)
        return bits_to_float(u - (2u << 23));
    return bits_to_float(u) / 4.0f;   /* result is subnormal in IEEE */
}

static float get_f32(const rd *r, size_t off)
{
    const uint8_t *p = r->b + off;
    switch (r->proc) {
    case OFM_C3D_DEC:
        return dec_to_float(p);
    case OFM_C3D_MIPS:
        return bits_to_float((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 |
                             (uint32_t)p[2] << 8 | (uint32_t)p[3]);
    default:
        return bits_to_float((uint32_t)p[0] | (uint32_t)p[1] << 8 |
                             (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
    }
}

static int fail(rd *r, size_t off, const char *fmt, const char *what)
{
    char msg[512];
    snprintf(msg, sizeof msg, fmt, what);
    return ofm_error_set(r->err, OFM_EFORMAT, "%s: %s at byte %zu", r->name, msg, off);
}

/* ---- parameter section ---------------------------------------------------- */

static ofm_c3d_group *group_by_id(ofm_c3d *c, int id, int create)
{
    for (size_t i = 0; i < c->ngroups; i++)
        if (c->groups[i].id == id)
            return &c->groups[i];
    if (!create)
        return NULL;
    ofm_c3d_group *ng = realloc(c->groups, (c->ngroups + 1) * sizeof *ng);
    if (!ng)
        return NULL;
    c->groups = ng;
    ofm_c3d_group *g = &ng[c->ngroups++];
    memset(g, 0, sizeof *g);
    g->id = id;
    return g;
}

/* Room for one more parameter. Capacity doubles at powers of two so a
 * section of many tiny records stays linear (ofm_c3d_group has no capacity
 * field; after reading, editing grows one at a time). */
static ofm_c3d_param *grow_params(ofm_c3d_group *g)
{
    size_t n = g->nparams;
    if (n != 0 && (n & (n - 1)) != 0)
        return g->params;
    size_t cap = n ? 2 * n : 1;
    return realloc(g->params, cap * sizeof *g->params);
}

/* Decode one parameter's data into host order. */
static void *decode_param_data(rd *r, size_t off, int type, size_t count)
{
    size_t bytes = count * (size_t)abs(type);
    void *d = malloc(bytes ? bytes : 1);
    if (!d)
        return NULL;
    if (type == OFM_C3D_CHAR || type == OFM_C3D_BYTE) {
        memcpy(d, r->b + off, count);
    } else if (type == OFM_C3D_INT16) {
        int16_t *v = d;
        for (size_t i = 0; i < count; i++)
            v[i] = get_i16(r, off + 2 * i);
    } else {
        float *v = d;
        for (size_t i = 0; i < count; i++)
            v[i] = get_f32(r, off + 4 * i);
    }
    return d;
}

/* a, b, c and d joined into out (size bytes, cut to fit): the name of a
 * parameter for messages, built for every record without snprintf. */
static void join3(char *out, size_t size, const char *a, const char *b,
                  const char *c, const char *d)
{
    const char *part[4] = {a, b, c, d};
    size_t len = 0;
    for (int k = 0; k < 4; k++) {
        size_t n = strlen(part[k]);
        if (n > size - 1 - len)
            n = size - 1 - len;
        memcpy(out + len, part[k], n);
        len += n;
    }
    out[len] = '\0';
}

/* Parse records from `start` to `end`. Returns 0, or an error code for
 * out-of-memory; a corrupt record stops the loop with a warning in *warn
 * (the caller decides whether what came before is enough). */
static int parse_params(rd *r, ofm_c3d *c, size_t start, size_t end,
                        char *warn, size_t warnsz)
{
    size_t pos = start;
    char what[300];
    size_t nparams = 0;
    for (size_t i = 0; i < c->ngroups; i++)
        nparams += c->groups[i].nparams;
    while (pos + 2 <= end) {
        int nlen = (int8_t)r->b[pos];
        int gid = (int8_t)r->b[pos + 1];
        if (nlen == 0)
            break;              /* end of records */
        int locked = nlen < 0;
        size_t n = (size_t)abs(nlen);
        size_t rec = pos;
        if (gid == 0) {
            snprintf(warn, warnsz, "%.80s: parameter record at byte %zu has group number 0; "
                     "parameters after it ignored", r->name, rec);
            return 0;
        }
        if (pos + 2 + n + 2 > end) {
            snprintf(warn, warnsz, "%.80s: parameter record at byte %zu runs past the end of the "
                     "parameter section (byte %zu); parameters after it ignored", r->name, rec, end);
            return 0;
        }
        char *name = c3d_strndup_trim((const char *)r->b + pos + 2, n);
        if (!name)
            return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
        size_t offpos = pos + 2 + n;
        int next = get_i16(r, offpos);
        size_t q = offpos + 2;
        if (gid > 0 && nparams >= OFM_C3D_MAX_PARAMS) {
            free(name);
            snprintf(warn, warnsz, "%.80s: more than %d parameters (record at byte %zu); "
                     "parameters after it ignored", r->name, OFM_C3D_MAX_PARAMS, rec);
            return 0;
        }
        ofm_c3d_group *g = group_by_id(c, abs(gid), 1);
        if (!g) {
            free(name);
            return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
        }
        if (gid > 0 && !g->name) {
            char num[24];
            ofm_fmt_long(num, (long)g->id);
            join3(what, sizeof what, "GROUP", num, ":", name);
        } else {
            join3(what, sizeof what, gid > 0 ? g->name : "", gid > 0 ? ":" : "", name, "");
        }
        for (char *q = what; *q; q++)   /* messages are one printable line */
            if ((unsigned char)*q < 0x20 || (unsigned char)*q >= 0x7f)
                *q = '?';
        int bad = 0;
        const char *why = "";
        if (gid < 0) {
            if (q + 1 > end) {
                bad = 1;
                why = "description runs past the parameter section";
            } else {
                size_t dl = r->b[q];
                if (q + 1 + dl > end) {
                    bad = 1;
                    why = "description runs past the parameter section";
                } else if (g->name) {
                    /* A second definition of the group: keep the first. */
                } else {
                    g->name = name;
                    name = NULL;
                    g->locked = locked;
                    g->desc = c3d_strndup_trim((const char *)r->b + q + 1, dl);
                    if (!g->desc) {
                        free(name);
                        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
                    }
                }
            }
        } else {
            ofm_c3d_param p;
            memset(&p, 0, sizeof p);
            if (q + 2 > end) {
                bad = 1;
                why = "header runs past the parameter section";
            } else {
                int type = (int8_t)r->b[q];
                int ndim = r->b[q + 1];
                size_t count = 1;
                if (type != -1 && type != 1 && type != 2 && type != 4) {
                    bad = 1;
                    why = "invalid data type";
                } else if (ndim > 7) {
                    bad = 1;
                    why = "more than 7 dimensions";
                } else if (q + 2 + (size_t)ndim > end) {
                    bad = 1;
                    why = "dimensions exceed the parameter section";
                } else {
                    for (int i = 0; i < ndim; i++) {
                        p.dims[i] = r->b[q + 2 + i];
                        count *= (size_t)p.dims[i];   /* <= 255^7: no overflow */
                    }
                    size_t dpos = q + 2 + (size_t)ndim;
                    size_t bytes = count * (size_t)abs(type);
                    if (bytes > end - dpos || end - dpos - bytes < 1) {
                        bad = 1;
                        why = "dimensions exceed the parameter section";
                    } else {
                        size_t dl = r->b[dpos + bytes];
                        if (dpos + bytes + 1 + dl > end) {
                            bad = 1;
                            why = "description runs past the parameter section";
                        } else {
                            p.name = name;
                            p.locked = locked;
                            p.type = (ofm_c3d_type)type;
                            p.ndim = ndim;
                            p.count = count;
                            p.data = decode_param_data(r, dpos, type, count);
                            p.desc = c3d_strndup_trim((const char *)r->b + dpos + bytes + 1, dl);
                            ofm_c3d_param *np = grow_params(g);
                            if (!p.data || !p.desc || !np) {
                                free(p.data);
                                free(p.desc);
                                free(name);
                                if (np)
                                    g->params = np;
                                return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
                            }
                            g->params = np;
                            g->params[g->nparams++] = p;
                            nparams++;
                            name = NULL;
                        }
                    }
                }
            }
        }
        free(name);
        if (bad) {
            snprintf(warn, warnsz, "%.60s: parameter '%.80s' at byte %zu: %.50s; parameters after it ignored",
                     r->name, what, rec, why);
            return 0;
        }
        if (next == 0)
            break;
        if (next < 0) {
            snprintf(warn, warnsz, "%.60s: parameter '%.80s' at byte %zu: offset to next record %d "
                     "points backwards; parameters after it ignored", r->name, what, rec, next);
            return 0;
        }
        pos = offpos + (size_t)next;
    }
    return 0;
}

/* Give unnamed groups (parameters seen but no group record, or a blank
 * name) and blank-named parameters a name, so the model can be written. */
static int name_orphan_groups(rd *r, ofm_c3d *c)
{
    for (size_t i = 0; i < c->ngroups; i++) {
        ofm_c3d_group *g = &c->groups[i];
        if (g->name && !g->name[0]) {
            free(g->name);
            g->name = NULL;
        }
        for (size_t k = 0; k < g->nparams; k++) {
            if (g->params[k].name[0])
                continue;
            char buf[32];
            snprintf(buf, sizeof buf, "PARAM%zu", k + 1);
            char *nm = c3d_strndup_trim(buf, strlen(buf));
            if (!nm)
                return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
            free(g->params[k].name);
            g->params[k].name = nm;
        }
        if (!g->name) {
            char buf[32];
            snprintf(buf, sizeof buf, "GROUP%d", g->id);
            g->name = c3d_strndup_trim(buf, strlen(buf));
        }
        if (!g->desc)
            g->desc = c3d_strndup_trim("", 0);
        if (!g->name || !g->desc)
            return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    }
    return 0;
}

/* ---- parameter helpers --------------------------------------------------- */

/* Integer value of a numeric parameter element; 16-bit integers are read as
 * unsigned when `as_unsigned` (counts that may exceed 32767). */
static int pnum(const ofm_c3d *c, const char *g, const char *n, size_t i,
                int as_unsigned, double *out)
{
    const ofm_c3d_param *p = ofm_c3d_find_param(c, g, n);
    if (!p || i >= p->count)
        return -1;
    if (p->type == OFM_C3D_INT16 && as_unsigned) {
        *out = (uint16_t)((const int16_t *)p->data)[i];
        return 0;
    }
    if (p->type == OFM_C3D_BYTE && as_unsigned) {
        *out = (uint8_t)((const int8_t *)p->data)[i];
        return 0;
    }
    return ofm_c3d_param_number(c, g, n, i, out);
}

/* A count or block number: a numeric element (16-bit integers unsigned)
 * that is finite and in 0..4294967295, truncated; -1 otherwise (so no
 * out-of-range float-to-integer conversion can happen). */
static int pcount(const ofm_c3d *c, const char *g, const char *n, size_t i, size_t *out)
{
    double v;
    if (pnum(c, g, n, i, 1, &v) != 0 || !(v >= 0) || !(v <= 4294967295.0))
        return -1;
    *out = (size_t)v;
    return 0;
}

/* 1 when name is base (case-insensitive), k when it is base followed by
 * the decimal k (2..999, no leading zero), else 0. */
static int name_part(const char *name, const char *base)
{
    for (; *base; name++, base++)
        if (toupper((unsigned char)*name) != toupper((unsigned char)*base))
            return 0;
    if (!*name)
        return 1;
    if (*name < '1' || *name > '9')
        return 0;
    int k = 0;
    for (; *name; name++) {
        if (*name < '0' || *name > '9' || k >= 1000)
            return 0;
        k = k * 10 + (*name - '0');
    }
    return k >= 2 ? k : 0;
}

/* Fill out[0..n) from LABELS, LABELS2, LABELS3, ... of a group. */
static int collect_strings(rd *r, const ofm_c3d *c, const char *group,
                           const char *base, size_t n, char ***out)
{
    char **s = calloc(n ? n : 1, sizeof *s);
    if (!s)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    /* One pass over the group files BASE, BASE2 .. BASE999 (first of each
     * name, as ofm_c3d_find_param would find it): a look-up per part would
     * be quadratic in the number of parameters. */
    enum { MAX_PARTS = 1000 };
    const ofm_c3d_param **parts = calloc(MAX_PARTS, sizeof *parts);
    if (!parts) {
        free(s);
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    }
    const ofm_c3d_group *g = ofm_c3d_find_group(c, group);
    for (size_t i = 0; g && i < g->nparams; i++) {
        int part = name_part(g->params[i].name, base);
        if (part > 0 && part < MAX_PARTS && !parts[part])
            parts[part] = &g->params[i];
    }
    size_t k = 0;
    for (int part = 1; k < n && part < MAX_PARTS; part++) {
        const ofm_c3d_param *p = parts[part];
        if (!p)
            break;
        if (p->type != OFM_C3D_CHAR)
            continue;
        size_t w = p->ndim >= 1 ? (size_t)p->dims[0] : p->count;
        size_t m = p->ndim >= 2 ? (w ? p->count / w : 0) : (p->count ? 1 : 0);
        for (size_t j = 0; j < m && k < n; j++, k++) {
            s[k] = c3d_strndup_trim((const char *)p->data + j * w, w);
            if (!s[k])
                goto nomem;
        }
    }
    free(parts);
    for (; k < n; k++) {
        s[k] = c3d_strndup_trim("", 0);
        if (!s[k])
            goto nomem;
    }
    *out = s;
    return 0;
nomem:
    free(parts);
    for (size_t j = 0; j < n; j++)
        free(s[j]);
    free(s);
    return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
}

/* ---- data shape ----------------------------------------------------------- */

/* Analog channels and samples per frame. */
typedef struct shape {
    size_t na, per;
} shape;

/* The header's analog shape: word 3 = channels x samples per frame (the
 * total per frame), word 10 = samples per frame; ANALOG:USED splits the
 * total when word 10 is 0 or disagrees. */
static shape header_shape(size_t hanalog, size_t hper, size_t na_used)
{
    size_t per = hper, na = na_used;
    if (hanalog == 0) {
        na = 0;
        per = 0;
    } else if (per == 0) {
        per = na ? hanalog / na : 0;
        if (per * na != hanalog) {
            na = hanalog;
            per = 1;
        }
    } else if (na * per != hanalog) {
        na = hanalog / per;
        if (na * per != hanalog) {
            na = hanalog;
            per = 1;
        }
    }
    return (shape){na, per};
}

/* Frame count the file claims for frames that `fits` of fit in the data
 * section: header words 4 and 5 are 16-bit (a first frame of 0 is taken
 * as 1). Longer trials carry TRIAL:ACTUAL_START_FIELD/END_FIELD (two
 * words each, low first), POINT:LONG_FRAMES (float) or a POINT:FRAMES
 * count (float, or int16 read as unsigned); they are used when they say
 * more than the header and the data section holds them. */
static void claimed_frames(const ofm_c3d *c, size_t hfirst, size_t hlast, size_t fits,
                           size_t *first_out, size_t *n_out)
{
    size_t first = hfirst ? hfirst : 1;
    size_t nframes = hlast >= first ? hlast - first + 1 : 0;
    size_t s0, s1, e0, e1;
    double v;
    if (pcount(c, "TRIAL", "ACTUAL_START_FIELD", 0, &s0) == 0 &&
        pcount(c, "TRIAL", "ACTUAL_START_FIELD", 1, &s1) == 0 &&
        pcount(c, "TRIAL", "ACTUAL_END_FIELD", 0, &e0) == 0 &&
        pcount(c, "TRIAL", "ACTUAL_END_FIELD", 1, &e1) == 0) {
        uint32_t ts = (uint32_t)(s0 & 0xffff) | (uint32_t)(s1 & 0xffff) << 16;
        uint32_t te = (uint32_t)(e0 & 0xffff) | (uint32_t)(e1 & 0xffff) << 16;
        size_t n = (size_t)(te - ts) + 1;
        if (te >= ts && ts > 0 && n > nframes && n <= fits) {
            first = ts;
            nframes = n;
        } else if (ts > 0 && te + 1 == ts && nframes == 0) {
            first = ts; /* an empty trial's first frame (as written for one) */
        }
    }
    const char *longer[2] = {"LONG_FRAMES", "FRAMES"};
    for (int k = 0; k < 2; k++)
        if (pnum(c, "POINT", longer[k], 0, 1, &v) == 0 && v > (double)nframes && v < 4e9 &&
            (size_t)v <= fits)
            nframes = (size_t)v;
    *first_out = first;
    *n_out = nframes;
}

/* One analog shape against the data section of `avail` bytes. */
typedef struct shape_fit {
    size_t frame_bytes;   /* bytes of one frame */
    size_t fits;          /* whole frames the data section holds */
    size_t first, nframes;/* the frames claimed */
    size_t slack;         /* bytes of the data section after them */
    int exact;            /* they fill the data section but for less than
                             one 512-byte block (padding) */
} shape_fit;

static int fit_shape(const ofm_c3d *c, shape s, size_t es, size_t avail, size_t hfirst,
                     size_t hlast, shape_fit *out)
{
    size_t frame_vals, av, fb;
    if (!c3d_mul(c->npoints, 4, &frame_vals) || !c3d_mul(s.na, s.per, &av) ||
        frame_vals + av < frame_vals || !c3d_mul(frame_vals + av, es, &fb))
        return -1;
    out->frame_bytes = fb;
    out->fits = fb ? avail / fb : SIZE_MAX;
    claimed_frames(c, hfirst, hlast, out->fits, &out->first, &out->nframes);
    out->exact = fb && out->nframes && out->nframes <= out->fits &&
                 avail - out->nframes * fb < 512;
    out->slack = out->exact ? avail - out->nframes * fb : SIZE_MAX;
    return 0;
}

/* ---- header events ------------------------------------------------------- */

static int read_events(rd *r, ofm_c3d *c)
{
    int n = get_i16(r, 300);
    if (get_u16(r, 298) != 12345 && n == 0)
        return 0;
    if (n <= 0)
        return 0;
    if (n > 18)
        n = 18;
    c->events = calloc((size_t)n, sizeof *c->events);
    if (!c->events)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    c->nevents = (size_t)n;
    for (int i = 0; i < n; i++) {
        ofm_c3d_event *e = &c->events[i];
        e->time = get_f32(r, 304 + 4 * (size_t)i);
        e->display = r->b[376 + i];
        memcpy(e->label, r->b + 396 + 4 * i, 4);
        e->label[4] = '\0';
        for (int k = 3; k >= 0 && (e->label[k] == ' ' || e->label[k] == '\0'); k--)
            e->label[k] = '\0';
    }
    return 0;
}

/* ---- data section --------------------------------------------------------- */

/* Scalar decoders with the processor as a compile-time constant once
 * inlined into the per-format loops below. */
static inline float f32_as(const uint8_t *p, int proc)
{
    if (proc == OFM_C3D_INTEL) {
        uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                     (uint32_t)p[3] << 24;
        return bits_to_float(u);
    }
    if (proc == OFM_C3D_MIPS)
        return bits_to_float((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 |
                             (uint32_t)p[2] << 8 | (uint32_t)p[3]);
    return dec_to_float(p);
}

static inline int16_t i16_as(const uint8_t *p, int proc)
{
    if (proc == OFM_C3D_MIPS)
        return (int16_t)(uint16_t)(p[0] << 8 | p[1]);
    return (int16_t)(uint16_t)(p[0] | p[1] << 8);
}

/* First word that differs from what the writer would store: from now on
 * keep raw words; earlier samples had canonical words, re-derive them. */
static float *start_words(ofm_c3d *c, c3d_priv *pv, size_t k, float as)
{
    size_t cells = c->nframes * c->npoints;   /* checked by the caller */
    pv->point_word = malloc(cells * sizeof(float));
    if (!pv->point_word)
        return NULL;
    pv->point_word_count = cells;
    for (size_t j = 0; j < k; j++)
        pv->point_word[j] = c3d_word_from_residual(c->points[4 * j + 3], as);
    return pv->point_word + k;
}

/* Decode nf frames starting at frame f0 from b (frame f0's first byte). */
static inline int points_loop(const uint8_t *b, ofm_c3d *c, c3d_priv *pv, size_t f0,
                              size_t nf, size_t frame_bytes, float scale, int proc, int isf)
{
    size_t np = c->npoints;
    float as = fabsf(scale);
    float *s = c->points + f0 * np * 4;
    float *w = pv->point_word ? pv->point_word + f0 * np : NULL;
    for (size_t f = 0; f < nf; f++) {
        const uint8_t *o = b + f * frame_bytes;
        for (size_t p = 0; p < np; p++, s += 4) {
            float word, x, y, z, res;
            if (isf) {
                x = f32_as(o, proc);
                y = f32_as(o + 4, proc);
                z = f32_as(o + 8, proc);
                word = f32_as(o + 12, proc);
                o += 16;
                res = c3d_residual_from_word(word, as);
            } else {
                int16_t iw = i16_as(o + 6, proc);
                x = (float)i16_as(o, proc) * scale;
                y = (float)i16_as(o + 2, proc) * scale;
                z = (float)i16_as(o + 4, proc) * scale;
                o += 8;
                word = (float)iw;
                res = iw < 0 ? -1.0f : (float)(iw & 0xff) * as;
            }
            /* NaN/infinite coordinates (pyCGM2 writes gaps so, or a huge
             * POINT:SCALE overflows) make the sample invalid everywhere. */
            /* v - v is NaN unless v is finite: the three in one test */
            if (res >= 0 && !((x - x) + (y - y) + (z - z) == 0.0f)) {
                res = -1.0f;
                word = -1.0f;   /* a rewrite stores it as invalid */
            }
            if (res < 0)
                x = y = z = 0.0f;
            s[0] = x;
            s[1] = y;
            s[2] = z;
            s[3] = res;
            if (w) {
                *w++ = word;
            } else {
                float canon = c3d_word_from_residual(res, as);
                if (memcmp(&canon, &word, sizeof word) != 0) {
                    w = start_words(c, pv, (size_t)(s - c->points) / 4, as);
                    if (!w)
                        return OFM_ENOMEM;
                    *w++ = word;
                }
            }
        }
    }
    return 0;
}

static int decode_points(rd *r, ofm_c3d *c, const uint8_t *b, size_t f0, size_t nf,
                         size_t frame_bytes, float scale)
{
    c3d_priv *pv = c->priv;
    int rc;
    switch (r->proc * 2 + (c->is_float ? 1 : 0)) {
    case OFM_C3D_INTEL * 2 + 1:
        rc = points_loop(b, c, pv, f0, nf, frame_bytes, scale, OFM_C3D_INTEL, 1);
        break;
    case OFM_C3D_INTEL * 2:
        rc = points_loop(b, c, pv, f0, nf, frame_bytes, scale, OFM_C3D_INTEL, 0);
        break;
    case OFM_C3D_MIPS * 2 + 1:
        rc = points_loop(b, c, pv, f0, nf, frame_bytes, scale, OFM_C3D_MIPS, 1);
        break;
    case OFM_C3D_MIPS * 2:
        rc = points_loop(b, c, pv, f0, nf, frame_bytes, scale, OFM_C3D_MIPS, 0);
        break;
    case OFM_C3D_DEC * 2 + 1:
        rc = points_loop(b, c, pv, f0, nf, frame_bytes, scale, OFM_C3D_DEC, 1);
        break;
    default:
        rc = points_loop(b, c, pv, f0, nf, frame_bytes, scale, OFM_C3D_DEC, 0);
        break;
    }
    if (rc)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    return 0;
}

/* Analog scaling of one read: set up once, applied chunk by chunk. mul[i]
 * = c3d_analog_divisor(fac[i], gen), what the writer divides by. */
typedef struct analog_ctx {
    double *fac, *off, *mul, gen;
} analog_ctx;

static int analog_setup(rd *r, ofm_c3d *c, analog_ctx *ax)
{
    size_t na = c->nanalog, per = c->analog_per_frame, total, bytes;
    ax->fac = NULL;
    if (!c3d_mul(c->nframes, per, &total) || !c3d_mul(total, na, &total) ||
        !c3d_mul(total, sizeof(double), &bytes))
        return fail(r, 4, "%s", "analog sample count overflows");
    if (total == 0)
        return 0;
    c3d_priv *pv = c->priv;
    /* Float samples keep their raw values (4 bytes beside the 8 of the
     * double). 16-bit ones only from the first sample the writer could not
     * get back from the double (raw = v / mul + off, rounded to float):
     * usually none, so an integer file costs 4x its analog bytes, not 5x. */
    c->analog = malloc(total * sizeof(double));
    if (c->is_float)
        pv->analog_raw = malloc(total * 4);
    ax->fac = malloc(na * sizeof(double) * 3);
    if (!c->analog || (c->is_float && !pv->analog_raw) || !ax->fac)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory for %zu analog samples",
                             r->name, total);
    pv->analog_raw_count = c->is_float ? total : 0;
    pv->analog_raw_float = c->is_float;
    pv->analog_unsigned = !c->is_float && c3d_analog_is_unsigned(c);
    ax->off = ax->fac + na;
    ax->mul = ax->fac + 2 * na;
    c3d_analog_factors(c, na, ax->fac, ax->off, &ax->gen);
    for (size_t i = 0; i < na; i++)
        ax->mul[i] = c3d_analog_divisor(ax->fac[i], ax->gen);
    return 0;
}

/* First 16-bit sample k the writer could not reproduce: from now on keep
 * raw values; the earlier ones are what c3d_analog_back gives. */
static uint16_t *start_raw16(ofm_c3d *c, c3d_priv *pv, const analog_ctx *ax, size_t k)
{
    size_t total = c->nframes * c->analog_per_frame * c->nanalog;   /* checked */
    uint16_t *raw = malloc(total * sizeof *raw);
    if (!raw)
        return NULL;
    for (size_t j = 0; j < k; j++) {
        size_t i = j % c->nanalog;
        float back = c3d_analog_back(c->analog[j], ax->mul[i], ax->off[i]);
        raw[j] = pv->analog_unsigned ? (uint16_t)back : (uint16_t)(int16_t)back;
    }
    pv->analog_raw = raw;
    pv->analog_raw_count = total;
    return raw;
}

static inline int analog_loop(ofm_c3d *c, const analog_ctx *ax, const uint8_t *b,
                              size_t f0, size_t nf, size_t frame_bytes, size_t point_bytes,
                              int proc, int isf)
{
    /* everything in locals: the stores through a and the raw arrays may
     * alias the context, so the compiler would load it again each sample */
    const size_t na = c->nanalog, per = c->analog_per_frame;
    c3d_priv *pv = c->priv;
    const double *fac = ax->fac, *off = ax->off, *mul = ax->mul;
    const double gen = ax->gen;
    const int uns = pv->analog_unsigned;
    size_t k = f0 * per * na;
    double *a = c->analog;
    float *rawf = isf ? pv->analog_raw : NULL;
    uint16_t *r16 = isf ? NULL : pv->analog_raw;
    for (size_t f = 0; f < nf; f++) {
        const uint8_t *o = b + f * frame_bytes + point_bytes;
        for (size_t s = 0; s < per; s++) {
            for (size_t i = 0; i < na; i++, k++) {
                if (isf) {
                    float x = f32_as(o, proc);
                    rawf[k] = x;
                    o += 4;
                    a[k] = ((double)x - off[i]) * fac[i] * gen;
                } else {
                    uint16_t u = (uint16_t)i16_as(o, proc);
                    double raw = uns ? (double)u : (double)(int16_t)u;
                    o += 2;
                    double v = (raw - off[i]) * fac[i] * gen;
                    a[k] = v;
                    if (!r16 && c3d_analog_back(v, mul[i], off[i]) != (float)raw &&
                        !(r16 = start_raw16(c, pv, ax, k)))
                        return OFM_ENOMEM;
                    if (r16)
                        r16[k] = u;
                }
            }
        }
    }
    return 0;
}

static int decode_analog(rd *r, ofm_c3d *c, const analog_ctx *ax, const uint8_t *b,
                          size_t f0, size_t nf, size_t frame_bytes, size_t point_bytes)
{
    if (!ax->fac)
        return 0;
    int rc;
    switch (r->proc * 2 + (c->is_float ? 1 : 0)) {
    case OFM_C3D_INTEL * 2 + 1:
        rc = analog_loop(c, ax, b, f0, nf, frame_bytes, point_bytes, OFM_C3D_INTEL, 1);
        break;
    case OFM_C3D_INTEL * 2:
        rc = analog_loop(c, ax, b, f0, nf, frame_bytes, point_bytes, OFM_C3D_INTEL, 0);
        break;
    case OFM_C3D_MIPS * 2 + 1:
        rc = analog_loop(c, ax, b, f0, nf, frame_bytes, point_bytes, OFM_C3D_MIPS, 1);
        break;
    case OFM_C3D_MIPS * 2:
        rc = analog_loop(c, ax, b, f0, nf, frame_bytes, point_bytes, OFM_C3D_MIPS, 0);
        break;
    case OFM_C3D_DEC * 2 + 1:
        rc = analog_loop(c, ax, b, f0, nf, frame_bytes, point_bytes, OFM_C3D_DEC, 1);
        break;
    default:
        rc = analog_loop(c, ax, b, f0, nf, frame_bytes, point_bytes, OFM_C3D_DEC, 0);
        break;
    }
    if (rc)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    return 0;
}

/* Decode every frame: from memory when the data section is loaded, else
 * from the file in chunks of about 256 KB. */
static int decode_data(rd *r, ofm_c3d *c, size_t dpos, size_t frame_bytes,
                       size_t point_bytes, float scale)
{
    analog_ctx ax;
    int rc = analog_setup(r, c, &ax);
    if (rc) {
        free(ax.fac);
        return rc;
    }
    size_t nf = c->nframes;
    if (frame_bytes == 0 || nf == 0) {
        free(ax.fac);
        return 0;
    }
    if (dpos <= r->len && nf <= (r->len - dpos) / frame_bytes) {
        rc = decode_points(r, c, r->b + dpos, 0, nf, frame_bytes, scale);
        if (!rc)
            rc = decode_analog(r, c, &ax, r->b + dpos, 0, nf, frame_bytes, point_bytes);
        free(ax.fac);
        return rc;
    }
    size_t chunk = (256 * 1024) / frame_bytes;
    if (chunk == 0)
        chunk = 1;
    if (chunk > nf)
        chunk = nf;
    uint8_t *buf = malloc(chunk * frame_bytes);
    if (!buf) {
        free(ax.fac);
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    }
    if (fseek(r->f, (long)(r->base + dpos), SEEK_SET) != 0)
        rc = ofm_error_set(r->err, OFM_EIO, "%s: cannot seek to byte %zu", r->name, dpos);
    for (size_t f0 = 0; f0 < nf && !rc; f0 += chunk) {
        size_t n = nf - f0 < chunk ? nf - f0 : chunk;
        if (fread(buf, 1, n * frame_bytes, r->f) != n * frame_bytes) {
            rc = ofm_error_set(r->err, OFM_EIO, "%s: read error at byte %zu (file changed "
                               "while reading?)", r->name, dpos + f0 * frame_bytes);
            break;
        }
        rc = decode_points(r, c, buf, f0, n, frame_bytes, scale);
        if (!rc)
            rc = decode_analog(r, c, &ax, buf, f0, n, frame_bytes, point_bytes);
    }
    free(buf);
    free(ax.fac);
    return rc;
}

/* Header word 9 pointing into the parameter records (they ran past it):
 * parse again up to the block count, or the end of the file; when that
 * reads cleanly and POINT:DATA_START lies beyond the header's block, the
 * header was wrong: keep the second parse and say so in *hdr_inside. */
static int recheck_params(rd *r, ofm_c3d *c, size_t pstart, size_t pend,
                          size_t hdr_dstart, size_t nblocks, int *hdr_inside)
{
    c3d_priv *pv = c->priv;
    *hdr_inside = 0;
    if (!pv->warning[0] || pend != (hdr_dstart - 1) * 512)
        return 0;
    size_t alt_end = nblocks ? pstart + nblocks * 512 : r->flen;
    if (alt_end > r->flen)
        alt_end = r->flen;
    if (alt_end <= pend)
        return 0;
    int rc = ensure(r, alt_end);
    if (rc)
        return rc;
    ofm_c3d *t = calloc(1, sizeof *t);
    if (!t || !c3d_priv_get(t)) {
        free(t);
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    }
    char w2[256] = "";
    rc = parse_params(r, t, pstart + 4, alt_end, w2, sizeof w2);
    size_t ds;
    if (!rc && !w2[0] && pcount(t, "POINT", "DATA_START", 0, &ds) == 0 && ds > hdr_dstart &&
        (ds - 1) * 512 < r->flen) {
        ofm_c3d_group *tg = t->groups;
        size_t tn = t->ngroups;
        t->groups = c->groups;
        t->ngroups = c->ngroups;
        c->groups = tg;
        c->ngroups = tn;
        snprintf(pv->warning, sizeof pv->warning, "%s", "");
        *hdr_inside = 1;
    }
    ofm_c3d_free(t);
    return rc;
}

/* ---- top level -------------------------------------------------------------- */

static int read_all(rd *r, ofm_c3d *c)
{
    /* Some Vicon files start with zero bytes before the header: skip them
     * (offsets in the file are then relative to the first non-zero byte). */
    size_t lead = 0;
    while (lead < r->len && r->b[lead] == 0)
        lead++;
    if (lead > 0 && lead + 1 < r->len && r->b[lead + 1] == 0x50) {
        r->b += lead;
        r->len -= lead;
        r->flen -= lead;
        r->base += lead;
    }
    int rc;
    if ((rc = ensure(r, 512)))
        return rc;
    const uint8_t *b = r->b;
    if (r->len < 512)
        return fail(r, r->len, "%s", "file too short for a C3D header (512 bytes)");
    if (b[1] != 0x50)
        return fail(r, 1, "%s", "not a C3D file (header key is not 0x50)");
    size_t pblock = b[0];
    if (pblock < 2)
        return fail(r, 0, "%s", "parameter section pointer is before block 2");
    size_t pstart = (pblock - 1) * 512;
    if (pstart + 4 > r->flen)
        return fail(r, 0, "%s", "parameter section starts beyond the end of the file");
    if ((rc = ensure(r, pstart + 4)))
        return rc;
    b = r->b;
    int proc = b[pstart + 3];
    if (proc == 84 || proc == 85 || proc == 86) {
        r->proc = proc;
    } else {
        char what[64];
        snprintf(what, sizeof what, "unknown processor type %d", proc);
        return fail(r, pstart + 3, "%s", what);
    }
    c->processor = (ofm_c3d_processor)r->proc;

    /* The parameter section ends at the data section when that follows it,
     * else after its block count (byte 2 of its header; often 0 or wrong),
     * else at the end of the file. */
    size_t hdr_dstart = get_u16(r, 16);
    size_t pend = 0, nblocks = b[pstart + 2];
    if (hdr_dstart > pblock)
        pend = (hdr_dstart - 1) * 512;
    else if (nblocks)
        pend = pstart + nblocks * 512;
    if (pend == 0 || pend > r->flen)
        pend = r->flen;
    if ((rc = ensure(r, pend)))
        return rc;
    b = r->b;
    c3d_priv *pv = c->priv;
    rc = parse_params(r, c, pstart + 4, pend, pv->warning, sizeof pv->warning);
    if (rc)
        return rc;
    int hdr_inside = 0;
    if ((rc = recheck_params(r, c, pstart, pend, hdr_dstart, nblocks, &hdr_inside)))
        return rc;
    b = r->b;
    if ((rc = name_orphan_groups(r, c)))
        return rc;

    /* Shape of the data. */
    size_t hnp = get_u16(r, 2), hanalog = get_u16(r, 4);
    size_t hfirst = get_u16(r, 6), hlast = get_u16(r, 8);
    pv->max_gap = get_u16(r, 10);
    float hscale = get_f32(r, 12);
    size_t hper = get_u16(r, 18);
    float hrate = get_f32(r, 20);
    double v;

    c->npoints = hnp;
    c->point_scale = hscale;
    if ((hscale == 0.0f || !isfinite(hscale)) && pnum(c, "POINT", "SCALE", 0, 0, &v) == 0)
        c->point_scale = (float)v;
    if (!isfinite(c->point_scale))
        c->point_scale = 1.0f;
    c->is_float = c->point_scale < 0;
    float scale = c->point_scale;
    /* POINT:SCALE holds the scale of integer data; the header mirrors it. */
    if (!c->is_float && pnum(c, "POINT", "SCALE", 0, 0, &v) == 0 && v > 0 && isfinite(v))
        scale = (float)v;

    c->point_rate = hrate;
    if ((!(hrate > 0) || !isfinite(hrate)) && pnum(c, "POINT", "RATE", 0, 0, &v) == 0)
        c->point_rate = v;
    if (!isfinite(c->point_rate) || c->point_rate < 0)
        c->point_rate = 0;

    /* Data section start: header word 9, or POINT:DATA_START when the
     * header's value cannot be right (points into the header/parameters
     * or past the end of the file). */
    size_t dstart = hdr_dstart;
    size_t alt;
    if (pcount(c, "POINT", "DATA_START", 0, &alt) == 0 && alt != dstart) {
        int hdr_ok = dstart > pblock && (dstart - 1) * 512 < r->flen;
        int alt_ok = alt > pblock && (alt - 1) * 512 < r->flen;
        if ((!hdr_ok || hdr_inside) && alt_ok)
            dstart = alt;
    }
    if (dstart < 2)
        return fail(r, 16, "%s", "data section pointer is before block 2");
    size_t dpos = (dstart - 1) * 512;
    size_t avail = dpos < r->flen ? r->flen - dpos : 0;

    /* Analog shape and frame count: the header's, unless the data section
     * contradicts it and ANALOG:USED with ANALOG:RATE / POINT:RATE (or
     * with header word 10) fits the data exactly; then that one, with a
     * warning (c3d.org sample_24's MotionMonitor file). */
    size_t es = c->is_float ? 4 : 2;
    size_t na_used = 0;
    if (pcount(c, "ANALOG", "USED", 0, &na_used) != 0 || na_used > 65535)
        na_used = 0;
    double arate = 0;
    if (pnum(c, "ANALOG", "RATE", 0, 0, &arate) != 0 || !(arate > 0) || !isfinite(arate))
        arate = 0;
    shape cand[3];
    int ncand = 0;
    cand[ncand++] = header_shape(hanalog, hper, na_used);
    if (na_used && arate > 0 && c->point_rate > 0) {
        double q = arate / c->point_rate;
        if (q >= 0.5 && q < 65535.5)
            cand[ncand++] = (shape){na_used, (size_t)(q + 0.5)};
    }
    if (na_used && hper)
        cand[ncand++] = (shape){na_used, hper};
    shape_fit fit[3];
    int pick = 0;
    for (int k = 0; k < ncand; k++) {
        if (fit_shape(c, cand[k], es, avail, hfirst, hlast, &fit[k]) != 0) {
            if (k == 0)
                return fail(r, 2, "%s", "impossible number of points");
            continue;
        }
        /* another shape only when it fits the data better: exactly, and
         * with less left over than the header's (a small file's wrong
         * stride can leave less than a block too) */
        if (k > 0 && fit[k].exact && fit[k].frame_bytes != fit[0].frame_bytes &&
            fit[k].slack < fit[pick].slack)
            pick = k;
    }
    if (pick)
        c3d_warn(pv, "%.80s: header says %zu analog samples per frame, ANALOG:USED %zu x "
                 "%zu per frame fit the data section (%zu bytes): used the parameters",
                 r->name, hanalog, cand[pick].na, cand[pick].per, avail);
    size_t na = cand[pick].na, per = cand[pick].per;
    size_t frame_bytes = fit[pick].frame_bytes, fits = fit[pick].fits;
    size_t point_bytes = c->npoints * 4 * es;   /* <= frame_bytes: no overflow */
    size_t first = fit[pick].first, nframes = fit[pick].nframes;
    c->nanalog = na;
    c->analog_per_frame = per ? per : 1;

    /* Analog rate: the file's own ANALOG:RATE when it gives the samples per
     * frame (EVaRT: 1000 Hz at 60 Hz, 17 per frame), else the rate the
     * samples per frame give, with a warning. No channels: what the file
     * says. */
    c->analog_rate = c->point_rate * (double)c->analog_per_frame;
    if (na && c->point_rate > 0 && arate > 0) {
        double q = arate / c->point_rate;
        if (q >= 0.5 && q < 65535.5 && (size_t)(q + 0.5) == c->analog_per_frame)
            c->analog_rate = arate;
        else
            c3d_warn(pv, "%.80s: ANALOG:RATE %g Hz disagrees with %zu analog samples per "
                     "frame at %g Hz: used %g Hz", r->name, arate, c->analog_per_frame,
                     c->point_rate, c->analog_rate);
    }
    if ((na == 0 || c->point_rate <= 0) && pnum(c, "ANALOG", "RATE", 0, 0, &v) == 0 &&
        v >= 0 && isfinite(v))
        c->analog_rate = v;   /* no channels: report what the file says */
    c->first_frame = (long)first;

    /* A frame of no bytes holds no data: no frames. */
    if (frame_bytes == 0 && nframes > 0) {
        c3d_warn(pv, "%.80s: no points and no analog channels: the %zu frames claimed hold "
                 "no data (read as 0 frames)", r->name, nframes);
        nframes = 0;
    }
    /* A data section cut short keeps its complete frames, with a warning. */
    if (frame_bytes && nframes > fits) {
        if (dpos >= r->flen) {
            char what[160];
            snprintf(what, sizeof what, "data section (block %zu) starts beyond the end of "
                     "the file (%zu bytes)", dstart, r->flen);
            return fail(r, 16, "%s", what);
        }
        if (!pv->warning[0])
            c3d_warn(pv, "%.80s: data section truncated at byte %zu: %zu of %zu frames present",
                     r->name, r->flen, fits, nframes);
        nframes = fits;
    }
    c->nframes = nframes;

    /* Labels, descriptions. */
    if ((rc = collect_strings(r, c, "POINT", "LABELS", c->npoints, &c->point_labels)) ||
        (rc = collect_strings(r, c, "POINT", "DESCRIPTIONS", c->npoints, &c->point_descs)) ||
        (rc = collect_strings(r, c, "ANALOG", "LABELS", c->nanalog, &c->analog_labels)))
        return rc;

    /* Samples. */
    size_t cells, need;
    if (!c3d_mul(c->nframes, c->npoints, &cells) || !c3d_mul(cells, 4 * sizeof(float), &need))
        return fail(r, 2, "%s", "impossible number of point samples");
    c->points = malloc(need ? need : 1);
    if (!c->points)
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory for %zu point samples",
                             r->name, cells);
    if ((rc = decode_data(r, c, dpos, frame_bytes, point_bytes,
                          c->is_float ? c->point_scale : scale)))
        return rc;
    if (!c->is_float)
        c->point_scale = scale;
    return read_events(r, c);
}

static int read_with(rd *r, ofm_c3d **out)
{
    ofm_c3d *c = calloc(1, sizeof *c);
    if (!c || !c3d_priv_get(c)) {
        free(c);
        return ofm_error_set(r->err, OFM_ENOMEM, "%s: out of memory", r->name);
    }
    int rc = read_all(r, c);
    if (rc) {
        ofm_c3d_free(c);
        return rc;
    }
    *out = c;
    return OFM_OK;
}

int ofm_c3d_read_mem(const void *buf, size_t len, const char *name,
                     ofm_c3d **out, ofm_error *err)
{
    *out = NULL;
    rd r = {buf, len, name ? name : "C3D", OFM_C3D_INTEL, err, len, NULL, NULL, 0};
    if (!buf && len)
        return ofm_error_set(err, OFM_EUSAGE, "%s: no buffer", r.name);
    if (!buf)
        return fail(&r, 0, "%s", "file too short for a C3D header (512 bytes)");
    return read_with(&r, out);
}

int ofm_c3d_read(const char *path, ofm_c3d **out, ofm_error *err)
{
    *out = NULL;
    FILE *f;
    size_t flen;
    int rc = ofm_input_open(path, "C3D", &f, &flen, err);
    if (rc)
        return rc;
    const char *name = ofm_path_base(path);
    if (flen <= C3D_READ_WHOLE) {
        /* a small file in one read(2): no stdio buffer (nor the fstat it
         * asks the size of), then parsed from memory */
        setvbuf(f, NULL, _IONBF, 0);
        uint8_t *all = malloc(flen + 1);
        if (!all) {
            fclose(f);
            return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", path);
        }
        size_t got = fread(all, 1, flen, f);
        fclose(f);
        if (got != flen) {
            free(all);
            return ofm_error_set(err, OFM_EIO, "%s: read error", path);
        }
        rc = ofm_c3d_read_mem(all, flen, name, out, err);
        free(all);
        return rc;
    }
    /* Load the first 64 KB (header + usually all parameters); the rest on
     * demand, the data section chunk by chunk. */
    size_t first = flen < 65536 ? flen : 65536;
    rd r = {NULL, 0, name, OFM_C3D_INTEL, err, flen, f, NULL, 0};
    r.own = malloc(first + 1);
    if (!r.own) {
        fclose(f);
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", path);
    }
    r.b = r.own;
    if (fread(r.own, 1, first, f) != first) {
        free(r.own);
        fclose(f);
        return ofm_error_set(err, OFM_EIO, "%s: read error", path);
    }
    r.len = first;
    rc = read_with(&r, out);
    free(r.own);
    fclose(f);
    return rc;
}
