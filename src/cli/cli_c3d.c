/*
 * cli_c3d.c — `ofm c3d`: inspect, export or copy a C3D file.
 *
 *   ofm c3d info FILE [--json]
 *   ofm c3d export FILE -o OUT.csv      (OUT "-" = standard output)
 *   ofm c3d copy IN OUT
 */
#include "cli/cli.h"
#include "cli/cli_opt.h"
#include "cli/cli_common.h"
#include "util/outfile.h"
#include "util/text.h"

#include "ofm/c3d.h"
#include "ofm/error.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const usage_text =
    "usage: ofm c3d info FILE [--json]\n"
    "       ofm c3d export FILE -o OUT.csv\n"
    "       ofm c3d copy IN OUT [--z-up]\n"
    "\n"
    "info    points, frames, rates, analog channels, processor, data format,\n"
    "        labels, events and parameter groups; --json for a JSON object\n"
    "export  wide CSV: frame, then <label>_X,<label>_Y,<label>_Z per point in\n"
    "        file order; invalid samples are empty cells (-o - = stdout)\n"
    "copy    read IN and write it back as an Intel float C3D file OUT; --z-up\n"
    "        first turns a lab whose vertical is not +Z (the pelvis markers\n"
    "        above the feet along Y, say) so that it is, as the models need\n"
    "        (markers and FORCE_PLATFORM:CORNERS, exactly: axes permuted)\n";

static int usage_err(const char *fmt, const char *arg)
{
    cli_eprintf("ofm c3d: ");
    cli_eprintf(fmt, arg);
    cli_eprintf(" (ofm c3d --help)\n");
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

/* info, export and copy share one option table and one parse. */
enum { X_JSON = 1, X_OUTPUT, X_ZUP };

typedef struct sub_args {
    const char *name;         /* "info", "export", "copy" */
    const char *operand[2];   /* FILE, or IN OUT */
    size_t noperands, max_operands;
    const char *out;          /* export -o */
    int json;                 /* info --json */
    int z_up;                 /* copy --z-up */
} sub_args;

static void sub_usage(FILE *f)
{
    fputs(usage_text, f);
}

static int sub_option(void *ctx, int id, const char *name, const char *v)
{
    sub_args *a = ctx;
    (void)name;
    if (id == X_JSON)
        a->json = 1;
    else if (id == X_OUTPUT)
        a->out = v;
    else if (id == X_ZUP)
        a->z_up = 1;
    return 0;
}

static int sub_operand(void *ctx, const char *arg)
{
    sub_args *a = ctx;
    if (a->noperands >= a->max_operands)
        return usage_err("unexpected argument '%s'", arg);
    a->operand[a->noperands++] = arg;
    return 0;
}

/* -1 to go on, else the exit status (0 after --help). */
static int sub_parse(sub_args *a, const char *name, size_t max_operands, int argc,
                     char **argv)
{
    static const cli_opt info_opts[] = {{"json", 0, CLI_FLAG, X_JSON}};
    static const cli_opt export_opts[] = {{"output", 'o', CLI_VALUE, X_OUTPUT}};
    static const cli_opt copy_opts[] = {{"z-up", 0, CLI_FLAG, X_ZUP}};
    memset(a, 0, sizeof *a);
    a->name = name;
    a->max_operands = max_operands;
    cli_cmd c = {"c3d", NULL, 0, NULL, sub_usage, sub_option, sub_operand, a, {0}, 0};
    if (strcmp(name, "info") == 0)
        c.opts = info_opts, c.nopts = 1;
    else if (strcmp(name, "export") == 0)
        c.opts = export_opts, c.nopts = 1;
    else if (strcmp(name, "copy") == 0)
        c.opts = copy_opts, c.nopts = 1;
    return cli_parse(&c, argc, argv);
}

static int cmd_info(int argc, char **argv)
{
    sub_args sa;
    int prc = sub_parse(&sa, "info", 1, argc, argv);
    if (prc >= 0)
        return prc;
    const char *path = sa.operand[0];
    int json = sa.json;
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
    sub_args sa;
    int prc = sub_parse(&sa, "export", 1, argc, argv);
    if (prc >= 0)
        return prc;
    const char *path = sa.operand[0], *out = sa.out;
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
    /* exclusive temporary file in the same folder, renamed into place (a
     * signal during the write removes it; util/outfile.h) */
    outfile of;
    ofm_error err;
    ofm_error_clear(&err);
    rc = outfile_open(&of, out, &err);
    if (rc == OFM_OK) {
        errno = 0;
        rc = ofm_c3d_write_csv(c, of.f);
        if (rc) {
            int e = errno ? errno : EIO; /* the failed write's reason */
            outfile_abort(&of);
            ofm_error_set(&err, rc, "%s: cannot write: %s", out, strerror(e));
        } else {
            rc = outfile_commit(&of, &err);
        }
    }
    ofm_c3d_free(c);
    if (rc)
        return cli_fail("c3d", rc, "%s", err.msg[0] ? err.msg : "cannot write CSV");
    return 0;
}

/* ---- copy ----------------------------------------------------------------------- */

static int cmd_copy(int argc, char **argv)
{
    sub_args sa;
    int prc = sub_parse(&sa, "copy", 2, argc, argv);
    if (prc >= 0)
        return prc;
    const char *in = sa.operand[0], *out = sa.operand[1];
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
    int axis = 2, sign = 1;
    if (sa.z_up && (rc = ofm_c3d_turn_z_up(c, in, &axis, &sign, &err)) != 0) {
        ofm_c3d_free(c);
        return cli_fail("c3d", rc, "%s", err.msg);
    }
    if (sa.z_up)
        cli_eprintf(axis == 2 && sign > 0 ? "ofm c3d: %s: the lab's Z is up already\n"
                                          : "ofm c3d: %s: turned: its vertical %c%c is +Z now\n",
                    in, sign > 0 ? '+' : '-', "XYZ"[axis]);
    rc = ofm_c3d_write(c, out, &err);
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
    if (strcmp(argv[1], "--version") == 0) {
        cli_print_version();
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
