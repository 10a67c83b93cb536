/*
 * archive.c — which Vicon OFM plug-in made a file and how many times the
 * older one's pipeline ran on it (ofm/archive.h).
 *
 * The older plug-in (the one of Nexus 2.2.3's archives, MODEL_NOTES §8)
 * leaves its own options in PROCESSING, which the 2020 model does not
 * have, and stores no %RD5Mlat; those are what tell the two apart.
 */
#include "ofm/archive.h"

#include "model/model_priv.h"
#include "model/reruns.h"
#include "model/segments.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The older plug-in's options and the one value of each that means the
 * 2020 model's formulas (MODEL_NOTES §8.3: measured, every channel as
 * 2020's with these values); other values ask for something we do not
 * implement. UseFloorFF (both sides) is checked against L/RUseFloorFF. */
static const struct {
    const char *name;
    double value;
    const char *means;
} legacy_opts[] = {
    {"HindFootDefn", 1, "the dummy hindfoot [HE0, HE0-(STL+LCA)/2, STL-LCA]"},
    {"UseSTAL", 1, "STL in the dummy hindfoot"},
    {"HalluxUsed", 0, "the hallux as the 2020 model builds it"},
    {"ProxFFfactor", 2, "PROXFF one marker radius short of the middle of "
                        "P1M0-P5M"},
};
enum { NLEGACY = sizeof legacy_opts / sizeof legacy_opts[0] };

static void say(char *why, size_t size, const char *fmt, const char *a,
                const char *b)
{
    if (why && size)
        snprintf(why, size, fmt, a, b);
}

const char *ofm_plugin_name(ofm_plugin p)
{
    return p == OFM_PLUGIN_LEGACY ? "legacy" : "2020";
}

ofm_plugin ofm_plugin_of_c3d(const ofm_c3d *c, char *why, size_t size)
{
    double v;
    say(why, size, "%s%s", "", "");
    if (!c)
        return OFM_PLUGIN_2020;
    for (size_t i = 0; i <= NLEGACY; i++) {
        const char *n = i < NLEGACY ? legacy_opts[i].name : "UseFloorFF";
        if (ofm_c3d_param_number(c, "PROCESSING", n, 0, &v) == 0) {
            say(why, size, "PROCESSING:%s%s (an option of Vicon's older OFM "
                "plug-in)", n, "");
            return OFM_PLUGIN_LEGACY;
        }
    }
    /* a side with a %-calibration but no %<side>D5Mlat */
    for (int side = 0; side < 2; side++) {
        char p1[16], p2[16];
        snprintf(p1, sizeof p1, "%%%cD1M0X", side ? 'R' : 'L');
        snprintf(p2, sizeof p2, "%%%cD5MlatX", side ? 'R' : 'L');
        if (ofm_c3d_find_param(c, "PROCESSING", p1) &&
            !ofm_c3d_find_param(c, "PROCESSING", p2)) {
            say(why, size, "PROCESSING has %s but no %s (the calibration of "
                "Vicon's older OFM plug-in)", p1, p2);
            return OFM_PLUGIN_LEGACY;
        }
    }
    return OFM_PLUGIN_2020;
}

ofm_plugin ofm_plugin_of_calib(const ofm_calib *cal, char *why, size_t size)
{
    double v;
    say(why, size, "%s%s", "", "");
    if (!cal)
        return OFM_PLUGIN_2020;
    for (size_t i = 0; i <= NLEGACY; i++) {
        const char *n = i < NLEGACY ? legacy_opts[i].name : "UseFloorFF";
        if (ofm_calib_value_get(cal, n, &v) == 0) {
            say(why, size, "the calibration's %s%s (an option of Vicon's "
                "older OFM plug-in)", n, "");
            return OFM_PLUGIN_LEGACY;
        }
    }
    for (int side = 0; side < 2; side++) {
        char s[2] = {side ? 'R' : 'L', '\0'};
        if (ofm_calib_point(cal, side, "D1M0") &&
            !ofm_calib_point(cal, side, "D5Mlat")) {
            say(why, size, "the calibration has %sD1M0 but no %sD5Mlat (as "
                "Vicon's older OFM plug-in stores it)", s, s);
            return OFM_PLUGIN_LEGACY;
        }
    }
    return OFM_PLUGIN_2020;
}

