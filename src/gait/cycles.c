/* cycles.c — gait cycles, discrete values and means (see ofm/cycles.h). */
#include "ofm/cycles.h"

#include "gait/gait_events.h"
#include "gait/gait_stats.h"
#include "util/csv.h"
#include "util/outfile.h"
#include "ofm/compare.h"
#include "util/text.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const channel_names[OFM_CYCLE_NCHANNELS] = {
    "TIBA", "HFTBA", "FFTBA", "FFHFA", "HXFFA",
    "FETBA", "HFTFL", "WFTBA", "ArchHeightIndex",
    /* Plug-in Gait's lower body (ofm/pig.h), after the OFM's so that a
     * trial without them gives the files it gave before */
    "PelvisAngles", "HipAngles", "KneeAngles", "AnkleAngles",
    "FootProgressAngles",
    /* Plug-in Gait's kinetics (docs/kinetics.md), after the angles for the
     * same reason: per kg, N.mm/kg and W/kg as the file stores them */
    "HipMoment", "KneeMoment", "AnkleMoment", "HipPower", "KneePower",
    "AnklePower",
    /* the ground reaction in % body weight, Vicon's progression frame */
    "NormalisedGRF"};

enum { CH_GROUND = OFM_CYCLE_NCHANNELS - 1 }; /* NormalisedGRF */

/* Plug-in Gait's moments and powers (HipMoment ... AnklePower). Vicon's
 * kinetics begin a frame or two after a plate's foot strike (where the
 * plate's load starts) and end where the next contact lands off the
 * plates, so a cycle cut from a strike on a plate lacks values at its two
 * ends only. Those edge frames, within KIN_EDGE of the cycle from either
 * end, stay without a value, and the cycle still counts (ofm/cycles.h). */
#define KIN_EDGE 0.05

static int kin_channel(size_t ch)
{
    return ch < OFM_CYCLE_NCHANNELS &&
           (strstr(channel_names[ch], "Moment") || strstr(channel_names[ch], "Power"));
}

/* The edge frames or points a cycle of n intervals may lack at either end. */
static long kin_edge(long n)
{
    return (long)floor(KIN_EDGE * (double)n);
}

static const char *const discrete_names[OFM_DISC_N] = {
    "at_foot_strike", "at_foot_off", "stance_min", "stance_max",
    "stance_range", "swing_min", "swing_max", "swing_range"};

const char *ofm_cycle_channel_name(size_t ch)
{
    return ch < OFM_CYCLE_NCHANNELS ? channel_names[ch] : "";
}

long ofm_cycle_channel_index(const char *name)
{
    for (size_t i = 0; i < OFM_CYCLE_NCHANNELS; i++)
        if (strcmp(name, channel_names[i]) == 0)
            return (long)i;
    return -1;
}

const char *ofm_discrete_name(int d)
{
    return d >= 0 && d < OFM_DISC_N ? discrete_names[d] : "";
}

/* ---- the set ----------------------------------------------------------- */

ofm_cycles *ofm_cycles_new(size_t npoints, ofm_error *err)
{
    if (npoints == 0)
        npoints = OFM_CYCLE_POINTS;
    if (npoints < 2 || npoints > OFM_CYCLE_MAX_POINTS) {
        ofm_error_set(err, OFM_EUSAGE,
                      "points per cycle must be 2 to %d, not %zu",
                      OFM_CYCLE_MAX_POINTS, npoints);
        return NULL;
    }
    ofm_cycles *s = calloc(1, sizeof *s);
    if (!s) {
        ofm_error_set(err, OFM_ENOMEM, "out of memory");
        return NULL;
    }
    s->npoints = npoints;
    return s;
}

static void free_means(ofm_cycles *s)
{
    for (int side = 0; side < 2; side++) {
        free(s->mean[side]);
        free(s->sd[side]);
        free(s->disc_mean[side]);
        free(s->disc_sd[side]);
        s->mean[side] = s->sd[side] = NULL;
        s->disc_mean[side] = s->disc_sd[side] = NULL;
    }
    free(s->excluded);
    s->excluded = NULL;
    s->nexcluded = s->cap_excluded = 0;
}

void ofm_cycles_free(ofm_cycles *s)
{
    if (!s)
        return;
    for (size_t i = 0; i < s->ncycles; i++) {
        free(s->cycles[i].curve);
        free(s->cycles[i].discrete);
    }
    free(s->cycles);
    for (size_t t = 0; t < s->ntrials; t++)
        ofm_quality_free(s->trials[t].quality);
    free(s->trials);
    free_means(s);
    free(s);
}

