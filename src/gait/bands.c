/* bands.c — normative bands: build, CSV and .gcd (see ofm/bands.h). */
#include "ofm/bands.h"

#include "gait/gait_stats.h"
#include "platform/platform.h"
#include "util/outfile.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { BAND_MAX_POINTS = OFM_CYCLE_MAX_POINTS, BAND_MAX_CURVES = 4096 };

void ofm_band_free(ofm_band *b)
{
    if (!b)
        return;
    for (size_t i = 0; i < b->ncurves; i++) {
        free(b->curves[i].mean);
        free(b->curves[i].sd);
        free(b->curves[i].n);
    }
    free(b->curves);
    free(b);
}

static ofm_band *band_new(ofm_error *err)
{
    ofm_band *b = calloc(1, sizeof *b);
    if (!b)
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
    return b;
}

/* Append a curve of npoints (mean, sd NaN; n NULL unless with_n). */
static ofm_band_curve *band_add(ofm_band *b, int side, const char *channel,
                                int comp, size_t npoints, int with_n,
                                ofm_error *err)
{
    if (b->ncurves >= BAND_MAX_CURVES) {
        ofm_error_set(err, OFM_EFORMAT, "more than %d band curves",
                      BAND_MAX_CURVES);
        return NULL;
    }
    if (b->ncurves == b->cap) {
        size_t nc = b->cap ? b->cap * 2 : 32;
        ofm_band_curve *p = realloc(b->curves, nc * sizeof *p);
        if (!p) {
            ofm_error_set(err, OFM_ENOMEM, "out of memory");
            return NULL;
        }
        b->curves = p;
        b->cap = nc;
    }
    ofm_band_curve *c = &b->curves[b->ncurves];
    memset(c, 0, sizeof *c);
    c->side = side;
    snprintf(c->channel, sizeof c->channel, "%s", channel);
    c->comp = comp;
    c->npoints = npoints;
    c->mean = malloc(npoints * sizeof *c->mean);
    c->sd = malloc(npoints * sizeof *c->sd);
    c->n = with_n ? calloc(npoints, sizeof *c->n) : NULL;
    if (!c->mean || !c->sd || (with_n && !c->n)) {
        free(c->mean);
        free(c->sd);
        free(c->n);
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
        return NULL;
    }
    for (size_t p = 0; p < npoints; p++)
        c->mean[p] = c->sd[p] = NAN;
    b->ncurves++;
    return c;
}

/* Room for twice *cap points in a curve being read (its counts too, when
 * it has them); the arrays are kept as they were on failure. */
static int curve_grow(ofm_band_curve *cur, size_t *cap, ofm_error *err)
{
    size_t nc = *cap * 2;
    double *m = realloc(cur->mean, nc * sizeof *m);
    if (m)
        cur->mean = m;
    double *s = realloc(cur->sd, nc * sizeof *s);
    if (s)
        cur->sd = s;
    size_t *c = cur->n ? realloc(cur->n, nc * sizeof *c) : NULL;
    if (c)
        cur->n = c;
    if (!m || !s || (cur->n && !c))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    *cap = nc;
    return OFM_OK;
}

const ofm_band_curve *ofm_band_find(const ofm_band *b, int side,
                                    const char *channel, int comp)
{
    const ofm_band_curve *both = NULL;
    for (size_t i = 0; b && i < b->ncurves; i++) {
        const ofm_band_curve *c = &b->curves[i];
        if (c->comp != comp || strcmp(c->channel, channel) != 0)
            continue;
        if (c->side == side)
            return c;
        if (c->side == OFM_BAND_BOTH && !both)
            both = c;
    }
    return both;
}

static const char *version_text(ofm_version v)
{
    return v == OFM_V1_1 ? "1.1" : v == OFM_V1_0 ? "1.0" : "not recorded";
}

