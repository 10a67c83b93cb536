/*
 * figure.h — the OFM angle figure shared by `ofm plot`, `ofm validate` and the report:
 * rows TIBA, FFTBA, HFTBA, FFHFA, HXFFA (as the paper's Figure 4), columns
 * sagittal, coronal, transverse, with the anatomical axis labels of the
 * paper's Table 7 and the sign conventions of docs/outputs.md; optionally
 * Plug-in Gait's rows above them (PelvisAngles, HipAngles, KneeAngles,
 * AnkleAngles, FootProgressAngles: X, Y, Z = sagittal, coronal,
 * transverse, Vicon's signs as docs/model-pig.md tabulates them).
 *
 * Owns nothing: curves point at caller-owned nframes*3 arrays.
 *
 * Component order. Vicon stores each angle as the three BodyBuilder
 * rotations in sequence (X about the parent's medio-lateral axis, Y about
 * the floating axis, Z about the child's long axis). For TIBA the child's
 * long axis is the tibia (vertical), so X, Y, Z = sagittal, coronal,
 * transverse; for the foot angles the child's long axis points forward, so
 * coronal is Z and transverse is Y (Table 7: coronal "rotate around k").
 */
#ifndef OFM_FIGURE_H
#define OFM_FIGURE_H

#include <stddef.h>
#include <stdio.h>

#include "ofm/c3d.h"
#include "ofm/model.h"

/* Rows 0 .. FIG_ROWS - 1 are the OFM's, FIG_PIG_ROW0 .. FIG_ALL_ROWS - 1
 * Plug-in Gait's (drawn only with fig_spec.pig). */
enum { FIG_ROWS = 5, FIG_PIG_ROW0 = 5, FIG_ALL_ROWS = 10, FIG_MAX_CYCLES = 32 };

/* Row r (0 .. FIG_ALL_ROWS - 1): channel base name, e.g. "HFTBA". */
const char *fig_row_channel(int r);
/* Row title, e.g. "Hindfoot/Tibia (HFTBA)". */
const char *fig_row_title(int r);
/* Vicon component (0 = X, 1 = Y, 2 = Z) shown in column col (0 sagittal,
 * 1 coronal, 2 transverse) of row r. */
int fig_component(int r, int col);
/* Anatomical label "Dorsi(+)/Plantar" of row r, column col for version v. */
const char *fig_axis_label(int r, int col, ofm_version v);
extern const char *const fig_plane_names[3];

/* Gait cycles of one side: frame indices (0-based in the trial) of
 * consecutive foot strikes; cycle k spans strike[k]..strike[k+1]. */
typedef struct fig_cycles {
    size_t nstrikes;
    long strike[FIG_MAX_CYCLES + 1];
} fig_cycles;

/* Foot strikes of side (OFM_LEFT/OFM_RIGHT) from the file's events
 * (ofm_events_read: the EVENT group, else the header events); returns the
 * number found inside the trial (0 when none). */
size_t fig_foot_strikes(const ofm_c3d *c, int side, fig_cycles *out);

/* One curve: channel data of one side from one source. */
typedef struct fig_curve {
    const double *xyz;       /* nframes*3 or NULL when absent */
    long first_frame;
    size_t nframes;
    int side;                /* OFM_LEFT / OFM_RIGHT */
    int dashed;
    const char *color;
} fig_curve;

/* The whole figure description. */
typedef struct fig_spec {
    const char *title;
    ofm_version version;
    int use_cycles;                 /* x = % gait cycle */
    fig_cycles cycles[2];           /* per side (first source's frames) */
    long cycle_first_frame;         /* first_frame the strikes refer to */
    int pig;                        /* Plug-in Gait's rows too, above the
                                       OFM's (those with curves) */
    size_t ncurves[FIG_ALL_ROWS];
    fig_curve curves[FIG_ALL_ROWS][8];
    char panel_note[FIG_ALL_ROWS][3][64]; /* appended to panel titles */
    size_t nlegend;
    const char *legend_label[8];
    const char *legend_color[8];
    int legend_dashed[8];
} fig_spec;

/* Write the SVG to f. */
void fig_write(FILE *f, const fig_spec *spec);

/* Write spec to path (.svg) atomically, or render a PNG through
 * rsvg-convert when path ends in ".png". Returns 0 or an OFM_E* code with
 * msg filled. */
int fig_save(const fig_spec *spec, const char *path, char *msg,
             size_t msgsize);

#endif
