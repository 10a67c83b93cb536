/*
 * c3d_text.c — text views of an ofm_c3d: the summary of `ofm c3d info`
 * (text or JSON) and the wide CSV of `ofm c3d export`.
 *
 * Every string from the file (labels, names, units, event labels) goes
 * through src/util/text.h in text output and is \u-escaped in JSON, so a
 * label cannot drive the terminal. Work is linear in the number of labels:
 * CSV column names are made unique with a hash table, not by comparing
 * every pair. Memory: the column names only (freed before returning).
 */
#include "c3d/c3d_priv.h"
#include "util/csv.h"
#include "util/fmt.h"
#include "util/text.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *proc_name(ofm_c3d_processor p)
{
    switch (p) {
    case OFM_C3D_INTEL:
        return "Intel";
    case OFM_C3D_DEC:
        return "DEC";
    case OFM_C3D_MIPS:
        return "MIPS";
    }
    return "unknown";
}

static size_t valid_samples(const ofm_c3d *c)
{
    size_t n = 0, total = c->npoints * c->nframes;
    for (size_t i = 0; i < total; i++)
        n += c->points[4 * i + 3] >= 0;
    return n;
}

/* Trial events of the EVENT group (Nexus: Foot Strike, Foot Off, ...):
 * count, and event i's context, label and time in seconds. */
static size_t group_events(const ofm_c3d *c)
{
    const ofm_c3d_param *t = ofm_c3d_find_param(c, "EVENT", "TIMES");
    return t && t->ndim >= 1 && t->dims[0] == 2 ? t->count / 2 : 0;
}

static void group_event(const ofm_c3d *c, size_t i, char ctx[64], char label[64],
                        double *secs)
{
    double m = 0, s = 0;
    if (ofm_c3d_param_string(c, "EVENT", "CONTEXTS", i, ctx, 64))
        ctx[0] = '\0';
    if (ofm_c3d_param_string(c, "EVENT", "LABELS", i, label, 64))
        label[0] = '\0';
    ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i, &m);
    ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i + 1, &s);
    *secs = m * 60.0 + s; /* stored as (minutes, seconds) */
}

/* ---- JSON --------------------------------------------------------------- */


static void json_num(FILE *f, double v)
{
    if (v != v || v > 1e308 || v < -1e308)
        fputs("null", f);
    else
        fprintf(f, "%.9g", v);
}

static void info_json(const ofm_c3d *c, const char *path, FILE *f)
{
    fputs("{\"file\": ", f);
    ofm_json_string(f, path);
    fprintf(f, ", \"processor\": \"%s\", \"data_format\": \"%s\", \"point_scale\": ",
            proc_name(c->processor), c->is_float ? "float" : "integer");
    json_num(f, c->point_scale);
    char units[64];
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    fputs(", \"units\": ", f);
    ofm_json_string(f, units);
    fprintf(f, ", \"points\": %zu, \"frames\": %zu, \"first_frame\": %ld, \"point_rate\": ",
            c->npoints, c->nframes, c->first_frame);
    json_num(f, c->point_rate);
    fprintf(f, ", \"valid_samples\": %zu, \"analog_channels\": %zu, \"analog_per_frame\": %zu, "
               "\"analog_rate\": ",
            valid_samples(c), c->nanalog, c->analog_per_frame);
    json_num(f, c->analog_rate);
    fputs(", \"labels\": [", f);
    for (size_t i = 0; i < c->npoints; i++) {
        if (i)
            fputs(", ", f);
        ofm_json_string(f, c->point_labels[i]);
    }
    fputs("], \"analog_labels\": [", f);
    for (size_t i = 0; i < c->nanalog; i++) {
        if (i)
            fputs(", ", f);
        ofm_json_string(f, c->analog_labels[i]);
    }
    fputs("], \"events\": [", f);
    for (size_t i = 0; i < c->nevents; i++) {
        fputs(i ? ", {\"label\": " : "{\"label\": ", f);
        ofm_json_string(f, c->events[i].label);
        fputs(", \"time\": ", f);
        json_num(f, c->events[i].time);
        fprintf(f, ", \"display\": %d}", c->events[i].display);
    }
    fputs("], \"trial_events\": [", f);
    size_t nev = group_events(c);
    for (size_t i = 0; i < nev; i++) {
        char ctx[64], label[64];
        double secs;
        group_event(c, i, ctx, label, &secs);
        fputs(i ? ", {\"context\": " : "{\"context\": ", f);
        ofm_json_string(f, ctx);
        fputs(", \"label\": ", f);
        ofm_json_string(f, label);
        fputs(", \"time\": ", f);
        json_num(f, secs);
        fputc('}', f);
    }
    fputs("], \"groups\": {", f);
    for (size_t g = 0; g < c->ngroups; g++) {
        if (g)
            fputs(", ", f);
        ofm_json_string(f, c->groups[g].name);
        fputs(": [", f);
        for (size_t k = 0; k < c->groups[g].nparams; k++) {
            if (k)
                fputs(", ", f);
            ofm_json_string(f, c->groups[g].params[k].name);
        }
        fputc(']', f);
    }
    fputs("}, \"warning\": ", f);
    ofm_json_string(f, ofm_c3d_warning(c));
    fputs("}\n", f);
}

