/*
 * cli_norms.c — `ofm norms build CONTROL_OUTPUTS... -o band.csv|band.gcd
 * [--points N]`: a normative band (mean +/- 1 SD per channel, component
 * and % of the gait cycle) from a lab's processed control trials
 * (ofm/bands.h does the work).
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"
#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "ofm/error.h"
#include "util/paths.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void norms_usage(FILE *f)
{
    fputs("usage: ofm norms build CONTROL.c3d... -o band.csv [options]\n"
          "\n"
          "Build a normative band from processed control trials with foot\n"
          "strike events: mean and SD per channel, component and % of the\n"
          "gait cycle, both sides pooled. The CSV (docs/gait.md) records the\n"
          "model version, the options and the numbers of subjects (by\n"
          "SUBJECTS:NAMES, else by folder), trials and cycles; a name ending\n"
          "in .gcd writes Polygon's .gcd text format instead.\n"
          "\n"
          "options:\n"
          "  -o, --output FILE   band.csv or band.gcd\n"
          "  --points N          points per cycle (default 101)\n"
          "  -h, --help          this help\n",
          f);
}

static int ends_gcd(const char *p)
{
    size_t n = strlen(p);
    return n >= 4 && (strcmp(p + n - 4, ".gcd") == 0 ||
                      strcmp(p + n - 4, ".GCD") == 0);
}

enum { N_OUTPUT = 1, N_POINTS };

static const cli_opt norms_table[] = {
    {"output", 'o', CLI_VALUE, N_OUTPUT},
    {"points", 0, CLI_VALUE, N_POINTS},
};

typedef struct norms_args {
    const char *out;
    size_t npoints;
    char **files;
    int nfiles;
} norms_args;

static int norms_option(void *ctx, int id, const char *name, const char *v)
{
    norms_args *a = ctx;
    (void)name;
    if (id == N_OUTPUT)
        a->out = v;
    else if (id == N_POINTS)
        return cli_parse_points("norms", v, &a->npoints);
    return 0;
}

static int norms_operand(void *ctx, const char *arg)
{
    norms_args *a = ctx;
    a->files[a->nfiles++] = (char *)arg;
    return 0;
}

static int norms_build(norms_args *a);

int cmd_norms(int argc, char **argv)
{
    if (argc >= 2 && cli_is_help(argv[1])) {
        norms_usage(stdout);
        return 0;
    }
    if (argc < 2 || strcmp(argv[1], "build") != 0) {
        if (argc < 2) {
            norms_usage(stderr);
            return OFM_EUSAGE;
        }
        return cli_fail("norms", OFM_EUSAGE, "unknown action '%s' (only: "
                        "build); see ofm norms --help", argv[1]);
    }
    norms_args a = {NULL, OFM_CYCLE_POINTS, NULL, 0};
    a.files = calloc((size_t)argc + 1, sizeof *a.files);
    if (!a.files)
        return cli_fail("norms", OFM_ENOMEM, "out of memory");
    cli_cmd c = {"norms build", norms_table,
                 sizeof norms_table / sizeof norms_table[0], NULL, norms_usage,
                 norms_option, norms_operand, &a, {0}, 0};
    int rc = cli_parse(&c, argc - 1, argv + 1);
    if (rc < 0)
        rc = norms_build(&a);
    free(a.files);
    return rc;
}

static int norms_build(norms_args *a)
{
    const char *out = a->out;
    char **files = a->files;
    int nfiles = a->nfiles;
    size_t npoints = a->npoints;
    if (nfiles < 1 || !out) {
        norms_usage(stderr);
        return OFM_EUSAGE;
    }
    const char *outs[1] = {out};
    int rc = cli_check_outputs("norms", outs, 1, (const char *const *)files,
                               (size_t)nfiles);
    if (rc)
        return rc;
    ofm_cycles *s = cli_load_cycles("norms", files, nfiles, npoints, NULL, 0, &rc);
    if (!s)
        return rc;
    /* subjects without SUBJECTS:NAMES are told apart by their canonical
     * folder (any spelling, any separator) */
    ofm_error err;
    ofm_error_clear(&err);
    ofm_path_names pn;
    char **dirs = calloc((size_t)nfiles, sizeof *dirs);
    if (ofm_path_names_make((const char *const *)files, (size_t)nfiles, &pn, &err) != OFM_OK)
        rc = cli_fail("norms", err.code, "%s", err.msg);
    else if (!dirs)
        rc = cli_fail("norms", OFM_ENOMEM, "out of memory");
    for (int i = 0; i < nfiles && !rc; i++) {
        char dir[4096];
        ofm_path_dir(pn.canon[i], dir, sizeof dir);
        if (!(dirs[i] = strdup(dir)))
            rc = cli_fail("norms", OFM_ENOMEM, "out of memory");
    }
    ofm_path_names_free(&pn);
    ofm_band *b = NULL;
    if (!rc && ofm_band_from_cycles(s, (const char *const *)dirs, &b, &err))
        rc = cli_fail("norms", err.code, "%s", err.msg);
    if (!rc) {
        int w = ends_gcd(out) ? ofm_band_write_gcd(b, out, &err)
                              : ofm_band_write_csv(b, out, &err);
        char gaps[512];
        size_t ngaps = ends_gcd(out) ? ofm_band_gcd_left_out(b, gaps, sizeof gaps) : 0;
        if (!w && ngaps)
            cli_eprintf("ofm norms: warning: %s: %zu curve(s) left out, a point of each "
                        "without a value (no cycle has it), which .gcd cannot say (the "
                        ".csv band keeps them): %s\n", out, ngaps, gaps);
        if (w)
            rc = cli_fail("norms", err.code, "%s", err.msg);
        else
            cli_eprintf("ofm norms: %s: %s, %zu subjects, %zu "
                            "trials, %zu cycles\n", out,
                    b->version == OFM_V1_1   ? "model v1.1"
                    : b->version == OFM_V1_0 ? "model v1.0"
                                             : "Plug-in Gait alone (no OFM version)",
                    b->nsubjects, b->ntrials, b->ncycles);
    }
    for (size_t i = 0; !rc && i < s->nexcluded; i++) {
        const ofm_cycle_exclusion *x = &s->excluded[i];
        const ofm_cycle *cy = &s->cycles[x->cycle];
        cli_eprintf("ofm norms: %s %s cycle %d left out of %s: %s\n",
                s->trials[cy->trial].name,
                cy->side == OFM_LEFT ? "Left" : "Right", cy->number,
                ofm_cycle_channel_name(x->channel), x->reason);
    }
    for (int i = 0; dirs && i < nfiles; i++)
        free(dirs[i]);
    free(dirs);
    ofm_band_free(b);
    ofm_cycles_free(s);
    return rc;
}
