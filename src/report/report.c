/* report.c — the clinical foot report as one HTML page (see ofm/report.h). */
#include "ofm/report.h"
#include "util/detmath.h"

#include "util/outfile.h"
#include "report/figure.h"
#include "report/svg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifndef OFM_VERSION_STRING
#define OFM_VERSION_STRING "unknown"
#endif

static const char *const side_color[2] = {"#d62728", "#2ca02c"};
static const char *const side_label[2] = {"Left", "Right"};

/* Report rows in order, as figure rows (figure.c's labels and planes). */
static const char *const report_rows[5] = {"TIBA", "HFTBA", "FFTBA", "FFHFA",
                                           "HXFFA"};

static const char *const panel_ids[16] = {
    "panel-TIBA-sagittal",   "panel-TIBA-coronal",   "panel-TIBA-transverse",
    "panel-HFTBA-sagittal",  "panel-HFTBA-coronal",  "panel-HFTBA-transverse",
    "panel-FFTBA-sagittal",  "panel-FFTBA-coronal",  "panel-FFTBA-transverse",
    "panel-FFHFA-sagittal",  "panel-FFHFA-coronal",  "panel-FFHFA-transverse",
    "panel-HXFFA-sagittal",  "panel-HXFFA-coronal",  "panel-HXFFA-transverse",
    "panel-ArchHeightIndex"};

/* Plug-in Gait's rows, above the foot's when the trials carry them:
 * channel, title and the anatomical labels of X, Y, Z (sagittal, coronal,
 * transverse), positive first, by the sign table of docs/model-pig.md
 * (Vicon's). Foot progression shows its transverse angle only (its x is
 * the foot's pitch less 90 degrees, y its tilt; both are in the CSV). */
enum { PIG_ROWS = 5 };
static const struct {
    const char *channel, *title, *label[3];
} pig_rows[PIG_ROWS] = {
    {"PelvisAngles", "Pelvis", {"Ant(+)/Post tilt", "Up(+)/Down obliquity",
                                "Int(+)/Ext rotation"}},
    {"HipAngles", "Hip", {"Flex(+)/Ext", "Add(+)/Abd", "Int(+)/Ext rotation"}},
    {"KneeAngles", "Knee", {"Flex(+)/Ext", "Var(+)/Valg", "Int(+)/Ext rotation"}},
    {"AnkleAngles", "Ankle", {"Dorsi(+)/Plantar", "Inv(+)/Eve",
                              "Int(+)/Ext foot rotation"}},
    {"FootProgressAngles", "Foot progression", {NULL, NULL, "Int(+)/Ext"}},
};

/* Plug-in Gait's kinetic rows, under its angles when the trials carry
 * them: moments (N.mm/kg as Vicon's files store them; X sagittal, Y
 * coronal, Z transverse; a positive X is an internal extensor moment at the
 * hip and knee and a plantarflexor one at the ankle, docs/kinetics.md) of
 * the hip, knee and ankle, then their powers (W/kg, in Z; positive =
 * generation). */
enum { KIN_ROWS = 3 };
static const struct {
    const char *moment, *power, *title;
} kin_rows[KIN_ROWS] = {
    {"HipMoment", "HipPower", "Hip"},
    {"KneeMoment", "KneePower", "Knee"},
    {"AnkleMoment", "AnklePower", "Ankle"},
};
static const char *const kin_moment_label[3] = {
    "N.mm/kg", "N.mm/kg (Y)", "N.mm/kg (Z)"};

/* The ground reaction row after the powers: L/RNormalisedGRF (% body
 * weight in Vicon's progression frame: X forward, Y medial, Z up as Nexus
 * 2.3 and later write it; older Plug-in Gait mirrors X and Y on a walk
 * along lab Y, docs/kinetics.md section 1), 0 in swing (ofm/cycles.h). */
static const char *const grf_label[3] = {
    "Ant(+)/Post %BW", "Med(+)/Lat %BW", "Up(+) %BW"};

/* Whether any trial has a Plug-in Gait kinetic channel. */
static int have_kin(const ofm_cycles *s)
{
    long g = ofm_cycle_channel_index("NormalisedGRF");
    if (g >= 0 && ofm_cycles_has_channel(s, (size_t)g))
        return 1;
    for (int r = 0; r < KIN_ROWS; r++) {
        long m = ofm_cycle_channel_index(kin_rows[r].moment);
        long p = ofm_cycle_channel_index(kin_rows[r].power);
        if ((m >= 0 && ofm_cycles_has_channel(s, (size_t)m)) ||
            (p >= 0 && ofm_cycles_has_channel(s, (size_t)p)))
            return 1;
    }
    return 0;
}

/* Whether any trial has an OFM channel. */
static int have_ofm(const ofm_cycles *s)
{
    for (size_t ch = 0; ch < OFM_CYCLE_OFM_CHANNELS; ch++)
        if (ofm_cycles_has_channel(s, ch))
            return 1;
    return 0;
}

/* Whether any trial has a Plug-in Gait angle channel of a side. */
static int have_pig(const ofm_cycles *s)
{
    for (int r = 0; r < PIG_ROWS; r++) {
        long ch = ofm_cycle_channel_index(pig_rows[r].channel);
        if (ch >= 0 && ofm_cycles_has_channel(s, (size_t)ch))
            return 1;
    }
    return 0;
}

/* A report of Plug-in Gait alone: no trial has an OFM channel, some have
 * PiG's. It names no OFM version and has no foot rows or OFM discrete
 * values. */
static int pig_alone(const ofm_cycles *s)
{
    return !have_ofm(s) && (have_pig(s) || have_kin(s));
}

