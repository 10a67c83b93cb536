/*
 * subject_priv.h — what the readers of subject files (.mp in
 * subject_mp.c, .vsk in subject_vsk.c, settings.yml in settings.c) share:
 * reading one from a path, and the check of one value as a line gives it.
 *
 * Owns nothing: the file is read whole into a buffer freed before the
 * loader returns; values go into the caller's ofm_settings.
 */
#ifndef OFM_SUBJECT_PRIV_H
#define OFM_SUBJECT_PRIV_H

#include "ofm/settings.h"

#include <stddef.h>

/* A subject file's parser: text of len bytes from the file called name. */
typedef int (*ofm_subject_parser)(const char *text, size_t len, const char *name,
                                  ofm_settings *s, char *note, size_t note_size,
                                  ofm_error *err);

/* Read path (at most max_bytes; larger is a format error naming it) and
 * parse it with parse; note (may be NULL) is emptied first. Returns 0 or
 * the error's code. */
int ofm_subject_load(const char *path, size_t max_bytes, ofm_subject_parser parse,
                     ofm_settings *s, char *note, size_t note_size, ofm_error *err);

/* The value text a line gives name, alone, if it is one no subject has
 * (ofm_settings_impossible_value: the angles' bound holds in either unit):
 * its name as the rule says it, *v and *what; NULL when possible or not a
 * number. */
const char *ofm_subject_impossible(const char *name, const char *value, double *v,
                                   const char **what);

#endif
