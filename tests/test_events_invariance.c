/* test_events_invariance.c — detected events must not depend on how a lab
 * sets up its coordinates, names its markers or numbers its frames, and
 * must keep their accuracy at another camera rate: the 33 real walking
 * trials of ../shared/data/events/ (events-lab.json, tests/events_lab.h)
 * run as they are and as variants made here:
 *  - the lab turned about the vertical by 90, 180, 270 and 37 degrees
 *    (markers and FORCE_PLATFORM:CORNERS; ORIGIN and the plates' channels
 *    are in the plate's own frame and stay);
 *  - the lab's origin moved (3 m, -2.5 m: markers and corners);
 *  - every point label prefixed "Subj:" (a subject prefix);
 *  - the first frame moved by +1000;
 *  - the lengths in metres (POINT:UNITS "m": samples, plate CORNERS and
 *    ORIGIN divided by 1000);
 *  - the lab's vertical along +Y, as some labs set theirs up (markers and
 *    corners turned about X: y = z, z = -y);
 *  - half the point rate (every other frame, the analog samples per frame
 *    doubled so the plates keep theirs), for trials of 100 Hz or more;
 *  - twice and three times the rate (frames interpolated linearly between
 *    the recorded ones, the analog samples per frame divided), for trials
 *    whose analog samples per frame divide;
 *  - a gap of 0.1 s in every marker, at a place drawn from the marker's
 *    index (the detector bridges gaps up to 0.1 s: none of the lab's
 *    events may be lost for it);
 *  - white noise of 1 mm SD on every coordinate (the detector smooths
 *    markers that noisy);
 *  - one sample in a hundred moved 100 mm (the detector drops such
 *    spikes);
 *  - every left marker swapped with its right one for 0.05 s every 0.6 s
 *    (the detector drops a short run between two spikes that departs from
 *    the curve bridging it);
 *  - a gap of 0.2 s in every marker (longer than the detector bridges),
 *    and the same gaps stored as (0, 0, 0) with a residual of 0, as some
 *    writers store a gap: those must give the events of the gaps stored
 *    as invalid, exactly;
 *  - a cluster-based marker set's names (Pelvis1.., LFoot1..: no heel,
 *    toe or pelvis names; the Kuopio gait dataset's convention), which the
 *    detector places by where the markers sit.
 * The first nine must give the untransformed events exactly (the same
 * frames, sides, kinds and sources; frames +1000 for the moved first
 * frame), for auto and kinematic. The other rates give other frames: their
 * pooled scores (scored as test_events_labs scores, against the lab's
 * events) are guarded a stated margin from what was measured, and at a
 * higher rate no trial may find fewer of the lab's events than as recorded
 * (which the rule "a later marker of a role where the better one is lost
 * within 2 frames" failed: biomechZoo_HC040A14, docs/gait.md).
 *
 * Run: build/tests/test_events_invariance [name-substring]; with
 * OFM_EVENTS_VARIANTS=1 it also prints every variant's pooled score and
 * the trials whose events changed (2: each trial's score at the three
 * rates, 3: and every lab event's error; docs/gait.md has the numbers).
 * The gaps (0.1 and 0.2 s), noise, spikes, swaps and cluster names
 * variants are scored and guarded as the rates are.
 * Skipped (exit 77) without the shared data.
 */
#include "ofm/gait.h"
#include "testutil.h"
#include "events_lab.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { V_PLAIN, V_ROT90, V_ROT180, V_ROT270, V_ROT37, V_MOVED, V_PREFIX, V_FIRST1000, V_METRES,
       V_YUP, V_HALF, V_DOUBLE, V_TRIPLE, V_GAPS, V_NOISE, V_SPIKES, V_SWAPS, V_GAPS2, V_ZEROS,
       V_CLUSTERS, NV };
static const char *const vnames[NV] = {"as recorded", "turned 90 deg",  "turned 180 deg",
                                       "turned 270 deg", "turned 37 deg",
                                       "origin moved 4 m", "prefix Subj:",
                                       "first frame +1000", "in metres", "Y up", "half rate",
                                       "double rate", "triple rate", "0.1 s gaps",
                                       "1 mm noise", "100 mm spikes",
                                       "L/R swaps", "0.2 s gaps", "0.2 s gaps as 0",
                                       "cluster names"};

