/*
 * subject_vsk.c — Vicon's XML subject file (.vsk, as Nexus writes it):
 * the subject values are the <StaticParameter NAME="..." VALUE="..."/>
 * elements, named as the PROCESSING group names them once a Left / Right
 * prefix becomes L / R (LeftLegLength -> LLegLength). Everything else of
 * the file (the skeleton, markers, the labelling <Parameter>s, PRIOR and
 * EXPRESSION attributes) is not a subject value and is skipped.
 *
 * Units: Nexus stores angles (torsion, rotations, AnkleAbAdd, the static
 * offsets) in radians; a StaticParameter with no VALUE was not entered and
 * reads as 0 where 0 is a value (AsisTrocanterDistance and InterAsisDistance
 * 0 = derive; the angles, SoleDelta), and as not given where no subject has
 * 0 (the lengths, widths and MarkerDiameter). In a Plug-in Gait template
 * (MODEL="PlugInGait ...") MarkerDiameter is Plug-in Gait's diameter too.
 *
 * Owns nothing: values are set in the caller's ofm_settings; the file is
 * read whole into a buffer freed before returning. A tiny XML scanner:
 * tags, attributes in single or double quotes, the five predefined
 * entities and numeric ones, comments, <? ?> and <! > declarations.
 */
#include "ofm/settings.h"

#include "c3d/c3d_file.h"
#include "subject/subject_priv.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define VSK_MAX_BYTES (16u << 20)

typedef struct scan {
    const char *t;
    size_t n, i;
    int line;
    const char *name; /* the file, for messages */
} scan;

static int at(const scan *s, const char *lit)
{
    size_t k = strlen(lit);
    return s->i + k <= s->n && memcmp(s->t + s->i, lit, k) == 0;
}

static void step(scan *s, size_t k)
{
    for (; k && s->i < s->n; k--, s->i++)
        if (s->t[s->i] == '\n')
            s->line++;
}

/* Skip to just past lit; -1 when the file ends first. */
static int skip_past(scan *s, const char *lit)
{
    while (s->i < s->n && !at(s, lit))
        step(s, 1);
    if (s->i >= s->n)
        return -1;
    step(s, strlen(lit));
    return 0;
}

/* An attribute value with its entities decoded into out (size bytes). */
static int decode(const scan *s, const char *v, size_t len, char *out, size_t size,
                  int line, ofm_error *err)
{
    size_t o = 0;
    for (size_t k = 0; k < len; k++) {
        char c = v[k];
        if (c == '&') {
            const char *semi = memchr(v + k, ';', len - k);
            if (!semi || semi - (v + k) > 10)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: '&' without ';' in an "
                                     "attribute", s->name, line);
            size_t el = (size_t)(semi - (v + k)) + 1;
            static const struct {
                const char *e;
                char c;
            } ents[] = {{"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'},
                        {"&quot;", '"'}, {"&apos;", '\''}};
            int found = 0;
            for (size_t e = 0; e < sizeof ents / sizeof ents[0]; e++)
                if (el == strlen(ents[e].e) && memcmp(v + k, ents[e].e, el) == 0) {
                    c = ents[e].c;
                    found = 1;
                }
            if (!found && el > 3 && v[k + 1] == '#') {
                long code = v[k + 2] == 'x' ? strtol(v + k + 3, NULL, 16)
                                            : strtol(v + k + 2, NULL, 10);
                c = code > 0 && code < 128 ? (char)code : '?';
                found = 1;
            }
            if (!found)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: unknown entity '%.*s'",
                                     s->name, line, (int)el, v + k);
            k += el - 1;
        }
        if (o + 1 >= size)
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: attribute value too long",
                                 s->name, line);
        out[o++] = c;
    }
    out[o] = '\0';
    return OFM_OK;
}

typedef struct tag {
    char name[64];
    char pname[96];   /* NAME="..." */
    char value[128];  /* VALUE="..." */
    char model[96];   /* MODEL="..." (of <KinematicModel>) */
    int has_name, has_value;
    int line;
} tag;

