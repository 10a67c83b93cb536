/*
 * cli_c3d.c — `ofm c3d`: inspect, export or copy a C3D file.
 *
 *   ofm c3d info FILE [--json]
 *   ofm c3d export FILE -o OUT.csv      (OUT "-" = standard output)
 *   ofm c3d copy IN OUT
 */
#include "cli/cli.h"
#include "cli/cli_opt.h"
#include "cli/cli_common.h"
#include "util/outfile.h"

#include "ofm/c3d.h"
#include "ofm/error.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const usage_text =
    "usage: ofm c3d info FILE [--json]\n"
    "       ofm c3d export FILE -o OUT.csv\n"
    "       ofm c3d copy IN OUT\n"
    "\n"
    "info    points, frames, rates, analog channels, processor, data format,\n"
    "        labels, events and parameter groups; --json for a JSON object\n"
    "export  wide CSV: frame, then <label>_X,<label>_Y,<label>_Z per point in\n"
    "        file order; invalid samples are empty cells (-o - = stdout)\n"
    "copy    read IN and write it back as an Intel float C3D file OUT\n";

static int usage_err(const char *fmt, const char *arg)
{
    fprintf(stderr, "ofm c3d: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (ofm c3d --help)\n");
    return OFM_EUSAGE;
}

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

/* ---- info ----------------------------------------------------------------- */

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p < 0x20 || *p >= 0x7f)
            fprintf(f, "\\u%04x", *p);   /* bytes read as Latin-1 */
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

static void json_num(FILE *f, double v)
{
    if (v != v || v > 1e308 || v < -1e308)
        fputs("null", f);
    else
        fprintf(f, "%.9g", v);
}

/* Trial events of the EVENT group (Nexus: Foot Strike, Foot Off, ...):
 * count, and event i's context, label and time in seconds. */
static size_t group_events(const ofm_c3d *c)
{
    const ofm_c3d_param *t = ofm_c3d_find_param(c, "EVENT", "TIMES");
    return t && t->ndim >= 1 && t->dims[0] == 2 ? t->count / 2 : 0;
}

static void group_event(const ofm_c3d *c, size_t i, char ctx[64],
                        char label[64], double *secs)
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

static void info_json(const ofm_c3d *c, const char *path)
{
    FILE *f = stdout;
    fputs("{\"file\": ", f);
    json_str(f, path);
    fprintf(f, ", \"processor\": \"%s\", \"data_format\": \"%s\", \"point_scale\": ",
            proc_name(c->processor), c->is_float ? "float" : "integer");
    json_num(f, c->point_scale);
    char units[64];
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    fputs(", \"units\": ", f);
    json_str(f, units);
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
        json_str(f, c->point_labels[i]);
    }
    fputs("], \"analog_labels\": [", f);
    for (size_t i = 0; i < c->nanalog; i++) {
        if (i)
            fputs(", ", f);
        json_str(f, c->analog_labels[i]);
    }
    fputs("], \"events\": [", f);
    for (size_t i = 0; i < c->nevents; i++) {
        fputs(i ? ", {\"label\": " : "{\"label\": ", f);
        json_str(f, c->events[i].label);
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
        json_str(f, ctx);
        fputs(", \"label\": ", f);
        json_str(f, label);
        fputs(", \"time\": ", f);
        json_num(f, secs);
        fputc('}', f);
    }
    fputs("], \"groups\": {", f);
    for (size_t g = 0; g < c->ngroups; g++) {
        if (g)
            fputs(", ", f);
        json_str(f, c->groups[g].name);
        fputs(": [", f);
        for (size_t k = 0; k < c->groups[g].nparams; k++) {
            if (k)
                fputs(", ", f);
            json_str(f, c->groups[g].params[k].name);
        }
        fputc(']', f);
    }
    fputs("}, \"warning\": ", f);
    json_str(f, ofm_c3d_warning(c));
    fputs("}\n", f);
}

