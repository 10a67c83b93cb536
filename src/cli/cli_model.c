/*
 * cli_model.c — `ofm static`, `ofm dynamic` and `ofm process`: the model on
 * C3D files.
 *
 *   static:  STATIC.c3d -> calibration file (+ the static trial with the
 *            calibration in its PROCESSING group)
 *   dynamic: DYNAMIC.c3d + calibration -> DYNAMIC with the OFM channels
 *            (+ CSV)
 *   process: both in one step
 *
 * Plug-in Gait's lower body runs beside the OFM as --pig says (ofm/process.h:
 * auto by default), its values in the same calibration and its channels in
 * the same outputs.
 *
 * Settings precedence: C3D PROCESSING of the static trial < --settings FILE
 * < flags (cli_common.h). Every output is refused when it is an input, and
 * is written through a temporary file renamed into place.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"

#include "ofm/c3d.h"
#include "ofm/capi.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/process.h"
#include "util/paths.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct args {
    const char *input;        /* static: STATIC.c3d; dynamic: DYNAMIC.c3d */
    const char *static_path;  /* process --static */
    const char *dynamic_path; /* process --dynamic */
    const char *out;          /* -o */
    const char *c3d_out;      /* static --c3d */
    const char *csv;          /* --csv */
    const char *calib;        /* dynamic --calib */
    const char *calib_out;    /* process --calib-out */
    int verbose;
    int json;                 /* --json: the data quality on stdout */
    ofm_events_mode events;   /* --events (dynamic, process) */
    ofm_settings over;        /* --settings file < flags */
    const char *inputs[CLI_MAX_INPUTS]; /* files the settings flags read */
    size_t ninputs;
} args;

/* ---- usage ---------------------------------------------------------------- */

static void usage_static(FILE *f)
{
    fputs("usage: ofm static STATIC.c3d -o CALIB [--c3d OUT.c3d] [settings options]\n"
          "\n"
          "Calibrate the Oxford Foot Model on a static (standing) trial: the\n"
          "virtual points fixed in the technical frames, the foot lengths and\n"
          "the static offsets, written to CALIB (text, docs/calibration-file.md);\n"
          "and Plug-in Gait's lower body (--pig): its subject values and static\n"
          "offsets, in the same file.\n"
          "\n"
          "options:\n"
          "  -o, --output CALIB  calibration file to write (required)\n"
          "  --c3d OUT.c3d       also write the static trial with the calibration\n"
          "                      in its PROCESSING group, as Vicon does (%RD1M0X ...),\n"
          "                      and the model's outputs over the standing frames\n"
          "  -v, --verbose       say what was written\n"
          "  -h, --help          this help\n"
          "\n", f);
    cli_settings_usage(f);
    fputs("\nexit status: 0 ok, 2 usage, 3 i/o, 4 bad file, 5 model (a marker or\n"
          "subject value is missing), 6 out of memory\n", f);
}

