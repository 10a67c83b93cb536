/*
 * cli_validate.c — `ofm validate DIR`: run v1.0 on every subject of an
 * openOFM Data_Validate-style folder and compare with Vicon's output.
 *
 * DIR holds one folder per subject with static.c3d, dynamic.c3d and
 * dynamic_processed.c3d (or DIR itself is such a folder). For each subject
 * we calibrate on static.c3d, process dynamic.c3d and compare every OFM
 * channel Vicon's dynamic_processed.c3d holds: RMSE (degrees) and NRMSE
 * (RMSE / range of Vicon's channel), see ofm/compare.h.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "report/figure.h"
#include "ofm/capi.h"
#include "ofm/compare.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "platform/platform.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Channels compared, in report order; the last three only when Vicon has
 * them. ArchHeightIndex is a scalar (one component). */
static const char *const channels[] = {"TIBA", "HFTBA", "FFTBA", "FFHFA",
                                       "HXFFA", "HFTFL", "FETBA",
                                       "ArchHeightIndex"};
enum { NCHANNELS = sizeof channels / sizeof channels[0], NCORE = 5,
       MAX_ROWS = NCHANNELS * 2 };

typedef struct row {
    char name[40];          /* "RHFTBA" */
    int scalar;             /* one component */
    int ours_missing;       /* Vicon has it, we did not compute it */
    ofm_diff d[3];
} row;

typedef struct subject {
    char name[256];
    char dir[4096];
    int rc;                 /* OFM_OK or the failure's code */
    char error[1100];
    size_t nframes;
    size_t nrows;
    row rows[MAX_ROWS];
    double mean_nrmse;      /* over all finite component NRMSEs */
    const row *worst;
    int worst_comp;
} subject;

static void validate_usage(FILE *f)
{
    fputs("usage: ofm validate DIR [options] [settings]\n"
          "\n"
          "Compare openofm v1.0 with Vicon's OFM over a folder of subjects.\n"
          "DIR holds one folder per subject, each with static.c3d,\n"
          "dynamic.c3d and Vicon's dynamic_processed.c3d (openOFM's\n"
          "Data_Validate layout), or is itself such a folder. For each subject\n"
          "the static trial is calibrated, the dynamic trial processed, and\n"
          "every OFM channel Vicon computed (TIBA, HFTBA, FFTBA, FFHFA, HXFFA,\n"
          "and HFTFL, FETBA, ArchHeightIndex when present; both sides) is\n"
          "compared: RMSE in degrees (index units for ArchHeightIndex) and\n"
          "NRMSE = RMSE / range of Vicon's channel, over the frames where both\n"
          "are valid.\n"
          "\n"
          "options:\n"
          "  --json            machine-readable report on stdout\n"
          "  --max-nrmse X     exit 1 when any channel component exceeds X\n"
          "                    (or a channel Vicon has was not computed)\n"
          "  --plot OUTDIR     one SVG per subject (Figure 4 style: ours solid,\n"
          "                    Vicon dashed, NRMSE in each panel title)\n"
          "  -h, --help        this help\n"
          "\n",
          f);
    cli_settings_usage(f);
    fputs("\nThe version is always 1.0 (Vicon's plug-in implements v1.0).\n"
          "exit status: 0 ok, 1 threshold exceeded, 2 usage, 3-6 a subject\n"
          "failed (see ofm --help).\n",
          f);
}

static int file_exists(const char *dir, const char *name)
{
    char p[4400];
    plat_stat st;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return plat_stat_path(p, &st) == 0 && st.kind == PLAT_REGULAR;
}

static int is_subject_dir(const char *dir)
{
    return file_exists(dir, "static.c3d") && file_exists(dir, "dynamic.c3d") &&
           file_exists(dir, "dynamic_processed.c3d");
}

static int cmp_subject(const void *a, const void *b)
{
    return strcmp(((const subject *)a)->name, ((const subject *)b)->name);
}

static const char *base_name(const char *p)
{
    size_t n = strlen(p);
    while (n > 1 && p[n - 1] == '/')
        n--;
    const char *s = p + n;
    while (s > p && s[-1] != '/')
        s--;
    return s;
}

