/* error.c — ofm_error helpers (see include/ofm/error.h). */
#include "ofm/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void ofm_error_clear(ofm_error *err)
{
    if (!err)
        return;
    err->code = OFM_OK;
    err->msg[0] = '\0';
}

int ofm_error_set(ofm_error *err, int code, const char *fmt, ...)
{
    if (!err)
        return code;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->code = code;
    return code;
}

int ofm_error_prefix(ofm_error *err, const char *fmt, ...)
{
    if (!err)
        return OFM_OK;
    char head[512], old[sizeof err->msg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    /* Truncation is acceptable: a message is one diagnostic line. */
    size_t n = strlen(head);
    if (n >= sizeof err->msg)
        n = sizeof err->msg - 1;
    memcpy(err->msg, head, n);
    size_t rest = strlen(old);
    if (rest > sizeof err->msg - 1 - n)
        rest = sizeof err->msg - 1 - n;
    memcpy(err->msg + n, old, rest);
    err->msg[n + rest] = '\0';
    return err->code;
}
