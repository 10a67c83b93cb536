/* text.c — escaping labels for text output (see src/util/text.h). */
#include "util/text.h"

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
    for (const unsigned char *p = (const unsigned char *)s; *p;) {
        size_t n = plain_len(p);
        if (n) {
            if (fwrite(p, 1, n, f) != n)
                return EOF;
            p += n;
            continue;
        }
        char esc[4] = {'\\', 'x', hex[*p >> 4], hex[*p & 15]};
        if (fwrite(esc, 1, 4, f) != 4)
            return EOF;
        p++;
    }
    return 0;
}