/* Grow *arr (of *cap elements of size sz) to hold n + 1. */
static int grow(void **arr, size_t *cap, size_t n, size_t sz, ofm_error *err)
{
    if (n < *cap)
        return OFM_OK;
    size_t nc = *cap ? *cap * 2 : 8;
    void *p = realloc(*arr, nc * sz);
    if (!p)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    *arr = p;
    *cap = nc;
    return OFM_OK;
}

int ofm_cycles_has_channel(const ofm_cycles *s, size_t ch)
{
    for (size_t t = 0; t < s->ntrials; t++)
        if (s->trials[t].has_channel[0][ch] || s->trials[t].has_channel[1][ch])
            return 1;
    return 0;
}

/* ---- one cycle ---------------------------------------------------------- */

/* Sample of component comp at fractional frame index t (0-based in the
 * trial): linear in time between the two neighbouring frames, NaN when
 * either is invalid. */
static double sample_at(const double *xyz, size_t nframes, double t, int comp)
{
    double fl = floor(t);
    long i = (long)fl;
    double frac = t - fl;
    if (i < 0 || (size_t)i >= nframes)
        return NAN;
    double a = xyz[(size_t)i * 3 + comp];
    if (frac < 1e-9)
        return a;
    if ((size_t)i + 1 >= nframes)
        return NAN;
    double b = xyz[((size_t)i + 1) * 3 + comp];
    if (isnan(a) || isnan(b))
        return NAN;
    return a + (b - a) * frac;
}

/* min, max, range of component comp over frame indices [i0, i1]; NaN when
 * any of them is invalid but the first `lead` or last `trail` (edge frames
 * without a value, skipped). */
static void span_stats(const double *xyz, long i0, long i1, int comp, long lead,
                       long trail, double out[3])
{
    double lo = INFINITY, hi = -INFINITY;
    while (lead > 0 && i0 < i1 && isnan(xyz[(size_t)i0 * 3 + comp])) {
        i0++;
        lead--;
    }
    while (trail > 0 && i1 > i0 && isnan(xyz[(size_t)i1 * 3 + comp])) {
        i1--;
        trail--;
    }
    for (long i = i0; i <= i1; i++) {
        double v = xyz[(size_t)i * 3 + comp];
        if (isnan(v)) {
            out[0] = out[1] = out[2] = NAN;
            return;
        }
        lo = v < lo ? v : lo;
        hi = v > hi ? v : hi;
    }
    out[0] = lo;
    out[1] = hi;
    out[2] = hi - lo;
}

static void cycle_values(ofm_cycle *cy, size_t npoints, const double *xyz,
                         size_t ch, long first_frame, size_t nframes)
{
    long i0 = cy->strike - first_frame, i1 = cy->next_strike - first_frame;
    long io = cy->foot_off >= 0 ? cy->foot_off - first_frame : -1;
    long edge = kin_channel(ch) ? kin_edge(i1 - i0) : 0;
    for (int comp = 0; comp < 3; comp++) {
        double *curve = cy->curve + (ch * 3 + (size_t)comp) * npoints;
        double *d = cy->discrete + (ch * 3 + (size_t)comp) * OFM_DISC_N;
        for (int k = 0; k < OFM_DISC_N; k++)
            d[k] = NAN;
        if (!xyz) {
            for (size_t p = 0; p < npoints; p++)
                curve[p] = NAN;
            continue;
        }
        for (size_t p = 0; p < npoints; p++) {
            /* the last point is the next strike's frame exactly */
            double t = p + 1 == npoints
                           ? (double)i1
                           : (double)i0 + (double)p * (double)(i1 - i0) /
                                              (double)(npoints - 1);
            curve[p] = sample_at(xyz, nframes, t, comp);
        }
        d[OFM_DISC_AT_STRIKE] = xyz[(size_t)i0 * 3 + comp];
        if (io >= 0) {
            d[OFM_DISC_AT_OFF] = xyz[(size_t)io * 3 + comp];
            span_stats(xyz, i0, io, comp, edge, 0, d + OFM_DISC_STANCE_MIN);
            span_stats(xyz, io, i1, comp, 0, edge, d + OFM_DISC_SWING_MIN);
        }
    }
}

