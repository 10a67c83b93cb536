/*
 * cli_validate.c — `ofm validate DIR`: run v1.0 on every subject of an
 * openOFM Data_Validate-style folder and compare with Vicon's output.
 *
 * DIR holds one folder per subject with static.c3d, dynamic.c3d and
 * dynamic_processed.c3d (or DIR itself is such a folder). For each subject
 * the library (ofm_validate_subject, ofm/validate.h) calibrates on
 * static.c3d, processes dynamic.c3d and compares every OFM and PiG channel
 * Vicon's dynamic_processed.c3d holds: RMSE (degrees) and NRMSE (RMSE /
 * range of Vicon's channel), see ofm/compare.h; this file applies the
 * thresholds over the subjects, prints the report and draws the figures.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "report/figure.h"
#include "ofm/compare.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/validate.h"
#include "platform/platform.h"
#include "util/text.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A row: an OFM or PiG channel (ofm/validate.h); judged 0 for PiG's
 * rows whose difference is the marker diameter's (shown, not held to
 * --max-nrmse / --max-diff). */
typedef ofm_validate_row row;

typedef struct subject {
    char name[256];
    char dir[4096];
    int rc;                 /* OFM_OK or the failure's code */
    char error[4700];
    ofm_validate_result v;  /* the comparison (ofm_validate_subject) */
} subject;

/* The row of the subject's largest judged NRMSE; NULL: none. */
static const row *worst_row(const subject *s)
{
    return s->v.worst >= 0 ? &s->v.rows[s->v.worst] : NULL;
}

static void validate_usage(FILE *f)
{
    fputs("usage: ofm validate DIR|TRIAL.c3d [options] [settings]\n"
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
          "are valid. When the reference carries Plug-in Gait's outputs\n"
          "(L/R PelvisAngles, HipAngles, KneeAngles, AnkleAngles,\n"
          "FootProgressAngles, AbsAnkleAngle), PiG runs in the same pass\n"
          "(--pig auto; --pig off leaves it out) and its rows follow the OFM's.\n"
          "PiG's marker diameter follows its rule (docs/model-pig.md); the report\n"
          "says which it used and, when the reference differs by more than float\n"
          "level, suggests --pig-marker-diameter; where the reference's own bones\n"
          "show another diameter, the PiG rows are shown but not judged by\n"
          "--max-nrmse/--max-diff (judged whenever --pig-marker-diameter is given).\n"
          "Other files in DIR and in the subject folders are not\n"
          "read, and a folder holding none of the three trials is skipped with\n"
          "a note. Nothing passes vacuously: a subject folder lacking a trial, a\n"
          "dangling link or an unreadable folder fails (exit 3), and so does a\n"
          "reference with no OFM channel or no frame in common (exit 5). The\n"
          "report says how many channels and frames were compared.\n"
          "\n"
          "A folder of processed walking trials without static trials (a lab's\n"
          "archive: C3D files with Vicon's OFM or PiG outputs and the values in\n"
          "PROCESSING), or one such file: each trial is processed with its own\n"
          "calibration and compared channel by channel (largest |difference|,\n"
          "RMSE), with the Vicon plug-in whose rules applied (--plugin) and the\n"
          "runs of Vicon's pipeline its HE1 shows (k; --vicon-reruns auto\n"
          "rebuilds them, frame 0 then reported apart); a table per trial ends\n"
          "the report. Plug-in Gait's angles, where a trial has them, run from\n"
          "the values its PROCESSING stores (as ofm dynamic --pig only) and are\n"
          "judged by the same marker-diameter rule. C3D files with neither the\n"
          "OFM's nor PiG's outputs are ignored with a note.\n"
          "\n"
          "options:\n"
          "  --json            machine-readable report on stdout\n"
          "  --max-nrmse X     exit 1 when any channel component exceeds X\n"
          "                    (or a channel Vicon has was not computed)\n"
          "  --max-diff X      exit 1 when any compared sample differs by more\n"
          "                    than X (deg; index units for ArchHeightIndex)\n"
          "  --plot OUTDIR     one SVG per subject (Figure 4 style: ours solid,\n"
          "                    Vicon dashed, NRMSE in each panel title; PiG's\n"
          "                    rows above the foot's, * when not judged); a run\n"
          "                    that fails removes the folder when it created it\n"
          "  -h, --help        this help\n"
          "\n",
          f);
    cli_settings_usage(f);
    fputs("\nThe version is always 1.0 (Vicon's plug-in implements v1.0).\n"
          "exit status: 0 ok, 1 threshold exceeded, 2 usage, 3-6 a subject\n"
          "failed (see ofm --help).\n",
          f);
}

