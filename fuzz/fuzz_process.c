/*
 * fuzz_process.c — libFuzzer target for the whole pipeline: C3D bytes ->
 * trials -> static calibration -> dynamic processing (v1.0, v1.1, and v1.0
 * with the rigid gap fill), on hostile input.
 *
 * Input: either one C3D used as both the static and the dynamic trial, or
 * "OFM2" + 4-byte little-endian length L + L bytes of static C3D + the
 * dynamic C3D (the seeds in fuzz/corpus/fuzz_process/ use this form).
 *
 * The same with Vicon's older plug-in's rules (Plugin legacy, the heel
 * runs its HE1 shows), and the walking trial checked against the OFM
 * channels it holds with the calibration its own PROCESSING holds
 * (ofm_archive_check: the older plug-in's calibration reader).
 *
 * The walking trial is also processed in blocks (ofm_stream over its C3D,
 * a third of the frames per block): it must fail exactly when the whole
 * trial fails and otherwise give bitwise the same outputs. The outputs
 * are then added to the walking trial's C3D and written; what we write
 * must read back with the same shape, its OFM_QUALITY group entry for
 * entry.
 *
 * Must never crash or hang; work is bounded by refusing files with more
 * than 20000 frames or 500 points (the model is linear in both). Every
 * output sample must be NaN (invalid) or finite, and no angle may exceed
 * 1e4 degrees: anything else aborts, which libFuzzer reports.
 */
#include "model/gapfill.h"
#include "ofm/archive.h"
#include "ofm/c3d.h"
#include "ofm/model.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_FRAMES = 20000, MAX_POINTS = 500 };

/* -DFUZZ_VERBOSE prints what each run did (to check that seeds reach the
 * model); silent otherwise, as libFuzzer wants. */
#ifdef FUZZ_VERBOSE
#define VERBOSE(...) fprintf(stderr, __VA_ARGS__)
#else
#define VERBOSE(...) ((void)0)
#endif

static void check_outputs(const ofm_outputs *o, const char *what)
{
    for (size_t i = 0; i < o->nchannels; i++) {
        const ofm_channel *ch = &o->channels[i];
        for (size_t k = 0; k < o->nframes * 3; k++) {
            double v = ch->xyz[k];
            if (isnan(v))
                continue;
            if (!isfinite(v) ||
                (ch->kind == OFM_OUT_ANGLE && fabs(v) > 1e4)) {
                fprintf(stderr, "%s: channel %s frame %zu: value %g\n", what,
                        ch->name, k / 3, v);
                abort();
            }
        }
    }
}

static ofm_c3d *read_c3d(const uint8_t *p, size_t n, const char *name)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read_mem(p, n, name, &c, &err) != OFM_OK)
        return NULL;
    if (c->nframes > MAX_FRAMES || c->npoints > MAX_POINTS) {
        ofm_c3d_free(c);
        return NULL;
    }
    return c;
}

/* The outputs go into the walking trial's C3D as Vicon lays them out; what
 * we write must read back (with the same point count). */
static void write_back(const ofm_outputs *out, ofm_c3d *dc)
{
    ofm_error err;
    if (ofm_outputs_to_c3d(out, dc, &err) != OFM_OK)
        return; /* e.g. a frame count or rate the C3D cannot take */
    void *buf = NULL;
    size_t len = 0;
    if (ofm_c3d_write_mem(dc, &buf, &len, &err) != OFM_OK)
        return;
    ofm_c3d *back = NULL;
    if (ofm_c3d_read_mem(buf, len, "written.c3d", &back, &err) != OFM_OK) {
        fprintf(stderr, "our own output does not read back: %s\n", err.msg);
        abort();
    }
    if (back->npoints != dc->npoints || back->nframes != dc->nframes) {
        fprintf(stderr, "read back %zu points %zu frames, wrote %zu, %zu\n",
                back->npoints, back->nframes, dc->npoints, dc->nframes);
        abort();
    }
    /* the data quality written with the outputs reads back entry for
     * entry (its range lists may be cut, their counts not) */
    ofm_quality *q = NULL;
    if (out->quality) {
        if (ofm_quality_from_c3d(back, "written.c3d", &q, &err) != OFM_OK)
            abort();
        size_t n = out->quality->nentries < 255 ? out->quality->nentries : 255;
        if (q->nentries != n || q->valid_frames != out->quality->valid_frames)
            abort();
        for (size_t i = 0; i < n; i++)
            if (q->entries[i].nframes != out->quality->entries[i].nframes ||
                q->entries[i].kind != out->quality->entries[i].kind)
                abort();
        ofm_quality_free(q);
    }
    ofm_c3d_free(back);
    free(buf);
}