size_t ofm_report_panel_ids(const char **ids, size_t max)
{
    size_t n = sizeof panel_ids / sizeof panel_ids[0];
    for (size_t i = 0; i < n && i < max; i++)
        ids[i] = panel_ids[i];
    return n;
}

static int fig_row_of(const char *channel)
{
    for (int r = 0; r < FIG_ROWS; r++)
        if (strcmp(fig_row_channel(r), channel) == 0)
            return r;
    return -1;
}

/* ---- HTML text ------------------------------------------------------------ */

static void put_html(FILE *f, const char *s)
{
    if (s)
        svg_escape(f, s);
}

static void put_mean_sd(FILE *f, double m, double sd, int decimals)
{
    if (!isfinite(m)) {
        fputs("&ndash;", f);
        return;
    }
    if (fabs(m) < 0.5 * dm_pow10(-decimals))
        m = 0.0;
    fprintf(f, "%.*f", decimals, m);
    if (isfinite(sd))
        fprintf(f, " &plusmn; %.*f", decimals, sd);
}

static const char *version_text(ofm_version v)
{
    return v == OFM_V1_1 ? "1.1" : "1.0";
}

static const char css[] =
    "body{font-family:'DejaVu Sans',Arial,Helvetica,sans-serif;"
    "color:#111;margin:16px auto;max-width:1160px;font-size:13px}"
    "h1{font-size:22px;margin:0 0 6px}"
    "h2{font-size:16px;margin:0 0 8px;border-bottom:2px solid #333;"
    "padding-bottom:2px}"
    "section{margin-bottom:28px}"
    "table{border-collapse:collapse;margin:4px 0 12px}"
    "th,td{border:1px solid #bbb;padding:2px 6px;text-align:right;"
    "white-space:nowrap}"
    "th{background:#eee}td.l,th.l{text-align:left}"
    "dl.meta{display:grid;grid-template-columns:max-content auto;"
    "gap:2px 14px;margin:6px 0}dl.meta dt{font-weight:bold}"
    "dl.meta dd{margin:0}"
    ".warn{background:#fff3cd;border:1px solid #e0b000;padding:4px 8px;"
    "margin:6px 0;font-weight:bold}"
    ".legend span{display:inline-block;margin-right:18px}"
    ".sw{display:inline-block;width:26px;height:10px;margin-right:6px;"
    "vertical-align:middle}"
    ".grid{display:grid;grid-template-columns:repeat(3,1fr);gap:4px 10px}"
    ".grid svg{display:block}"
    ".left{color:#d62728;font-weight:bold}.right{color:#2ca02c;"
    "font-weight:bold}"
    ".small{font-size:11px;color:#444}"
    "@page{size:A4 portrait;margin:9mm}"
    "@media print{body{margin:0;max-width:none;font-size:9pt}"
    "section{break-after:page;page-break-after:always;margin:0}"
    "section:last-child{break-after:auto;page-break-after:auto}"
    "h1{font-size:15pt}h2{font-size:12pt}"
    ".grid{gap:0 4mm}.grid svg{height:39mm}"
    "th,td{padding:1px 4px;font-size:7.5pt}"
    ".warn{-webkit-print-color-adjust:exact;print-color-adjust:exact}"
    ".sw{-webkit-print-color-adjust:exact;print-color-adjust:exact}}";

/* ---- one panel ------------------------------------------------------------ */

enum { PW = 330, PH = 215, PL = 58, PT = 22, PAW = 258, PAH = 148 };

/* Mean foot off % of a side over its cycles; NaN when none. */
static double mean_foot_off(const ofm_cycles *s, int side)
{
    return s->st_n[side][2] ? s->st_mean[side][2] : NAN;
}

/* Component of ArchHeightIndex that holds the value (Z as written by us
 * and Vicon; X in older files): the one with more finite non-zero means. */
static int arch_component(const ofm_cycles *s, size_t ch)
{
    size_t best = 0;
    int comp = 2;
    for (int k = 2; k >= 0; k--) {
        size_t n = 0;
        for (int side = 0; side < 2; side++)
            for (size_t p = 0; p < s->npoints; p++) {
                double v = s->mean[side][(ch * 3 + (size_t)k) * s->npoints + p];
                n += isfinite(v) && v != 0.0;
            }
        if (n > best) {
            best = n;
            comp = k;
        }
    }
    return comp;
}

/* A curve of more points than DRAW_MAX is drawn through DRAW_MAX of them,
 * evenly spaced, the first and the last kept: the plot is PAW (258) px
 * wide, so more vertices add bytes, not detail, and the report's size does
 * not grow with --points (the tables use every point). */
enum { DRAW_MAX = 201 };

static size_t draw_count(size_t np)
{
    return np < DRAW_MAX ? np : DRAW_MAX;
}

/* Index into np points of drawn point k of nd. */
static size_t draw_index(size_t k, size_t np, size_t nd)
{
    return nd == np ? k : (k * (np - 1) + (nd - 1) / 2) / (nd - 1);
}

/* x (% of the cycle), a - b and a + b (b NULL: a itself in lo) at the nd
 * drawn points of np. */
static void draw_series(const double *a, const double *b, size_t np, double *x, double *lo,
                        double *hi)
{
    size_t nd = draw_count(np);
    for (size_t k = 0; k < nd; k++) {
        size_t p = draw_index(k, np, nd);
        x[k] = 100.0 * (double)p / (double)(np - 1);
        lo[k] = b ? a[p] - b[p] : a[p];
        if (hi)
            hi[k] = b ? a[p] + b[p] : a[p];
    }
}

