/* paths.c — see paths.h. */
#include "util/paths.h"
#include "util/text.h"

#include "platform/platform.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { PATHS_MAX = 4096 };

const char *ofm_path_base(const char *p)
{
    const char *base = p;
    for (const char *q = p; *q; q++)
        if (plat_path_is_sep(*q))
            base = q + 1;
    return base;
}

void ofm_path_dir(const char *p, char *out, size_t size)
{
    size_t n = (size_t)(ofm_path_base(p) - p), root = plat_path_root(p);
    while (n > root && plat_path_is_sep(p[n - 1]))
        n--; /* "a//b" -> "a"; the root keeps its separator */
    if (n == 0)
        snprintf(out, size, ".");
    else
        snprintf(out, size, "%.*s", (int)n, p);
}

/* Canonical form of a path that may not exist yet: realpath of its folder
 * plus its base name. 0 on success. */
static int canonical(const char *p, char *out, size_t size)
{
    char dir[PATHS_MAX], real[PATHS_MAX];
    const char *base = ofm_path_base(p);
    ofm_path_dir(p, dir, sizeof dir);
    if (plat_realpath(dir, real, sizeof real) != 0)
        return -1;
    if (!*base || strcmp(base, ".") == 0 || strcmp(base, "..") == 0)
        return -1;
    if ((size_t)snprintf(out, size, "%s/%s", strcmp(real, "/") ? real : "",
                         base) >= size)
        return -1;
    return 0;
}

int ofm_same_path(const char *a, const char *b)
{
    if (!a || !b)
        return 0;
    /* which exist first: plat_same_file (which looks at both again) only
     * when both do, so a trial whose output is not written yet costs two
     * look-ups, not four */
    plat_stat sa, sb;
    int ea = plat_stat_path(a, &sa) == 0 && sa.kind != PLAT_MISSING;
    int eb = plat_stat_path(b, &sb) == 0 && sb.kind != PLAT_MISSING;
    if (ea && eb) {
        int same = plat_same_file(a, b);
        if (same >= 0)
            return same;
    }
    if (ea != eb)
        return 0; /* one exists, the other does not */
    char ca[PATHS_MAX + 256], cb[PATHS_MAX + 256];
    if (canonical(a, ca, sizeof ca) == 0 && canonical(b, cb, sizeof cb) == 0)
        return strcmp(ca, cb) == 0;
    return strcmp(a, b) == 0;
}

/* ---- the names of a set of trials ------------------------------------------ */

void ofm_path_names_free(ofm_path_names *p)
{
    for (size_t i = 0; p->canon && i < p->n; i++)
        free(p->canon[i]);
    for (size_t i = 0; p->name && i < p->n; i++)
        free(p->name[i]);
    free(p->canon);
    free(p->name);
    free(p->folder);
    p->canon = p->name = NULL;
    p->folder = NULL;
    p->n = 0;
}

int ofm_path_names_make(const char *const *paths, size_t n, ofm_path_names *out,
                        ofm_error *err)
{
    out->n = n;
    out->canon = calloc(n ? n : 1, sizeof *out->canon);
    out->name = calloc(n ? n : 1, sizeof *out->name);
    out->folder = NULL;
    plat_stat *id = malloc((n ? n : 1) * sizeof *id);
    int rc = OFM_OK;
    if (!out->canon || !out->name || !id)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    char real[PATHS_MAX];
    for (size_t i = 0; i < n && rc == OFM_OK; i++) {
        if (plat_stat_path(paths[i], &id[i]) != 0 || id[i].kind == PLAT_MISSING ||
            plat_realpath(paths[i], real, sizeof real) != 0) {
            rc = ofm_error_set(err, OFM_EIO, "%s: cannot open: %s", paths[i],
                               strerror(errno ? errno : ENOENT));
            break;
        }
        if (!(out->canon[i] = ofm_text_dup(real)))
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
        /* one file twice would count its cycles twice */
        for (size_t j = 0; j < i && rc == OFM_OK; j++)
            if ((id[j].dev == id[i].dev && id[j].ino == id[i].ino) ||
                strcmp(out->canon[j], out->canon[i]) == 0)
                rc = ofm_error_set(err, OFM_EUSAGE, "%s and %s are one file (given twice)",
                                   paths[j], paths[i]);
    }
    free(id);
    if (rc != OFM_OK)
        return rc;
    /* the common folder: the longest prefix of the first one's folder that
     * ends at a separator and starts every other path */
    size_t len = n ? (size_t)(ofm_path_base(out->canon[0]) - out->canon[0]) : 0;
    for (size_t i = 1; i < n; i++) {
        size_t k = 0;
        while (k < len && out->canon[i][k] == out->canon[0][k])
            k++;
        while (k > 0 && !plat_path_is_sep(out->canon[0][k - 1]))
            k--;
        len = k;
    }
    /* the folder without its last separator, but the root with it */
    size_t flen = len;
    if (n && flen > plat_path_root(out->canon[0]) && plat_path_is_sep(out->canon[0][flen - 1]))
        flen--;
    out->folder = malloc(flen + 1);
    if (!out->folder)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    memcpy(out->folder, n ? out->canon[0] : "", flen);
    out->folder[flen] = '\0';
    for (size_t i = 0; i < n; i++) {
        if (!(out->name[i] = ofm_text_dup(out->canon[i] + len)))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        for (char *q = out->name[i]; *q; q++)
            if (plat_path_is_sep(*q))
                *q = '/'; /* the same names on every platform */
    }
    return OFM_OK;
}
