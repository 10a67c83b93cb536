/*
 * model_priv.h — what ofm_static.c, ofm_dynamic.c and v11.c share: settings
 * resolution and the version dispatch.
 *
 * Owns: nothing.
 */
#ifndef OFM_MODEL_PRIV_H
#define OFM_MODEL_PRIV_H

#include <stdio.h>

#include "ofm/archive.h"
#include "ofm/model.h"

/* Copy s (may be NULL) with every option the version fixes filled in:
 * version (default 1.0), replace4/single_tibia/new_hindfoot_flat/new_hallux
 * from the version, per-side flags 0 when unset, angles 0 when unset. */
void ofm_resolve_settings(ofm_settings *out, const ofm_settings *s);

/* ofm_calibrate() on the static trial c, its markers read straight from
 * the C3D's samples (through an ofm_trial only for GapFill). Errors name
 * `name` (may be NULL), as ofm_run_static_c3d() reports them. */
int ofm_calibrate_c3d(const ofm_c3d *c, const char *name, const ofm_settings *s,
                      ofm_calib **out, ofm_error *err);
/* The same, and c's point samples (c->points) are freed, and set NULL,
 * as soon as the markers are taken from them, so the calibration's own
 * arrays reuse that memory (a smaller peak: Default's static trial fits one
 * 2 MiB huge page instead of two). For a caller that frees c next: c keeps
 * its parameters and labels, not its samples. */
int ofm_calibrate_c3d_consume(ofm_c3d *c, const char *name, const ofm_settings *s,
                              ofm_calib **out, ofm_error *err);

/* CSV of ofm_outputs_write_csv() in parts: the header line, and the rows
 * of frames [i0, i0 + n) of o. 0, or -1 on a write error. */
int ofm_outputs_csv_header(FILE *f, const ofm_outputs *o);
int ofm_outputs_csv_rows(FILE *f, const ofm_outputs *o, size_t i0, size_t n);
/* A row's cells made elsewhere (another thread): the cells of frames
 * [0, n) of o (",v" each, as a row has them; no frame column, no newline)
 * into buf, at most ofm_outputs_csv_cells_size(o, n) bytes (SIZE_MAX when
 * too large); end[i] is where frame i's cells end (they start at
 * end[i - 1], frame 0's at 0). Returns the bytes written. And the rows of
 * frames [i0, i0 + n) of o with o's channels [0, nown) formatted and frame
 * i's cells of tail after them: the bytes ofm_outputs_csv_rows writes when
 * tail holds the cells of o's other channels. */
size_t ofm_outputs_csv_cells_size(const ofm_outputs *o, size_t n);
size_t ofm_outputs_csv_cells(const ofm_outputs *o, size_t n, char *buf, size_t *end);
int ofm_outputs_csv_rows_tail(FILE *f, const ofm_outputs *o, size_t nown, size_t i0,
                              size_t n, const char *tail, const size_t *tail_end);
/* The same rows (tail NULL: all of o's channels formatted, nown ignored
 * above o's count) into buf instead of a file, byte for byte; buf holds at
 * least ofm_outputs_csv_cells_size(o, n) + 26 n bytes (tail's cells are
 * o's channels' cells). Returns the bytes written. */
size_t ofm_outputs_csv_rows_mem(char *buf, const ofm_outputs *o, size_t nown, size_t i0,
                                size_t n, const char *tail, const size_t *tail_end);

/* The stream's whole-trial quality, now the caller's (NULL before the
 * last block or when taken already). */
ofm_quality *ofm_stream_take_quality(ofm_stream *s);

/* With Vicon's older plug-in's rules, which ones into c's PROCESSING:
 * OFMPlugin 1, OFMViconReruns (the option: 0 auto, or the count asked),
 * OFML/RViconRuns (the runs rebuilt for each foot); nothing for the 2020
 * plug-in, whose files stay as they were. */
int ofm_stream_rules_to_c3d(const ofm_stream *s, ofm_c3d *c, ofm_error *err);

/* The rules a stream applies (archive.h): the plug-in and why, the runs
 * its HE1 shows and the runs rebuilt per foot (1 each for the 2020
 * plug-in). Any output may be NULL. */
void ofm_stream_rules(const ofm_stream *s, ofm_plugin *plugin, char *why,
                      size_t why_size, ofm_reruns *found, int runs[2]);

/* The older plug-in's one UseFloorFF (c's PROCESSING) for each foot whose
 * L/RUseFloorFF s leaves unset (ofm_plugin_check_c3d() refuses the two
 * disagreeing). archive.c. */
void ofm_plugin_settings_from_c3d(const ofm_c3d *c, ofm_settings *s);

#endif