static void info_text(const ofm_c3d *c, const char *path)
{
    printf("file:           %s\n", path);
    printf("processor:      %s\n", proc_name(c->processor));
    printf("data format:    %s (POINT:SCALE %g)\n", c->is_float ? "float" : "integer",
           (double)c->point_scale);
    char units[64];
    if (ofm_c3d_param_string(c, "POINT", "UNITS", 0, units, sizeof units) != 0)
        units[0] = '\0';
    printf("points:         %zu%s%s\n", c->npoints, units[0] ? ", units " : "", units);
    printf("frames:         %zu (first %ld, last %ld)\n", c->nframes, c->first_frame,
           c->first_frame + (long)c->nframes - 1);
    printf("point rate:     %g Hz\n", c->point_rate);
    printf("valid samples:  %zu of %zu\n", valid_samples(c), c->npoints * c->nframes);
    printf("analog:         %zu channels, %zu samples per frame, %g Hz\n", c->nanalog,
           c->analog_per_frame, c->analog_rate);
    printf("header events:  %zu\n", c->nevents);
    for (size_t i = 0; i < c->nevents; i++)
        printf("  %-4s %g s\n", c->events[i].label, (double)c->events[i].time);
    size_t nev = group_events(c);
    printf("trial events:   %zu (EVENT group)\n", nev);
    for (size_t i = 0; i < nev; i++) {
        char ctx[64], label[64];
        double secs;
        group_event(c, i, ctx, label, &secs);
        printf("  %s %s %g s\n", ctx, label, secs);
    }
    printf("labels:        ");
    for (size_t i = 0; i < c->npoints; i++)
        printf(" %s", c->point_labels[i][0] ? c->point_labels[i] : "\"\"");
    printf("\n");
    if (c->nanalog) {
        printf("analog labels: ");
        for (size_t i = 0; i < c->nanalog; i++)
            printf(" %s", c->analog_labels[i][0] ? c->analog_labels[i] : "\"\"");
        printf("\n");
    }
    printf("groups:         %zu\n", c->ngroups);
    for (size_t g = 0; g < c->ngroups; g++) {
        printf("  %s:", c->groups[g].name);
        for (size_t k = 0; k < c->groups[g].nparams; k++)
            printf(" %s", c->groups[g].params[k].name);
        printf("\n");
    }
    if (ofm_c3d_warning(c)[0])
        printf("warning:        %s\n", ofm_c3d_warning(c));
}

/* Read path; a warning (file read only in part) goes to stderr unless the
 * caller reports it itself (info). */
static int load(const char *path, ofm_c3d **c, int warn)
{
    ofm_error err;
    int rc = ofm_c3d_read(path, c, &err);
    if (rc)
        return cli_fail("c3d", rc, "%s", err.msg);
    if (warn && ofm_c3d_warning(*c)[0])   /* read, but not all of it */
        fprintf(stderr, "ofm c3d: warning: %s\n", ofm_c3d_warning(*c));
    return 0;
}

/* info, export and copy share one option table and one parse. */
enum { X_JSON = 1, X_OUTPUT };

typedef struct sub_args {
    const char *name;         /* "info", "export", "copy" */
    const char *operand[2];   /* FILE, or IN OUT */
    size_t noperands, max_operands;
    const char *out;          /* export -o */
    int json;                 /* info --json */
} sub_args;

static void sub_usage(FILE *f)
{
    fputs(usage_text, f);
}

static int sub_option(void *ctx, int id, const char *name, const char *v)
{
    sub_args *a = ctx;
    (void)name;
    if (id == X_JSON)
        a->json = 1;
    else if (id == X_OUTPUT)
        a->out = v;
    return 0;
}

static int sub_operand(void *ctx, const char *arg)
{
    sub_args *a = ctx;
    if (a->noperands >= a->max_operands)
        return usage_err("unexpected argument '%s'", arg);
    a->operand[a->noperands++] = arg;
    return 0;
}

/* -1 to go on, else the exit status (0 after --help). */
static int sub_parse(sub_args *a, const char *name, size_t max_operands, int argc,
                     char **argv)
{
    static const cli_opt info_opts[] = {{"json", 0, CLI_FLAG, X_JSON}};
    static const cli_opt export_opts[] = {{"output", 'o', CLI_VALUE, X_OUTPUT}};
    memset(a, 0, sizeof *a);
    a->name = name;
    a->max_operands = max_operands;
    cli_cmd c = {"c3d", NULL, 0, NULL, sub_usage, sub_option, sub_operand, a, {0}, 0};
    if (strcmp(name, "info") == 0)
        c.opts = info_opts, c.nopts = 1;
    else if (strcmp(name, "export") == 0)
        c.opts = export_opts, c.nopts = 1;
    return cli_parse(&c, argc, argv);
}

static int cmd_info(int argc, char **argv)
{
    sub_args sa;
    int prc = sub_parse(&sa, "info", 1, argc, argv);
    if (prc >= 0)
        return prc;
    const char *path = sa.operand[0];
    int json = sa.json;
    if (!path)
        return usage_err("%s", "info needs a FILE");
    ofm_c3d *c;
    int rc = load(path, &c, 0);
    if (rc)
        return rc;
    if (json)
        info_json(c, path);
    else
        info_text(c, path);
    ofm_c3d_free(c);
    return fflush(stdout) == 0 ? 0 : OFM_EIO;
}

/* ---- export ------------------------------------------------------------------ */

/* Column base names: labels made unique; "" becomes POINT<n>. */
static char **column_names(const ofm_c3d *c)
{
    char **n = calloc(c->npoints ? c->npoints : 1, sizeof *n);
    if (!n)
        return NULL;
    for (size_t p = 0; p < c->npoints; p++) {
        const char *base = c->point_labels[p];
        char tmp[64];
        if (!base[0]) {
            snprintf(tmp, sizeof tmp, "POINT%zu", p + 1);
            base = tmp;
        }
        size_t bl = strlen(base);
        char *s = malloc(bl + 24);
        if (!s)
            goto fail;
        memcpy(s, base, bl + 1);
        for (unsigned k = 2;; k++) {
            int clash = 0;
            for (size_t q = 0; q < p && !clash; q++)
                clash = strcmp(n[q], s) == 0;
            if (!clash)
                break;
            snprintf(s + bl, 24, "_%u", k);
        }
        n[p] = s;
    }
    return n;
fail:
    for (size_t p = 0; p < c->npoints; p++)
        free(n[p]);
    free(n);
    return NULL;
}

