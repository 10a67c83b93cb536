/*
 * calib.c — the static calibration record: building it, the text file
 * (docs/calibration-file.md) and its C3D PROCESSING form (Vicon's %-names).
 *
 * The math that fills a calibration lives in ofm_calibrate() (model-math);
 * this file only stores, writes and reads what it produced.
 */
#include "ofm/model.h"

#include "ofm/archive.h"
#include "c3d/c3d_file.h"
#include "model/model_priv.h"
#include "util/outfile.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <errno.h>
#include <string.h>

static const char HEADER[] = "# openofm calibration v1";
static const char SIDES[2] = {'L', 'R'};

static int eq_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

/* Names go into "key = value" lines and C3D parameter names: letters,
 * digits and '_' only, so a file can always be read back. */
static int valid_name(const char *s, size_t max)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n >= max)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (!isalnum((unsigned char)s[i]) && s[i] != '_')
            return 0;
    return 1;
}

ofm_calib *ofm_calib_new(void)
{
    ofm_calib *cal = calloc(1, sizeof *cal);
    if (!cal)
        return NULL;
    cal->version = OFM_V1_0;
    ofm_settings_init(&cal->settings);
    cal->foot_length[0] = cal->foot_length[1] = NAN;
    return cal;
}

void ofm_calib_free(ofm_calib *cal)
{
    if (!cal)
        return;
    free(cal->points);
    free(cal->values);
    free(cal->pig);
    free(cal);
}

int ofm_calib_set_point(ofm_calib *cal, int side, const char *name,
                        const char *segment, const double xyz[3],
                        ofm_error *err)
{
    if (!cal || (side != OFM_LEFT && side != OFM_RIGHT))
        return ofm_error_set(err, OFM_EUSAGE, "calibration: bad side %d", side);
    if (!valid_name(name, sizeof cal->points[0].name))
        return ofm_error_set(err, OFM_EUSAGE,
                             "calibration: bad point name '%s'", name ? name : "");
    if (segment && *segment && !valid_name(segment, sizeof cal->points[0].segment))
        return ofm_error_set(err, OFM_EUSAGE,
                             "calibration: bad segment name '%s' for point %s",
                             segment, name);
    ofm_local_point *p = (ofm_local_point *)ofm_calib_point(cal, side, name);
    if (!p) {
        ofm_local_point *np = realloc(cal->points, (cal->npoints + 1) * sizeof *np);
        if (!np)
            return ofm_error_set(err, OFM_ENOMEM, "calibration: out of memory");
        cal->points = np;
        p = &np[cal->npoints++];
        memset(p, 0, sizeof *p);
        memcpy(p->name, name, strlen(name) + 1);
        p->side = side;
    }
    p->segment[0] = '\0';
    if (segment)
        memcpy(p->segment, segment, strlen(segment) + 1);
    p->xyz[0] = xyz[0];
    p->xyz[1] = xyz[1];
    p->xyz[2] = xyz[2];
    cal->side_present[side] = 1;
    return OFM_OK;
}

/* Add or replace a named value of a list (cal->values or cal->pig). */
static int set_named(ofm_calib_value **list, size_t *n, const char *name,
                     double value, ofm_error *err)
{
    if (!valid_name(name, sizeof (*list)[0].name))
        return ofm_error_set(err, OFM_EUSAGE, "calibration: bad value name '%s'",
                             name ? name : "");
    for (size_t i = 0; i < *n; i++)
        if (eq_nocase((*list)[i].name, name)) {
            (*list)[i].value = value;
            return OFM_OK;
        }
    ofm_calib_value *nv = realloc(*list, (*n + 1) * sizeof *nv);
    if (!nv)
        return ofm_error_set(err, OFM_ENOMEM, "calibration: out of memory");
    *list = nv;
    ofm_calib_value *v = &nv[(*n)++];
    memset(v, 0, sizeof *v);
    memcpy(v->name, name, strlen(name) + 1);
    v->value = value;
    return OFM_OK;
}

