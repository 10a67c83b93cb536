/*
 * cli_batch.c — `ofm batch ROOT`: process every walking trial of a tree of
 * sessions with a pool of threads.
 *
 * Which folders are sessions, which file is a session's static and which
 * are its walking trials, and where each output goes: ofm/sessions.h (the
 * library's discovery; a folder with several statics fails, *.ofm.c3d and
 * *_processed* files are never inputs). Here: each session's static is
 * calibrated once (phase 1, in parallel across sessions), then every
 * walking trial is read once, processed, its outputs added to the same
 * in-memory C3D and written as <trial>.ofm.c3d (phase 2), with progress
 * and the summary. Inputs are never modified; the writer goes through a
 * temporary file and rename().
 *
 * A foot the library skips (ofm_calib.warning, ofm_outputs.warning) is not a
 * failure: the trial is "ok (warning: ...)", counted in the summary, and the
 * exit status stays 0.
 */
#include "cli/cli.h"
#include "ofm/cycles.h"
#include "cli/cli_common.h"
#include "cli/progress.h"
#include "ofm/c3d.h"
#include "ofm/capi.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "ofm/process.h"
#include "ofm/sessions.h"
#include "platform/platform.h"
#include "util/paths.h"
#include "util/text.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A path, reason or warning as printed: through the one escaper (util/
 * text.h), so an ESC or a newline in a file name neither drives the
 * terminal nor splits a progress or summary line. */
enum { SHOWN_MAX = 4 * 4096 + 1 };
typedef struct shown {
    char s[SHOWN_MAX];
} shown;

static const char *show(shown *b, const char *s)
{
    ofm_text_escape(b->s, sizeof b->s, s ? s : "");
    return b->s;
}

typedef struct batch {
    /* options */
    const char *root, *outdir, *pattern;
    int jobs, quiet, dry_run, update, report;
    ofm_events_mode events;  /* --events */
    ofm_settings over;
    /* discovered (ofm/sessions.h) */
    ofm_sessions plan;
    /* run: per session / per trial of the plan (NULL until the run) */
    ofm_calib **cal;         /* phase 1 result, NULL when it failed */
    char **warning;          /* outputs warning of an ok trial, or NULL */
    size_t *events_detected; /* gait events detected (the trial had none) */
    plat_mutex *lock;
    size_t next;             /* next work item of the current phase */
    int phase;
    progress prog;
} batch;

/* ---- work ------------------------------------------------------------- */

static void run_session(batch *b, size_t k)
{
    const ofm_session *s = &b->plan.session[k];
    ofm_error err;
    ofm_error_clear(&err);
    if (s->error || !s->static_path[0]) /* failed at discovery; no static */
        return;
    if (ofm_run_static(s->static_path, &b->over, &b->cal[k], &err) != OFM_OK)
        ofm_sessions_fail_session(&b->plan, k, err.msg[0] ? err.msg : "calibration failed");
}