static void panel(FILE *f, const ofm_cycles *s, const ofm_report_opts *o,
                  const char *id, const char *channel, int comp,
                  const char *title, const char *ylabel)
{
    long ch = ofm_cycle_channel_index(channel);
    size_t np = s->npoints;
    double x[DRAW_MAX], lo[DRAW_MAX], hi[DRAW_MAX], m[DRAW_MAX];
    const ofm_band_curve *bc[2] = {NULL, NULL};
    svg_extent e;
    svg_extent_init(&e);
    int have = ch >= 0 && ofm_cycles_has_channel(s, (size_t)ch);
    for (int side = 0; have && side < 2; side++) {
        if (!s->nmean[side][ch])
            continue;
        const double *mp = s->mean[side] + ((size_t)ch * 3 + (size_t)comp) * np;
        const double *sd = s->sd[side] + ((size_t)ch * 3 + (size_t)comp) * np;
        for (size_t p = 0; p < np; p++) {
            double a = mp[p] - sd[p], b = mp[p] + sd[p];
            svg_extent_add(&e, &a, 1, 1);
            svg_extent_add(&e, &b, 1, 1);
        }
    }
    for (int side = 0; o->band && side < 2; side++) {
        bc[side] = ofm_band_find(o->band, side, channel, comp);
        if (side == 1 && bc[1] == bc[0])
            bc[1] = NULL;     /* a pooled band: draw it once */
        for (size_t p = 0; bc[side] && p < bc[side]->npoints; p++) {
            double a = bc[side]->mean[p] - bc[side]->sd[p];
            double b = bc[side]->mean[p] + bc[side]->sd[p];
            svg_extent_add(&e, &a, 1, 1);
            svg_extent_add(&e, &b, 1, 1);
        }
    }
    /* a flat curve is drawn flat: at least min_span of y (10 degrees, 4 %
     * for the arch index), so noise in the last digits is not blown up */
    double min_span = strcmp(channel, "ArchHeightIndex") == 0 ? 4.0
                      : strstr(channel, "Moment")                ? 100.0
                      : strstr(channel, "Power")                 ? 0.5
                                                                 : 10.0;
    if (e.lo <= e.hi && e.hi - e.lo < min_span) {
        double mid = 0.5 * (e.lo + e.hi);
        e.lo = mid - 0.5 * min_span;
        e.hi = mid + 0.5 * min_span;
    }
    double ystep;
    svg_extent_nice(&e, 5, &ystep);
    svg_axes a = {PL, PT, PAW, PAH, 0.0, 100.0, e.lo, e.hi};
    svg_begin_inline(f, id, PW, PH);
    /* band behind everything */
    for (int side = 0; side < 2; side++) {
        const ofm_band_curve *c = bc[side];
        if (!c)
            continue;
        size_t nd = draw_count(c->npoints);
        draw_series(c->mean, c->sd, c->npoints, x, lo, hi);
        svg_band(f, &a, x, lo, hi, 1, nd, "#9a9a9a", 0.45);
        /* the band's mean, so a narrow band (few or alike controls) still
         * shows where normal lies */
        draw_series(c->mean, NULL, c->npoints, x, m, NULL);
        svg_polyline(f, &a, x, 1, m, 1, nd, "#808080", 1.0, 1);
    }
    svg_axes_draw(f, &a, 20.0, ystep, title, "% gait cycle", ylabel);
    size_t nd = draw_count(np);
    for (int side = 0; have && side < 2; side++) {
        if (!s->nmean[side][ch])
            continue;
        const double *mp = s->mean[side] + ((size_t)ch * 3 + (size_t)comp) * np;
        const double *sd = s->sd[side] + ((size_t)ch * 3 + (size_t)comp) * np;
        draw_series(mp, sd, np, x, lo, hi);
        svg_band(f, &a, x, lo, hi, 1, nd, side_color[side], 0.16);
    }
    for (int side = 0; have && side < 2; side++) {
        if (!s->nmean[side][ch])
            continue;
        svg_vline(f, &a, mean_foot_off(s, side), side_color[side], 1.2, 1);
        const double *mp = s->mean[side] + ((size_t)ch * 3 + (size_t)comp) * np;
        draw_series(mp, NULL, np, x, m, NULL);
        svg_polyline(f, &a, x, 1, m, 1, nd, side_color[side], 2.0, 0);
    }
    /* the right curve hides the left one where they coincide: say so */
    if (have && s->nmean[0][ch] && s->nmean[1][ch]) {
        const double *l = s->mean[0] + ((size_t)ch * 3 + (size_t)comp) * np;
        const double *r = s->mean[1] + ((size_t)ch * 3 + (size_t)comp) * np;
        double d = 0;
        for (size_t p = 0; p < np; p++)
            if (isfinite(l[p]) && isfinite(r[p]))
                d = fmax(d, fabs(l[p] - r[p]));
        if (d < 0.005 * (e.hi - e.lo))
            svg_text(f, PL + 6, PT + 14, 10, "start", 0, 0, "#555555",
                     "Left and Right coincide");
    }
    if (!have || (!s->nmean[0][ch] && !s->nmean[1][ch]))
        svg_text(f, PL + PAW / 2.0, PT + PAH / 2.0, 12, "middle", 0, 0,
                 "#777777", have ? "no complete cycle" : "not in these trials");
    svg_end(f);
}

/* ---- sections ------------------------------------------------------------- */

