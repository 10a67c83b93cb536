/*
 * cli_validate_archive.c — `ofm validate` on processed walking trials
 * without their static trials (a lab's archive): each trial checked by
 * ofm_validate_trial_check (ofm/validate.h), processed with the
 * calibration its own PROCESSING holds and compared with the OFM channels
 * it stores (ofm_archive_check, ofm/archive.h), with the Vicon
 * plug-in whose rules applied and the runs of Vicon's pipeline its HE1
 * shows; Plug-in Gait's angles, where the trial has them, from the values
 * its PROCESSING stores (ofm_validate_pig_stored, ofm/validate.h). The
 * subject-folder mode is cli_validate.c's.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"

#include "ofm/archive.h"
#include "ofm/c3d.h"
#include "ofm/error.h"
#include "ofm/validate.h"
#include "platform/platform.h"
#include "util/text.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Channels of the summary table, in ofm_archive_channels' order. */
enum { NCH = 8 };

typedef struct trial {
    char name[256];
    char path[4400];
    int rc;                  /* OFM_OK, or the failure's code */
    char error[2048];
    ofm_validate_trial v;    /* the comparison (ofm_validate_trial_check) */
} trial;

/* The trials of path (ofm_validate_list), sorted; *out malloc'd. */
static int list_trials(const char *path, trial **out, size_t *n, ofm_error *err)
{
    ofm_validate_entry *e = NULL;
    *out = NULL;
    int rc = ofm_validate_list(path, 1, NULL, &e, n, err);
    if (rc)
        return rc;
    trial *list = calloc(*n ? *n : 1, sizeof *list);
    if (!list) {
        free(e);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < *n; i++) {
        snprintf(list[i].name, sizeof list[i].name, "%s", e[i].name);
        snprintf(list[i].path, sizeof list[i].path, "%s", e[i].path);
    }
    free(e);
    *out = list;
    return OFM_OK;
}

/* Check one file (ofm_validate_trial_check); 0 checked, 1 not a processed
 * walking trial (ignored), -1 failed (t->rc, t->error). */
static int check_trial(trial *t, const ofm_settings *over)
{
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_validate_trial_check(t->path, over, &t->v, &err);
    if (rc != OFM_OK) {
        t->rc = rc;
        snprintf(t->error, sizeof t->error, "%s", err.msg);
        return -1;
    }
    return t->v.ignored ? 1 : 0;
}

static const char *run_text(char *buf, size_t size, const ofm_reruns *f, int side)
{
    if (!f->compared[side])
        snprintf(buf, size, "-");
    else if (f->k[side])
        snprintf(buf, size, "%d", f->k[side]);
    else
        snprintf(buf, size, "none");
    return buf;
}

/* Largest |difference| of a channel over its components. */
static double worst_of(const ofm_archive_channel *ch)
{
    double w = NAN;
    for (int k = 0; k < (ch->scalar ? 1 : 3); k++)
        if (ch->d[k].n && !(ch->d[k].max_abs <= w))
            w = ch->d[k].max_abs;
    return w;
}

static void print_header(FILE *f)
{
    fprintf(f, "  %-18s %9s %9s %9s   %9s %9s %9s  %9s\n", "channel", "max x", "max y",
            "max z", "RMSE x", "RMSE y", "RMSE z", "frame 0");
}

/* Largest |difference| then RMSE per component. */
static void print_numbers(FILE *f, const ofm_diff *d, int scalar)
{
    for (int pass = 0; pass < 2; pass++) {
        fputs(pass ? "  " : "", f);
        for (int k = 0; k < 3; k++) {
            char r[CLI_NUM_SIZE];
            double x = pass ? d[k].rmse : d[k].max_abs;
            fprintf(f, " %9s", scalar && k > 0 ? "" : cli_fmt_num(r, x, 6));
        }
    }
}

/* PiG's rows under the OFM's, then the marker-diameter verdict. */
static void print_pig(FILE *f, const ofm_validate_pig *p)
{
    for (size_t i = 0; i < p->nrows; i++) {
        const ofm_validate_row *r = &p->rows[i];
        fprintf(f, "  %-18s", r->name);
        if (!r->computed) {
            fputs(" not computed by openofm (Plug-in Gait did not run)\n", f);
            continue;
        }
        print_numbers(f, r->d, r->scalar);
        fputs(r->judged ? "\n" : "             (not judged)\n", f);
    }
    if (p->nrows)
        fprintf(f, "  %s\n", p->note);
}