int ofm_plugin_check_c3d(const ofm_c3d *c, const char *source, ofm_error *err)
{
    const char *src = source ? source : "C3D";
    double v;
    for (size_t i = 0; c && i < NLEGACY; i++) {
        if (ofm_c3d_param_number(c, "PROCESSING", legacy_opts[i].name, 0, &v) != 0 ||
            v == legacy_opts[i].value)
            continue;
        return ofm_error_set(err, OFM_EMODEL,
                             "%s: PROCESSING:%s is %g: openofm implements "
                             "Vicon's older OFM plug-in only with %s %g (%s), "
                             "the value that gives the 2020 model's formulas",
                             src, legacy_opts[i].name, v, legacy_opts[i].name,
                             legacy_opts[i].value, legacy_opts[i].means);
    }
    double both;
    if (!c || ofm_c3d_param_number(c, "PROCESSING", "UseFloorFF", 0, &both) != 0)
        return OFM_OK;
    for (int side = 0; side < 2; side++) {
        char n[16];
        snprintf(n, sizeof n, "%cUseFloorFF", side ? 'R' : 'L');
        if (ofm_c3d_param_number(c, "PROCESSING", n, 0, &v) == 0 &&
            (v != 0) != (both != 0))
            return ofm_error_set(err, OFM_EMODEL,
                                 "%s: PROCESSING:UseFloorFF is %g but %s is %g: "
                                 "the older plug-in has one UseFloorFF for both "
                                 "feet; which one it used is not known, so "
                                 "make them agree", src, both, n, v);
    }
    return OFM_OK;
}

void ofm_plugin_settings_from_c3d(const ofm_c3d *c, ofm_settings *s)
{
    double v;
    if (!c || ofm_c3d_param_number(c, "PROCESSING", "UseFloorFF", 0, &v) != 0 ||
        !isfinite(v))
        return;
    for (int side = 0; side < 2; side++)
        if (s->use_floor_ff[side] < 0)
            s->use_floor_ff[side] = v != 0;
}

ofm_plugin ofm_plugin_choose(const ofm_settings *s, const ofm_calib *cal,
                             const ofm_c3d *trial, char *why, size_t size)
{
    say(why, size, "%s%s", "", "");
    if (s && s->version == OFM_V1_1)
        return OFM_PLUGIN_2020;
    if (s && (s->plugin == OFM_PLUGIN_2020 || s->plugin == OFM_PLUGIN_LEGACY)) {
        say(why, size, "%s%s", "asked for (Plugin)", "");
        return (ofm_plugin)s->plugin;
    }
    if (ofm_plugin_of_calib(cal, why, size) == OFM_PLUGIN_LEGACY)
        return OFM_PLUGIN_LEGACY;
    if (ofm_plugin_of_c3d(trial, why, size) == OFM_PLUGIN_LEGACY)
        return OFM_PLUGIN_LEGACY;
    return OFM_PLUGIN_2020;
}

/* ---- re-runs -------------------------------------------------------------- */

int ofm_reruns_of_c3d(const ofm_c3d *c, const char *source, ofm_reruns *out,
                      ofm_error *err)
{
    memset(out, 0, sizeof *out);
    out->dev[0] = out->dev[1] = NAN;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "re-runs: no file");
    /* the heel clusters in blocks: the whole file's markers are not held */
    enum { BLOCK = 1024 };
    ofm_heel_hist h[2];
    ofm_heel_hist_init(&h[0]);
    ofm_heel_hist_init(&h[1]);
    ofm_pts *p = malloc(sizeof *p);
    int rc = p ? OFM_OK : ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t f0 = 0; rc == OFM_OK && f0 < c->nframes; f0 += BLOCK) {
        size_t n = c->nframes - f0 < BLOCK ? c->nframes - f0 : BLOCK;
        ofm_pts_init(p, n);
        rc = ofm_pts_load_c3d(p, c, source, f0, err);
        for (int side = 0; rc == OFM_OK && side < 2; side++)
            rc = ofm_heel_hist_add(&h[side], p, side, err);
        ofm_pts_free(p);
    }
    for (int side = 0; rc == OFM_OK && side < 2; side++) {
        out->compared[side] = h[side].have_raw && h[side].have_he1;
        rc = ofm_heel_detect(&h[side], &out->k[side], &out->best[side],
                             &out->dev[side], err);
    }
    ofm_heel_hist_free(&h[0]);
    ofm_heel_hist_free(&h[1]);
    free(p);
    return rc;
}

