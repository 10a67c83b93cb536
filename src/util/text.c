/* text.c — escaping labels for text output (see src/util/text.h). */
#include "util/text.h"

#include <stdlib.h>
#include <string.h>

/* Length of the character at p that may be written as is (1..4), or 0 when
 * the byte at p must be escaped. */
static size_t plain_len(const unsigned char *p)
{
    unsigned c = p[0];
    if (c >= 0x20 && c < 0x7f)
        return 1;
    if (c < 0xc2 || c > 0xf4)
        return 0;   /* control, DEL, continuation byte, overlong lead, > U+10FFFF */
    size_t n = c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : 2;
    for (size_t i = 1; i < n; i++)
        if ((p[i] & 0xc0) != 0x80)
            return 0;   /* also stops at the NUL */
    if (c == 0xc2 && p[1] < 0xa0)
        return 0;       /* U+0080..U+009F: C1 controls */
    if (c == 0xe0 && p[1] < 0xa0)
        return 0;       /* overlong */
    if (c == 0xed && p[1] >= 0xa0)
        return 0;       /* UTF-16 surrogates */
    if (c == 0xf0 && p[1] < 0x90)
        return 0;       /* overlong */
    if (c == 0xf4 && p[1] >= 0x90)
        return 0;       /* > U+10FFFF */
    return n;
}

static const char hex[] = "0123456789abcdef";

size_t ofm_text_escape(char *buf, size_t size, const char *s)
{
    size_t out = 0;
    int full = size == 0;
    if (size)
        buf[0] = '\0';
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        size_t n = plain_len(p), len = n;
        char esc[4];
        const char *piece = (const char *)p;
        if (n == 0) {
            esc[0] = '\\';
            esc[1] = 'x';
            esc[2] = hex[*p >> 4];
            esc[3] = hex[*p & 15];
            piece = esc;
            len = 4;
            n = 1;
        }
        if (!full && out + len < size) {
            memcpy(buf + out, piece, len);
            buf[out + len] = '\0';
        } else {
            full = 1;
        }
        out += len;
        p += n;
    }
    return out;
}

int ofm_text_is_plain(const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        size_t n = plain_len(p);
        if (n == 0)
            return 0;
        p += n;
    }
    return 1;
}

int ofm_text_fputs(const char *s, FILE *f)
{
    /* plain runs in one fwrite each: on an unbuffered stderr every fwrite
     * is one write(2) */
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        size_t run = 0;
        for (size_t n; p[run] && (n = plain_len(p + run)) != 0;)
            run += n;
        if (run) {
            if (fwrite(p, 1, run, f) != run)
                return EOF;
            p += run;
            continue;
        }
        char esc[4] = {'\\', 'x', hex[*p >> 4], hex[*p & 15]};
        if (fwrite(esc, 1, 4, f) != 4)
            return EOF;
        p++;
    }
    return 0;
}

/* Length (1..4) of the valid UTF-8 sequence at p with its code point in
 * *cp, or 0 when the byte at p does not start one. */
static size_t utf8_len(const unsigned char *p, unsigned long *cp)
{
    unsigned c = p[0];
    if (c < 0x80) {
        *cp = c;
        return 1;
    }
    if (c < 0xc2 || c > 0xf4)
        return 0; /* continuation byte, overlong lead, > U+10FFFF */
    size_t n = c >= 0xf0 ? 4 : c >= 0xe0 ? 3 : 2;
    unsigned long v = c & (n == 2 ? 0x1f : n == 3 ? 0x0f : 0x07);
    for (size_t i = 1; i < n; i++) {
        if ((p[i] & 0xc0) != 0x80)
            return 0; /* also stops at the NUL */
        v = (v << 6) | (p[i] & 0x3f);
    }
    if ((n == 3 && v < 0x800) || (n == 4 && v < 0x10000) || v > 0x10ffff ||
        (v >= 0xd800 && v <= 0xdfff))
        return 0; /* overlong, out of range, UTF-16 surrogate */
    *cp = v;
    return n;
}

int ofm_json_string(FILE *f, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    if (fputc('"', f) == EOF)
        return EOF;
    while (*p) {
        unsigned long cp;
        size_t n = utf8_len(p, &cp);
        int bad;
        if (n == 0) { /* not UTF-8: the byte as Latin-1 */
            bad = fprintf(f, "\\u00%c%c", hex[*p >> 4], hex[*p & 15]) < 0;
            n = 1;
        } else if (cp == '"' || cp == '\\') {
            bad = fprintf(f, "\\%c", (int)cp) < 0;
        } else if (cp < 0x20 || (cp >= 0x7f && cp < 0xa0)) {
            bad = fprintf(f, "\\u%04lx", cp) < 0;
        } else {
            bad = fwrite(p, 1, n, f) != n;
        }
        if (bad)
            return EOF;
        p += n;
    }
    return fputc('"', f) == EOF ? EOF : 0;
}

char *ofm_text_dup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static int ascii_lower(int c)
{
    return c >= 'A' && c <= 'Z' ? c + ('a' - 'A') : c;
}

int ofm_text_eq_nocase(const char *a, const char *b)
{
    for (;; a++, b++) {
        int x = ascii_lower((unsigned char)*a), y = ascii_lower((unsigned char)*b);
        if (x != y)
            return 0;
        if (!x)
            return 1;
    }
}

int ofm_text_ends_nocase(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && ofm_text_eq_nocase(s + n - m, suffix);
}
