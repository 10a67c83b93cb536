/*
 * yaml_lite.h — the YAML subset openOFM's settings.yml uses (private).
 *
 * Accepted: comments ('#' at line start or after a blank), blank lines,
 * the document markers "---" (start) and "..." (end: only blanks and
 * comments may follow, as PyYAML's safe_load reads one document),
 * top-level `key: value` scalars, and top-level `section:` mappings whose
 * entries are `key: value` lines indented by spaces (one level only).
 * Values may be plain or quoted ('...' or "..."). Anything else (tabs for
 * indentation, lists, flow collections, deeper nesting, multi-line scalars)
 * is an error naming the line, so a file is never half-understood.
 *
 * Owns nothing: the callback receives pointers into a scratch line buffer
 * that are valid only during the call.
 */
#ifndef OFM_YAML_LITE_H
#define OFM_YAML_LITE_H

#include <stddef.h>

#include "ofm/error.h"

/* Called once per leaf entry. section is NULL for a top-level scalar; value
 * is "" for an empty (null) value; quoted is 1 when the value was written
 * in quotes (a string to YAML, whatever it looks like), 0 for a plain
 * scalar (which YAML 1.1 resolves: 070 is octal, 1e1 a string ...). A
 * `section:` header line is announced first with key and value NULL (it
 * becomes a null top-level scalar instead when no entries follow). Return
 * 0 to go on or an OFM_E* code after filling err (the message should not
 * repeat name:line, the parser adds it). */
typedef int (*yaml_lite_fn)(void *ctx, const char *section, const char *key,
                            const char *value, int quoted, int line, ofm_error *err);

/* Parse text[0..len) (need not be NUL-terminated); name is used in messages
 * as "name:line: ...". Returns 0 or the first error's code. */
int yaml_lite_parse(const char *text, size_t len, const char *name,
                    yaml_lite_fn fn, void *ctx, ofm_error *err);

#endif