static void section_header(FILE *f, const ofm_cycles *s,
                           const ofm_report_opts *o)
{
    fputs("<section id=\"header\">\n<h1>", f);
    put_html(f, o->title && *o->title ? o->title : "Oxford Foot Model report");
    fputs("</h1>\n<dl class=\"meta\">\n<dt>Patient</dt><dd>", f);
    int any = 0;
    for (size_t t = 0; t < s->ntrials; t++) {
        int dup = 0;
        for (size_t u = 0; u < t; u++)
            dup |= strcmp(s->trials[t].subject, s->trials[u].subject) == 0;
        if (dup || !s->trials[t].subject[0])
            continue;
        fputs(any ? ", " : "", f);
        put_html(f, s->trials[t].subject);
        any = 1;
    }
    if (!any)
        fputs("not recorded in the files (SUBJECTS:NAMES)", f);
    fputs("</dd>\n", f);
    if (o->session && *o->session) {
        fputs("<dt>Session</dt><dd>", f);
        put_html(f, o->session);
        fputs("</dd>\n", f);
    }
    if (!pig_alone(s))
        fprintf(f, "<dt>Model</dt><dd>Oxford Foot Model v%s%s (openofm %s)</dd>\n",
                version_text(s->version),
                have_pig(s) ? " and Plug-in Gait lower body" : "", OFM_VERSION_STRING);
    else
        fprintf(f, "<dt>Model</dt><dd>Plug-in Gait lower body (openofm %s)</dd>\n",
                OFM_VERSION_STRING);
    size_t nc[2] = {0, 0};
    for (size_t i = 0; i < s->ncycles; i++)
        nc[s->cycles[i].side]++;
    fprintf(f, "<dt>Gait cycles</dt><dd><span class=\"left\">Left %zu</span>"
               ", <span class=\"right\">Right %zu</span> from %zu trial%s"
               "</dd>\n", nc[0], nc[1], s->ntrials, s->ntrials == 1 ? "" : "s");
    fputs("<dt>Normative band</dt><dd>", f);
    if (o->band) {
        put_html(f, o->band->source);
        fprintf(f, " &mdash; model %s%s", o->band->version ? "v" : "",
                o->band->version ? version_text(o->band->version)
                                 : "version not recorded");
        if (o->band->nsubjects || o->band->ncycles)
            fprintf(f, ", %zu subject%s, %zu cycles", o->band->nsubjects, o->band->nsubjects == 1 ? "" : "s",
                    o->band->ncycles);
    } else {
        fputs("none", f);
    }
    fputs("</dd>\n</dl>\n", f);
    if (o->band_note && *o->band_note) {
        fputs("<p class=\"warn\">Warning: ", f);
        put_html(f, o->band_note);
        fputs(". It is drawn only because --allow-version-mismatch was "
              "given.</p>\n", f);
    }
    fputs("<table>\n<tr><th class=\"l\">Trial</th><th class=\"l\">Subject"
          "</th><th>Frames</th><th>First frame</th><th>Rate (Hz)</th>"
          "<th>Left cycles</th><th>Right cycles</th></tr>\n", f);
    for (size_t t = 0; t < s->ntrials; t++) {
        const ofm_cycle_trial *tr = &s->trials[t];
        size_t n[2] = {0, 0};
        for (size_t i = 0; i < s->ncycles; i++)
            if (s->cycles[i].trial == t)
                n[s->cycles[i].side]++;
        fputs("<tr><td class=\"l\">", f);
        put_html(f, tr->name);
        fputs("</td><td class=\"l\">", f);
        put_html(f, tr->subject[0] ? tr->subject : "-");
        fprintf(f, "</td><td>%zu</td><td>%ld</td><td>%g</td><td>%zu</td>"
                   "<td>%zu</td></tr>\n", tr->nframes, tr->first_frame,
                tr->rate, n[0], n[1]);
    }
    fputs("</table>\n", f);
    if (s->ncycles == 0)
        fputs("<p class=\"warn\">No gait cycle: the trials have no two foot "
              "strikes of a side (ofm events detects them).</p>\n", f);
    fputs("</section>\n", f);
}

static void legend(FILE *f, const ofm_cycles *s, const ofm_report_opts *o)
{
    fputs("<p class=\"legend\">", f);
    for (int side = 0; side < 2; side++)
        fprintf(f, "<span><span class=\"sw\" style=\"background:%s\"></span>"
                   "%s mean &plusmn; 1 SD (shaded), foot off dashed "
                   "(%s%.0f %%)</span>", side_color[side], side_label[side],
                s->st_n[side][2] ? "" : "none ",
                s->st_n[side][2] ? s->st_mean[side][2] : 0.0);
    if (o->band)
        fputs("<span><span class=\"sw\" style=\"background:#c4c4c4\"></span>"
              "normative band, mean &plusmn; 1 SD</span>", f);
    fputs("</p>\n", f);
}