/* The gaps variant's gaps: as long as the detector bridges (DET_BRIDGE_S
 * of src/gait/detect.c). */
#define GAP_S 0.1

#define NMETHODS 2
static const char *const mnames[NMETHODS] = {"auto", "kinematic"};
static const ofm_detect_method methods[NMETHODS] = {OFM_DETECT_AUTO, OFM_DETECT_KINEMATIC};

/* ---- the variants ------------------------------------------------------------ */

/* x, y turned by deg about the vertical (Z): exact for multiples of 90. */
static void turn_xy(int deg, double cs, double sn, float *v)
{
    double x = v[0], y = v[1];
    if (deg == 90) {
        v[0] = (float)-y;
        v[1] = (float)x;
    } else if (deg == 180) {
        v[0] = (float)-x;
        v[1] = (float)-y;
    } else if (deg == 270) {
        v[0] = (float)y;
        v[1] = (float)-x;
    } else {
        v[0] = (float)(cs * x - sn * y);
        v[1] = (float)(sn * x + cs * y);
    }
}

static void rotate(ofm_c3d *c, int deg)
{
    double a = (double)deg * 3.14159265358979323846 / 180.0, cs = cos(a), sn = sin(a);
    for (size_t i = 0; i < c->nframes * c->npoints; i++) {
        float *s = c->points + 4 * i;
        if (ofm_c3d_sample_valid(s))
            turn_xy(deg, cs, sn, s);
    }
    /* the plates' geometry in the lab: their corners (ORIGIN is in the
     * plate's frame) */
    ofm_c3d_param *p = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    CHECK_MSG(!p || p->type == OFM_C3D_FLOAT, "FORCE_PLATFORM:CORNERS not float: not turned");
    if (p && p->type == OFM_C3D_FLOAT)
        for (size_t i = 0; i + 2 < p->count; i += 3)
            turn_xy(deg, cs, sn, (float *)p->data + i);
}

/* The lab turned a quarter about X, so that its vertical is +Y: (x, y, z)
 * -> (x, z, -y), markers and plate corners (exact in float). */
static void y_up(ofm_c3d *c)
{
    for (size_t i = 0; i < c->nframes * c->npoints; i++) {
        float *s = c->points + 4 * i;
        if (ofm_c3d_sample_valid(s)) {
            float y = s[1];
            s[1] = s[2];
            s[2] = -y;
        }
    }
    ofm_c3d_param *p = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    CHECK_MSG(!p || p->type == OFM_C3D_FLOAT, "FORCE_PLATFORM:CORNERS not float: not turned");
    if (p && p->type == OFM_C3D_FLOAT)
        for (size_t i = 0; i + 2 < p->count; i += 3) {
            float *q = (float *)p->data + i, y = q[1];
            q[1] = q[2];
            q[2] = -y;
        }
}

static int str_in(const char *s, const char *const *list)
{
    for (size_t i = 0; list[i]; i++)
        if (strcmp(s, list[i]) == 0)
            return 1;
    return 0;
}

/* A cluster-based marker set's names, as labs without anatomical foot and
 * pelvis names have them (the Kuopio gait dataset: Pelvis1..4, LFoot1..5):
 * LASI, RASI, LPSI, RPSI -> Pelvis1.. (the sacrum's name dropped), each
 * foot's heel, toe and other foot markers -> LFoot1.. / RFoot1.. (heel
 * first, toe second), the ankle -> LTibia1. 0, or -1 out of memory. */
