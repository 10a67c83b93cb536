/*
 * cli_batch.c — `ofm batch ROOT`: process every walking trial of a tree of
 * sessions with a pool of threads.
 *
 * A session is a folder holding a static trial (the one file that matches
 * --static-pattern, default *static*, case-insensitive); its other .c3d
 * files are walking trials. A folder where several files match is a failed
 * session (guessing which one is the static would silently calibrate on the
 * wrong trial); its walking trials fail, other sessions go on. Our own outputs (*.ofm.c3d) and Vicon's
 * *_processed* files are never inputs. Each session's static is calibrated
 * once (phase 1, in parallel across sessions), then every walking trial is
 * read once, processed, its outputs added to the same in-memory C3D and
 * written as <trial>.ofm.c3d beside it or under --out mirroring the tree
 * (phase 2). Inputs are never modified; the writer goes through a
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
#include "platform/platform.h"
#include "util/paths.h"
#include "util/text.h"

#include <ctype.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_DEPTH = 64 };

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

typedef struct session {
    char *dir;               /* folder path as found under ROOT */
    char *rel;               /* folder relative to ROOT ("" for ROOT) */
    char *static_path;       /* "" when discovery already failed */
    ofm_calib *cal;          /* phase 1 result, NULL when it failed */
    char *error;             /* discovery or phase 1 failure message */
} session;

typedef enum { T_TODO, T_OK, T_SKIP, T_FAIL } trial_state;

/* The skip reason of -u: counted in the summary, not listed per trial. */
#define UP_TO_DATE "output newer than the trial and its static"

typedef struct trial {
    char *path;
    char *out;               /* output path */
    long session;            /* index, -1 = no static in its folder */
    trial_state state;
    char *reason;            /* skip/fail reason (malloc'd) */
    char *warning;           /* outputs warning of an ok trial, or NULL */
    size_t events_detected;  /* gait events detected (the trial had none) */
} trial;

typedef struct batch {
    /* options */
    const char *root, *outdir, *pattern;
    int jobs, quiet, dry_run, update, report;
    ofm_events_mode events;  /* --events */
    ofm_settings over;
    /* discovered */
    session *sessions;
    size_t nsessions, cap_sessions;
    trial *trials;
    size_t ntrials, cap_trials;
    size_t nc3d;             /* .c3d files seen, for the no-session message */
    /* run */
    plat_mutex *lock;
    size_t next;             /* next work item of the current phase */
    int phase;
    progress prog;
} batch;