static void usage_dynamic(FILE *f)
{
    fputs("usage: ofm dynamic DYNAMIC.c3d --calib CALIB -o OUT.c3d [--csv OUT.csv]\n"
          "                   [settings options]\n"
          "       ofm dynamic DYNAMIC.c3d --pig only -o OUT.c3d [--csv OUT.csv]\n"
          "\n"
          "Run the Oxford Foot Model on a walking trial with a calibration made by\n"
          "'ofm static'. OUT.c3d is DYNAMIC.c3d plus the model's angles, scalars\n"
          "and modeled markers as point channels, laid out as Vicon's plug-in\n"
          "writes them (POINT:ANGLES, SCALARS, MODELED_MARKERS), and the\n"
          "calibration in its PROCESSING group; with Plug-in Gait (--pig, auto by\n"
          "default) also its angles and bones (LHipAngles ..., PELO ...). --pig only\n"
          "runs Plug-in Gait alone from the subject values and static offsets the\n"
          "trial stores in PROCESSING, as Nexus reprocesses a trial: no calibration.\n"
          "\n"
          "options:\n"
          "  --calib CALIB       calibration: an 'ofm static' file, or a C3D holding\n"
          "                      one in PROCESSING (ofm static --c3d, or a static\n"
          "                      trial processed by Vicon's OFM plug-in) (required\n"
          "                      but with --pig only)\n"
          "  -o, --output OUT    C3D file to write (required)\n"
          "  --csv OUT.csv       also write every channel as CSV (frame, NAME_X,\n"
          "                      NAME_Y, NAME_Z ...; ArchHeightIndex, a scalar,\n"
          "                      is one column NAME; empty cell = no value)\n"
          "  --events MODE       the walking trial's gait events in the output: keep\n"
          "                      (as the trial has them), detect (foot strike and\n"
          "                      foot off from force plates and markers, replacing\n"
          "                      the trial's), none; default: keep, and detect when\n"
          "                      the trial has none (said on stderr)\n"
          "  --json              print the trial's data quality (invalid frames,\n"
          "                      filled and unfilled gaps, outliers) as JSON\n"
          "  -v, --verbose       say what was written\n"
          "  -h, --help          this help\n"
          "\n"
          "Subject values come from the calibration; settings options override\n"
          "them. Options that shape the calibration (hindfoot flat, floor\n"
          "forefoot, x-ray offset, version) cannot change here: recalibrate.\n"
          "\n", f);
    cli_settings_usage(f);
    fputs("\nexit status: 0 ok, 2 usage, 3 i/o, 4 bad file, 5 model, 6 out of memory\n",
          f);
}

static void usage_process(FILE *f)
{
    fputs("usage: ofm process --static STATIC.c3d --dynamic DYNAMIC.c3d -o OUT.c3d\n"
          "                   [--model 1.0|1.1] [--csv OUT.csv] [--calib-out CALIB]\n"
          "                   [settings options]\n"
          "\n"
          "Calibrate on the static trial and process the walking trial in one step\n"
          "(ofm static + ofm dynamic). Version 1.0 (Vicon's plug-in) by default.\n"
          "\n"
          "options:\n"
          "  --static FILE       static trial (required)\n"
          "  --dynamic FILE      walking trial (required)\n"
          "  -o, --output OUT    C3D file to write: the walking trial plus the OFM\n"
          "                      channels (required)\n"
          "  --csv OUT.csv       also write the channels as CSV\n"
          "  --calib-out CALIB   also write the calibration file\n"
          "  --events MODE       the walking trial's gait events in the output: keep\n"
          "                      (as the trial has them), detect (foot strike and\n"
          "                      foot off from force plates and markers, replacing\n"
          "                      the trial's), none; default: keep, and detect when\n"
          "                      the trial has none (said on stderr)\n"
          "  --json              print the trial's data quality (invalid frames,\n"
          "                      filled and unfilled gaps, outliers) as JSON\n"
          "  -v, --verbose       say what was written\n"
          "  -h, --help          this help\n"
          "\n", f);
    cli_settings_usage(f);
    fputs("\nexit status: 0 ok, 2 usage, 3 i/o, 4 bad file, 5 model, 6 out of memory\n",
          f);
}

/* ---- argument parsing ----------------------------------------------------- */

typedef enum { CMD_STATIC, CMD_DYNAMIC, CMD_PROCESS } cmd_kind;

static const char *const CMD_NAME[] = {"static", "dynamic", "process"};

static void print_usage(cmd_kind k, FILE *f)
{
    if (k == CMD_STATIC)
        usage_static(f);
    else if (k == CMD_DYNAMIC)
        usage_dynamic(f);
    else
        usage_process(f);
}

enum { O_OUTPUT = 1, O_CSV, O_C3D, O_CALIB, O_CALIB_OUT, O_STATIC, O_DYNAMIC,
       O_VERBOSE, O_EVENTS, O_JSON };

