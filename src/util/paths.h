/*
 * paths.h — whether two paths name one file, for the output-versus-input
 * checks of the library (ofm_process_c3d_files, the C API) and the command
 * line (cli_same_file).
 *
 * Owns nothing.
 */
#ifndef OFM_UTIL_PATHS_H
#define OFM_UTIL_PATHS_H

/* 1 when a and b name the same file: the same device and inode when both
 * exist (hard links and symlinks included); when neither exists, the same
 * canonical folder and base name; else 0. NULL is never the same. */
int ofm_same_path(const char *a, const char *b);

#endif