int ofm_band_check_version(const ofm_band *b, ofm_version v,
                           int allow_mismatch, char *msg, size_t msgsize,
                           ofm_error *err)
{
    if (msg && msgsize)
        msg[0] = '\0';
    if (!b->version || !v || b->version == v)
        return OFM_OK;
    char text[400];
    snprintf(text, sizeof text,
             "the normative band (%s) is of model v%s, the trials are v%s",
             b->source, version_text(b->version), version_text(v));
    if (!allow_mismatch)
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s; a band must match the model version "
                             "(--allow-version-mismatch draws it anyway)",
                             text);
    if (msg && msgsize)
        snprintf(msg, msgsize, "%s", text);
    return OFM_OK;
}

/* ---- building ------------------------------------------------------------ */

static const char *base_dir(const char *d)
{
    return d ? d : "";
}

int ofm_band_from_cycles(const ofm_cycles *s, const char *const *dirs,
                         ofm_band **out, ofm_error *err)
{
    *out = NULL;
    if (s->ncycles == 0)
        return ofm_error_set(err, OFM_EMODEL,
                             "no gait cycle in the control trials (they need "
                             "foot strike events; ofm events adds them)");
    ofm_band *b = band_new(err);
    if (!b)
        return OFM_ENOMEM;
    b->version = s->version;
    snprintf(b->options, sizeof b->options, "%s",
             s->ntrials ? s->trials[0].options : "");
    snprintf(b->source, sizeof b->source, "built from %zu trials", s->ntrials);
    b->ntrials = s->ntrials;
    /* subjects: distinct SUBJECTS:NAMES, else distinct folders */
    for (size_t t = 0; t < s->ntrials; t++) {
        int seen = 0;
        for (size_t u = 0; u < t && !seen; u++) {
            const char *a = s->trials[t].subject, *c = s->trials[u].subject;
            if (a[0] || c[0])
                seen = strcmp(a, c) == 0;
            else
                seen = dirs && strcmp(base_dir(dirs[t]), base_dir(dirs[u])) == 0;
        }
        b->nsubjects += !seen;
    }
    size_t np = s->npoints;
    size_t used = 0;
    unsigned char *counted = calloc(s->ncycles, 1);
    unsigned char *keep = malloc(s->ncycles);
    double *vals = malloc(s->ncycles * sizeof *vals);
    if (!counted || !keep || !vals) {
        free(counted);
        free(keep);
        free(vals);
        ofm_band_free(b);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
        if (!ofm_cycles_has_channel(s, ch))
            continue;
        /* which cycles count, once per channel (not per point: the
         * build is linear in points x cycles) */
        for (size_t i = 0; i < s->ncycles; i++) {
            char why[96];
            keep[i] = (unsigned char)gait_cycle_usable(s, i, ch, why, sizeof why);
        }
        for (int comp = 0; comp < 3; comp++) {
            ofm_band_curve *c = band_add(b, OFM_BAND_BOTH,
                                         ofm_cycle_channel_name(ch), comp, np,
                                         1, err);
            if (!c) {
                free(counted);
                free(keep);
                free(vals);
                ofm_band_free(b);
                return err ? err->code : OFM_ENOMEM;
            }
            for (size_t p = 0; p < np; p++) {
                size_t n = 0;
                for (size_t i = 0; i < s->ncycles; i++) {
                    double v = s->cycles[i].curve[(ch * 3 + (size_t)comp) * np + p];
                    if (!keep[i] || isnan(v)) /* NaN: a kinetic edge point */
                        continue;
                    vals[n++] = v;
                    if (!counted[i]) {
                        counted[i] = 1;
                        used++;
                    }
                }
                c->n[p] = n;
                gait_mean_sd(vals, n, &c->mean[p], &c->sd[p]);
            }
        }
    }
    free(vals);
    free(keep);
    free(counted);
    b->ncycles = used;
    *out = b;
    return OFM_OK;
}

/* ---- CSV ------------------------------------------------------------------ */

