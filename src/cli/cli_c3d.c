/*
 * cli_c3d.c — `ofm c3d`: inspect, export or copy a C3D file.
 *
 *   ofm c3d info FILE [--json]
 *   ofm c3d export FILE -o OUT.csv      (OUT "-" = standard output)
 *   ofm c3d copy IN OUT
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "model/outfile.h"
#include "util/text.h"

#include "ofm/c3d.h"
#include "ofm/error.h"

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

/* Read path; a warning (file read only in part) goes to stderr unless the
 * caller reports it itself (info). */
static int load(const char *path, ofm_c3d **c, int warn)
{
    ofm_error err;
    int rc = ofm_c3d_read(path, c, &err);
    if (rc)
        return cli_fail("c3d", rc, "%s", err.msg);
    if (warn && ofm_c3d_warning(*c)[0]) {   /* read, but not as stored */
        fputs("ofm c3d: warning: ", stderr);
        ofm_text_fputs(ofm_c3d_warning(*c), stderr);
        fputc('\n', stderr);
    }
    return 0;
}

static int cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            fputs(usage_text, stdout);
            return 0;
        }
        if (strcmp(argv[i], "--json") == 0)
            json = 1;
        else if (argv[i][0] == '-' && argv[i][1])
            return usage_err("unknown option '%s'", argv[i]);
        else if (!path)
            path = argv[i];
        else
            return usage_err("unexpected argument '%s'", argv[i]);
    }
    if (!path)
        return usage_err("%s", "info needs a FILE");
    ofm_c3d *c;
    int rc = load(path, &c, 0);
    if (rc)
        return rc;
    rc = ofm_c3d_describe(c, path, json, stdout);
    ofm_c3d_free(c);
    return fflush(stdout) == 0 && rc == 0 ? 0 : OFM_EIO;
}

/* ---- export ------------------------------------------------------------------ */

static int cmd_export(int argc, char **argv)
{
    const char *path = NULL, *out = NULL;
    for (int i = 1; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            fputs(usage_text, stdout);
            return 0;
        }
        if (strcmp(argv[i], "-o") == 0 || strcmp(argv[i], "--output") == 0) {
            if (++i >= argc)
                return usage_err("%s needs a file name", argv[i - 1]);
            out = argv[i];
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return usage_err("unknown option '%s'", argv[i]);
        } else if (!path) {
            path = argv[i];
        } else {
            return usage_err("unexpected argument '%s'", argv[i]);
        }
    }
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
        rc = ofm_c3d_write_csv(c, stdout);
        if (fflush(stdout) != 0)
            rc = OFM_EIO;
        ofm_c3d_free(c);
        return rc ? cli_fail("c3d", rc, "cannot write to standard output") : 0;
    }
    /* temporary file in the same folder, renamed into place; signals wait
     * until the rename is done, so no temporary file is left behind */
    outfile of;
    ofm_error err;
    ofm_error_clear(&err);
    cli_signals held;
    cli_signals_hold(&held);
    rc = outfile_open(&of, out, &err);
    if (rc == OFM_OK) {
        rc = ofm_c3d_write_csv(c, of.f);
        if (rc)
            outfile_abort(&of);
        else
            rc = outfile_commit(&of, &err);
    }
    cli_signals_release(&held);
    ofm_c3d_free(c);
    if (rc)
        return cli_fail("c3d", rc, "%s", err.msg[0] ? err.msg : "cannot write CSV");
    return 0;
}

/* ---- copy ----------------------------------------------------------------------- */

static int cmd_copy(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    for (int i = 1; i < argc; i++) {
        if (cli_is_help(argv[i])) {
            fputs(usage_text, stdout);
            return 0;
        }
        if (argv[i][0] == '-' && argv[i][1])
            return usage_err("unknown option '%s'", argv[i]);
        if (!in)
            in = argv[i];
        else if (!out)
            out = argv[i];
        else
            return usage_err("unexpected argument '%s'", argv[i]);
    }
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
    cli_signals held;
    cli_signals_hold(&held);
    rc = ofm_c3d_write(c, out, &err);
    cli_signals_release(&held);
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
    if (strcmp(argv[1], "info") == 0)
        return cmd_info(argc - 1, argv + 1);
    if (strcmp(argv[1], "export") == 0)
        return cmd_export(argc - 1, argv + 1);
    if (strcmp(argv[1], "copy") == 0)
        return cmd_copy(argc - 1, argv + 1);
    return usage_err("unknown sub-command '%s'", argv[1]);
}
