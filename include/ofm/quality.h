/*
 * quality.h — the data quality of a processed walking trial: which output
 * frames are invalid, which marker samples the model rebuilt or filled,
 * and which marker samples look wrong (outliers). The numbers the model
 * gives are not changed by any of this; it says what they rest on, for the
 * command line's warnings, the output C3D's OFM_QUALITY group
 * (docs/outputs.md) and reports.
 *
 * Owns: an ofm_quality and every array in it (entries, and each entry's
 * ranges), allocated by the function that returns or fills it and released
 * by ofm_quality_free(). An ofm_outputs from ofm_process_dynamic() owns its
 * quality (ofm_outputs.quality, freed by ofm_outputs_free()); a stream owns
 * the one ofm_stream_quality() returns.
 *
 * Frames are C3D frame numbers (1-based, as ofm_trial.first_frame), ranges
 * inclusive and ascending.
 *
 * Outliers. The OFM clusters are four markers on one segment (REPLACE4's:
 * tibia ANK HFB TUB SHN, hindfoot HEE LCA STL CPG, forefoot P1M D5M TOE
 * P5M). For each pair of a cluster, the distance in every frame is
 * compared with that pair's median over the trial; a marker is an outlier
 * in a frame when its distance to each of its visible mates (at least two)
 * departs from the pair's median by more than the cluster's bound
 * (OFM_QUALITY_OUTLIER_MM, OFM_QUALITY_OUTLIER_TIBIA_MM). One
 * bad marker moves all its pairs and only one pair of each mate, so the
 * mates are not flagged. With REPLACE4 (v1.0) an outlier changes the
 * cluster's averaged shape and so every frame of the segment's angles, as
 * in Vicon: the numbers are kept, the warning says so.
 */
#ifndef OFM_QUALITY_H
#define OFM_QUALITY_H

#include <stddef.h>
#include <stdio.h>

#include "ofm/c3d.h"
#include "ofm/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bounds on a cluster pair's departure from its median, mm. Skin markers
 * of one segment move against each other in walking; on Default the
 * largest departure is 8.5 mm in the hindfoot and forefoot clusters and
 * 17.4 mm in the tibia cluster (its markers span the shank, 400 mm;
 * tests/test_quality.c measures both). The bounds leave a margin of about
 * 3x and flag any marker swap or mislabelled sample. */
#define OFM_QUALITY_OUTLIER_MM 25.0        /* hindfoot and forefoot */
#define OFM_QUALITY_OUTLIER_TIBIA_MM 50.0  /* tibia */

typedef enum {
    OFM_QUALITY_INVALID = 1,  /* output channel: frames with no valid value */
    OFM_QUALITY_OUTLIER = 2,  /* marker: departs from its cluster mates */
    OFM_QUALITY_REPLACE4 = 3, /* marker: missing, rebuilt by REPLACE4 */
    OFM_QUALITY_GAPFILL = 4,  /* marker: missing, filled by GapFill; worst =
                                 the largest error the fill showed on test
                                 gaps (mm, 0 for the rigid fill), detail =
                                 its method(s) */
    OFM_QUALITY_UNFILLED = 5  /* marker: missing, a gap GapFill = auto left
                                 missing; detail = why */
} ofm_quality_kind;

typedef struct ofm_frame_range {
    long first, last;         /* C3D frame numbers, inclusive */
} ofm_frame_range;

typedef struct ofm_quality_entry {
    char name[32];            /* channel ("RHFTBA") or marker ("RHEE"),
                                 with the side prefix */
    ofm_quality_kind kind;
    size_t nframes;           /* frames concerned (0 allowed for channels) */
    size_t nranges;
    ofm_frame_range *ranges;  /* the frames as ranges; malloc'd, owned */
    double worst;             /* OUTLIER: largest departure, mm; GAPFILL:
                                 see above; else 0 */
    char detail[96];          /* GAPFILL: method(s), "regression, rigid";
                                 UNFILLED: the reason; else "" */
} ofm_quality_entry;

typedef struct ofm_quality {
    size_t nframes;           /* frames of the trial */
    long first_frame;
    double outlier_mm;        /* the bounds used: feet */
    double outlier_tibia_mm;  /* and tibia */
    size_t valid_frames;      /* frames where at least one output channel
                                 is valid; 0 = the trial gave nothing */
    size_t nentries;
    ofm_quality_entry *entries; /* every output channel (INVALID, in
                                   output order), then the markers with
                                   something to report; malloc'd, owned */
    char force_plates[256];   /* Plug-in Gait kinetics: which plates reached
                                 each foot, how decided, the first contact
                                 given to no foot and why (ofm/kinetics.h);
                                 "" when kinetics did not run */
} ofm_quality;

/* The quality of a whole-trial or streamed run: ofm_outputs.quality or
 * ofm_stream_quality() (model.h). */

/* Entry of that name and kind, or NULL. */
const ofm_quality_entry *ofm_quality_find(const ofm_quality *q,
                                          const char *name,
                                          ofm_quality_kind kind);

/* Frame ranges as text, "12-15, 40, 88-90" (at most max_ranges ranges,
 * then ", ..."), into buf (always terminated). Returns the length the full
 * text would need, as snprintf. */
size_t ofm_quality_ranges_text(const ofm_quality_entry *e, size_t max_ranges,
                               char *buf, size_t size);

/* A one-line warning for entry i when it calls for one (an outlier, a
 * channel invalid in every frame), else 0 and buf "". Returns the length
 * written. replace4: whether REPLACE4 ran (the outlier line then says that
 * it spreads over every frame). */
size_t ofm_quality_warning(const ofm_quality *q, size_t i, int replace4,
                           char *buf, size_t size);

/* q as one JSON object on f (docs/outputs.md): the trial's frames and
 * every entry, ranges as [first, last] pairs. */
void ofm_quality_write_json(const ofm_quality *q, FILE *f);

/* Store q in c's OFM_QUALITY group (docs/outputs.md), replacing the group;
 * no other group is touched. Nexus and other readers ignore the group. */
int ofm_quality_to_c3d(const ofm_quality *q, ofm_c3d *c, ofm_error *err);

/* Read an OFM_QUALITY group back (ranges as stored: a range list longer
 * than the group holds is cut, and the entry's nframes still counts all).
 * OFM_EMODEL when the file has no such group; source names c in messages. */
int ofm_quality_from_c3d(const ofm_c3d *c, const char *source,
                         ofm_quality **out, ofm_error *err);

void ofm_quality_free(ofm_quality *q);

#ifdef __cplusplus
}
#endif
#endif