static const char *side_text(int side)
{
    return side == OFM_LEFT ? "Left" : side == OFM_RIGHT ? "Right" : "Both";
}

static void put_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.9g", v);
}

int ofm_band_write_csv(const ofm_band *b, const char *path, ofm_error *err)
{
    outfile o;
    int rc = outfile_open(&o, path, err);
    if (rc)
        return rc;
    FILE *f = o.f;
    fprintf(f, "# openofm normative band\n");
    fprintf(f, "# model_version,%s\n",
            b->version ? version_text(b->version) : "");
    fprintf(f, "# options,%s\n", b->options);
    fprintf(f, "# subjects,%zu\n# trials,%zu\n# cycles,%zu\n", b->nsubjects,
            b->ntrials, b->ncycles);
    fputs("side,channel,component,percent,mean,sd,n\n", f);
    for (size_t i = 0; i < b->ncurves; i++) {
        const ofm_band_curve *c = &b->curves[i];
        for (size_t p = 0; p < c->npoints; p++) {
            fprintf(f, "%s,%s,%c,%.6g,", side_text(c->side), c->channel,
                    'X' + c->comp,
                    100.0 * (double)p / (double)(c->npoints - 1));
            put_num(f, c->mean[p]);
            fputc(',', f);
            put_num(f, c->sd[p]);
            fputc(',', f);
            if (c->n)
                fprintf(f, "%zu", c->n[p]);
            fputc('\n', f);
        }
    }
    return outfile_commit(&o, err);
}

/* Text being parsed: [p, end). */
typedef struct text_cursor {
    const char *p, *end;
} text_cursor;

/* One text line into buf (without newline; NUL bytes end it); 0 at end of
 * text, -1 when longer than the buffer. */
static int read_line(text_cursor *t, char *buf, size_t size)
{
    if (t->p >= t->end)
        return 0;
    const char *nl = memchr(t->p, '\n', (size_t)(t->end - t->p));
    const char *stop = nl ? nl : t->end;
    size_t n = (size_t)(stop - t->p);
    t->p = nl ? nl + 1 : t->end;
    if (n + 1 > size)
        return -1;
    memcpy(buf, stop - n, n);
    buf[n] = '\0';
    n = strlen(buf);
    while (n && (buf[n - 1] == '\r'))
        buf[--n] = '\0';
    return 1;
}

/* The whole file at path into a malloc'd buffer (caller frees). Bands are
 * small: more than 64 MiB is refused. */
