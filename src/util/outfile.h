/*
 * outfile.h — the shared output writer (private to libofm and the ofm
 * command line; not an installed header). Every file openofm writes goes
 * through it.
 *
 * The file is written to a temporary created exclusively under an
 * unpredictable name in the target's folder (plat_temp_create: O_EXCL, a
 * planted symlink is never followed) and renamed over the target only
 * when every byte was written and closed without error (plat_temp_commit,
 * which holds signals only around that rename). A failed write leaves the
 * target untouched and removes the temporary file; so does SIGINT/SIGTERM
 * during the write once plat_signals_install() ran.
 *
 * Only a regular file or nothing is ever replaced: a target naming a
 * folder, FIFO, device node or socket (or a symlink to one) is refused
 * with a message naming it, before writing and again before the rename.
 *
 * Owns: the FILE, its buffer and the temporary name inside an outfile,
 * released by outfile_commit() or outfile_abort().
 */
#ifndef OFM_OUTFILE_H
#define OFM_OUTFILE_H

#include <stdio.h>

#include "ofm/error.h"

#define OUTFILE_BUFSIZE ((size_t)1 << 16)

typedef struct outfile {
    FILE *f;          /* the temporary file; NULL once closed */
    char *buf;        /* f's stdio buffer (OUTFILE_BUFSIZE, owned; freed
                       * by outfile_commit/outfile_abort after f closes) */
    char tmp[4200];   /* its name; "" when none */
    const char *path; /* the target (borrowed) */
} outfile;

/* OFM_EUSAGE for an empty or too long path or a target that is not a
 * regular file; OFM_EIO when the temporary cannot be created. */
int outfile_open(outfile *o, const char *path, ofm_error *err);

/* 0 when path may be replaced by a regular file (it is one, or nothing is
 * there), else OFM_EUSAGE with a message naming it. */
int outfile_check_target(const char *path, ofm_error *err);

/* For a writer that hands over whole chunks itself (before anything is
 * written): no stdio buffer, so each fwrite is one write(2) and no copy. */
void outfile_unbuffered(outfile *o);

/* The file will hold exactly `bytes` bytes (before anything is written):
 * lets the file system allocate them up front (plat_file_reserve). */
void outfile_reserve(outfile *o, unsigned long long bytes);

/* Close (unless the caller already closed o->f and set it NULL, e.g. after
 * another program wrote o->tmp) and rename into place. On any failure the
 * temporary file is removed and the target is untouched. */
int outfile_commit(outfile *o, ofm_error *err);

/* Close and remove the temporary file. Safe to call twice. */
void outfile_abort(outfile *o);

#endif
