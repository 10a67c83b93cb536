/*
 * paths.h — paths as the library and the command line take them apart:
 * whether two paths name one file (the output-versus-input checks of
 * ofm_process_c3d_files, the C API and cli_same_file), a path's folder and
 * base name with the platform's separators ('/', and '\\' on Windows:
 * plat_path_is_sep), and the names a set of trials gets in tables.
 *
 * Owns: the arrays of an ofm_path_names (ofm_path_names_free()).
 */
#ifndef OFM_UTIL_PATHS_H
#define OFM_UTIL_PATHS_H

#include <stddef.h>

#include "ofm/error.h"

/* 1 when a and b name the same file: the same device and inode when both
 * exist (hard links and symlinks included); when neither exists, the same
 * canonical folder and base name; else 0. NULL is never the same. */
int ofm_same_path(const char *a, const char *b);

/* Past the last separator of p: "a/b.c3d" -> "b.c3d", "C:\\s\\b.c3d" ->
 * "b.c3d" on Windows; p itself when it has none. */
const char *ofm_path_base(const char *p);

/* The folder of p into out (size bytes, cut when longer): "a/b.c3d" ->
 * "a", "/b.c3d" -> "/", "C:\\b.c3d" -> "C:\\" (Windows), "b.c3d" -> ".". */
void ofm_path_dir(const char *p, char *out, size_t size);

/* The trials of one table (ofm cycles, norms, report): each file's
 * canonical path, the deepest folder holding them all (the session), and
 * each file's name relative to it, with '/' between folders on every
 * platform: "walk01.c3d" for files of one folder, "S1/walk01.c3d" and
 * "S2/walk01.c3d" for two; never an absolute path. */
typedef struct ofm_path_names {
    size_t n;
    char **canon;   /* n canonical paths ('/' separators) */
    char **name;    /* n names relative to folder */
    char *folder;   /* the common folder, canonical */
} ofm_path_names;

/* The names of the n existing files paths[] into *out (freed with
 * ofm_path_names_free, also on failure). The same file given twice (by
 * another spelling, through "..", a link) is refused (OFM_EUSAGE) naming
 * both; a file that cannot be found is OFM_EIO. */
int ofm_path_names_make(const char *const *paths, size_t n, ofm_path_names *out,
                        ofm_error *err);
void ofm_path_names_free(ofm_path_names *p);

#endif