/* Subject folders of root, sorted by name; *out malloc'd. */
static int find_subjects(const char *root, subject **out, size_t *n,
                         ofm_error *err)
{
    *out = NULL;
    *n = 0;
    if (is_subject_dir(root)) {
        subject *s = calloc(1, sizeof *s);
        if (!s)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        snprintf(s->name, sizeof s->name, "%.*s", (int)strcspn(base_name(root), "/"),
                 base_name(root));
        snprintf(s->dir, sizeof s->dir, "%s", root);
        *out = s;
        *n = 1;
        return OFM_OK;
    }
    plat_dir *d = plat_dir_open(root);
    if (!d)
        return ofm_error_set(err, OFM_EIO, "%s: %s", root, strerror(errno));
    size_t cap = 0;
    subject *list = NULL;
    const char *e;
    while ((e = plat_dir_next(d)) != NULL) {
        if (e[0] == '.')
            continue;
        char dir[4096];
        if (snprintf(dir, sizeof dir, "%s/%s", root, e) >= (int)sizeof dir)
            continue;
        if (!is_subject_dir(dir))
            continue;
        if (*n == cap) {
            size_t nc = cap ? cap * 2 : 8;
            subject *nl = realloc(list, nc * sizeof *nl);
            if (!nl) {
                free(list);
                plat_dir_close(d);
                return ofm_error_set(err, OFM_ENOMEM, "out of memory");
            }
            list = nl;
            cap = nc;
        }
        subject *s = &list[(*n)++];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "%s", e);
        snprintf(s->dir, sizeof s->dir, "%s", dir);
    }
    plat_dir_close(d);
    if (*n == 0) {
        free(list);
        return ofm_error_set(err, OFM_EIO,
                             "%s: no subject folder with static.c3d, "
                             "dynamic.c3d and dynamic_processed.c3d",
                             root);
    }
    qsort(list, *n, sizeof *list, cmp_subject);
    *out = list;
    return OFM_OK;
}

/* Component holding a scalar: Vicon stores it in Z, others may use X. */
static int scalar_component(const double *xyz, size_t n)
{
    for (size_t f = 0; f < n; f++)
        if (isfinite(xyz[f * 3 + 2]) && xyz[f * 3 + 2] != 0.0)
            return 2;
    return 0;
}

/* Scalar series moved to component 0 of a fresh nframes*3 array. */
static double *scalar_copy(const double *xyz, size_t n)
{
    int k = scalar_component(xyz, n);
    double *v = malloc((n ? n : 1) * 3 * sizeof *v);
    if (!v)
        return NULL;
    for (size_t f = 0; f < n; f++) {
        v[f * 3] = xyz[f * 3 + k];
        v[f * 3 + 1] = v[f * 3 + 2] = NAN;
    }
    return v;
}

typedef struct loaded {
    ofm_outputs *ours;
    ofm_c3d *vicon;
} loaded;

/* Calibrate + process one subject; on failure s->rc and s->error. */
static int run_subject(subject *s, const ofm_settings *over, loaded *L)
{
    char path[4400];
    ofm_error err;
    ofm_calib *cal = NULL;
    ofm_c3d *c = NULL;
    L->ours = NULL;
    L->vicon = NULL;

    snprintf(path, sizeof path, "%s/static.c3d", s->dir);
    int rc = ofm_run_static(path, over, &cal, &err);
    if (rc == OFM_OK) {
        snprintf(path, sizeof path, "%s/dynamic.c3d", s->dir);
        rc = ofm_c3d_read(path, &c, &err);
    }
    if (rc == OFM_OK) {
        ofm_settings dyn;
        cli_dynamic_settings(c, cal, over, &dyn);
        rc = ofm_run_dynamic_c3d(c, path, cal, &dyn, &L->ours, &err);
    }
    ofm_c3d_free(c);
    ofm_calib_free(cal);
    if (rc == OFM_OK) {
        snprintf(path, sizeof path, "%s/dynamic_processed.c3d", s->dir);
        rc = ofm_c3d_read(path, &L->vicon, &err);
    }
    if (rc != OFM_OK) {
        s->rc = rc;
        snprintf(s->error, sizeof s->error, "%s", err.msg);
        ofm_outputs_free(L->ours);
        L->ours = NULL;
        return rc;
    }
    s->nframes = L->ours->nframes;
    return OFM_OK;
}