/* ---- adding trials ------------------------------------------------------ */

/* The ground reaction of one cycle, frames i0 (strike) to i1 (next strike),
 * io the foot off (-1: none), into buf (nframes * 3, a copy of xyz): Vicon
 * leaves it invalid wherever no plate carries the foot, which in swing and
 * at the strike frame (the plate's load starts a frame after the event) is
 * no load: 0 there. An invalid frame strictly inside the stance stays
 * invalid (the foot was off the plates): the cycle leaves the mean. */
static const double *ground_cycle(const double *xyz, size_t nframes, long i0,
                                  long i1, long io, double *buf)
{
    memcpy(buf, xyz, nframes * 3 * sizeof *buf);
    for (long i = i0; i <= i1; i++) {
        double *v = buf + (size_t)i * 3;
        if (!(isnan(v[0]) || isnan(v[1]) || isnan(v[2])))
            continue;
        if (i == i0 || i == i1 || (io >= 0 && i >= io))
            v[0] = v[1] = v[2] = 0.0;
    }
    return buf;
}

int ofm_cycles_add_trial(ofm_cycles *s, const ofm_cycle_trial *info,
                         const double *const channels[2][OFM_CYCLE_NCHANNELS],
                         const long *const strikes[2], const size_t nstrikes[2],
                         const long *const offs[2], const size_t noffs[2],
                         ofm_error *err)
{
    if (!(info->rate > 0.0) || !isfinite(info->rate))
        return ofm_error_set(err, OFM_EFORMAT, "%s: frame rate %g is not "
                             "positive", info->name, info->rate);
    /* the OFM's version: the recorded one; without a record v1.0 (Vicon's
     * plug-in) when the trial has an OFM channel; none (0) for a trial of
     * Plug-in Gait alone, which then mixes with trials of either version */
    int has_ofm = 0;
    for (int side = 0; side < 2; side++)
        for (size_t ch = 0; ch < OFM_CYCLE_OFM_CHANNELS; ch++)
            has_ofm |= channels[side][ch] != NULL;
    ofm_version v = info->version ? info->version : has_ofm ? OFM_V1_0 : (ofm_version)0;
    if (v && s->version && v != s->version)
        return ofm_error_set(err, OFM_EUSAGE,
                             "%s: model v%s, but the trials before it are "
                             "v%s; give trials of one version",
                             info->name, v == OFM_V1_1 ? "1.1" : "1.0",
                             s->version == OFM_V1_1 ? "1.1" : "1.0");
    int rc = grow((void **)&s->trials, &s->cap_trials, s->ntrials,
                  sizeof *s->trials, err);
    if (rc)
        return rc;
    size_t t = s->ntrials;
    ofm_cycle_trial *tr = &s->trials[t];
    *tr = *info;
    tr->version = v;
    tr->quality = NULL;
    for (int side = 0; side < 2; side++)
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
            const double *x = channels[side][ch];
            tr->has_channel[side][ch] = x != NULL;
            tr->invalid[side][ch] = 0;
            if (!x)
                continue;
            for (size_t f = 0; f < info->nframes; f++)
                tr->invalid[side][ch] += isnan(x[f * 3]) || isnan(x[f * 3 + 1]) ||
                                         isnan(x[f * 3 + 2]);
        }
    if (v)
        s->version = v;
    s->ntrials++;

    /* the ground reaction channel, filled per cycle (ground_cycle) */
    double *ground = NULL;
    if (channels[0][CH_GROUND] || channels[1][CH_GROUND]) {
        ground = malloc(info->nframes * 3 * sizeof *ground);
        if (!ground)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    long last = info->first_frame + (long)info->nframes - 1;
    size_t per = OFM_CYCLE_NCHANNELS * 3;
    for (int side = 0; side < 2; side++) {
        int number = 0;
        for (size_t k = 0; k + 1 < nstrikes[side]; k++) {
            long a = strikes[side][k], b = strikes[side][k + 1];
            if (a < info->first_frame || b > last || b <= a)
                continue;
            /* bounded memory: the curves of all cycles within 1 GiB */
            if ((double)(s->ncycles + 1) * (double)(per * s->npoints) * 8.0 >
                (double)(1u << 30)) {
                rc = ofm_error_set(err, OFM_EUSAGE,
                                   "%s: more than 1 GiB of cycle curves "
                                   "(%zu cycles of %zu points); give fewer "
                                   "trials or --points", info->name,
                                   s->ncycles + 1, s->npoints);
                goto done;
            }
            rc = grow((void **)&s->cycles, &s->cap_cycles, s->ncycles,
                      sizeof *s->cycles, err);
            if (rc)
                goto done;
            ofm_cycle *cy = &s->cycles[s->ncycles];
            memset(cy, 0, sizeof *cy);
            cy->curve = malloc(per * s->npoints * sizeof *cy->curve);
            cy->discrete = malloc(per * OFM_DISC_N * sizeof *cy->discrete);
            if (!cy->curve || !cy->discrete) {
                free(cy->curve);
                free(cy->discrete);
                rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
                goto done;
            }
            cy->trial = t;
            cy->side = side;
            cy->number = ++number;
            cy->strike = a;
            cy->next_strike = b;
            cy->foot_off = -1;
            for (size_t j = 0; j < noffs[side]; j++)
                if (offs[side][j] > a && offs[side][j] < b) {
                    cy->foot_off = offs[side][j];
                    break;
                }
            cy->stride_time = (double)(b - a) / info->rate;
            cy->cadence = 120.0 / cy->stride_time;
            cy->foot_off_pct = cy->foot_off >= 0
                                   ? 100.0 * (double)(cy->foot_off - a) /
                                         (double)(b - a)
                                   : NAN;
            cy->stance_pct = cy->foot_off_pct;
            for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
                const double *x = channels[side][ch];
                if (x && ch == CH_GROUND) {
                    long f0 = info->first_frame;
                    x = ground_cycle(x, info->nframes, a - f0, b - f0,
                                     cy->foot_off >= 0 ? cy->foot_off - f0 : -1,
                                     ground);
                }
                cycle_values(cy, s->npoints, x, ch, info->first_frame,
                             info->nframes);
            }
            s->ncycles++;
        }
    }
