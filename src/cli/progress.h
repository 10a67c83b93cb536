/*
 * progress.h — progress report for long runs (`ofm batch`).
 *
 * Owns nothing allocated. On a terminal a one-line bar is redrawn in place
 * (at most ~10 times a second); otherwise one plain line is printed per
 * finished item, so logs stay readable. Not thread-safe: callers serialise
 * calls (batch holds its queue lock).
 */
#ifndef OFM_PROGRESS_H
#define OFM_PROGRESS_H

#include <stddef.h>
#include <stdio.h>

typedef struct progress {
    FILE *out;
    int tty;             /* 1: redraw a bar with '\r' */
    int quiet;           /* 1: print nothing */
    size_t total;
    size_t done;
    size_t failed;
    double start;        /* monotonic seconds */
    double end;          /* set by progress_finish() */
    double last_draw;
} progress;

/* Trials done (ok or failed) per second between progress_init() and
 * progress_finish(): the rate the bar's last line shows, for the summary
 * to show the same. 0 before any time has passed. */
double progress_rate(const progress *p);

/* Monotonic clock in seconds. */
double progress_now(void);

void progress_init(progress *p, FILE *out, size_t total, int tty, int quiet);
/* One item finished: ok 1/0; name and reason (NULL when ok) are shown in
 * plain mode, and failures are also printed on a terminal. */
void progress_step(progress *p, const char *name, int ok, const char *reason);
/* Final redraw and newline on a terminal. */
void progress_finish(progress *p);

#endif