/* Each command's options (the settings flags are added by cli_parse). */
static const cli_opt static_opts[] = {
    {"output", 'o', CLI_VALUE, O_OUTPUT}, {"c3d", 0, CLI_VALUE, O_C3D},
    {"verbose", 'v', CLI_FLAG, O_VERBOSE},
};
static const cli_opt dynamic_opts[] = {
    {"output", 'o', CLI_VALUE, O_OUTPUT}, {"csv", 0, CLI_VALUE, O_CSV},
    {"calib", 0, CLI_VALUE, O_CALIB}, {"verbose", 'v', CLI_FLAG, O_VERBOSE},
    {"events", 0, CLI_VALUE, O_EVENTS}, {"json", 0, CLI_FLAG, O_JSON},
};
static const cli_opt process_opts[] = {
    {"output", 'o', CLI_VALUE, O_OUTPUT}, {"csv", 0, CLI_VALUE, O_CSV},
    {"calib-out", 0, CLI_VALUE, O_CALIB_OUT}, {"static", 0, CLI_VALUE, O_STATIC},
    {"dynamic", 0, CLI_VALUE, O_DYNAMIC}, {"verbose", 'v', CLI_FLAG, O_VERBOSE},
    {"events", 0, CLI_VALUE, O_EVENTS}, {"json", 0, CLI_FLAG, O_JSON},
};

typedef struct parse_ctx {
    cmd_kind k;
    args *a;
} parse_ctx;

static int on_option(void *ctx, int id, const char *name, const char *value)
{
    parse_ctx *p = ctx;
    args *a = p->a;
    const char **slot = NULL;
    switch (id) {
    case O_OUTPUT: slot = &a->out; break;
    case O_CSV: slot = &a->csv; break;
    case O_C3D: slot = &a->c3d_out; break;
    case O_CALIB: slot = &a->calib; break;
    case O_CALIB_OUT: slot = &a->calib_out; break;
    case O_STATIC: slot = &a->static_path; break;
    case O_DYNAMIC: slot = &a->dynamic_path; break;
    case O_VERBOSE: a->verbose = 1; return 0;
    case O_JSON: a->json = 1; return 0;
    case O_EVENTS: return cli_events_option(CMD_NAME[p->k], name, value, &a->events);
    }
    if (!slot)
        return 0;
    if (*slot)
        return cli_fail(CMD_NAME[p->k], OFM_EUSAGE, "%s given twice", name);
    *slot = value;
    return 0;
}

static int on_operand(void *ctx, const char *arg)
{
    parse_ctx *p = ctx;
    if (p->k == CMD_PROCESS || p->a->input)
        return cli_fail(CMD_NAME[p->k], OFM_EUSAGE, "unexpected argument '%s'; see "
                        "ofm %s --help", arg, CMD_NAME[p->k]);
    p->a->input = arg;
    return 0;
}

static void help_static(FILE *f) { print_usage(CMD_STATIC, f); }
static void help_dynamic(FILE *f) { print_usage(CMD_DYNAMIC, f); }
static void help_process(FILE *f) { print_usage(CMD_PROCESS, f); }