/* ---- text ----------------------------------------------------------------- */

/* " " + s escaped, or "" in quotes when s is empty */
static void text_item(FILE *f, const char *s)
{
    fputc(' ', f);
    ofm_text_fputs(s[0] ? s : "\"\"", f);
}

static void info_text(const ofm_c3d *c, const char *path, FILE *f)
{
    fputs("file:           ", f);
    ofm_text_fputs(path, f);
    fprintf(f, "\nprocessor:      %s\n", proc_name(c->processor));
    fprintf(f, "data format:    %s (POINT:SCALE %g)\n", c->is_float ? "float" : "integer",
            (double)c->point_scale);
    char units[64];
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    fprintf(f, "points:         %zu%s", c->npoints, units[0] ? ", units " : "");
    ofm_text_fputs(units, f);
    fprintf(f, "\nframes:         %zu (first %ld, last %ld)\n", c->nframes, c->first_frame,
            c->first_frame + (long)c->nframes - 1);
    fprintf(f, "point rate:     %g Hz\n", c->point_rate);
    fprintf(f, "valid samples:  %zu of %zu\n", valid_samples(c), c->npoints * c->nframes);
    fprintf(f, "analog:         %zu channels, %zu samples per frame, %g Hz\n", c->nanalog,
            c->analog_per_frame, c->analog_rate);
    fprintf(f, "header events:  %zu\n", c->nevents);
    for (size_t i = 0; i < c->nevents; i++) {
        char label[32];
        ofm_text_escape(label, sizeof label, c->events[i].label);
        fprintf(f, "  %-4s %g s\n", label, (double)c->events[i].time);
    }
    size_t nev = group_events(c);
    fprintf(f, "trial events:   %zu (EVENT group)\n", nev);
    for (size_t i = 0; i < nev; i++) {
        char ctx[64], label[64];
        double secs;
        group_event(c, i, ctx, label, &secs);
        fputs(" ", f);
        text_item(f, ctx);
        text_item(f, label);
        fprintf(f, " %g s\n", secs);
    }
    fputs("labels:        ", f);
    for (size_t i = 0; i < c->npoints; i++)
        text_item(f, c->point_labels[i]);
    fputc('\n', f);
    if (c->nanalog) {
        fputs("analog labels: ", f);
        for (size_t i = 0; i < c->nanalog; i++)
            text_item(f, c->analog_labels[i]);
        fputc('\n', f);
    }
    fprintf(f, "groups:         %zu\n", c->ngroups);
    for (size_t g = 0; g < c->ngroups; g++) {
        fputs("  ", f);
        ofm_text_fputs(c->groups[g].name, f);
        fputc(':', f);
        for (size_t k = 0; k < c->groups[g].nparams; k++) {
            fputc(' ', f);
            ofm_text_fputs(c->groups[g].params[k].name, f);
        }
        fputc('\n', f);
    }
    if (ofm_c3d_warning(c)[0]) {
        fputs("warning:        ", f);
        ofm_text_fputs(ofm_c3d_warning(c), f);
        fputc('\n', f);
    }
}

int ofm_c3d_describe(const ofm_c3d *c, const char *name, int json, FILE *f)
{
    if (json)
        info_json(c, name ? name : "", f);
    else
        info_text(c, name ? name : "", f);
    return ferror(f) ? OFM_EIO : OFM_OK;
}

/* ---- CSV -------------------------------------------------------------------- */

/* A set of strings with, per string used as a base name, the next suffix
 * to try: open addressing, FNV-1a, at most half full. */
typedef struct name_slot {
    char *key;        /* owned */
    unsigned next;    /* next suffix to try for this base (0 = 2) */
} name_slot;

typedef struct name_set {
    name_slot *slot;
    size_t cap, n;
} name_set;

static size_t name_hash(const char *s)
{
    size_t h = (size_t)1469598103934665603ULL;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++)
        h = (h ^ *p) * (size_t)1099511628211ULL;
    return h;
}