/* The subjects of root (ofm_validate_list), sorted; *out malloc'd. A
 * folder that is not a subject is left out with a note. */
static int find_subjects(const char *root, const char *plotdir, subject **out,
                         size_t *n, ofm_error *err)
{
    ofm_validate_entry *e = NULL;
    size_t ne = 0;
    *out = NULL;
    *n = 0;
    int rc = ofm_validate_list(root, 0, plotdir, &e, &ne, err);
    if (rc)
        return rc;
    subject *list = calloc(ne ? ne : 1, sizeof *list);
    if (!list) {
        free(e);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < ne; i++) {
        if (e[i].ignored) {
            cli_eprintf("ofm validate: note: %s\n", e[i].error);
            continue;
        }
        subject *s = &list[(*n)++];
        snprintf(s->name, sizeof s->name, "%s", e[i].name);
        snprintf(s->dir, sizeof s->dir, "%s", e[i].path);
        s->rc = e[i].rc;
        snprintf(s->error, sizeof s->error, "%s", e[i].error);
    }
    free(e);
    *out = list;
    return OFM_OK;
}

typedef struct loaded {
    ofm_outputs *ours;
    ofm_c3d *vicon;
} loaded;

/* Compare one subject (ofm_validate_subject), keeping openofm's outputs
 * and Vicon's for the report and the figure; on failure s->rc and
 * s->error. */
static int run_subject(subject *s, const ofm_settings *over, loaded *L)
{
    ofm_error err;
    int rc = ofm_validate_subject(s->dir, over, &s->v, &L->ours, &L->vicon, &err);
    if (rc != OFM_OK) {
        s->rc = rc;
        snprintf(s->error, sizeof s->error, "%s", err.msg);
    }
    return rc;
}

/* ---- figure ----------------------------------------------------------- */