int ofm_calib_set_value(ofm_calib *cal, const char *name, double value,
                        ofm_error *err)
{
    if (!cal)
        return ofm_error_set(err, OFM_EUSAGE, "calibration: bad value name '%s'",
                             name ? name : "");
    return set_named(&cal->values, &cal->nvalues, name, value, err);
}

int ofm_calib_set_pig(ofm_calib *cal, const char *name, double value,
                      ofm_error *err)
{
    if (!cal)
        return ofm_error_set(err, OFM_EUSAGE, "calibration: bad value name '%s'",
                             name ? name : "");
    return set_named(&cal->pig, &cal->npig, name, value, err);
}

int ofm_calib_pig_get(const ofm_calib *cal, const char *name, double *out)
{
    for (size_t i = 0; cal && name && i < cal->npig; i++)
        if (eq_nocase(cal->pig[i].name, name)) {
            *out = cal->pig[i].value;
            return 0;
        }
    return -1;
}

const ofm_local_point *ofm_calib_point(const ofm_calib *cal, int side,
                                       const char *name)
{
    if (!cal || !name)
        return NULL;
    for (size_t i = 0; i < cal->npoints; i++)
        if (cal->points[i].side == side && eq_nocase(cal->points[i].name, name))
            return &cal->points[i];
    return NULL;
}

int ofm_calib_value_get(const ofm_calib *cal, const char *name, double *out)
{
    if (!cal || !name)
        return -1;
    for (size_t i = 0; i < cal->nvalues; i++)
        if (eq_nocase(cal->values[i].name, name)) {
            *out = cal->values[i].value;
            return 0;
        }
    return -1;
}

/* ---- the text file ------------------------------------------------------ */

static const char *version_text(ofm_version v)
{
    return v == OFM_V1_1 ? "1.1" : "1.0";
}

/* A growing text in memory (the calibration file before it is written).
 * On an allocation failure `failed` is set and later appends do nothing. */
typedef struct textbuf {
    char *p;        /* malloc'd, NUL-terminated; handed to the caller */
    size_t len, cap;
    int failed;
} textbuf;

static void tb_printf(textbuf *b, const char *fmt, ...)
{
    va_list ap;
    if (b->failed)
        return;
    va_start(ap, fmt);
    int n = vsnprintf(b->p ? b->p + b->len : NULL, b->p ? b->cap - b->len : 0, fmt, ap);
    va_end(ap);
    if (n < 0) {
        b->failed = 1;
        return;
    }
    if (b->len + (size_t)n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 2048;
        while (cap < b->len + (size_t)n + 1)
            cap *= 2;
        char *q = realloc(b->p, cap);
        if (!q) {
            b->failed = 1;
            return;
        }
        b->p = q;
        b->cap = cap;
        va_start(ap, fmt);
        vsnprintf(b->p + b->len, b->cap - b->len, fmt, ap);
        va_end(ap);
    }
    b->len += (size_t)n;
}

static void write_settings(textbuf *b, const ofm_settings *s)
{
    for (size_t i = 0;; i++) {
        const char *name = ofm_settings_name(i);
        double v;
        if (!name)
            break;
        if (ofm_settings_get(s, name, &v) != 0)
            continue;
        if (strcmp(name, "version") == 0)
            tb_printf(b, "settings.version = %s\n", version_text(s->version));
        else
            tb_printf(b, "settings.%s = %.17g\n", name, v);
    }
}

