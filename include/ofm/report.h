/*
 * report.h — the clinical foot report of a session: one self-contained
 * HTML page (inline SVG and CSS; no script, no network, no web font).
 *
 * Owns nothing: it writes what an ofm_cycles set (ofm/cycles.h) and an
 * optional normative band (ofm/bands.h) hold.
 *
 * Sections (each printed on its own page by the print CSS):
 *  1. header: title, patient (SUBJECTS:NAMES), session, trials, model
 *     version, band;
 *  2. kinematics: the panel grid, rows TIBA, HFTBA, FFTBA, FFHFA, HXFFA,
 *     columns sagittal, coronal, transverse (the paper's Figure 4), plus
 *     ArchHeightIndex; mean +/- 1 SD per side (left red, right green),
 *     the band grey behind, foot off as vertical lines, axis labels in
 *     anatomical terms with the positive direction. Panel ids:
 *     "panel-<CHANNEL>-<plane>" and "panel-ArchHeightIndex";
 *  3. discrete values and spatio-temporal values (mean +/- SD per side);
 *  4. data quality: invalid frames per channel and side, cycles left out
 *     of a mean with the reason, gap filling and REPLACE4 as recorded;
 *  5. model version and options.
 */
#ifndef OFM_REPORT_H
#define OFM_REPORT_H

#include <stdio.h>

#include "ofm/bands.h"
#include "ofm/cycles.h"
#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ofm_report_opts {
    const char *title;       /* NULL: "Oxford Foot Model report" */
    const char *session;     /* NULL/"": not shown (e.g. the trials' folder) */
    const ofm_band *band;    /* NULL: no band */
    const char *band_note;   /* NULL/"", or why the band does not match
                              * (ofm_band_check_version's message), shown
                              * as a warning in the header and under the
                              * grid */
} ofm_report_opts;

/* The HTML page to f. s must have its means computed. */
void ofm_report_html(FILE *f, const ofm_cycles *s, const ofm_report_opts *o);

/* The same to path through a temporary file renamed into place. */
int ofm_report_write(const ofm_cycles *s, const ofm_report_opts *o,
                     const char *path, ofm_error *err);

/* Panel ids the page holds, in order; n of them (for tests). */
size_t ofm_report_panel_ids(const char **ids, size_t max);

#ifdef __cplusplus
}
#endif
#endif
