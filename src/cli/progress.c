/* progress.c — terminal bar or plain lines (see progress.h). */
#include "cli/progress.h"

#include "platform/platform.h"
#include "util/text.h"

/* A name or reason as shown: the file system's bytes through the one
 * escaper (an ESC or a newline in a file name must not drive the terminal
 * or split the line). */
enum { SHOWN_MAX = 4 * 4096 + 1 };
static const char *shown(char *buf, const char *s)
{
    ofm_text_escape(buf, SHOWN_MAX, s);
    return buf;
}

double progress_now(void)
{
    return plat_now();
}

void progress_init(progress *p, FILE *out, size_t total, int tty, int quiet)
{
    p->out = out;
    p->tty = tty;
    p->quiet = quiet;
    p->total = total;
    p->done = 0;
    p->failed = 0;
    p->start = progress_now();
    p->end = 0.0;
    p->last_draw = 0.0;
}

static void draw_bar(progress *p)
{
    enum { WIDTH = 30 };
    size_t fill = p->total ? p->done * WIDTH / p->total : WIDTH;
    double el = (p->end > 0.0 ? p->end : progress_now()) - p->start;
    fputs("\r[", p->out);
    for (size_t i = 0; i < WIDTH; i++)
        fputc(i < fill ? '#' : '.', p->out);
    fprintf(p->out, "] %zu/%zu", p->done, p->total);
    if (p->failed)
        fprintf(p->out, ", %zu failed", p->failed);
    if (el > 0.0)
        fprintf(p->out, "  %.0f trials/s", (double)p->done / el);
    fputs("\033[K", p->out); /* clear the rest of the line */
    fflush(p->out);
    p->last_draw = progress_now();
}

void progress_step(progress *p, const char *name, int ok, const char *reason)
{
    p->done++;
    if (!ok)
        p->failed++;
    if (p->quiet)
        return;
    char n[SHOWN_MAX], r[SHOWN_MAX];
    shown(n, name ? name : "?");
    shown(r, reason ? reason : "unknown error");
    if (!p->tty) {
        fprintf(p->out, "[%zu/%zu] %s: %s%s\n", p->done, p->total, n, ok ? "ok" : "FAILED: ",
                ok ? "" : r);
        return;
    }
    if (!ok)
        fprintf(p->out, "\r\033[KFAILED %s: %s\n", n, r);
    if (!ok || p->done == p->total || progress_now() - p->last_draw > 0.1)
        draw_bar(p);
}

double progress_rate(const progress *p)
{
    double el = (p->end > 0.0 ? p->end : progress_now()) - p->start;
    return el > 0.0 ? (double)p->done / el : 0.0;
}

void progress_finish(progress *p)
{
    p->end = progress_now(); /* the last line and the summary use this time */
    if (p->quiet || !p->tty)
        return;
    draw_bar(p);
    fputc('\n', p->out);
}