static void compare_subject(subject *s, const loaded *L)
{
    double sum = 0.0;
    size_t count = 0;
    s->worst = NULL;
    for (size_t ch = 0; ch < NCHANNELS; ch++)
        for (int side = 1; side >= 0; side--) {
            char name[40];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', channels[ch]);
            double *v = ofm_c3d_channel(L->vicon, name, NULL);
            if (!v)
                continue; /* Vicon did not compute it: nothing to compare */
            row *r = &s->rows[s->nrows++];
            memset(r, 0, sizeof *r);
            snprintf(r->name, sizeof r->name, "%s", name);
            r->scalar = strcmp(channels[ch], "ArchHeightIndex") == 0;
            for (int k = 0; k < 3; k++)
                ofm_diff_series(NULL, 0, 0, NULL, 0, 0, k, &r->d[k]);
            const ofm_channel *o = ofm_outputs_find(L->ours, name);
            if (!o || !o->xyz) {
                r->ours_missing = 1;
                free(v);
                continue;
            }
            if (r->scalar) {
                double *a = scalar_copy(o->xyz, L->ours->nframes);
                double *b = scalar_copy(v, L->vicon->nframes);
                if (a && b)
                    ofm_diff_series(a, L->ours->first_frame, L->ours->nframes,
                                    b, L->vicon->first_frame,
                                    L->vicon->nframes, 0, &r->d[0]);
                free(a);
                free(b);
            } else {
                for (int k = 0; k < 3; k++)
                    ofm_diff_series(o->xyz, L->ours->first_frame,
                                    L->ours->nframes, v, L->vicon->first_frame,
                                    L->vicon->nframes, k, &r->d[k]);
            }
            free(v);
            for (int k = 0; k < (r->scalar ? 1 : 3); k++) {
                double x = r->d[k].nrmse;
                if (!isfinite(x))
                    continue;
                sum += x;
                count++;
                if (!s->worst || x > s->worst->d[s->worst_comp].nrmse) {
                    s->worst = r;
                    s->worst_comp = k;
                }
            }
        }
    s->mean_nrmse = count ? sum / (double)count : NAN;
}

/* ---- figure ----------------------------------------------------------- */