done:
    free(ground);
    return rc;
}

ofm_version ofm_file_version(const ofm_c3d *c)
{
    double v;
    char buf[32];
    if (ofm_c3d_param_number(c, "PROCESSING", "OFMVersion", 0, &v) == 0) {
        if (v > 1.05 && v < 1.15)
            return OFM_V1_1;
        if (v > 0.95 && v <= 1.05)
            return OFM_V1_0;
        if (v == 11.0)
            return OFM_V1_1;
        if (v == 10.0)
            return OFM_V1_0;
    }
    if (ofm_c3d_param_string(c, "PROCESSING", "OFMVersion", 0, buf,
                             sizeof buf) == 0) {
        if (strstr(buf, "1.1"))
            return OFM_V1_1;
        if (strstr(buf, "1.0"))
            return OFM_V1_0;
    }
    return 0;
}

/* The model options a processed file records, as one line. */
static void file_options(const ofm_c3d *c, char *out, size_t size)
{
    static const char *const names[] = {
        "OFMReplace4", "OFMSingleTibia", "OFMNewHindFootFlat", "OFMNewHallux",
        "OFMGapFill", "LHindFootFlat", "RHindFootFlat", "LUseFloorFF",
        "RUseFloorFF", "MarkerDiameter"};
    size_t len = 0;
    out[0] = '\0';
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        double v;
        if (ofm_c3d_param_number(c, "PROCESSING", names[i], 0, &v) != 0)
            continue;
        const char *n = names[i];
        if (strncmp(n, "OFM", 3) == 0)
            n += 3;
        int w = snprintf(out + len, size - len, "%s%s=%g", len ? " " : "", n,
                         v);
        if (w < 0 || (size_t)w >= size - len)
            break;
        len += (size_t)w;
    }
}