static int cluster_names(ofm_c3d *c)
{
    static const char *const pelvis[] = {"LASI", "RASI", "LPSI", "RPSI", NULL};
    static const char *const sacrum[] = {"SACR", "VSAC", "SACRUM", NULL};
    static const char *const heel[] = {"HEE", "HEEL", "CAL", NULL}, *const toe[] = {"TOE", "TO", NULL};
    static const char *const foot[] = {"MT5", "P5M", "D5M", "P1M", "D1M", "HLX", "CPG", "ST",
                                       "PCA", "LCA", "STL", "MT1", "MT2", "MTH5", NULL};
    int npel = 0, nfoot[2] = {3, 3};
    for (size_t p = 0; p < c->npoints; p++) {
        const char *l = strrchr(c->point_labels[p], ':');
        l = l ? l + 1 : c->point_labels[p];
        char b[64], nw[32] = "";
        size_t k = 0;
        for (; *l && k + 1 < sizeof b; l++)
            if (!strchr("._- ", *l))
                b[k++] = (char)toupper((unsigned char)*l);
        b[k] = '\0';
        const char *r = b + 1;
        int side = b[0] == 'R';
        if (str_in(b, pelvis))
            snprintf(nw, sizeof nw, "Pelvis%d", ++npel);
        else if (str_in(b, sacrum))
            snprintf(nw, sizeof nw, "Unnamed%zu", p);
        else if ((b[0] == 'L' || b[0] == 'R') && b[1] && str_in(r, heel))
            snprintf(nw, sizeof nw, "%cFoot1", b[0]);
        else if ((b[0] == 'L' || b[0] == 'R') && b[1] && str_in(r, toe))
            snprintf(nw, sizeof nw, "%cFoot2", b[0]);
        else if ((b[0] == 'L' || b[0] == 'R') && b[1] && strcmp(r, "ANK") == 0)
            snprintf(nw, sizeof nw, "%cTibia1", b[0]);
        else if ((b[0] == 'L' || b[0] == 'R') && b[1] && str_in(r, foot))
            snprintf(nw, sizeof nw, "%cFoot%d", b[0], nfoot[side]++);
        if (!nw[0])
            continue;
        char *d = malloc(strlen(nw) + 1);
        if (!d)
            return -1;
        memcpy(d, nw, strlen(nw) + 1);
        free(c->point_labels[p]);
        c->point_labels[p] = d;
    }
    return 0;
}

static void move(ofm_c3d *c, float dx, float dy)
{
    for (size_t i = 0; i < c->nframes * c->npoints; i++) {
        float *s = c->points + 4 * i;
        if (ofm_c3d_sample_valid(s)) {
            s[0] += dx;
            s[1] += dy;
        }
    }
    ofm_c3d_param *p = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    CHECK_MSG(!p || p->type == OFM_C3D_FLOAT, "FORCE_PLATFORM:CORNERS not float: not moved");
    if (p && p->type == OFM_C3D_FLOAT)
        for (size_t i = 0; i + 2 < p->count; i += 3) {
            ((float *)p->data)[i] += dx;
            ((float *)p->data)[i + 1] += dy;
        }
}

static int prefix(ofm_c3d *c, const char *pre)
{
    for (size_t p = 0; p < c->npoints; p++) {
        size_t n = strlen(pre) + strlen(c->point_labels[p]) + 1;
        char *s = malloc(n);
        if (!s)
            return -1;
        snprintf(s, n, "%s%s", pre, c->point_labels[p]);
        free(c->point_labels[p]);
        c->point_labels[p] = s;
    }
    return 0;
}

/* Every other frame, at half the rate, the analog samples kept (twice as
 * many per frame). The kept frames keep their times: when first_frame - 1
 * is odd the first frame is dropped so that (first - 1) / rate stays a
 * frame time of the new rate. */
static void halve(ofm_c3d *c)
{
    size_t np = c->npoints, s0 = (size_t)((c->first_frame - 1) & 1);
    size_t m = c->nframes > s0 ? (c->nframes - s0) / 2 : 0;
    for (size_t f = 0; f < m; f++)
        memmove(c->points + f * np * 4, c->points + (2 * f + s0) * np * 4,
                np * 4 * sizeof(float));
    if (c->analog && c->nanalog) {
        size_t per = c->analog_per_frame * c->nanalog;
        memmove(c->analog, c->analog + s0 * per, 2 * m * per * sizeof(double));
    }
    c->first_frame = (c->first_frame - 1 + (long)s0) / 2 + 1;
    c->nframes = m;
    c->point_rate /= 2.0;
    c->analog_per_frame *= 2;
}

