/*
 * segments.h — the model's working storage and its definitions as data.
 *
 * Owns: an ofm_pts (named point trajectories) and an ofm_segs (named frame
 * trajectories) and every array in them; *_init() sets them up empty,
 * *_add() allocates one trajectory (setup time only, never per frame),
 * *_free() releases all of it.
 *
 * A model version is three tables evaluated by one routine each:
 *  - ofm_segdef: anatomical/technical frames [origin, line, plane, order],
 *    written once for the right side; `mirror` says the left side uses the
 *    opposite plane vector (Vicon's left/right pairs).
 *  - ofm_angledef: output angles = Euler decomposition of child in parent,
 *    component order, signs (right; the left side multiplies by lsign),
 *    offsets.
 *  - ofm_markerdef: modeled markers drawn from a frame's axes.
 * Sided names are written without the side letter ("ANK"); the routines
 * prefix "L" or "R". Names starting with '@' are unsided ("@PEL0").
 */
#ifndef OFM_MODEL_SEGMENTS_H
#define OFM_MODEL_SEGMENTS_H

#include <stddef.h>

#include "geom/geom.h"
#include "ofm/error.h"
#include "ofm/model.h"
#include "model/replace4.h"

#define OFM_MAXPTS 1024 /* full-body marker sets + processed files fit */
#define OFM_MAXSEGS 64
#define OFM_NAMELEN 24

typedef struct ofm_pts {
    size_t nframes;
    size_t n;
    char name[OFM_MAXPTS][OFM_NAMELEN];
    unsigned hash[OFM_MAXPTS];     /* ofm_name_hash(name[i]): look-ups
                                    * compare it before the name */
    double *xyz[OFM_MAXPTS];       /* nframes * 3 each, NaN = missing */
} ofm_pts;

typedef struct ofm_segs {
    size_t nframes;
    size_t n;
    char name[OFM_MAXSEGS][OFM_NAMELEN];
    unsigned hash[OFM_MAXSEGS];    /* ofm_name_hash(name[i]) */
    geom_frame *f[OFM_MAXSEGS];    /* nframes each */
} ofm_segs;

/* FNV-1a of a name: a look-up scans the 32-bit hashes and compares only
 * the names whose hash matches (a walking trial looks up ~500 names in
 * ~60 points each; names share their side letter and often more). */
unsigned ofm_name_hash(const char *name);

void ofm_pts_init(ofm_pts *p, size_t nframes);
void ofm_pts_free(ofm_pts *p);
/* Trajectory by full name ("RANK"), NULL when absent. */
double *ofm_pts_get(const ofm_pts *p, const char *name);
/* Sided look-up: side letter + name, or the unsided name after '@'. */
double *ofm_pts_side(const ofm_pts *p, int side, const char *name);
/* New all-NaN trajectory (or the existing one, reset to NaN). */
double *ofm_pts_add(ofm_pts *p, const char *name, ofm_error *err);
double *ofm_pts_add_side(ofm_pts *p, int side, const char *name,
                         ofm_error *err);
/* The existing trajectory, or a new one left unset, for a caller that
 * writes every sample. */
double *ofm_pts_slot(ofm_pts *p, const char *name, ofm_error *err);
/* Frames [frame0, frame0 + p->nframes) of the markers of a C3D straight
 * into p (no ofm_trial in between): the markers, names, units and errors
 * of ofm_trial_from_c3d_frames(), the values it gives bit for bit, and the
 * names ofm_pts_load_frames() keeps. source names the file in errors. */
int ofm_pts_load_c3d(ofm_pts *p, const ofm_c3d *c, const char *source,
                     size_t frame0, ofm_error *err);
/* Copy every marker of a trial in (p->nframes == t->nframes). */
int ofm_pts_load_trial(ofm_pts *p, const ofm_trial *t, ofm_error *err);
/* Copy frames [frame0, frame0 + p->nframes) of every marker of t in. */
int ofm_pts_load_frames(ofm_pts *p, const ofm_trial *t, size_t frame0,
                        ofm_error *err);
/* Number of frames where the point exists (0 when absent). */
size_t ofm_pts_count(const ofm_pts *p, const char *name);

void ofm_segs_init(ofm_segs *s, size_t nframes);
void ofm_segs_free(ofm_segs *s);
geom_frame *ofm_segs_get(const ofm_segs *s, const char *name);
geom_frame *ofm_segs_side(const ofm_segs *s, int side, const char *name);
geom_frame *ofm_segs_add_side(ofm_segs *s, int side, const char *name,
                              ofm_error *err);
/* The existing frames, or new ones left unset (every frame written by
 * the caller). */
geom_frame *ofm_segs_slot_side(ofm_segs *s, int side, const char *name,
                               ofm_error *err);

/* Full name of a sided name into buf ("R" + "ANK"; "@X" -> "X"). */
const char *ofm_side_name(char *buf, size_t size, int side, const char *name);

/* ---- frames as data --------------------------------------------------- */

typedef struct ofm_segdef {
    const char *name;                  /* "TibiaLab" */
    const char *origin;
    const char *line_from, *line_to;   /* first axis along to - from */
    const char *plane_from, *plane_to; /* right side: to - from */
    const char *order;                 /* "zxy" */
    int mirror;                        /* left side: from - to */
} ofm_segdef;

/* Build the frames of `n` table rows for one side over all frames. A row
 * whose points are absent from the trial is skipped (the segment is not
 * created, so the outputs that need it are not produced); a frame whose
 * points are missing in some frames is NaN in exactly those frames. */
int ofm_build_segments(const ofm_pts *p, ofm_segs *s, int side,
                       const ofm_segdef *tab, size_t n, ofm_error *err);

/* ---- output angles as data ------------------------------------------- */