static void section_kinematics(FILE *f, const ofm_cycles *s,
                               const ofm_report_opts *o)
{
    fputs("<section id=\"kinematics\">\n<h2>Kinematics (degrees; % gait "
          "cycle from foot strike)</h2>\n", f);
    legend(f, s, o);
    if (o->band_note && *o->band_note) {
        fputs("<p class=\"warn\">Band of another model version: ", f);
        put_html(f, o->band_note);
        fputs("</p>\n", f);
    }
    if (have_pig(s)) {
        fputs("<h3>Plug-in Gait lower body</h3>\n<div class=\"grid\">\n", f);
        for (int r = 0; r < PIG_ROWS; r++)
            for (int col = 0; col < 3; col++) {
                if (!pig_rows[r].label[col])
                    continue;
                char id[96], title[128];
                snprintf(id, sizeof id, "panel-%s-%s", pig_rows[r].channel,
                         fig_plane_names[col]);
                snprintf(title, sizeof title, "%s %s", pig_rows[r].title,
                         fig_plane_names[col]);
                panel(f, s, o, id, pig_rows[r].channel, col, title,
                      pig_rows[r].label[col]);
            }
        fputs("</div>\n<p class=\"small\">Plug-in Gait: X, Y, Z = sagittal, "
              "coronal, transverse; foot progression: its transverse angle "
              "(docs/model-pig.md).</p>\n", f);
    }
    if (have_kin(s)) {
        fputs("<h3>Plug-in Gait kinetics</h3>\n<div class=\"grid\">\n", f);
        for (int r = 0; r < KIN_ROWS; r++)
            for (int col = 0; col < 3; col++) {
                char id[96], title[128];
                snprintf(id, sizeof id, "panel-%s-%s", kin_rows[r].moment,
                         fig_plane_names[col]);
                snprintf(title, sizeof title, "%s moment %s", kin_rows[r].title,
                         fig_plane_names[col]);
                panel(f, s, o, id, kin_rows[r].moment, col, title,
                      col == 0 ? (r == 2 ? "Plantar(+)/Dorsi N.mm/kg"
                                         : "Ext(+)/Flex N.mm/kg")
                               : kin_moment_label[col]);
            }
        for (int r = 0; r < KIN_ROWS; r++) {
            char id[96], title[128];
            snprintf(id, sizeof id, "panel-%s", kin_rows[r].power);
            snprintf(title, sizeof title, "%s power", kin_rows[r].title);
            panel(f, s, o, id, kin_rows[r].power, 2, title,
                  "Gen(+)/Abs W/kg");
        }
        long g = ofm_cycle_channel_index("NormalisedGRF");
        if (g >= 0 && ofm_cycles_has_channel(s, (size_t)g))
            for (int col = 0; col < 3; col++) {
                static const char *const comp[3] = {
                    "anterior-posterior", "medial-lateral", "vertical"};
                char id[96], title[128];
                snprintf(id, sizeof id, "panel-NormalisedGRF-%c", 'X' + col);
                snprintf(title, sizeof title, "Ground reaction %s", comp[col]);
                panel(f, s, o, id, "NormalisedGRF", col, title, grf_label[col]);
            }
        fputs("</div>\n<p class=\"small\">Plug-in Gait kinetics: internal "
              "joint moments per kg of body mass in the distal segment's "
              "axes, X = sagittal (positive: hip and knee extensor, ankle "
              "plantarflexor), Y, Z as Vicon's files; power = moment &middot; "
              "joint angular velocity, positive when generated "
              "(docs/kinetics.md). Ground reaction: Vicon's NormalisedGRF, "
              "% body weight in the progression frame, 0 in swing (files of "
              "Nexus 2.2 and older mirror X and Y on a walk along lab Y). "
              "Kinetics "
              "are invalid in a stance without a "
              "force plate: such cycles are left out of these means; a "
              "cycle from a strike on a plate counts without its first and "
              "last frames (before the plate's load, the next contact off "
              "the plates).</p>\n",
              f);
    }
    if (pig_alone(s)) {
        fputs("</section>\n", f); /* no foot rows */
        return;
    }
    if (have_pig(s) || have_kin(s))
        fputs("<h3>Foot (Oxford Foot Model)</h3>\n", f);
    fputs("<div class=\"grid\">\n", f);
    size_t id = 0;
    for (int r = 0; r < 5; r++) {
        int fr = fig_row_of(report_rows[r]);
        for (int col = 0; col < 3; col++, id++) {
            char title[128];
            snprintf(title, sizeof title, "%s %s", fig_row_title(fr),
                     fig_plane_names[col]);
            panel(f, s, o, panel_ids[id], report_rows[r],
                  fig_component(fr, col), title,
                  fig_axis_label(fr, col, s->version));
        }
    }
    long ach = ofm_cycle_channel_index("ArchHeightIndex");
    panel(f, s, o, panel_ids[15], "ArchHeightIndex",
          arch_component(s, (size_t)ach), "Arch height index",
          "% of foot length (+ higher)");
    fputs("</div>\n<p class=\"small\">Component shown per plane: TIBA X, Y, Z "
          "= sagittal, coronal, transverse; foot angles X, Z, Y = sagittal, "
          "coronal, transverse (docs/outputs.md). (+) marks the positive "
          "direction.</p>\n</section>\n", f);
}

/* A standard discrete value of a Plug-in Gait report: a cycle's discrete
 * measure of one component of a channel. */
typedef struct {
    const char *what, *channel;
    int comp, disc;
} clinical_value;

/* A table of standard discrete values, each averaged over the cycles in
 * the channel's mean; rows whose channel no trial has are left out. Closes
 * the table before it and leaves its own open. */
static void clinical_table(FILE *f, const ofm_cycles *s, const char *heading,
                           const char *id, const clinical_value *v, size_t n)
{
    fprintf(f, "</table>\n<h2>%s</h2>\n<table id=\"%s\">\n<tr><th "
               "class=\"l\">Value</th><th class=\"l\">Channel</th><th "
               "class=\"left\">Left</th><th class=\"right\">Right</th></tr>\n",
            heading, id);
    for (size_t k = 0; k < n; k++) {
        long ch = ofm_cycle_channel_index(v[k].channel);
        if (ch < 0 || !ofm_cycles_has_channel(s, (size_t)ch))
            continue;
        fprintf(f, "<tr><td class=\"l\">%s</td><td class=\"l\">%s %c</td>",
                v[k].what, v[k].channel, 'X' + v[k].comp);
        for (int side = 0; side < 2; side++) {
            size_t j = ((size_t)ch * 3 + (size_t)v[k].comp) * OFM_DISC_N +
                       (size_t)v[k].disc;
            fputs("<td>", f);
            put_mean_sd(f, s->disc_mean[side][j],
                        s->nmean[side][ch] > 1 ? s->disc_sd[side][j] : NAN, 1);
            fprintf(f, " (n=%zu)</td>", s->nmean[side][ch]);
        }
        fputs("</tr>\n", f);
    }
}

