/*
 * cli_compare.c — `ofm compare A.c3d B.c3d [--json] [--channels LIST]`:
 * per channel and component, RMSE, max |A - B| and NRMSE (RMSE / range of
 * B) between two processed trials, frames matched by number, then the mean
 * and the worst. B is the reference (e.g. Vicon's file, or v1.0 when A is
 * v1.1). Reproduces the comparisons of the openOFM paper's Figures 4-7.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"

#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "ofm/error.h"
#include "ofm/pig.h"
#include "util/text.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* OFM channels compared by default (with L and R prefixes), then Plug-in
 * Gait's angles (ofm_pig_angle_name). */
static const char *const DEFAULT_CHANNELS[] = {
    "TIBA", "HFTBA", "FFTBA", "FFHFA", "HXFFA", "WFTBA", "HFTFL", "FETBA",
    "ArchHeightIndex"};
#define NDEFAULT (sizeof DEFAULT_CHANNELS / sizeof DEFAULT_CHANNELS[0])
#define MAXROWS 512

typedef struct row {
    char name[40];
    char comp;          /* 'X', 'Y', 'Z' or 'S' (scalar) */
    ofm_diff d;
} row;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: ofm compare A.c3d B.c3d [--json] [--channels LIST]\n\n"
            "Compare the OFM outputs of two processed trials (ofm dynamic/process\n"
            "or Vicon): per channel and component the RMSE (deg), the largest\n"
            "|A - B| and the NRMSE = RMSE / range of B, over the frames where both\n"
            "are valid (matched by frame number), then the mean and the worst.\n\n"
            "options:\n"
            "  --channels LIST  comma-separated channels, with or without the side\n"
            "                   letter (HFTBA = LHFTBA and RHFTBA); default: TIBA,\n"
            "                   HFTBA, FFTBA, FFHFA, HXFFA, WFTBA, HFTFL, FETBA,\n"
            "                   ArchHeightIndex, then Plug-in Gait's PelvisAngles,\n"
            "                   HipAngles, KneeAngles, AnkleAngles,\n"
            "                   FootProgressAngles, AbsAnkleAngle: those present\n"
            "                   in both files\n"
            "  --json           machine-readable output\n"
            "  -h, --help       this help\n\n"
            "exit status: 0 ok, 2 usage, 3 i/o, 4 bad file, 5 no channel in common\n");
}

/* Component of a scalar channel holding its value (Vicon: Z, ours: X):
 * the first with any nonzero finite sample, -1 when none. */
static int scalar_comp(const double *x, size_t n)
{
    for (int k = 0; k < 3; k++)
        for (size_t f = 0; f < n; f++)
            if (isfinite(x[3 * f + k]) && x[3 * f + k] != 0)
                return k;
    return -1;
}

/* Compare one channel; appends rows. 1 when compared, 0 when absent in a
 * file, -1 on an error (message printed). */
