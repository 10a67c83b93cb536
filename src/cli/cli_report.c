/*
 * cli_report.c — `ofm report OUT.c3d... -o report.html [--norms BAND]
 * [--title T] [--allow-version-mismatch] [--points N]`: the clinical foot
 * report of a session as one self-contained HTML page (ofm/report.h).
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "ofm/error.h"
#include "ofm/report.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void report_usage(FILE *f)
{
    fputs("usage: ofm report OUT.c3d... -o report.html [options]\n"
          "\n"
          "The clinical foot report of a session: one self-contained HTML\n"
          "page (inline SVG and CSS, no scripts, no network) with the\n"
          "patient and session, the OFM panel grid (mean +/- 1 SD per side,\n"
          "left red, right green, the normative band grey behind, foot off\n"
          "dashed), the discrete and spatio-temporal values, data quality and\n"
          "the model version and options. A browser prints it to PDF one page\n"
          "per section. The trials need foot strike events (ofm events).\n"
          "\n"
          "options:\n"
          "  -o, --output FILE          the report (.html)\n"
          "  --norms BAND               a band from ofm norms build (.csv) or a\n"
          "                             Polygon .gcd normal file\n"
          "  --allow-version-mismatch   draw a band of the other model version\n"
          "                             (the report then says so)\n"
          "  --title TEXT               the page title\n"
          "  --points N                 points per cycle (default 101)\n"
          "  -h, --help                 this help\n",
          f);
}

/* The folder of path ("." when none), into buf. */
static void folder_of(const char *path, char *buf, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(buf, size, ".");
        return;
    }
    snprintf(buf, size, "%.*s", (int)(slash - path), path);
}

int cli_write_report(const char *cmd, char **files, int nfiles,
                     const char *out, const char *norms, const char *title,
                     int allow_mismatch, size_t npoints)
{
    int rc = 0;
    ofm_band *band = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (norms && ofm_band_read(norms, &band, &err) != OFM_OK)
        return cli_fail(cmd, err.code, "%s", err.msg);
    ofm_cycles *s = cli_load_cycles(cmd, files, nfiles, npoints, &rc);
    if (!s) {
        ofm_band_free(band);
        return rc;
    }
    char note[512] = "";
    if (band && ofm_band_check_version(band, s->version, allow_mismatch, note,
                                       sizeof note, &err) != OFM_OK) {
        rc = cli_fail(cmd, err.code, "%s", err.msg);
    } else {
        if (note[0])
            fprintf(stderr, "ofm %s: warning: %s\n", cmd, note);
        char session[1024];
        folder_of(files[0], session, sizeof session);
        ofm_report_opts o = {title, session, band, note};
        cli_signals sig;
        cli_signals_hold(&sig);
        if (ofm_report_write(s, &o, out, &err) != OFM_OK)
            rc = cli_fail(cmd, err.code, "%s", err.msg);
        cli_signals_release(&sig);
        if (!rc && s->ncycles == 0)
            fprintf(stderr, "ofm %s: warning: %s: no gait cycle (the trials "
                            "need foot strike events; ofm events adds "
                            "them)\n", cmd, out);
    }
    ofm_cycles_free(s);
    ofm_band_free(band);
    return rc;
}

int cmd_report(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},
        {"norms", required_argument, NULL, 'n'},
        {"title", required_argument, NULL, 't'},
        {"allow-version-mismatch", no_argument, NULL, 'a'},
        {"points", required_argument, NULL, 'p'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    const char *out = NULL, *norms = NULL, *title = NULL;
    int allow = 0, ch;
    size_t npoints = OFM_CYCLE_POINTS;
    optind = 1;
    opterr = 0;
    while ((ch = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (ch) {
        case 'o': out = optarg; break;
        case 'n': norms = optarg; break;
        case 't': title = optarg; break;
        case 'a': allow = 1; break;
        case 'p':
            if (cli_parse_points("report", optarg, &npoints))
                return OFM_EUSAGE;
            break;
        case 'h': report_usage(stdout); return 0;
        default:
            return cli_fail("report", OFM_EUSAGE,
                            "unknown option '%s' (or missing value); see ofm "
                            "report --help", argv[optind - 1]);
        }
    }
    char **files = argv + optind;
    int nfiles = argc - optind;
    if (nfiles < 1 || !out) {
        report_usage(stderr);
        return OFM_EUSAGE;
    }
    const char *ins[1] = {norms};
    const char *outs[1] = {out};
    int rc = cli_check_outputs("report", outs, 1, (const char *const *)files,
                               (size_t)nfiles);
    if (!rc && norms)
        rc = cli_check_outputs("report", outs, 1, ins, 1);
    if (rc)
        return rc;
    return cli_write_report("report", files, nfiles, out, norms, title, allow,
                            npoints);
}