/* One tag from s->i (just past '<'), attributes NAME and VALUE kept. */
static int read_tag(scan *s, tag *tg, ofm_error *err)
{
    memset(tg, 0, sizeof *tg);
    tg->line = s->line;
    size_t k = 0;
    while (s->i < s->n && (isalnum((unsigned char)s->t[s->i]) || s->t[s->i] == '_' ||
                           s->t[s->i] == ':' || s->t[s->i] == '-' || s->t[s->i] == '.')) {
        if (k + 1 < sizeof tg->name)
            tg->name[k++] = s->t[s->i];
        step(s, 1);
    }
    tg->name[k] = '\0';
    if (!k)
        return ofm_error_set(err, OFM_EFORMAT, "%s:%d: expected a tag name after '<'",
                             s->name, s->line);
    for (;;) {
        while (s->i < s->n && isspace((unsigned char)s->t[s->i]))
            step(s, 1);
        if (s->i >= s->n)
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: tag <%s> not closed", s->name,
                                 tg->line, tg->name);
        if (at(s, "/>")) {
            step(s, 2);
            return OFM_OK;
        }
        if (s->t[s->i] == '>') {
            step(s, 1);
            return OFM_OK;
        }
        size_t a0 = s->i;
        while (s->i < s->n && !isspace((unsigned char)s->t[s->i]) && s->t[s->i] != '=' &&
               s->t[s->i] != '>' && s->t[s->i] != '/')
            step(s, 1);
        size_t alen = s->i - a0;
        while (s->i < s->n && isspace((unsigned char)s->t[s->i]))
            step(s, 1);
        if (!alen || s->i >= s->n || s->t[s->i] != '=')
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: <%s>: expected NAME=\"value\"",
                                 s->name, s->line, tg->name);
        step(s, 1);
        while (s->i < s->n && isspace((unsigned char)s->t[s->i]))
            step(s, 1);
        if (s->i >= s->n || (s->t[s->i] != '"' && s->t[s->i] != '\''))
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: <%s>: attribute value not "
                                 "quoted", s->name, s->line, tg->name);
        char q = s->t[s->i];
        int vline = s->line;
        step(s, 1);
        size_t v0 = s->i;
        while (s->i < s->n && s->t[s->i] != q)
            step(s, 1);
        if (s->i >= s->n)
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: <%s>: attribute value not "
                                 "closed", s->name, vline, tg->name);
        size_t vlen = s->i - v0;
        step(s, 1);
        const char *an = s->t + a0;
        if (alen == 4 && memcmp(an, "NAME", 4) == 0) {
            int rc = decode(s, s->t + v0, vlen, tg->pname, sizeof tg->pname, vline, err);
            if (rc)
                return rc;
            tg->has_name = 1;
        } else if (alen == 5 && memcmp(an, "MODEL", 5) == 0) {
            int rc = decode(s, s->t + v0, vlen, tg->model, sizeof tg->model, vline, err);
            if (rc)
                return rc;
        } else if (alen == 5 && memcmp(an, "VALUE", 5) == 0) {
            int rc = decode(s, s->t + v0, vlen, tg->value, sizeof tg->value, vline, err);
            if (rc)
                return rc;
            tg->has_value = 1;
        }
    }
}

static void note_add(char *note, size_t size, const char *word)
{
    if (!note || !size)
        return;
    size_t n = strlen(note);
    if (n + 2 >= size)
        return;
    snprintf(note + n, size - n, "%s%s", n ? ", " : "", word);
}

/* A Plug-in Gait template ("PlugInGait", "PlugInGait FullBody Ai",
 * "Plug-in Gait ..."): the letters of "plugingait" in a row, case and
 * blanks and hyphens aside. */
