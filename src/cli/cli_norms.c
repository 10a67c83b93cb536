/*
 * cli_norms.c — `ofm norms build CONTROL_OUTPUTS... -o band.csv|band.gcd
 * [--points N]`: a normative band (mean +/- 1 SD per channel, component
 * and % of the gait cycle) from a lab's processed control trials
 * (ofm/bands.h does the work).
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "ofm/error.h"

#include <getopt.h>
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

int cmd_norms(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},
        {"points", required_argument, NULL, 'p'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    if (argc >= 2 && cli_is_help(argv[1])) {
        norms_usage(stdout);
        return 0;
    }
    if (argc < 2 || strcmp(argv[1], "build") != 0) {
        norms_usage(stderr);
        return argc < 2 ? OFM_EUSAGE
                        : cli_fail("norms", OFM_EUSAGE, "unknown action '%s' "
                                   "(only: build)", argv[1]);
    }
    argc--;
    argv++;
    const char *out = NULL;
    size_t npoints = OFM_CYCLE_POINTS;
    int ch;
    optind = 1;
    opterr = 0;
    while ((ch = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (ch) {
        case 'o': out = optarg; break;
        case 'p':
            if (cli_parse_points("norms", optarg, &npoints))
                return OFM_EUSAGE;
            break;
        case 'h': norms_usage(stdout); return 0;
        default:
            return cli_fail("norms", OFM_EUSAGE,
                            "unknown option '%s' (or missing value); see ofm "
                            "norms --help", argv[optind - 1]);
        }
    }
    char **files = argv + optind;
    int nfiles = argc - optind;
    if (nfiles < 1 || !out) {
        norms_usage(stderr);
        return OFM_EUSAGE;
    }
    const char *outs[1] = {out};
    int rc = cli_check_outputs("norms", outs, 1, (const char *const *)files,
                               (size_t)nfiles);
    if (rc)
        return rc;
    ofm_cycles *s = cli_load_cycles("norms", files, nfiles, npoints, &rc);
    if (!s)
        return rc;
    /* subjects without SUBJECTS:NAMES are told apart by folder */
    char **dirs = calloc((size_t)nfiles, sizeof *dirs);
    if (!dirs) {
        ofm_cycles_free(s);
        return cli_fail("norms", OFM_ENOMEM, "out of memory");
    }
    for (int i = 0; i < nfiles && !rc; i++) {
        dirs[i] = strdup(files[i]);
        if (!dirs[i]) {
            rc = cli_fail("norms", OFM_ENOMEM, "out of memory");
            break;
        }
        char *slash = strrchr(dirs[i], '/');
        if (slash)
            *slash = '\0';
        else
            dirs[i][0] = '\0';
    }
    ofm_band *b = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (!rc && ofm_band_from_cycles(s, (const char *const *)dirs, &b, &err))
        rc = cli_fail("norms", err.code, "%s", err.msg);
    if (!rc) {
        cli_signals sig;
        cli_signals_hold(&sig);
        int w = ends_gcd(out) ? ofm_band_write_gcd(b, out, &err)
                              : ofm_band_write_csv(b, out, &err);
        cli_signals_release(&sig);
        if (w)
            rc = cli_fail("norms", err.code, "%s", err.msg);
        else
            fprintf(stderr, "ofm norms: %s: model v%s, %zu subjects, %zu "
                            "trials, %zu cycles\n", out,
                    b->version == OFM_V1_1 ? "1.1" : "1.0", b->nsubjects,
                    b->ntrials, b->ncycles);
    }
    for (size_t i = 0; !rc && i < s->nexcluded; i++) {
        const ofm_cycle_exclusion *x = &s->excluded[i];
        const ofm_cycle *cy = &s->cycles[x->cycle];
        fprintf(stderr, "ofm norms: %s %s cycle %d left out of %s: %s\n",
                s->trials[cy->trial].name,
                cy->side == OFM_LEFT ? "Left" : "Right", cy->number,
                ofm_cycle_channel_name(x->channel), x->reason);
    }
    for (int i = 0; i < nfiles; i++)
        free(dirs[i]);
    free(dirs);
    ofm_band_free(b);
    ofm_cycles_free(s);
    return rc;
}