static int slurp(const char *path, char **out, size_t *len, ofm_error *err)
{
    enum { MAX_BAND_FILE = 64 << 20 };
    *out = NULL;
    FILE *f = plat_fopen(path, "rb");
    if (!f)
        return ofm_error_set(err, OFM_EIO, "%s: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    int rc = buf ? OFM_OK : ofm_error_set(err, OFM_ENOMEM, "out of memory");
    while (rc == OFM_OK) {
        if (n == cap) {
            if (cap >= MAX_BAND_FILE) {
                rc = ofm_error_set(err, OFM_EFORMAT, "%s: larger than 64 MiB; "
                                   "not a band file", path);
                break;
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) {
            if (ferror(f))
                rc = ofm_error_set(err, OFM_EIO, "%s: read error", path);
            break;
        }
    }
    fclose(f);
    if (rc != OFM_OK) {
        free(buf);
        return rc;
    }
    *out = buf;
    *len = n;
    return OFM_OK;
}

static int parse_version(const char *s, ofm_version *v)
{
    while (isspace((unsigned char)*s))
        s++;
    if (!*s) {
        *v = 0;
        return 0;
    }
    char *end;
    double x = strtod(s, &end);
    while (isspace((unsigned char)*end))
        end++;
    if (*end || !(fabs(x - 1.0) < 1e-6 || fabs(x - 1.1) < 1e-6))
        return -1;
    *v = fabs(x - 1.1) < 1e-6 ? OFM_V1_1 : OFM_V1_0;
    return 0;
}

/* A number field ("" = NaN); -1 when not a number. */
static int parse_num(const char *s, double *v)
{
    if (!*s) {
        *v = NAN;
        return 0;
    }
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    if (*end || errno || !isfinite(*v))
        return -1;
    return 0;
}

static int parse_count(const char *s, size_t *v)
{
    char *end;
    errno = 0;
    unsigned long long x = strtoull(s, &end, 10);
    if (!*s || *end || errno || *s == '-' || x > 1000000000ULL)
        return -1;
    *v = (size_t)x;
    return 0;
}

/* Split a CSV line (no quoting in our band files) into at most max fields;
 * returns the number of fields. */
static int split(char *line, char **fields, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        fields[n++] = p;
        char *comma = strchr(p, ',');
        if (!comma)
            break;
        *comma = '\0';
        p = comma + 1;
    }
    return n;
}

static int parse_side(const char *s)
{
    return !strcmp(s, "Left") ? OFM_LEFT : !strcmp(s, "Right") ? OFM_RIGHT
           : !strcmp(s, "Both") ? OFM_BAND_BOTH : -2;
}

enum { CHECK_MAX = BAND_MAX_POINTS + 1 };

/* The percents of a finished curve lie on 100 p / (n - 1). */
static int check_grid(const char *path, const ofm_band_curve *c,
                      const double *pcts, ofm_error *err)
{
    for (size_t p = 0; p < c->npoints; p++) {
        double want = 100.0 * (double)p / (double)(c->npoints - 1);
        if (fabs(pcts[p] - want) > 1e-4)
            return ofm_error_set(err, OFM_EFORMAT,
                                 "%s: %s %s %c: percent %g where %g was "
                                 "expected (points must be equally spaced "
                                 "from 0 to 100)", path, side_text(c->side),
                                 c->channel, 'X' + c->comp, pcts[p], want);
    }
    return OFM_OK;
}

int ofm_band_parse_csv(const char *text, size_t len, const char *path,
                       ofm_band **out, ofm_error *err)
{
    *out = NULL;
    text_cursor tc = {text, text + len}, *f = &tc;
    ofm_band *b = band_new(err);
    if (!b)
        return OFM_ENOMEM;
    snprintf(b->source, sizeof b->source, "%s", path);
    char line[1024];
    long lineno = 0;
    int header = 0, r, rc = OFM_OK;
    ofm_band_curve *cur = NULL;
    size_t cap = 0;
    double last_pct = 0.0;
    double *pcts = malloc(CHECK_MAX * sizeof *pcts);
    if (!pcts) {
        ofm_band_free(b);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    while (rc == OFM_OK && (r = read_line(f, line, sizeof line)) != 0) {
        lineno++;
        if (r < 0) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: line too long",
                               path, lineno);
            break;
        }
        if (line[0] == '\0')
            continue;
        if (line[0] == '#') {
            char *key = line + 1;
            while (*key == ' ')
                key++;
            char *val = strchr(key, ',');
            if (!val)
                continue;
            *val++ = '\0';
            int bad = 0;
            if (!strcmp(key, "model_version"))
                bad = parse_version(val, &b->version);
            else if (!strcmp(key, "options"))
                snprintf(b->options, sizeof b->options, "%s", val);
            else if (!strcmp(key, "subjects"))
                bad = parse_count(val, &b->nsubjects);
            else if (!strcmp(key, "trials"))
                bad = parse_count(val, &b->ntrials);
            else if (!strcmp(key, "cycles"))
                bad = parse_count(val, &b->ncycles);
            if (bad)
                rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: bad %s '%s'",
                                   path, lineno, key, val);
            continue;
        }
        if (!header) {
            if (strcmp(line, "side,channel,component,percent,mean,sd,n") != 0) {
                rc = ofm_error_set(err, OFM_EFORMAT,
                                   "%s:%ld: not an openofm band (expected the "
                                   "header side,channel,component,percent,"
                                   "mean,sd,n)", path, lineno);
                break;
            }
            header = 1;
            continue;
        }
        char *fl[8];
        int nf = split(line, fl, 8);
        int side = nf == 7 ? parse_side(fl[0]) : -2;
        double pct, mean, sd;
        size_t n = 0;
        if (nf != 7 || side == -2 || !fl[1][0] || strlen(fl[1]) >= 32 ||
            strlen(fl[2]) != 1 || fl[2][0] < 'X' || fl[2][0] > 'Z' ||
            parse_num(fl[3], &pct) || isnan(pct) || parse_num(fl[4], &mean) ||
            parse_num(fl[5], &sd) || (fl[6][0] && parse_count(fl[6], &n))) {
            rc = ofm_error_set(err, OFM_EFORMAT,
                               "%s:%ld: expected side (Left/Right/Both),"
                               "channel,component (X/Y/Z),percent,mean,sd,n",
                               path, lineno);
            break;
        }
        if (sd < 0) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: SD %g is negative", path, lineno,
                               sd);
            break;
        }
        int comp = fl[2][0] - 'X';
        if (!cur || cur->side != side || cur->comp != comp ||
            strcmp(cur->channel, fl[1]) != 0) {
            if (cur && fabs(last_pct - 100.0) > 1e-9) {
                rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: the curve before "
                                   "ends at percent %g, not 100", path, lineno,
                                   last_pct);
                break;
            }
            if (ofm_band_find(b, side, fl[1], comp) &&
                ofm_band_find(b, side, fl[1], comp)->side == side) {
                rc = ofm_error_set(err, OFM_EFORMAT,
                                   "%s:%ld: %s %s %s appears twice", path,
                                   lineno, fl[0], fl[1], fl[2]);
                break;
            }
            cur = band_add(b, side, fl[1], comp, 16, 1, err);
            if (!cur) {
                rc = err ? err->code : OFM_ENOMEM;
                break;
            }
            cur->npoints = 0;
            cap = 16;
        }
        if (cur->npoints >= BAND_MAX_POINTS) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: more than %d "
                               "points in a curve", path, lineno,
                               BAND_MAX_POINTS);
            break;
        }
        if (cur->npoints == cap && (rc = curve_grow(cur, &cap, err)) != OFM_OK)
            break;
        cur->mean[cur->npoints] = mean;
        cur->sd[cur->npoints] = sd;
        cur->n[cur->npoints] = n;
        /* percent must follow the grid 0, 100/(n-1), ..., 100: rows are
         * ascending from 0 and the curve is checked when it ends */
        if (rc == OFM_OK && !(pct >= 0.0 && pct <= 100.0 + 1e-9 &&
                              (cur->npoints == 0 ? pct < 1e-9 : pct > last_pct)))
            rc = ofm_error_set(err, OFM_EFORMAT,
                               "%s:%ld: percent %g out of order (a curve runs "
                               "0 to 100 in equal steps)", path, lineno, pct);
        if (rc == OFM_OK)
            pcts[cur->npoints] = pct;
        last_pct = pct;
        cur->npoints++;
        if (rc == OFM_OK && fabs(pct - 100.0) < 1e-9)
            rc = check_grid(path, cur, pcts, err);
    }
    free(pcts);
    if (rc == OFM_OK && cur && fabs(last_pct - 100.0) > 1e-9)
        rc = ofm_error_set(err, OFM_EFORMAT, "%s: the last curve ends at "
                           "percent %g, not 100", path, last_pct);
    if (rc == OFM_OK && (!header || b->ncurves == 0))
        rc = ofm_error_set(err, OFM_EFORMAT, "%s: no band curves", path);
    for (size_t i = 0; rc == OFM_OK && i < b->ncurves; i++)
        if (b->curves[i].npoints < 2)
            rc = ofm_error_set(err, OFM_EFORMAT,
                               "%s: curve %s %s %c has fewer than 2 points",
                               path, side_text(b->curves[i].side),
                               b->curves[i].channel, 'X' + b->curves[i].comp);
    if (rc != OFM_OK) {
        ofm_band_free(b);
        return rc;
    }
    *out = b;
    return OFM_OK;
}