int ofm_cycles_add_c3d(ofm_cycles *s, const ofm_c3d *c, const char *name,
                       ofm_error *err)
{
    ofm_cycle_trial info;
    memset(&info, 0, sizeof info);
    snprintf(info.name, sizeof info.name, "%s", name ? name : "trial");
    if (ofm_c3d_param_string(c, "SUBJECTS", "NAMES", 0, info.subject,
                             sizeof info.subject) != 0)
        info.subject[0] = '\0';
    info.version = ofm_file_version(c);
    file_options(c, info.options, sizeof info.options);
    info.first_frame = c->first_frame;
    info.nframes = c->nframes;
    info.rate = c->point_rate;

    double *ch[2][OFM_CYCLE_NCHANNELS];
    memset(ch, 0, sizeof ch);
    int rc = OFM_OK, any = 0;
    for (int side = 0; side < 2 && rc == OFM_OK; side++)
        for (size_t k = 0; k < OFM_CYCLE_NCHANNELS; k++) {
            char label[48];
            snprintf(label, sizeof label, "%c%s", side == OFM_LEFT ? 'L' : 'R',
                     channel_names[k]);
            if (ofm_c3d_channel_index(c, label) < 0)
                continue;
            ch[side][k] = ofm_c3d_channel(c, label, err);
            if (!ch[side][k]) {
                rc = err ? err->code : OFM_ENOMEM;
                break;
            }
            any = 1;
        }
    gait_frames ev;
    memset(&ev, 0, sizeof ev);
    if (rc == OFM_OK && !any)
        rc = ofm_error_set(err, OFM_EMODEL,
                           "%s: no OFM or Plug-in Gait angle channels (LTIBA, "
                           "RHFTBA, LKneeAngles, ...); "
                           "is it a processed trial?", info.name);
    if (rc == OFM_OK)
        rc = gait_frames_read(c, &ev, err);
    if (rc == OFM_OK) {
        const double *const(*cc)[OFM_CYCLE_NCHANNELS] =
            (const double *const(*)[OFM_CYCLE_NCHANNELS])ch;
        const long *const st[2] = {ev.strike[0], ev.strike[1]};
        const long *const of[2] = {ev.off[0], ev.off[1]};
        rc = ofm_cycles_add_trial(s, &info, cc, st, ev.nstrike, of, ev.noff,
                                  err);
        /* the data quality the file records, when it records it */
        ofm_quality *q = NULL;
        ofm_error qerr;
        if (rc == OFM_OK &&
            ofm_quality_from_c3d(c, info.name, &q, &qerr) == OFM_OK)
            s->trials[s->ntrials - 1].quality = q;
    }
    if (rc != OFM_OK && err && strncmp(err->msg, info.name, strlen(info.name)))
        ofm_error_prefix(err, "%s: ", info.name);
    gait_frames_free(&ev);
    for (int side = 0; side < 2; side++)
        for (size_t k = 0; k < OFM_CYCLE_NCHANNELS; k++)
            free(ch[side][k]);
    return rc;
}

/* ---- means -------------------------------------------------------------- */

static int add_exclusion(ofm_cycles *s, size_t cycle, size_t ch,
                         const char *reason, ofm_error *err)
{
    int rc = grow((void **)&s->excluded, &s->cap_excluded, s->nexcluded,
                  sizeof *s->excluded, err);
    if (rc)
        return rc;
    ofm_cycle_exclusion *x = &s->excluded[s->nexcluded++];
    x->cycle = cycle;
    x->channel = ch;
    snprintf(x->reason, sizeof x->reason, "%s", reason);
    return OFM_OK;
}

/* A stride time a person walks with (docs/gait.md): cadence 20 to 300
 * steps/min. Outside it, two foot strikes in a row are not a gait cycle
 * (an event set twice, a lost one) and the cycle would drag the means. */
static const double STRIDE_MIN_S = 0.4, STRIDE_MAX_S = 6.0;

int gait_stride_plausible(const ofm_cycle *cy)
{
    return cy->stride_time >= STRIDE_MIN_S && cy->stride_time <= STRIDE_MAX_S;
}

int gait_cycle_usable(const ofm_cycles *s, size_t i, size_t ch, char *why, size_t size)
{
    const ofm_cycle *cy = &s->cycles[i];
    size_t np = s->npoints;
    if (!gait_stride_plausible(cy)) {
        snprintf(why, size, "stride %.3g s (cadence %.3g steps/min): outside %g-%g s, not "
                 "a gait cycle", cy->stride_time, cy->cadence, STRIDE_MIN_S, STRIDE_MAX_S);
        return 0;
    }
    if (!s->trials[cy->trial].has_channel[cy->side][ch]) {
        snprintf(why, size, "channel absent from the trial");
        return 0;
    }
    size_t bad = 0, lead = 0, trail = 0;
    for (size_t p = 0; p < np; p++) {
        int inv = 0;
        /* != 0: isnan() is any nonzero (MinGW's gives -1) */
        for (int comp = 0; comp < 3; comp++)
            inv |= isnan(cy->curve[(ch * 3 + (size_t)comp) * np + p]) != 0;
        bad += (size_t)inv;
        lead += (size_t)inv && lead == p;      /* the run from the first point */
        trail = inv ? trail + 1 : 0;           /* the run to the last point */
    }
    /* kinetics: points missing only at the cycle's edges still count */
    size_t edge = (size_t)kin_edge((long)np - 1);
    if (bad && bad < np && kin_channel(ch) && lead + trail == bad && lead <= edge &&
        trail <= edge)
        return 1;
    if (bad) {
        snprintf(why, size, "%zu of %zu points invalid", bad, np);
        return 0;
    }
    return 1;
}

