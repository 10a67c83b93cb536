/* c3d_file.c — opening an input file (see c3d_file.h), through the platform
 * module's file-kind query. */
#include "c3d/c3d_file.h"
#include "platform/platform.h"

#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The refusal of something that is not a regular file. */
static int not_regular(const char *path, const char *kind, plat_kind k, ofm_error *err)
{
    if (k == PLAT_DIR)
        return ofm_error_set(err, OFM_EIO, "%s: is a folder, not a %s file", path, kind);
    return ofm_error_set(err, OFM_EIO, "%s: not a regular file (a pipe, device or socket), "
                         "not a %s file", path, kind);
}

int ofm_input_open(const char *path, const char *kind, FILE **f, size_t *size,
                   ofm_error *err)
{
    *f = NULL;
    *size = 0;
    /* ask first: opening a FIFO for reading blocks until it has a writer,
     * and a device like /dev/zero never ends */
    plat_stat st;
    if (plat_stat_path(path, &st) == 0 && st.kind != PLAT_REGULAR && st.kind != PLAT_MISSING)
        return not_regular(path, kind, st.kind, err);
    FILE *fp = plat_fopen(path, "rb");
    if (!fp)
        return ofm_error_set(err, OFM_EIO, "%s: cannot open: %s", path, strerror(errno));
    /* the open file too: the path may have changed in between */
    if (plat_stat_file(fp, &st) != 0 || st.kind != PLAT_REGULAR) {
        fclose(fp);
        return not_regular(path, kind, st.kind, err);
    }
    if (st.size > (uint64_t)LONG_MAX || st.size > (uint64_t)SIZE_MAX) {
        fclose(fp);
        return ofm_error_set(err, OFM_EIO, "%s: too large to read", path);
    }
    *f = fp;
    *size = (size_t)st.size;
    return OFM_OK;
}

/* "larger than 16 MiB, not a calibration file" */
static int too_large(const char *path, size_t max, const char *kind, ofm_error *err)
{
    if (max >= 1048576 && max % 1048576 == 0)
        return ofm_error_set(err, OFM_EFORMAT, "%s: larger than %zu MiB, not a %s file", path,
                             max / 1048576, kind);
    return ofm_error_set(err, OFM_EFORMAT, "%s: larger than %zu bytes, not a %s file", path,
                         max, kind);
}

int ofm_input_read(const char *path, size_t max, const char *kind, char **buf,
                   size_t *len, ofm_error *err)
{
    *buf = NULL;
    *len = 0;
    FILE *f;
    size_t size;
    int rc = ofm_input_open(path, kind, &f, &size, err);
    if (rc)
        return rc;
    if (size > max) {
        fclose(f);
        return too_large(path, max, kind, err);
    }
    /* at most max + 1 bytes: the file may grow while it is read */
    char *b = malloc(size + 2);
    if (!b) {
        fclose(f);
        return ofm_error_set(err, OFM_ENOMEM, "%s: out of memory", path);
    }
    size_t n = fread(b, 1, size + 1, f);
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(b);
        return ofm_error_set(err, OFM_EIO, "%s: read error", path);
    }
    if (n > max) {
        free(b);
        return too_large(path, max, kind, err);
    }
    b[n] = '\0';
    *buf = b;
    *len = n;
    return OFM_OK;
}