/* k times the rate: k - 1 frames interpolated linearly between every two
 * (an invalid sample where either is), the analog samples per frame
 * divided by k (0, or -1 when they do not divide or memory fails). The
 * frames keep their times: the first frame moves to k (first - 1) + 1. */
static int times_k(ofm_c3d *c, size_t k)
{
    size_t np = c->npoints, n = c->nframes;
    if ((c->nanalog && c->analog_per_frame % k) || n < 2)
        return -1;
    size_t m = k * (n - 1) + 1;
    float *pts = malloc(m * np * 4 * sizeof(float));
    if (!pts)
        return -1;
    for (size_t f = 0; f < n; f++)
        memcpy(pts + k * f * np * 4, c->points + f * np * 4, np * 4 * sizeof(float));
    for (size_t f = 0; f + 1 < n; f++)
        for (size_t p = 0; p < np; p++) {
            const float *a = c->points + (f * np + p) * 4, *b = a + np * 4;
            for (size_t j = 1; j < k; j++) {
                float *o = pts + ((k * f + j) * np + p) * 4, w = (float)j / (float)k;
                if (!ofm_c3d_sample_valid(a) || !ofm_c3d_sample_valid(b)) {
                    o[0] = o[1] = o[2] = 0.0f;
                    o[3] = -1.0f;
                } else
                    for (int q = 0; q < 4; q++)
                        o[q] = (1.0f - w) * a[q] + w * b[q];
            }
        }
    free(c->points);
    c->points = pts;
    c->first_frame = (long)k * (c->first_frame - 1) + 1;
    c->nframes = m;
    c->point_rate *= (double)k;
    if (c->nanalog)
        c->analog_per_frame /= k;
    return 0;
}

/* A gap in every point: len frames invalid at a place drawn from the
 * point's index and the trial's length (the same every run); zeros: the
 * gap stored as (0, 0, 0) with a residual of 0, as some writers do. */
static void gaps(ofm_c3d *c, size_t len, int zeros)
{
    size_t n = c->nframes;
    if (n <= len)
        return;
    for (size_t p = 0; p < c->npoints; p++) {
        unsigned long h = 2654435761UL * (unsigned long)(p + 1) + 40503UL * (unsigned long)n;
        h ^= h >> 13;
        h *= 0x5bd1e995UL;
        h ^= h >> 15;
        size_t g0 = (size_t)(h % (unsigned long)(n - len));
        for (size_t f = g0; f < g0 + len; f++) {
            float *o = c->points + (f * c->npoints + p) * 4;
            o[0] = o[1] = o[2] = 0.0f;
            o[3] = zeros ? 0.0f : -1.0f;
        }
    }
}

/* White noise of SD sd mm on every coordinate of every valid sample: the
 * sum of 12 uniform numbers of a fixed 64-bit linear congruential
 * sequence, less 6 (the same every run). */
static void noise(ofm_c3d *c, double sd)
{
    unsigned long long h = 12345u;
    size_t cnt = c->nframes * c->npoints;
    for (size_t i = 0; i < cnt; i++) {
        float *o = c->points + i * 4;
        if (!ofm_c3d_sample_valid(o))
            continue;
        for (int k = 0; k < 3; k++) {
            double u = 0.0;
            for (int j = 0; j < 12; j++) {
                h = h * 6364136223846793005ull + 1442695040888963407ull;
                u += (double)(h >> 11) / 9007199254740992.0;
            }
            o[k] += (float)((u - 6.0) * sd);
        }
    }
}

/* One valid sample in a hundred moved 100 mm along one axis (a ghost or a
 * swapped marker for a frame), drawn as noise() draws. */
static void spikes(ofm_c3d *c)
{
    unsigned long long h = 99u;
    size_t cnt = c->nframes * c->npoints;
    for (size_t i = 0; i < cnt; i++) {
        h = h * 6364136223846793005ull + 1442695040888963407ull;
        float *o = c->points + i * 4;
        if ((double)(h >> 11) / 9007199254740992.0 >= 0.01 || !ofm_c3d_sample_valid(o))
            continue;
        h = h * 6364136223846793005ull + 1442695040888963407ull;
        o[(h >> 20) % 3] += ((h >> 40) & 1) ? 100.0f : -100.0f;
    }
}