/* ---- .gcd ------------------------------------------------------------------ */

static int ends_with_nocase(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (n < m)
        return 0;
    for (size_t i = 0; i < m; i++)
        if (tolower((unsigned char)s[n - m + i]) !=
            tolower((unsigned char)suffix[i]))
            return 0;
    return 1;
}

int ofm_band_read_csv(const char *path, ofm_band **out, ofm_error *err)
{
    char *text;
    size_t len;
    *out = NULL;
    int rc = slurp(path, &text, &len, err);
    if (rc == OFM_OK)
        rc = ofm_band_parse_csv(text, len, path, out, err);
    free(text);
    return rc;
}

int ofm_band_read_gcd(const char *path, ofm_band **out, ofm_error *err)
{
    char *text;
    size_t len;
    *out = NULL;
    int rc = slurp(path, &text, &len, err);
    if (rc == OFM_OK)
        rc = ofm_band_parse_gcd(text, len, path, out, err);
    free(text);
    return rc;
}

int ofm_band_read(const char *path, ofm_band **out, ofm_error *err)
{
    if (ends_with_nocase(path, ".gcd"))
        return ofm_band_read_gcd(path, out, err);
    return ofm_band_read_csv(path, out, err);
}

/* "LeftHFTBAX" -> side, channel, comp; 0 when it is an OFM curve name. */
static int gcd_curve_name(const char *name, int *side, char *channel,
                          size_t size, int *comp)
{
    const char *rest;
    if (strncmp(name, "Left", 4) == 0) {
        *side = OFM_LEFT;
        rest = name + 4;
    } else if (strncmp(name, "Right", 5) == 0) {
        *side = OFM_RIGHT;
        rest = name + 5;
    } else {
        return -1;
    }
    size_t n = strlen(rest);
    if (n < 2 || rest[n - 1] < 'X' || rest[n - 1] > 'Z' || n - 1 >= size)
        return -1;
    memcpy(channel, rest, n - 1);
    channel[n - 1] = '\0';
    if (ofm_cycle_channel_index(channel) < 0)
        return -1;
    *comp = rest[n - 1] - 'X';
    return 0;
}

