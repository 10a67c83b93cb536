/*
 * testutil.h — tiny test harness shared by tests/test_*.c.
 *
 * CHECK(cond) records a failure and continues; a test's main() returns
 * test_finish(). test_shared_dir() finds ../shared (or $OFM_SHARED); tests
 * that need it call test_skip() when it is absent, which exits 77.
 */
#ifndef OFM_TESTUTIL_H
#define OFM_TESTUTIL_H

#include <stddef.h>

#include "ofm/error.h" /* OFM_PRINTF_LIKE */

extern int test_failures;
extern int test_checks;

#define CHECK(cond) test_check((cond) != 0, #cond, __FILE__, __LINE__)
#define CHECK_MSG(cond, ...) test_check_msg((cond) != 0, __FILE__, __LINE__, __VA_ARGS__)
#define CHECK_NEAR(a, b, tol) test_check_near((a), (b), (tol), #a, #b, __FILE__, __LINE__)

void test_check(int ok, const char *expr, const char *file, int line);
void test_check_msg(int ok, const char *file, int line, const char *fmt, ...)
    OFM_PRINTF_LIKE(4, 5);
void test_check_near(double a, double b, double tol, const char *ea,
                     const char *eb, const char *file, int line);

/* Directory holding docs/ and data/ of the shared material, or NULL. */
const char *test_shared_dir(void);
/* Path under the shared dir written into a static buffer (one at a time). */
const char *test_shared_path(const char *rel);
/* Path of a fresh temporary directory for this test program. */
const char *test_tmpdir(void);
/* A whole file in a malloc'd buffer with a NUL after its bytes (caller
 * frees); its length in *len when len is not NULL. NULL when unreadable. */
char *test_read_file(const char *path, size_t *len);
/* Write len bytes to path (created or truncated); 0 on success. */
int test_write_file(const char *path, const void *data, size_t len);
/* Copy the file from to the file to; 0 on success. */
int test_copy_file(const char *from, const char *to);
/* 1 when something exists at path. */
int test_exists(const char *path);

/* Replace c's whole EVENT group (as the demo writes it) by n events:
 * contexts ("Left"/"Right"), labels ("Foot Strike"/"Foot Off") and times
 * (2 * n floats: 0, seconds). 0, or -1 with err set. */
struct ofm_c3d;
int test_set_events(struct ofm_c3d *c, size_t n, const char **ctx, const char **lab,
                    const float *times, ofm_error *err);
/* c's lengths in another unit: every valid sample and the plates'
 * FORCE_PLATFORM:CORNERS and ORIGIN (in the points' unit, as the C3D format
 * has them) times k, rounded to float, and POINT:UNITS set to units ("m"
 * with k = 0.001). The analog channels keep theirs. 0, or -1 (a plate
 * parameter not float, or out of memory) with err set. */
int test_c3d_rescale(struct ofm_c3d *c, double k, const char *units, ofm_error *err);
/* Index of the point labelled name in c, with or without a subject prefix
 * ("Sub:LHipMoment"), or -1. */
long test_point_of(const struct ofm_c3d *c, const char *name);
/* The names of Vicon's 24 Plug-in Gait kinetic outputs, L and R: ground
 * reaction force and moment, NormalisedGRF, and ankle, knee, hip force,
 * moment and power (../shared/docs/PIG_KINETICS_NOTES.md). */
extern const char *const test_kinetic_channels[24];
/* Run the program at path with argv (argv[0] its name, NULL-terminated)
 * and wait, through the platform module (no shell, so the same on every
 * OS): standard output to the file out and standard error to the file err
 * when not NULL (the same path: both to one file, as "> f 2>&1"). The exit
 * status, or -1 when it could not be run or did not exit normally. */
int test_run(const char *path, const char *const *argv, const char *out, const char *err);
/* test_run of the command line under test, $OFM_CLI (-1 when not set). */
int test_run_cli(const char *const *argv, const char *out, const char *err);
/* Print the reason and exit 77 (ctest: skipped). */
_Noreturn void test_skip(const char *why);
/* Prints "N checks, M failed" and returns the process exit code. */
int test_finish(void);

#endif
