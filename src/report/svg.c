/* svg.c — SVG line plots with plain attributes (see svg.h). */
#include "report/svg.h"
#include "util/detmath.h"

#include <math.h>
#include <string.h>

void svg_begin(FILE *f, int width, int height)
{
    fprintf(f,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" "
            "width=\"%d\" height=\"%d\" viewBox=\"0 0 %d %d\">\n"
            "<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" "
            "fill=\"#ffffff\"/>\n",
            width, height, width, height, width, height);
}

void svg_end(FILE *f)
{
    fputs("</svg>\n", f);
}

void svg_escape(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default:
            /* control characters are not allowed in XML 1.0 */
            if ((unsigned char)*s >= 0x20 || *s == '\t')
                fputc(*s, f);
        }
    }
}

void svg_text(FILE *f, double x, double y, double size, const char *anchor,
              double rotate, int bold, const char *color, const char *text)
{
    fprintf(f, "<text x=\"%.1f\" y=\"%.1f\" font-family=\"sans-serif\" "
               "font-size=\"%.1f\" text-anchor=\"%s\" fill=\"%s\"",
            x, y, size, anchor, color ? color : "#000000");
    if (bold)
        fputs(" font-weight=\"bold\"", f);
    if (rotate != 0.0)
        fprintf(f, " transform=\"rotate(%.1f %.1f %.1f)\"", rotate, x, y);
    fputc('>', f);
    svg_escape(f, text);
    fputs("</text>\n", f);
}

void svg_extent_init(svg_extent *e)
{
    e->lo = INFINITY;
    e->hi = -INFINITY;
}

void svg_extent_add(svg_extent *e, const double *v, size_t n, size_t stride)
{
    if (!v)
        return;
    for (size_t i = 0; i < n; i++) {
        double x = v[i * stride];
        if (!isfinite(x))
            continue;
        if (x < e->lo)
            e->lo = x;
        if (x > e->hi)
            e->hi = x;
    }
}

/* 1, 2, 2.5 or 5 times a power of ten, at least raw. */
static double nice_step(double raw)
{
    double p = dm_pow10(dm_decade(raw));
    double m = raw / p;
    if (m <= 1.0)
        return p;
    if (m <= 2.0)
        return 2.0 * p;
    if (m <= 2.5)
        return 2.5 * p;
    if (m <= 5.0)
        return 5.0 * p;
    return 10.0 * p;
}

void svg_extent_nice(svg_extent *e, int maxticks, double *step)
{
    if (!(e->lo <= e->hi)) {
        e->lo = -1.0;
        e->hi = 1.0;
    }
    if (e->hi - e->lo < 1e-9 * (fabs(e->lo) + 1.0)) {
        double pad = fabs(e->lo) > 1e-6 ? fabs(e->lo) * 0.1 : 1.0;
        e->lo -= pad;
        e->hi += pad;
    }
    if (maxticks < 2)
        maxticks = 2;
    double s = nice_step((e->hi - e->lo) / (maxticks - 1));
    e->lo = floor(e->lo / s + 1e-9) * s;
    e->hi = ceil(e->hi / s - 1e-9) * s;
    if (e->hi <= e->lo)
        e->hi = e->lo + s;
    *step = s;
}

static double map_x(const svg_axes *a, double x)
{
    return a->px + (x - a->x0) / (a->x1 - a->x0) * a->pw;
}

static double map_y(const svg_axes *a, double y)
{
    return a->py + a->ph - (y - a->y0) / (a->y1 - a->y0) * a->ph;
}

/* Shortest decimal form of a tick value ("-0" printed as "0"). */
static void tick_label(char *buf, size_t size, double v, double step)
{
    int decimals = 0;
    while (decimals < 6 && fabs(step * dm_pow10(decimals) -
                                round(step * dm_pow10(decimals))) > 1e-6)
        decimals++;
    if (fabs(v) < step * 1e-6)
        v = 0.0;
    snprintf(buf, size, "%.*f", decimals, v);
}

void svg_axes_draw(FILE *f, const svg_axes *a, double xstep, double ystep,
                   const char *title, const char *xlabel, const char *ylabel)
{
    char buf[64];
    /* grid and tick labels */
    if (ystep > 0) {
        long k0 = (long)ceil(a->y0 / ystep - 1e-9);
        long k1 = (long)floor(a->y1 / ystep + 1e-9);
        for (long k = k0; k <= k1 && k - k0 < 50; k++) {
            double v = (double)k * ystep;
            double y = map_y(a, v);
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
                       "stroke=\"%s\" stroke-width=\"1\"/>\n",
                    a->px, y, a->px + a->pw, y, k == 0 ? "#999999" : "#e4e4e4");
            tick_label(buf, sizeof buf, v, ystep);
            svg_text(f, a->px - 4, y + 4.2, SVG_TICK_PX, "end", 0, 0, "#333333", buf);
        }
    }
    if (xstep > 0) {
        long k0 = (long)ceil(a->x0 / xstep - 1e-9);
        long k1 = (long)floor(a->x1 / xstep + 1e-9);
        for (long k = k0; k <= k1 && k - k0 < 50; k++) {
            double v = (double)k * xstep;
            double x = map_x(a, v);
            fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
                       "stroke=\"#e4e4e4\" stroke-width=\"1\"/>\n",
                    x, a->py, x, a->py + a->ph);
            tick_label(buf, sizeof buf, v, xstep);
            svg_text(f, x, a->py + a->ph + 15, SVG_TICK_PX, "middle", 0, 0, "#333333",
                     buf);
        }
    }
    fprintf(f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
               "fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n",
            a->px, a->py, a->pw, a->ph);
    if (title && *title)
        svg_text(f, a->px + a->pw / 2, a->py - 6, 13, "middle", 0, 1, NULL,
                 title);
    if (xlabel && *xlabel)
        svg_text(f, a->px + a->pw / 2, a->py + a->ph + 31, SVG_TICK_PX, "middle", 0, 0,
                 NULL, xlabel);
    if (ylabel && *ylabel) {
        double x = a->px - 40, y = a->py + a->ph / 2;
        svg_text(f, x, y, SVG_TICK_PX, "middle", -90, 0, NULL, ylabel);
    }
}

