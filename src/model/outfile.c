/* outfile.c — temporary file + rename (see outfile.h). */
#include "model/outfile.h"

#include <errno.h>
#include <string.h>

int outfile_open(outfile *o, const char *path, ofm_error *err)
{
    o->f = NULL;
    o->path = path;
    o->tmp[0] = '\0';
    if (!path || !*path)
        return ofm_error_set(err, OFM_EUSAGE, "empty output path");
    if (strlen(path) + 16 > sizeof o->tmp)
        return ofm_error_set(err, OFM_EUSAGE, "%s: path too long", path);
    /* "x" (C11): never reuse a name another process just created */
    for (int i = 0; i < 100 && !o->f; i++) {
        snprintf(o->tmp, sizeof o->tmp, "%s.tmp%d", path, i);
        errno = 0;
        o->f = fopen(o->tmp, "wbx");
        if (!o->f && errno != EEXIST)
            break;
    }
    if (!o->f) {
        const char *why = errno ? strerror(errno) : "no free temporary name";
        o->tmp[0] = '\0';
        return ofm_error_set(err, OFM_EIO, "%s: cannot create: %s", path, why);
    }
    return OFM_OK;
}

void outfile_abort(outfile *o)
{
    if (o->f)
        fclose(o->f);
    o->f = NULL;
    if (o->tmp[0])
        remove(o->tmp);
    o->tmp[0] = '\0';
}

int outfile_commit(outfile *o, ofm_error *err)
{
    int bad = ferror(o->f);
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad) {
        outfile_abort(o);
        return ofm_error_set(err, OFM_EIO, "%s: write error", o->path);
    }
    if (rename(o->tmp, o->path) != 0) {
        int e = errno;
        outfile_abort(o);
        return ofm_error_set(err, OFM_EIO, "%s: cannot rename into place: %s",
                             o->path, strerror(e));
    }
    o->tmp[0] = '\0';
    return OFM_OK;
}