/* Returns -1 to go on, else the exit status (0 after --help). */
static int parse(cmd_kind k, int argc, char **argv, args *a)
{
    const char *cmd = CMD_NAME[k];
    memset(a, 0, sizeof *a);
    parse_ctx p = {k, a};
    cli_cmd c;
    memset(&c, 0, sizeof c);
    c.name = cmd;
    if (k == CMD_STATIC)
        c.opts = static_opts, c.nopts = sizeof static_opts / sizeof static_opts[0],
        c.usage = help_static;
    else if (k == CMD_DYNAMIC)
        c.opts = dynamic_opts, c.nopts = sizeof dynamic_opts / sizeof dynamic_opts[0],
        c.usage = help_dynamic;
    else
        c.opts = process_opts, c.nopts = sizeof process_opts / sizeof process_opts[0],
        c.usage = help_process;
    c.settings = &a->over;
    c.on_option = on_option;
    c.on_operand = on_operand;
    c.ctx = &p;
    int rc = cli_parse(&c, argc, argv);
    if (rc >= 0)
        return rc;
    a->ninputs = c.ninputs;
    for (size_t i = 0; i < c.ninputs; i++)
        a->inputs[i] = c.inputs[i];

    const char *missing = NULL;
    if (k == CMD_STATIC && !a->input)
        missing = "the static trial STATIC.c3d";
    else if (k == CMD_DYNAMIC && !a->input)
        missing = "the walking trial DYNAMIC.c3d";
    else if (k == CMD_DYNAMIC && !a->calib && a->over.pig_mode != OFM_PIG_ONLY)
        missing = "--calib CALIB (or --pig only)";
    else if (k == CMD_PROCESS && !a->static_path)
        missing = "--static STATIC.c3d";
    else if (k == CMD_PROCESS && !a->dynamic_path)
        missing = "--dynamic DYNAMIC.c3d";
    else if (!a->out)
        missing = k == CMD_STATIC ? "-o CALIB" : "-o OUT.c3d";
    if (missing) {
        if (argc <= 1) {
            print_usage(k, stderr);
            return OFM_EUSAGE;
        }
        return cli_fail(cmd, OFM_EUSAGE, "missing %s; see ofm %s --help", missing, cmd);
    }
    return -1;
}

/* Refuse outputs equal to an input: the trials, the calibration and every
 * file the settings flags read. */
static int check_paths(cmd_kind k, const args *a)
{
    const char *ins[4 + CLI_MAX_INPUTS] = {a->input, a->static_path, a->dynamic_path,
                                           a->calib};
    const char *outs[4] = {a->out, a->c3d_out, a->csv, a->calib_out};
    /* "-" is standard output for ofm c3d export and ofm cycles; these
     * outputs are files (written to a temporary name and renamed), and a
     * file named "-" in the current folder is not what anyone means */
    for (size_t o = 0; o < 4; o++)
        if (outs[o] && strcmp(outs[o], "-") == 0)
            return cli_fail(CMD_NAME[k], OFM_EUSAGE,
                            "output '-': these outputs are files, not standard output; "
                            "name a file (ofm c3d export -o - prints a trial's markers)");
    for (size_t i = 0; i < a->ninputs; i++)
        ins[4 + i] = a->inputs[i];
    return cli_check_outputs(CMD_NAME[k], outs, 4, ins, 4 + a->ninputs);
}

/* ---- steps ---------------------------------------------------------------- */

static int fail(cmd_kind k, const ofm_error *err)
{
    return cli_fail(CMD_NAME[k], err->code ? err->code : OFM_EIO, "%s", err->msg);
}

static int read_c3d(cmd_kind k, const char *path, const ofm_settings *s, ofm_c3d **c)
{
    ofm_error err;
    ofm_error_clear(&err);
    char note[512];
    if (ofm_trial_c3d_read(path, s, c, note, sizeof note, &err) != OFM_OK) {
        /* the reader names the file; make sure the message does */
        if (!strstr(err.msg, path) && strncmp(err.msg, "C3D", 3) != 0) {
            if (!strstr(err.msg, ofm_path_base(path)))
                ofm_error_prefix(&err, "%s: ", path);
        }
        return fail(k, &err);
    }
    const char *w = ofm_c3d_warning(*c);
    if (w && *w)
        cli_eprintf("ofm %s: warning: %s\n", CMD_NAME[k], w); /* w names the file */
    if (note[0])
        cli_eprintf("ofm %s: note: %s: markers: not in the trial: %s\n", CMD_NAME[k], path, note);
    return OFM_OK;
}

