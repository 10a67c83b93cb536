/*
 * cli_plot.c — `ofm plot OUT.c3d -o FIG.svg|FIG.png`: the OFM angle curves
 * of a processed trial, read from its point channels by name.
 *
 * x is % gait cycle when the file has at least two foot strikes for every
 * side shown (one curve per cycle), else the frame number. The version for
 * the axis labels comes from the file (PROCESSING:OFMVersion written by our
 * outputs writer; Vicon's files have none and are v1.0) unless --model.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"
#include "report/figure.h"
#include "ofm/c3d.h"
#include "ofm/compare.h"
#include "ofm/cycles.h" /* ofm_file_version */
#include "ofm/error.h"
#include "platform/platform.h"
#include "util/paths.h"
#include "util/text.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const side_color[2] = {"#d62728", "#2ca02c"};
static const char *const side_color_vs[2] = {"#ff9896", "#1f5f1f"};

static void plot_usage(FILE *f)
{
    fputs("usage: ofm plot OUT.c3d -o FIG.svg|FIG.png [options]\n"
          "\n"
          "Plot the OFM angles of a processed trial (ours or Vicon's): rows\n"
          "TIBA, FFTBA, HFTBA, FFHFA, HXFFA; columns sagittal, coronal,\n"
          "transverse, labelled with the anatomical terms of the openOFM\n"
          "paper's Table 7 (positive direction marked (+)). Left side red,\n"
          "right side green. x is % gait cycle when the file has foot-strike\n"
          "events for every side shown, else the frame number.\n"
          "\n"
          "options:\n"
          "  -o, --output FILE   .svg, or .png (rendered by rsvg-convert)\n"
          "  --vs OTHER.c3d      overlay a second processed trial (dashed)\n"
          "  --side L|R|both     sides to draw (default both)\n"
          "  --model 1.0|1.1     axis labels for this model version (default:\n"
          "                      from PROCESSING:OFMVersion in the file, else\n"
          "                      1.0); --version 1.0|1.1 is an alias\n"
          "  --frames            x = frame number even when events exist\n"
          "  --title TEXT        figure title (default: the file name)\n"
          "  -h, --help          this help\n"
          "  --version           the program's version\n",
          f);
}


/* Names for two files in a legend or title: their base names, or, when
 * those are the same, as many trailing path components as tell them apart
 * (s1/walk.c3d vs s2/walk.c3d), the whole paths at most. */
static void distinct_names(const char *a, const char *b, const char **na,
                           const char **nb)
{
    size_t la = strlen(a), lb = strlen(b);
    const char *pa = a + la, *pb = b + lb;
    for (;;) {
        /* step both back to the start of their previous component */
        const char *qa = pa, *qb = pb;
        if (qa > a && plat_path_is_sep(qa[-1]))
            qa--;
        if (qb > b && plat_path_is_sep(qb[-1]))
            qb--;
        while (qa > a && !plat_path_is_sep(qa[-1]))
            qa--;
        while (qb > b && !plat_path_is_sep(qb[-1]))
            qb--;
        pa = qa;
        pb = qb;
        if (strcmp(pa, pb) != 0 || (pa == a && pb == b))
            break;
        if (pa == a || pb == b) {
            /* one path is a suffix of the other: the longer shows one more */
            const char **q = pa == a ? &pb : &pa, *start = pa == a ? b : a;
            if (*q > start && plat_path_is_sep((*q)[-1]))
                --*q;
            while (*q > start && !plat_path_is_sep((*q)[-1]))
                --*q;
            break;
        }
    }
    *na = pa;
    *nb = pb;
}

static const char *base_name(const char *p)
{
    return ofm_path_base(p);
}

typedef struct plot_opts {
    const char *in, *out, *vs, *title;
    int sides[2];
    ofm_version version;
    int frames;
} plot_opts;

enum { P_OUTPUT = 1, P_VS, P_TITLE, P_SIDE, P_MODEL, P_FRAMES };

static const cli_opt plot_table[] = {
    {"output", 'o', CLI_VALUE, P_OUTPUT}, {"vs", 0, CLI_VALUE, P_VS},
    {"title", 0, CLI_VALUE, P_TITLE},     {"side", 0, CLI_VALUE, P_SIDE},
    {"model", 0, CLI_VALUE, P_MODEL},     {"frames", 0, CLI_FLAG, P_FRAMES},
};

static int plot_option(void *ctx, int id, const char *name, const char *v)
{
    plot_opts *o = ctx;
    switch (id) {
    case P_OUTPUT: o->out = v; break;
    case P_VS: o->vs = v; break;
    case P_TITLE: o->title = v; break;
    case P_FRAMES: o->frames = 1; break;
    case P_SIDE: {
        int both = ofm_text_eq_nocase(v, "both");
        o->sides[0] = both || ofm_text_eq_nocase(v, "L") || ofm_text_eq_nocase(v, "left");
        o->sides[1] = both || ofm_text_eq_nocase(v, "R") || ofm_text_eq_nocase(v, "right");
        if (!o->sides[0] && !o->sides[1])
            return cli_fail("plot", OFM_EUSAGE, "%s must be L, R or both, not '%s'",
                            name, v);
        break;
    }
    case P_MODEL:
        if (!strcmp(v, "1.0") || !strcmp(v, "1"))
            o->version = OFM_V1_0;
        else if (!strcmp(v, "1.1"))
            o->version = OFM_V1_1;
        else
            return cli_fail("plot", OFM_EUSAGE, "%s must be 1.0 or 1.1, not '%s'", name,
                            v);
        break;
    }
    return 0;
}