static void print_trial(FILE *f, const trial *tr)
{
    const ofm_archive_trial *t = &tr->v.t;
    char a[16], b[16], note[1024];
    if (!t->nchannels) {
        fprintf(f, "trial %s (%zu frames): Plug-in Gait's outputs only\n", tr->name,
                t->nframes);
        print_header(f);
        print_pig(f, &tr->v.pig);
        return;
    }
    fprintf(f, "trial %s (%zu frames): Vicon plug-in %s%s%s%s\n", tr->name, t->nframes,
            ofm_plugin_name(t->plugin), t->plugin_why[0] ? " (" : "", t->plugin_why,
            t->plugin_why[0] ? ")" : "");
    fprintf(f, "  runs of Vicon's pipeline its HE1 shows: left %s, right %s; "
            "rebuilt: left %d, right %d\n", run_text(a, sizeof a, &t->found, 0),
            run_text(b, sizeof b, &t->found, 1), t->runs[0], t->runs[1]);
    ofm_archive_hindfoot_note(t, note, sizeof note);
    if (note[0])
        fprintf(f, "  note: %s\n", note);
    print_header(f);
    for (size_t i = 0; i < t->nchannels; i++) {
        const ofm_archive_channel *ch = &t->channels[i];
        if (!ch->computed) {
            fprintf(f, "  %-18s not computed by openofm\n", ch->name);
            continue;
        }
        fprintf(f, "  %-18s", ch->name);
        print_numbers(f, ch->d, ch->scalar);
        char z[CLI_NUM_SIZE];
        fprintf(f, "  %9s", isnan(ch->frame0_max) ? "" : cli_fmt_num(z, ch->frame0_max, 4));
        if (ch->only_file || ch->only_ours)
            fprintf(f, "  (valid in the file only: %zu, in ours only: %zu frames)",
                    ch->only_file, ch->only_ours);
        fputc('\n', f);
    }
    if (t->warning[0])
        fprintf(f, "  model: %s\n", t->warning);
    print_pig(f, &tr->v.pig);
}

/* One row per trial: the plug-in, the runs per foot, the worst
 * |difference| per channel over both feet. */
static void print_summary(FILE *f, const trial *trs, size_t n)
{
    fprintf(f, "per trial: Vicon plug-in, runs of Vicon's pipeline in HE1 (left, "
            "right), largest |openofm - file| per channel over both feet (deg; "
            "ArchHeightIndex: %% of foot length), then over Plug-in Gait's angles "
            "(* another marker diameter or static offsets: rows not judged)\n");
    fprintf(f, "%-28s %-7s %4s %4s", "trial", "plug-in", "kL", "kR");
    for (int c = 0; c < NCH; c++)
        fprintf(f, " %9.9s", ofm_archive_channels[c]);
    fprintf(f, " %9s\n", "PiG");
    for (size_t i = 0; i < n; i++) {
        const trial *tr = &trs[i];
        char a[16], b[16];
        if (tr->rc != OFM_OK) {
            fprintf(f, "%-28.28s FAILED: %s\n", tr->name, tr->error);
            continue;
        }
        if (tr->v.ignored)
            continue;
        if (tr->v.t.nchannels)
            fprintf(f, "%-28.28s %-7s %4s %4s", tr->name, ofm_plugin_name(tr->v.t.plugin),
                    run_text(a, sizeof a, &tr->v.t.found, 0),
                    run_text(b, sizeof b, &tr->v.t.found, 1));
        else
            fprintf(f, "%-28.28s %-7s %4s %4s", tr->name, "-", "-", "-");
        for (int c = 0; c < NCH; c++) {
            double w = NAN;
            for (size_t j = 0; j < tr->v.t.nchannels; j++) {
                const ofm_archive_channel *ch = &tr->v.t.channels[j];
                double x = worst_of(ch);
                if (ch->computed && strcmp(ch->name + 1, ofm_archive_channels[c]) == 0 &&
                    !(x <= w))
                    w = x;
            }
            if (isnan(w))
                fprintf(f, " %9s", "-");
            else
                fprintf(f, " %9.2e", w);
        }
        /* PiG's largest |difference|, '*' when its rows are not judged */
        if (tr->v.pig.nrows && tr->v.pig.ran)
            fprintf(f, " %9.2e%s", tr->v.pig.worst,
                    tr->v.pig.check == OFM_PIG_REF_DIAMETER ||
                            tr->v.pig.check == OFM_PIG_REF_OFFSETS
                        ? "*"
                        : "");
        else
            fprintf(f, " %9s", "-");
        fputc('\n', f);
    }
}

static void json_num(FILE *f, double x)
{
    if (isfinite(x))
        fprintf(f, "%.6g", x);
    else
        fputs("null", f);
}