static int plot_subject(const subject *s, const loaded *L, const char *outdir,
                        char *msg, size_t msgsize)
{
    static const char *const ours_color[2] = {"#d62728", "#2ca02c"};
    static const char *const vicon_color[2] = {"#000000", "#000000"};
    fig_spec *spec = calloc(1, sizeof *spec);
    double *owned[FIG_ROWS * 2];
    size_t nowned = 0;
    if (!spec) {
        snprintf(msg, msgsize, "out of memory");
        return OFM_ENOMEM;
    }
    char title[400];
    snprintf(title, sizeof title, "%s: openofm v1.0 vs Vicon OFM", s->name);
    spec->title = title;
    spec->version = OFM_V1_0;
    for (int r = 0; r < FIG_ROWS; r++) {
        for (int side = 1; side >= 0; side--) {
            char name[40];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L',
                     fig_row_channel(r));
            const ofm_channel *o = ofm_outputs_find(L->ours, name);
            if (o && o->xyz) {
                fig_curve *cv = &spec->curves[r][spec->ncurves[r]++];
                cv->xyz = o->xyz;
                cv->first_frame = L->ours->first_frame;
                cv->nframes = L->ours->nframes;
                cv->side = side;
                cv->color = ours_color[side];
            }
            double *v = ofm_c3d_channel(L->vicon, name, NULL);
            if (v) {
                owned[nowned++] = v;
                fig_curve *cv = &spec->curves[r][spec->ncurves[r]++];
                cv->xyz = v;
                cv->first_frame = L->vicon->first_frame;
                cv->nframes = L->vicon->nframes;
                cv->side = side;
                cv->dashed = 1;
                cv->color = vicon_color[side];
            }
        }
        /* NRMSE per panel, right then left */
        for (int col = 0; col < 3; col++) {
            int k = fig_component(r, col);
            char *note = spec->panel_note[r][col];
            size_t len = 0;
            for (int side = 1; side >= 0; side--)
                for (size_t i = 0; i < s->nrows; i++) {
                    const row *rw = &s->rows[i];
                    if (rw->name[0] != (side ? 'R' : 'L') ||
                        strcmp(rw->name + 1, fig_row_channel(r)) != 0)
                        continue;
                    double x = rw->d[k].nrmse;
                    char part[32];
                    if (isfinite(x))
                        snprintf(part, sizeof part, "%s%c %.1e",
                                 len ? ", " : "NRMSE ", side ? 'R' : 'L', x);
                    else
                        snprintf(part, sizeof part, "%s%c -",
                                 len ? ", " : "NRMSE ", side ? 'R' : 'L');
                    len += (size_t)snprintf(note + len, 64 - len, "%s", part);
                    if (len >= 63)
                        len = 63;
                }
        }
    }
    static const char *const labels[] = {"Right openofm", "Left openofm",
                                         "Vicon (both sides)"};
    spec->nlegend = 3;
    for (int i = 0; i < 3; i++) {
        spec->legend_label[i] = labels[i];
        spec->legend_color[i] = i == 0 ? ours_color[1]
                                : i == 1 ? ours_color[0] : "#000000";
        spec->legend_dashed[i] = i == 2;
    }
    char path[4400];
    snprintf(path, sizeof path, "%s/%s.svg", outdir, s->name);
    int rc = fig_save(spec, path, msg, msgsize);
    for (size_t i = 0; i < nowned; i++)
        free(owned[i]);
    free(spec);
    return rc;
}

/* ---- reports ---------------------------------------------------------- */

static const char axis_name[3] = {'x', 'y', 'z'};
static const char *const axis_str[3] = {"x", "y", "z"};

static void print_table(FILE *f, const subject *s)
{
    fprintf(f, "subject %s (%zu frames)\n", s->name, s->nframes);
    fprintf(f, "  %-18s %9s %9s %9s   %9s %9s %9s\n", "channel", "RMSE x",
            "RMSE y", "RMSE z", "NRMSE x", "NRMSE y", "NRMSE z");
    for (size_t i = 0; i < s->nrows; i++) {
        const row *r = &s->rows[i];
        fprintf(f, "  %-18s", r->name);
        if (r->ours_missing) {
            fprintf(f, " not computed by openofm\n");
            continue;
        }
        for (int pass = 0; pass < 2; pass++) {
            if (pass)
                fputs("  ", f);
            for (int k = 0; k < 3; k++) {
                double x = pass ? r->d[k].nrmse : r->d[k].rmse;
                if (r->scalar && k > 0)
                    fprintf(f, " %9s", "");
                else if (isfinite(x) && pass)
                    fprintf(f, " %9.2e", x);
                else if (isfinite(x))
                    fprintf(f, " %9.4f", x);
                else
                    fprintf(f, " %9s", "-");
            }
        }
        fputc('\n', f);
    }
    if (s->worst)
        fprintf(f, "  mean NRMSE %.2e, worst %s%s%s NRMSE %.2e (RMSE %.4f)\n",
                s->mean_nrmse, s->worst->name, s->worst->scalar ? "" : " ",
                s->worst->scalar ? "" : axis_str[s->worst_comp],
                s->worst->d[s->worst_comp].nrmse,
                s->worst->d[s->worst_comp].rmse);
}