/* What Plug-in Gait did, once: its marker diameter and where it came
 * from (every output says it), or with -v why it did not run. */
static void pig_note(cmd_kind k, const char *path, const ofm_process_info *info,
                     int verbose)
{
    if (info->pig_note[0] && (info->pig || verbose))
        cli_eprintf("ofm %s: %s: %s\n", CMD_NAME[k], path, info->pig_note);
    /* kinetics: the plates of each foot (--plates where undecided) */
    if (info->kinetics_note[0] && (info->kinetics || verbose))
        cli_eprintf("ofm %s: %s: %s%s\n", CMD_NAME[k], path,
                    info->kinetics ? "Plug-in Gait kinetics: " : "", info->kinetics_note);
}

/* consume: c is freed next, so its samples may go once the markers are
 * out of them (ofm_run_static_c3d_consume: a smaller peak) */
static int calibrate(cmd_kind k, ofm_c3d *c, int consume, const char *path,
                     const ofm_settings *over, ofm_worker *w, ofm_process_info *info,
                     ofm_calib **cal)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_session_opts o = {(consume ? OFM_SESSION_CONSUME : 0) | OFM_SESSION_THREADS, w};
    int rc = ofm_calibrate_session_c3d_opts(c, &o, path, over, cal, info, &err);
    if (rc != OFM_OK)
        return fail(k, &err);
    if ((*cal)->warning[0])
        cli_eprintf("ofm %s: warning: %s: %s\n", CMD_NAME[k], path,
                (*cal)->warning);
    return OFM_OK;
}

static int write_calib(cmd_kind k, const ofm_calib *cal, const char *path, int verbose)
{
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_calib_write(cal, path, &err);
    if (rc != OFM_OK)
        return fail(k, &err);
    if (verbose && (cal->side_present[0] || cal->side_present[1]))
        cli_eprintf("ofm %s: wrote %s (v%s, %s%s%s, %zu points%s)\n", CMD_NAME[k],
                path, cal->version == OFM_V1_1 ? "1.1" : "1.0",
                cal->side_present[0] ? "left" : "",
                cal->side_present[0] && cal->side_present[1] ? " and " : "",
                cal->side_present[1] ? "right" : "", cal->npoints,
                cal->npig ? "; Plug-in Gait" : "");
    else if (verbose)
        cli_eprintf("ofm %s: wrote %s (Plug-in Gait only)\n", CMD_NAME[k], path);
    return OFM_OK;
}

static int write_c3d(cmd_kind k, const ofm_c3d *c, const char *path, int verbose)
{
    ofm_error err;
    ofm_error_clear(&err);
    int rc = ofm_c3d_write(c, path, &err);
    if (rc != OFM_OK) {
        if (!strstr(err.msg, path))
            ofm_error_prefix(&err, "%s: ", path);
        return fail(k, &err);
    }
    if (verbose)
        cli_eprintf("ofm %s: wrote %s\n", CMD_NAME[k], path);
    return OFM_OK;
}

/* Options fixed by the calibration: the model keeps the calibration's, so a
 * different value on the command line would be silently ignored. */
static int check_calib_options(cmd_kind k, const ofm_calib *cal,
                               const ofm_settings *over)
{
    if (!cal->side_present[0] && !cal->side_present[1])
        return OFM_OK; /* a Plug-in Gait calibration: no OFM options */
    /* the library's rule, the bindings' too (ofm_calib_check_overrides) */
    ofm_error err;
    char warning[512];
    ofm_error_clear(&err);
    if (ofm_calib_check_overrides(cal, over, warning, sizeof warning, &err) != OFM_OK)
        return cli_fail(CMD_NAME[k], err.code, "--%s", err.msg); /* "--model 1.1 differs ..." */
    if (warning[0])
        cli_eprintf("ofm %s: warning: %s\n", CMD_NAME[k], warning);
    return OFM_OK;
}