static void json_components(FILE *f, const ofm_diff *d, int scalar)
{
    static const char axis[3] = {'x', 'y', 'z'};
    for (int k = 0; k < (scalar ? 1 : 3); k++) {
        if (scalar)
            fputs("{\"axis\": null", f);
        else
            fprintf(f, "%s{\"axis\": \"%c\"", k ? ", " : "", axis[k]);
        fprintf(f, ", \"frames\": %zu, \"max_abs\": ", d[k].n);
        json_num(f, d[k].max_abs);
        fputs(", \"rmse\": ", f);
        json_num(f, d[k].rmse);
        fputs(", \"nrmse\": ", f);
        json_num(f, d[k].nrmse);
        fputc('}', f);
    }
}

/* Plug-in Gait's verdict, when the file has its channels. */
static void json_pig(FILE *f, const ofm_validate_pig *p)
{
    fprintf(f, ", \"pig_channels\": %zu", p->nrows);
    if (!p->nrows)
        return;
    if (p->ran) {
        fputs(", \"pig_marker_diameter\": ", f);
        json_num(f, p->values.marker_diameter);
        fputs(", \"pig_marker_diameter_from\": ", f);
        ofm_json_string(f, ofm_pig_md_from_name(p->values.marker_diameter_from));
    }
    fputs(", \"pig_check\": ", f);
    ofm_json_string(f, ofm_validate_pig_check_name(p->check));
    fputs(", \"pig_max_abs\": ", f);
    json_num(f, p->worst);
    fputs(", \"pig_note\": ", f);
    ofm_json_string(f, p->note);
}

static void print_json(FILE *f, const trial *trs, size_t n, int pass)
{
    fputs("{\n  \"version\": \"1.0\",\n  \"mode\": \"archive\",\n  \"trials\": [", f);
    int first = 1;
    for (size_t i = 0; i < n; i++) {
        const trial *tr = &trs[i];
        const ofm_archive_trial *t = &tr->v.t;
        if (tr->rc == OFM_OK && tr->v.ignored)
            continue;
        fputs(first ? "\n    {\"name\": " : ",\n    {\"name\": ", f);
        first = 0;
        ofm_json_string(f, tr->name);
        if (tr->rc != OFM_OK) {
            fputs(", \"error\": ", f);
            ofm_json_string(f, tr->error);
            fputc('}', f);
            continue;
        }
        char note[1024];
        ofm_archive_hindfoot_note(t, note, sizeof note);
        fprintf(f, ", \"frames\": %zu, \"plugin\": ", t->nframes);
        if (t->nchannels)
            fprintf(f, "\"%s\"", ofm_plugin_name(t->plugin));
        else
            fputs("null", f);
        fputs(", \"plugin_why\": ", f);
        ofm_json_string(f, t->plugin_why);
        json_pig(f, &tr->v.pig);
        fputs(", \"vicon_runs\": {", f);
        for (int s = 0; s < 2; s++) {
            fprintf(f, "%s\"%s\": {\"compared\": %s, \"k\": ", s ? ", " : "",
                    s ? "right" : "left", t->found.compared[s] ? "true" : "false");
            if (t->found.k[s])
                fprintf(f, "%d", t->found.k[s]);
            else
                fputs("null", f);
            fprintf(f, ", \"closest\": %d, \"dev_mm\": ", t->found.best[s]);
            json_num(f, t->found.dev[s]);
            fprintf(f, ", \"rebuilt\": %d}", t->runs[s]);
        }
        fputs("}, \"note\": ", f);
        ofm_json_string(f, note);
        fputs(", \"channels\": [", f);
        for (size_t j = 0; j < t->nchannels; j++) {
            const ofm_archive_channel *ch = &t->channels[j];
            fputs(j ? ",\n      {\"name\": " : "\n      {\"name\": ", f);
            ofm_json_string(f, ch->name);
            fprintf(f, ", \"model\": \"OFM\", \"computed\": %s, \"frames_file_only\": %zu, "
                    "\"frames_ours_only\": %zu, \"frame0_max_abs\": ",
                    ch->computed ? "true" : "false", ch->only_file, ch->only_ours);
            json_num(f, ch->frame0_max);
            fputs(", \"components\": [", f);
            json_components(f, ch->d, ch->scalar);
            fputs("]}", f);
        }
        for (size_t j = 0; j < tr->v.pig.nrows; j++) {
            const ofm_validate_row *r = &tr->v.pig.rows[j];
            fputs(j || t->nchannels ? ",\n      {\"name\": " : "\n      {\"name\": ", f);
            ofm_json_string(f, r->name);
            fprintf(f, ", \"model\": \"PiG\", \"computed\": %s, \"judged\": %s, "
                    "\"components\": [", r->computed ? "true" : "false",
                    r->judged ? "true" : "false");
            json_components(f, r->d, r->scalar);
            fputs("]}", f);
        }
        fputs("]}", f);
    }
    fprintf(f, "\n  ],\n  \"pass\": %s\n}\n", pass ? "true" : "false");
}