int ofm_calib_format(const ofm_calib *cal, char **text, size_t *len, ofm_error *err)
{
    textbuf b = {NULL, 0, 0, 0};
    if (!cal || !text)
        return ofm_error_set(err, OFM_EUSAGE, "calibration text: no calibration");
    *text = NULL;
    tb_printf(&b, "%s\n", HEADER);
    tb_printf(&b, "# Oxford Foot Model static calibration written by openofm "
                  "%s; format: docs/calibration-file.md\n", OFM_VERSION_STRING);
    tb_printf(&b, "version = %s\n", version_text(cal->version));
    for (int s = 0; s < 2; s++)
        tb_printf(&b, "side_present.%c = %d\n", SIDES[s], cal->side_present[s] ? 1 : 0);
    for (int s = 0; s < 2; s++)
        if (!isnan(cal->foot_length[s]))
            tb_printf(&b, "foot_length.%c = %.17g\n", SIDES[s], cal->foot_length[s]);
    write_settings(&b, &cal->settings);
    for (size_t i = 0; i < cal->nvalues; i++)
        tb_printf(&b, "value.%s = %.17g\n", cal->values[i].name, cal->values[i].value);
    for (size_t i = 0; i < cal->npig; i++)
        tb_printf(&b, "pig.%s = %.17g\n", cal->pig[i].name, cal->pig[i].value);
    for (size_t i = 0; i < cal->npoints; i++) {
        const ofm_local_point *p = &cal->points[i];
        tb_printf(&b, "point %c %s %s = %.17g %.17g %.17g\n", SIDES[p->side ? 1 : 0],
                  p->name, p->segment[0] ? p->segment : "-", p->xyz[0], p->xyz[1],
                  p->xyz[2]);
    }
    if (b.failed) {
        free(b.p);
        return ofm_error_set(err, OFM_ENOMEM, "calibration text: out of memory");
    }
    *text = b.p;
    if (len)
        *len = b.len;
    return 0;
}

int ofm_calib_write(const ofm_calib *cal, const char *path, ofm_error *err)
{
    outfile o;
    char *text;
    size_t len;
    if (!cal)
        return ofm_error_set(err, OFM_EUSAGE, "%s: no calibration", path);
    int rc = ofm_calib_format(cal, &text, &len, err);
    if (rc) {
        ofm_error_prefix(err, "%s: ", path);
        return rc;
    }
    rc = outfile_open(&o, path, err);
    if (rc) {
        free(text);
        return rc;
    }
    fwrite(text, 1, len, o.f);
    free(text);
    return outfile_commit(&o, err);
}

/* Parse exactly n numbers separated by blanks (nan/inf parse; the callers
 * refuse them where the model cannot use them, see sane_point). */
static int parse_numbers(const char *s, double *out, int n)
{
    char *end;
    for (int i = 0; i < n; i++) {
        while (*s == ' ' || *s == '\t')
            s++;
        if (!*s)
            return -1;
        out[i] = strtod(s, &end);
        if (end == s || (*end && *end != ' ' && *end != '\t'))
            return -1;
        s = end;
    }
    while (*s == ' ' || *s == '\t')
        s++;
    return *s ? -1 : 0;
}