/* Every left point swapped with the right one of its name (subject prefix
 * aside: "LHEE" and "RHEE") for 0.05 s every 0.6 s, as a labelling error
 * swaps them; the places drawn from the point's index. */
static void swaps(ofm_c3d *c)
{
    size_t len = (size_t)lround(0.05 * c->point_rate), every = (size_t)lround(0.6 * c->point_rate);
    if (len < 1)
        len = 1;
    for (size_t p = 0; p < c->npoints; p++) {
        const char *a = strrchr(c->point_labels[p], ':');
        a = a ? a + 1 : c->point_labels[p];
        if (a[0] != 'L')
            continue;
        for (size_t q = 0; q < c->npoints; q++) {
            const char *b = strrchr(c->point_labels[q], ':');
            b = b ? b + 1 : c->point_labels[q];
            if (b[0] != 'R' || strcmp(a + 1, b + 1) != 0)
                continue;
            for (size_t f0 = every / 2 + p % 23; f0 + len < c->nframes; f0 += every)
                for (size_t f = f0; f < f0 + len; f++) {
                    float t[4], *x = c->points + (f * c->npoints + p) * 4,
                                *y = c->points + (f * c->npoints + q) * 4;
                    memcpy(t, x, sizeof t);
                    memcpy(x, y, sizeof t);
                    memcpy(y, t, sizeof t);
                }
        }
    }
}

/* Trial path as variant v, its events removed; NULL when it cannot be read
 * (or v is half rate and the trial is below 100 Hz). */
static ofm_c3d *variant(const char *path, int v)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(path, &c, &err)) {
        CHECK_MSG(0, "%s: %s", path, err.msg);
        return NULL;
    }
    int rc = 0;
    switch (v) {
    case V_ROT90:
        rotate(c, 90);
        break;
    case V_ROT180:
        rotate(c, 180);
        break;
    case V_ROT270:
        rotate(c, 270);
        break;
    case V_ROT37:
        rotate(c, 37);
        break;
    case V_MOVED: /* the lab's origin elsewhere: markers and plates 4 m away */
        move(c, 3000.0f, -2500.0f);
        break;
    case V_PREFIX:
        rc = prefix(c, "Subj:");
        break;
    case V_FIRST1000:
        c->first_frame += 1000;
        break;
    case V_METRES:
        rc = test_c3d_rescale(c, 0.001, "m", &err);
        break;
    case V_YUP:
        y_up(c);
        break;
    case V_CLUSTERS:
        rc = cluster_names(c);
        break;
    case V_HALF:
        if (c->point_rate < 100.0) {
            ofm_c3d_free(c);
            return NULL;
        }
        halve(c);
        break;
    case V_DOUBLE:
    case V_TRIPLE: {
        size_t k = v == V_DOUBLE ? 2 : 3;
        if (c->nanalog && c->analog_per_frame % k) {
            ofm_c3d_free(c);
            return NULL;
        }
        rc = times_k(c, k);
        break;
    }
    case V_GAPS:
        gaps(c, (size_t)(GAP_S * c->point_rate + 0.5), 0);
        break;
    case V_GAPS2:
    case V_ZEROS:
        gaps(c, (size_t)(2 * GAP_S * c->point_rate + 0.5), v == V_ZEROS);
        break;
    case V_NOISE:
        noise(c, 1.0);
        break;
    case V_SPIKES:
        spikes(c);
        break;
    case V_SWAPS:
        swaps(c);
        break;
    default:
        break;
    }
    ofm_events none;
    ofm_events_init(&none);
    CHECK_MSG(rc == 0 && ofm_events_write(c, &none, &err) == 0, "%s: variant %s", path,
              vnames[v]);
    return c;
}

/* ---- comparing ------------------------------------------------------------------ */

/* Scored against the lab's events (else compared with the trial's events
 * as recorded, or for V_ZEROS with V_GAPS2's). */