static int is_pig_model(const char *model)
{
    char k[96];
    size_t n = 0;
    for (const char *c = model; *c && n + 1 < sizeof k; c++)
        if (isalnum((unsigned char)*c))
            k[n++] = (char)tolower((unsigned char)*c);
    k[n] = '\0';
    return strstr(k, "plugingait") != NULL;
}

/* Vicon's vsk name as a PROCESSING name: Left/Right -> L/R. */
static void processing_name(const char *vsk, char *out, size_t size)
{
    if (strncmp(vsk, "Left", 4) == 0 && vsk[4])
        snprintf(out, size, "L%.80s", vsk + 4);
    else if (strncmp(vsk, "Right", 5) == 0 && vsk[5])
        snprintf(out, size, "R%.80s", vsk + 5);
    else
        snprintf(out, size, "%.90s", vsk);
}

int ofm_settings_parse_vsk(const char *text, size_t len, const char *name,
                           ofm_settings *out, char *note, size_t note_size,
                           ofm_error *err)
{
    ofm_settings s = *out; /* unchanged on error */
    scan sc = {text, len, 0, 1, name};
    int any_model = 0, nvalues = 0, pig_model = 0;
    char unentered[512] = ""; /* the values without VALUE left unset */
    int seen[128] = {0};     /* per settings index: the line that gave it */
    double seen_v[128];      /* and its value */
    if (note && note_size)
        note[0] = '\0';
    if (memchr(text, '\0', len))
        return ofm_error_set(err, OFM_EFORMAT, "%s: NUL byte: not a text file", name);
    while (sc.i < sc.n) {
        if (sc.t[sc.i] != '<') {
            step(&sc, 1);
            continue;
        }
        int line = sc.line;
        if (at(&sc, "<!--")) {
            if (skip_past(&sc, "-->") != 0)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: comment '<!--' not "
                                     "closed", name, line);
            continue;
        }
        if (at(&sc, "<?") || at(&sc, "<!")) {
            if (skip_past(&sc, ">") != 0)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: '<' not closed", name,
                                     line);
            continue;
        }
        if (at(&sc, "</")) {
            if (skip_past(&sc, ">") != 0)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: '</' not closed", name,
                                     line);
            continue;
        }
        step(&sc, 1);
        tag tg;
        int rc = read_tag(&sc, &tg, err);
        if (rc)
            return rc;
        if (strcmp(tg.name, "KinematicModel") == 0) {
            any_model = 1;
            pig_model = is_pig_model(tg.model);
        }
        if (strcmp(tg.name, "StaticParameter") != 0)
            continue;
        if (!tg.has_name || !tg.pname[0])
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: <StaticParameter> without "
                                 "NAME", name, tg.line);
        char pn[96];
        processing_name(tg.pname, pn, sizeof pn);
        ofm_settings probe;
        ofm_settings_init(&probe);
        if (ofm_settings_set(&probe, pn, "", NULL) != 0) {
            note_add(note, note_size, tg.pname); /* not a value we use */
            continue;
        }
        /* no VALUE: not entered. As Nexus' PROCESSING then holds, 0 where
         * 0 is a value (the distances: derive; the angles and SoleDelta:
         * none); where no subject has 0 (a length, a width, the marker
         * diameter) the value is not given, so that the trial's PROCESSING
         * or the rule's default gives it, or its absence is the error
         * ("LLegLength is missing"), not "0, not a length" */
        const char *val = tg.has_value && tg.value[0] ? tg.value : "0";
        double v;
        const char *what = NULL;
        if (!(tg.has_value && tg.value[0]) && ofm_subject_impossible(pn, val, &v, &what)) {
            note_add(unentered, sizeof unentered, tg.pname);
            continue;
        }
        ofm_error e2;
        if (ofm_settings_set(&s, pn, val, &e2) != 0)
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: %s (NAME=\"%s\")", name,
                                 tg.line, e2.msg, tg.pname);
        (void)ofm_settings_set_angle_unit(&s, pn, 0); /* Nexus: radians */
        /* a Plug-in Gait subject's MarkerDiameter is Plug-in Gait's too
         * (Nexus 1.x kept it there and wrote it to PROCESSING, where PiG's
         * rule reads it): a raw static has no PROCESSING to give it */
        if (pig_model && strcmp(pn, "MarkerDiameter") == 0 &&
            ofm_settings_set(&s, "PiGMarkerDiameter", val, &e2) != 0)
            return ofm_error_set(err, OFM_EFORMAT, "%s:%d: %s (NAME=\"%s\")", name,
                                 tg.line, e2.msg, tg.pname);
        /* an impossible value names its line, not the trial it fails on */
        const char *bad = ofm_subject_impossible(pn, val, &v, &what);
        if (!bad && pig_model && strcmp(pn, "MarkerDiameter") == 0)
            bad = ofm_subject_impossible("PiGMarkerDiameter", val, &v, &what);
        if (bad)
            return ofm_error_set(err, OFM_EMODEL, "%s:%d: %s is %g, not %s (NAME=\"%s\")",
                                 name, tg.line, bad, v, what, tg.pname);
        /* one value twice (LeftLegLength, or LLegLength beside it): the
         * same value is one value, another is a file that disagrees */
        long idx = ofm_settings_index(pn);
        if (idx >= 0 && idx < (long)(sizeof seen / sizeof seen[0]) &&
            ofm_settings_get(&s, pn, &v) == 0) {
            if (seen[idx] && seen_v[idx] != v)
                return ofm_error_set(err, OFM_EFORMAT, "%s:%d: %s is given twice with "
                                     "different values (NAME=\"%s\"; first on line %d)",
                                     name, tg.line, pn, tg.pname, seen[idx]);
            seen[idx] = tg.line;
            seen_v[idx] = v;
        }
        nvalues++;
    }
    if (!any_model)
        return ofm_error_set(err, OFM_EFORMAT, "%s: not a Vicon subject file (no "
                             "<KinematicModel> element)", name);
    if (note && note_size && (note[0] || unentered[0])) {
        char tmp[1024];
        snprintf(tmp, sizeof tmp, "%s%.500s%s%s%.400s", note[0] ? "not used by the model: " : "",
                 note, note[0] && unentered[0] ? "; " : "",
                 unentered[0] ? "not entered (no VALUE), left to the trial: " : "",
                 unentered);
        snprintf(note, note_size, "%s", tmp);
    }
    (void)nvalues;
    *out = s;
    return OFM_OK;
}