static int side_of(const char *s)
{
    if (strcmp(s, "L") == 0)
        return OFM_LEFT;
    if (strcmp(s, "R") == 0)
        return OFM_RIGHT;
    return -1;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

/* Coordinates and lengths of a calibration: finite and within 10 m of the
 * segment's origin (CALIB_MAX_MM). A NaN point would make every angle of
 * its segment NaN for every walking trial, silently; an absurd one gives
 * garbage angles. */
#define CALIB_MAX_MM 10000.0

static int sane_point(const double v[3])
{
    for (int k = 0; k < 3; k++)
        if (!isfinite(v[k]) || fabs(v[k]) > CALIB_MAX_MM)
            return 0;
    return 1;
}

static int sane_length(double v)
{
    return isfinite(v) && v > 0 && v <= CALIB_MAX_MM;
}

/* One "key = value" line into cal; err without the file:line prefix. */
static int read_line(ofm_calib *cal, char *key, char *value, ofm_error *err)
{
    double v[3];
    if (strcmp(key, "version") == 0) {
        if (strcmp(value, "1.0") == 0)
            cal->version = OFM_V1_0;
        else if (strcmp(value, "1.1") == 0)
            cal->version = OFM_V1_1;
        else
            return ofm_error_set(err, OFM_EFORMAT,
                                 "version '%s' is not 1.0 or 1.1", value);
        return OFM_OK;
    }
    if (strncmp(key, "side_present.", 13) == 0) {
        int s = side_of(key + 13);
        if (s < 0 || (strcmp(value, "0") != 0 && strcmp(value, "1") != 0))
            return ofm_error_set(err, OFM_EFORMAT, "bad line '%s = %s'", key, value);
        cal->side_present[s] = value[0] == '1';
        return OFM_OK;
    }
    if (strncmp(key, "foot_length.", 12) == 0) {
        int s = side_of(key + 12);
        if (s < 0 || parse_numbers(value, v, 1) != 0)
            return ofm_error_set(err, OFM_EFORMAT, "bad line '%s = %s'", key, value);
        if (!sane_length(v[0]))
            return ofm_error_set(err, OFM_EFORMAT,
                                 "%s is %s: a foot length is a positive "
                                 "number of mm up to 10 m",
                                 key, value);
        cal->foot_length[s] = v[0];
        return OFM_OK;
    }
    if (strncmp(key, "settings.", 9) == 0) {
        int rc = ofm_settings_set(&cal->settings, key + 9, value, err);
        if (rc && err)
            err->code = OFM_EFORMAT;
        return rc ? OFM_EFORMAT : OFM_OK;
    }
    if (strncmp(key, "value.", 6) == 0) {
        if (parse_numbers(value, v, 1) != 0 || !isfinite(v[0]))
            return ofm_error_set(err, OFM_EFORMAT, "%s: '%s' is not a number",
                                 key, value);
        /* stored as PROCESSING:LFootLength / RFootLength in a C3D, where
         * the foot length is read back with the foot_length check */
        if ((strcmp(key + 6, "LFootLength") == 0 || strcmp(key + 6, "RFootLength") == 0) &&
            !sane_length(v[0]))
            return ofm_error_set(err, OFM_EFORMAT,
                                 "%s is %s: a foot length is a positive "
                                 "number of mm up to 10 m",
                                 key, value);
        int rc = ofm_calib_set_value(cal, key + 6, v[0], err);
        if (rc && err)
            err->code = OFM_EFORMAT;
        return rc ? OFM_EFORMAT : OFM_OK;
    }
    if (strncmp(key, "pig.", 4) == 0) { /* Plug-in Gait's, ofm/pig.h */
        if (parse_numbers(value, v, 1) != 0 || isinf(v[0]))
            return ofm_error_set(err, OFM_EFORMAT, "%s: '%s' is not a number",
                                 key, value);
        int rc = ofm_calib_set_pig(cal, key + 4, v[0], err);
        if (rc && err)
            err->code = OFM_EFORMAT;
        return rc ? OFM_EFORMAT : OFM_OK;
    }
    if (strncmp(key, "point ", 6) == 0) {
        char side[8], name[64], seg[64], extra[2];
        if (sscanf(key + 6, "%7s %63s %63s %1s", side, name, seg, extra) != 3 ||
            side_of(side) < 0)
            return ofm_error_set(err, OFM_EFORMAT,
                                 "expected 'point L|R NAME SEGMENT = x y z'");
        if (parse_numbers(value, v, 3) != 0)
            return ofm_error_set(err, OFM_EFORMAT,
                                 "point %s %s: expected three numbers", side, name);
        if (!sane_point(v))
            return ofm_error_set(err, OFM_EFORMAT,
                                 "point %s %s is (%s): coordinates must be "
                                 "finite and within 10 m; calibrate again",
                                 side, name, value);
        int s = side_of(side);
        int seen = ofm_calib_point(cal, s, name) != NULL;
        int rc = ofm_calib_set_point(cal, s, name, strcmp(seg, "-") ? seg : "", v, err);
        if (rc && err)
            err->code = OFM_EFORMAT;
        if (rc)
            return OFM_EFORMAT;
        if (seen)
            return ofm_error_set(err, OFM_EFORMAT, "point %s %s appears twice",
                                 side, name);
        return OFM_OK;
    }
    return ofm_error_set(err, OFM_EFORMAT, "unknown key '%s'", key);
}

enum { CALIB_LINE_MAX = 4096, CALIB_MAX_BYTES = 16 << 20 };

int ofm_calib_parse(const char *text, size_t len, const char *name,
                    ofm_calib **out, ofm_error *err)
{
    *out = NULL;
    ofm_calib *cal = ofm_calib_new();
    if (!cal)
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", name);
    char line[CALIB_LINE_MAX + 1];
    int lineno = 0, rc = OFM_OK, have_sides = 0;
    int sides_file[2] = {0, 0}; /* side_present comes from the file */
    size_t pos = 0;
    if (len == 0)
        rc = ofm_error_set(err, OFM_EFORMAT, "%s: empty file", name);
    while (!rc && pos < len) {
        size_t end = pos;
        while (end < len && text[end] != '\n')
            end++;
        size_t n = end - pos;
        lineno++;
        if (n > CALIB_LINE_MAX) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%d: line too long", name, lineno);
            break;
        }
        memcpy(line, text + pos, n);
        line[n] = '\0';
        pos = end < len ? end + 1 : end;
        if (memchr(line, '\0', n) != NULL) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%d: not a text line", name, lineno);
            break;
        }
        char *s = trim(line);
        if (lineno == 1) {
            if (strcmp(s, HEADER) != 0)
                rc = ofm_error_set(err, OFM_EFORMAT,
                                   strncmp(s, "# openofm calibration v", 23) == 0
                                       ? "%s:1: unsupported calibration format "
                                         "'%.40s' (this openofm reads v1)"
                                       : "%s:1: not an openofm calibration file "
                                         "(first line '%.40s')",
                                   name, s);
            continue;
        }
        if (!*s || *s == '#')
            continue;
        char *eq = strchr(s, '=');
        if (!eq) {
            rc = ofm_error_set(err, OFM_EFORMAT, "%s:%d: expected 'key = value'",
                               name, lineno);
            break;
        }
        *eq = '\0';
        char *key = trim(s), *value = trim(eq + 1);
        if (strncmp(key, "side_present.", 13) == 0) {
            int sd = side_of(key + 13);
            if (sd >= 0) {
                sides_file[sd] = value[0] == '1';
                have_sides = 1;
            }
        }
        if ((rc = read_line(cal, key, value, err)) != 0)
            ofm_error_prefix(err, "%s:%d: ", name, lineno);
    }
    if (rc) {
        ofm_calib_free(cal);
        return rc;
    }
    if (have_sides) {
        cal->side_present[0] = sides_file[0];
        cal->side_present[1] = sides_file[1];
    }
    *out = cal;
    return OFM_OK;
}

