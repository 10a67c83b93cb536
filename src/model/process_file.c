/*
 * process_file.c — a walking trial's C3D in, the OFM outputs out, one
 * block of frames at a time (ofm_process_c3d_files, model.h).
 *
 * The C3D writer asks for the output channels' samples block by block
 * (ofm_c3d_write_with) while it writes the data section; each request is
 * served from the stream's current block, fetching the next block when it
 * runs out (the two block sizes need not agree), and the same frames go to
 * the CSV as they pass. The channel names must be known before the writer
 * starts, so the first block is processed first. The trial's data
 * quality (the OFM_QUALITY group, ofm/quality.h) is known after that block
 * for a trial of one block; a longer one's after its last block, so its
 * group is given its values once the data section is written
 * (ofm_c3d_write_with_late: the data go to a second temporary file first),
 * and the model runs over the trial once.
 */
#include "ofm/model.h"

#include "model/model_priv.h"
#include "util/outfile.h"
#include "util/paths.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

typedef struct job {
    ofm_stream *st;
    const ofm_outputs *cur;   /* current block */
    size_t used;              /* its frames already served */
    double mm;                /* mm per POINT:UNITS unit */
    outfile csv;
    int have_csv;
    const char *source;       /* the trial's name, for the model's errors */
    ofm_quality *quality;     /* the whole trial's, owned */
} job;

/* The model's errors name the trial, as ofm_run_dynamic_c3d()'s do. */
static int name_source(const job *j, int rc, ofm_error *err)
{
    if (rc && j->source && err && !strstr(err->msg, j->source))
        ofm_error_prefix(err, "%s: ", j->source);
    return rc;
}

/* The current block with frames left, fetching the next when needed. */
static int current(job *j, ofm_error *err)
{
    while (!j->cur || j->used == j->cur->nframes) {
        int rc = ofm_stream_next(j->st, &j->cur, err);
        j->used = 0;
        if (rc)
            return name_source(j, rc, err);
        if (!j->cur)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "outputs: the trial ended early");
    }
    return OFM_OK;
}

/* Serve frames [f0, f0 + n) in order; samples may be NULL (CSV only). */
static int serve(job *j, size_t n, float *samples, ofm_error *err)
{
    for (size_t done = 0; done < n;) {
        int rc = current(j, err);
        if (rc)
            return rc;
        size_t k = j->cur->nframes - j->used;
        if (k > n - done)
            k = n - done;
        if (samples)
            ofm_outputs_samples(j->cur, j->used, k, j->mm,
                                samples + done * j->cur->nchannels * 4);
        errno = 0;
        if (j->have_csv &&
            ofm_outputs_csv_rows(j->csv.f, j->cur, j->used, k) != 0)
            return ofm_error_set(err, OFM_EIO, "%s: cannot write: %s",
                                 j->csv.path, strerror(errno ? errno : EIO));
        j->used += k;
        done += k;
    }
    return OFM_OK;
}

static int fill(void *ctx, size_t frame0, size_t n, float *samples,
                ofm_error *err)
{
    (void)frame0; /* the writer asks in order, as the stream gives */
    return serve(ctx, n, samples, err);
}

/* A trial none of whose output frames is valid gives no output file. */
static int check_valid(const job *j, const ofm_c3d *c, ofm_error *err)
{
    if (j->quality && j->quality->valid_frames == 0)
        return ofm_error_set(err, OFM_EMODEL,
                             "%s: no output frame is valid (every channel is "
                             "invalid in all %zu frames): the markers the "
                             "model needs are missing or unusable",
                             j->source ? j->source : "walking trial",
                             c->nframes);
    return OFM_OK;
}

/* ofm_c3d_late_fn: after the last block, the trial's quality into the
 * OFM_QUALITY group (or no file, when no output frame is valid). */
static int late_quality(void *ctx, ofm_c3d *c, ofm_error *err)
{
    job *j = ctx;
    if (!j->quality)
        j->quality = ofm_stream_take_quality(j->st);
    if (!j->quality)
        return ofm_error_set(err, OFM_EUSAGE, "outputs: no data quality");
    int rc = check_valid(j, c, err);
    return rc ? rc : ofm_quality_to_c3d(j->quality, c, err);
}

static char *copy_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

