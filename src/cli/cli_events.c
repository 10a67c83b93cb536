/*
 * cli_events.c — `ofm events`: the gait events of a walking trial, kept
 * and detected (the work is ofm_events_update() in src/gait/).
 *
 *   ofm events TRIAL.c3d [-o OUT.c3d] [--method auto|kinematic|force]
 *              [--replace] [--json]
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "ofm/c3d.h"
#include "ofm/gait.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char usage_text[] =
    "usage: ofm events TRIAL.c3d [-o OUT.c3d] [--method auto|kinematic|force]\n"
    "                  [--replace] [--json]\n\n"
    "Foot strike and foot off per side. The trial's own events are kept; a side\n"
    "without any gets detected ones (all sides with --replace). OUT.c3d is the\n"
    "trial with the events in Nexus's EVENT layout, everything else unchanged.\n\n"
    "  -o, --output OUT.c3d  write the trial with its events\n"
    "  --method M            auto (default): force plates where a single foot\n"
    "                        is on a plate, markers elsewhere; kinematic: heel\n"
    "                        and toe relative to the pelvis; force: plates only\n"
    "  --replace             drop the trial's foot strikes and foot offs first\n"
    "  --json                print the events as JSON (else a table)\n";

static const char *source_name(ofm_event_source s)
{
    return s == OFM_SOURCE_KINEMATIC ? "kinematic" : s == OFM_SOURCE_FORCE ? "force" : "file";
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

static void print_events(const ofm_events *ev, int json)
{
    if (json) {
        printf("[");
        for (size_t i = 0; i < ev->n; i++) {
            const ofm_event *e = &ev->ev[i];
            printf("%s{\"context\": ", i ? ", " : "");
            json_str(stdout, ofm_event_context_name(e->context));
            printf(", \"label\": ");
            json_str(stdout, e->label);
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

int cmd_events(int argc, char **argv)
{
    static const struct option opts[] = {
        {"output", required_argument, NULL, 'o'},
        {"method", required_argument, NULL, 'm'},
        {"replace", no_argument, NULL, 'r'},
        {"json", no_argument, NULL, 'j'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    const char *out = NULL;
    ofm_detect_method method = OFM_DETECT_AUTO;
    int replace = 0, json = 0, ch;
    optind = 1;
    opterr = 0;
    while ((ch = getopt_long(argc, argv, ":o:h", opts, NULL)) != -1) {
        switch (ch) {
        case 'o':
            out = optarg;
            break;
        case 'm':
            if (!strcmp(optarg, "auto"))
                method = OFM_DETECT_AUTO;
            else if (!strcmp(optarg, "kinematic"))
                method = OFM_DETECT_KINEMATIC;
            else if (!strcmp(optarg, "force"))
                method = OFM_DETECT_FORCE;
            else
                return cli_fail("events", OFM_EUSAGE,
                                "--method is auto, kinematic or force, not '%s'", optarg);
            break;
        case 'r':
            replace = 1;
            break;
        case 'j':
            json = 1;
            break;
        case 'h':
            fputs(usage_text, stdout);
            return 0;
        case ':':
            return cli_fail("events", OFM_EUSAGE, "option '%s' needs a value", argv[optind - 1]);
        default:
            return cli_fail("events", OFM_EUSAGE, "unknown option '%s' (ofm events --help)",
                            argv[optind - 1]);
        }
    }
    if (optind != argc - 1)
        return cli_fail("events", OFM_EUSAGE, "%s (ofm events --help)",
                        optind >= argc ? "give one TRIAL.c3d" : "give only one TRIAL.c3d");
    const char *in = argv[optind];
    if (out) {
        const char *outs[] = {out}, *ins[] = {in};
        int bad = cli_check_outputs("events", outs, 1, ins, 1);
        if (bad)
            return bad;
    }
    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *c = NULL;
    if (ofm_c3d_read(in, &c, &err))
        return cli_fail("events", err.code, "%s", err.msg);
    ofm_events ev;
    ofm_detect_info info;
    size_t ndet = 0;
    int rc = ofm_events_update(c, method, replace, &ev, &ndet, &info, &err);
    if (rc) {
        rc = cli_fail("events", err.code, "%s: %s", in, err.msg);
        goto done;
    }
    if (ndet)
        fprintf(stderr, "ofm events: %s: detected %zu events (%zu from force plates, %zu from "
                        "markers: %s)\n", in, ndet, info.nforce, info.nkinematic, info.note);
    else
        fprintf(stderr, "ofm events: %s: kept the trial's %zu events\n", in, ev.n);
    if (out) {
        if (ofm_events_write(c, &ev, &err)) {
            rc = cli_fail("events", err.code, "%s", err.msg);
            goto done;
        }
        cli_signals held;
        cli_signals_hold(&held);
        rc = ofm_c3d_write(c, out, &err);
        cli_signals_release(&held);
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
