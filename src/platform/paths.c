/* paths.c — plat_mkdir_p (see platform.h): ISO C on top of the per-OS
 * primitives plat_mkdir, plat_stat_path, plat_path_is_sep and
 * plat_path_root, so one implementation serves every OS. */
#include "platform/platform.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int plat_mkdir_p(const char *path)
{
    size_t n = strlen(path);
    char *buf = malloc(n + 1);
    if (!buf) {
        errno = ENOMEM;
        return -1;
    }
    memcpy(buf, path, n + 1);
    /* each prefix ending at a separator (or the end) is one folder; the
     * root ("/", "C:\") is never made. Existing ones are passed over, so a
     * folder we may not write to (/home, C:\Users) does not stop us. */
    for (size_t i = plat_path_root(buf) + 1; i <= n; i++) {
        if (!plat_path_is_sep(buf[i]) && buf[i] != '\0')
            continue;
        if (plat_path_is_sep(buf[i - 1]))
            continue; /* "a//b": no empty name */
        char c = buf[i];
        buf[i] = '\0';
        plat_stat st;
        if (plat_stat_path(buf, &st) == 0 && st.kind == PLAT_MISSING &&
            plat_mkdir(buf) != 0 && errno != EEXIST) {
            int e = errno;
            free(buf);
            errno = e;
            return -1;
        }
        buf[i] = c;
    }
    free(buf);
    plat_stat st;
    if (plat_stat_path(path, &st) != 0)
        return -1;
    if (st.kind != PLAT_DIR) {
        errno = st.kind == PLAT_MISSING ? ENOENT : ENOTDIR;
        return -1;
    }
    return 0;
}