int ofm_settings_load_vsk(const char *path, ofm_settings *s, char *note,
                          size_t note_size, ofm_error *err)
{
    return ofm_subject_load(path, VSK_MAX_BYTES, ofm_settings_parse_vsk, s, note, note_size,
                            err);
}

/* The first character that is not a blank or a UTF-8 byte-order mark. */
static int first_char(const char *t, size_t n)
{
    size_t i = 0;
    if (n >= 3 && (unsigned char)t[0] == 0xEF && (unsigned char)t[1] == 0xBB &&
        (unsigned char)t[2] == 0xBF)
        i = 3;
    while (i < n && isspace((unsigned char)t[i]))
        i++;
    return i < n ? (unsigned char)t[i] : -1;
}

int ofm_settings_parse_subject(const char *text, size_t len, const char *name,
                               ofm_settings *s, char *note, size_t note_size,
                               ofm_error *err)
{
    if (first_char(text, len) == '<')
        return ofm_settings_parse_vsk(text, len, name, s, note, note_size, err);
    return ofm_settings_parse_mp(text, len, name, s, note, note_size, err);
}

int ofm_settings_load_subject(const char *path, ofm_settings *s, char *note,
                              size_t note_size, ofm_error *err)
{
    return ofm_subject_load(path, VSK_MAX_BYTES, ofm_settings_parse_subject, s, note, note_size,
                            err);
}
