/*
 * error.h — the error record every fallible openofm call fills.
 *
 * Owns: nothing allocated. An ofm_error is a fixed-size buffer the caller
 * provides (usually on the stack); functions that fail write one line into
 * it and return a non-zero code. Passing NULL for the error is allowed and
 * discards the message.
 */
#ifndef OFM_ERROR_H
#define OFM_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

/* OFM_PRINTF_LIKE(f, a): argument f is a printf format checked against the
 * arguments from a on, where the compiler can (GCC, Clang); nothing
 * elsewhere (MSVC). MinGW-w64 checks against the printf it links. */
#if defined(__MINGW32__)
#include <stdio.h> /* __MINGW_PRINTF_FORMAT */
#endif
#if defined(__MINGW32__) && defined(__MINGW_PRINTF_FORMAT)
#define OFM_PRINTF_LIKE(f, a) __attribute__((format(__MINGW_PRINTF_FORMAT, f, a)))
#elif defined(__GNUC__)
#define OFM_PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define OFM_PRINTF_LIKE(f, a)
#endif

/* Return codes shared by the library and the `ofm` exit status. */
enum {
    OFM_OK = 0,
    OFM_EUSAGE = 2,   /* bad command line or API argument */
    OFM_EIO = 3,      /* file could not be opened, read or written */
    OFM_EFORMAT = 4,  /* file is not valid C3D / calibration / settings */
    OFM_EMODEL = 5,   /* subject value, option or marker missing or impossible */
    OFM_ENOMEM = 6    /* allocation failed */
};

typedef struct ofm_error {
    int code;         /* one of the codes above, OFM_OK when clear */
    char msg[1024];   /* one line, no trailing newline */
} ofm_error;

/* Clear an error record. */
void ofm_error_clear(ofm_error *err);

/* Set code and a printf-style message; returns code so callers can write
 * `return ofm_error_set(err, OFM_EFORMAT, "...", ...);`. err may be NULL. */
int ofm_error_set(ofm_error *err, int code, const char *fmt, ...) OFM_PRINTF_LIKE(3, 4);

/* Prefix an existing message with more context ("file.c3d: " + msg). */
int ofm_error_prefix(ofm_error *err, const char *fmt, ...) OFM_PRINTF_LIKE(2, 3);

#ifdef __cplusplus
}
#endif
#endif