/* 1 when a compared component of d exceeds a threshold. */
static int diff_exceeds(const ofm_diff *d, int scalar, double max_nrmse, double max_diff)
{
    for (int k = 0; k < (scalar ? 1 : 3); k++) {
        if (isfinite(max_nrmse) && isfinite(d[k].nrmse) && d[k].nrmse > max_nrmse)
            return 1;
        if (isfinite(max_diff) && d[k].n && d[k].max_abs > max_diff)
            return 1;
    }
    return 0;
}

/* The thresholds: 1 when a compared component exceeds one (or a channel
 * the file has was not computed, with a threshold given); PiG's rows the
 * marker diameter moves are not judged (their note says so). */
static int exceeds(const trial *tr, double max_nrmse, double max_diff)
{
    int limits = isfinite(max_nrmse) || isfinite(max_diff);
    for (size_t i = 0; i < tr->v.t.nchannels; i++) {
        const ofm_archive_channel *ch = &tr->v.t.channels[i];
        if (ch->computed ? diff_exceeds(ch->d, ch->scalar, max_nrmse, max_diff) : limits)
            return 1;
    }
    for (size_t i = 0; i < tr->v.pig.nrows; i++) {
        const ofm_validate_row *r = &tr->v.pig.rows[i];
        if (r->judged &&
            (r->computed ? diff_exceeds(r->d, r->scalar, max_nrmse, max_diff) : limits))
            return 1;
    }
    return 0;
}

int cli_validate_archive(const char *path, const ofm_settings *over, int json,
                         double max_nrmse, double max_diff)
{
    trial *trs = NULL;
    size_t n = 0, checked = 0, ignored = 0, failed = 0;
    ofm_error err;
    if (list_trials(path, &trs, &n, &err) != OFM_OK)
        return cli_fail("validate", err.code, "%s", err.msg);
    int status = OFM_OK, exceeded = 0;
    for (size_t i = 0; i < n; i++) {
        trial *tr = &trs[i];
        int r = check_trial(tr, over);
        if (r == 1) {
            cli_eprintf("ofm validate: note: %s: no OFM or Plug-in Gait output "
                        "channel, not a processed walking trial: ignored\n", tr->path);
            ignored++;
            continue;
        }
        if (r < 0) {
            cli_eprintf("ofm validate: %s\n", tr->error);
            if (status == OFM_OK)
                status = tr->rc;
            failed++;
            if (!json)
                printf("trial %s: FAILED: %s\n\n", tr->name, tr->error);
            continue;
        }
        checked++;
        exceeded |= exceeds(tr, max_nrmse, max_diff);
        if (!json) {
            print_trial(stdout, tr);
            putchar('\n');
        }
    }
    if (checked + failed == 0) {
        for (size_t i = 0; i < n; i++)
            ofm_validate_trial_free(&trs[i].v);
        free(trs);
        return cli_fail("validate", OFM_EMODEL, "%s: no processed walking trial (a C3D "
                        "with OFM or Plug-in Gait output channels and the values they "
                        "ran with in PROCESSING)%s",
                        path, ignored ? "; every C3D there was ignored" : "");
    }
    int pass = status == OFM_OK && !exceeded;
    if (json) {
        print_json(stdout, trs, n, pass);
    } else {
        print_summary(stdout, trs, n);
        printf("%zu trial(s) checked", checked);
        if (failed)
            printf(", %zu FAILED", failed);
        if (ignored)
            printf(", %zu file(s) ignored (no OFM or PiG outputs)", ignored);
        if (isfinite(max_nrmse) || isfinite(max_diff))
            printf("; threshold%s %s", isfinite(max_nrmse) && isfinite(max_diff) ? "s" : "",
                   exceeded ? "EXCEEDED" : status != OFM_OK ? "not met (failures)" : "met");
        putchar('\n');
    }
    for (size_t i = 0; i < n; i++)
        ofm_validate_trial_free(&trs[i].v);
    free(trs);
    if (status != OFM_OK)
        return status;
    return exceeded ? 1 : 0;
}

void cli_reruns_note(FILE *f, const char *label, const ofm_c3d *c, const char *path)
{
    ofm_reruns r;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_reruns_of_c3d(c, path, &r, &err) != OFM_OK)
        return; /* a note only: the comparison itself reports the file */
    int say = 0;
    for (int side = 0; side < 2; side++)
        say |= r.compared[side] && r.k[side] != 1;
    if (!say)
        return;
    char d[600];
    ofm_reruns_describe(&r, d, sizeof d);
    fprintf(f, "note: %s: %s; each run of Vicon's older pipeline smoothed the heel "
            "once more (a Vicon defect), so the hindfoot differences it causes "
            "(HFTFL, HFTBA, FFHFA, HDF markers) are Vicon's; ofm dynamic "
            "--vicon-reruns auto rebuilds that heel\n", label, d);
}