static name_slot *set_find(const name_set *t, const char *s)
{
    size_t i = name_hash(s) & (t->cap - 1);
    while (t->slot[i].key && strcmp(t->slot[i].key, s) != 0)
        i = (i + 1) & (t->cap - 1);
    return &t->slot[i];
}

/* Add s (taken over); the set has room (cap >= 2 * count of all adds). */
static name_slot *set_add(name_set *t, char *s)
{
    name_slot *sl = set_find(t, s);
    sl->key = s;
    sl->next = 0;
    t->n++;
    return sl;
}

static void set_free(name_set *t)
{
    for (size_t i = 0; i < t->cap; i++)
        free(t->slot[i].key);
    free(t->slot);
}

/* Column base names: labels escaped (as in text output) and made unique
 * with _2, _3, ... in file order; "" becomes POINT<n>. names[p] point into
 * the set (valid until set_free). */
static int column_names(const ofm_c3d *c, name_set *t, const char **names)
{
    t->cap = 16;
    while (t->cap < 2 * c->npoints + 2)
        t->cap *= 2;
    t->n = 0;
    t->slot = calloc(t->cap, sizeof *t->slot);
    if (!t->slot)
        return OFM_ENOMEM;
    for (size_t p = 0; p < c->npoints; p++) {
        const char *label = c->point_labels[p];
        char tmp[32];
        if (!label[0]) {
            snprintf(tmp, sizeof tmp, "POINT%zu", p + 1);
            label = tmp;
        }
        size_t bl = ofm_text_escape(NULL, 0, label);
        char *s = malloc(bl + 25);
        if (!s)
            return OFM_ENOMEM;
        ofm_text_escape(s, bl + 1, label);
        /* a label a spreadsheet would run ("=1+2", "@SUM(..)") gets its
         * quote here, before the names are made unique (util/csv.h) */
        if (ofm_csv_is_formula(s)) {
            memmove(s + 1, s, bl + 1);
            s[0] = '\'';
            bl++;
        }
        name_slot *base = set_find(t, s);
        if (!base->key) {
            names[p] = set_add(t, s)->key;
            continue;
        }
        /* taken: base_k for the first k from where this base left off
         * that no column has (each name is skipped at most once) */
        for (unsigned k = base->next ? base->next : 2;; k++) {
            snprintf(s + bl, 24, "_%u", k);
            if (!set_find(t, s)->key) {
                base->next = k + 1;
                break;
            }
        }
        names[p] = set_add(t, s)->key;
    }
    return OFM_OK;
}

/* Column name s + suffix as one CSV cell (util/csv.h). */
static void csv_field(FILE *f, const char *s, const char *suffix)
{
    char buf[512];
    size_t n = strlen(s);
    char *cell = n + 8 <= sizeof buf ? buf : malloc(n + 8);
    if (!cell) {
        ofm_csv_cell(f, s); /* out of memory: the name without its axis */
        return;
    }
    snprintf(cell, n + 8, "%s%s", s, suffix);
    ofm_csv_cell(f, cell);
    if (cell != buf)
        free(cell);
}

int ofm_c3d_write_csv(const ofm_c3d *c, FILE *f)
{
    name_set t = {0};
    const char **names = malloc((c->npoints ? c->npoints : 1) * sizeof *names);
    int rc = names ? column_names(c, &t, names) : OFM_ENOMEM;
    if (rc) {
        if (t.slot)
            set_free(&t);
        free(names);
        return rc;
    }
    static const char *const axis[3] = {"_X", "_Y", "_Z"};
    fputs("frame", f);
    for (size_t p = 0; p < c->npoints; p++)
        for (int k = 0; k < 3; k++) {
            fputc(',', f);
            csv_field(f, names[p], axis[k]);
        }
    fputc('\n', f);
    set_free(&t);
    free(names);
    for (size_t fr = 0; fr < c->nframes && !ferror(f); fr++) {
        fprintf(f, "%ld", c->first_frame + (long)fr);
        for (size_t p = 0; p < c->npoints; p++) {
            const float *s = ofm_c3d_sample(c, fr, p);
            if (!ofm_c3d_sample_valid(s)) {
                fputs(",,,", f);
                continue;
            }
            char num[3 * (OFM_FMT_G_SIZE + 1) + 1];
            size_t len = 0;
            for (int k = 0; k < 3; k++) { /* what %.9g writes (util/fmt.h) */
                num[len++] = ',';
                len += ofm_fmt_g(num + len, (double)s[k], 9);
            }
            fwrite(num, 1, len, f);
        }
        fputc('\n', f);
    }
    return ferror(f) ? OFM_EIO : OFM_OK;
}