int ofm_band_parse_gcd(const char *text, size_t len, const char *path,
                       ofm_band **out, ofm_error *err)
{
    *out = NULL;
    text_cursor tc = {text, text + len}, *f = &tc;
    ofm_band *b = band_new(err);
    if (!b)
        return OFM_ENOMEM;
    snprintf(b->source, sizeof b->source, "%s", path);
    char line[1024], var[128] = "";
    long lineno = 0;
    int r, rc = OFM_OK, nvars = 0;
    ofm_band_curve *cur = NULL;
    size_t cap = 0;
    while (rc == OFM_OK && (r = read_line(f, line, sizeof line)) != 0) {
        lineno++;
        if (r < 0) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: line too long",
                               path, lineno);
            break;
        }
        char *p = line;
        while (isspace((unsigned char)*p))
            p++;
        if (*p == '\0')
            continue;
        if (*p == '!') {
            nvars++;
            cur = NULL;
            p++;
            size_t k = 0;
            while (*p && !isspace((unsigned char)*p) && k + 1 < sizeof var)
                var[k++] = *p++;
            var[k] = '\0';
            int side, comp;
            char channel[32];
            if (gcd_curve_name(var, &side, channel, sizeof channel, &comp) == 0) {
                if (ofm_band_find(b, side, channel, comp)) {
                    rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: !%s appears "
                                       "twice", path, lineno, var);
                    break;
                }
                cur = band_add(b, side, channel, comp, 128, 0, err);
                if (!cur) {
                    rc = err ? err->code : OFM_ENOMEM;
                    break;
                }
                cur->npoints = 0;
                cap = 128;
                continue;
            }
            /* scalars may carry their value on the same line */
            while (isspace((unsigned char)*p))
                p++;
            if (!*p)
                continue;
        }
        /* a value line: "mean [sd]" (for the current variable) */
        double v[2] = {NAN, NAN};
        int nv = 0;
        char *q = p;
        while (*q && nv < 3) {
            char *end;
            errno = 0;
            double x = strtod(q, &end);
            if (end == q)
                break;
            if (errno || !isfinite(x)) {
                nv = -1;
                break;
            }
            if (nv < 2)
                v[nv] = x;
            nv++;
            q = end;
            while (isspace((unsigned char)*q) || *q == ',')
                q++;
        }
        /* a curve's line is "mean sd" (or "mean" alone, on every line of
         * the curve) and nothing else: a third number, text after the
         * numbers or a change of columns is another format, not something
         * to skip */
        if (nv > 0 && cur &&
            (nv > 2 || *q || (cur->npoints > 0 && (nv == 2) != !isnan(cur->sd[0])))) {
            rc = ofm_error_set(err, OFM_EFORMAT,
                               "%s:%ld: expected 'mean sd' under !%s (%s)", path, lineno, var,
                               *q ? "text after the numbers"
                               : nv > 2 ? "more than two numbers"
                                        : "not as many numbers as the curve's first line");
            break;
        }
        if (nv == 2 && cur && v[1] < 0) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: SD %g under !%s is negative", path,
                               lineno, v[1], var);
            break;
        }
        if (nv <= 0) {
            if (nvars == 0)
                continue;      /* text before the first variable */
            rc = ofm_error_set(err, OFM_EFORMAT,
                               "%s:%ld: expected numbers under !%s", path,
                               lineno, var);
            break;
        }
        if (!cur) {
            if (!strcmp(var, "OFMVersion")) {
                if (fabs(v[0] - 1.0) < 1e-6)
                    b->version = OFM_V1_0;
                else if (fabs(v[0] - 1.1) < 1e-6)
                    b->version = OFM_V1_1;
                else
                    rc = ofm_error_set(err, OFM_EFORMAT,
                                       "%s:%ld: !OFMVersion must be 1.0 or 1.1",
                                       path, lineno);
            } else if (!strcmp(var, "Subjects") && v[0] >= 0 && v[0] < 1e9)
                b->nsubjects = (size_t)v[0];
            else if (!strcmp(var, "Trials") && v[0] >= 0 && v[0] < 1e9)
                b->ntrials = (size_t)v[0];
            else if (!strcmp(var, "Cycles") && v[0] >= 0 && v[0] < 1e9)
                b->ncycles = (size_t)v[0];
            continue;
        }
        if (cur->npoints >= BAND_MAX_POINTS) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%ld: more than %d "
                               "points under !%s", path, lineno,
                               BAND_MAX_POINTS, var);
            break;
        }
        if (cur->npoints == cap && (rc = curve_grow(cur, &cap, err)) != OFM_OK)
            break;
        cur->mean[cur->npoints] = v[0];
        cur->sd[cur->npoints] = nv > 1 ? v[1] : NAN;
        cur->npoints++;
    }
    if (rc == OFM_OK && b->ncurves == 0)
        rc = ofm_error_set(err, OFM_EFORMAT,
                           "%s: no OFM or Plug-in Gait curves (variables "
                           "such as !LeftHFTBAX, !RightFFHFAZ or "
                           "!LeftKneeAnglesX)", path);
    for (size_t i = 0; rc == OFM_OK && i < b->ncurves; i++)
        if (b->curves[i].npoints < 2)
            rc = ofm_error_set(err, OFM_EFORMAT,
                               "%s: !%s%s%c has fewer than 2 values", path,
                               side_text(b->curves[i].side),
                               b->curves[i].channel, 'X' + b->curves[i].comp);
    if (rc != OFM_OK) {
        ofm_band_free(b);
        return rc;
    }
    *out = b;
    return OFM_OK;
}

