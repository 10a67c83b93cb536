/*
 * sessions.c — the sessions and walking trials of a folder tree
 * (ofm/sessions.h): `ofm batch`'s discovery, in the library so that a
 * binding finds the same sessions as the command.
 */
#include "ofm/sessions.h"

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

/* What a scan reads: the plan it fills and the options. */
typedef struct scan {
    ofm_sessions *s;
    const char *outdir, *pattern;
    int update, static_optional;
} scan;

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

static int fail_trial(ofm_sessions *s, size_t i, const char *fmt, const char *a,
                      const char *b)
{
    char why[9000];
    snprintf(why, sizeof why, fmt, a, b);
    return ofm_sessions_set_trial(s, i, OFM_TRIAL_FAIL, why);
}

/* Two trials may never write one output: trial.c3d and trial.C3D (or
 * Trial.c3d on a case-folding file system) both map to trial.ofm.c3d, and
 * both would report ok with one result lost. The later one (in path order)
 * fails with the reason; so does a trial whose output would be one of the
 * batch's inputs. Single-threaded, before any work starts. */
static int check_output_names(ofm_sessions *b)
{
    size_t n = 0;
    out_ref *ref = malloc((b->ntrials ? b->ntrials : 1) * sizeof *ref);
    if (!ref)
        return OFM_ENOMEM;
    int rc = OFM_OK;
    for (size_t i = 0; i < b->ntrials && rc == OFM_OK; i++) {
        const ofm_session_trial *t = &b->trial[i];
        if (!t->out || t->state == OFM_TRIAL_FAIL)
            continue;
        const char *stat = t->session >= 0
                               ? b->session[t->session].static_path : NULL;
        if (ofm_same_path(t->out, t->path) ||
            (stat && *stat && ofm_same_path(t->out, stat)))
            rc = fail_trial(b, i, "not processed: its output %s would replace "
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
        const ofm_session_trial *kept = &b->trial[ref[first].i];
        const ofm_session_trial *t = &b->trial[ref[k].i];
        rc = fail_trial(b, ref[k].i, "not processed: its output %s is also the output "
                           "of %s (the names differ only in case); rename one "
                           "of them", t->out, kept->path);
    }
    free(ref);
    return rc;
}

static int add_trial(ofm_sessions *b, const char *path, const char *out, long sess,
                     ofm_trial_state st, const char *reason)
{
    if (b->ntrials == b->cap_trials) {
        size_t nc = b->cap_trials ? b->cap_trials * 2 : 64;
        ofm_session_trial *t = realloc(b->trial, nc * sizeof *t);
        if (!t)
            return OFM_ENOMEM;
        b->trial = t;
        b->cap_trials = nc;
    }
    ofm_session_trial *t = &b->trial[b->ntrials];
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
static long add_session(ofm_sessions *b, const char *dir, const char *rel,
                        const char *static_path, const char *error)
{
    if (b->nsessions == b->cap_sessions) {
        size_t nc = b->cap_sessions ? b->cap_sessions * 2 : 16;
        ofm_session *s = realloc(b->session, nc * sizeof *s);
        if (!s)
            return -1;
        b->session = s;
        b->cap_sessions = nc;
    }
    ofm_session *s = &b->session[b->nsessions];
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

/* --update: out exists and is newer than both inputs (than the trial
 * alone in a session without a static: stat_path ""). */
static int up_to_date(const char *out, const char *in, const char *stat_path)
{
    plat_stat so, si, ss;
    if (plat_stat_path(out, &so) != 0 || plat_stat_path(in, &si) != 0 ||
        so.kind != PLAT_REGULAR || si.kind == PLAT_MISSING)
        return 0;
    if (!stat_path[0])
        return so.mtime_ns > si.mtime_ns;
    if (plat_stat_path(stat_path, &ss) != 0 || ss.kind == PLAT_MISSING)
        return 0;
    return so.mtime_ns > si.mtime_ns && so.mtime_ns > ss.mtime_ns;
}

/* A file of a folder that is a walking trial when the folder is a session:
 * neither one of our outputs nor a Vicon-processed file. */
static int is_input(const char *name)
{
    return !ofm_text_ends_nocase(name, ".ofm.c3d") && !matches_nocase("*_processed*", name);
}

/* Output path for trial `name` (ends in .c3d) of folder rel. */
static int output_path(const scan *b, const char *dir, const char *rel,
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
static int is_static(const scan *b, const char *name)
{
    return is_input(name) && matches_nocase(b->pattern, name);
}

/* Why a folder with ncand > 1 static candidates fails: the candidates (the
 * first few) and what to do. */
static void ambiguous_static(const scan *b, char **files, size_t nf,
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
static int scan_entries(scan *b, const char *dir, const char *rel,
                        struct visited *seen, ofm_error *err);

/* Folders already scanned (device, inode): a symlink to one of them, an
 * ancestor or a sibling, must not make its trials run twice. */
typedef struct visited {
    size_t n, cap, depth;
    uint64_t *dev;
    uint64_t *ino;
} visited;

static int scan_dir(scan *b, const char *dir, const char *rel,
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
        return add_trial(b->s, dir, NULL, -1, OFM_TRIAL_FAIL,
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
static int scan_entries(scan *b, const char *dir, const char *rel,
                        visited *seen, ofm_error *err)
{
    plat_dir *d = plat_dir_open(dir);
    if (!d && seen->depth > 1) {
        /* an unreadable subfolder is one failure, not the end of the run */
        char why[512];
        snprintf(why, sizeof why, "cannot read folder: %s", strerror(errno));
        return add_trial(b->s, dir, NULL, -1, OFM_TRIAL_FAIL, why) == OFM_OK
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
            rc = add_trial(b->s, dir, NULL, -1, OFM_TRIAL_FAIL, "a name in it makes a path too long");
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
            rc = add_trial(b->s, path, NULL, -1, OFM_TRIAL_FAIL, why);
            if (rc != OFM_OK)
                break;
            continue;
        }
        int isdir = st.kind == PLAT_DIR;
        char ***list = isdir ? &subs : &files;
        size_t *n = isdir ? &ns : &nf;
        size_t *cap = isdir ? &caps : &capf;
        if (!isdir && (st.kind != PLAT_REGULAR || !ofm_text_ends_nocase(e, ".c3d")))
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
    b->s->nc3d += nf;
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
            sess = add_session(b->s, dir, rel, sp, NULL);
        } else if (ncand > 1) {
            char why[1024];
            ambiguous_static(b, files, nf, ncand, why, sizeof why);
            sess = add_session(b->s, dir, rel, "", why);
        }
        /* no static: a session of its trials alone when that is asked for
         * and the folder holds one (outputs alone make no session) */
        int alone = 0;
        for (size_t i = 0; !ncand && b->static_optional && i < nf && !alone; i++)
            alone = is_input(files[i]);
        if (alone)
            sess = add_session(b->s, dir, rel, "", NULL);
        if ((ncand || alone) && sess < 0)
            rc = OFM_ENOMEM;
        for (size_t i = 0; i < nf && rc == OFM_OK; i++) {
            const char *f = files[i];
            char path[4096], out[4096];
            snprintf(path, sizeof path, "%s/%s", dir, f);
            if (f == stat_name || (ncand > 1 && is_static(b, f)))
                continue;
            if (ofm_text_ends_nocase(f, ".ofm.c3d"))
                rc = add_trial(b->s, path, NULL, -1, OFM_TRIAL_SKIP, "openofm output");
            else if (matches_nocase("*_processed*", f))
                rc = add_trial(b->s, path, NULL, -1, OFM_TRIAL_SKIP,
                               "already processed (*_processed*)");
            else if (ncand > 1)
                rc = add_trial(b->s, path, NULL, sess, OFM_TRIAL_FAIL,
                               "not processed: several static trials in its "
                               "folder (see the failed session)");
            else if (sess < 0)
                rc = add_trial(b->s, path, NULL, -1, OFM_TRIAL_SKIP,
                               "no static trial in this folder");
            else if (output_path(b, dir, rel, f, out, sizeof out) != 0)
                rc = add_trial(b->s, path, NULL, -1, OFM_TRIAL_FAIL, "path too long");
            else if (b->update &&
                     up_to_date(out, path, b->s->session[sess].static_path))
                rc = add_trial(b->s, path, out, sess, OFM_TRIAL_SKIP, OFM_SESSIONS_UP_TO_DATE);
            else
                rc = add_trial(b->s, path, out, sess, OFM_TRIAL_TODO, NULL);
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

/* ---- the plan ----------------------------------------------------------- */

int ofm_sessions_is_output(const char *name)
{
    return name && ofm_text_ends_nocase(name, ".ofm.c3d");
}

int ofm_sessions_set_trial(ofm_sessions *s, size_t i, ofm_trial_state state,
                           const char *reason)
{
    ofm_session_trial *t = &s->trial[i];
    free(t->reason);
    t->state = state;
    t->reason = reason ? strdup(reason) : NULL;
    return reason && !t->reason ? OFM_ENOMEM : OFM_OK;
}

int ofm_sessions_fail_session(ofm_sessions *s, size_t k, const char *error)
{
    ofm_session *se = &s->session[k];
    free(se->error);
    se->error = strdup(error ? error : "failed");
    return se->error ? OFM_OK : OFM_ENOMEM;
}

void ofm_sessions_free(ofm_sessions *s)
{
    if (!s)
        return;
    for (size_t i = 0; i < s->nsessions; i++) {
        free(s->session[i].dir);
        free(s->session[i].rel);
        free(s->session[i].static_path);
        free(s->session[i].error);
    }
    free(s->session);
    for (size_t i = 0; i < s->ntrials; i++) {
        free(s->trial[i].path);
        free(s->trial[i].out);
        free(s->trial[i].reason);
    }
    free(s->trial);
    memset(s, 0, sizeof *s);
}

int ofm_sessions_scan(const char *root, const ofm_sessions_options *opt,
                      ofm_sessions *out, ofm_error *err)
{
    memset(out, 0, sizeof *out);
    if (!root)
        return ofm_error_set(err, OFM_EUSAGE, "no folder to search");
    scan b = {out, opt ? opt->outdir : NULL,
              opt && opt->static_pattern ? opt->static_pattern : "*static*",
              opt ? opt->update : 0, opt ? opt->static_optional : 0};
    visited seen = {0, 0, 0, NULL, NULL};
    int rc = scan_dir(&b, root, "", &seen, err);
    free(seen.dev);
    free(seen.ino);
    if (rc == OFM_OK && check_output_names(out) != OFM_OK)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    return rc;
}

/* ---- flat accessors ----------------------------------------------------- */

ofm_sessions *ofm_capi_sessions_scan(const char *root, const char *static_pattern,
                                     const char *outdir, int update, ofm_error *err)
{
    return ofm_capi_sessions_scan_opts(root, static_pattern, outdir, update, 0, err);
}

ofm_sessions *ofm_capi_sessions_scan_opts(const char *root, const char *static_pattern,
                                          const char *outdir, int update,
                                          int static_optional, ofm_error *err)
{
    ofm_sessions *s = malloc(sizeof *s);
    if (!s)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory"), NULL;
    ofm_sessions_options o = {static_pattern, outdir, update != 0, static_optional != 0};
    if (ofm_sessions_scan(root, &o, s, err) != OFM_OK) {
        ofm_sessions_free(s);
        free(s);
        return NULL;
    }
    return s;
}

size_t ofm_capi_sessions_count(const ofm_sessions *s)
{
    return s ? s->nsessions : 0;
}

size_t ofm_capi_sessions_trial_count(const ofm_sessions *s)
{
    return s ? s->ntrials : 0;
}

int ofm_capi_sessions_get(const ofm_sessions *s, size_t k, const char **dir, const char **rel,
                          const char **static_path, const char **error)
{
    if (!s || k >= s->nsessions)
        return -1;
    const ofm_session *se = &s->session[k];
    if (dir)
        *dir = se->dir;
    if (rel)
        *rel = se->rel;
    if (static_path)
        *static_path = se->static_path;
    if (error)
        *error = se->error;
    return 0;
}

int ofm_capi_sessions_trial(const ofm_sessions *s, size_t i, const char **path,
                            const char **out, long *session, int *state, const char **reason)
{
    if (!s || i >= s->ntrials)
        return -1;
    const ofm_session_trial *t = &s->trial[i];
    if (path)
        *path = t->path;
    if (out)
        *out = t->out;
    if (session)
        *session = t->session;
    if (state)
        *state = (int)t->state;
    if (reason)
        *reason = t->reason;
    return 0;
}

void ofm_capi_sessions_free(ofm_sessions *s)
{
    ofm_sessions_free(s);
    free(s);
}
