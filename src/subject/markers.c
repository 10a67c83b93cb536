/*
 * markers.c — a lab's marker names (settings.yml `markers:`; the functions
 * of include/ofm/settings.h's "markers" part): the map in ofm_settings and
 * its application to a trial's labels when the trial is read.
 *
 * Owns nothing: labels replaced in an ofm_c3d are freed and allocated as
 * that struct owns them.
 */
#include "ofm/settings.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int same_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

int ofm_settings_map_marker(ofm_settings *s, const char *name, const char *label,
                            ofm_error *err)
{
    if (!name || !*name || !label || !*label)
        return ofm_error_set(err, OFM_EUSAGE, "markers: '%s: %s' needs a marker name and the "
                             "trial's label", name ? name : "", label ? label : "");
    if (strlen(name) >= sizeof s->markers[0].name || strlen(label) >= sizeof s->markers[0].label)
        return ofm_error_set(err, OFM_EUSAGE, "markers: '%s: %s' is too long (names up to "
                             "%zu, labels up to %zu characters)", name, label,
                             sizeof s->markers[0].name - 1, sizeof s->markers[0].label - 1);
    size_t at = s->nmarkers;
    for (size_t i = 0; i < s->nmarkers; i++) {
        if (same_nocase(s->markers[i].name, name))
            at = i;
        else if (same_nocase(s->markers[i].label, label))
            return ofm_error_set(err, OFM_EUSAGE, "markers: the label '%s' is given to both "
                                 "%s and %s", label, s->markers[i].name, name);
    }
    if (at == OFM_MARKER_MAP_MAX)
        return ofm_error_set(err, OFM_EUSAGE, "markers: more than %d names",
                             OFM_MARKER_MAP_MAX);
    snprintf(s->markers[at].name, sizeof s->markers[at].name, "%s", name);
    snprintf(s->markers[at].label, sizeof s->markers[at].label, "%s", label);
    if (at == s->nmarkers)
        s->nmarkers++;
    return OFM_OK;
}

/* The label without its subject prefix ("Matt:LHEE" -> "LHEE"). */
static const char *bare(const char *l)
{
    const char *c = strrchr(l, ':');
    return c ? c + 1 : l;
}

static long find_bare(const ofm_c3d *c, const char *name)
{
    for (size_t p = 0; p < c->npoints; p++)
        if (same_nocase(bare(c->point_labels[p]), name))
            return (long)p;
    return -1;
}

/* Point p's label becomes its prefix + name + suffix. 0 or -1. */
static int relabel(ofm_c3d *c, size_t p, const char *name, const char *suffix)
{
    const char *old = c->point_labels[p];
    size_t pre = (size_t)(bare(old) - old);
    size_t n = pre + strlen(name) + strlen(suffix) + 1;
    char *s = malloc(n);
    if (!s)
        return -1;
    memcpy(s, old, pre);
    snprintf(s + pre, n - pre, "%s%s", name, suffix);
    free(c->point_labels[p]);
    c->point_labels[p] = s;
    return 0;
}

static void note_add(char *note, size_t size, const char *what)
{
    if (!note || !size)
        return;
    size_t l = strlen(note);
    if (l + 1 < size)
        snprintf(note + l, size - l, "%s%s", l ? ", " : "", what);
}

int ofm_markers_apply(const ofm_settings *s, ofm_c3d *c, char *note, size_t note_size)
{
    if (note && note_size)
        note[0] = '\0';
    if (!s || !c)
        return 0;
    /* find every label first: one entry's renaming must not feed another */
    long src[OFM_MARKER_MAP_MAX];
    for (size_t i = 0; i < s->nmarkers; i++) {
        src[i] = find_bare(c, s->markers[i].label);
        if (src[i] < 0)
            note_add(note, note_size, s->markers[i].label);
    }
    int renamed = 0;
    for (size_t i = 0; i < s->nmarkers; i++) {
        if (src[i] < 0 || same_nocase(bare(c->point_labels[src[i]]), s->markers[i].name))
            continue;
        long have = find_bare(c, s->markers[i].name);
        if (have >= 0 && relabel(c, (size_t)have, s->markers[i].name, "_orig"))
            return -OFM_ENOMEM;
        if (relabel(c, (size_t)src[i], s->markers[i].name, ""))
            return -OFM_ENOMEM;
        renamed++;
    }
    return renamed;
}

int ofm_trial_c3d_read(const char *path, const ofm_settings *s, ofm_c3d **out, char *note,
                       size_t note_size, ofm_error *err)
{
    if (note && note_size)
        note[0] = '\0';
    int rc = ofm_c3d_read(path, out, err);
    if (rc != OFM_OK || !s || !s->nmarkers)
        return rc;
    if (ofm_markers_apply(s, *out, note, note_size) < 0) {
        ofm_c3d_free(*out);
        *out = NULL;
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory for marker labels", path);
    }
    return OFM_OK;
}
