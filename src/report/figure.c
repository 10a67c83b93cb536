/* figure.c — the OFM angle grid as SVG, optionally PNG (see figure.h). */
#include "report/figure.h"

#include "report/svg.h"
#include "ofm/error.h"
#include "ofm/gait.h"
#include "platform/platform.h"
#include "util/outfile.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const fig_plane_names[3] = {"sagittal", "coronal", "transverse"};

typedef struct row_info {
    const char *channel;
    const char *title;
    const char *panel;           /* panel titles' name (NULL: the channel) */
    int comp[3];                 /* Vicon component per plane */
    const char *label10[3];      /* v1.0 */
    const char *label11[3];      /* v1.1 (NULL = as v1.0) */
} row_info;

/* Terms: the paper's Table 7 (Figure 4 caption for tibia/lab); the sign of
 * each (+) was derived from the BodyBuilder angle definitions and per-side
 * sign flips, see docs/outputs.md. */
static const row_info rows[FIG_ALL_ROWS] = {
    {"TIBA", "Tibia/Lab (TIBA)", NULL, {0, 1, 2},
     {"Fwd tilt(+)/Back", "Lat tilt(+)/Med", "Int(+)/Ext rot"},
     {NULL, NULL, NULL}},
    {"FFTBA", "Forefoot/Tibia (FFTBA)", NULL, {0, 2, 1},
     {"Dorsi(+)/Plantar", "Sup(+)/Pro", "Add(+)/Abd"},
     {NULL, NULL, NULL}},
    {"HFTBA", "Hindfoot/Tibia (HFTBA)", NULL, {0, 2, 1},
     {"Dorsi(+)/Plantar", "Inv(+)/Eve", "Int(+)/Ext rot"},
     {NULL, NULL, NULL}},
    {"FFHFA", "Forefoot/Hindfoot (FFHFA)", NULL, {0, 2, 1},
     {"Dorsi(+)/Plantar", "Sup(+)/Pro", "Add(+)/Abd"},
     {NULL, NULL, NULL}},
    {"HXFFA", "Hallux/Forefoot (HXFFA)", NULL, {0, 2, 1},
     {"Dorsi(+)/Plantar", "Int(+)/Ext rot", "Add(+)/Abd"},
     {NULL, "N/A (always 0 in v1.1)", NULL}},
    /* Plug-in Gait's (labels as the report's rows; the foot progression's
     * x is the foot's pitch less 90 degrees, y its tilt) */
    {"PelvisAngles", "Pelvis (PelvisAngles)", "Pelvis", {0, 1, 2},
     {"Ant(+)/Post tilt", "Up(+)/Down obliquity", "Int(+)/Ext rotation"},
     {NULL, NULL, NULL}},
    {"HipAngles", "Hip (HipAngles)", "Hip", {0, 1, 2},
     {"Flex(+)/Ext", "Add(+)/Abd", "Int(+)/Ext rotation"}, {NULL, NULL, NULL}},
    {"KneeAngles", "Knee (KneeAngles)", "Knee", {0, 1, 2},
     {"Flex(+)/Ext", "Var(+)/Valg", "Int(+)/Ext rotation"}, {NULL, NULL, NULL}},
    {"AnkleAngles", "Ankle (AnkleAngles)", "Ankle", {0, 1, 2},
     {"Dorsi(+)/Plantar", "Inv(+)/Eve", "Int(+)/Ext foot rotation"},
     {NULL, NULL, NULL}},
    {"FootProgressAngles", "Foot progression", "Foot prog.", {0, 1, 2},
     {"Foot pitch - 90", "Foot tilt", "Int(+)/Ext"}, {NULL, NULL, NULL}},
};

const char *fig_row_channel(int r) { return rows[r].channel; }
const char *fig_row_title(int r) { return rows[r].title; }
int fig_component(int r, int col) { return rows[r].comp[col]; }

const char *fig_axis_label(int r, int col, ofm_version v)
{
    if (v == OFM_V1_1 && rows[r].label11[col])
        return rows[r].label11[col];
    return rows[r].label10[col];
}

/* ---- events ----------------------------------------------------------- */

size_t fig_foot_strikes(const ofm_c3d *c, int side, fig_cycles *out)
{
    out->nstrikes = 0;
    ofm_events ev;
    if (ofm_events_read(c, &ev, NULL)) {
        ofm_events_free(&ev);
        return 0;
    }
    ofm_event_context ctx = side == OFM_LEFT ? OFM_CONTEXT_LEFT : OFM_CONTEXT_RIGHT;
    for (size_t i = 0; i < ev.n && out->nstrikes <= FIG_MAX_CYCLES; i++) {
        if (ev.ev[i].context != ctx ||
            ofm_event_kind_of(&ev.ev[i]) != OFM_EVENT_FOOT_STRIKE)
            continue;
        long idx = ev.ev[i].frame - c->first_frame;   /* events are sorted */
        if (idx < 0 || (size_t)idx >= c->nframes)
            continue;
        out->strike[out->nstrikes++] = idx;
    }
    ofm_events_free(&ev);
    return out->nstrikes;
}

