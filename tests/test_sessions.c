/*
 * test_sessions.c — the library's discovery of sessions and walking trials
 * (ofm/sessions.h) on a tree built here: which folder is a session, which
 * file its static, which files are walking trials and where their outputs
 * go, what is skipped or fails and why. Discovery reads no trial, so the
 * files are empty.
 */
#include "ofm/sessions.h"
#include "platform/platform.h"
#include "testutil.h"

#include <stdio.h>
#include <string.h>

static char root[4096];

static void touch(const char *rel)
{
    char p[4200], dir[4200];
    snprintf(p, sizeof p, "%s/%s", root, rel);
    snprintf(dir, sizeof dir, "%s", p);
    char *slash = strrchr(dir, '/');
    if (slash) {
        *slash = '\0';
        CHECK(plat_mkdir_p(dir) == 0);
    }
    CHECK(test_write_file(p, "", 0) == 0);
}

/* The trial whose path ends in rel, or NULL. */
static const ofm_session_trial *find(const ofm_sessions *s, const char *rel)
{
    size_t n = strlen(rel);
    for (size_t i = 0; i < s->ntrials; i++) {
        size_t m = strlen(s->trial[i].path);
        if (m >= n && strcmp(s->trial[i].path + m - n, rel) == 0)
            return &s->trial[i];
    }
    return NULL;
}

static int ends(const char *s, const char *suffix)
{
    size_t n = s ? strlen(s) : 0, m = strlen(suffix);
    return s && n >= m && strcmp(s + n - m, suffix) == 0;
}

