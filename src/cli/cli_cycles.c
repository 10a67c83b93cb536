/*
 * cli_cycles.c — `ofm cycles OUT.c3d... -o cycles.csv [--discrete FILE]
 * [--json] [--points N]`: the gait cycles of processed trials as a tidy
 * long table (ofm/cycles.h does the work).
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"
#include "ofm/c3d.h"
#include "ofm/cycles.h"
#include "ofm/error.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void cycles_usage(FILE *f)
{
    fputs("usage: ofm cycles OUT.c3d... -o cycles.csv [options]\n"
          "\n"
          "Cut processed walking trials into gait cycles (foot strike to the\n"
          "next foot strike of the same side, from the files' EVENT group)\n"
          "and time-normalise every OFM angle and ArchHeightIndex to 0-100 %.\n"
          "Writes a tidy long table with the columns\n"
          "  trial,side,cycle,channel,component,percent,value\n"
          "(empty value where invalid; nothing is interpolated across a gap).\n"
          "\n"
          "options:\n"
          "  -o, --output FILE    the cycles table (CSV; - for standard output)\n"
          "  --discrete FILE      discrete values per cycle (at foot strike,\n"
          "                       at foot off, min/max/range in stance and\n"
          "                       swing), stride time, cadence, stance %, and\n"
          "                       their mean and SD per side\n"
          "  --json               a summary (cycles, events, exclusions,\n"
          "                       spatio-temporal means) on standard output\n"
          "  --points N           points per cycle (default 101)\n"
          "  -h, --help           this help\n",
          f);
}

ofm_cycles *cli_load_cycles(const char *cmd, char **files, int nfiles,
                            size_t npoints, char *folder, size_t folder_size, int *rc)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_cycles *s = ofm_cycles_new(npoints, &err);
    if (!s) {
        *rc = cli_fail(cmd, err.code, "%s", err.msg);
        return NULL;
    }
    int r = ofm_cycles_add_files(s, (const char *const *)files, (size_t)nfiles, folder,
                                 folder_size, &err);
    if (r != OFM_OK) {
        *rc = cli_fail(cmd, r, "%s", err.msg);
        ofm_cycles_free(s);
        return NULL;
    }
    if (ofm_cycles_compute_means(s, &err) != OFM_OK) {
        *rc = cli_fail(cmd, err.code, "%s", err.msg);
        ofm_cycles_free(s);
        return NULL;
    }
    *rc = 0;
    return s;
}

int cli_parse_points(const char *cmd, const char *arg, size_t *out)
{
    char *end;
    long v = strtol(arg, &end, 10);
    if (*arg == '\0' || *end != '\0' || v < 2 || v > OFM_CYCLE_MAX_POINTS)
        return cli_fail(cmd, OFM_EUSAGE,
                        "--points must be a whole number from 2 to %d, not "
                        "'%s'", OFM_CYCLE_MAX_POINTS, arg);
    *out = (size_t)v;
    return 0;
}

enum { C_OUTPUT = 1, C_DISCRETE, C_JSON, C_POINTS };

static const cli_opt cycles_table[] = {
    {"output", 'o', CLI_VALUE, C_OUTPUT},
    {"discrete", 0, CLI_VALUE, C_DISCRETE},
    {"json", 0, CLI_FLAG, C_JSON},
    {"points", 0, CLI_VALUE, C_POINTS},
};

typedef struct cycles_args {
    const char *out, *disc;
    int json;
    size_t npoints;
    char **files;
    int nfiles;
} cycles_args;

static int cycles_option(void *ctx, int id, const char *name, const char *v)
{
    cycles_args *a = ctx;
    (void)name;
    switch (id) {
    case C_OUTPUT: a->out = v; break;
    case C_DISCRETE: a->disc = v; break;
    case C_JSON: a->json = 1; break;
    case C_POINTS: return cli_parse_points("cycles", v, &a->npoints);
    }
    return 0;
}

static int cycles_operand(void *ctx, const char *arg)
{
    cycles_args *a = ctx;
    a->files[a->nfiles++] = (char *)arg;
    return 0;
}

int cmd_cycles(int argc, char **argv)
{
    cycles_args a = {NULL, NULL, 0, OFM_CYCLE_POINTS, NULL, 0};
    a.files = calloc((size_t)argc + 1, sizeof *a.files);
    if (!a.files)
        return cli_fail("cycles", OFM_ENOMEM, "out of memory");
    cli_cmd c = {"cycles", cycles_table,
                 sizeof cycles_table / sizeof cycles_table[0], NULL,
                 cycles_usage, cycles_option, cycles_operand, &a, {0}, 0};
    int rc = cli_parse(&c, argc, argv);
    if (rc >= 0) {
        free(a.files);
        return rc;
    }
    rc = 0;
    int to_stdout = (a.out && !strcmp(a.out, "-")) +
                    (a.disc && !strcmp(a.disc, "-")) + a.json;
    if (to_stdout > 1) {
        free(a.files);
        return cli_fail("cycles", OFM_EUSAGE, "only one of -o -, --discrete - "
                        "and --json can go to standard output");
    }
    if (a.nfiles < 1 || (!a.out && !a.disc && !a.json)) {
        cycles_usage(stderr);
        free(a.files);
        return OFM_EUSAGE;
    }
    const char *outs[2] = {a.out, a.disc};
    rc = cli_check_outputs("cycles", outs, 2, (const char *const *)a.files,
                           (size_t)a.nfiles);
    ofm_cycles *s = rc ? NULL
                       : cli_load_cycles("cycles", a.files, a.nfiles,
                                         a.npoints, NULL, 0, &rc);
    if (!s) {
        free(a.files);
        return rc;
    }
    ofm_error err;
    ofm_error_clear(&err);
    /* "-": standard output (one of the three at most) */
    if (a.out && !strcmp(a.out, "-"))
        ofm_cycles_print_csv(s, stdout);
    else if (a.out && ofm_cycles_write_csv(s, a.out, &err) != OFM_OK)
        rc = cli_fail("cycles", err.code, "%s", err.msg);
    if (!rc && a.disc && !strcmp(a.disc, "-"))
        ofm_cycles_print_discrete_csv(s, stdout);
    else if (!rc && a.disc &&
             ofm_cycles_write_discrete_csv(s, a.disc, &err) != OFM_OK)
        rc = cli_fail("cycles", err.code, "%s", err.msg);
    /* a failed write to standard output is reported once, by main.c */
    if (!rc && a.json)
        ofm_cycles_write_json(s, stdout);
    if (!rc && s->ncycles == 0)
        cli_eprintf("ofm cycles: warning: no gait cycle (the files need "
                        "two foot strikes of a side; ofm events adds them)\n");
    for (size_t i = 0; !rc && i < s->nexcluded; i++) {
        const ofm_cycle_exclusion *x = &s->excluded[i];
        const ofm_cycle *cy = &s->cycles[x->cycle];
        cli_eprintf("ofm cycles: %s %s cycle %d left out of the %s mean: "
                        "%s\n", s->trials[cy->trial].name,
                cy->side == OFM_LEFT ? "Left" : "Right", cy->number,
                ofm_cycle_channel_name(x->channel), x->reason);
    }
    ofm_cycles_free(s);
    free(a.files);
    return rc;
}
