/*
 * sessions.h — the sessions and walking trials of a folder tree, as `ofm
 * batch` processes them: discovery only, no trial is read and nothing is
 * written.
 *
 * Owns: an ofm_sessions and every string in it. ofm_sessions_scan() fills
 * one, ofm_sessions_free() releases it. The caller that runs the plan may
 * change a trial's state and reason, and set a session's error, through
 * ofm_sessions_fail_trial() / ofm_sessions_fail_session() (the strings stay
 * owned by the ofm_sessions).
 *
 * The rule (docs/workflow.md, "Batch processing"):
 *  - A session is a folder holding exactly one static trial: the one .c3d
 *    file whose name matches the static pattern (case-insensitive; default
 *    *static*). Our own outputs (*.ofm.c3d) and Vicon's *_processed* files
 *    are never statics, never walking trials.
 *  - Every other .c3d file of a session is a walking trial, with its output
 *    <trial>.ofm.c3d beside it, or under outdir mirroring the tree.
 *  - A folder where several files match is a failed session (guessing which
 *    is the static would silently calibrate on the wrong trial); its
 *    walking trials fail with it. Other sessions go on.
 *  - Subfolders in name order; a folder reached twice (a symbolic link to
 *    an ancestor or a sibling) is searched once; 64 levels at most; an
 *    outdir inside the root holds outputs, not sessions. What cannot be
 *    searched or examined is a failed entry, never a silent skip.
 *  - No two trials share an output (two names that differ only in case
 *    would, on a file system that folds case) and no output replaces an
 *    input: the later trial in path order fails, naming the other.
 *  - With update, a trial whose output is newer than the trial and its
 *    static is skipped (reason OFM_SESSIONS_UP_TO_DATE).
 *  - With static_optional (`ofm batch --pig only`: Plug-in Gait from each
 *    trial's own stored values, as `ofm dynamic --pig only`), a folder
 *    holding walking trials but no static is a session too, with
 *    static_path "" and no error; a folder with one static still uses it.
 */
#ifndef OFM_SESSIONS_H
#define OFM_SESSIONS_H

#include <stddef.h>

#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    OFM_TRIAL_TODO,  /* to be processed */
    OFM_TRIAL_OK,    /* processed (set by the caller that runs the plan) */
    OFM_TRIAL_SKIP,  /* not an input, or up to date: reason says which */
    OFM_TRIAL_FAIL   /* reason says why */
} ofm_trial_state;

/* The skip reason of an up-to-date trial (a summary counts these rather
 * than listing them). */
#define OFM_SESSIONS_UP_TO_DATE "output newer than the trial and its static"

typedef struct ofm_session {
    char *dir;          /* the folder's path as found under the root */
    char *rel;          /* the folder relative to the root ("" for the root) */
    char *static_path;  /* its static trial; "" when the session failed at
                         * discovery (error set) or has none (static_optional) */
    char *error;        /* NULL, or why the session failed */
} ofm_session;

typedef struct ofm_session_trial {
    char *path;             /* the file (or a folder that could not be searched) */
    char *out;              /* its output, or NULL when it has none */
    long session;           /* index into session[], -1 for none */
    ofm_trial_state state;
    char *reason;           /* NULL, or why it is skipped or failed */
} ofm_session_trial;

typedef struct ofm_sessions {
    ofm_session *session;
    size_t nsessions;
    ofm_session_trial *trial;  /* in the order found: folder by folder, names sorted */
    size_t ntrials;
    size_t nc3d;               /* .c3d files seen (for a "no session" message) */
    size_t cap_sessions, cap_trials;  /* private */
} ofm_sessions;

typedef struct ofm_sessions_options {
    const char *static_pattern;  /* NULL: "*static*" */
    const char *outdir;          /* NULL: each output beside its trial */
    int update;                  /* skip the trials that are up to date */
    int static_optional;         /* a folder without a static is a session */
} ofm_sessions_options;

/* Discover the sessions and trials under root (a folder) into *out, which
 * is cleared first and owned by the caller afterwards (ofm_sessions_free,
 * also after a failure). A failure of the whole scan (root unreadable, out
 * of memory) returns OFM_EIO / OFM_ENOMEM with err naming the folder;
 * everything below the root that fails is an entry of the plan instead. */
int ofm_sessions_scan(const char *root, const ofm_sessions_options *opt,
                      ofm_sessions *out, ofm_error *err);

void ofm_sessions_free(ofm_sessions *s);

/* Trial i's new state and reason (NULL for none; copied). OFM_ENOMEM when
 * the copy fails: the state is set all the same, the reason is NULL. */
int ofm_sessions_set_trial(ofm_sessions *s, size_t i, ofm_trial_state state,
                           const char *reason);

/* Session k failed (e.g. its calibration): error copied, replacing any
 * earlier one. OFM_ENOMEM when the copy fails (error is then NULL). */
int ofm_sessions_fail_session(ofm_sessions *s, size_t k, const char *error);

/* 1 when name (a file name or path) is one of our outputs (*.ofm.c3d,
 * case-insensitive): never an input, not listed as a skip. */
int ofm_sessions_is_output(const char *name);

/* ---- flat accessors for language bindings (Python ctypes) -------------- */

/* ofm_sessions_scan() into a new plan (free it with
 * ofm_capi_sessions_free()); static_pattern and outdir may be NULL. NULL
 * with err set when the scan fails. */
ofm_sessions *ofm_capi_sessions_scan(const char *root, const char *static_pattern,
                                     const char *outdir, int update, ofm_error *err);
/* The same with static_optional (ofm_sessions_options): a folder without a
 * static is a session too, as `ofm batch --pig only -n` lists it. */
ofm_sessions *ofm_capi_sessions_scan_opts(const char *root, const char *static_pattern,
                                          const char *outdir, int update,
                                          int static_optional, ofm_error *err);
size_t ofm_capi_sessions_count(const ofm_sessions *s);
size_t ofm_capi_sessions_trial_count(const ofm_sessions *s);
/* Session k's fields (pointing into s; static_path "" and error non-NULL
 * for a failed session); 0, or -1 when k is out of range. */
int ofm_capi_sessions_get(const ofm_sessions *s, size_t k, const char **dir, const char **rel,
                          const char **static_path, const char **error);
/* Trial i's fields (pointing into s; out and reason may be NULL; session
 * -1 for none; state an ofm_trial_state); 0, or -1 when i is out of range. */
int ofm_capi_sessions_trial(const ofm_sessions *s, size_t i, const char **path,
                            const char **out, long *session, int *state, const char **reason);
void ofm_capi_sessions_free(ofm_sessions *s);

#ifdef __cplusplus
}
#endif

#endif