/* The standard discrete values of a Plug-in Gait report (sagittal: X). */
static void pig_clinical(FILE *f, const ofm_cycles *s)
{
    static const clinical_value v[] = {
        {"Pelvic tilt at foot strike", "PelvisAngles", 0, OFM_DISC_AT_STRIKE},
        {"Hip flexion at foot strike", "HipAngles", 0, OFM_DISC_AT_STRIKE},
        {"Peak hip extension in stance (min flexion)", "HipAngles", 0,
         OFM_DISC_STANCE_MIN},
        {"Peak hip flexion in swing", "HipAngles", 0, OFM_DISC_SWING_MAX},
        {"Knee flexion at foot strike", "KneeAngles", 0, OFM_DISC_AT_STRIKE},
        {"Minimum knee flexion in stance", "KneeAngles", 0, OFM_DISC_STANCE_MIN},
        {"Peak knee flexion in swing", "KneeAngles", 0, OFM_DISC_SWING_MAX},
        {"Knee flexion range in swing", "KneeAngles", 0, OFM_DISC_SWING_RANGE},
        {"Peak ankle dorsiflexion in stance", "AnkleAngles", 0,
         OFM_DISC_STANCE_MAX},
        {"Ankle dorsiflexion at foot off", "AnkleAngles", 0,
         OFM_DISC_AT_OFF},
        {"Peak ankle dorsiflexion in swing", "AnkleAngles", 0,
         OFM_DISC_SWING_MAX},
    };
    clinical_table(f, s, "Plug-in Gait discrete values (degrees; mean "
                         "&plusmn; SD over the cycles in each channel's mean)",
                   "pig-discrete", v, sizeof v / sizeof v[0]);
}

/* The stance-phase kinetic values of a Plug-in Gait report: the peaks of
 * the sagittal moments (X) and of the powers (Z) between foot strike and
 * foot off. The ankle's power peak is its push-off in terminal stance. */
static void kin_clinical(FILE *f, const ofm_cycles *s)
{
    static const clinical_value v[] = {
        {"Peak hip extensor moment in stance", "HipMoment", 0,
         OFM_DISC_STANCE_MAX},
        {"Peak hip flexor moment in stance", "HipMoment", 0,
         OFM_DISC_STANCE_MIN},
        {"Peak knee extensor moment in stance", "KneeMoment", 0,
         OFM_DISC_STANCE_MAX},
        {"Peak ankle plantarflexor moment in stance", "AnkleMoment", 0,
         OFM_DISC_STANCE_MAX},
        {"Peak hip power generation in stance", "HipPower", 2,
         OFM_DISC_STANCE_MAX},
        {"Peak knee power absorption in stance", "KneePower", 2,
         OFM_DISC_STANCE_MIN},
        {"Peak ankle power absorption in stance", "AnklePower", 2,
         OFM_DISC_STANCE_MIN},
        {"Peak ankle power generation in stance (terminal stance push-off)",
         "AnklePower", 2, OFM_DISC_STANCE_MAX},
    };
    clinical_table(f, s, "Plug-in Gait kinetic discrete values (moments "
                         "N.mm/kg, powers W/kg; mean &plusmn; SD over the "
                         "cycles in each channel's mean)",
                   "kinetic-discrete", v, sizeof v / sizeof v[0]);
}

static void section_discrete(FILE *f, const ofm_cycles *s)
{
    fputs("<section id=\"discrete\">\n<h2>Spatio-temporal values</h2>\n"
          "<table>\n<tr><th class=\"l\"></th><th class=\"left\">Left</th>"
          "<th class=\"right\">Right</th></tr>\n", f);
    static const char *const st_names[3] = {"Stride time (s)",
                                            "Cadence (steps/min)",
                                            "Stance (% of cycle)"};
    static const int st_dec[3] = {3, 1, 1};
    for (int k = 0; k < 3; k++) {
        fprintf(f, "<tr><td class=\"l\">%s</td>", st_names[k]);
        for (int side = 0; side < 2; side++) {
            fputs("<td>", f);
            /* one cycle has no SD to show */
            put_mean_sd(f, s->st_mean[side][k],
                        s->st_n[side][k] > 1 ? s->st_sd[side][k] : NAN,
                        st_dec[k]);
            fprintf(f, " (n=%zu)</td>", s->st_n[side][k]);
        }
        fputs("</tr>\n", f);
    }
    if (have_pig(s))
        pig_clinical(f, s);
    if (have_kin(s))
        kin_clinical(f, s);
    if (pig_alone(s)) {
        fputs("</table>\n</section>\n", f); /* no OFM discrete values */
        return;
    }
    fputs("</table>\n<h2>Discrete values (degrees; mean &plusmn; SD over the "
          "cycles in each channel's mean)</h2>\n<table>\n<tr><th class=\"l\">"
          "Channel</th><th class=\"l\">Plane</th><th class=\"l\">Side</th>"
          "<th>n</th><th>at foot strike</th><th>at foot off</th><th>stance "
          "min</th><th>stance max</th><th>stance range</th><th>swing min</th>"
          "<th>swing max</th><th>swing range</th></tr>\n", f);
    for (int r = 0; r < 6; r++) {
        const char *chname = r < 5 ? report_rows[r] : "ArchHeightIndex";
        long ch = ofm_cycle_channel_index(chname);
        if (!ofm_cycles_has_channel(s, (size_t)ch))
            continue;
        int fr = r < 5 ? fig_row_of(chname) : -1;
        for (int col = 0; col < (r < 5 ? 3 : 1); col++)
            for (int side = 0; side < 2; side++) {
                int comp = r < 5 ? fig_component(fr, col)
                                 : arch_component(s, (size_t)ch);
                fprintf(f, "<tr><td class=\"l\">%s</td><td class=\"l\">%s"
                           "</td><td class=\"l %s\">%s</td><td>%zu</td>",
                        chname, r < 5 ? fig_plane_names[col] : "-",
                        side ? "right" : "left", side_label[side],
                        s->nmean[side][ch]);
                for (int d = 0; d < OFM_DISC_N; d++) {
                    size_t j = ((size_t)ch * 3 + (size_t)comp) * OFM_DISC_N +
                               (size_t)d;
                    fputs("<td>", f);
                    put_mean_sd(f, s->disc_mean[side][j],
                                s->nmean[side][ch] > 1 ? s->disc_sd[side][j]
                                                       : NAN,
                                1);
                    fputs("</td>", f);
                }
                fputs("</tr>\n", f);
            }
    }
    fputs("</table>\n</section>\n", f);
}