static int process_trial(batch *b, size_t i, ofm_error *err)
{
    const ofm_session_trial *t = &b->plan.trial[i];
    const ofm_session *s = &b->plan.session[t->session];
    const ofm_calib *cal = b->cal[t->session];
    /* a session without a static (--pig only) runs each trial from the
     * values stored in it, as `ofm dynamic --pig only` does */
    if (!cal && s->static_path[0])
        return ofm_error_set(err, OFM_EMODEL, "static %s failed: %s",
                             s->static_path, s->error ? s->error : "?");
    ofm_c3d *c = NULL;
    int rc = ofm_trial_c3d_read(t->path, &b->over, &c, NULL, 0, err);
    if (rc == OFM_OK && b->outdir) {
        char dir[4096];
        ofm_path_dir(t->out, dir, sizeof dir);
        if (plat_mkdir_p(dir) != 0)
            rc = ofm_error_set(err, OFM_EIO, "%s: %s", dir, strerror(errno));
    }
    if (rc == OFM_OK) {
        ofm_settings dyn; /* as `ofm dynamic`: trial < calibration < flags */
        char warning[2048];
        ofm_quality *q = NULL;
        cli_dynamic_settings(c, cal, &b->over, &dyn);
        char evmsg[512];
        rc = cli_trial_events(c, b->events, evmsg, sizeof evmsg, &b->events_detected[i], err);
        /* in blocks, so -j N long trials do not each hold their outputs */
        if (rc == OFM_OK)
            rc = ofm_process_c3d_files_q(c, t->path, cal, &dyn, t->out, NULL, 0,
                                         warning, 512, &q, err);
        /* the data quality's warnings (outliers) join the foot's */
        for (size_t e = 0; q && e < q->nentries; e++) {
            size_t n = strlen(warning);
            if (n + 3 >= sizeof warning)
                break;
            if (n)
                memcpy(warning + n, "; ", 3), n += 2;
            if (!ofm_quality_warning(q, e, dyn.replace4 >= 0 ? dyn.replace4
                                           : cal ? cal->version != OFM_V1_1
                                                 : 0,
                                     warning + n, sizeof warning - n))
                warning[n ? n - 2 : 0] = '\0';
        }
        ofm_quality_free(q);
        if (warning[0] && !(b->warning[i] = strdup(warning)) && rc == OFM_OK)
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    ofm_c3d_free(c);
    return rc;
}

/* One finished trial on the progress stream. progress_step() only knows ok
 * or failed, so an ok trial with a warning gets its own line here, in the
 * same format ("[i/n] path: ok (warning: ...)"; above the bar on a terminal). */
static void report_trial(progress *p, const ofm_session_trial *t, const char *warning)
{
    int ok = t->state == OFM_TRIAL_OK;
    if (!ok || !warning || p->quiet) {
        progress_step(p, t->path, ok, t->reason);
        return;
    }
    shown sp, sw;
    if (p->tty) {
        fprintf(p->out, "\r\033[Kwarning %s: %s\n", show(&sp, t->path),
                show(&sw, warning));
        p->last_draw = 0.0; /* redraw the bar below it now */
        progress_step(p, t->path, 1, NULL);
        return;
    }
    p->quiet = 1; /* count it, print our own line */
    progress_step(p, t->path, 1, NULL);
    p->quiet = 0;
    fprintf(p->out, "[%zu/%zu] %s: ok (warning: %s)\n", p->done, p->total,
            show(&sp, t->path), show(&sw, warning));
}

static void worker(void *arg)
{
    batch *b = arg;
    for (;;) {
        plat_mutex_lock(b->lock);
        size_t i = b->next++;
        int phase = b->phase;
        plat_mutex_unlock(b->lock);
        if (phase == 1) {
            if (i >= b->plan.nsessions)
                return;
            run_session(b, i);
            continue;
        }
        if (i >= b->plan.ntrials)
            return;
        if (b->plan.trial[i].state != OFM_TRIAL_TODO)
            continue;
        ofm_error err;
        ofm_error_clear(&err);
        int rc = process_trial(b, i, &err);
        plat_mutex_lock(b->lock);
        ofm_sessions_set_trial(&b->plan, i, rc == OFM_OK ? OFM_TRIAL_OK : OFM_TRIAL_FAIL,
                               rc == OFM_OK ? NULL : err.msg[0] ? err.msg : "failed");
        report_trial(&b->prog, &b->plan.trial[i], b->warning[i]);
        plat_mutex_unlock(b->lock);
    }
}

/* Run one phase over nthreads (the calling thread is one of them). */
static void run_phase(batch *b, int phase)
{
    plat_thread *th[256];
    int n = b->jobs > 256 ? 256 : b->jobs;
    int started = 0;
    b->phase = phase;
    b->next = 0;
    for (int i = 1; i < n; i++) {
        if (plat_thread_start(&th[started], worker, b) != 0)
            break; /* fewer threads is still correct */
        started++;
    }
    worker(b);
    for (int i = 0; i < started; i++)
        plat_thread_join(th[i]);
}

/* ---- command ---------------------------------------------------------- */

static void batch_usage(FILE *f)
{
    fputs("usage: ofm batch ROOT [options] [settings]\n"
          "\n"
          "Process every walking trial under ROOT. Each folder holding a static\n"
          "trial (a .c3d matching --static-pattern) is a session: its static\n"
          "is calibrated once and every other .c3d in the folder is processed\n"
          "with it and written as <trial>.ofm.c3d beside it (or under --out,\n"
          "mirroring the tree). Files ending in .ofm.c3d and *_processed*\n"
          "files are skipped; inputs are never modified. A folder where\n"
          "several files match --static-pattern is a failed session (name\n"
          "the static with a narrower pattern); the others go on. With\n"
          "--pig only a folder without a static is a session too: each of its\n"
          "trials runs Plug-in Gait from the values stored in it, as ofm\n"
          "dynamic TRIAL --pig only does (a folder with a static uses it).\n"
          "\n"
          "options:\n"
          "  -j, --jobs N           worker threads (default: the processors it may use)\n"
          "  --static-pattern GLOB  static trial name, case-insensitive\n"
          "                         (default *static*)\n"
          "  --out DIR              write outputs under DIR instead\n"
          "  -q, --quiet            no progress output\n"
          "  -u, --update           skip trials whose output is newer than the\n"
          "                         trial and its static (settings are not\n"
          "                         compared: rerun without -u after changing them)\n"
          "  -n, --dry-run          list sessions, trials and outputs; process\n"
          "                         nothing\n"
          "  --report               also write each session's clinical report,\n"
          "                         report.html beside its outputs (ofm report\n"
          "                         over the session's processed trials)\n"
          "  --events MODE          gait events in the outputs: keep, detect\n"
          "                         (replace the trial's), none; default: keep,\n"
          "                         and detect when a trial has none (a note)\n"
          "  -h, --help             this help\n"
          "\n",
          f);
    cli_settings_usage(f);
    fputs("\nProgress: a bar on a terminal, one line per trial otherwise. A\n"
          "trial whose foot was skipped (a marker missing) is processed with\n"
          "the other foot: \"ok (warning: ...)\", counted \"with warnings\" in\n"
          "the summary; a static trial's warning is shown once per session.\n"
          "\n"
          "exit status:\n"
          "  0  no session or trial failed (warnings, skipped files included)\n"
          "  1  a session or trial failed, or no session found under ROOT\n"
          "     (with -n: the plan already holds a failure)\n"
          "  2  usage: bad option or value\n"
          "  3  ROOT or the --settings file cannot be read, or --out cannot\n"
          "     be created\n"
          "  4  the --settings file is not valid\n"
          "  6  out of memory\n",
          f);
}

/* --dry-run: what would be done, session by session. */
static void print_plan(const batch *b, FILE *f)
{
    const ofm_sessions *p = &b->plan;
    size_t todo = 0, bad = 0;
    shown a, c;
    for (size_t k = 0; k < p->nsessions; k++) {
        const ofm_session *s = &p->session[k];
        if (s->error) {
            fprintf(f, "session %s\n  FAILED  %s\n", show(&a, s->dir), show(&c, s->error));
            bad++;
            continue;
        }
        if (s->static_path[0])
            fprintf(f, "session %s\n  static  %s\n", show(&a, s->dir),
                    show(&c, s->static_path));
        else
            fprintf(f, "session %s\n  static  none (--pig only: each trial's own stored "
                    "values)\n", show(&a, s->dir));
        for (size_t i = 0; i < p->ntrials; i++) {
            const ofm_session_trial *t = &p->trial[i];
            if (t->session == (long)k && t->state == OFM_TRIAL_TODO) {
                fprintf(f, "  walking %s -> %s\n", show(&a, t->path), show(&c, t->out));
                todo++;
            }
        }
    }
    size_t skipped = 0;
    for (size_t i = 0; i < p->ntrials; i++) {
        const ofm_session_trial *t = &p->trial[i];
        if (t->state == OFM_TRIAL_TODO)
            continue;
        skipped++;
        if (!ofm_sessions_is_output(t->path))
            fprintf(f, "%s %s: %s\n", t->state == OFM_TRIAL_FAIL ? "fail   " : "skip   ",
                    show(&a, t->path), show(&c, t->reason));
    }
    fprintf(f, "ofm batch: dry run: %zu session(s)", p->nsessions);
    if (bad)
        fprintf(f, " (%zu failed)", bad);
    fprintf(f, ", %zu trial(s) to process, %zu not processed\n", todo,
            skipped);
}

static void free_batch(batch *b)
{
    for (size_t k = 0; b->cal && k < b->plan.nsessions; k++)
        ofm_calib_free(b->cal[k]);
    for (size_t i = 0; b->warning && i < b->plan.ntrials; i++)
        free(b->warning[i]);
    free(b->cal);
    free(b->warning);
    free(b->events_detected);
    ofm_sessions_free(&b->plan);
}

enum { B_JOBS = 1, B_STATIC_PATTERN, B_OUT, B_QUIET, B_DRY_RUN, B_UPDATE, B_REPORT,
       B_EVENTS };

static const cli_opt batch_opts[] = {
    {"jobs", 'j', CLI_VALUE, B_JOBS},
    {"static-pattern", 0, CLI_VALUE, B_STATIC_PATTERN},
    {"out", 0, CLI_VALUE, B_OUT},
    {"quiet", 'q', CLI_FLAG, B_QUIET},
    {"dry-run", 'n', CLI_FLAG, B_DRY_RUN},
    {"update", 'u', CLI_FLAG, B_UPDATE},
    {"report", 0, CLI_FLAG, B_REPORT},
    {"events", 0, CLI_VALUE, B_EVENTS},
};

static int batch_option(void *ctx, int id, const char *name, const char *v)
{
    batch *b = ctx;
    char *end;
    long j;
    switch (id) {
    case B_JOBS:
        j = strtol(v, &end, 10);
        if (*end || j < 1 || j > 256)
            return cli_fail("batch", OFM_EUSAGE, "%s: '%s' is not a number from 1 to 256",
                            name, v);
        b->jobs = (int)j;
        break;
    case B_STATIC_PATTERN: b->pattern = v; break;
    case B_OUT: b->outdir = v; break;
    case B_QUIET: b->quiet = 1; break;
    case B_DRY_RUN: b->dry_run = 1; break;
    case B_UPDATE: b->update = 1; break;
    case B_REPORT: b->report = 1; break;
    case B_EVENTS: return cli_events_option("batch", name, v, &b->events);
    }
    return 0;
}

static int batch_operand(void *ctx, const char *arg)
{
    batch *b = ctx;
    if (b->root)
        return cli_fail("batch", OFM_EUSAGE, "unexpected argument '%s'", arg);
    b->root = arg;
    return 0;
}

/* What --report did: one line per report, for the summary. */
typedef struct reports {
    size_t n, failed;
    char **line;             /* n lines, "  report  PATH (N trials)" */
} reports;

static void reports_add(reports *r, int ok, const char *path, int ntrials)
{
    shown sp;
    char line[SHOWN_MAX + 64];
    if (ok)
        snprintf(line, sizeof line, "  report  %s (%d trial%s)", show(&sp, path), ntrials,
                 ntrials == 1 ? "" : "s");
    else
        snprintf(line, sizeof line, "  failed  report %s (the reason above)", show(&sp, path));
    r->failed += !ok;
    char **l = realloc(r->line, (r->n + 1) * sizeof *l);
    if (!l)
        return; /* counted, not listed */
    r->line = l;
    if ((r->line[r->n] = strdup(line)) != NULL)
        r->n++;
}

static void reports_free(reports *r)
{
    for (size_t i = 0; i < r->n; i++)
        free(r->line[i]);
    free(r->line);
}

/* --report: one report.html per session, beside its outputs, over the
 * session's processed trials (written now, or up to date), into r (the
 * failures are printed as they happen and counted). */
static void write_reports(const batch *b, reports *r)
{
    const ofm_sessions *p = &b->plan;
    char **files = malloc((p->ntrials ? p->ntrials : 1) * sizeof *files);
    if (!files) {
        cli_fail("batch", OFM_ENOMEM, "report: out of memory");
        r->failed++;
        return;
    }
    for (size_t k = 0; k < p->nsessions; k++) {
        const ofm_session *s = &p->session[k];
        int n = 0;
        for (size_t i = 0; i < p->ntrials; i++) {
            const ofm_session_trial *t = &p->trial[i];
            plat_stat st;
            if (t->session != (long)k || !t->out || ofm_sessions_is_output(t->path))
                continue;
            if (t->state == OFM_TRIAL_OK ||
                (t->state == OFM_TRIAL_SKIP && plat_stat_path(t->out, &st) == 0 &&
                 st.kind == PLAT_REGULAR))
                files[n++] = t->out;
        }
        if (s->error || n == 0)
            continue;
        char path[4200], dir[4096];
        ofm_path_dir(files[0], dir, sizeof dir);
        snprintf(path, sizeof path, "%s/report.html", dir);
        char title[600];
        snprintf(title, sizeof title, "Oxford Foot Model report: %s",
                 s->rel[0] ? s->rel : s->dir);
        int rc = cli_write_report("batch", files, n, path, NULL, title, 0, OFM_CYCLE_POINTS);
        reports_add(r, rc == 0, path, n);
    }
    free(files);
}

int cmd_batch(int argc, char **argv)
{
    batch b;
    memset(&b, 0, sizeof b);
    b.pattern = "*static*";
    b.jobs = plat_ncpu();
    ofm_error err;
    cli_cmd c = {"batch", batch_opts, sizeof batch_opts / sizeof batch_opts[0], &b.over,
                 batch_usage, batch_option, batch_operand, &b, {0}, 0};
    int prc = cli_parse(&c, argc, argv);
    if (prc >= 0)
        return prc;
    if (!b.root) {
        batch_usage(stderr);
        return OFM_EUSAGE;
    }
    int made = 0; /* folders of --out this run created: gone if it fails */
    if (b.outdir && cli_make_dirs(b.outdir, &made) != 0) {
        int e = errno;
        cli_unmake_dirs(b.outdir, made);
        return cli_fail("batch", OFM_EIO, "%s: cannot create the folder: %s", b.outdir,
                        strerror(e));
    }

    ofm_sessions_options so = {b.pattern, b.outdir, b.update,
                               b.over.pig_mode == OFM_PIG_ONLY};
    int rc = ofm_sessions_scan(b.root, &so, &b.plan, &err);
    const ofm_sessions *p = &b.plan;
    if (rc == OFM_OK && (!(b.cal = calloc(p->nsessions + 1, sizeof *b.cal)) ||
                         !(b.warning = calloc(p->ntrials + 1, sizeof *b.warning)) ||
                         !(b.events_detected = calloc(p->ntrials + 1,
                                                      sizeof *b.events_detected))))
        rc = ofm_error_set(&err, OFM_ENOMEM, "out of memory");
    if (rc != OFM_OK) {
        free_batch(&b);
        cli_unmake_dirs(b.outdir, made);
        return cli_fail("batch", rc, "%s", err.msg);
    }
    if (p->nsessions == 0) {
        shown sr;
        if (p->nc3d && so.static_optional) /* no static needed: no trial */
            cli_fail("batch", 1,
                     "no session found under %s: no walking trial (%zu .c3d file(s) "
                     "seen; *.ofm.c3d and *_processed* files are never inputs)",
                     show(&sr, b.root), p->nc3d);
        else if (p->nc3d)
            cli_fail("batch", 1,
                     "no session found under %s: no file matches "
                     "--static-pattern '%s' (%zu .c3d file(s) seen; *.ofm.c3d "
                     "and *_processed* files are never statics)",
                     show(&sr, b.root), b.pattern, p->nc3d);
        else
            cli_fail("batch", 1, "no session found under %s: no .c3d file",
                     show(&sr, b.root));
        /* what could not be searched may have held the sessions */
        for (size_t i = 0; i < p->ntrials; i++)
            if (p->trial[i].state == OFM_TRIAL_FAIL) {
                shown sp, sw;
                cli_fail("batch", 1, "%s: %s", show(&sp, p->trial[i].path),
                         show(&sw, p->trial[i].reason));
            }
        free_batch(&b);
        cli_unmake_dirs(b.outdir, made);
        return 1;
    }
    size_t todo = 0, failed = 0;
    for (size_t i = 0; i < p->ntrials; i++) {
        todo += p->trial[i].state == OFM_TRIAL_TODO;
        failed += p->trial[i].state == OFM_TRIAL_FAIL;
    }
    if (b.dry_run) {
        print_plan(&b, stdout);
        for (size_t k = 0; k < p->nsessions; k++)
            failed += p->session[k].error != NULL;
        free_batch(&b);
        cli_unmake_dirs(b.outdir, made); /* a dry run writes nothing */
        return failed ? 1 : 0;
    }

    double t0 = progress_now();
    if (!(b.lock = plat_mutex_new())) {
        free_batch(&b);
        cli_unmake_dirs(b.outdir, made);
        return cli_fail("batch", OFM_ENOMEM, "out of memory");
    }
    run_phase(&b, 1);
    for (size_t k = 0; k < p->nsessions && !b.quiet; k++) {
        const ofm_calib *cal = b.cal[k];
        if (cal && cal->warning[0]) { /* once, not per trial */
            shown sp, sw;
            cli_eprintf("ofm batch: warning: %s: %s\n", show(&sp, p->session[k].static_path),
                        show(&sw, cal->warning));
        }
    }
    progress_init(&b.prog, stderr, todo, plat_isatty(stderr), b.quiet);
    /* outputs that replace older ones: the old files are let go on a
     * thread of their own (ext4 with discard waits at that moment) */
    plat_reaper_start();
    run_phase(&b, 2);
    plat_reaper_stop();
    progress_finish(&b.prog);
    plat_mutex_free(b.lock);
    double el = progress_now() - t0;

    size_t ok = 0, warned = 0, skipped = 0, bad_sessions = 0, uptodate = 0;
    failed = 0;
    for (size_t i = 0; i < p->ntrials; i++) {
        const ofm_session_trial *t = &p->trial[i];
        ok += t->state == OFM_TRIAL_OK;
        warned += t->state == OFM_TRIAL_OK && b.warning[i];
        skipped += t->state == OFM_TRIAL_SKIP;
        uptodate += t->state == OFM_TRIAL_SKIP && t->reason &&
                    strcmp(t->reason, OFM_SESSIONS_UP_TO_DATE) == 0;
        failed += t->state == OFM_TRIAL_FAIL;
    }
    size_t failed_early = failed - b.prog.failed; /* before processing: not in the bar */
    for (size_t k = 0; k < p->nsessions; k++)
        bad_sessions += p->session[k].error != NULL;
    /* the reports before the summary, so that it counts them */
    reports rep = {0, 0, NULL};
    if (b.report)
        write_reports(&b, &rep);
    FILE *out = stdout;
    shown sa, sb;
    fprintf(out, "ofm batch: %zu session(s)", p->nsessions);
    if (bad_sessions)
        fprintf(out, " (%zu failed)", bad_sessions);
    fprintf(out, ", processed %zu", ok);
    if (warned)
        fprintf(out, " (%zu with warnings)", warned);
    fprintf(out, ", skipped %zu", skipped);
    if (uptodate)
        fprintf(out, " (%zu up to date)", uptodate);
    fprintf(out, ", failed %zu", failed);
    if (failed_early)
        fprintf(out, " (%zu before processing)", failed_early);
    if (b.report) {
        fprintf(out, ", reports %zu", rep.n - rep.failed);
        if (rep.failed)
            fprintf(out, " (%zu failed)", rep.failed);
    }
    /* the rate is the progress bar's: trials done (ok or failed) over the
     * time the bar ran; the total time includes the static calibrations.
     * With none processed it says nothing (trials that fail at once, with
     * their static, made it tens of thousands a second) */
    fprintf(out, " in %.2f s", el);
    if (ok)
        fprintf(out, " (%.0f trials/s)", progress_rate(&b.prog));
    fputc('\n', out);
    for (size_t k = 0; k < p->nsessions; k++) {
        const ofm_session *s = &p->session[k];
        if (s->error)
            fprintf(out, "  failed  session %s: %s\n", show(&sa, s->dir), show(&sb, s->error));
    }
    for (size_t i = 0; i < p->ntrials; i++) {
        const ofm_session_trial *t = &p->trial[i];
        if (t->state == OFM_TRIAL_FAIL)
            fprintf(out, "  failed  %s: %s\n", show(&sa, t->path), show(&sb, t->reason));
    }
    /* a static's warning once; its trials' warnings follow from it (only
     * one foot can be skipped, else the trial fails) */
    for (size_t k = 0; k < p->nsessions; k++) {
        const ofm_calib *cal = b.cal[k];
        if (cal && cal->warning[0])
            fprintf(out, "  warning %s: %s\n", show(&sa, p->session[k].static_path),
                    show(&sb, cal->warning));
    }
    for (size_t i = 0; i < p->ntrials; i++) {
        const ofm_session_trial *t = &p->trial[i];
        const ofm_calib *cal = t->session >= 0 ? b.cal[t->session] : NULL;
        if (t->state == OFM_TRIAL_OK && b.warning[i] && !(cal && cal->warning[0]))
            fprintf(out, "  warning %s: %s\n", show(&sa, t->path), show(&sb, b.warning[i]));
    }
    for (size_t i = 0; i < p->ntrials; i++) {
        const ofm_session_trial *t = &p->trial[i];
        /* up-to-date trials are counted above, not listed; -q lists no skip */
        if (t->state == OFM_TRIAL_SKIP && !ofm_sessions_is_output(t->path) && !b.quiet &&
            !(t->reason && strcmp(t->reason, OFM_SESSIONS_UP_TO_DATE) == 0))
            fprintf(out, "  skipped %s: %s\n", show(&sa, t->path), show(&sb, t->reason));
    }
    /* gait events: said once for the run (the detail: ofm events) */
    size_t ndet_trials = 0, ndet = 0;
    for (size_t i = 0; i < p->ntrials; i++)
        if (p->trial[i].state == OFM_TRIAL_OK && b.events_detected[i]) {
            ndet_trials++;
            ndet += b.events_detected[i];
        }
    if (ndet_trials && !b.quiet)
        cli_eprintf("ofm batch: gait events: %zu detected in %zu trial(s) without any "
                "(--events keep to keep only the trials' own)\n", ndet, ndet_trials);
    for (size_t i = 0; i < rep.n; i++)
        fprintf(out, "%s\n", rep.line[i]);
    size_t bad_reports = rep.failed;
    reports_free(&rep);
    free_batch(&b);
    /* a failed run leaves no folder it created: only the empty ones go
     * (rmdir), the outputs of the trials that worked stay */
    if (failed || bad_sessions)
        cli_unmake_dirs(b.outdir, made);
    return failed || bad_sessions || bad_reports ? 1 : 0;
}