static int plot_operand(void *ctx, const char *arg)
{
    plot_opts *o = ctx;
    if (o->in)
        return cli_fail("plot", OFM_EUSAGE, "unexpected argument '%s'", arg);
    o->in = arg;
    return 0;
}

static int parse_args(int argc, char **argv, plot_opts *o)
{
    memset(o, 0, sizeof *o);
    o->sides[0] = o->sides[1] = 1;
    cli_cmd c = {"plot", plot_table, sizeof plot_table / sizeof plot_table[0], NULL,
                 plot_usage, plot_option, plot_operand, o, {0}, 0};
    int rc = cli_parse(&c, argc, argv);
    if (rc == 0)
        return -1; /* help or version printed */
    if (rc > 0)
        return rc;
    if (!o->in || !o->out) {
        plot_usage(stderr);
        return OFM_EUSAGE;
    }
    return 0;
}

/* Channels of one file for every row and chosen side, appended to spec.
 * Arrays are stored in owned[] for the caller to free. Returns how many
 * channels were found. */
static size_t add_file_curves(fig_spec *spec, const ofm_c3d *c,
                              const plot_opts *o, int dashed,
                              double **owned, size_t *nowned)
{
    size_t found = 0;
    for (int r = 0; r < FIG_ROWS; r++)
        for (int side = 0; side < 2; side++) {
            if (!o->sides[side])
                continue;
            char name[32];
            snprintf(name, sizeof name, "%c%s", side == OFM_LEFT ? 'L' : 'R',
                     fig_row_channel(r));
            double *v = ofm_c3d_channel(c, name, NULL);
            if (!v)
                continue;
            owned[(*nowned)++] = v;
            fig_curve *cv = &spec->curves[r][spec->ncurves[r]++];
            cv->xyz = v;
            cv->first_frame = c->first_frame;
            cv->nframes = c->nframes;
            cv->side = side;
            cv->dashed = dashed;
            cv->color = dashed ? side_color_vs[side] : side_color[side];
            found++;
        }
    return found;
}

int cmd_plot(int argc, char **argv)
{
    plot_opts o;
    int rc = parse_args(argc, argv, &o);
    if (rc != 0)
        return rc < 0 ? 0 : rc;

    /* never over an input (-o IN, -o OTHER of --vs), a folder or a FIFO */
    const char *outs[1] = {o.out}, *ins[2] = {o.in, o.vs};
    if ((rc = cli_check_outputs("plot", outs, 1, ins, 2)))
        return rc;
    ofm_error err;
    ofm_c3d *c = NULL, *other = NULL;
    if (ofm_c3d_read(o.in, &c, &err) != OFM_OK)
        return cli_fail("plot", err.code, "%s", err.msg);
    if (o.vs && ofm_c3d_read(o.vs, &other, &err) != OFM_OK) {
        ofm_c3d_free(c);
        return cli_fail("plot", err.code, "%s", err.msg);
    }

    fig_spec *spec = calloc(1, sizeof *spec);
    double *owned[2 * FIG_ROWS * 2];
    size_t nowned = 0;
    if (!spec) {
        ofm_c3d_free(c);
        ofm_c3d_free(other);
        return cli_fail("plot", OFM_ENOMEM, "out of memory");
    }
    const char *names[2] = {base_name(o.in), o.vs ? base_name(o.vs) : ""};
    if (o.vs) /* enough of the paths to tell two same-named files apart */
        distinct_names(o.in, o.vs, &names[0], &names[1]);
    char title[512];
    snprintf(title, sizeof title, "%s%s%s", o.title ? o.title : names[0],
             o.vs && !o.title ? " vs " : "", o.vs && !o.title ? names[1] : "");
    spec->title = title;
    spec->version = o.version ? o.version : ofm_file_version(c);
    if (!spec->version)
        spec->version = OFM_V1_0;

    size_t n = add_file_curves(spec, c, &o, 0, owned, &nowned);
    if (n == 0) {
        rc = cli_fail("plot", OFM_EMODEL,
                      "%s: no OFM angle channels (LTIBA, RHFTBA, ...); is it "
                      "a processed trial?",
                      o.in);
        goto done;
    }
    if (other && add_file_curves(spec, other, &o, 1, owned, &nowned) == 0) {
        rc = cli_fail("plot", OFM_EMODEL, "%s: no OFM angle channels", o.vs);
        goto done;
    }

    /* gait cycles when every side shown has a complete cycle */
    int cycles_ok = !o.frames;
    for (int side = 0; side < 2; side++)
        if (o.sides[side] && fig_foot_strikes(c, side, &spec->cycles[side]) < 2)
            cycles_ok = 0;
    spec->use_cycles = cycles_ok;
    spec->cycle_first_frame = c->first_frame;

    static char labels[4][300];
    for (int src = 0; src < (other ? 2 : 1); src++)
        for (int side = 1; side >= 0; side--) {
            if (!o.sides[side])
                continue;
            size_t k = spec->nlegend;
            snprintf(labels[k], sizeof labels[k], "%s %s",
                     side == OFM_LEFT ? "Left" : "Right", names[src]);
            spec->legend_label[k] = labels[k];
            spec->legend_color[k] = src ? side_color_vs[side] : side_color[side];
            spec->legend_dashed[k] = src;
            spec->nlegend++;
        }

    char msg[1200];
    rc = fig_save(spec, o.out, msg, sizeof msg);
    if (rc != OFM_OK)
        rc = cli_fail("plot", rc, "%s", msg);

done:
    for (size_t i = 0; i < nowned; i++)
        free(owned[i]);
    free(spec);
    ofm_c3d_free(c);
    ofm_c3d_free(other);
    return rc;
}
