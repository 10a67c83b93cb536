/*
 * text.h — labels and names from files, made safe to print.
 *
 * Owns: nothing (callers pass the output). A C3D label, a parameter name or
 * a marker name is whatever bytes the file holds; printed raw, an ESC or
 * OSC sequence in it drives the terminal (retitles it, moves the cursor,
 * hides text). Every text writer (ofm c3d info, CSV headers, messages)
 * passes such strings through these: bytes that could control a terminal
 * are shown as \xHH, everything else is kept as it is.
 *
 * Escaped: C0 controls (0x00..0x1f), DEL (0x7f), the C1 controls U+0080 to
 * U+009F in their UTF-8 form (C2 80..C2 9F), and any byte that is not part
 * of valid UTF-8 (a lone 0x9b is CSI on 8-bit terminals). Kept: printable
 * ASCII and valid UTF-8 from U+00A0 on. A backslash is kept as is.
 */
#ifndef OFM_UTIL_TEXT_H
#define OFM_UTIL_TEXT_H

#include <stddef.h>
#include <stdio.h>

/* A copy of s in a new allocation, which the caller frees; NULL when out
 * of memory. */
char *ofm_text_dup(const char *s);

/* Write s escaped to f. Returns 0, or EOF on a write error. */
int ofm_text_fputs(const char *s, FILE *f);

/* Escaped s into buf of size bytes (always NUL-terminated when size > 0,
 * cut before an escape or character that does not fit). Returns the length
 * the whole escaped string has (like snprintf). */
size_t ofm_text_escape(char *buf, size_t size, const char *s);

/* 1 when s would be written unchanged. */
int ofm_text_is_plain(const char *s);

/* 1 when a and b are equal but for the case of ASCII letters (labels,
 * contexts, enumerated option values, file suffixes: no locale). */
int ofm_text_eq_nocase(const char *a, const char *b);

/* 1 when s ends with suffix, the case of ASCII letters aside. */
int ofm_text_ends_nocase(const char *s, const char *suffix);

/* s as a JSON string, quotes included: the one JSON string writer of every
 * --json output. Valid UTF-8 is kept; '"' and '\\' are escaped; control
 * characters (C0, DEL, C1) become \u00XX; a byte that is not part of valid
 * UTF-8 (a Latin-1 file name, a cut sequence) becomes \u00XX of the byte,
 * read as Latin-1, so the output always parses (json.load). Returns 0, or
 * EOF on a write error. */
int ofm_json_string(FILE *f, const char *s);

#endif