void ofm_reruns_describe(const ofm_reruns *r, char *buf, size_t size)
{
    size_t len = 0;
    if (!size)
        return;
    buf[0] = '\0';
    for (int side = 0; side < 2; side++) {
        if (!r->compared[side])
            continue;
        const char *sn = side ? "right" : "left";
        int n;
        if (r->k[side])
            n = snprintf(buf + len, size - len,
                         "%sthe %s HE1 is the heel of %d run%s of Vicon's older "
                         "pipeline (%.1g mm)", len ? "; " : "", sn, r->k[side],
                         r->k[side] == 1 ? "" : "s", r->dev[side]);
        else if (r->best[side])
            n = snprintf(buf + len, size - len,
                         "%sno run count fits the %s HE1 (closest: %d run%s, "
                         "%.3g mm off)", len ? "; " : "", sn, r->best[side],
                         r->best[side] == 1 ? "" : "s", r->dev[side]);
        else
            n = snprintf(buf + len, size - len,
                         "%sthe %s HE1 and HEE share no frame", len ? "; " : "",
                         sn);
        if (n < 0 || (size_t)n >= size - len)
            return;
        len += (size_t)n;
    }
}

/* ---- a processed trial checked against openofm ---------------------------- */

const char *const ofm_archive_channels[] = {
    "TIBA", "HFTFL", "HFTBA", "FFTBA", "FFHFA", "HXFFA", "FETBA",
    "ArchHeightIndex", NULL};

int ofm_archive_is_trial(const ofm_c3d *c)
{
    for (size_t i = 0; c && ofm_archive_channels[i]; i++)
        for (int side = 0; side < 2; side++) {
            char name[40];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L',
                     ofm_archive_channels[i]);
            if (ofm_c3d_channel_index(c, name) >= 0)
                return 1;
        }
    return 0;
}

void ofm_archive_trial_free(ofm_archive_trial *t)
{
    if (!t)
        return;
    free(t->channels);
    t->channels = NULL;
    t->nchannels = 0;
}

/* Component of a scalar series holding its value: Z (Vicon's and ours)
 * when any Z sample is a finite non-zero number, else X. */
static int scalar_comp(const double *x, size_t n)
{
    for (size_t f = 0; f < n; f++)
        if (isfinite(x[3 * f + 2]) && x[3 * f + 2] != 0)
            return 2;
    return 0;
}

/* ch: the file's series v against ours o (both n frames from the same
 * first frame), frame 0 apart when skip0. */
static void compare_one(ofm_archive_channel *ch, const double *o,
                        const double *v, size_t n, long first, int skip0)
{
    int comps = ch->scalar ? 1 : 3;
    int ko = ch->scalar ? scalar_comp(o, n) : 0;
    int kv = ch->scalar ? scalar_comp(v, n) : 0;
    size_t s = skip0 && n > 0 ? 1 : 0;
    ch->frame0_max = NAN;
    for (int k = 0; k < 3; k++) /* a scalar's value in component ko / kv */
        ofm_diff_series(o + 3 * s + ko, first + (long)s, n - s, v + 3 * s + kv,
                        first + (long)s, n - s, k < comps ? k : 0, &ch->d[k]);
    for (int k = comps; k < 3; k++)
        ofm_diff_series(NULL, 0, 0, NULL, 0, 0, 0, &ch->d[k]); /* none */
    for (size_t f = 0; f < n; f++) {
        int a = isfinite(o[3 * f + (ch->scalar ? ko : 0)]);
        int b = isfinite(v[3 * f + (ch->scalar ? kv : 0)]);
        ch->only_ours += a && !b;
        ch->only_file += b && !a;
        if (f == 0 && s && a && b) {
            double m = 0;
            for (int k = 0; k < comps; k++) {
                int ka = ch->scalar ? ko : k, kb = ch->scalar ? kv : k;
                double d = fabs(o[ka] - v[kb]);
                if (d > m)
                    m = d;
            }
            ch->frame0_max = m;
        }
    }
}

/* The file's channels against the outputs o of the stream. */
static int compare_all(const ofm_c3d *c, const ofm_outputs *o,
                       ofm_archive_trial *t, ofm_error *err)
{
    size_t cap = 2 * (sizeof ofm_archive_channels / sizeof *ofm_archive_channels);
    t->channels = calloc(cap, sizeof *t->channels);
    if (!t->channels)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t i = 0; ofm_archive_channels[i]; i++)
        for (int side = 1; side >= 0; side--) {
            ofm_archive_channel *ch = &t->channels[t->nchannels];
            snprintf(ch->name, sizeof ch->name, "%c%s", side ? 'R' : 'L',
                     ofm_archive_channels[i]);
            if (ofm_c3d_channel_index(c, ch->name) < 0)
                continue; /* not in the file: nothing to check */
            double *v = ofm_c3d_channel(c, ch->name, err);
            if (!v)
                return err && err->code ? err->code : OFM_ENOMEM;
            t->nchannels++;
            ch->scalar = strcmp(ofm_archive_channels[i], "ArchHeightIndex") == 0;
            const ofm_channel *ours = ofm_outputs_find(o, ch->name);
            ch->computed = ours && ours->xyz;
            ch->frame0_max = NAN;
            if (ch->computed)
                compare_one(ch, ours->xyz, v, c->nframes, c->first_frame,
                            t->runs[side] >= 2);
            else
                for (int k = 0; k < 3; k++)
                    ofm_diff_series(NULL, 0, 0, NULL, 0, 0, 0, &ch->d[k]);
            free(v);
        }
    return OFM_OK;
}

