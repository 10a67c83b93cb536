/* csv.c — a CSV text cell, quoted and neutralised (see src/util/csv.h). */
#include "util/csv.h"

#include <string.h>

static int digit(char c)
{
    return c >= '0' && c <= '9';
}

/* 1 when s is all of a decimal number: [+-] digits [. digits] [e [+-] digits],
 * at least one digit before the exponent. */
static int is_decimal(const char *s)
{
    size_t nd = 0;
    if (*s == '+' || *s == '-')
        s++;
    while (digit(*s))
        s++, nd++;
    if (*s == '.')
        for (s++; digit(*s); s++)
            nd++;
    if (nd == 0)
        return 0;
    if (*s == 'e' || *s == 'E') {
        s++;
        if (*s == '+' || *s == '-')
            s++;
        if (!digit(*s))
            return 0;
        while (digit(*s))
            s++;
    }
    return *s == '\0';
}

int ofm_csv_is_formula(const char *s)
{
    return s[0] && strchr("=+-@\t\r", s[0]) && !is_decimal(s);
}

int ofm_csv_cell(FILE *f, const char *s)
{
    int neutral = ofm_csv_is_formula(s);
    /* a cell neutralised before (a name made unique with its quote) is
     * quoted too, as OWASP's form is */
    int quote = neutral || strpbrk(s, ",\"\r\n") != NULL ||
                (s[0] == '\'' && ofm_csv_is_formula(s + 1));
    if (!quote)
        return fputs(s, f) == EOF ? EOF : 0;
    if (fputc('"', f) == EOF || (neutral && fputc('\'', f) == EOF))
        return EOF;
    for (; *s; s++)
        if ((*s == '"' && fputc('"', f) == EOF) || fputc(*s, f) == EOF)
            return EOF;
    return fputc('"', f) == EOF ? EOF : 0;
}