static void csv_field(FILE *f, const char *s, const char *suffix)
{
    if (strpbrk(s, ",\"\n\r")) {
        fputc('"', f);
        for (const char *p = s; *p; p++) {
            if (*p == '"')
                fputc('"', f);
            fputc(*p, f);
        }
        fprintf(f, "%s\"", suffix);
    } else {
        fprintf(f, "%s%s", s, suffix);
    }
}

static int write_csv(const ofm_c3d *c, FILE *f)
{
    char **names = column_names(c);
    if (!names)
        return OFM_ENOMEM;
    static const char *const axis[3] = {"_X", "_Y", "_Z"};
    fputs("frame", f);
    for (size_t p = 0; p < c->npoints; p++)
        for (int k = 0; k < 3; k++) {
            fputc(',', f);
            csv_field(f, names[p], axis[k]);
        }
    fputc('\n', f);
    for (size_t fr = 0; fr < c->nframes; fr++) {
        fprintf(f, "%ld", c->first_frame + (long)fr);
        for (size_t p = 0; p < c->npoints; p++) {
            const float *s = ofm_c3d_sample(c, fr, p);
            if (s[3] < 0)
                fputs(",,,", f);
            else
                fprintf(f, ",%.9g,%.9g,%.9g", (double)s[0], (double)s[1], (double)s[2]);
        }
        fputc('\n', f);
    }
    for (size_t p = 0; p < c->npoints; p++)
        free(names[p]);
    free(names);
    return ferror(f) ? OFM_EIO : 0;
}

static int cmd_export(int argc, char **argv)
{
    sub_args sa;
    int prc = sub_parse(&sa, "export", 1, argc, argv);
    if (prc >= 0)
        return prc;
    const char *path = sa.operand[0], *out = sa.out;
    if (!path)
        return usage_err("%s", "export needs a FILE");
    if (!out)
        return usage_err("%s", "export needs -o OUT.csv (or -o - for standard output)");
    if (strcmp(out, "-") != 0) {
        const char *outs[] = {out}, *ins[] = {path};
        int bad = cli_check_outputs("c3d export", outs, 1, ins, 1);
        if (bad)
            return bad;
    }
    ofm_c3d *c;
    int rc = load(path, &c, 1);
    if (rc)
        return rc;
    if (strcmp(out, "-") == 0) {
        rc = write_csv(c, stdout);
        if (fflush(stdout) != 0)
            rc = OFM_EIO;
        ofm_c3d_free(c);
        return rc ? cli_fail("c3d", rc, "cannot write to standard output") : 0;
    }
    /* exclusive temporary file in the same folder, renamed into place (a
     * signal during the write removes it; util/outfile.h) */
    outfile of;
    ofm_error err;
    ofm_error_clear(&err);
    rc = outfile_open(&of, out, &err);
    if (rc == OFM_OK) {
        errno = 0;
        rc = write_csv(c, of.f);
        if (rc) {
            int e = errno ? errno : EIO; /* the failed write's reason */
            outfile_abort(&of);
            ofm_error_set(&err, rc, "%s: cannot write: %s", out, strerror(e));
        } else {
            rc = outfile_commit(&of, &err);
        }
    }
    ofm_c3d_free(c);
    if (rc)
        return cli_fail("c3d", rc, "%s", err.msg[0] ? err.msg : "cannot write CSV");
    return 0;
}

/* ---- copy ----------------------------------------------------------------------- */

static int cmd_copy(int argc, char **argv)
{
    sub_args sa;
    int prc = sub_parse(&sa, "copy", 2, argc, argv);
    if (prc >= 0)
        return prc;
    const char *in = sa.operand[0], *out = sa.operand[1];
    if (!in || !out)
        return usage_err("%s", "copy needs IN and OUT");
    const char *outs[] = {out}, *ins[] = {in};
    int bad = cli_check_outputs("c3d copy", outs, 1, ins, 1);
    if (bad)
        return bad;
    ofm_c3d *c;
    int rc = load(in, &c, 1);
    if (rc)
        return rc;
    ofm_error err;
    rc = ofm_c3d_write(c, out, &err);
    ofm_c3d_free(c);
    if (rc)
        return cli_fail("c3d", rc, "%s", err.msg);
    return 0;
}

int cmd_c3d(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage_text, stderr);
        return OFM_EUSAGE;
    }
    if (cli_is_help(argv[1]) || strcmp(argv[1], "help") == 0) {
        fputs(usage_text, stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        cli_print_version();
        return 0;
    }
    if (strcmp(argv[1], "info") == 0)
        return cmd_info(argc - 1, argv + 1);
    if (strcmp(argv[1], "export") == 0)
        return cmd_export(argc - 1, argv + 1);
    if (strcmp(argv[1], "copy") == 0)
        return cmd_copy(argc - 1, argv + 1);
    return usage_err("unknown sub-command '%s'", argv[1]);
}