static int compare_channel(const ofm_c3d *a, const ofm_c3d *b, const char *name, row *rows,
                           size_t *nrows)
{
    if (ofm_c3d_channel_index(a, name) < 0 || ofm_c3d_channel_index(b, name) < 0)
        return 0;
    ofm_error err;
    double *xa = ofm_c3d_channel(a, name, &err);
    double *xb = xa ? ofm_c3d_channel(b, name, &err) : NULL;
    if (!xa || !xb) {
        free(xa);
        cli_fail("compare", err.code ? err.code : OFM_ENOMEM, "%s: %s", name, err.msg);
        return -1;
    }
    int scalar = strstr(name, "ArchHeightIndex") != NULL ||
                 strstr(name, "AbsAnkleAngle") != NULL;
    int ka = scalar ? scalar_comp(xa, a->nframes) : 0;
    int kb = scalar ? scalar_comp(xb, b->nframes) : 0;
    for (int k = 0; k < (scalar ? 1 : 3) && *nrows < MAXROWS; k++) {
        row *r = &rows[(*nrows)++];
        snprintf(r->name, sizeof r->name, "%s", name);
        r->comp = scalar ? 'S' : "XYZ"[k];
        if (scalar && (ka < 0 || kb < 0)) {
            memset(&r->d, 0, sizeof r->d);
            r->d.rmse = r->d.range = r->d.nrmse = r->d.max_abs = NAN;
            continue;
        }
        /* a scalar may sit in different components: copy it to X */
        if (scalar) {
            for (size_t f = 0; f < a->nframes; f++)
                xa[3 * f] = xa[3 * f + (size_t)ka];
            for (size_t f = 0; f < b->nframes; f++)
                xb[3 * f] = xb[3 * f + (size_t)kb];
        }
        ofm_diff_series(xa, a->first_frame, a->nframes, xb, b->first_frame, b->nframes,
                        scalar ? 0 : k, &r->d);
        /* a reference that does not move (v1.1's hallux Z is 0 by
         * definition) has no range to normalise by */
        if (!(r->d.range > 1e-6))
            r->d.nrmse = NAN;
    }
    free(xa);
    free(xb);
    return 1;
}

/* " X" after a channel's name, nothing for a scalar (ArchHeightIndex has
 * no component). */
static const char *comp_suffix(const row *r)
{
    return r->comp == 'X' ? " X" : r->comp == 'Y' ? " Y" : r->comp == 'Z' ? " Z" : "";
}


static void json_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.9g", v);
    else
        fputs("null", f);
}

enum { C_JSON = 1, C_CHANNELS };

static const cli_opt compare_opts[] = {
    {"json", 0, CLI_FLAG, C_JSON},
    {"channels", 0, CLI_VALUE, C_CHANNELS},
};

typedef struct compare_args {
    const char *pa, *pb, *list;
    int json;
} compare_args;

static int compare_option(void *ctx, int id, const char *name, const char *v)
{
    compare_args *a = ctx;
    (void)name;
    if (id == C_JSON)
        a->json = 1;
    else if (id == C_CHANNELS)
        a->list = v;
    return 0;
}

static int compare_operand(void *ctx, const char *arg)
{
    compare_args *a = ctx;
    if (!a->pa)
        a->pa = arg;
    else if (!a->pb)
        a->pb = arg;
    else
        return cli_fail("compare", OFM_EUSAGE, "more than two files ('%s')", arg);
    return 0;
}

