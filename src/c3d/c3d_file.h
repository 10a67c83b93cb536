/*
 * c3d_file.h — opening an input file: C3D, calibration file, settings file.
 *
 * Owns: nothing beyond what each call hands back (an open FILE, or a
 * malloc'd buffer, both the caller's). Every input reader opens its file
 * here, so all of them ask what kind of file a path names (the platform
 * module's plat_stat_path/plat_stat_file) and read only regular files: a
 * pipe, device (/dev/zero) or socket can block or never end, and a folder
 * reads as an error.
 */
#ifndef OFM_C3D_FILE_H
#define OFM_C3D_FILE_H

#include "ofm/error.h"

#include <stddef.h>
#include <stdio.h>

/* Open path for binary reading when it is a regular file; its size in
 * *size. Otherwise OFM_EIO and *f is NULL, with "PATH: is a folder, not a
 * KIND file", "PATH: not a regular file (a pipe, device or socket), not a
 * KIND file" or "PATH: cannot open: REASON"; kind names what the caller
 * reads ("C3D", "calibration", "settings"). */
int ofm_input_open(const char *path, const char *kind, FILE **f, size_t *size,
                   ofm_error *err);

/* A whole regular file of at most max bytes in a malloc'd buffer with a
 * NUL after its bytes (caller frees *buf); kind names the file in the
 * too-large message ("calibration"). OFM_EFORMAT when larger than max. */
int ofm_input_read(const char *path, size_t max, const char *kind, char **buf,
                   size_t *len, ofm_error *err);

#endif