static void json_num(FILE *f, double x)
{
    if (isfinite(x))
        fprintf(f, "%.6g", x);
    else
        fputs("null", f);
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

static void print_json(FILE *f, const subject *subs, size_t n, double mean,
                       const subject *worst_s, double max_nrmse, int pass)
{
    fputs("{\n  \"version\": \"1.0\",\n  \"subjects\": [", f);
    for (size_t i = 0; i < n; i++) {
        const subject *s = &subs[i];
        fputs(i ? ",\n    {" : "\n    {", f);
        fputs("\"name\": ", f);
        json_str(f, s->name);
        if (s->rc != OFM_OK) {
            fputs(", \"error\": ", f);
            json_str(f, s->error);
            fputs("}", f);
            continue;
        }
        fprintf(f, ", \"frames\": %zu, \"mean_nrmse\": ", s->nframes);
        json_num(f, s->mean_nrmse);
        fputs(", \"channels\": [", f);
        for (size_t j = 0; j < s->nrows; j++) {
            const row *r = &s->rows[j];
            fputs(j ? ",\n      {" : "\n      {", f);
            fputs("\"name\": ", f);
            json_str(f, r->name);
            fprintf(f, ", \"computed\": %s, \"components\": [",
                    r->ours_missing ? "false" : "true");
            for (int k = 0; k < (r->scalar ? 1 : 3); k++) {
                fprintf(f, "%s{\"axis\": \"%c\", \"frames\": %zu, \"rmse\": ",
                        k ? ", " : "", axis_name[r->scalar ? 2 : k],
                        r->d[k].n);
                json_num(f, r->d[k].rmse);
                fputs(", \"nrmse\": ", f);
                json_num(f, r->d[k].nrmse);
                fputs(", \"range\": ", f);
                json_num(f, r->d[k].range);
                fputs(", \"max_abs\": ", f);
                json_num(f, r->d[k].max_abs);
                fputc('}', f);
            }
            fputs("]}", f);
        }
        fputs("]}", f);
    }
    fputs("\n  ],\n  \"mean_nrmse\": ", f);
    json_num(f, mean);
    fputs(",\n  \"worst\": ", f);
    if (worst_s && worst_s->worst) {
        const row *r = worst_s->worst;
        fputs("{\"subject\": ", f);
        json_str(f, worst_s->name);
        fputs(", \"channel\": ", f);
        json_str(f, r->name);
        fprintf(f, ", \"axis\": \"%c\", \"nrmse\": ",
                axis_name[r->scalar ? 2 : worst_s->worst_comp]);
        json_num(f, r->d[worst_s->worst_comp].nrmse);
        fputs(", \"rmse\": ", f);
        json_num(f, r->d[worst_s->worst_comp].rmse);
        fputs("}", f);
    } else {
        fputs("null", f);
    }
    fputs(",\n  \"max_nrmse\": ", f);
    json_num(f, max_nrmse);
    fprintf(f, ",\n  \"pass\": %s\n}\n", pass ? "true" : "false");
}

/* ---- command ---------------------------------------------------------- */

enum { V_JSON = 1, V_MAX_NRMSE, V_PLOT };

static const cli_opt validate_opts[] = {
    {"json", 0, CLI_FLAG, V_JSON},
    {"max-nrmse", 0, CLI_VALUE, V_MAX_NRMSE},
    {"plot", 0, CLI_VALUE, V_PLOT},
};

typedef struct validate_args {
    const char *dir, *plotdir;
    int json;
    double max_nrmse;
} validate_args;

static int validate_option(void *ctx, int id, const char *name, const char *v)
{
    validate_args *a = ctx;
    char *end;
    switch (id) {
    case V_JSON:
        a->json = 1;
        break;
    case V_MAX_NRMSE:
        a->max_nrmse = strtod(v, &end);
        if (*end || !(a->max_nrmse >= 0.0))
            return cli_fail("validate", OFM_EUSAGE, "%s: '%s' is not a number >= 0",
                            name, v);
        break;
    case V_PLOT:
        a->plotdir = v;
        break;
    }
    return 0;
}

static int validate_operand(void *ctx, const char *arg)
{
    validate_args *a = ctx;
    if (a->dir)
        return cli_fail("validate", OFM_EUSAGE, "unexpected argument '%s'", arg);
    a->dir = arg;
    return 0;
}

int cmd_validate(int argc, char **argv)
{
    validate_args va = {NULL, NULL, 0, NAN};
    ofm_settings over;
    ofm_error err;
    cli_cmd c = {"validate", validate_opts, sizeof validate_opts / sizeof validate_opts[0],
                 &over, validate_usage, validate_option, validate_operand, &va, {0}, 0};
    int prc = cli_parse(&c, argc, argv);
    if (prc >= 0)
        return prc;
    const char *dir = va.dir, *plotdir = va.plotdir;
    int json = va.json;
    double max_nrmse = va.max_nrmse;
    if (!dir) {
        validate_usage(stderr);
        return OFM_EUSAGE;
    }
    if (over.version == OFM_V1_1)
        return cli_fail("validate", OFM_EUSAGE,
                        "Vicon's plug-in is v1.0: --model 1.1 cannot be "
                        "validated against it");
    over.version = OFM_V1_0;
    if (plotdir && plat_mkdir(plotdir) != 0 && errno != EEXIST)
        return cli_fail("validate", OFM_EIO, "%s: %s", plotdir,
                        strerror(errno));

    subject *subs = NULL;
    size_t n = 0;
    if (find_subjects(dir, &subs, &n, &err) != OFM_OK)
        return cli_fail("validate", err.code, "%s", err.msg);

    int status = OFM_OK, exceeded = 0;
    double sum = 0.0;
    size_t count = 0;
    const subject *worst_s = NULL;
    for (size_t i = 0; i < n; i++) {
        subject *s = &subs[i];
        loaded L;
        if (run_subject(s, &over, &L) != OFM_OK) {
            fprintf(stderr, "ofm validate: %s: %s\n", s->name, s->error);
            if (status == OFM_OK)
                status = s->rc;
            if (!json)
                printf("subject %s: FAILED: %s\n\n", s->name, s->error);
            continue;
        }
        compare_subject(s, &L);
        for (size_t j = 0; j < s->nrows; j++) {
            const row *r = &s->rows[j];
            if (r->ours_missing && isfinite(max_nrmse))
                exceeded = 1;
            for (int k = 0; k < (r->scalar ? 1 : 3); k++) {
                double x = r->d[k].nrmse;
                if (isfinite(x)) {
                    sum += x;
                    count++;
                    if (isfinite(max_nrmse) && x > max_nrmse)
                        exceeded = 1;
                }
            }
        }
        if (s->worst && (!worst_s || s->worst->d[s->worst_comp].nrmse >
                                         worst_s->worst->d[worst_s->worst_comp].nrmse))
            worst_s = s;
        if (!json) {
            print_table(stdout, s);
            putchar('\n');
        }
        if (plotdir) {
            char msg[1200];
            int rc = plot_subject(s, &L, plotdir, msg, sizeof msg);
            if (rc != OFM_OK) {
                fprintf(stderr, "ofm validate: %s: plot: %s\n", s->name, msg);
                if (status == OFM_OK)
                    status = rc;
            }
        }
        ofm_outputs_free(L.ours);
        ofm_c3d_free(L.vicon);
    }
    double mean = count ? sum / (double)count : NAN;
    if (json) {
        print_json(stdout, subs, n, mean, worst_s, max_nrmse,
                   status == OFM_OK && !exceeded);
    } else {
        printf("%zu subject(s): mean NRMSE ", n);
        if (isfinite(mean))
            printf("%.2e", mean);
        else
            printf("-");
        if (worst_s)
            printf(", worst %s %s%s%s NRMSE %.2e", worst_s->name,
                   worst_s->worst->name, worst_s->worst->scalar ? "" : " ",
                   worst_s->worst->scalar ? "" : axis_str[worst_s->worst_comp],
                   worst_s->worst->d[worst_s->worst_comp].nrmse);
        if (isfinite(max_nrmse))
            printf("; threshold %.4g %s", max_nrmse,
                   exceeded ? "EXCEEDED" : "met");
        putchar('\n');
    }
    free(subs);
    if (status != OFM_OK)
        return status;
    return exceeded ? 1 : 0;
}