static int is_rated(int v)
{
    return v == V_PLAIN || v == V_HALF || v == V_DOUBLE || v == V_TRIPLE || v == V_GAPS ||
           v == V_NOISE || v == V_SPIKES || v == V_SWAPS || v == V_GAPS2 || v == V_CLUSTERS;
}

/* How far b (of a variant whose frames are moved by shift) is from a's
 * events: the largest frame difference of events paired in order, 1e9 when
 * the lists differ in number or in an event's side, kind or source. */
static long frames_apart(const ofm_events *a, const ofm_events *b, long shift, double dt,
                         double *tworst)
{
    if (a->n != b->n)
        return 1000000000L;
    long worst = 0;
    for (size_t i = 0; i < a->n; i++) {
        const ofm_event *x = &a->ev[i], *y = &b->ev[i];
        if (x->context != y->context || ofm_event_kind_of(x) != ofm_event_kind_of(y) ||
            x->source != y->source)
            return 1000000000L;
        long d = labs(y->frame - shift - x->frame);
        double e = fabs(y->time - dt - x->time);
        if (e > *tworst)
            *tworst = e;
        if (d > worst)
            worst = d;
    }
    return worst;
}

/* The lab's events of t as seen in a variant whose capture starts dt later
 * (the first frame moved) — for scoring. */
static trial shifted(const trial *t, double dt, double dframes)
{
    trial s = *t;
    for (size_t i = 0; i < s.nev; i++)
        s.ev[i].time += dt;
    s.first += dframes;
    s.last += dframes;
    return s;
}

static void print_pooled(const char *name, const stats *s, size_t changed, size_t over1,
                         size_t ntrials)
{
    printf("  %-20s FS %5.1f (%+5.1f) ms  FO %5.1f (%+5.1f) ms  found %5.1f %% (inside %5.1f %%)"
           "  extra %4.1f %%  changed %zu (> 1 frame %zu) of %zu\n",
           name, mean_ms(s, 0), bias_ms(s, 0), mean_ms(s, 1), bias_ms(s, 1),
           pct(s->found, s->nlab), pct(s->found_in, s->nlab_in), pct(s->extra, s->ndet), changed,
           over1, ntrials);
}

/* ---- the level reached at other rates ---------------------------------------------- */

/* Measured (docs/gait.md; OFM_EVENTS_VARIANTS=1 prints it): the pooled
 * score of the half-rate variant (all 33 trials are 100 Hz or more: 50
 * and 60 Hz), the double-rate one (the 32 trials without analog data or
 * with an even number of analog samples per frame: 200 Hz) and the
 * triple-rate one (15 trials: 300 and 360 Hz), and the 0.1 s gaps, 1 mm
 * noise, 100 mm spikes, L/R swaps, 0.2 s gaps and cluster names ones
 * (33 trials), auto
 * and kinematic.
 * Guard: FS/FO
 * mean |error| may grow by RATE_MARGIN_MS, found (inside) fall and extra
 * rise by one event's share. */
typedef struct rate_level {
    int method, variant;
    double fs, fo, found_in, extra;
} rate_level;

#define RATE_MARGIN_MS 1.0

static const rate_level RATE_LEVELS[] = {
    {0, V_HALF, 11.6, 7.2, 98.0, 1.2},
    {1, V_HALF, 13.0, 9.0, 98.0, 1.2},
    {0, V_DOUBLE, 9.2, 7.2, 98.3, 0.8},
    {1, V_DOUBLE, 9.9, 9.2, 98.3, 0.8},
    {0, V_TRIPLE, 11.9, 8.7, 100.0, 0.0},
    {1, V_TRIPLE, 12.1, 9.2, 100.0, 0.0},
    {0, V_GAPS, 9.2, 7.2, 98.4, 0.8},
    {1, V_GAPS, 9.7, 9.1, 98.4, 0.8},
    {0, V_NOISE, 10.5, 6.8, 98.4, 0.8},
    {1, V_NOISE, 10.8, 9.0, 98.4, 0.8},
    {0, V_SPIKES, 9.2, 7.1, 98.4, 0.8},
    {1, V_SPIKES, 9.7, 9.1, 98.4, 0.8},
    {0, V_SWAPS, 9.7, 7.5, 98.4, 0.8},
    {1, V_SWAPS, 10.5, 9.0, 98.4, 0.8},
    {0, V_GAPS2, 9.6, 7.1, 94.4, 1.2},
    {1, V_GAPS2, 10.1, 9.4, 93.3, 1.2},
    {0, V_CLUSTERS, 9.2, 9.4, 97.2, 0.4},
    {1, V_CLUSTERS, 9.4, 8.7, 97.2, 0.4},
};