/* ---- drawing ---------------------------------------------------------- */

enum { PANEL_W = 250, PANEL_H = 130, GAP_X = 80, GAP_Y = 62, LEFT = 110,
       TOP = 92 };

static void panel_extent(const fig_spec *s, int r, int col, svg_extent *e)
{
    svg_extent_init(e);
    for (size_t k = 0; k < s->ncurves[r]; k++) {
        const fig_curve *cv = &s->curves[r][k];
        if (cv->xyz)
            svg_extent_add(e, cv->xyz + fig_component(r, col), cv->nframes,
                           3);
    }
}

/* Curve drawn either over frame numbers or as one line per gait cycle. */
static void draw_curve(FILE *f, const svg_axes *a, const fig_spec *s,
                       const fig_curve *cv, int comp)
{
    const double *y = cv->xyz + comp;
    if (!s->use_cycles) {
        double *x = malloc((cv->nframes ? cv->nframes : 1) * sizeof *x);
        if (!x)
            return;
        for (size_t i = 0; i < cv->nframes; i++)
            x[i] = (double)(cv->first_frame + (long)i);
        svg_polyline(f, a, x, 1, y, 3, cv->nframes, cv->color, 1.4,
                     cv->dashed);
        free(x);
        return;
    }
    const fig_cycles *cy = &s->cycles[cv->side];
    for (size_t k = 0; k + 1 < cy->nstrikes; k++) {
        /* strike indices refer to cycle_first_frame; shift to this curve */
        long b = cy->strike[k] + s->cycle_first_frame - cv->first_frame;
        long e = cy->strike[k + 1] + s->cycle_first_frame - cv->first_frame;
        if (b < 0 || e >= (long)cv->nframes || e <= b)
            continue;
        size_t n = (size_t)(e - b + 1);
        double *x = malloc(n * sizeof *x);
        if (!x)
            return;
        for (size_t i = 0; i < n; i++)
            x[i] = 100.0 * (double)i / (double)(n - 1);
        svg_polyline(f, a, x, 1, y + (size_t)b * 3, 3, n, cv->color, 1.4,
                     cv->dashed);
        free(x);
    }
}

/* The rows drawn, top to bottom, into order; returns how many: the OFM's,
 * and with s->pig Plug-in Gait's that have curves above them. */
static int drawn_rows(const fig_spec *s, int order[FIG_ALL_ROWS])
{
    int n = 0;
    for (int r = FIG_PIG_ROW0; s->pig && r < FIG_ALL_ROWS; r++)
        if (s->ncurves[r])
            order[n++] = r;
    for (int r = 0; r < FIG_ROWS; r++)
        order[n++] = r;
    return n;
}

void fig_write(FILE *f, const fig_spec *s)
{
    int order[FIG_ALL_ROWS];
    int nrows = drawn_rows(s, order);
    int width = LEFT + 3 * PANEL_W + 2 * GAP_X + 30;
    int height = TOP + nrows * PANEL_H + (nrows - 1) * GAP_Y + 60;
    svg_begin(f, width, height);
    svg_text(f, width / 2.0, 26, 16, "middle", 0, 1, NULL,
             s->title ? s->title : "OFM angles");
    double lx = LEFT;
    for (size_t i = 0; i < s->nlegend; i++) {
        svg_legend_item(f, lx, 52, s->legend_color[i], s->legend_dashed[i],
                        s->legend_label[i]);
        lx += 40 + 7.2 * (double)strlen(s->legend_label[i]);
    }

    double xs0 = 0, xs1 = 100, xstep = 20;
    if (!s->use_cycles) {
        svg_extent ex;
        svg_extent_init(&ex);
        for (int i = 0; i < nrows; i++)
            for (size_t k = 0, r = (size_t)order[i]; k < s->ncurves[r]; k++) {
                const fig_curve *cv = &s->curves[r][k];
                if (!cv->xyz || !cv->nframes)
                    continue;
                double a = (double)cv->first_frame;
                double b = (double)(cv->first_frame + (long)cv->nframes - 1);
                svg_extent_add(&ex, &a, 1, 1);
                svg_extent_add(&ex, &b, 1, 1);
            }
        /* x spans exactly the frames; ticks at round numbers inside */
        xs0 = ex.lo;
        xs1 = ex.hi;
        svg_extent_nice(&ex, 6, &xstep);
        if (!(xs1 > xs0)) {
            xs0 = ex.lo;
            xs1 = ex.hi;
        }
    }
    for (int i = 0; i < nrows; i++) {
        int r = order[i];
        double py = TOP + i * (PANEL_H + GAP_Y);
        svg_text(f, 22, py + PANEL_H / 2.0, 13, "middle", -90, 1, NULL,
                 rows[r].title);
        for (int col = 0; col < 3; col++) {
            svg_extent e;
            double ystep;
            panel_extent(s, r, col, &e);
            svg_extent_nice(&e, 5, &ystep);
            svg_axes a = {LEFT + col * (PANEL_W + GAP_X), py, PANEL_W,
                          PANEL_H, xs0, xs1, e.lo, e.hi};
            char title[160];
            snprintf(title, sizeof title, "%s %s%s%s",
                     rows[r].panel ? rows[r].panel : rows[r].channel,
                     fig_plane_names[col], s->panel_note[r][col][0] ? "  " : "",
                     s->panel_note[r][col]);
            int last = i == nrows - 1;
            svg_axes_draw(f, &a, xstep, ystep, title,
                          last ? (s->use_cycles ? "% gait cycle" : "frame")
                               : NULL,
                          fig_axis_label(r, col, s->version));
            for (size_t k = 0; k < s->ncurves[r]; k++) {
                const fig_curve *cv = &s->curves[r][k];
                if (cv->xyz)
                    draw_curve(f, &a, s, cv, fig_component(r, col));
            }
        }
    }
    svg_end(f);
}