/* Mean and sample SD (n - 1; 0 for one value) of v[0..n), two passes
 * (the sum-of-squares shortcut loses the SD of nearly equal curves). */
void gait_mean_sd(const double *v, size_t n, double *m, double *sd)
{
    if (n == 0) {
        *m = *sd = NAN;
        return;
    }
    double sum = 0;
    for (size_t i = 0; i < n; i++)
        sum += v[i];
    double mean = sum / (double)n, ss = 0;
    for (size_t i = 0; i < n; i++)
        ss += (v[i] - mean) * (v[i] - mean);
    *m = mean;
    *sd = n > 1 ? sqrt(ss / (double)(n - 1)) : 0.0;
}

int ofm_cycles_compute_means(ofm_cycles *s, ofm_error *err)
{
    free_means(s);
    size_t per = OFM_CYCLE_NCHANNELS * 3, np = s->npoints;
    unsigned char *keep = calloc(s->ncycles ? s->ncycles : 1,
                                 OFM_CYCLE_NCHANNELS);
    if (!keep)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    int rc = OFM_OK;
    for (int side = 0; side < 2 && rc == OFM_OK; side++) {
        s->mean[side] = malloc(per * np * sizeof(double));
        s->sd[side] = malloc(per * np * sizeof(double));
        s->disc_mean[side] = malloc(per * OFM_DISC_N * sizeof(double));
        s->disc_sd[side] = malloc(per * OFM_DISC_N * sizeof(double));
        if (!s->mean[side] || !s->sd[side] || !s->disc_mean[side] ||
            !s->disc_sd[side])
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    }
    /* which cycle counts in which channel */
    for (size_t i = 0; i < s->ncycles && rc == OFM_OK; i++) {
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS && rc == OFM_OK; ch++) {
            if (!ofm_cycles_has_channel(s, ch))
                continue;
            char why[96];
            if (gait_cycle_usable(s, i, ch, why, sizeof why))
                keep[i * OFM_CYCLE_NCHANNELS + ch] = 1;
            else
                rc = add_exclusion(s, i, ch, why, err);
        }
    }
    double *vals = malloc((s->ncycles ? s->ncycles : 1) * sizeof *vals);
    if (!vals && rc == OFM_OK)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (int side = 0; side < 2 && rc == OFM_OK; side++) {
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
            size_t n = 0;
            for (size_t i = 0; i < s->ncycles; i++)
                n += s->cycles[i].side == side &&
                     keep[i * OFM_CYCLE_NCHANNELS + ch];
            s->nmean[side][ch] = n;
            for (size_t j = (ch * 3) * np; j < (ch * 3 + 3) * np; j++) {
                size_t m = 0;
                for (size_t i = 0; i < s->ncycles; i++)
                    if (s->cycles[i].side == side &&
                        keep[i * OFM_CYCLE_NCHANNELS + ch] &&
                        !isnan(s->cycles[i].curve[j])) /* a kinetic edge point */
                        vals[m++] = s->cycles[i].curve[j];
                gait_mean_sd(vals, m, &s->mean[side][j], &s->sd[side][j]);
            }
            for (size_t j = (ch * 3) * OFM_DISC_N; j < (ch * 3 + 3) * OFM_DISC_N;
                 j++) {
                size_t m = 0;
                for (size_t i = 0; i < s->ncycles; i++)
                    if (s->cycles[i].side == side &&
                        keep[i * OFM_CYCLE_NCHANNELS + ch] &&
                        !isnan(s->cycles[i].discrete[j]))
                        vals[m++] = s->cycles[i].discrete[j];
                gait_mean_sd(vals, m, &s->disc_mean[side][j],
                             &s->disc_sd[side][j]);
            }
        }
        for (int k = 0; k < 3; k++) {
            size_t m = 0;
            for (size_t i = 0; i < s->ncycles; i++) {
                const ofm_cycle *cy = &s->cycles[i];
                double v = k == 0 ? cy->stride_time
                                  : k == 1 ? cy->cadence : cy->stance_pct;
                if (cy->side == side && !isnan(v) && gait_stride_plausible(cy))
                    vals[m++] = v;
            }
            s->st_n[side][k] = m;
            gait_mean_sd(vals, m, &s->st_mean[side][k], &s->st_sd[side][k]);
        }
    }
    free(vals);
    free(keep);
    return rc;
}

