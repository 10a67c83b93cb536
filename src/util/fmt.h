/*
 * fmt.h — fast number formatting with printf's exact output.
 *
 * Owns: nothing; every function writes into caller storage.
 *
 * ofm_fmt_g() writes what snprintf(buf, size, "%.*g", prec, v) writes, byte
 * for byte, for prec 1..15 (a CSV of 100,000 frames spends most of its time
 * in printf's general big-number conversion otherwise). The common case --
 * a finite, non-zero value between 1e-14 and 1e22 -- is converted with
 * exact double arithmetic: the value scaled by a power of ten that is itself
 * exact, its rounding error recovered exactly (Dekker), then rounded to an integer
 * half to even as printf rounds. Every other value goes to snprintf.
 */
#ifndef OFM_UTIL_FMT_H
#define OFM_UTIL_FMT_H

#include <stddef.h>

#define OFM_FMT_G_SIZE 32 /* enough for any "%.15g" */

/* v as "%.*g" into buf (at least OFM_FMT_G_SIZE bytes), NUL-terminated;
 * returns its length. prec outside 1..15 is formatted by snprintf. */
size_t ofm_fmt_g(char *buf, double v, int prec);

/* v as "%ld" into buf (at least 24 bytes); returns the length. */
size_t ofm_fmt_long(char *buf, long v);

#endif