/* 1 when curve c has a point without a value (none of the cycles has
 * it: kinetics at a cycle's edge, docs/gait.md). */
static int curve_has_gap(const ofm_band_curve *c)
{
    for (size_t p = 0; p < c->npoints; p++)
        if (!isfinite(c->mean[p]) || !isfinite(c->sd[p]))
            return 1;
    return 0;
}

/* 1 when the .gcd's curve of side (Left or Right) is c: c's own side, or
 * a pooled curve where the side has none of its own (Polygon draws a band
 * per side). */
static int gcd_side_curve(const ofm_band *b, const ofm_band_curve *c, int side)
{
    if (c->side == side)
        return 1;
    return c->side == OFM_BAND_BOTH && ofm_band_find(b, side, c->channel, c->comp) == c;
}

int ofm_band_has_ofm(const ofm_band *b)
{
    for (size_t i = 0; i < b->ncurves; i++) {
        long ch = ofm_cycle_channel_index(b->curves[i].channel);
        if (ch >= 0 && ch < OFM_CYCLE_OFM_CHANNELS)
            return 1;
    }
    return 0;
}

size_t ofm_band_gcd_left_out(const ofm_band *b, char *list, size_t size)
{
    size_t n = 0, len = 0;
    if (list && size)
        list[0] = '\0';
    for (size_t i = 0; i < b->ncurves; i++) {
        const ofm_band_curve *c = &b->curves[i];
        if (!curve_has_gap(c) || (!gcd_side_curve(b, c, 0) && !gcd_side_curve(b, c, 1)))
            continue;
        n++;
        if (list && size && len + 1 < size) {
            int w = snprintf(list + len, size - len, "%s%s %s %c", len ? ", " : "",
                             side_text(c->side), c->channel, 'X' + c->comp);
            if (w < 0 || (size_t)w >= size - len) { /* cut: end it with "..." */
                if (size >= 4)
                    memcpy(list + size - 4, "...", 4);
                len = size;
            } else {
                len += (size_t)w;
            }
        }
    }
    return n;
}