int ofm_calib_read(const char *path, ofm_calib **out, ofm_error *err)
{
    *out = NULL;
    char *buf;
    size_t n;
    int rc = ofm_input_read(path, CALIB_MAX_BYTES, "calibration", &buf, &n, err);
    if (rc)
        return rc;
    rc = ofm_calib_parse(buf, n, path, out, err);
    free(buf);
    return rc;
}

/* ---- C3D PROCESSING ----------------------------------------------------- */

/* Our switches have no Vicon name; they are stored with an "OFM" prefix. */
static const char *const OFM_SWITCHES[] = {"Replace4", "SingleTibia",
                                           "NewHindFootFlat", "NewHallux",
                                           "GapFill", "Plugin", "ViconReruns"};
enum { NFLAGS = 4 }; /* the first four are flags, the rest numbers
                       * (GapFill 0/1/2: none, auto, rigid) */
enum { NSWITCHES = sizeof OFM_SWITCHES / sizeof OFM_SWITCHES[0] };

/* The PROCESSING spelling Vicon uses for a settings name. */
static const char *c3d_name(const char *name, char *buf, size_t size)
{
    if (eq_nocase(name, "LAsisTrocDist"))
        return "LAsisTrocanterDistance";
    if (eq_nocase(name, "RAsisTrocDist"))
        return "RAsisTrocanterDistance";
    if (eq_nocase(name, "version"))
        return "OFMVersion";
    for (size_t i = 0; i < NSWITCHES; i++)
        if (eq_nocase(name, OFM_SWITCHES[i])) {
            snprintf(buf, size, "OFM%s", OFM_SWITCHES[i]);
            return buf;
        }
    return name;
}

