/*
 * outfile.h — write a text output safely (private to libofm and the ofm
 * command line; not an installed header).
 *
 * The file is written under a temporary name next to the target (same
 * folder, so rename() is atomic) and renamed over the target only when
 * every byte was written and closed without error. A failed write leaves
 * the target untouched and removes the temporary file.
 *
 * Owns: the FILE and the temporary name inside an outfile, released by
 * outfile_commit() or outfile_abort().
 */
#ifndef OFM_OUTFILE_H
#define OFM_OUTFILE_H

#include <stdio.h>

#include "ofm/error.h"

typedef struct outfile {
    FILE *f;
    char tmp[4200];
    const char *path;
} outfile;

int outfile_open(outfile *o, const char *path, ofm_error *err);
int outfile_commit(outfile *o, ofm_error *err);
void outfile_abort(outfile *o);

#endif