/* "1" / "0" of an option in a trial's options line, or NULL. */
static const char *option_value(const char *options, const char *name,
                                char *buf, size_t size)
{
    size_t n = strlen(name);
    for (const char *p = options; (p = strstr(p, name)) != NULL; p += n) {
        if ((p == options || p[-1] == ' ') && p[n] == '=') {
            const char *v = p + n + 1;
            size_t k = strcspn(v, " ");
            snprintf(buf, size, "%.*s", (int)k, v);
            return buf;
        }
    }
    return NULL;
}

/* Per trial, the markers REPLACE4 rebuilt, gap filling filled and the
 * outliers, from the file's OFM_QUALITY group. */
static void quality_markers(FILE *f, const ofm_cycles *s)
{
    static const char *const kind_text[6] = {
        "", "invalid", "outlier (departs from its cluster)",
        "missing, rebuilt by REPLACE4", "missing, filled by gap filling",
        "missing, left unfilled"};
    fputs("<h3>Markers rebuilt, filled or out of place</h3>\n", f);
    for (size_t t = 0; t < s->ntrials; t++) {
        const ofm_cycle_trial *tr = &s->trials[t];
        const ofm_quality *q = tr->quality;
        fputs("<p><b>", f);
        put_html(f, tr->name);
        fputs("</b>: ", f);
        if (!q) {
            fputs("the file records no data quality (no OFM_QUALITY group: "
                  "processed by Vicon or an older openofm); invalid frames "
                  "above are counted from the channels.</p>\n", f);
            continue;
        }
        size_t n = 0;
        for (size_t i = 0; i < q->nentries; i++)
            n += q->entries[i].kind != OFM_QUALITY_INVALID;
        if (n == 0) {
            fputs("no marker was rebuilt, filled or out of place.</p>\n", f);
            continue;
        }
        fprintf(f, "%zu marker entr%s.</p>\n<table>\n<tr><th class=\"l\">"
                   "Marker</th><th class=\"l\">What</th><th>Frames</th>"
                   "<th class=\"l\">Where</th><th>Worst (mm)</th></tr>\n",
                n, n == 1 ? "y" : "ies");
        for (size_t i = 0; i < q->nentries; i++) {
            const ofm_quality_entry *e = &q->entries[i];
            if (e->kind == OFM_QUALITY_INVALID)
                continue;
            char where[256];
            ofm_quality_ranges_text(e, 8, where, sizeof where);
            fputs("<tr><td class=\"l\">", f);
            put_html(f, e->name);
            fprintf(f, "</td><td class=\"l\">%s</td><td>%zu</td>"
                       "<td class=\"l\">",
                    e->kind >= 1 && e->kind <= 5 ? kind_text[e->kind] : "?",
                    e->nframes);
            put_html(f, where);
            if (e->detail[0]) { /* the fill's method, or why it did not */
                fputs(" (", f);
                put_html(f, e->detail);
                fputs(")", f);
            }
            fputs("</td><td>", f);
            if (e->kind == OFM_QUALITY_OUTLIER ||
                (e->kind == OFM_QUALITY_GAPFILL && e->worst > 0))
                fprintf(f, "%.1f", e->worst);
            fputs("</td></tr>\n", f);
        }
        fputs("</table>\n", f);
    }
}