/* The PROCESSING parameters of a calibration, gathered for one
 * ofm_c3d_set_float_list call (one pass over the group, not one a value);
 * each a one-element float array, the shape Vicon gives them. */
typedef struct plist {
    size_t n, cap;
    char (*name)[128];
    const char **names; /* name[i], once all are in */
    float *value;
    int oom, too_long;
} plist;

static void plist_add(plist *l, const char *name, double v)
{
    if (l->oom)
        return;
    if (l->n == l->cap) {
        size_t cap = l->cap ? 2 * l->cap : 128;
        char (*nn)[128] = realloc(l->name, cap * sizeof *nn);
        if (nn)
            l->name = nn;
        float *nv = nn ? realloc(l->value, cap * sizeof *nv) : NULL;
        if (nv)
            l->value = nv;
        if (!nn || !nv) {
            l->oom = 1;
            return;
        }
        l->cap = cap;
    }
    /* a name too long for C3D (over 127) stays too long: the list's
     * check refuses it, as one ofm_c3d_set_param call did */
    size_t len = strlen(name);
    if (len >= sizeof l->name[l->n])
        len = sizeof l->name[l->n] - 1, l->too_long = 1;
    memcpy(l->name[l->n], name, len);
    l->name[l->n][len] = '\0';
    l->value[l->n++] = (float)v;
}

static void plist_free(plist *l)
{
    free(l->name);
    free(l->names);
    free(l->value);
}

int ofm_calib_to_c3d(const ofm_calib *cal, ofm_c3d *c, ofm_error *err)
{
    char name[128], buf[64];
    plist l = {0};
    for (size_t i = 0;; i++) {
        const char *sn = ofm_settings_name(i);
        double v;
        if (!sn)
            break;
        if (strcmp(sn, "version") == 0 || ofm_settings_get(&cal->settings, sn, &v) != 0)
            continue; /* the calibration's own version is written below */
        plist_add(&l, c3d_name(sn, buf, sizeof buf), v);
    }
    plist_add(&l, "OFMVersion", cal->version == OFM_V1_1 ? 1.1 : 1.0);
    for (int s = 0; s < 2; s++) {
        if (isnan(cal->foot_length[s]))
            continue;
        snprintf(name, sizeof name, "%cFootLength", SIDES[s]);
        plist_add(&l, name, cal->foot_length[s]);
    }
    for (size_t i = 0; i < cal->nvalues; i++) {
        if (strncmp(cal->values[i].name, "OFM", 3) == 0) {
            plist_free(&l);
            return ofm_error_set(err, OFM_EUSAGE, "calibration value %s: names "
                                 "starting with OFM are reserved in C3D files",
                                 cal->values[i].name);
        }
        plist_add(&l, cal->values[i].name, cal->values[i].value);
    }
    for (size_t i = 0; i < cal->npoints; i++) {
        const ofm_local_point *p = &cal->points[i];
        /* "%" side name axis, built by hand: a snprintf each was a fifth of
         * this function (the name has at most 31 characters: it fits) */
        const char *z = memchr(p->name, '\0', sizeof p->name);
        size_t len = z ? (size_t)(z - p->name) : sizeof p->name;
        if (len > sizeof name - 4)
            len = sizeof name - 4;
        name[0] = '%';
        name[1] = SIDES[p->side ? 1 : 0];
        memcpy(name + 2, p->name, len);
        name[len + 3] = '\0';
        for (int k = 0; k < 3; k++) {
            name[len + 2] = "XYZ"[k];
            plist_add(&l, name, p->xyz[k]);
        }
    }
    if (!l.oom && !(l.names = malloc((l.n ? l.n : 1) * sizeof *l.names)))
        l.oom = 1;
    int rc;
    if (l.oom) {
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    } else if (l.too_long) {
        rc = ofm_error_set(err, OFM_EUSAGE, "C3D: invalid group or parameter name");
    } else {
        for (size_t i = 0; i < l.n; i++)
            l.names[i] = l.name[i];
        rc = ofm_c3d_set_float_list(c, "PROCESSING", l.n, l.names, l.value, err);
    }
    plist_free(&l);
    return rc;
}

