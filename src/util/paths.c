/* paths.c — see paths.h. */
#include "util/paths.h"

#include "platform/platform.h"

#include <stdio.h>
#include <string.h>

enum { PATHS_MAX = 4096 };

/* Canonical form of a path that may not exist yet: realpath of its folder
 * plus its base name. 0 on success. */
static int canonical(const char *p, char *out, size_t size)
{
    char dir[PATHS_MAX], real[PATHS_MAX];
    const char *slash = strrchr(p, '/');
    const char *base = slash ? slash + 1 : p;
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == p)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - p), p);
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
    int same = plat_same_file(a, b);
    if (same >= 0)
        return same;
    plat_stat sa, sb;
    int ea = plat_stat_path(a, &sa) == 0 && sa.kind != PLAT_MISSING;
    int eb = plat_stat_path(b, &sb) == 0 && sb.kind != PLAT_MISSING;
    if (ea != eb)
        return 0; /* one exists, the other does not */
    char ca[PATHS_MAX + 256], cb[PATHS_MAX + 256];
    if (canonical(a, ca, sizeof ca) == 0 && canonical(b, cb, sizeof cb) == 0)
        return strcmp(ca, cb) == 0;
    return strcmp(a, b) == 0;
}