/* Process the walking trial c (already read) and write -o / --csv, one
 * block of frames at a time (memory does not grow with the outputs). */
static int run_dynamic(cmd_kind k, ofm_c3d *c, const char *path, const ofm_calib *cal,
                       const args *a, ofm_worker *w)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_settings eff;
    char warning[512];
    cli_dynamic_settings(c, cal, &a->over, &eff);
    char evmsg[512];
    if (cli_trial_events(c, a->events, evmsg, sizeof evmsg, NULL, &err) != OFM_OK) {
        ofm_error_prefix(&err, "%s: ", path);
        return fail(k, &err);
    }
    ofm_quality *q = NULL;
    ofm_process_info info;
    ofm_session_opts o = {OFM_SESSION_THREADS, w};
    int rc = ofm_process_c3d_opts(c, path, cal, &eff, &a->over, a->out, a->csv, 0, &o,
                                  &info, &q, &err);
    snprintf(warning, sizeof warning, "%s", info.warning);
    if (warning[0])
        cli_eprintf("ofm %s: warning: %s: %s\n", CMD_NAME[k], path, warning);
    cli_quality_warnings(CMD_NAME[k], path, q,
                         info.ofm && (eff.replace4 >= 0 ? eff.replace4
                                                        : cal->version != OFM_V1_1));
    if (rc == OFM_OK)
        pig_note(k, path, &info, a->verbose);
    if (a->json && q && rc == OFM_OK)
        ofm_quality_write_json(q, stdout);
    ofm_quality_free(q);
    if (rc != OFM_OK)
        return fail(k, &err);
    if (evmsg[0])
        cli_eprintf("ofm %s: %s: %s\n", CMD_NAME[k], path, evmsg);
    if (a->verbose && a->out)
        cli_eprintf("ofm %s: wrote %s\n", CMD_NAME[k], a->out);
    if (a->verbose && a->csv)
        cli_eprintf("ofm %s: wrote %s (%zu frames)\n", CMD_NAME[k], a->csv,
                c->nframes);
    return OFM_OK;
}

/* ---- commands ------------------------------------------------------------- */

/* The helper thread for Plug-in Gait's jobs beside the OFM, started before
 * the trials are read (its start-up then costs nothing); none when PiG is
 * off or alone, as nothing would run beside it (NULL: no thread either).
 * Each command lets it go with ofm_worker_release once its last job is
 * done: the thread ends on its own while the command finishes. */
static ofm_worker *early_worker(const args *a)
{
    int m = a->over.pig_mode;
    return m == OFM_PIG_OFF || m == OFM_PIG_ONLY ? NULL : ofm_worker_start();
}

/* static --c3d: the static trial with its calibration in PROCESSING and, as
 * in Vicon's processed static files, the model's outputs over the standing
 * frames. Outputs the static trial cannot give (the model needs a marker it
 * lacks) only cost a warning: the calibration is what this file is for. */
static int static_c3d(ofm_c3d *c, const ofm_calib *cal, const args *a)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_settings eff;
    ofm_outputs *o = NULL;
    ofm_process_info info;
    cli_dynamic_settings(c, cal, &a->over, &eff);
    if (ofm_process_trial_c3d(c, a->input, cal, &eff, &a->over, 1, &o, &info, &err) !=
        OFM_OK) {
        cli_eprintf("ofm static: warning: %s: no model outputs in the static "
                "trial: %s\n", a->c3d_out, err.msg);
        o = NULL;
    }
    ofm_pig_calib pc;
    int have_pig = ofm_pig_calib_get(cal, &pc) == 0;
    if ((o && ofm_outputs_to_c3d(o, c, &err) != OFM_OK) ||
        ofm_session_to_c3d(cal, have_pig ? &pc.v : NULL, c, &err) != OFM_OK) {
        ofm_outputs_free(o);
        ofm_error_prefix(&err, "%s: ", a->c3d_out);
        return fail(CMD_STATIC, &err);
    }
    ofm_outputs_free(o);
    return write_c3d(CMD_STATIC, c, a->c3d_out, a->verbose);
}

