/* glob.c — plat_glob_match (see platform.h): ISO C, the same on every OS. */
#include "platform/platform.h"

/* The set at p (just after '['); *end is set past its ']'. Returns 1 when
 * c is in it, 0 when not, -1 when the set is not closed (then '[' is an
 * ordinary character, as fnmatch does). */
static int in_set(const char *p, unsigned char c, const char **end)
{
    int neg = *p == '!' || *p == '^';
    if (neg)
        p++;
    int hit = 0, first = 1;
    while (*p && (*p != ']' || first)) {
        unsigned char lo = (unsigned char)*p, hi;
        if (lo == '\\' && p[1])
            lo = (unsigned char)*++p;
        p++;
        hi = lo;
        if (*p == '-' && p[1] && p[1] != ']') {
            p++;
            hi = (unsigned char)*p;
            if (hi == '\\' && p[1])
                hi = (unsigned char)*++p;
            p++;
        }
        if (c >= lo && c <= hi)
            hit = 1;
        first = 0;
    }
    if (*p != ']')
        return -1;
    *end = p + 1;
    return hit != neg;
}

int plat_glob_match(const char *pat, const char *name)
{
    /* iterative with one backtrack point (the last '*'): linear-ish and
     * no recursion, so a hostile pattern cannot blow the stack */
    const char *star_p = NULL, *star_n = NULL;
    for (;;) {
        if (*pat == '*') {
            while (*pat == '*')
                pat++;
            if (!*pat)
                return 1;
            star_p = pat;
            star_n = name;
            continue;
        }
        if (*name) {
            int ok = 0;
            const char *next = pat + 1;
            if (*pat == '?') {
                ok = 1;
            } else if (*pat == '[') {
                int r = in_set(pat + 1, (unsigned char)*name, &next);
                if (r < 0) {
                    ok = *name == '[';
                    next = pat + 1;
                } else {
                    ok = r;
                }
            } else if (*pat == '\\' && pat[1]) {
                ok = pat[1] == *name;
                next = pat + 2;
            } else if (*pat) {
                ok = *pat == *name;
            }
            if (ok) {
                pat = next;
                name++;
                continue;
            }
        } else if (!*pat) {
            return 1;
        }
        if (!star_p || !*star_n)
            return 0;
        pat = star_p;
        name = ++star_n;
    }
}
