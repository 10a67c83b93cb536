/* yaml_lite.c — a small YAML-subset reader for settings files (see yaml_lite.h). */
#include "subject/yaml_lite.h"

#include <string.h>

enum { LINE_MAX_LEN = 1024 };

static int is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/* Cut a comment: '#' at the start or after a blank, outside quotes. */
static void cut_comment(char *s)
{
    char quote = 0;
    for (char *p = s; *p; p++) {
        if (quote) {
            if (*p == quote)
                quote = 0;
        } else if (*p == '\'' || *p == '"') {
            quote = *p;
        } else if (*p == '#' && (p == s || is_blank(p[-1]))) {
            *p = '\0';
            return;
        }
    }
}

static char *trim(char *s)
{
    while (is_blank(*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && is_blank(s[n - 1]))
        s[--n] = '\0';
    return s;
}

/* Remove matching outer quotes in place; -1 when a quote is unbalanced. */
static int unquote(char **v)
{
    char *s = *v;
    size_t n = strlen(s);
    if (n == 0 || (s[0] != '\'' && s[0] != '"'))
        return 0;
    if (n < 2 || s[n - 1] != s[0])
        return -1;
    s[n - 1] = '\0';
    *v = s + 1;
    return 0;
}

static int line_error(ofm_error *err, const char *name, int line, int code,
                      const char *what)
{
    return ofm_error_set(err, code, "%s:%d: %s", name, line, what);
}

int yaml_lite_parse(const char *text, size_t len, const char *name,
                    yaml_lite_fn fn, void *ctx, ofm_error *err)
{
    char buf[LINE_MAX_LEN + 1];
    char section[LINE_MAX_LEN + 1] = "";
    int in_section = 0;    /* a `section:` header was seen */
    int section_indent = -1; /* indentation of its entries, -1 = none yet */
    int section_line = 0;
    int ended = 0;         /* line of a "..." document end, 0 = none */
    size_t pos = 0;
    int line = 0;

    while (pos < len) {
        size_t end = pos;
        while (end < len && text[end] != '\n')
            end++;
        line++;
        size_t n = end - pos;
        if (n > LINE_MAX_LEN)
            return line_error(err, name, line, OFM_EFORMAT, "line too long");
        memcpy(buf, text + pos, n);
        buf[n] = '\0';
        pos = end < len ? end + 1 : end;
        if (memchr(buf, '\0', n))
            return line_error(err, name, line, OFM_EFORMAT,
                              "NUL byte: not a text file");
        if (line == 1 && n >= 3 && memcmp(buf, "\xEF\xBB\xBF", 3) == 0)
            memmove(buf, buf + 3, n - 2); /* UTF-8 byte order mark */

        cut_comment(buf);
        int indent = 0;
        while (buf[indent] == ' ')
            indent++;
        if (buf[indent] == '\t')
            return line_error(err, name, line, OFM_EFORMAT,
                              "tab used for indentation (use spaces)");
        char *s = trim(buf);
        if (!*s)
            continue;
        if (ended) /* PyYAML's safe_load reads one document */
            return line_error(err, name, line, OFM_EFORMAT,
                              "text after the document end '...' (one document "
                              "only)");
        if (strcmp(s, "...") == 0 && indent == 0) {
            ended = line; /* document end marker: only blanks and comments follow */
            continue;
        }
        if (strcmp(s, "---") == 0 && indent == 0)
            continue; /* document start marker */
        if (s[0] == '-' || s[0] == '[' || s[0] == '{' || s[0] == '&' ||
            s[0] == '*' || s[0] == '!' || s[0] == '|' || s[0] == '>')
            return line_error(err, name, line, OFM_EFORMAT,
                              "unsupported YAML (lists, anchors, tags and "
                              "block scalars are not accepted)");

        /* key: value — the key ends at the first ": " or a final ':' */
        char *colon = NULL;
        for (char *p = s; *p; p++)
            if (*p == ':' && (p[1] == '\0' || is_blank(p[1]))) {
                colon = p;
                break;
            }
        if (!colon || colon == s)
            return line_error(err, name, line, OFM_EFORMAT,
                              "expected 'key: value'");
        *colon = '\0';
        char *key = trim(s);
        char *value = trim(colon + 1);
        int quoted = value[0] == '\'' || value[0] == '"';
        if (unquote(&key) != 0 || unquote(&value) != 0)
            return line_error(err, name, line, OFM_EFORMAT, "unbalanced quote");
        if (value[0] == '[' || value[0] == '{' || value[0] == '|' ||
            value[0] == '>' || value[0] == '&' || value[0] == '*')
            return line_error(err, name, line, OFM_EFORMAT,
                              "unsupported YAML value (only plain scalars)");

        if (indent == 0) {
            if (in_section && section_indent < 0) {
                /* the previous `section:` had no entries: a null scalar */
                int rc = fn(ctx, NULL, section, "", 0, section_line, err);
                if (rc) {
                    ofm_error_prefix(err, "%s:%d: ", name, section_line);
                    return rc; /* also when err is NULL */
                }
            }
            in_section = 0;
            if (!*value) {
                memcpy(section, key, strlen(key) + 1);
                int rc = fn(ctx, section, NULL, NULL, 0, line, err);
                if (rc) {
                    ofm_error_prefix(err, "%s:%d: ", name, line);
                    return rc; /* also when err is NULL */
                }
                in_section = 1;
                section_indent = -1;
                section_line = line;
                continue;
            }
            int rc = fn(ctx, NULL, key, value, quoted, line, err);
            if (rc) {
                ofm_error_prefix(err, "%s:%d: ", name, line);
                return rc; /* also when err is NULL */
            }
            continue;
        }
        if (!in_section)
            return line_error(err, name, line, OFM_EFORMAT,
                              "unexpected indentation");
        if (section_indent < 0)
            section_indent = indent;
        else if (indent != section_indent)
            return line_error(err, name, line, OFM_EFORMAT,
                              indent > section_indent
                                  ? "nested mappings are not supported"
                                  : "inconsistent indentation");
        /* an empty value is a null entry; a deeper line after it is
         * reported as nesting by the indentation check above */
        int rc = fn(ctx, section, key, value, quoted, line, err);
        if (rc) {
            ofm_error_prefix(err, "%s:%d: ", name, line);
            return rc; /* also when err is NULL */
        }
    }
    if (in_section && section_indent < 0) {
        int rc = fn(ctx, NULL, section, "", 0, section_line, err);
        if (rc) {
            ofm_error_prefix(err, "%s:%d: ", name, section_line);
            return rc; /* also when err is NULL */
        }
    }
    return OFM_OK;
}
