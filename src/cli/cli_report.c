/*
 * cli_report.c — `ofm report OUT.c3d... -o report.html [--norms BAND]
 * [--title T] [--allow-version-mismatch] [--points N]`: the clinical foot
 * report of a session as one self-contained HTML page (ofm/report.h).
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"
#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "ofm/error.h"
#include "ofm/report.h"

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
    char session[4096]; /* the trials' folder */
    ofm_cycles *s = cli_load_cycles(cmd, files, nfiles, npoints, session, sizeof session, &rc);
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
            cli_eprintf("ofm %s: warning: %s\n", cmd, note);
        else if (band && !band->version && s->version && ofm_band_has_ofm(band))
            cli_eprintf("ofm %s: warning: %s records no model version: it may be of "
                        "another one than the trials' v%s (v1.0 and v1.1 differ in TIBA, "
                        "HXFFA and the hindfoot-flat case)\n", cmd, norms,
                        s->version == OFM_V1_1 ? "1.1" : "1.0");
        ofm_report_opts o = {title, session, band, note};
        if (ofm_report_write(s, &o, out, &err) != OFM_OK)
            rc = cli_fail(cmd, err.code, "%s", err.msg);
        if (!rc && s->ncycles == 0)
            cli_eprintf("ofm %s: warning: %s: no gait cycle (the trials "
                            "need foot strike events; ofm events adds "
                            "them)\n", cmd, out);
    }
    ofm_cycles_free(s);
    ofm_band_free(band);
    return rc;
}

enum { R_OUTPUT = 1, R_NORMS, R_TITLE, R_ALLOW, R_POINTS };

static const cli_opt report_table[] = {
    {"output", 'o', CLI_VALUE, R_OUTPUT},
    {"norms", 0, CLI_VALUE, R_NORMS},
    {"title", 0, CLI_VALUE, R_TITLE},
    {"allow-version-mismatch", 0, CLI_FLAG, R_ALLOW},
    {"points", 0, CLI_VALUE, R_POINTS},
};

typedef struct report_args {
    const char *out, *norms, *title;
    int allow;
    size_t npoints;
    char **files;
    int nfiles;
} report_args;

static int report_option(void *ctx, int id, const char *name, const char *v)
{
    report_args *a = ctx;
    (void)name;
    switch (id) {
    case R_OUTPUT: a->out = v; break;
    case R_NORMS: a->norms = v; break;
    case R_TITLE: a->title = v; break;
    case R_ALLOW: a->allow = 1; break;
    case R_POINTS: return cli_parse_points("report", v, &a->npoints);
    }
    return 0;
}

static int report_operand(void *ctx, const char *arg)
{
    report_args *a = ctx;
    a->files[a->nfiles++] = (char *)arg;
    return 0;
}

int cmd_report(int argc, char **argv)
{
    report_args a = {NULL, NULL, NULL, 0, OFM_CYCLE_POINTS, NULL, 0};
    a.files = calloc((size_t)argc + 1, sizeof *a.files);
    if (!a.files)
        return cli_fail("report", OFM_ENOMEM, "out of memory");
    cli_cmd c = {"report", report_table,
                 sizeof report_table / sizeof report_table[0], NULL,
                 report_usage, report_option, report_operand, &a, {0}, 0};
    int rc = cli_parse(&c, argc, argv);
    if (rc >= 0) {
        free(a.files);
        return rc;
    }
    rc = 0;
    if (a.nfiles < 1 || !a.out) {
        report_usage(stderr);
        free(a.files);
        return OFM_EUSAGE;
    }
    const char *ins[1] = {a.norms};
    const char *outs[1] = {a.out};
    rc = cli_check_outputs("report", outs, 1, (const char *const *)a.files,
                           (size_t)a.nfiles);
    if (!rc && a.norms)
        rc = cli_check_outputs("report", outs, 1, ins, 1);
    if (!rc)
        rc = cli_write_report("report", a.files, a.nfiles, a.out, a.norms,
                              a.title, a.allow, a.npoints);
    free(a.files);
    return rc;
}