/* Technical frame of each point Vicon's plug-in stores (MODEL_NOTES §4);
 * a point not listed keeps an empty segment. */
static const char *segment_of(const char *name)
{
    static const char *const map[][2] = {
        {"MMA", "Tibia"},       {"PCA", "Hindfoot"},    {"HFplantar", "Hindfoot"},
        {"D1M0", "Forefoot"},   {"D5M0", "Forefoot"},   {"DISTFF", "Forefoot"},
        {"D1Mlat", "LatForefoot"}, {"P1Mlat", "LatForefoot"},
        {"D5Mlat", "LatForefoot"},
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (eq_nocase(name, map[i][0]))
            return map[i][1];
    return "";
}

static int number_of(const ofm_c3d_param *p, double *v)
{
    if (p->count != 1)
        return -1;
    switch (p->type) {
    case OFM_C3D_FLOAT:
        *v = ((const float *)p->data)[0];
        return 0;
    case OFM_C3D_INT16:
        *v = ((const int16_t *)p->data)[0];
        return 0;
    case OFM_C3D_BYTE:
        *v = ((const uint8_t *)p->data)[0];
        return 0;
    default:
        return -1;
    }
}

/* "%RD1M0X" -> side 1, name "D1M0", axis 0; -1 when not of that form. */
static int split_point_name(const char *pname, int *side, char *name,
                            size_t size, int *axis)
{
    size_t n = strlen(pname);
    if (n < 4 || pname[0] != '%' || n - 3 >= size)
        return -1;
    *side = side_of((char[]){pname[1], '\0'});
    const char *ax = strchr("XYZ", pname[n - 1]);
    if (*side < 0 || !ax || !pname[n - 1])
        return -1;
    *axis = (int)(ax - "XYZ");
    memcpy(name, pname + 2, n - 3);
    name[n - 3] = '\0';
    return 0;
}

int ofm_calib_from_c3d(const ofm_c3d *c, const char *source, ofm_calib **out,
                       ofm_error *err)
{
    const char *src = source ? source : "C3D";
    *out = NULL;
    /* Vicon's older plug-in: options whose values we do not implement */
    int rc = ofm_plugin_check_c3d(c, src, err);
    if (rc)
        return rc;
    const ofm_c3d_group *g = ofm_c3d_find_group(c, "PROCESSING");
    ofm_calib *cal = ofm_calib_new();
    if (!cal)
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", src);
    ofm_settings_from_c3d(c, &cal->settings);
    double v;
    ofm_plugin_settings_from_c3d(c, &cal->settings); /* its UseFloorFF */
    if (ofm_c3d_param_number(c, "PROCESSING", "OFMVersion", 0, &v) == 0) {
        long tenth = lround(v * 10.0);
        if (tenth != 10 && tenth != 11) {
            ofm_calib_free(cal);
            return ofm_error_set(err, OFM_EFORMAT,
                                 "%s: PROCESSING:OFMVersion %g is not 1.0 or 1.1",
                                 src, v);
        }
        cal->version = tenth == 11 ? OFM_V1_1 : OFM_V1_0;
    }
    cal->settings.version = cal->version; /* Vicon's plug-in is v1.0 */
    for (size_t i = 0; i < NSWITCHES; i++) {
        char pn[32];
        snprintf(pn, sizeof pn, "OFM%s", OFM_SWITCHES[i]);
        char num[32];
        if (ofm_c3d_param_number(c, "PROCESSING", pn, 0, &v) != 0 || !isfinite(v))
            continue;
        snprintf(num, sizeof num, "%.0f", i < NFLAGS ? (double)(v != 0) : v);
        if (ofm_settings_set(&cal->settings, OFM_SWITCHES[i], num, NULL) != OFM_OK) {
            ofm_calib_free(cal);
            return ofm_error_set(err, OFM_EFORMAT, "%s: PROCESSING:%s is %g, "
                                 "not a value of %s", src, pn, v, OFM_SWITCHES[i]);
        }
    }
    /* a subject value Plug-in Gait stored under the same Vicon name with
     * another value (its own static offsets, ...): the OFM's own was kept
     * as OFM<name> (ofm_session_to_c3d, ofm/process.h) */
    for (size_t i = 0; g && i < g->nparams; i++) {
        const ofm_c3d_param *p = &g->params[i];
        char num[40];
        ofm_settings probe;
        if (!p->name || strncmp(p->name, "OFM", 3) != 0 || eq_nocase(p->name, "OFMVersion") ||
            number_of(p, &v) != 0 || !isfinite(v))
            continue;
        snprintf(num, sizeof num, "%.17g", v);
        ofm_settings_init(&probe);
        if (ofm_settings_set(&probe, p->name + 3, num, NULL) == 0)
            ofm_settings_set(&cal->settings, p->name + 3, num, NULL);
    }
    for (int s = 0; s < 2; s++) {
        char pn[32];
        snprintf(pn, sizeof pn, "%cFootLength", SIDES[s]);
        if (ofm_c3d_param_number(c, "PROCESSING", pn, 0, &v) != 0)
            continue;
        if (!sane_length(v)) {
            ofm_calib_free(cal);
            return ofm_error_set(err, OFM_EFORMAT,
                                 "%s: PROCESSING:%s is %g: a foot length is a "
                                 "positive number of mm up to 10 m",
                                 src, pn, v);
        }
        cal->foot_length[s] = v;
    }
    for (size_t i = 0; g && i < g->nparams && !rc; i++) {
        const ofm_c3d_param *p = &g->params[i];
        int side, axis;
        char name[64];
        if (!p->name || number_of(p, &v) != 0)
            continue;
        if (split_point_name(p->name, &side, name, sizeof name, &axis) == 0) {
            if (ofm_calib_point(cal, side, name))
                continue; /* already taken from its X/Y/Z triple */
            double xyz[3];
            char pn[80];
            for (int k = 0; k < 3 && !rc; k++) {
                snprintf(pn, sizeof pn, "%%%c%s%c", SIDES[side], name, "XYZ"[k]);
                if (ofm_c3d_param_number(c, "PROCESSING", pn, 0, &xyz[k]) != 0)
                    rc = ofm_error_set(err, OFM_EFORMAT,
                                       "%s: PROCESSING:%s is missing (point %c%s "
                                       "needs X, Y and Z)", src, pn, SIDES[side], name);
            }
            if (!rc && !sane_point(xyz))
                rc = ofm_error_set(err, OFM_EFORMAT,
                                   "%s: PROCESSING:%%%c%sX/Y/Z is (%g, %g, %g): "
                                   "coordinates must be finite and within "
                                   "10 m", src, SIDES[side], name, xyz[0],
                                   xyz[1], xyz[2]);
            if (!rc && (rc = ofm_calib_set_point(cal, side, name, segment_of(name),
                                                 xyz, err)))
                ofm_error_prefix(err, "%s: PROCESSING:%s: ", src, p->name);
            continue;
        }
        if (p->name[0] == '%' || strncmp(p->name, "OFM", 3) == 0)
            continue;
        /* everything else Vicon stored (StaticPlantFlex, ...) is a value;
         * the OFM's own where PiG's replaced it (OFM<name>, above) */
        char own[80];
        double ov;
        snprintf(own, sizeof own, "OFM%s", p->name);
        if (ofm_c3d_param_number(c, "PROCESSING", own, 0, &ov) == 0 && isfinite(ov))
            v = ov;
        if (valid_name(p->name, sizeof cal->values[0].name) &&
            (rc = ofm_calib_set_value(cal, p->name, v, err)) != 0)
            ofm_error_prefix(err, "%s: ", src); /* rc kept: err may be NULL */
    }
    if (!rc && cal->npoints == 0)
        rc = ofm_error_set(err, OFM_EMODEL,
                           "%s: no calibration in PROCESSING (no %%<side><point>X "
                           "parameters; run 'ofm static' on the static trial)", src);
    if (rc) {
        ofm_calib_free(cal);
        return rc;
    }
    *out = cal;
    return OFM_OK;
}