static int same(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

/* Blocks of the walking trial's C3D against the whole-trial result
 * (whole NULL: the whole trial failed, so must the stream). */
static void check_stream(const ofm_c3d *dc, const ofm_calib *cal,
                         const ofm_outputs *whole)
{
    ofm_error err;
    ofm_stream *st = NULL;
    size_t f = 0;
    int rc = ofm_stream_open_c3d(dc, "dynamic.c3d", cal, NULL,
                                 dc->nframes / 3 + 1, &st, &err);
    const ofm_outputs *b = NULL;
    while (rc == OFM_OK && (rc = ofm_stream_next(st, &b, &err)) == OFM_OK &&
           b) {
        if (!whole || b->nchannels != whole->nchannels ||
            f + b->nframes > whole->nframes) {
            fprintf(stderr, "stream: a block the whole trial does not have\n");
            abort();
        }
        for (size_t c = 0; c < b->nchannels; c++)
            for (size_t i = 0; i < b->nframes * 3; i++)
                if (!same(b->channels[c].xyz[i],
                          whole->channels[c].xyz[f * 3 + i])) {
                    fprintf(stderr, "stream: %s frame %zu differs\n",
                            b->channels[c].name, f + i / 3);
                    abort();
                }
        f += b->nframes;
    }
    if ((rc == OFM_OK) != (whole != NULL) || (whole && f != whole->nframes)) {
        fprintf(stderr, "stream: rc %d after %zu frames, whole trial %s\n", rc,
                f, whole ? "ok" : "failed");
        abort();
    }
    ofm_stream_close(st);
}

static void run(const ofm_trial *st, const ofm_trial *dy,
                const ofm_settings *base, ofm_version v, int gap_fill,
                ofm_c3d *dc, const ofm_c3d *pristine)
{
    ofm_settings s = *base;
    s.version = v;
    ofm_calib *cal = NULL;
    ofm_error err;
    ofm_trial *fst = NULL, *fdy = NULL;
    if (gap_fill) {
        /* the filler itself, whatever the model does with s.gap_fill */
        /* 1: the rigid fill; 2: the trial filler (GapFill = auto) */
        fst = ofm_gapfill_copy(st, NULL, OFM_GAPFILL_DEFAULT, &err);
        if (gap_fill == 2) {
            fdy = ofm_gapfill_dup(dy, &err);
            ofm_gap_report rep = {0, NULL};
            if (fdy && ofm_gapfill_auto(fdy, NULL, &rep, &err) < 0) {
                ofm_trial_free(fdy);
                fdy = NULL;
            }
            for (size_t i = 0; fdy && i < rep.ngaps; i++) /* a record */
                if (rep.gaps[i].filled != (rep.gaps[i].reason[0] == '\0'))
                    abort(); /* says why exactly when it did not fill */
            ofm_gap_report_free(&rep);
        } else {
            fdy = ofm_gapfill_copy(dy, fst, OFM_GAPFILL_DEFAULT, &err);
        }
        if (!fst || !fdy) {
            ofm_trial_free(fst);
            ofm_trial_free(fdy);
            return;
        }
        st = fst;
        dy = fdy;
    }
    if (ofm_calibrate(st, &s, &cal, &err) != OFM_OK) {
        VERBOSE("calibrate v%d gap_fill %d: %s\n", (int)v, gap_fill, err.msg);
        if (cal) /* a failing call must not hand out a calibration */
            abort();
        ofm_trial_free(fst);
        ofm_trial_free(fdy);
        return;
    }
    ofm_outputs *out = NULL;
    if (ofm_process_dynamic(dy, cal, NULL, &out, &err) == OFM_OK) {
        if (!out || out->nframes != dy->nframes)
            abort();
        check_outputs(out, v == OFM_V1_1 ? "v1.1" : "v1.0");
        if (dc && !gap_fill) {
            check_stream(pristine, cal, out);
            write_back(out, dc);
        }
        VERBOSE("process v%d gap_fill %d: %zu channels\n", (int)v, gap_fill,
                out->nchannels);
        ofm_outputs_free(out);
    } else if (out) {
        abort();
    } else {
        VERBOSE("process v%d gap_fill %d: %s\n", (int)v, gap_fill, err.msg);
        if (dc && !gap_fill)
            check_stream(pristine, cal, NULL);
    }
    ofm_calib_free(cal);
    ofm_trial_free(fst);
    ofm_trial_free(fdy);
}

/* The walking trial against the channels it holds, with its own
 * PROCESSING calibration: refused, or every difference a number. */
static void run_archive(const ofm_c3d *dc)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    s.vicon_reruns = 0; /* auto: the runs its HE1 shows */
    ofm_archive_trial t;
    if (ofm_archive_check(dc, "dynamic.c3d", &s, &t, &err) != OFM_OK) {
        if (t.channels)
            abort(); /* a failing call hands out nothing */
        VERBOSE("archive: %s\n", err.msg);
        return;
    }
    for (size_t i = 0; i < t.nchannels; i++)
        for (int k = 0; k < 3; k++)
            if (t.channels[i].d[k].n && !isfinite(t.channels[i].d[k].max_abs))
                abort();
    VERBOSE("archive: %zu channels, plug-in %s\n", t.nchannels,
            ofm_plugin_name(t.plugin));
    ofm_archive_trial_free(&t);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *sp = data, *dp = data;
    size_t sn = size, dn = size;
    if (size >= 8 && memcmp(data, "OFM2", 4) == 0) {
        size_t len = (size_t)data[4] | (size_t)data[5] << 8 |
                     (size_t)data[6] << 16 | (size_t)data[7] << 24;
        if (len > size - 8)
            return 0;
        sp = data + 8;
        sn = len;
        dp = sp + len;
        dn = size - 8 - len;
    }
    ofm_c3d *sc = read_c3d(sp, sn, "static.c3d");
    if (sc) { /* a hostile OFM_QUALITY group is refused or read, bounded */
        ofm_quality *q = NULL;
        ofm_error qerr;
        if (ofm_quality_from_c3d(sc, "static.c3d", &q, &qerr) == OFM_OK &&
            q->nentries > 255 * 4)
            abort();
        ofm_quality_free(q);
    }
    ofm_c3d *dc = sc && dp != sp ? read_c3d(dp, dn, "dynamic.c3d") : NULL;
    if (!sc || (dp != sp && !dc)) {
        ofm_c3d_free(sc);
        ofm_c3d_free(dc);
        return 0;
    }
    ofm_trial *st = NULL, *dy = NULL;
    ofm_error err;
    if (ofm_trial_from_c3d(sc, "static.c3d", &st, &err) == OFM_OK &&
        ofm_trial_from_c3d(dc ? dc : sc, "dynamic.c3d", &dy, &err) ==
            OFM_OK) {
        ofm_settings s;
        ofm_settings_init(&s);
        ofm_settings_from_c3d(sc, &s);
        /* write_back adds channels to the walking trial's C3D: the
         * stream reads an untouched copy, as dy was read */
        ofm_c3d *pristine = read_c3d(dp, dn, "dynamic.c3d");
        if (pristine) {
            ofm_settings ls = s; /* the older plug-in's rules */
            ls.plugin = OFM_PLUGIN_LEGACY;
            ls.vicon_reruns = 0;
            run(st, dy, &s, OFM_V1_0, 0, dc ? dc : sc, pristine);
            run(st, dy, &s, OFM_V1_1, 0, dc ? dc : sc, pristine);
            run(st, dy, &ls, OFM_V1_0, 0, dc ? dc : sc, pristine);
            run_archive(pristine);
        }
        run(st, dy, &s, OFM_V1_0, 1, NULL, NULL);
        run(st, dy, &s, OFM_V1_1, 2, NULL, NULL);
        ofm_c3d_free(pristine);
    }
    ofm_trial_free(st);
    ofm_trial_free(dy);
    ofm_c3d_free(sc);
    ofm_c3d_free(dc);
    return 0;
}