/* ---- writing ------------------------------------------------------------ */

static const char *side_name(int side)
{
    return side == OFM_LEFT ? "Left" : "Right";
}

/* A text cell (the trial's name): quoted and neutralised (util/csv.h). */
static void put_field(FILE *f, const char *s)
{
    ofm_csv_cell(f, s);
}

static void put_value(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.9g", v);
}

void ofm_cycles_print_csv(const ofm_cycles *s, FILE *f)
{
    size_t np = s->npoints;
    fputs("trial,side,cycle,channel,component,percent,value\n", f);
    for (size_t i = 0; i < s->ncycles; i++) {
        const ofm_cycle *cy = &s->cycles[i];
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
            if (!ofm_cycles_has_channel(s, ch))
                continue;
            for (int comp = 0; comp < 3; comp++)
                for (size_t p = 0; p < np; p++) {
                    put_field(f, s->trials[cy->trial].name);
                    fprintf(f, ",%s,%d,%s,%c,%.6g,", side_name(cy->side),
                            cy->number, channel_names[ch], 'X' + comp,
                            100.0 * (double)p / (double)(np - 1));
                    put_value(f, cy->curve[(ch * 3 + (size_t)comp) * np + p]);
                    fputc('\n', f);
                }
        }
    }
}

int ofm_cycles_write_csv(const ofm_cycles *s, const char *path,
                         ofm_error *err)
{
    outfile o;
    int rc = outfile_open(&o, path, err);
    if (rc)
        return rc;
    ofm_cycles_print_csv(s, o.f);
    return outfile_commit(&o, err);
}

void ofm_cycles_print_discrete_csv(const ofm_cycles *s, FILE *f)
{
    static const char *const st_names[3] = {"stride_time_s",
                                            "cadence_steps_per_min",
                                            "stance_pct"};
    fputs("trial,side,cycle,channel,component,measure,value\n", f);
    for (size_t i = 0; i < s->ncycles; i++) {
        const ofm_cycle *cy = &s->cycles[i];
        const char *tn = s->trials[cy->trial].name;
        double st[3] = {cy->stride_time, cy->cadence, cy->stance_pct};
        for (int k = 0; k < 3; k++) {
            put_field(f, tn);
            fprintf(f, ",%s,%d,SpatioTemporal,,%s,", side_name(cy->side),
                    cy->number, st_names[k]);
            put_value(f, st[k]);
            fputc('\n', f);
        }
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
            if (!ofm_cycles_has_channel(s, ch))
                continue;
            for (int comp = 0; comp < 3; comp++)
                for (int d = 0; d < OFM_DISC_N; d++) {
                    put_field(f, tn);
                    fprintf(f, ",%s,%d,%s,%c,%s,", side_name(cy->side),
                            cy->number, channel_names[ch], 'X' + comp,
                            discrete_names[d]);
                    put_value(f, cy->discrete[(ch * 3 + (size_t)comp) *
                                                  OFM_DISC_N + d]);
                    fputc('\n', f);
                }
        }
    }
    /* mean and SD rows: trial "all", cycle "mean" / "sd" */
    for (int side = 0; side < 2 && s->disc_mean[0]; side++) {
        for (int w = 0; w < 2; w++)
            for (int k = 0; k < 3; k++) {
                fprintf(f, "all,%s,%s,SpatioTemporal,,%s,", side_name(side),
                        w ? "sd" : "mean", st_names[k]);
                put_value(f, w ? s->st_sd[side][k] : s->st_mean[side][k]);
                fputc('\n', f);
            }
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++) {
            if (!ofm_cycles_has_channel(s, ch))
                continue;
            for (int w = 0; w < 2; w++)
                for (int comp = 0; comp < 3; comp++)
                    for (int d = 0; d < OFM_DISC_N; d++) {
                        size_t j = (ch * 3 + (size_t)comp) * OFM_DISC_N +
                                   (size_t)d;
                        fprintf(f, "all,%s,%s,%s,%c,%s,", side_name(side),
                                w ? "sd" : "mean", channel_names[ch],
                                'X' + comp, discrete_names[d]);
                        put_value(f, w ? s->disc_sd[side][j]
                                       : s->disc_mean[side][j]);
                        fputc('\n', f);
                    }
        }
    }
}

