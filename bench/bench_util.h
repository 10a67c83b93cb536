/*
 * bench_util.h — what the benchmark programs share: a fresh temporary
 * folder, removing it again, and running a command as a measured whole
 * process, all through the platform module (src/platform/platform.h), so
 * every benchmark builds and runs on Linux and Windows alike.
 *
 * Owns nothing: the folder name is the caller's buffer.
 */
#ifndef OFM_BENCH_UTIL_H
#define OFM_BENCH_UTIL_H

#include "platform/platform.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A new folder $TMPDIR (or %TEMP%, or /tmp)/ofm-bench-NAME-XXXXXX in
 * buf; 0, or -1 with a message. */
static inline int bench_tmpdir(char *buf, size_t size, const char *name)
{
    const char *t = getenv("TMPDIR");
    if (!t || !*t)
        t = getenv("TEMP"); /* Windows */
    snprintf(buf, size, "%s/ofm-bench-%s-XXXXXX", t && *t ? t : "/tmp", name);
    if (plat_mkdtemp(buf) != 0) {
        perror(buf);
        return -1;
    }
    return 0;
}

/* Remove path and, when it is a folder, all that is in it. */
static inline void bench_remove_tree(const char *path)
{
    plat_stat st;
    if (plat_stat_path(path, &st) != 0 || st.kind == PLAT_MISSING)
        return;
    if (st.kind == PLAT_DIR) {
        plat_dir *d = plat_dir_open(path);
        const char *e;
        while (d && (e = plat_dir_next(d))) {
            if (strcmp(e, ".") == 0 || strcmp(e, "..") == 0)
                continue;
            size_t n = strlen(path) + strlen(e) + 2;
            char *sub = malloc(n);
            if (!sub)
                break;
            snprintf(sub, n, "%s/%s", path, e);
            bench_remove_tree(sub);
            free(sub);
        }
        if (d)
            plat_dir_close(d);
        plat_rmdir(path);
    } else {
        plat_remove(path);
    }
}

/* 1 when path names an existing regular file. */
static inline int bench_is_file(const char *path)
{
    plat_stat st;
    return plat_stat_path(path, &st) == 0 && st.kind == PLAT_REGULAR;
}

/* dir/name, or dir/name.exe where only that exists (Windows), in buf. */
static inline void bench_exe_path(char *buf, size_t size, const char *dir, const char *name)
{
    snprintf(buf, size, "%s/%s", dir, name);
    if (!bench_is_file(buf)) {
        snprintf(buf, size, "%s/%s.exe", dir, name);
        if (!bench_is_file(buf))
            snprintf(buf, size, "%s/%s", dir, name);
    }
}

/* The folder of this program (argv0 up to its last separator), or ".". */
static inline void bench_self_dir(char *buf, size_t size, const char *argv0)
{
    snprintf(buf, size, "%s", argv0);
    char *cut = NULL;
    for (char *p = buf; *p; p++)
        if (plat_path_is_sep(*p))
            cut = p;
    if (cut)
        *cut = '\0';
    else
        snprintf(buf, size, ".");
}

/* Run argv (argv[0] the program's path) as a whole process, both output
 * streams discarded; 0 when it ran and exited 0, its usage in *use. */
static inline int bench_run(char *const *argv, plat_usage *use)
{
    int status = -1;
    const char *nul = plat_null_device();
    if (plat_run_usage(argv[0], (const char *const *)argv, nul, nul, &status, use) != 0)
        return -1;
    return status == 0 ? 0 : -1;
}

/* The one-minute load average, 0 where the system does not say. */
static inline double bench_loadavg(void)
{
    double load = 0.0;
    FILE *la = fopen("/proc/loadavg", "r"); /* Linux only: elsewhere 0 */
    if (la) {
        if (fscanf(la, "%lf", &load) != 1)
            load = 0.0;
        fclose(la);
    }
    return load;
}

#endif