enum {
    OFM_ANG_WRAP360 = 1,   /* third raw angle beyond +-360 wrapped (TIBA) */
    OFM_ANG_TORSION = 2    /* subtract tibial torsion from output z */
};

typedef struct ofm_angledef {
    const char *name;       /* output name without side ("TIBA", "@PELAng") */
    const char *parent;     /* segment; "@LAB" for the laboratory */
    const char *child;
    int src[3];             /* output i = raw component src[i] ... */
    double sign[3];         /* ... times sign[i] (right side / unsided) */
    double lsign[3];        /* ... times lsign[i] more on the left */
    double offset[3];       /* ... plus offset[i] */
    int flags;
} ofm_angledef;

/* Raw BodyBuilder angles -<P, C, yxz> for one frame (degrees). */
void ofm_bb_angles(double out[3], const geom_frame *p, const geom_frame *c);

/* ---- modeled markers as data ----------------------------------------- */

typedef struct ofm_markerdef {
    const char *name;       /* output name without side ("TIB1") */
    const char *point;      /* base point ("AJC") */
    const char *segment;    /* NULL: the point itself */
    int axis;               /* 0..2 */
    double scale;           /* point + scale * axis */
} ofm_markerdef;


/* ---- calibration points as data -------------------------------------- */

typedef struct ofm_localdef {
    const char *name;       /* Vicon's name ("D1Mlat"), stored in ofm_calib */
    const char *point;      /* static-trial point it is taken from */
    const char *frame;      /* technical frame ("DummyForefoot") */
    const char *segment;    /* calibration segment name ("Forefoot") */
    int needed;             /* 1: a walking-trial output depends on it (a
                             * calibration without it cannot be used); 0:
                             * carried only (DISTFF, D5Mlat) */
} ofm_localdef;

/* ---- OFM v1.0 (Vicon's plug-in) -------------------------------------- */

extern const ofm_segdef ofm_v10_technical[];
extern const size_t ofm_v10_ntechnical;
extern const ofm_segdef ofm_v10_anatomical[];
extern const size_t ofm_v10_nanatomical;
extern const ofm_angledef ofm_v10_angles[];
extern const size_t ofm_v10_nangles;
extern const ofm_markerdef ofm_v10_markers[];
extern const size_t ofm_v10_nmarkers;
extern const ofm_localdef ofm_v10_locals[];
extern const size_t ofm_v10_nlocals;

/* Markers a side needs (NULL-terminated): in the static trial and in
 * walking trials. */
extern const char *const ofm_v10_static_markers[];
extern const char *const ofm_v10_dynamic_markers[];

/* REPLACE4's averages of one side's three clusters (tibia ANK HFB TUB SHN,
 * hindfoot HE0 LCA STL CPG, forefoot P1M D5M TOE P5M) over a whole trial,
 * for a trial processed in blocks (ofm_stream). */
typedef struct ofm_r4_side {
    double avg[3][4][3];
    /* 0: the 2020 plug-in's heel, HE0 = HE1 ? HEE, smoothed once with
     * avg[1]. K >= 1: the older plug-in's after K runs of its pipeline
     * (model/reruns.h): HE0 = HEE ? HE1, then K passes on the hindfoot
     * cluster, pass j with heel[j - 1], LCA, STL and CPG raw before each */
    int heel_passes;
    double heel[OFM_VICON_RERUNS_MAX][4][3];
} ofm_r4_side;

/* Shared first steps of static and dynamic v1.0 processing for one side:
 * HE0 (the heel: see ofm_r4_side), REPLACE4 on the three marker clusters
 * (when `replace4`; with the averages `avg`, or NULL for the averages of
 * p's own frames, p being the whole trial), the helper midpoints and the
 * technical frames. */
int ofm_v10_prepare(ofm_pts *p, ofm_segs *s, int side, int replace4,
                    const ofm_r4_side *avg, ofm_error *err);

/* Samples REPLACE4 must leave missing: marker (its label in p) over the
 * trial's frames f0..f1 (indices from the trial's first frame, inclusive).
 * GapFill = auto leaves a gap it cannot fill well missing (gapfill.h:
 * never a guess); REPLACE4 then must not rebuild it from whole-trial
 * averages either. A heel gap also keeps HE0, the heel's working copy,
 * missing. */
typedef struct ofm_r4_keep {
    char marker[32];
    size_t f0, f1;
} ofm_r4_keep;

/* ofm_v10_prepare, with the samples of the nkeep gaps of keep (may be
 * NULL) that fall in p put back to missing after REPLACE4 and before the
 * technical frames; p holds the trial's frames from index `from`. */
int ofm_v10_prepare_keep(ofm_pts *p, ofm_segs *s, int side, int replace4,
                         const ofm_r4_side *avg, const ofm_r4_keep *keep,
                         size_t nkeep, size_t from, ofm_error *err);

/* First pass of a trial in blocks: HE0 as ofm_v10_prepare makes it (the
 * raw heel HEE ? HE1 when raw_heel, else HE1 ? HEE), then frames [0, navg)
 * of p added to the sums of the three clusters. */
int ofm_v10_replace4_sums(ofm_pts *p, int side, ofm_r4_sums sums[3],
                          size_t navg, int raw_heel, ofm_error *err);

/* 1 when every marker of the NULL-terminated list exists for the side;
 * otherwise 0 and the missing names appended to buf. */
int ofm_side_has(const ofm_pts *p, int side, const char *const *names,
                 char *buf, size_t size);
/* Like ofm_side_has() for markers that are labelled but have no valid
 * sample in the whole trial (a static trial cannot average them): 1 when
 * every present marker was seen, else 0 with "RP1M (never visible)" items
 * appended to buf. */
int ofm_side_seen(const ofm_pts *p, int side, const char *const *names,
                  char *buf, size_t size);

#endif
