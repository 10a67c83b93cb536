/*
 * cli_events.c — `ofm events`: the gait events of a walking trial, kept
 * and detected (the work is ofm_events_update() in src/gait/).
 *
 *   ofm events TRIAL.c3d [-o OUT.c3d] [--method auto|kinematic|force]
 *              [--replace] [--json]
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"
#include "ofm/c3d.h"
#include "ofm/gait.h"
#include "ofm/settings.h"
#include "util/text.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char usage_text[] =
    "usage: ofm events TRIAL.c3d [-o OUT.c3d] [--method auto|kinematic|force|zeni]\n"
    "                  [--replace] [--json] [--settings FILE]\n\n"
    "Foot strike and foot off per side. The trial's own events are kept; a side\n"
    "without any gets detected ones (all sides with --replace). OUT.c3d is the\n"
    "trial with the events in Nexus's EVENT layout, everything else unchanged.\n\n"
    "  -o, --output OUT.c3d  write the trial with its events\n"
    "  --method M            auto (default): force plates where a single foot\n"
    "                        is on a plate, markers elsewhere; kinematic: heel\n"
    "                        and toe relative to the pelvis; force: plates only;\n"
    "                        zeni: plain Zeni 2008 (no refinement), to compare\n"
    "  --replace             drop the trial's foot strikes and foot offs first\n"
    "  --json                print the events as JSON (else a table)\n"
    "  --settings FILE       settings.yml whose markers: section names the lab's\n"
    "                        markers (L.TO as LTOE ...; docs/settings.md)\n";

static const char *source_name(ofm_event_source s)
{
    return s == OFM_SOURCE_KINEMATIC ? "kinematic" : s == OFM_SOURCE_FORCE ? "force" : "file";
}


static void print_events(const ofm_events *ev, int json)
{
    if (json) {
        printf("[");
        for (size_t i = 0; i < ev->n; i++) {
            const ofm_event *e = &ev->ev[i];
            printf("%s{\"context\": ", i ? ", " : "");
            ofm_json_string(stdout, ofm_event_context_name(e->context));
            printf(", \"label\": ");
            ofm_json_string(stdout, e->label);
            printf(", \"time\": %.6f, \"frame\": %ld, \"icon_id\": %d, \"source\": \"%s\"}",
                   e->time, e->frame, e->icon_id, source_name(e->source));
        }
        printf("]\n");
        return;
    }
    printf("%-8s %-12s %10s %7s  %s\n", "context", "label", "time_s", "frame", "source");
    for (size_t i = 0; i < ev->n; i++) {
        const ofm_event *e = &ev->ev[i];
        printf("%-8s %-12s %10.4f %7ld  %s\n", ofm_event_context_name(e->context), e->label,
               e->time, e->frame, source_name(e->source));
    }
}

typedef struct events_opts {
    const char *in, *out;
    ofm_detect_method method;
    int replace, json;
} events_opts;

enum { E_OUTPUT = 1, E_METHOD, E_REPLACE, E_JSON };

static const cli_opt events_table[] = {
    {"output", 'o', CLI_VALUE, E_OUTPUT},
    {"method", 0, CLI_VALUE, E_METHOD},
    {"replace", 0, CLI_FLAG, E_REPLACE},
    {"json", 0, CLI_FLAG, E_JSON},
};

static void events_usage(FILE *f)
{
    fputs(usage_text, f);
}

static int events_option(void *ctx, int id, const char *name, const char *v)
{
    events_opts *o = ctx;
    switch (id) {
    case E_OUTPUT: o->out = v; break;
    case E_REPLACE: o->replace = 1; break;
    case E_JSON: o->json = 1; break;
    case E_METHOD:
        if (ofm_text_eq_nocase(v, "auto"))
            o->method = OFM_DETECT_AUTO;
        else if (ofm_text_eq_nocase(v, "kinematic"))
            o->method = OFM_DETECT_KINEMATIC;
        else if (ofm_text_eq_nocase(v, "force"))
            o->method = OFM_DETECT_FORCE;
        else if (ofm_text_eq_nocase(v, "zeni"))
            o->method = OFM_DETECT_ZENI;
        else
            return cli_fail("events", OFM_EUSAGE, "%s is auto, kinematic, force or zeni, not '%s'",
                            name, v);
        break;
    }
    return 0;
}

static int events_operand(void *ctx, const char *arg)
{
    events_opts *o = ctx;
    if (o->in)
        return cli_fail("events", OFM_EUSAGE, "unexpected argument '%s' (one TRIAL.c3d)", arg);
    o->in = arg;
    return 0;
}

int cmd_events(int argc, char **argv)
{
    events_opts o;
    memset(&o, 0, sizeof o);
    o.method = OFM_DETECT_AUTO;
    ofm_settings settings;
    ofm_settings_init(&settings);
    cli_cmd cmd = {"events", events_table, sizeof events_table / sizeof events_table[0],
                   &settings, events_usage, events_option, events_operand, &o, {0}, 0};
    int prc = cli_parse(&cmd, argc, argv);
    if (prc >= 0)
        return prc;
    if (!o.in) {
        events_usage(stderr);
        return OFM_EUSAGE;
    }
    const char *out = o.out;
    ofm_detect_method method = o.method;
    int replace = o.replace, json = o.json;
    const char *in = o.in;
    if (out) {
        const char *ins[CLI_MAX_INPUTS + 1] = {in}, *outs[] = {out};
        for (size_t i = 0; i < cmd.ninputs; i++)
            ins[i + 1] = cmd.inputs[i];
        int bad = cli_check_outputs("events", outs, 1, ins, 1 + cmd.ninputs);
        if (bad)
            return bad;
    }
    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *c = NULL;
    char note[512];
    if (ofm_trial_c3d_read(in, &settings, &c, note, sizeof note, &err))
        return cli_fail("events", err.code, "%s", err.msg);
    if (note[0])
        cli_eprintf("ofm events: note: %s: markers: not in the trial: %s\n", in, note);
    ofm_events ev;
    ofm_detect_info info;
    size_t ndet = 0;
    int rc = ofm_events_update(c, method, replace, &ev, &ndet, &info, &err);
    if (rc) {
        rc = cli_fail("events", err.code, "%s: %s", in, err.msg);
        goto done;
    }
    cli_eprintf("ofm events: %s: %zu events: %zu of the trial's kept", in, ev.n, ev.n - ndet);
    if (ndet)
        cli_eprintf(", %zu detected (%zu from force plates, %zu from markers: %s)", ndet,
                info.nforce, info.nkinematic, info.note);
    if (ev.n == 0)
        cli_eprintf("; none found (%s%sno heel/toe markers over a plate)",
                info.note, info.note[0] ? "; " : "");
    fputc('\n', stderr);
    if (out) {
        if (ofm_events_write(c, &ev, &err)) {
            rc = cli_fail("events", err.code, "%s", err.msg);
            goto done;
        }
        rc = ofm_c3d_write(c, out, &err);
        if (rc) {
            rc = cli_fail("events", rc, "%s", err.msg);
            goto done;
        }
    }
    print_events(&ev, json);
    if (fflush(stdout) || ferror(stdout))
        rc = cli_fail("events", OFM_EIO, "cannot write to standard output");
done:
    ofm_events_free(&ev);
    ofm_c3d_free(c);
    return rc;
}