int ofm_band_write_gcd(const ofm_band *b, const char *path, ofm_error *err)
{
    outfile o;
    int rc = outfile_open(&o, path, err);
    if (rc)
        return rc;
    FILE *f = o.f;
    if (b->version)
        fprintf(f, "!OFMVersion\n%s\n", version_text(b->version));
    fprintf(f, "!Subjects\n%zu\n!Trials\n%zu\n!Cycles\n%zu\n", b->nsubjects,
            b->ntrials, b->ncycles);
    size_t written = 0;
    for (int side = 0; side < 2; side++)
        for (size_t i = 0; i < b->ncurves; i++) {
            const ofm_band_curve *c = &b->curves[i];
            if (!gcd_side_curve(b, c, side))
                continue;
            /* a missing value cannot be written in .gcd (0 0 would lie):
             * such a curve is left out (ofm_band_gcd_left_out names it) */
            if (curve_has_gap(c))
                continue;
            fprintf(f, "!%s%s%c\n", side_text(side), c->channel, 'X' + c->comp);
            for (size_t p = 0; p < c->npoints; p++)
                fprintf(f, "%.9g %.9g\n", c->mean[p], c->sd[p]);
            written++;
        }
    if (written == 0 && b->ncurves > 0) {
        outfile_abort(&o);
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s: every curve of the band has a point without a value; "
                             ".gcd cannot say so (write a .csv band)", path);
    }
    return outfile_commit(&o, err);
}