int cmd_static(int argc, char **argv)
{
    args a;
    int rc = parse(CMD_STATIC, argc, argv, &a);
    if (rc >= 0)
        return rc;
    if ((rc = check_paths(CMD_STATIC, &a)))
        return rc;
    ofm_c3d *c = NULL;
    ofm_calib *cal = NULL;
    ofm_worker *w = early_worker(&a);
    if ((rc = read_c3d(CMD_STATIC, a.input, &a.over, &c))) {
        ofm_worker_release(w);
        return rc;
    }
    /* the samples are written again only with --c3d */
    ofm_process_info info;
    rc = calibrate(CMD_STATIC, c, !a.c3d_out, a.input, &a.over, w, &info, &cal);
    ofm_worker_release(w);
    if (!rc)
        rc = write_calib(CMD_STATIC, cal, a.out, a.verbose);
    if (!rc && a.c3d_out)
        rc = static_c3d(c, cal, &a);
    if (!rc) /* once written: what Plug-in Gait's values rest on */
        pig_note(CMD_STATIC, a.input, &info, a.verbose);
    ofm_calib_free(cal);
    ofm_c3d_free(c);
    return rc;
}

int cmd_dynamic(int argc, char **argv)
{
    args a;
    int rc = parse(CMD_DYNAMIC, argc, argv, &a);
    if (rc >= 0)
        return rc;
    if ((rc = check_paths(CMD_DYNAMIC, &a)))
        return rc;
    ofm_error err;
    ofm_error_clear(&err);
    ofm_calib *cal = NULL;
    if (a.calib && cli_read_calib(a.calib, &cal, &err) != OFM_OK)
        return fail(CMD_DYNAMIC, &err);
    if (cal && (rc = check_calib_options(CMD_DYNAMIC, cal, &a.over))) {
        ofm_calib_free(cal);
        return rc;
    }
    ofm_c3d *c = NULL;
    ofm_worker *w = early_worker(&a);
    rc = read_c3d(CMD_DYNAMIC, a.input, &a.over, &c);
    if (!rc)
        rc = run_dynamic(CMD_DYNAMIC, c, a.input, cal, &a, w);
    ofm_worker_release(w);
    ofm_c3d_free(c);
    ofm_calib_free(cal);
    return rc;
}

int cmd_process(int argc, char **argv)
{
    args a;
    int rc = parse(CMD_PROCESS, argc, argv, &a);
    if (rc >= 0)
        return rc;
    if ((rc = check_paths(CMD_PROCESS, &a)))
        return rc;
    if (!a.over.version)
        a.over.version = OFM_V1_0; /* the documented default */
    ofm_c3d *st = NULL, *dyn = NULL;
    ofm_calib *cal = NULL;
    /* one helper for the whole job: PiG's calibration, then its blocks */
    ofm_worker *w = early_worker(&a);
    if ((rc = read_c3d(CMD_PROCESS, a.static_path, &a.over, &st))) {
        ofm_worker_release(w);
        return rc;
    }
    ofm_process_info info; /* the walking trial's note says PiG's values */
    rc = calibrate(CMD_PROCESS, st, 1, a.static_path, &a.over, w, &info, &cal);
    ofm_c3d_free(st);
    if (!rc && a.calib_out)
        rc = write_calib(CMD_PROCESS, cal, a.calib_out, a.verbose);
    if (!rc)
        rc = read_c3d(CMD_PROCESS, a.dynamic_path, &a.over, &dyn);
    if (!rc)
        rc = run_dynamic(CMD_PROCESS, dyn, a.dynamic_path, cal, &a, w);
    ofm_worker_release(w);
    ofm_c3d_free(dyn);
    ofm_calib_free(cal);
    return rc;
}