/* ---- saving ----------------------------------------------------------- */

static int same_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a >= 'A' && *a <= 'Z' ? (char)(*a + 32) : *a;
        char y = *b >= 'A' && *b <= 'Z' ? (char)(*b + 32) : *b;
        if (x != y)
            return 0;
    }
    return *a == *b;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && same_nocase(s + n - m, suffix);
}

/* The figure as SVG into the open temporary o (not committed). */
static int write_svg_tmp(const fig_spec *s, outfile *o, char *msg, size_t msgsize)
{
    fig_write(o->f, s);
    int bad = ferror(o->f);
    bad |= fclose(o->f) != 0;
    o->f = NULL;
    if (bad) {
        snprintf(msg, msgsize, "%s: write failed", o->path);
        outfile_abort(o);
        return OFM_EIO;
    }
    return OFM_OK;
}

static int fail_err(const ofm_error *err, char *msg, size_t msgsize)
{
    snprintf(msg, msgsize, "%s", err->msg);
    return err->code;
}

int fig_save(const fig_spec *s, const char *path, char *msg, size_t msgsize)
{
    ofm_error err;
    ofm_error_clear(&err);
    int png = ends_with(path, ".png");
    if (!png && !ends_with(path, ".svg")) {
        snprintf(msg, msgsize, "%s: output must end in .svg or .png", path);
        return OFM_EUSAGE;
    }
    char rsvg[4096];
    if (png && !plat_find_program("rsvg-convert", rsvg, sizeof rsvg)) {
        snprintf(msg, msgsize,
                 "%s: PNG output needs rsvg-convert on PATH (package "
                 "librsvg2-bin); write .svg instead",
                 path);
        return OFM_EUSAGE;
    }
    /* SVG: written to an exclusive temporary beside path, renamed over it */
    outfile svg, out;
    if (outfile_open(&svg, path, &err) != OFM_OK)
        return fail_err(&err, msg, msgsize);
    int rc = write_svg_tmp(s, &svg, msg, msgsize);
    if (rc != OFM_OK)
        return rc;
    if (!png) {
        if (outfile_commit(&svg, &err) != OFM_OK)
            return fail_err(&err, msg, msgsize);
        return OFM_OK;
    }
    /* PNG: rsvg-convert writes a second exclusive temporary we created */
    if (outfile_open(&out, path, &err) != OFM_OK) {
        outfile_abort(&svg);
        return fail_err(&err, msg, msgsize);
    }
    fclose(out.f);
    out.f = NULL;
    const char *argv[] = {"rsvg-convert", "-f", "png", "-o", out.tmp, svg.tmp, NULL};
    int status = -1;
    int ran = plat_run(rsvg, argv, NULL, &status);
    int e = errno;
    outfile_abort(&svg);
    if (ran != 0 || status != 0) {
        outfile_abort(&out);
        if (ran != 0)
            snprintf(msg, msgsize, "%s: cannot run %s: %s", path, rsvg, strerror(e));
        else
            snprintf(msg, msgsize, "%s: rsvg-convert failed (status %d)", path, status);
        return OFM_EIO;
    }
    if (outfile_commit(&out, &err) != OFM_OK)
        return fail_err(&err, msg, msgsize);
    return OFM_OK;
}