static int plot_subject(const subject *s, const loaded *L, const char *outdir,
                        char *msg, size_t msgsize)
{
    static const char *const ours_color[2] = {"#d62728", "#2ca02c"};
    static const char *const vicon_color[2] = {"#000000", "#000000"};
    fig_spec *spec = calloc(1, sizeof *spec);
    double *owned[FIG_ALL_ROWS * 2];
    size_t nowned = 0;
    if (!spec) {
        snprintf(msg, msgsize, "out of memory");
        return OFM_ENOMEM;
    }
    char title[400];
    snprintf(title, sizeof title, "%s: openofm v1.0%s vs Vicon%s", s->name,
             s->v.npig ? " and Plug-in Gait" : "",
             s->v.npig && s->v.pv.check == OFM_PIG_REF_DIAMETER
                 ? " (* not judged: another PiG marker diameter)" : "");
    spec->title = title;
    spec->version = OFM_V1_0;
    spec->pig = s->v.npig > 0; /* PiG's rows above the foot's */
    for (int r = 0; r < (spec->pig ? FIG_ALL_ROWS : FIG_ROWS); r++) {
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
                for (size_t i = 0; i < s->v.nrows; i++) {
                    const row *rw = &s->v.rows[i];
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
                    len += (size_t)snprintf(note + len, 64 - len, "%s%s", part,
                                            rw->judged ? "" : "*");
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
    char path[4400], in[3][4200];
    snprintf(path, sizeof path, "%s/%s.svg", outdir, s->name);
    const char *const *trials = ofm_validate_trial_names;
    const char *ins[3], *outs[1] = {path};
    for (int k = 0; k < 3; k++) {
        snprintf(in[k], sizeof in[k], "%s/%s", s->dir, trials[k]);
        ins[k] = in[k];
    }
    /* the figure never replaces one of the subject's trials (a link) */
    int rc = cli_check_outputs("validate", outs, 1, ins, 3);
    if (rc) {
        snprintf(msg, msgsize, "not written (see above)");
    } else
        rc = fig_save(spec, path, msg, msgsize);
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
    int any_scalar = 0;
    fprintf(f, "subject %s (%zu frames)\n", s->name, s->v.nframes);
    fprintf(f, "  %-20s %9s %9s %9s   %9s %9s %9s\n", "channel", "RMSE x",
            "RMSE y", "RMSE z", "NRMSE x", "NRMSE y", "NRMSE z");
    for (size_t i = 0; i < s->v.nrows; i++) {
        const row *r = &s->v.rows[i];
        fprintf(f, "  %-20s", r->name);
        if (!r->computed && r->pig) {
            fprintf(f, " not computed by openofm (Plug-in Gait did not run)\n");
            continue;
        }
        if (!r->computed) {
            fprintf(f, " not computed by openofm\n");
            continue;
        }
        any_scalar |= r->scalar;
        for (int pass = 0; pass < 2; pass++) {
            if (pass)
                fputs("  ", f);
            for (int k = 0; k < 3; k++) {
                char num[CLI_NUM_SIZE];
                double x = pass ? r->d[k].nrmse : r->d[k].rmse;
                if (r->scalar && k > 0)
                    fprintf(f, " %9s", "");
                else if (isfinite(x) && pass)
                    fprintf(f, " %9.2e", x);
                else
                    fprintf(f, " %9s", cli_fmt_num(num, x, 4));
            }
        }
        if (!r->judged)
            fputs("  (not judged)", f);
        fputc('\n', f);
    }
    if (any_scalar)
        fputs("  (ArchHeightIndex and AbsAnkleAngle are scalars: the one value is "
              "in the first column)\n", f);
    int constant = 0;
    for (size_t i = 0; i < s->v.nrows; i++)
        for (int k = 0; k < (s->v.rows[i].scalar ? 1 : 3); k++)
            constant |= !!s->v.rows[i].computed && s->v.rows[i].d[k].n > 0 &&
                        !isfinite(s->v.rows[i].d[k].nrmse);
    if (constant)
        fprintf(f, "  (NRMSE -: the reference does not vary, so there is no range to "
                "normalise by;\n   such a component counts as exceeding --max-nrmse when "
                "its RMSE is above %g)\n", OFM_VALIDATE_CONSTANT_REF_RMSE);
    if (s->v.npig)
        fprintf(f, "  %s\n", s->v.pv.note);
    fprintf(f, "  compared %zu channel(s) over %zu frame(s)", s->v.ncompared,
            s->v.frames_compared);
    if (s->v.npig)
        fprintf(f, ", %zu of them Plug-in Gait's", s->v.npig);
    fputc('\n', f);
    const row *w = worst_row(s);
    if (w) {
        char num[CLI_NUM_SIZE];
        fprintf(f, "  mean NRMSE %.2e, worst %s%s%s NRMSE %.2e (RMSE %s)\n",
                s->v.mean_nrmse, w->name, w->scalar ? "" : " ",
                w->scalar ? "" : axis_str[s->v.worst_comp], w->d[s->v.worst_comp].nrmse,
                cli_fmt_num(num, w->d[s->v.worst_comp].rmse, 4));
    }
}

static void json_num(FILE *f, double x)
{
    if (isfinite(x))
        fprintf(f, "%.6g", x);
    else
        fputs("null", f);
}


static void print_json(FILE *f, const subject *subs, size_t n, double mean,
                       const subject *worst_s, double max_nrmse, int pass,
                       size_t channels, size_t frames)
{
    fputs("{\n  \"version\": \"1.0\",\n  \"subjects\": [", f);
    for (size_t i = 0; i < n; i++) {
        const subject *s = &subs[i];
        fputs(i ? ",\n    {" : "\n    {", f);
        fputs("\"name\": ", f);
        ofm_json_string(f, s->name);
        if (s->rc != OFM_OK) {
            fputs(", \"error\": ", f);
            ofm_json_string(f, s->error);
            fputs("}", f);
            continue;
        }
        fprintf(f, ", \"frames\": %zu, \"channels_compared\": %zu, "
                "\"frames_compared\": %zu, \"mean_nrmse\": ", s->v.nframes, s->v.ncompared,
                s->v.frames_compared);
        json_num(f, s->v.mean_nrmse);
        fprintf(f, ", \"pig_channels\": %zu", s->v.npig);
        if (s->v.pig) {
            fputs(", \"pig_marker_diameter\": ", f);
            json_num(f, s->v.pig_values.marker_diameter);
            fputs(", \"pig_marker_diameter_from\": ", f);
            ofm_json_string(f, ofm_pig_md_from_name(s->v.pig_values.marker_diameter_from));
        }
        if (s->v.npig) {
            fputs(", \"pig_check\": ", f);
            ofm_json_string(f, ofm_validate_pig_check_name(s->v.pv.check));
            fputs(", \"pig_max_abs\": ", f);
            json_num(f, s->v.pv.worst);
            fputs(", \"pig_note\": ", f);
            ofm_json_string(f, s->v.pv.note);
        }
        fputs(", \"channels\": [", f);
        for (size_t j = 0; j < s->v.nrows; j++) {
            const row *r = &s->v.rows[j];
            fputs(j ? ",\n      {" : "\n      {", f);
            fputs("\"name\": ", f);
            ofm_json_string(f, r->name);
            fprintf(f, ", \"model\": \"%s\", \"computed\": %s, \"judged\": %s, "
                    "\"components\": [", r->pig ? "PiG" : "OFM",
                    !r->computed ? "false" : "true", !r->judged ? "false" : "true");
            for (int k = 0; k < (r->scalar ? 1 : 3); k++) {
                char axis[8];
                if (r->scalar)
                    snprintf(axis, sizeof axis, "null");
                else
                    snprintf(axis, sizeof axis, "\"%c\"", axis_name[k]);
                fprintf(f, "%s{\"axis\": %s, \"frames\": %zu, \"rmse\": ",
                        k ? ", " : "", axis, r->d[k].n);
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
    fprintf(f, "\n  ],\n  \"channels_compared\": %zu,\n  \"frames_compared\": %zu,"
            "\n  \"mean_nrmse\": ", channels, frames);
    json_num(f, mean);
    fputs(",\n  \"worst\": ", f);
    if (worst_s && worst_row(worst_s)) {
        const row *r = worst_row(worst_s);
        fputs("{\"subject\": ", f);
        ofm_json_string(f, worst_s->name);
        fputs(", \"channel\": ", f);
        ofm_json_string(f, r->name);
        if (r->scalar)
            fputs(", \"axis\": null, \"nrmse\": ", f);
        else
            fprintf(f, ", \"axis\": \"%c\", \"nrmse\": ", axis_name[worst_s->v.worst_comp]);
        json_num(f, r->d[worst_s->v.worst_comp].nrmse);
        fputs(", \"rmse\": ", f);
        json_num(f, r->d[worst_s->v.worst_comp].rmse);
        fputs("}", f);
    } else {
        fputs("null", f);
    }
    fputs(",\n  \"max_nrmse\": ", f);
    json_num(f, max_nrmse);
    fprintf(f, ",\n  \"pass\": %s\n}\n", pass ? "true" : "false");
}

/* ---- command ---------------------------------------------------------- */

enum { V_JSON = 1, V_MAX_NRMSE, V_PLOT, V_MAX_DIFF };

static const cli_opt validate_opts[] = {
    {"json", 0, CLI_FLAG, V_JSON},
    {"max-nrmse", 0, CLI_VALUE, V_MAX_NRMSE},
    {"plot", 0, CLI_VALUE, V_PLOT},
    {"max-diff", 0, CLI_VALUE, V_MAX_DIFF},
};

typedef struct validate_args {
    const char *dir, *plotdir;
    int json;
    double max_nrmse, max_diff;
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
    case V_MAX_DIFF:
        a->max_diff = strtod(v, &end);
        if (*end || !(a->max_diff >= 0.0))
            return cli_fail("validate", OFM_EUSAGE, "%s: '%s' is not a number >= 0",
                            name, v);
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
    validate_args va = {NULL, NULL, 0, NAN, NAN};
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
    if (over.pig_mode == OFM_PIG_ONLY)
        return cli_fail("validate", OFM_EUSAGE, "--pig only: validate compares the "
                        "OFM (and Plug-in Gait beside it: --pig on|off|auto)");
    /* processed trials without static trials: cli_validate_archive.c */
    if (ofm_validate_is_archive(dir)) {
        if (plotdir)
            return cli_fail("validate", OFM_EUSAGE, "--plot is for subject folders, "
                            "not processed trials");
        return cli_validate_archive(dir, &over, json, max_nrmse, va.max_diff);
    }
    /* a folder this run creates is removed again when the run fails */
    int made_plotdir = 0;
    if (plotdir) {
        if (plat_mkdir(plotdir) == 0)
            made_plotdir = 1;
        else if (errno != EEXIST)
            return cli_fail("validate", OFM_EIO, "%s: cannot create the folder: %s",
                            plotdir, strerror(errno));
    }

    subject *subs = NULL;
    size_t n = 0;
    if (find_subjects(dir, plotdir, &subs, &n, &err) != OFM_OK) {
        if (made_plotdir)
            plat_rmdir(plotdir);
        return cli_fail("validate", err.code, "%s", err.msg);
    }

    int status = OFM_OK, exceeded = 0;
    double sum = 0.0;
    size_t count = 0, nfailed = 0, channels_compared = 0, frames_compared = 0;
    size_t nconstant = 0; /* components with no NRMSE and RMSE above the limit */
    size_t nunjudged = 0; /* subjects whose PiG rows are the diameter's */
    char *plotted = calloc(n, 1); /* which subjects have an SVG written */
    const subject *worst_s = NULL;
    for (size_t i = 0; i < n; i++) {
        subject *s = &subs[i];
        loaded L = {NULL, NULL};
        if (s->rc == OFM_OK)
            run_subject(s, &over, &L);
        if (s->rc != OFM_OK) {
            cli_eprintf("ofm validate: %s: %s\n", s->name, s->error);
            if (status == OFM_OK)
                status = s->rc;
            nfailed++;
            if (!json)
                printf("subject %s: FAILED: %s\n\n", s->name, s->error);
            continue;
        }
        channels_compared += s->v.ncompared;
        nunjudged += s->v.npig && s->v.pv.check == OFM_PIG_REF_DIAMETER;
        frames_compared += s->v.frames_compared;
        for (size_t j = 0; j < s->v.nrows; j++) {
            const row *r = &s->v.rows[j];
            if (!r->judged)
                continue; /* the marker diameter's difference: s->v.pv.note */
            if (!r->computed && isfinite(max_nrmse))
                exceeded = 1;
            for (int k = 0; k < (r->scalar ? 1 : 3); k++) {
                double x = r->d[k].nrmse;
                if (isfinite(va.max_diff) && r->d[k].n > 0 &&
                    r->d[k].max_abs > va.max_diff)
                    exceeded = 1;
                if (isfinite(x)) {
                    sum += x;
                    count++;
                    if (isfinite(max_nrmse) && x > max_nrmse)
                        exceeded = 1;
                } else if (r->d[k].n > 0 && r->d[k].rmse > OFM_VALIDATE_CONSTANT_REF_RMSE) {
                    /* a reference that does not vary has no NRMSE; a
                     * difference from it must not pass unseen */
                    nconstant++;
                    if (isfinite(max_nrmse))
                        exceeded = 1;
                }
            }
        }
        if (worst_row(s) && (!worst_s || worst_row(s)->d[s->v.worst_comp].nrmse >
                                             worst_row(worst_s)->d[worst_s->v.worst_comp].nrmse))
            worst_s = s;
        if (!json) {
            print_table(stdout, s);
            cli_reruns_note(stdout, "reference", L.vicon, "dynamic_processed.c3d");
            putchar('\n');
        }
        if (plotdir) {
            char msg[1200];
            int rc = plot_subject(s, &L, plotdir, msg, sizeof msg);
            if (rc != OFM_OK) {
                cli_eprintf("ofm validate: %s: plot: %s\n", s->name, msg);
                if (status == OFM_OK)
                    status = rc;
            } else if (plotted) {
                plotted[i] = 1;
            }
        }
        ofm_outputs_free(L.ours);
        ofm_c3d_free(L.vicon);
    }
    double mean = count ? sum / (double)count : NAN;
    if (json) {
        print_json(stdout, subs, n, mean, worst_s, max_nrmse,
                   status == OFM_OK && !exceeded, channels_compared, frames_compared);
    } else {
        printf("%zu subject(s)", n);
        if (nfailed)
            printf(" (%zu FAILED)", nfailed);
        printf(": compared %zu channel(s) over %zu frame(s), mean NRMSE ",
               channels_compared, frames_compared);
        if (isfinite(mean))
            printf("%.2e", mean);
        else
            printf("-");
        if (worst_s) {
            const row *w = worst_row(worst_s);
            printf(", worst %s %s%s%s NRMSE %.2e", worst_s->name, w->name,
                   w->scalar ? "" : " ", w->scalar ? "" : axis_str[worst_s->v.worst_comp],
                   w->d[worst_s->v.worst_comp].nrmse);
        }
        if (nconstant)
            printf("; %zu component(s) with a constant reference (no NRMSE) differ by "
                   "RMSE > %g", nconstant, OFM_VALIDATE_CONSTANT_REF_RMSE);
        if (nunjudged)
            printf("; Plug-in Gait rows of %zu subject(s) not judged: another marker "
                   "diameter (see above: --pig-marker-diameter)", nunjudged);
        if (isfinite(max_nrmse)) {
            if (exceeded)
                printf("; threshold %.4g EXCEEDED", max_nrmse);
            else if (status != OFM_OK)
                printf("; threshold %.4g not met: %zu subject(s) failed", max_nrmse,
                       nfailed ? nfailed : 1);
            else
                printf("; threshold %.4g met", max_nrmse);
        }
        putchar('\n');
    }
    /* a failed run (not a threshold exceeded) leaves no folder it created */
    if (status != OFM_OK && made_plotdir) {
        for (size_t i = 0; i < n; i++) {
            char path[4400];
            if (!plotted || !plotted[i])
                continue;
            snprintf(path, sizeof path, "%s/%s.svg", plotdir, subs[i].name);
            plat_remove(path);
        }
        if (plat_rmdir(plotdir) != 0)
            cli_eprintf("ofm validate: %s: cannot remove the folder it created: %s\n",
                    plotdir, strerror(errno));
        else
            cli_eprintf("ofm validate: removed %s (created by this failed run)\n",
                    plotdir);
    }
    free(plotted);
    free(subs);
    if (status != OFM_OK)
        return status;
    return exceeded ? 1 : 0;
}