int main(int argc, char **argv)
{
    char dir[4096];
    size_t nt = 0;
    trial *tr = lab_trials_load(dir, sizeof dir, &nt);
    if (!tr)
        return test_finish();
    const char *only = argc > 1 ? argv[1] : NULL;
    const char *venv = getenv("OFM_EVENTS_VARIANTS");
    int report = venv && *venv ? atoi(venv) : 0;

    stats pooled[NMETHODS][NV], base_of[NMETHODS][NV];
    size_t changed[NMETHODS][NV], over1[NMETHODS][NV], ntr[NV];
    memset(pooled, 0, sizeof pooled);
    memset(base_of, 0, sizeof base_of);
    memset(changed, 0, sizeof changed);
    memset(over1, 0, sizeof over1);
    memset(ntr, 0, sizeof ntr);
    double tdiff[NMETHODS][NV];
    memset(tdiff, 0, sizeof tdiff);
    for (size_t i = 0; i < nt; i++) {
        const trial *t = &tr[i];
        if (only && !strstr(t->name, only))
            continue;
        char path[4400];
        snprintf(path, sizeof path, "%s/%s", dir, t->name);
        ofm_events base[NMETHODS], gapped[NMETHODS];
        stats plain[NMETHODS];
        memset(plain, 0, sizeof plain);
        for (int m = 0; m < NMETHODS; m++) {
            ofm_events_init(&base[m]);
            ofm_events_init(&gapped[m]);
        }
        for (int v = 0; v < NV; v++) {
            ofm_c3d *c = variant(path, v);
            if (!c)
                continue;
            ntr[v]++;
            long shift = v == V_FIRST1000 ? 1000 : 0;
            trial lab = v == V_FIRST1000 ? shifted(t, 1000.0 / c->point_rate, 1000.0) : *t;
            if (v == V_HALF || v == V_DOUBLE || v == V_TRIPLE) { /* frame numbers at the new rate */
                lab.rate = c->point_rate;
                lab.first = (double)c->first_frame;
                lab.last = (double)(c->first_frame + (long)c->nframes - 1);
            }
            for (int m = 0; m < NMETHODS; m++) {
                ofm_events det, plate;
                ofm_error err;
                ofm_events_init(&det);
                ofm_events_init(&plate);
                int rc = ofm_events_detect(c, methods[m], &det, NULL, &err);
                CHECK_MSG(rc == 0, "%s %s %s: %s", t->name, vnames[v], mnames[m],
                          rc ? err.msg : "");
                if (ofm_events_detect(c, OFM_DETECT_FORCE, &plate, NULL, &err))
                    ofm_events_free(&plate);
                int rated = is_rated(v);
                stats s = score(&lab, &det, &plate, report > 2 && rated);
                s.failed = rc != 0;
                if (report > 1 && rated)
                    printf("    %-9s %-12s %-44s FS %5.1f (%+5.1f) FO %5.1f (%+5.1f) found %zu/%zu "
                           "extra %zu plates %zu/%zu\n", mnames[m], vnames[v], t->name,
                           mean_ms(&s, 0), bias_ms(&s, 0), mean_ms(&s, 1), bias_ms(&s, 1),
                           s.found, s.nlab, s.extra, s.pn[0], s.pn[1]);
                add(&pooled[m][v], &s);
                if (v == V_PLAIN)
                    plain[m] = s;
                add(&base_of[m][v], &plain[m]); /* the same trials as recorded */
                /* a finer camera, or gaps the detector bridges, lose none
                 * of the lab's events the trial as recorded finds (inside
                 * the trial) */
                if (v == V_DOUBLE || v == V_TRIPLE || v == V_GAPS)
                    CHECK_MSG(s.found_in >= plain[m].found_in,
                              "%s %s %s: %zu of the lab's events found, %zu as recorded",
                              t->name, vnames[v], mnames[m], s.found_in, plain[m].found_in);
                if (v == V_PLAIN || v == V_GAPS2) {
                    *(v == V_PLAIN ? &base[m] : &gapped[m]) = det;
                    ofm_events_init(&det);
                } else if (!rated) {
                    /* the gaps as zeros: the events of the same gaps
                     * stored as invalid */
                    long d = frames_apart(v == V_ZEROS ? &gapped[m] : &base[m], &det, shift,
                                          (double)shift / c->point_rate, &tdiff[m][v]);
                    changed[m][v] += d > 0;
                    over1[m][v] += d > 1;
                    if (d > 0 && report)
                        printf("    %s %s %s: events differ (%s)\n", t->name, vnames[v],
                               mnames[m], d >= 1000000000L ? "not the same events"
                                                           : "frames");
                    /* the lab's axes, names and numbering change nothing */
                    CHECK_MSG(d == 0, "%s %s %s: events differ from the trial's %s "
                              "(%ld frames)", t->name, vnames[v], mnames[m],
                              v == V_ZEROS ? "with the gaps invalid" : "as recorded", d);
                }
                ofm_events_free(&det);
                ofm_events_free(&plate);
            }
            ofm_c3d_free(c);
        }
        for (int m = 0; m < NMETHODS; m++) {
            ofm_events_free(&base[m]);
            ofm_events_free(&gapped[m]);
        }
    }
    for (int m = 0; m < NMETHODS; m++) {
        printf("== %s, pooled over the trials\n", mnames[m]);
        for (int v = 0; v < NV; v++) {
            print_pooled(vnames[v], &pooled[m][v], changed[m][v], over1[m][v], ntr[v]);
            int rated = is_rated(v);
            if (!rated)
                printf("  %-20s largest time difference %.3g ms\n", "", 1000.0 * tdiff[m][v]);
            if (v == V_HALF || v == V_DOUBLE || v == V_TRIPLE) /* a subset's own */
                print_pooled("  (as recorded)", &base_of[m][v], 0, 0, ntr[v]);
        }
    }
    free(tr);
    if (only) /* a subset: the levels are the whole set's */
        return test_finish();
    for (size_t i = 0; i < sizeof RATE_LEVELS / sizeof RATE_LEVELS[0]; i++) {
        const rate_level *lv = &RATE_LEVELS[i];
        const stats *s = &pooled[lv->method][lv->variant];
        const char *mn = mnames[lv->method], *vn = vnames[lv->variant];
        CHECK_MSG(s->runs > 0 && s->failed == 0, "%s %s: %zu runs, %zu failed", mn, vn,
                  s->runs, s->failed);
        CHECK_MSG(mean_ms(s, 0) <= lv->fs + RATE_MARGIN_MS,
                  "%s %s: FS %.1f ms (reached %.1f + %.1f)", mn, vn, mean_ms(s, 0), lv->fs,
                  RATE_MARGIN_MS);
        CHECK_MSG(mean_ms(s, 1) <= lv->fo + RATE_MARGIN_MS,
                  "%s %s: FO %.1f ms (reached %.1f + %.1f)", mn, vn, mean_ms(s, 1), lv->fo,
                  RATE_MARGIN_MS);
        CHECK_MSG(pct(s->found_in, s->nlab_in) >= lv->found_in - pct(1, s->nlab_in) - 1e-9,
                  "%s %s: found %.1f %% (reached %.1f - %.1f)", mn, vn,
                  pct(s->found_in, s->nlab_in), lv->found_in, pct(1, s->nlab_in));
        CHECK_MSG(pct(s->extra, s->ndet) <= lv->extra + pct(1, s->ndet) + 1e-9,
                  "%s %s: extra %.1f %% (reached %.1f + %.1f)", mn, vn, pct(s->extra, s->ndet),
                  lv->extra, pct(1, s->ndet));
    }
    return test_finish();
}