static int ends_with_nocase(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (n < m)
        return 0;
    for (size_t i = 0; i < m; i++) {
        char a = s[n - m + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z')
            a = (char)(a + 32);
        if (b >= 'A' && b <= 'Z')
            b = (char)(b + 32);
        if (a != b)
            return 0;
    }
    return 1;
}

static void lower(char *d, const char *s, size_t size)
{
    size_t i = 0;
    for (; s[i] && i + 1 < size; i++)
        d[i] = s[i] >= 'A' && s[i] <= 'Z' ? (char)(s[i] + 32) : s[i];
    d[i] = '\0';
}

static int matches_nocase(const char *pattern, const char *name)
{
    char p[512], n[512];
    lower(p, pattern, sizeof p);
    lower(n, name, sizeof n);
    return plat_glob_match(p, n);
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* ---- discovery -------------------------------------------------------- */

/* A trial's output path, its input path and its index, sorted by the
 * output ASCII case-insensitively (a file system that folds case makes
 * trial.ofm.c3d and Trial.ofm.c3d one file), then by the input path: the
 * order is total, so it is the same whatever qsort the C library has. */
typedef struct out_ref {
    const char *out, *path;
    size_t i;
} out_ref;

static int cmp_out_nocase(const void *a, const void *b)
{
    const char *x = ((const out_ref *)a)->out, *y = ((const out_ref *)b)->out;
    for (;; x++, y++) {
        int cx = tolower((unsigned char)*x), cy = tolower((unsigned char)*y);
        if (cx != cy || !cx)
            return cx - cy;
    }
}

static int cmp_out_then_path(const void *a, const void *b)
{
    int c = cmp_out_nocase(a, b);
    return c ? c : strcmp(((const out_ref *)a)->path, ((const out_ref *)b)->path);
}

static int fail_trial(trial *t, const char *fmt, const char *a, const char *b)
{
    char why[9000];
    snprintf(why, sizeof why, fmt, a, b);
    free(t->reason);
    t->state = T_FAIL;
    return (t->reason = strdup(why)) ? OFM_OK : OFM_ENOMEM;
}

/* Two trials may never write one output: trial.c3d and trial.C3D (or
 * Trial.c3d on a case-folding file system) both map to trial.ofm.c3d, and
 * both would report ok with one result lost. The later one (in path order)
 * fails with the reason; so does a trial whose output would be one of the
 * batch's inputs. Single-threaded, before any work starts. */
static int check_output_names(batch *b)
{
    size_t n = 0;
    out_ref *ref = malloc((b->ntrials ? b->ntrials : 1) * sizeof *ref);
    if (!ref)
        return OFM_ENOMEM;
    int rc = OFM_OK;
    for (size_t i = 0; i < b->ntrials && rc == OFM_OK; i++) {
        trial *t = &b->trials[i];
        if (!t->out || t->state == T_FAIL)
            continue;
        const char *stat = t->session >= 0
                               ? b->sessions[t->session].static_path : NULL;
        if (cli_same_file(t->out, t->path) ||
            (stat && *stat && cli_same_file(t->out, stat)))
            rc = fail_trial(t, "not processed: its output %s would replace "
                               "an input%s", t->out, "");
        else
            ref[n++] = (out_ref){t->out, t->path, i};
    }
    qsort(ref, n, sizeof *ref, cmp_out_then_path);
    /* each run of equal names starts with the one kept: the first in path
     * order (with glibc's stable sort and an unstable one, as MinGW's, the
     * same trial is kept and named) */
    size_t first = 0;
    for (size_t k = 1; k < n && rc == OFM_OK; k++) {
        if (cmp_out_nocase(&ref[first], &ref[k]) != 0) {
            first = k;
            continue;
        }
        const trial *kept = &b->trials[ref[first].i];
        trial *t = &b->trials[ref[k].i];
        rc = fail_trial(t, "not processed: its output %s is also the output "
                           "of %s (the names differ only in case); rename one "
                           "of them", t->out, kept->path);
    }
    free(ref);
    return rc;
}

static int add_trial(batch *b, const char *path, const char *out, long sess,
                     trial_state st, const char *reason)
{
    if (b->ntrials == b->cap_trials) {
        size_t nc = b->cap_trials ? b->cap_trials * 2 : 64;
        trial *t = realloc(b->trials, nc * sizeof *t);
        if (!t)
            return OFM_ENOMEM;
        b->trials = t;
        b->cap_trials = nc;
    }
    trial *t = &b->trials[b->ntrials];
    memset(t, 0, sizeof *t);
    t->path = strdup(path);
    t->out = out ? strdup(out) : NULL;
    t->reason = reason ? strdup(reason) : NULL;
    t->session = sess;
    t->state = st;
    if (!t->path || (out && !t->out) || (reason && !t->reason)) {
        free(t->path);
        free(t->out);
        free(t->reason);
        return OFM_ENOMEM;
    }
    b->ntrials++;
    return OFM_OK;
}

/* error: NULL, or why the session fails before any work (then
 * static_path is ""). */
static long add_session(batch *b, const char *dir, const char *rel,
                        const char *static_path, const char *error)
{
    if (b->nsessions == b->cap_sessions) {
        size_t nc = b->cap_sessions ? b->cap_sessions * 2 : 16;
        session *s = realloc(b->sessions, nc * sizeof *s);
        if (!s)
            return -1;
        b->sessions = s;
        b->cap_sessions = nc;
    }
    session *s = &b->sessions[b->nsessions];
    memset(s, 0, sizeof *s);
    s->dir = strdup(dir);
    s->rel = strdup(rel);
    s->static_path = strdup(static_path);
    s->error = error ? strdup(error) : NULL;
    if (!s->dir || !s->rel || !s->static_path || (error && !s->error)) {
        free(s->dir);
        free(s->rel);
        free(s->static_path);
        free(s->error);
        return -1;
    }
    return (long)b->nsessions++;
}

/* --update: out exists and is newer than both inputs. */
static int up_to_date(const char *out, const char *in, const char *stat_path)
{
    plat_stat so, si, ss;
    if (plat_stat_path(out, &so) != 0 || plat_stat_path(in, &si) != 0 ||
        plat_stat_path(stat_path, &ss) != 0 || so.kind != PLAT_REGULAR ||
        si.kind == PLAT_MISSING || ss.kind == PLAT_MISSING)
        return 0;
    return so.mtime_ns > si.mtime_ns && so.mtime_ns > ss.mtime_ns;
}

/* Output path for trial `name` (ends in .c3d) of folder rel. */
static int output_path(const batch *b, const char *dir, const char *rel,
                       const char *name, char *out, size_t size)
{
    size_t stem = strlen(name) - 4; /* drop ".c3d" */
    int n;
    if (b->outdir)
        n = snprintf(out, size, "%s%s%s/%.*s.ofm.c3d", b->outdir,
                     *rel ? "/" : "", rel, (int)stem, name);
    else
        n = snprintf(out, size, "%s/%.*s.ofm.c3d", dir, (int)stem, name);
    return n > 0 && (size_t)n < size ? 0 : -1;
}

/* A static trial candidate: matches the pattern and is not one of our
 * outputs or a Vicon-processed file. */
static int is_static(const batch *b, const char *name)
{
    return !ends_with_nocase(name, ".ofm.c3d") &&
           !matches_nocase("*_processed*", name) &&
           matches_nocase(b->pattern, name);
}

/* Why a folder with ncand > 1 static candidates fails: the candidates (the
 * first few) and what to do. */
static void ambiguous_static(const batch *b, char **files, size_t nf,
                             size_t ncand, char *why, size_t size)
{
    size_t n = (size_t)snprintf(why, size,
                                "%zu files match --static-pattern '%s':",
                                ncand, b->pattern);
    const char *first = NULL;
    size_t listed = 0;
    for (size_t i = 0; i < nf && n < size; i++) {
        if (!is_static(b, files[i]))
            continue;
        if (!first)
            first = files[i];
        if (listed == 4 || n + strlen(files[i]) + 64 > size / 2) {
            n += (size_t)snprintf(why + n, size - n, " ...");
            break;
        }
        n += (size_t)snprintf(why + n, size - n, "%s %s", listed ? "," : "",
                              files[i]);
        listed++;
    }
    if (n < size)
        snprintf(why + n, size - n,
                 "; which is the static trial? Give --static-pattern a "
                 "pattern matching only one (e.g. --static-pattern '%.200s')",
                 first ? first : "");
}

struct visited;
static int scan_entries(batch *b, const char *dir, const char *rel,
                        struct visited *seen, ofm_error *err);

/* Folders already scanned (device, inode): a symlink to one of them, an
 * ancestor or a sibling, must not make its trials run twice. */
typedef struct visited {
    size_t n, cap, depth;
    uint64_t *dev;
    uint64_t *ino;
} visited;

static int scan_dir(batch *b, const char *dir, const char *rel,
                    visited *seen, ofm_error *err)
{
    plat_stat self;
    if (plat_stat_path(dir, &self) != 0)
        return ofm_error_set(err, OFM_EIO, "%s: %s", dir, strerror(errno));
    if (self.kind != PLAT_DIR)
        return ofm_error_set(err, OFM_EIO, "%s: %s", dir,
                             strerror(self.kind == PLAT_MISSING ? ENOENT : ENOTDIR));
    for (size_t k = 0; k < seen->n; k++)
        if (seen->dev[k] == self.dev && seen->ino[k] == self.ino)
            return OFM_OK;
    if (seen->depth >= MAX_DEPTH) /* not searched, and said so */
        return add_trial(b, dir, NULL, -1, T_FAIL,
                         "not searched: deeper than 64 folders below the root") == OFM_OK
                   ? OFM_OK
                   : ofm_error_set(err, OFM_ENOMEM, "out of memory");
    if (seen->n == seen->cap) {
        size_t nc = seen->cap ? seen->cap * 2 : 64;
        uint64_t *d = realloc(seen->dev, nc * sizeof *d);
        if (d)
            seen->dev = d;
        uint64_t *i = realloc(seen->ino, nc * sizeof *i);
        if (i)
            seen->ino = i;
        if (!d || !i)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        seen->cap = nc;
    }
    seen->dev[seen->n] = self.dev;
    seen->ino[seen->n] = self.ino;
    seen->n++;
    seen->depth++;
    int rc = scan_entries(b, dir, rel, seen, err);
    seen->depth--;
    return rc;
}

/* One folder: its .c3d files become a session + trials; then its
 * subfolders, in name order. */
static int scan_entries(batch *b, const char *dir, const char *rel,
                        visited *seen, ofm_error *err)
{
    plat_dir *d = plat_dir_open(dir);
    if (!d && seen->depth > 1) {
        /* an unreadable subfolder is one failure, not the end of the run */
        char why[512];
        snprintf(why, sizeof why, "cannot read folder: %s", strerror(errno));
        return add_trial(b, dir, NULL, -1, T_FAIL, why) == OFM_OK
                   ? OFM_OK
                   : ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    if (!d)
        return ofm_error_set(err, OFM_EIO, "%s: %s", dir, strerror(errno));
    char **files = NULL, **subs = NULL;
    size_t nf = 0, ns = 0, capf = 0, caps = 0;
    int rc = OFM_OK;
    const char *e;
    while ((e = plat_dir_next(d)) != NULL) {
        if (e[0] == '.')
            continue;
        char path[4096];
        plat_stat st;
        if (snprintf(path, sizeof path, "%s/%s", dir, e) >= (int)sizeof path) {
            rc = add_trial(b, dir, NULL, -1, T_FAIL, "a name in it makes a path too long");
            if (rc != OFM_OK)
                break;
            continue;
        }
        /* an entry listed but not examined (a folder that can be read but
         * not entered, a link to nothing) may be a trial or a session:
         * a failure, never a silent skip */
        int serr = plat_stat_path(path, &st) != 0 ? errno : 0;
        if (serr || st.kind == PLAT_MISSING) {
            char why[512];
            snprintf(why, sizeof why, "cannot examine: %s",
                     serr ? strerror(serr) : "a link to nothing (or gone)");
            rc = add_trial(b, path, NULL, -1, T_FAIL, why);
            if (rc != OFM_OK)
                break;
            continue;
        }
        int isdir = st.kind == PLAT_DIR;
        char ***list = isdir ? &subs : &files;
        size_t *n = isdir ? &ns : &nf;
        size_t *cap = isdir ? &caps : &capf;
        if (!isdir && (st.kind != PLAT_REGULAR || !ends_with_nocase(e, ".c3d")))
            continue;
        if (*n == *cap) {
            size_t nc = *cap ? *cap * 2 : 16;
            char **l = realloc(*list, nc * sizeof *l);
            if (!l) {
                rc = OFM_ENOMEM;
                break;
            }
            *list = l;
            *cap = nc;
        }
        if (!((*list)[*n] = strdup(e))) {
            rc = OFM_ENOMEM;
            break;
        }
        (*n)++;
    }
    plat_dir_close(d);
    b->nc3d += nf;
    if (rc == OFM_OK && nf) {
        qsort(files, nf, sizeof *files, cmp_str);
        const char *stat_name = NULL;
        size_t ncand = 0;
        for (size_t i = 0; i < nf; i++)
            if (is_static(b, files[i]) && !ncand++)
                stat_name = files[i];
        long sess = -1;
        if (ncand == 1) {
            char sp[4096];
            snprintf(sp, sizeof sp, "%s/%s", dir, stat_name);
            sess = add_session(b, dir, rel, sp, NULL);
        } else if (ncand > 1) {
            char why[1024];
            ambiguous_static(b, files, nf, ncand, why, sizeof why);
            sess = add_session(b, dir, rel, "", why);
        }
        if (ncand && sess < 0)
            rc = OFM_ENOMEM;
        for (size_t i = 0; i < nf && rc == OFM_OK; i++) {
            const char *f = files[i];
            char path[4096], out[4096];
            snprintf(path, sizeof path, "%s/%s", dir, f);
            if (f == stat_name || (ncand > 1 && is_static(b, f)))
                continue;
            if (ends_with_nocase(f, ".ofm.c3d"))
                rc = add_trial(b, path, NULL, -1, T_SKIP, "openofm output");
            else if (matches_nocase("*_processed*", f))
                rc = add_trial(b, path, NULL, -1, T_SKIP,
                               "already processed (*_processed*)");
            else if (ncand > 1)
                rc = add_trial(b, path, NULL, sess, T_FAIL,
                               "not processed: several static trials in its "
                               "folder (see the failed session)");
            else if (sess < 0)
                rc = add_trial(b, path, NULL, -1, T_SKIP,
                               "no static trial in this folder");
            else if (output_path(b, dir, rel, f, out, sizeof out) != 0)
                rc = add_trial(b, path, NULL, -1, T_FAIL, "path too long");
            else if (b->update &&
                     up_to_date(out, path, b->sessions[sess].static_path))
                rc = add_trial(b, path, out, sess, T_SKIP, UP_TO_DATE);
            else
                rc = add_trial(b, path, out, sess, T_TODO, NULL);
        }
    }
    for (size_t i = 0; i < nf; i++)
        free(files[i]);
    free(files);
    if (rc == OFM_OK && ns) {
        qsort(subs, ns, sizeof *subs, cmp_str);
        for (size_t i = 0; i < ns && rc == OFM_OK; i++) {
            char sd[4096], sr[4096];
            /* an --out folder inside ROOT holds outputs, not sessions */
            snprintf(sd, sizeof sd, "%s/%s", dir, subs[i]);
            snprintf(sr, sizeof sr, "%s%s%s", rel, *rel ? "/" : "", subs[i]);
            if (b->outdir && strcmp(sd, b->outdir) == 0)
                continue;
            rc = scan_dir(b, sd, sr, seen, err);
        }
    }
    for (size_t i = 0; i < ns; i++)
        free(subs[i]);
    free(subs);
    if (rc == OFM_ENOMEM)
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
    return rc;
}

/* ---- work ------------------------------------------------------------- */

static void run_session(batch *b, session *s)
{
    ofm_error err;
    ofm_error_clear(&err);
    if (s->error) /* failed at discovery */
        return;
    if (ofm_run_static(s->static_path, &b->over, &s->cal, &err) != OFM_OK)
        s->error = strdup(err.msg[0] ? err.msg : "calibration failed");
}

static int process_trial(const batch *b, trial *t, ofm_error *err)
{
    const session *s = &b->sessions[t->session];
    if (!s->cal)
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
        cli_dynamic_settings(c, s->cal, &b->over, &dyn);
        char evmsg[512];
        rc = cli_trial_events(c, b->events, evmsg, sizeof evmsg, &t->events_detected, err);
        /* in blocks, so -j N long trials do not each hold their outputs */
        if (rc == OFM_OK)
            rc = ofm_process_c3d_files_q(c, t->path, s->cal, &dyn, t->out, NULL, 0,
                                         warning, 512, &q, err);
        /* the data quality's warnings (outliers) join the foot's */
        for (size_t i = 0; q && i < q->nentries; i++) {
            size_t n = strlen(warning);
            if (n + 3 >= sizeof warning)
                break;
            if (n)
                memcpy(warning + n, "; ", 3), n += 2;
            if (!ofm_quality_warning(q, i, dyn.replace4 >= 0
                                               ? dyn.replace4
                                               : s->cal->version != OFM_V1_1,
                                     warning + n, sizeof warning - n))
                warning[n ? n - 2 : 0] = '\0';
        }
        ofm_quality_free(q);
        if (warning[0] && !(t->warning = strdup(warning)) && rc == OFM_OK)
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    ofm_c3d_free(c);
    return rc;
}

/* One finished trial on the progress stream. progress_step() only knows ok
 * or failed, so an ok trial with a warning gets its own line here, in the
 * same format ("[i/n] path: ok (warning: ...)"; above the bar on a terminal). */
static void report_trial(progress *p, const trial *t)
{
    int ok = t->state == T_OK;
    if (!ok || !t->warning || p->quiet) {
        progress_step(p, t->path, ok, t->reason);
        return;
    }
    shown sp, sw;
    if (p->tty) {
        fprintf(p->out, "\r\033[Kwarning %s: %s\n", show(&sp, t->path),
                show(&sw, t->warning));
        p->last_draw = 0.0; /* redraw the bar below it now */
        progress_step(p, t->path, 1, NULL);
        return;
    }
    p->quiet = 1; /* count it, print our own line */
    progress_step(p, t->path, 1, NULL);
    p->quiet = 0;
    fprintf(p->out, "[%zu/%zu] %s: ok (warning: %s)\n", p->done, p->total,
            show(&sp, t->path), show(&sw, t->warning));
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
            if (i >= b->nsessions)
                return;
            run_session(b, &b->sessions[i]);
            continue;
        }
        if (i >= b->ntrials)
            return;
        trial *t = &b->trials[i];
        if (t->state != T_TODO)
            continue;
        ofm_error err;
        ofm_error_clear(&err);
        int rc = process_trial(b, t, &err);
        plat_mutex_lock(b->lock);
        t->state = rc == OFM_OK ? T_OK : T_FAIL;
        if (rc != OFM_OK)
            t->reason = strdup(err.msg[0] ? err.msg : "failed");
        report_trial(&b->prog, t);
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
          "the static with a narrower pattern); the others go on.\n"
          "\n"
          "options:\n"
          "  -j, --jobs N           worker threads (default: number of cores)\n"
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
    size_t todo = 0, bad = 0;
    shown a, c;
    for (size_t k = 0; k < b->nsessions; k++) {
        const session *s = &b->sessions[k];
        if (s->error) {
            fprintf(f, "session %s\n  FAILED  %s\n", show(&a, s->dir), show(&c, s->error));
            bad++;
            continue;
        }
        fprintf(f, "session %s\n  static  %s\n", show(&a, s->dir), show(&c, s->static_path));
        for (size_t i = 0; i < b->ntrials; i++) {
            const trial *t = &b->trials[i];
            if (t->session == (long)k && t->state == T_TODO) {
                fprintf(f, "  walking %s -> %s\n", show(&a, t->path), show(&c, t->out));
                todo++;
            }
        }
    }
    size_t skipped = 0;
    for (size_t i = 0; i < b->ntrials; i++) {
        const trial *t = &b->trials[i];
        if (t->state == T_TODO)
            continue;
        skipped++;
        if (!ends_with_nocase(t->path, ".ofm.c3d"))
            fprintf(f, "%s %s: %s\n", t->state == T_FAIL ? "fail   " : "skip   ",
                    show(&a, t->path), show(&c, t->reason));
    }
    fprintf(f, "ofm batch: dry run: %zu session(s)", b->nsessions);
    if (bad)
        fprintf(f, " (%zu failed)", bad);
    fprintf(f, ", %zu trial(s) to process, %zu not processed\n", todo,
            skipped);
}

static void free_batch(batch *b)
{
    for (size_t i = 0; i < b->nsessions; i++) {
        free(b->sessions[i].dir);
        free(b->sessions[i].rel);
        free(b->sessions[i].static_path);
        free(b->sessions[i].error);
        ofm_calib_free(b->sessions[i].cal);
    }
    free(b->sessions);
    for (size_t i = 0; i < b->ntrials; i++) {
        free(b->trials[i].path);
        free(b->trials[i].out);
        free(b->trials[i].reason);
        free(b->trials[i].warning);
    }
    free(b->trials);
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
    char **files = malloc((b->ntrials ? b->ntrials : 1) * sizeof *files);
    if (!files) {
        cli_fail("batch", OFM_ENOMEM, "report: out of memory");
        r->failed++;
        return;
    }
    for (size_t k = 0; k < b->nsessions; k++) {
        const session *s = &b->sessions[k];
        int n = 0;
        for (size_t i = 0; i < b->ntrials; i++) {
            const trial *t = &b->trials[i];
            plat_stat st;
            if (t->session != (long)k || !t->out ||
                ends_with_nocase(t->path, ".ofm.c3d"))
                continue;
            if (t->state == T_OK ||
                (t->state == T_SKIP && plat_stat_path(t->out, &st) == 0 &&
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

    visited seen = {0, 0, 0, NULL, NULL};
    int rc = scan_dir(&b, b.root, "", &seen, &err);
    free(seen.dev);
    free(seen.ino);
    if (rc == OFM_OK && check_output_names(&b) != OFM_OK)
        rc = ofm_error_set(&err, OFM_ENOMEM, "out of memory");
    if (rc != OFM_OK) {
        free_batch(&b);
        cli_unmake_dirs(b.outdir, made);
        return cli_fail("batch", rc, "%s", err.msg);
    }
    if (b.nsessions == 0) {
        shown sr;
        if (b.nc3d)
            cli_fail("batch", 1,
                     "no session found under %s: no file matches "
                     "--static-pattern '%s' (%zu .c3d file(s) seen; *.ofm.c3d "
                     "and *_processed* files are never statics)",
                     show(&sr, b.root), b.pattern, b.nc3d);
        else
            cli_fail("batch", 1, "no session found under %s: no .c3d file",
                     show(&sr, b.root));
        /* what could not be searched may have held the sessions */
        for (size_t i = 0; i < b.ntrials; i++)
            if (b.trials[i].state == T_FAIL) {
                shown sp, sw;
                cli_fail("batch", 1, "%s: %s", show(&sp, b.trials[i].path),
                         show(&sw, b.trials[i].reason));
            }
        free_batch(&b);
        cli_unmake_dirs(b.outdir, made);
        return 1;
    }
    size_t todo = 0, failed = 0;
    for (size_t i = 0; i < b.ntrials; i++) {
        todo += b.trials[i].state == T_TODO;
        failed += b.trials[i].state == T_FAIL;
    }
    if (b.dry_run) {
        print_plan(&b, stdout);
        for (size_t k = 0; k < b.nsessions; k++)
            failed += b.sessions[k].error != NULL;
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
    for (size_t k = 0; k < b.nsessions && !b.quiet; k++) {
        const session *s = &b.sessions[k];
        if (s->cal && s->cal->warning[0]) { /* once, not per trial */
            shown sp, sw;
            cli_eprintf("ofm batch: warning: %s: %s\n", show(&sp, s->static_path),
                        show(&sw, s->cal->warning));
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
    for (size_t i = 0; i < b.ntrials; i++) {
        const trial *t = &b.trials[i];
        ok += t->state == T_OK;
        warned += t->state == T_OK && t->warning;
        skipped += t->state == T_SKIP;
        uptodate += t->state == T_SKIP && t->reason && strcmp(t->reason, UP_TO_DATE) == 0;
        failed += t->state == T_FAIL;
    }
    size_t failed_early = failed - b.prog.failed; /* before processing: not in the bar */
    for (size_t k = 0; k < b.nsessions; k++)
        bad_sessions += b.sessions[k].error != NULL;
    /* the reports before the summary, so that it counts them */
    reports rep = {0, 0, NULL};
    if (b.report)
        write_reports(&b, &rep);
    FILE *out = stdout;
    shown sa, sb;
    fprintf(out, "ofm batch: %zu session(s)", b.nsessions);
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
     * time the bar ran; the total time includes the static calibrations */
    fprintf(out, " in %.2f s (%.0f trials/s)\n", el, progress_rate(&b.prog));
    for (size_t k = 0; k < b.nsessions; k++) {
        const session *s = &b.sessions[k];
        if (s->error)
            fprintf(out, "  failed  session %s: %s\n", show(&sa, s->dir), show(&sb, s->error));
    }
    for (size_t i = 0; i < b.ntrials; i++) {
        const trial *t = &b.trials[i];
        if (t->state == T_FAIL)
            fprintf(out, "  failed  %s: %s\n", show(&sa, t->path), show(&sb, t->reason));
    }
    /* a static's warning once; its trials' warnings follow from it (only
     * one foot can be skipped, else the trial fails) */
    for (size_t k = 0; k < b.nsessions; k++) {
        const session *s = &b.sessions[k];
        if (s->cal && s->cal->warning[0])
            fprintf(out, "  warning %s: %s\n", show(&sa, s->static_path),
                    show(&sb, s->cal->warning));
    }
    for (size_t i = 0; i < b.ntrials; i++) {
        const trial *t = &b.trials[i];
        const session *s = t->session >= 0 ? &b.sessions[t->session] : NULL;
        if (t->state == T_OK && t->warning &&
            !(s && s->cal && s->cal->warning[0]))
            fprintf(out, "  warning %s: %s\n", show(&sa, t->path), show(&sb, t->warning));
    }
    for (size_t i = 0; i < b.ntrials; i++) {
        const trial *t = &b.trials[i];
        /* up-to-date trials are counted above, not listed; -q lists no skip */
        if (t->state == T_SKIP && !ends_with_nocase(t->path, ".ofm.c3d") && !b.quiet &&
            !(t->reason && strcmp(t->reason, UP_TO_DATE) == 0))
            fprintf(out, "  skipped %s: %s\n", show(&sa, t->path), show(&sb, t->reason));
    }
    /* gait events: said once for the run (the detail: ofm events) */
    size_t ndet_trials = 0, ndet = 0;
    for (size_t i = 0; i < b.ntrials; i++)
        if (b.trials[i].state == T_OK && b.trials[i].events_detected) {
            ndet_trials++;
            ndet += b.trials[i].events_detected;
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
