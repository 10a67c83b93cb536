/* outfile.c — temporary file + atomic rename (see outfile.h). */
#include "util/outfile.h"

#include "platform/platform.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int outfile_check_target(const char *path, ofm_error *err)
{
    plat_stat st;
    if (plat_stat_path(path, &st) != 0)
        return ofm_error_set(err, OFM_EIO, "%s: cannot examine: %s", path, strerror(errno));
    if (st.kind == PLAT_DIR)
        return ofm_error_set(err, OFM_EUSAGE, "%s: refusing to write: it is a folder", path);
    if (st.kind == PLAT_OTHER)
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s: refusing to write: not a regular file (a FIFO, "
                             "device or socket is never replaced)",
                             path);
    return OFM_OK;
}

int outfile_open(outfile *o, const char *path, ofm_error *err)
{
    o->f = NULL;
    o->buf = NULL;
    o->path = path;
    o->tmp[0] = '\0';
    if (!path || !*path)
        return ofm_error_set(err, OFM_EUSAGE, "empty output path");
    if (strlen(path) + 32 > sizeof o->tmp)
        return ofm_error_set(err, OFM_EUSAGE, "%s: path too long", path);
    int rc = outfile_check_target(path, err);
    if (rc)
        return rc;
    o->f = plat_temp_create(path, o->tmp, sizeof o->tmp);
    if (!o->f) {
        int e = errno;
        o->tmp[0] = '\0';
        return ofm_error_set(err, OFM_EIO, "%s: cannot create a temporary file: %s", path,
                             strerror(e));
    }
    /* 64 KiB writes instead of stdio's 4 KiB: a 450 KB CSV in 7 system
     * calls, not 111. glibc ignores the size unless given the buffer; it
     * is freed once the FILE is closed. Without memory: stdio's own. */
    o->buf = malloc(OUTFILE_BUFSIZE);
    if (o->buf && setvbuf(o->f, o->buf, _IOFBF, OUTFILE_BUFSIZE) != 0) {
        free(o->buf);
        o->buf = NULL;
    }
    return OFM_OK;
}

void outfile_unbuffered(outfile *o)
{
    if (o->f && setvbuf(o->f, NULL, _IONBF, 0) == 0) {
        free(o->buf); /* no longer the FILE's */
        o->buf = NULL;
    }
}

void outfile_reserve(outfile *o, unsigned long long bytes)
{
    if (o->f)
        (void)plat_file_reserve(o->f, bytes); /* an optimisation only */
}

void outfile_abort(outfile *o)
{
    if (o->f)
        fclose(o->f);
    o->f = NULL;
    free(o->buf); /* after the fclose that last used it */
    o->buf = NULL;
    if (o->tmp[0])
        plat_temp_discard(o->tmp);
    o->tmp[0] = '\0';
}

int outfile_commit(outfile *o, ofm_error *err)
{
    if (o->f) {
        int bad = ferror(o->f);
        errno = 0;
        bad |= fflush(o->f) != 0;
        int e = errno;
        bad |= fclose(o->f) != 0;
        if (!e)
            e = errno;
        o->f = NULL;
        if (bad) {
            outfile_abort(o);
            return ofm_error_set(err, OFM_EIO, "%s: write error: %s", o->path,
                                 strerror(e ? e : EIO));
        }
    }
    free(o->buf); /* its FILE is closed, here or by the caller */
    o->buf = NULL;
    /* again: something may have appeared at the target while we wrote */
    int rc = outfile_check_target(o->path, err);
    if (rc) {
        outfile_abort(o);
        return rc;
    }
    if (plat_temp_commit(o->tmp, o->path) != 0) {
        int e = errno;
        outfile_abort(o);
        return ofm_error_set(err, OFM_EIO, "%s: cannot rename into place: %s", o->path,
                             strerror(e));
    }
    o->tmp[0] = '\0';
    return OFM_OK;
}
