/* c3d_write.c — serialize an ofm_c3d (temporary stub, replaced soon). */
#include "c3d/c3d_priv.h"

int ofm_c3d_write_mem(const ofm_c3d *c, void **buf, size_t *len, ofm_error *err)
{
    (void)c;
    *buf = NULL;
    *len = 0;
    return ofm_error_set(err, OFM_EUSAGE, "C3D writing not implemented yet");
}

int ofm_c3d_write(const ofm_c3d *c, const char *path, ofm_error *err)
{
    (void)c;
    return ofm_error_set(err, OFM_EUSAGE, "%s: C3D writing not implemented yet", path);
}
