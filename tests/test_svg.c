/*
 * test_svg.c — the SVG plot writer of the report module (src/report/svg.c):
 * axis rounding, NaN gaps, text escaping, coordinate mapping.
 */
#include "report/svg.c" /* reaches the static tick_label */

#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Everything written to f so far, as a malloc'd string. */
static char *contents(FILE *f)
{
    long n = ftell(f);
    char *buf = malloc((size_t)n + 1);
    rewind(f);
    size_t got = fread(buf, 1, (size_t)n, f);
    buf[got] = '\0';
    return buf;
}

static size_t count(const char *s, const char *what)
{
    size_t n = 0;
    for (const char *p = s; (p = strstr(p, what)) != NULL; p += strlen(what))
        n++;
    return n;
}

int main(void)
{
    /* extents: ignore NaN/inf, round outwards to 1/2/2.5/5 x 10^k steps */
    double v[] = {-13.2, NAN, 57.9, INFINITY, 3.0};
    svg_extent e;
    double step;
    svg_extent_init(&e);
    svg_extent_add(&e, v, 5, 1);
    CHECK_NEAR(e.lo, -13.2, 1e-12);
    CHECK_NEAR(e.hi, 57.9, 1e-12);
    svg_extent_nice(&e, 5, &step);
    CHECK_NEAR(step, 20.0, 1e-12);      /* 71.1 / 4 = 17.8 -> 20 */
    CHECK_NEAR(e.lo, -20.0, 1e-12);
    CHECK_NEAR(e.hi, 60.0, 1e-12);

    svg_extent_init(&e);
    double small[] = {0.012, 0.0131};
    svg_extent_add(&e, small, 2, 1);
    svg_extent_nice(&e, 5, &step);
    CHECK_NEAR(step, 0.0005, 1e-15);    /* 0.0011 / 4 = 0.000275 -> 0.0005 */
    CHECK(e.lo <= 0.012 && e.hi >= 0.0131 && e.hi - e.lo <= 0.0025 + 1e-12);

    svg_extent_init(&e);                /* nothing valid: a default range */
    svg_extent_add(&e, v + 1, 1, 1);
    svg_extent_nice(&e, 5, &step);
    CHECK(e.lo < e.hi && step > 0);

    svg_extent_init(&e);                /* flat: widened around the value */
    double flat[] = {7.0, 7.0, 7.0};
    svg_extent_add(&e, flat, 3, 1);
    svg_extent_nice(&e, 5, &step);
    CHECK(e.lo < 7.0 && e.hi > 7.0);

    /* strided access: every third value */
    double xyz[] = {1, 100, 100, 2, 100, 100, 3, -100, 100};
    svg_extent_init(&e);
    svg_extent_add(&e, xyz, 3, 3);
    CHECK_NEAR(e.lo, 1.0, 0);
    CHECK_NEAR(e.hi, 3.0, 0);

    /* polylines break at NaN; points map onto the plot area */
    FILE *f = tmpfile();
    if (!f)
        test_skip("tmpfile() failed");
    svg_axes a = {100, 50, 200, 100, 0, 10, 0, 1};
    double y[] = {0.0, 1.0, NAN, 0.5, 0.5, 0.5};
    svg_polyline(f, &a, NULL, 1, y, 1, 6, "#ff0000", 1.0, 1);
    char *s = contents(f);
    CHECK(count(s, "<polyline") == 2);
    CHECK(strstr(s, "points=\"100.00,150.00 120.00,50.00\"") != NULL);
    CHECK(strstr(s, "points=\"160.00,100.00 180.00,100.00 200.00,100.00\"") != NULL);
    CHECK(count(s, "stroke-dasharray") == 2);
    free(s);
    fclose(f);

    /* text is escaped, attributes only (no CSS) */
    f = tmpfile();
    svg_begin(f, 300, 200);
    svg_text(f, 10, 20, 12, "middle", -90, 1, NULL, "a<b & \"c\">\x01");
    svg_end(f);
    s = contents(f);
    CHECK(strstr(s, "a&lt;b &amp; &quot;c&quot;&gt;</text>") != NULL);
    CHECK(strstr(s, "width=\"300\" height=\"200\" viewBox=\"0 0 300 200\"") != NULL);
    CHECK(strstr(s, "transform=\"rotate(-90.0 10.0 20.0)\"") != NULL);
    CHECK(strstr(s, "font-family=\"sans-serif\"") != NULL);
    CHECK(strstr(s, "style") == NULL);
    CHECK(strstr(s, "\x01") == NULL);
    free(s);
    fclose(f);

    /* tick labels: no "-0", decimals follow the step */
    char buf[32];
    tick_label(buf, sizeof buf, -1e-17, 0.5);
    CHECK(strcmp(buf, "0.0") == 0);
    tick_label(buf, sizeof buf, 2.5, 0.5);
    CHECK(strcmp(buf, "2.5") == 0);
    tick_label(buf, sizeof buf, -40, 20);
    CHECK(strcmp(buf, "-40") == 0);
    return test_finish();
}
