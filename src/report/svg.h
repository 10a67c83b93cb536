/*
 * svg.h — a small SVG line-plot writer for `ofm plot` and `ofm validate`.
 *
 * Owns nothing: every function writes to a FILE the caller opened. The
 * output uses only plain SVG 1.1 presentation attributes (no CSS, no
 * dominant-baseline, no web fonts): <svg width height viewBox>, <rect>,
 * <line>, <polyline>, <text font-family="sans-serif">, so Chromium and
 * rsvg-convert render it the same.
 *
 * Coordinates: figure pixels, origin top-left. An svg_axes maps a data
 * rectangle [x0,x1]x[y0,y1] onto a pixel rectangle (y grows upwards).
 */
#ifndef OFM_SVG_H
#define OFM_SVG_H

/* Tick labels, axis labels and legend text, in px: legible at print size
 * (>= 12 px on the 1050 px wide figure, which prints about 17 cm wide). */
#define SVG_TICK_PX 12

#include <stddef.h>
#include <stdio.h>

typedef struct svg_axes {
    double px, py, pw, ph;   /* plot area: left, top, width, height (px) */
    double x0, x1, y0, y1;   /* data limits */
} svg_axes;

/* Data extent accumulated over series; call svg_extent_init first. */
typedef struct svg_extent {
    double lo, hi;
} svg_extent;

void svg_begin(FILE *f, int width, int height);
void svg_end(FILE *f);

/* Text at (x, y) = baseline point. anchor: "start", "middle", "end".
 * rotate in degrees (0 = none); bold 0/1. Text is XML-escaped. */
/* s XML/HTML-escaped (& < > ") to f; control characters other than tab,
 * which XML 1.0 does not allow, are left out. */
void svg_escape(FILE *f, const char *s);

void svg_text(FILE *f, double x, double y, double size, const char *anchor,
              double rotate, int bold, const char *color, const char *text);

void svg_extent_init(svg_extent *e);
/* Widen e with n values v[0], v[stride], ... ignoring NaN/inf. */
void svg_extent_add(svg_extent *e, const double *v, size_t n, size_t stride);
/* Round [lo, hi] outwards to tick steps (at most ~maxticks ticks); an empty
 * or flat extent becomes a small range around its value (or [-1, 1]). */
void svg_extent_nice(svg_extent *e, int maxticks, double *step);

/* Frame, grid, tick labels, title above and optional axis labels. */
void svg_axes_draw(FILE *f, const svg_axes *a, double xstep, double ystep,
                   const char *title, const char *xlabel,
                   const char *ylabel);

/* A curve through (x[i*xstride], y[i*ystride]); x may be NULL for x = i.
 * NaN samples break the line into separate polylines. dashed 0/1. */
void svg_polyline(FILE *f, const svg_axes *a, const double *x, size_t xstride,
                  const double *y, size_t ystride, size_t n,
                  const char *color, double width, int dashed);

/* An <svg> element to sit inside an HTML page: no XML declaration, an id
 * (may be NULL), scaling to its container (width 100%) with the given
 * viewBox size, and a white background. Close with svg_end(). */
void svg_begin_inline(FILE *f, const char *id, int width, int height);

/* A filled band between lo[i*stride] and hi[i*stride] over x[i] (n points);
 * NaN samples split it into separate polygons. opacity 0..1. */
void svg_band(FILE *f, const svg_axes *a, const double *x, const double *lo,
              const double *hi, size_t stride, size_t n, const char *fill,
              double opacity);

/* A vertical line at data x over the whole plot height. */
void svg_vline(FILE *f, const svg_axes *a, double x, const char *color,
               double width, int dashed);

/* A short legend entry: a line sample and a label at (x, y). */
void svg_legend_item(FILE *f, double x, double y, const char *color,
                     int dashed, const char *label);

#endif