static void section_quality(FILE *f, const ofm_cycles *s)
{
    fputs("<section id=\"quality\">\n<h2>Data quality</h2>\n<p>Invalid "
          "frames per channel (of the trial's frames; a frame counts when any "
          "component is invalid). A cycle with an invalid point in a channel "
          "is left out of that channel's mean.</p>\n<table>\n<tr>"
          "<th class=\"l\">Trial</th><th class=\"l\">Side</th><th>Frames</th>",
          f);
    for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++)
        if (ofm_cycles_has_channel(s, ch))
            fprintf(f, "<th>%s</th>", ofm_cycle_channel_name(ch));
    fputs("<th>REPLACE4</th><th>Gap fill</th></tr>\n", f);
    for (size_t t = 0; t < s->ntrials; t++) {
        const ofm_cycle_trial *tr = &s->trials[t];
        char b1[16], b2[16];
        const char *r4 = option_value(tr->options, "Replace4", b1, sizeof b1);
        const char *gf = option_value(tr->options, "GapFill", b2, sizeof b2);
        for (int side = 0; side < 2; side++) {
            fputs("<tr><td class=\"l\">", f);
            put_html(f, tr->name);
            fprintf(f, "</td><td class=\"l %s\">%s</td><td>%zu</td>",
                    side ? "right" : "left", side_label[side], tr->nframes);
            for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
                if (!ofm_cycles_has_channel(s, ch))
                    continue;
                if (!tr->has_channel[side][ch])
                    fputs("<td>absent</td>", f);
                else
                    fprintf(f, "<td>%zu</td>", tr->invalid[side][ch]);
            }
            fprintf(f, "<td>%s</td><td>%s</td></tr>\n",
                    r4 ? (strcmp(r4, "0") ? "on" : "off") : "not recorded",
                    gf ? (strcmp(gf, "0") ? "on" : "off") : "not recorded");
        }
    }
    fputs("</table>\n", f);
    quality_markers(f, s);
    fputs("<h3>Cycles left out of a mean</h3>\n", f);
    if (s->nexcluded == 0) {
        fputs("<p>None.</p>\n", f);
    } else {
        fputs("<table>\n<tr><th class=\"l\">Trial</th><th class=\"l\">Side"
              "</th><th>Cycle</th><th>Frames</th><th class=\"l\">Channel</th>"
              "<th class=\"l\">Reason</th></tr>\n", f);
        for (size_t i = 0; i < s->nexcluded; i++) {
            const ofm_cycle_exclusion *x = &s->excluded[i];
            const ofm_cycle *cy = &s->cycles[x->cycle];
            fputs("<tr><td class=\"l\">", f);
            put_html(f, s->trials[cy->trial].name);
            fprintf(f, "</td><td class=\"l\">%s</td><td>%d</td><td>%ld-%ld"
                       "</td><td class=\"l\">%s</td><td class=\"l\">",
                    side_label[cy->side], cy->number, cy->strike,
                    cy->next_strike, ofm_cycle_channel_name(x->channel));
            put_html(f, x->reason);
            fputs("</td></tr>\n", f);
        }
        fputs("</table>\n", f);
    }
    fputs("</section>\n", f);
}

static void section_model(FILE *f, const ofm_cycles *s,
                          const ofm_report_opts *o)
{
    fputs("<section id=\"model\">\n<h2>Model and options</h2>\n<dl "
          "class=\"meta\">\n<dt>Model</dt><dd>", f);
    if (!pig_alone(s))
        fprintf(f, "Oxford Foot Model v%s%s%s", version_text(s->version),
                s->version == OFM_V1_1
                    ? " (as published: no REPLACE4, single tibia, new hindfoot "
                      "flat, new hallux)"
                    : " (Vicon plug-in)",
                have_pig(s) ? "; Plug-in Gait lower body" : "");
    else
        fputs("Plug-in Gait lower body (no Oxford Foot Model output in these "
              "trials)", f);
    fprintf(f, "</dd>\n<dt>Software</dt><dd>openofm %s</dd>\n"
               "<dt>Points per cycle</dt><dd>%zu (linear interpolation in "
               "time; never across a gap)</dd>\n",
            OFM_VERSION_STRING, s->npoints);
    fputs("</dl>\n<table>\n<tr><th class=\"l\">Trial</th><th class=\"l\">"
          "Options recorded in PROCESSING</th></tr>\n", f);
    for (size_t t = 0; t < s->ntrials; t++) {
        fputs("<tr><td class=\"l\">", f);
        put_html(f, s->trials[t].name);
        fputs("</td><td class=\"l\">", f);
        put_html(f, s->trials[t].options[0] ? s->trials[t].options
                                            : "none recorded");
        fputs("</td></tr>\n", f);
    }
    fputs("</table>\n", f);
    if (o->band) {
        fputs("<dl class=\"meta\"><dt>Band</dt><dd>", f);
        put_html(f, o->band->source);
        fputs("</dd><dt>Band options</dt><dd>", f);
        put_html(f, o->band->options[0] ? o->band->options : "not recorded");
        fprintf(f, "</dd><dt>Band model</dt><dd>%s</dd></dl>\n",
                o->band->version ? version_text(o->band->version)
                                 : "not recorded");
    }
    fputs("</section>\n", f);
}

void ofm_report_html(FILE *f, const ofm_cycles *s, const ofm_report_opts *o)
{
    static const ofm_report_opts none = {NULL, NULL, NULL, NULL};
    if (!o)
        o = &none;
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8"
          "\">\n<title>", f);
    put_html(f, o->title && *o->title ? o->title : "Oxford Foot Model report");
    fprintf(f, "</title>\n<style>%s</style>\n</head>\n<body>\n", css);
    section_header(f, s, o);
    if (s->mean[0]) {
        section_kinematics(f, s, o);
        section_discrete(f, s);
    }
    section_quality(f, s);
    section_model(f, s, o);
    fputs("</body>\n</html>\n", f);
}

int ofm_report_write(const ofm_cycles *s, const ofm_report_opts *o,
                     const char *path, ofm_error *err)
{
    if (!s->mean[0])
        return ofm_error_set(err, OFM_EUSAGE,
                             "report: the cycles' means are not computed");
    outfile out;
    int rc = outfile_open(&out, path, err);
    if (rc)
        return rc;
    ofm_report_html(out.f, s, o);
    return outfile_commit(&out, err);
}
