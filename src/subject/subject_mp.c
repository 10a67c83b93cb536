/*
 * subject_mp.c — Vicon subject files (.mp, as Workstation and Nexus write
 * them): one `$Name = value` per line, `{* comments *}` (which may span
 * lines), a value a number or a vector in braces `{1, 2, 3}`. Names are
 * the PROCESSING names of model.h (case-insensitive, Vicon's
 * L/RAsisTrocanterDistance accepted); the others (Bodymass, Height, a
 * vector) are not used by the model and are listed in the caller's note,
 * so that they are reported once.
 *
 * Owns nothing: values are set in the caller's ofm_settings; the file is
 * read whole into a buffer freed before returning.
 */
#include "ofm/settings.h"

#include "c3d/c3d_file.h"
#include "subject/subject_priv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MP_MAX_BYTES (1u << 20) /* a subject file is a few hundred bytes */

/* Append "word" to the note, comma-separated, within size. */
static void note_add(char *note, size_t size, const char *word)
{
    if (!note || !size)
        return;
    size_t n = strlen(note);
    if (n + 2 >= size)
        return;
    snprintf(note + n, size - n, "%s%s", n ? ", " : "", word);
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/* The degree check: Vicon's PROCESSING stores the static offsets in
 * radians (docs/settings.md), older .mp files in degrees. A value above
 * 90 degrees read as radians is not a foot offset. */
static void check_offsets(const ofm_settings *s, const char *name, char *note,
                          size_t size)
{
    static const char *const names[4] = {"LStaticPlantFlex", "RStaticPlantFlex",
                                          "LStaticRotOff", "RStaticRotOff"};
    const double v[4] = {s->static_plantflex[0], s->static_plantflex[1],
                         s->static_rotoff[0], s->static_rotoff[1]};
    for (int i = 0; i < 4; i++)
        if (!isnan(v[i]) && fabs(v[i]) > 1.5707963267948966) {
            size_t n = note ? strlen(note) : 0;
            if (note && n + 2 < size)
                snprintf(note + n, size - n, "%s%s = %g is more than 90 degrees as "
                         "radians, PROCESSING's unit (does %s hold degrees?)",
                         n ? "; " : "", names[i], v[i], name);
        }
}

/* 1 when v is a decimal number as Vicon writes them: sign, digits, a
 * point, an exponent (strtod would also read 0x64 as 100, and inf, nan). */
static int decimal(const char *v)
{
    size_t digits = 0;
    for (const char *p = v; *p; p++) {
        if (*p >= '0' && *p <= '9')
            digits++;
        else if (!strchr("+-.eE", *p))
            return 0;
    }
    return digits > 0;
}

int ofm_settings_parse_mp(const char *text, size_t len, const char *name,
                          ofm_settings *out, char *note, size_t note_size,
                          ofm_error *err)
{
    ofm_settings s = *out; /* unchanged on error */
    if (note && note_size)
        note[0] = '\0';
    size_t i = 0;
    int line = 1;
    if (len >= 2 && (((unsigned char)text[0] == 0xFF && (unsigned char)text[1] == 0xFE) ||
                     ((unsigned char)text[0] == 0xFE && (unsigned char)text[1] == 0xFF) ||
                     (text[0] != '\0' && text[1] == '\0') || (text[0] == '\0' && text[1])))
        return ofm_error_set(err, OFM_EFORMAT, "%s: UTF-16 text; save the subject file as "
                             "UTF-8 or ANSI (Notepad: Save as, Encoding)", name);
    if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
        i = 3; /* a UTF-8 byte order mark (Notepad writes one) */
    /* the line each model value was set on, 0 = not yet */
    int seen[128] = {0};
    while (i < len) {
        char c = text[i];
        if (c == '\n') {
            line++;
            i++;
            continue;
        }
        if (is_space(c)) {
            i++;
            continue;
        }
        if (c == '{' && i + 1 < len && text[i + 1] == '*') { /* {* comment *} */
            int start = line;
            i += 2;
            while (i + 1 < len && !(text[i] == '*' && text[i + 1] == '}')) {
                if (text[i] == '\n')
                    line++;
                i++;
            }
            if (i + 1 >= len)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: comment '{*' not closed "
                                     "by '*}'", name, start);
            i += 2;
            continue;
        }
        if (c == '\0')
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: NUL byte: not a text file",
                                 name, line);
        /* $Name = value */
        if (c == '$')
            i++;
        size_t k0 = i;
        while (i < len && (text[i] == '_' || (text[i] >= 'a' && text[i] <= 'z') ||
                           (text[i] >= 'A' && text[i] <= 'Z') ||
                           (text[i] >= '0' && text[i] <= '9') || text[i] == '%'))
            i++;
        size_t klen = i - k0;
        if (klen == 0 || klen >= 64)
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: expected '$Name = value'",
                                 name, line);
        char key[64];
        memcpy(key, text + k0, klen);
        key[klen] = '\0';
        while (i < len && is_space(text[i]))
            i++;
        if (i >= len || text[i] != '=')
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: expected '=' after $%s", name,
                                 line, key);
        i++;
        while (i < len && is_space(text[i]))
            i++;
        if (i < len && text[i] == '{') { /* a vector: no model value is one */
            int start = line;
            while (i < len && text[i] != '}') {
                if (text[i] == '\n')
                    line++;
                i++;
            }
            if (i >= len)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: $%s: '{' not closed by "
                                     "'}'", name, start, key);
            i++;
            ofm_settings probe;
            ofm_settings_init(&probe);
            if (ofm_settings_set(&probe, key, "", NULL) == 0)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: $%s is a vector; the "
                                     "model needs one number", name, start, key);
            note_add(note, note_size, key);
        } else {
            size_t v0 = i;
            while (i < len && text[i] != '\n' &&
                   !(text[i] == '{' && i + 1 < len && text[i + 1] == '*'))
                i++;
            size_t v1 = i;
            while (v1 > v0 && is_space(text[v1 - 1]))
                v1--;
            if (v1 - v0 >= 128)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: $%s: value too long", name,
                                     line, key);
            char val[128];
            memcpy(val, text + v0, v1 - v0);
            val[v1 - v0] = '\0';
            if (memchr(val, '\0', v1 - v0))
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: NUL byte: not a text "
                                     "file", name, line);
            long idx = ofm_settings_index(key);
            if (idx < 0) {
                note_add(note, note_size, key); /* not a model value */
            } else if (val[0] == '\0') {
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: $%s has no value", name,
                                     line, key);
            } else if (idx < (long)(sizeof seen / sizeof seen[0]) && seen[idx]) {
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: $%s is set twice (first on "
                                     "line %d)", name, line, key, seen[idx]);
            } else if (!decimal(val)) {
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: %s: '%s' is not a number "
                                     "(decimal, as Vicon writes them)", name, line, key, val);
            } else {
                ofm_error e2;
                if (ofm_settings_set(&s, key, val, &e2) != 0)
                    return ofm_error_set(err, OFM_EFORMAT, "%s:%d: %s", name, line,
                                         e2.msg);
                /* a subject file's angles are degrees (Workstation's unit) */
                (void)ofm_settings_set_angle_unit(&s, key, 1);
                if (idx < (long)(sizeof seen / sizeof seen[0]))
                    seen[idx] = line;
                /* an impossible value names its line, not the trial it fails on */
                double v;
                const char *what = NULL;
                const char *bad = ofm_subject_impossible(key, val, &v, &what);
                if (bad)
                    return ofm_error_set(err, OFM_EMODEL, "%s:%d: %s is %g, not %s", name,
                                         line, bad, v, what);
            }
        }
        /* the rest of the line: blanks or a comment */
        while (i < len && is_space(text[i]))
            i++;
        if (i < len && text[i] != '\n' && !(text[i] == '{' && i + 1 < len &&
                                             text[i + 1] == '*'))
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: unexpected text after the "
                                 "value of $%s", name, line, key);
    }
    if (note && note_size && note[0]) {
        /* "not used by the model: Bodymass, Height" */
        char tmp[1024];
        snprintf(tmp, sizeof tmp, "not used by the model: %s", note);
        snprintf(note, note_size, "%s", tmp);
    }
    check_offsets(&s, name, note, note_size);
    *out = s;
    return OFM_OK;
}

int ofm_subject_load(const char *path, size_t max_bytes, ofm_subject_parser parse,
                     ofm_settings *s, char *note, size_t note_size, ofm_error *err)
{
    char *buf;
    size_t n;
    if (note && note_size)
        note[0] = '\0';
    int rc = ofm_input_read(path, max_bytes, "subject", &buf, &n, err);
    if (rc)
        return rc;
    rc = parse(buf, n, path, s, note, note_size, err);
    free(buf);
    return rc;
}

int ofm_settings_load_mp(const char *path, ofm_settings *s, char *note,
                         size_t note_size, ofm_error *err)
{
    return ofm_subject_load(path, MP_MAX_BYTES, ofm_settings_parse_mp, s, note, note_size,
                            err);
}