static int run(job *j, ofm_c3d *c, const ofm_calib *cal, const char *out_c3d,
               size_t block, ofm_error *err)
{
    int rc;
    /* the first block gives the channel names and kinds */
    if ((rc = current(j, err)))
        return rc;
    const ofm_outputs *o = j->cur;
    errno = 0;
    if (j->have_csv && ofm_outputs_csv_header(j->csv.f, o) != 0)
        return ofm_error_set(err, OFM_EIO, "%s: cannot write: %s", j->csv.path,
                             strerror(errno ? errno : EIO));
    if (!out_c3d) {
        if ((rc = serve(j, c->nframes, NULL, err)))
            return rc;
        j->quality = ofm_stream_take_quality(j->st);
        return check_valid(j, c, err);
    }
    /* the whole trial's quality: a trial of one block has it now; a longer
     * one after its last block, so its OFM_QUALITY group is set late, once
     * the data section is written (ofm_c3d_write_with_late) */
    if (!j->quality)
        j->quality = ofm_stream_take_quality(j->st);
    int late = j->quality == NULL;
    if (!late && (rc = check_valid(j, c, err)))
        return rc;
    /* the labels outlive this block's outputs when the header is written
     * late: copies then, else borrowed */
    size_t nch = o->nchannels; /* o is gone once the next block is made */
    char **labels = calloc(nch ? nch : 1, sizeof *labels);
    if (!labels)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (size_t i = 0; i < nch && rc == OFM_OK; i++)
        if (!(labels[i] = late ? copy_str(o->channels[i].name)
                               : (char *)o->channels[i].name))
            rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    /* like Vicon's files, the output carries the calibration it came from */
    if (rc == OFM_OK)
        rc = ofm_outputs_declare_c3d(o, c, err);
    if (rc == OFM_OK) {
        /* late: the group now, in its place, with its values at the end */
        ofm_quality none;
        memset(&none, 0, sizeof none);
        rc = ofm_quality_to_c3d(late ? &none : j->quality, c, err);
    }
    if (rc == OFM_OK)
        rc = ofm_calib_to_c3d(cal, c, err);
    if (rc == OFM_OK) /* which Vicon plug-in's rules (archive.h) */
        rc = ofm_stream_rules_to_c3d(j->st, c, err);
    if (rc == OFM_OK)
        rc = ofm_c3d_write_with_late(c, nch, (const char *const *)labels, NULL,
                                     block, fill, j, late ? late_quality : NULL, j,
                                     out_c3d, err);
    for (size_t i = 0; late && i < nch; i++)
        free(labels[i]);
    free(labels);
    return rc;
}

int ofm_process_c3d_files(ofm_c3d *c, const char *source, const ofm_calib *cal,
                          const ofm_settings *overrides, const char *out_c3d,
                          const char *out_csv, size_t block, char *warning,
                          size_t warning_size, ofm_error *err)
{
    return ofm_process_c3d_files_q(c, source, cal, overrides, out_c3d, out_csv,
                                   block, warning, warning_size, NULL, err);
}

int ofm_process_c3d_files_q(ofm_c3d *c, const char *source,
                            const ofm_calib *cal, const ofm_settings *overrides,
                            const char *out_c3d, const char *out_csv,
                            size_t block, char *warning, size_t warning_size,
                            ofm_quality **quality, ofm_error *err)
{
    if (quality)
        *quality = NULL;
    if (warning && warning_size)
        warning[0] = '\0';
    if (!c || !cal)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ofm_process_c3d_files: no trial or calibration");
    /* the CSV written over the C3D would lose it (both would "succeed") */
    if (out_c3d && out_csv && ofm_same_path(out_c3d, out_csv))
        return ofm_error_set(err, OFM_EUSAGE,
                             "refusing to write %s twice: the C3D and CSV "
                             "outputs are the same file", out_c3d);
    job j;
    memset(&j, 0, sizeof j);
    j.source = source;
    int rc = ofm_outputs_c3d_units(c, &j.mm, err);
    if (rc == OFM_OK)
        rc = ofm_stream_open_c3d(c, source, cal, overrides, block, &j.st, err);
    if (rc != OFM_OK)
        return name_source(&j, rc, err);
    if (out_csv && (rc = outfile_open(&j.csv, out_csv, err)) == OFM_OK)
        j.have_csv = 1;
    if (rc == OFM_OK)
        rc = run(&j, c, cal, out_c3d, block, err);
    if (warning && warning_size)
        snprintf(warning, warning_size, "%s", ofm_stream_warning(j.st));
    ofm_stream_close(j.st);
    if (j.have_csv) {
        if (rc == OFM_OK)
            rc = outfile_commit(&j.csv, err);
        else
            outfile_abort(&j.csv);
    }
    if (quality)
        *quality = j.quality;
    else
        ofm_quality_free(j.quality);
    return rc;
}