int main(void)
{
    snprintf(root, sizeof root, "%s/tree", test_tmpdir());
    touch("a/Static01.c3d");
    touch("a/walk1.c3d");
    touch("a/walk2.C3D");
    touch("a/walk1.ofm.c3d");            /* our output: never an input */
    touch("a/walk1_processed.c3d");      /* Vicon's: never an input */
    touch("a/notes.txt");                /* not a C3D: not listed */
    touch("a/sub/static.c3d");           /* a session inside a session */
    touch("a/sub/w.c3d");
    touch("b/static_1.c3d");             /* two statics: a failed session */
    touch("b/static_2.c3d");
    touch("b/walk.c3d");
    touch("c/walk.c3d");                 /* no static */
    touch("d/static.c3d");               /* outputs equal but for case */
    touch("d/Trial.c3d");
    touch("d/trial.c3d");

    /* a file system that folds case (Windows, and Wine on Linux) made
     * trial.c3d the same file as Trial.c3d */
    char d[4200];
    snprintf(d, sizeof d, "%s/d", root);
    size_t nd = 0;
    plat_dir *dir = plat_dir_open(d);
    CHECK(dir != NULL);
    for (const char *e; dir && (e = plat_dir_next(dir)) != NULL;)
        nd += e[0] != '.';
    if (dir)
        plat_dir_close(dir);
    int folds = nd == 2;

    ofm_sessions s;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK(ofm_sessions_scan(root, NULL, &s, &err) == OFM_OK);
    CHECK_MSG(s.nsessions == 4, "%zu sessions", s.nsessions);
    CHECK(s.nc3d == (folds ? 13u : 14u));
    /* folders in name order, a folder before its subfolders */
    const char *rels[4] = {"a", "a/sub", "b", "d"};
    for (size_t k = 0; k < s.nsessions && k < 4; k++)
        CHECK_MSG(strcmp(s.session[k].rel, rels[k]) == 0, "session %zu is %s", k,
                  s.session[k].rel);
    if (s.nsessions == 4) {
        CHECK(ends(s.session[0].static_path, "a/Static01.c3d") && !s.session[0].error);
        CHECK(s.session[2].static_path[0] == '\0' && s.session[2].error &&
              strstr(s.session[2].error, "2 files match --static-pattern '*static*'"));
    }
    const ofm_session_trial *t;
    CHECK((t = find(&s, "a/walk1.c3d")) && t->state == OFM_TRIAL_TODO && t->session == 0 &&
          ends(t->out, "a/walk1.ofm.c3d"));
    CHECK((t = find(&s, "a/walk2.C3D")) && t->state == OFM_TRIAL_TODO &&
          ends(t->out, "a/walk2.ofm.c3d"));
    CHECK((t = find(&s, "a/walk1.ofm.c3d")) && t->state == OFM_TRIAL_SKIP && !t->out &&
          ofm_sessions_is_output(t->path));
    CHECK((t = find(&s, "a/walk1_processed.c3d")) && t->state == OFM_TRIAL_SKIP &&
          strstr(t->reason, "already processed"));
    CHECK(!find(&s, "a/notes.txt") && !find(&s, "a/Static01.c3d"));
    CHECK((t = find(&s, "a/sub/w.c3d")) && t->state == OFM_TRIAL_TODO && t->session == 1);
    CHECK((t = find(&s, "b/walk.c3d")) && t->state == OFM_TRIAL_FAIL && t->session == 2 &&
          strstr(t->reason, "several static trials"));
    CHECK(!find(&s, "b/static_1.c3d") && !find(&s, "b/static_2.c3d"));
    CHECK((t = find(&s, "c/walk.c3d")) && t->state == OFM_TRIAL_SKIP && t->session == -1 &&
          strstr(t->reason, "no static trial"));
    /* Trial.c3d < trial.c3d in path order: the first keeps the output */
    CHECK((t = find(&s, "d/Trial.c3d")) && t->state == OFM_TRIAL_TODO);
    if (!folds)
        CHECK((t = find(&s, "d/trial.c3d")) && t->state == OFM_TRIAL_FAIL &&
              strstr(t->reason, "differ only in case") && strstr(t->reason, "Trial.c3d"));

    /* the caller's run changes states and reasons through the plan */
    CHECK(ofm_sessions_set_trial(&s, 0, OFM_TRIAL_FAIL, "x") == OFM_OK &&
          strcmp(s.trial[0].reason, "x") == 0);
    CHECK(ofm_sessions_fail_session(&s, 0, "calibration failed") == OFM_OK &&
          strcmp(s.session[0].error, "calibration failed") == 0);
    ofm_sessions_free(&s);
    CHECK(s.ntrials == 0 && s.trial == NULL);

    /* another pattern, an output folder, and update */
    char out[4200];
    snprintf(out, sizeof out, "%s/out", root);
    ofm_sessions_options o = {"*01*", out, 1, 0};
    CHECK(ofm_sessions_scan(root, &o, &s, &err) == OFM_OK);
    CHECK_MSG(s.nsessions == 1, "%zu sessions with *01*", s.nsessions);
    CHECK((t = find(&s, "a/walk1.c3d")) && t->state == OFM_TRIAL_TODO &&
          ends(t->out, "out/a/walk1.ofm.c3d"));
    ofm_sessions_free(&s);
    /* an output newer than its trial and static: up to date (a file
     * system's mtime steps can be coarse, so the output is written again
     * until its time is past both inputs', for at most 5 s) */
    char in1[4200], st1[4200], o1[4200];
    snprintf(in1, sizeof in1, "%s/a/walk1.c3d", root);
    snprintf(st1, sizeof st1, "%s/a/Static01.c3d", root);
    snprintf(o1, sizeof o1, "%s/out/a/walk1.ofm.c3d", root);
    plat_stat si, ss, so = {0};
    CHECK(plat_stat_path(in1, &si) == 0 && plat_stat_path(st1, &ss) == 0);
    double t0 = plat_now();
    do {
        touch("out/a/walk1.ofm.c3d");
        CHECK(plat_stat_path(o1, &so) == 0);
    } while ((so.mtime_ns <= si.mtime_ns || so.mtime_ns <= ss.mtime_ns) &&
             plat_now() - t0 < 5.0);
    CHECK(ofm_sessions_scan(root, &o, &s, &err) == OFM_OK);
    CHECK((t = find(&s, "a/walk1.c3d")) && t->state == OFM_TRIAL_SKIP &&
          strcmp(t->reason, OFM_SESSIONS_UP_TO_DATE) == 0);
    /* the --out folder inside the root holds outputs, not sessions */
    CHECK(!find(&s, "out/a/walk1.ofm.c3d"));
    ofm_sessions_free(&s);

    /* static_optional (ofm batch --pig only): the folder without a static
     * is a session of its trials alone (static_path "", no error); the
     * others are as before, and a folder of outputs and processed files
     * alone is none */
    touch("e/walk.ofm.c3d");
    touch("e/walk_processed.c3d");
    ofm_sessions_options po = {NULL, NULL, 0, 1};
    CHECK(ofm_sessions_scan(root, &po, &s, &err) == OFM_OK);
    CHECK_MSG(s.nsessions == 5, "%zu sessions with static_optional", s.nsessions);
    const char *prels[5] = {"a", "a/sub", "b", "c", "d"};
    for (size_t k = 0; k < s.nsessions && k < 5; k++)
        CHECK_MSG(strcmp(s.session[k].rel, prels[k]) == 0, "session %zu is %s", k,
                  s.session[k].rel);
    if (s.nsessions == 5) {
        CHECK(s.session[3].static_path[0] == '\0' && !s.session[3].error);
        CHECK(ends(s.session[0].static_path, "a/Static01.c3d"));
        CHECK(s.session[2].error != NULL);
    }
    CHECK((t = find(&s, "c/walk.c3d")) && t->state == OFM_TRIAL_TODO && t->session == 3 &&
          ends(t->out, "c/walk.ofm.c3d"));
    CHECK((t = find(&s, "a/walk1.c3d")) && t->state == OFM_TRIAL_TODO && t->session == 0);
    CHECK((t = find(&s, "b/walk.c3d")) && t->state == OFM_TRIAL_FAIL);
    CHECK((t = find(&s, "e/walk_processed.c3d")) && t->state == OFM_TRIAL_SKIP &&
          t->session == -1);
    ofm_sessions_free(&s);
    /* with update, a trial of such a session is up to date when its
     * output is newer than the trial alone */
    char in2[4200], o2[4200];
    snprintf(in2, sizeof in2, "%s/c/walk.c3d", root);
    snprintf(o2, sizeof o2, "%s/c/walk.ofm.c3d", root);
    CHECK(plat_stat_path(in2, &si) == 0);
    t0 = plat_now();
    do {
        touch("c/walk.ofm.c3d");
        CHECK(plat_stat_path(o2, &so) == 0);
    } while (so.mtime_ns <= si.mtime_ns && plat_now() - t0 < 5.0);
    po.update = 1;
    CHECK(ofm_sessions_scan(root, &po, &s, &err) == OFM_OK);
    CHECK((t = find(&s, "c/walk.c3d")) && t->state == OFM_TRIAL_SKIP &&
          strcmp(t->reason, OFM_SESSIONS_UP_TO_DATE) == 0);
    ofm_sessions_free(&s);

    /* a root that is not a folder: an error naming it, an empty plan */
    char missing[4200];
    snprintf(missing, sizeof missing, "%s/none", root);
    CHECK(ofm_sessions_scan(missing, NULL, &s, &err) == OFM_EIO && strstr(err.msg, "none"));
    CHECK(s.nsessions == 0);
    ofm_sessions_free(&s);
    return test_finish();
}