int ofm_cycles_write_discrete_csv(const ofm_cycles *s, const char *path,
                                  ofm_error *err)
{
    outfile o;
    int rc = outfile_open(&o, path, err);
    if (rc)
        return rc;
    ofm_cycles_print_discrete_csv(s, o.f);
    return outfile_commit(&o, err);
}


static void json_number(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.9g", v);
    else
        fputs("null", f);
}

int ofm_cycles_write_json(const ofm_cycles *s, FILE *f)
{
    fprintf(f, "{\"points\": %zu, \"version\": %s, \"trials\": [", s->npoints,
            s->version == OFM_V1_1 ? "\"1.1\"" : s->version == OFM_V1_0 ? "\"1.0\"" : "null");
    for (size_t t = 0; t < s->ntrials; t++) {
        fputs(t ? ", " : "", f);
        fputs("{\"name\": ", f);
        ofm_json_string(f, s->trials[t].name);
        fputs(", \"subject\": ", f);
        ofm_json_string(f, s->trials[t].subject);
        fputs(", \"options\": ", f);
        ofm_json_string(f, s->trials[t].options);
        fprintf(f, ", \"first_frame\": %ld, \"frames\": %zu, \"rate\": %g}",
                s->trials[t].first_frame, s->trials[t].nframes,
                s->trials[t].rate);
    }
    fputs("],\n \"cycles\": [", f);
    for (size_t i = 0; i < s->ncycles; i++) {
        const ofm_cycle *cy = &s->cycles[i];
        fputs(i ? ",\n  " : "\n  ", f);
        fputs("{\"trial\": ", f);
        ofm_json_string(f, s->trials[cy->trial].name);
        fprintf(f, ", \"side\": \"%s\", \"cycle\": %d, \"foot_strike\": %ld, "
                   "\"next_foot_strike\": %ld, \"foot_off\": ",
                side_name(cy->side), cy->number, cy->strike, cy->next_strike);
        if (cy->foot_off >= 0)
            fprintf(f, "%ld", cy->foot_off);
        else
            fputs("null", f);
        fputs(", \"foot_off_pct\": ", f);
        json_number(f, cy->foot_off_pct);
        fputs(", \"stride_time_s\": ", f);
        json_number(f, cy->stride_time);
        fputs(", \"cadence_steps_per_min\": ", f);
        json_number(f, cy->cadence);
        fputs("}", f);
    }
    fputs("],\n \"excluded\": [", f);
    for (size_t i = 0; i < s->nexcluded; i++) {
        const ofm_cycle_exclusion *x = &s->excluded[i];
        const ofm_cycle *cy = &s->cycles[x->cycle];
        fputs(i ? ",\n  " : "\n  ", f);
        fputs("{\"trial\": ", f);
        ofm_json_string(f, s->trials[cy->trial].name);
        fprintf(f, ", \"side\": \"%s\", \"cycle\": %d, \"channel\": \"%s\", "
                   "\"reason\": ",
                side_name(cy->side), cy->number, channel_names[x->channel]);
        ofm_json_string(f, x->reason);
        fputs("}", f);
    }
    fputs("],\n \"spatiotemporal\": {", f);
    static const char *const st[3] = {"stride_time_s", "cadence_steps_per_min",
                                      "stance_pct"};
    for (int side = 0; side < 2; side++) {
        fprintf(f, "%s\"%s\": {", side ? ", " : "", side_name(side));
        for (int k = 0; k < 3; k++) {
            fprintf(f, "%s\"%s\": {\"n\": %zu, \"mean\": ", k ? ", " : "",
                    st[k], s->st_n[side][k]);
            json_number(f, s->st_mean[side][k]);
            fputs(", \"sd\": ", f);
            json_number(f, s->st_sd[side][k]);
            fputs("}", f);
        }
        fputs("}", f);
    }
    fputs("}}\n", f);
    return ferror(f) ? OFM_EIO : OFM_OK;
}