int cmd_compare(int argc, char **argv)
{
    compare_args ca = {NULL, NULL, NULL, 0};
    cli_cmd c = {"compare", compare_opts, sizeof compare_opts / sizeof compare_opts[0],
                 NULL, usage, compare_option, compare_operand, &ca, {0}, 0};
    int prc = cli_parse(&c, argc, argv);
    if (prc >= 0)
        return prc;
    const char *pa = ca.pa, *pb = ca.pb, *list = ca.list;
    int json = ca.json;
    if (!pa || !pb) {
        usage(stderr);
        return OFM_EUSAGE;
    }
    ofm_c3d *a = NULL, *b = NULL;
    ofm_error err;
    if (ofm_c3d_read(pa, &a, &err))
        return cli_fail("compare", err.code, "%s", err.msg);
    if (ofm_c3d_read(pb, &b, &err)) {
        ofm_c3d_free(a);
        return cli_fail("compare", err.code, "%s", err.msg);
    }
    static row rows[MAXROWS];
    size_t nrows = 0;
    int rc = 0, asked = 0;
    char names[64][40];
    size_t nnames = 0;
    if (list) {
        char buf[2048];
        snprintf(buf, sizeof buf, "%s", list);
        for (char *t = strtok(buf, ", "); t && nnames < 64; t = strtok(NULL, ", ")) {
            snprintf(names[nnames++], sizeof names[0], "%s", t);
            asked++;
        }
        if (!nnames)
            rc = cli_fail("compare", OFM_EUSAGE, "--channels: empty list");
    } else {
        for (size_t k = 0; k < NDEFAULT; k++)
            snprintf(names[nnames++], sizeof names[0], "%s", DEFAULT_CHANNELS[k]);
        for (int j = 0; j < OFM_PIG_NANGLES; j++)
            snprintf(names[nnames++], sizeof names[0], "%s", ofm_pig_angle_name(j));
    }
    for (size_t k = 0; !rc && k < nnames; k++) {
        const char *n = names[k];
        int sided = (n[0] == 'L' || n[0] == 'R') && ofm_c3d_channel_index(a, n) >= 0;
        int found = 0;
        if (sided) {
            int r = compare_channel(a, b, n, rows, &nrows);
            if (r < 0)
                rc = OFM_EFORMAT;
            found = r > 0;
        } else {
            for (int side = 0; !rc && side < 2; side++) {
                char full[48];
                snprintf(full, sizeof full, "%c%.39s", side ? 'R' : 'L', n);
                int r = compare_channel(a, b, full, rows, &nrows);
                if (r < 0)
                    rc = OFM_EFORMAT;
                found |= r > 0;
            }
        }
        if (!rc && !found && asked)
            rc = cli_fail("compare", OFM_EMODEL, "channel %s is not in both %s and %s", n, pa,
                          pb);
    }
    if (!rc && nrows == 0)
        rc = cli_fail("compare", OFM_EMODEL, "%s and %s have no OFM channel in common (nor a Plug-in Gait angle)", pa, pb);
    /* channels in common but no frame where both are valid: nothing was
     * compared, which must not read as a match */
    size_t ncompared = 0, frames = 0, nchannels = 0;
    const char *counted = "";
    for (size_t i = 0; !rc && i < nrows; i++) {
        if (rows[i].d.n == 0 || !isfinite(rows[i].d.rmse))
            continue;
        ncompared++;
        if (rows[i].d.n > frames)
            frames = rows[i].d.n;
        if (strcmp(rows[i].name, counted) != 0) /* a channel's rows are adjacent */
            nchannels++, counted = rows[i].name;
    }
    if (!rc && ncompared == 0)
        rc = cli_fail("compare", OFM_EMODEL, "%s and %s have %zu OFM channel(s) in common "
                      "but no frame where both are valid (A frames %ld-%ld, B frames "
                      "%ld-%ld)", pa, pb, nrows, (long)a->first_frame,
                      (long)(a->first_frame + (long)a->nframes - (a->nframes > 0)),
                      (long)b->first_frame,
                      (long)(b->first_frame + (long)b->nframes - (b->nframes > 0)));
    if (rc) {
        ofm_c3d_free(a);
        ofm_c3d_free(b);
        return rc;
    }
    /* mean and worst over the compared components */
    double srm = 0, snr = 0, wrm = -1, wnr = -1;
    size_t nrm = 0, nnr = 0, iw = 0, inw = 0;
    for (size_t i = 0; i < nrows; i++) {
        if (isfinite(rows[i].d.rmse)) {
            srm += rows[i].d.rmse;
            nrm++;
            if (rows[i].d.rmse > wrm) {
                wrm = rows[i].d.rmse;
                iw = i;
            }
        }
        if (isfinite(rows[i].d.nrmse)) {
            snr += rows[i].d.nrmse;
            nnr++;
            if (rows[i].d.nrmse > wnr) {
                wnr = rows[i].d.nrmse;
                inw = i;
            }
        }
    }
    double mrm = nrm ? srm / (double)nrm : NAN, mnr = nnr ? snr / (double)nnr : NAN;
    if (json) {
        printf("{\"a\": ");
        ofm_json_string(stdout, pa);
        printf(", \"b\": ");
        ofm_json_string(stdout, pb);
        printf(", \"channels\": [");
        for (size_t i = 0; i < nrows; i++) {
            const row *r = &rows[i];
            char comp[2] = {r->comp == 'S' ? 0 : r->comp, 0};
            printf("%s\n  {\"name\": ", i ? "," : "");
            ofm_json_string(stdout, r->name);
            printf(", \"component\": ");
            if (comp[0])
                ofm_json_string(stdout, comp);
            else
                printf("null");
            printf(", \"frames\": %zu, \"rmse\": ", r->d.n);
            json_num(stdout, r->d.rmse);
            printf(", \"max_abs\": ");
            json_num(stdout, r->d.max_abs);
            printf(", \"range_b\": ");
            json_num(stdout, r->d.range);
            printf(", \"nrmse\": ");
            json_num(stdout, r->d.nrmse);
            printf("}");
        }
        printf("\n], \"channels_compared\": %zu, \"components_compared\": %zu, "
               "\"frames_compared\": %zu, \"mean_rmse\": ", nchannels, ncompared, frames);
        json_num(stdout, mrm);
        printf(", \"mean_nrmse\": ");
        json_num(stdout, mnr);
        printf(", \"worst_rmse\": ");
        if (wrm >= 0) {
            printf("{\"name\": ");
            ofm_json_string(stdout, rows[iw].name);
            if (rows[iw].comp == 'S')
                printf(", \"component\": null, \"rmse\": ");
            else
                printf(", \"component\": \"%c\", \"rmse\": ", rows[iw].comp);
            json_num(stdout, wrm);
            printf("}");
        } else {
            printf("null");
        }
        printf(", \"worst_nrmse\": ");
        if (wnr >= 0) {
            printf("{\"name\": ");
            ofm_json_string(stdout, rows[inw].name);
            if (rows[inw].comp == 'S')
                printf(", \"component\": null, \"nrmse\": ");
            else
                printf(", \"component\": \"%c\", \"nrmse\": ", rows[inw].comp);
            json_num(stdout, wnr);
            printf("}");
        } else {
            printf("null");
        }
        printf("}\n");
    } else {
        printf("A = %s\nB = %s (reference: NRMSE = RMSE / range of B)\n", pa, pb);
        cli_reruns_note(stdout, "A", a, pa); /* Vicon's re-runs, archive.h */
        cli_reruns_note(stdout, "B", b, pb);
        putchar('\n');
        char n1[CLI_NUM_SIZE], n2[CLI_NUM_SIZE], n3[CLI_NUM_SIZE];
        printf("%-22s %-4s %6s %12s %12s %10s\n", "channel", "comp", "frames", "RMSE",
               "max|A-B|", "NRMSE");
        for (size_t i = 0; i < nrows; i++) {
            const row *r = &rows[i];
            printf("%-22s %-4c %6zu %12s %12s %10s\n", r->name, r->comp == 'S' ? '-' : r->comp,
                   r->d.n, cli_fmt_num(n1, r->d.rmse, 6), cli_fmt_num(n2, r->d.max_abs, 6),
                   cli_fmt_num(n3, r->d.nrmse, 6));
        }
        printf("\ncompared %zu channel(s) (%zu component(s)) over %zu frame(s)\n", nchannels,
               ncompared, frames);
        printf("mean RMSE %s   mean NRMSE %s\n", cli_fmt_num(n1, mrm, 6),
               cli_fmt_num(n2, mnr, 6));
        if (wrm >= 0)
            printf("worst RMSE  %s (%s%s)\n", cli_fmt_num(n1, wrm, 6), rows[iw].name,
                   comp_suffix(&rows[iw]));
        if (wnr >= 0)
            printf("worst NRMSE %s (%s%s)\n", cli_fmt_num(n1, wnr, 6), rows[inw].name,
                   comp_suffix(&rows[inw]));
    }
    ofm_c3d_free(a);
    ofm_c3d_free(b);
    return 0;
}