int ofm_archive_check(const ofm_c3d *c, const char *source,
                      const ofm_settings *over, ofm_archive_trial *out,
                      ofm_error *err)
{
    const char *src = source ? source : "C3D";
    memset(out, 0, sizeof *out);
    out->found.dev[0] = out->found.dev[1] = NAN;
    out->runs[0] = out->runs[1] = 1;
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE, "archive check: no file");
    out->nframes = c->nframes;
    out->first_frame = c->first_frame;
    if (!ofm_archive_is_trial(c))
        return ofm_error_set(err, OFM_EMODEL,
                             "%s: no OFM output channel (none of L/R TIBA, "
                             "HFTFL, HFTBA, FFTBA, FFHFA, HXFFA, FETBA, "
                             "ArchHeightIndex): not a processed walking trial",
                             src);
    ofm_calib *cal = NULL;
    int rc = ofm_calib_from_c3d(c, src, &cal, err);
    if (rc)
        return rc;
    /* settings as ofm dynamic merges them: the file < calibration < over */
    ofm_settings s;
    ofm_settings_init(&s);
    ofm_settings_from_c3d(c, &s);
    ofm_settings_merge(&s, &cal->settings);
    if (over)
        ofm_settings_merge(&s, over);
    s.version = OFM_V1_0; /* Vicon's plug-ins are v1.0 */
    ofm_stream *st = NULL;
    const ofm_outputs *o = NULL;
    rc = ofm_stream_open_c3d(c, src, cal, &s, c->nframes, &st, err);
    if (rc == OFM_OK)
        rc = ofm_stream_next(st, &o, err);
    if (rc == OFM_OK && !o)
        rc = ofm_error_set(err, OFM_EMODEL, "%s: no outputs", src);
    if (rc == OFM_OK) {
        ofm_stream_rules(st, &out->plugin, out->plugin_why,
                         sizeof out->plugin_why, &out->found, out->runs);
        snprintf(out->warning, sizeof out->warning, "%s", o->warning);
        rc = compare_all(c, o, out, err);
    }
    size_t compared = 0;
    for (size_t i = 0; rc == OFM_OK && i < out->nchannels; i++)
        compared += out->channels[i].d[0].n > 0;
    if (rc == OFM_OK && compared == 0)
        rc = ofm_error_set(err, OFM_EMODEL,
                           "%s: no frame where both openofm's and the file's "
                           "OFM channels are valid (%zu channel(s) in common)",
                           src, out->nchannels);
    if (rc && err && err->code && !strstr(err->msg, src))
        ofm_error_prefix(err, "%s: ", src);
    ofm_stream_close(st);
    ofm_calib_free(cal);
    if (rc)
        ofm_archive_trial_free(out);
    return rc;
}

void ofm_archive_hindfoot_note(const ofm_archive_trial *t, char *buf,
                               size_t size)
{
    size_t len = 0;
    if (!size)
        return;
    buf[0] = '\0';
    for (int side = 0; side < 2; side++) {
        const ofm_reruns *f = &t->found;
        const char *sn = side ? "right" : "left";
        int n = 0;
        if (!f->compared[side] || f->k[side] == 1)
            continue;
        if (f->k[side] >= 2 && t->runs[side] == f->k[side])
            n = snprintf(buf + len, size - len,
                         "%s%s: the heel of %d runs of Vicon's older pipeline "
                         "(its HE1) rebuilt, to match the file; frame 0 apart",
                         len ? "; " : "", sn, f->k[side]);
        else if (f->k[side] >= 2)
            n = snprintf(buf + len, size - len,
                         "%s%s: the file's HE1 is the heel of %d runs of Vicon's "
                         "older pipeline (each run smoothed it once more, a "
                         "Vicon defect): the differences in HFTFL, HFTBA, FFHFA "
                         "it causes are Vicon's (--vicon-reruns auto rebuilds "
                         "them)", len ? "; " : "", sn, f->k[side]);
        else
            n = snprintf(buf + len, size - len,
                         "%s%s: no run count fits the file's HE1 (closest %d, "
                         "%.2g mm off): its hindfoot cannot be rebuilt",
                         len ? "; " : "", sn, f->best[side], f->dev[side]);
        if (n < 0 || (size_t)n >= size - len)
            return;
        len += (size_t)n;
    }
}
