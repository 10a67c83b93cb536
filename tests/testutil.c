/* testutil.c — see testutil.h. */
#include "testutil.h"

#include "ofm/c3d.h"
#include "platform/platform.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int test_failures = 0;
int test_checks = 0;

void test_check(int ok, const char *expr, const char *file, int line)
{
    test_checks++;
    if (!ok) {
        test_failures++;
        fprintf(stderr, "%s:%d: check failed: %s\n", file, line, expr);
    }
}

void test_check_msg(int ok, const char *file, int line, const char *fmt, ...)
{
    test_checks++;
    if (ok)
        return;
    test_failures++;
    fprintf(stderr, "%s:%d: check failed: ", file, line);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

void test_check_near(double a, double b, double tol, const char *ea,
                     const char *eb, const char *file, int line)
{
    test_checks++;
    if (!(fabs(a - b) <= tol)) {
        test_failures++;
        fprintf(stderr, "%s:%d: %s = %.9g, %s = %.9g, |diff| %.3g > %.3g\n",
                file, line, ea, a, eb, b, fabs(a - b), tol);
    }
}

static int is_dir(const char *p)
{
    plat_stat st;
    return p && plat_stat_path(p, &st) == 0 && st.kind == PLAT_DIR;
}

const char *test_shared_dir(void)
{
    static char buf[4096];
    const char *env = getenv("OFM_SHARED");
    if (env && *env)
        return is_dir(env) ? env : NULL;
    const char *src = getenv("OFM_SOURCE_DIR");
    snprintf(buf, sizeof buf, "%s/../shared", src && *src ? src : ".");
    return is_dir(buf) ? buf : NULL;
}

const char *test_shared_path(const char *rel)
{
    static char buf[4096];
    const char *d = test_shared_dir();
    if (!d)
        return NULL;
    snprintf(buf, sizeof buf, "%s/%s", d, rel);
    return buf;
}

const char *test_tmpdir(void)
{
    static char buf[4096];
    if (buf[0])
        return buf;
    const char *t = getenv("TMPDIR");
    if (!t || !*t)
        t = getenv("TEMP"); /* Windows */
    snprintf(buf, sizeof buf, "%s/ofm-test-XXXXXX", t && *t ? t : "/tmp");
    if (plat_mkdtemp(buf) != 0) {
        perror(buf);
        exit(1);
    }
    return buf;
}

_Noreturn void test_skip(const char *why)
{
    printf("SKIP: %s\n", why);
    if (strstr(why, "shared") || strstr(why, "sample_09")) {
        /* say where the data comes from and where it was looked for */
        const char *env = getenv("OFM_SHARED"), *src = getenv("OFM_SOURCE_DIR");
        printf("  (the shared data: set OFM_SHARED to its folder, or put the shared "
               "folder beside the checkout as ../shared; looked in %s%s)\n",
               env && *env ? env : src && *src ? src : ".",
               env && *env ? "" : "/../shared");
    }
    exit(77);
}

int test_finish(void)
{
    printf("%d checks, %d failed\n", test_checks, test_failures);
    return test_failures ? 1 : 0;
}

char *test_read_file(const char *path, size_t *len)
{
    if (len)
        *len = 0;
    FILE *f = path ? plat_fopen(path, "rb") : NULL;
    if (!f)
        return NULL;
    long n = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
    char *b = n >= 0 && fseek(f, 0, SEEK_SET) == 0 ? malloc((size_t)n + 1) : NULL;
    size_t got = b ? fread(b, 1, (size_t)n, f) : 0;
    fclose(f);
    if (!b)
        return NULL;
    b[got] = '\0';
    if (len)
        *len = got;
    return b;
}

int test_write_file(const char *path, const void *data, size_t len)
{
    FILE *f = plat_fopen(path, "wb");
    if (!f)
        return -1;
    size_t put = fwrite(data, 1, len, f);
    return fclose(f) == 0 && put == len ? 0 : -1;
}

int test_copy_file(const char *from, const char *to)
{
    size_t len = 0;
    char *b = test_read_file(from, &len);
    int rc = b ? test_write_file(to, b, len) : -1;
    free(b);
    return rc;
}

int test_exists(const char *path)
{
    plat_stat st;
    return plat_stat_path(path, &st) == 0 && st.kind != PLAT_MISSING;
}

int test_run(const char *path, const char *const *argv, const char *out, const char *err)
{
    int status = -1;
    if (plat_run_redirect(path, argv, out, err, &status) != 0)
        return -1;
    return status;
}

int test_run_cli(const char *const *argv, const char *out, const char *err)
{
    const char *cli = getenv("OFM_CLI");
    return cli && *cli ? test_run(cli, argv, out, err) : -1;
}

const char *const test_kinetic_channels[24] = {
    "LGroundReactionForce", "RGroundReactionForce", "LNormalisedGRF", "RNormalisedGRF",
    "LAnkleForce", "RAnkleForce", "LKneeForce", "RKneeForce", "LHipForce", "RHipForce",
    "LGroundReactionMoment", "RGroundReactionMoment", "LAnkleMoment", "RAnkleMoment",
    "LKneeMoment", "RKneeMoment", "LHipMoment", "RHipMoment",
    "LAnklePower", "RAnklePower", "LKneePower", "RKneePower", "LHipPower", "RHipPower"};

int test_c3d_rescale(ofm_c3d *c, double k, const char *units, ofm_error *err)
{
    for (size_t i = 0; i < c->nframes * c->npoints; i++) {
        float *s = c->points + 4 * i;
        if (ofm_c3d_sample_valid(s))
            for (int j = 0; j < 3; j++)
                s[j] = (float)(s[j] * k);
    }
    static const char *const geom[2] = {"CORNERS", "ORIGIN"};
    for (int g = 0; g < 2; g++) {
        ofm_c3d_param *p = ofm_c3d_find_param(c, "FORCE_PLATFORM", geom[g]);
        if (!p)
            continue;
        if (p->type != OFM_C3D_FLOAT)
            return ofm_error_set(err, OFM_EFORMAT, "FORCE_PLATFORM:%s is not float", geom[g]);
        for (size_t i = 0; i < p->count; i++)
            ((float *)p->data)[i] = (float)(((float *)p->data)[i] * k);
    }
    return ofm_c3d_set_strings(c, "POINT", "UNITS", 1, &units, err) ? -1 : 0;
}

long test_point_of(const ofm_c3d *c, const char *name)
{
    for (size_t p = 0; p < c->npoints; p++) {
        const char *l = c->point_labels[p], *colon = strrchr(l, ':');
        if (strcmp(l, name) == 0 || (colon && strcmp(colon + 1, name) == 0))
            return (long)p;
    }
    return -1;
}

int test_set_events(ofm_c3d *c, size_t n, const char **ctx, const char **lab,
                    const float *times, ofm_error *err)
{
    int dims[2] = {2, (int)n};
    static const char *const others[] = {"USED", "DESCRIPTIONS", "SUBJECTS",
                                         "ICON_IDS", "GENERIC_FLAGS"};
    for (size_t k = 0; k < sizeof others / sizeof others[0]; k++)
        ofm_c3d_remove_param(c, "EVENT", others[k]);
    if (ofm_c3d_set_strings(c, "EVENT", "CONTEXTS", n, ctx, err) ||
        ofm_c3d_set_strings(c, "EVENT", "LABELS", n, lab, err) ||
        ofm_c3d_set_param(c, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 2, dims, times, err))
        return -1;
    return 0;
}