void svg_polyline(FILE *f, const svg_axes *a, const double *x, size_t xstride,
                  const double *y, size_t ystride, size_t n,
                  const char *color, double width, int dashed)
{
    int open = 0;
    size_t count = 0;
    for (size_t i = 0; i <= n; i++) {
        double xv = 0, yv = 0;
        int ok = 0;
        if (i < n) {
            xv = x ? x[i * xstride] : (double)i;
            yv = y[i * ystride];
            ok = isfinite(xv) && isfinite(yv);
        }
        if (ok) {
            if (!open) {
                fprintf(f, "<polyline fill=\"none\" stroke=\"%s\" "
                           "stroke-width=\"%.1f\" stroke-linejoin=\"round\"%s "
                           "points=\"",
                        color, width,
                        dashed ? " stroke-dasharray=\"5,3\"" : "");
                open = 1;
                count = 0;
            }
            /* clamp so an outlier cannot produce huge coordinates */
            double px = map_x(a, xv), py = map_y(a, yv);
            if (py < a->py - 2)
                py = a->py - 2;
            if (py > a->py + a->ph + 2)
                py = a->py + a->ph + 2;
            fprintf(f, "%s%.2f,%.2f", count ? " " : "", px, py);
            count++;
        } else if (open) {
            fputs("\"/>\n", f);
            open = 0;
        }
    }
}

void svg_legend_item(FILE *f, double x, double y, const char *color,
                     int dashed, const char *label)
{
    fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
               "stroke=\"%s\" stroke-width=\"2\"%s/>\n",
            x, y - 4, x + 24, y - 4, color,
            dashed ? " stroke-dasharray=\"5,3\"" : "");
    svg_text(f, x + 30, y, SVG_TICK_PX, "start", 0, 0, NULL, label);
}

void svg_begin_inline(FILE *f, const char *id, int width, int height)
{
    fputs("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\"", f);
    if (id) {
        fputs(" id=\"", f);
        svg_escape(f, id);
        fputc('"', f);
    }
    fprintf(f, " width=\"100%%\" viewBox=\"0 0 %d %d\" "
               "preserveAspectRatio=\"xMidYMid meet\">\n"
               "<rect x=\"0\" y=\"0\" width=\"%d\" height=\"%d\" "
               "fill=\"#ffffff\"/>\n",
            width, height, width, height);
}

static double clamp_y(const svg_axes *a, double py)
{
    if (py < a->py)
        return a->py;
    if (py > a->py + a->ph)
        return a->py + a->ph;
    return py;
}

void svg_band(FILE *f, const svg_axes *a, const double *x, const double *lo,
              const double *hi, size_t stride, size_t n, const char *fill,
              double opacity)
{
    size_t i = 0;
    while (i < n) {
        while (i < n && !(isfinite(lo[i * stride]) && isfinite(hi[i * stride]) &&
                          isfinite(x[i])))
            i++;
        size_t b = i;
        while (i < n && isfinite(lo[i * stride]) && isfinite(hi[i * stride]) &&
               isfinite(x[i]))
            i++;
        if (i - b < 2)
            continue;
        fprintf(f, "<polygon fill=\"%s\" fill-opacity=\"%.2f\" "
                   "stroke=\"none\" points=\"", fill, opacity);
        for (size_t k = b; k < i; k++)
            fprintf(f, "%s%.2f,%.2f", k > b ? " " : "", map_x(a, x[k]),
                    clamp_y(a, map_y(a, hi[k * stride])));
        for (size_t k = i; k-- > b;)
            fprintf(f, " %.2f,%.2f", map_x(a, x[k]),
                    clamp_y(a, map_y(a, lo[k * stride])));
        fputs("\"/>\n", f);
    }
}

void svg_vline(FILE *f, const svg_axes *a, double x, const char *color,
               double width, int dashed)
{
    if (!isfinite(x) || x < a->x0 || x > a->x1)
        return;
    double px = map_x(a, x);
    fprintf(f, "<line x1=\"%.2f\" y1=\"%.1f\" x2=\"%.2f\" y2=\"%.1f\" "
               "stroke=\"%s\" stroke-width=\"%.1f\"%s/>\n",
            px, a->py, px, a->py + a->ph, color, width,
            dashed ? " stroke-dasharray=\"4,3\"" : "");
}
