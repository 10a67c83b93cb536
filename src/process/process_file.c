/*
 * process_file.c — a walking trial's C3D in, the OFM's and Plug-in Gait's
 * outputs out, one block of frames at a time (ofm_process_c3d,
 * ofm/process.h).
 *
 * The C3D writer asks for the output channels' samples block by block
 * (ofm_c3d_write_with) while it writes the data section; each request is
 * served from the current block, fetching the next block when it runs out
 * (the two block sizes need not agree), and the same frames go to the CSV
 * as they pass. A block is the OFM stream's next block, and Plug-in Gait's
 * stream gives the same frames (its whole-trial pass made at open); the
 * two are served as one set of channels (a view: the channel table is the
 * job's, the sample arrays the streams'), the OFM's first. Without PiG the
 * OFM's block is served as it is, so the bytes are the OFM's alone. The
 * channel names must be known before the writer starts, so the first block
 * is processed first. The trial's data quality (the OFM_QUALITY group,
 * ofm/quality.h) is known after that block for a trial of one block; a
 * longer one's after its last block, so its group is given its values once
 * the data section is written (ofm_c3d_write_with_late: the data go to a
 * second temporary file first), and the models run over the trial once.
 * With Plug-in Gait's helper thread (a plat_worker) and a C3D output, the
 * helper also writes each block's CSV rows while this thread encodes and
 * writes the C3D, and puts the CSV in place while this thread puts the
 * C3D in place; the C3D's rename waits for the CSV's rows (flushed), so a
 * failed CSV leaves neither file. The bytes are the same on either thread.
 */
#include "process/process_priv.h"

#include "c3d/c3d_priv.h"
#include "model/model_priv.h"
#include "model/quality_priv.h"
#include "platform/platform.h"
#include "platform/worker.h"
#include "util/outfile.h"
#include "util/paths.h"
#include "util/text.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

typedef struct job {
    ofm_stream *st;           /* the OFM's, or NULL */
    ofm_pig_stream *pig;      /* Plug-in Gait's, or NULL */
    size_t nframes, block;    /* the trial's; PiG-only blocks */
    size_t next;              /* frames fetched so far */
    long first_frame;
    const ofm_outputs *cur;   /* current block */
    ofm_outputs view;         /* OFM + PiG channels of the block (table
                                 owned, sample arrays the streams') */
    size_t view_cap;
    size_t used;              /* its frames already served */
    double mm;                /* mm per POINT:UNITS unit */
    outfile csv;
    int have_csv;
    const char *source;       /* the trial's name, for the model's errors */
    ofm_quality *qview;       /* with PiG: every channel's, counted here */
    ofm_quality *quality;     /* the whole trial's, owned */
    plat_worker *worker;      /* runs PiG's blocks (or NULL: here) */
    ofm_outputs *kin;         /* PiG kinetics, the whole trial (or NULL) */
    ofm_kinetics_info kin_info;
    /* threads: PiG's (and its kinetics') CSV cells of the current block,
     * made in PiG's thread (tail_ok: the current block's), its table */
    char *tail;
    size_t *tail_end, tail_cap, tail_frames, tail_nch;
    int tail_ok;
    ofm_channel *ptab;
    size_t ptab_cap;
    /* CSV rows on the worker: with a C3D output too, each block's rows are
     * written by the worker while this thread encodes and writes the C3D,
     * and the CSV is put in place there while the C3D is here (csv_async:
     * that plan; csv_ready: the header is out, so rows may follow;
     * csv_covered: the current block's rows are posted; csv_committing:
     * the CSV's commit is) */
    int csv_async, csv_ready, csv_covered, csv_committing;
    /* the posted rows in chunks of CSV_CHUNK frames, claimed in order from
     * `claim`: the worker writes the ones it claims straight to the file;
     * this thread, when it would otherwise wait for them (csv_help),
     * formats the ones it claims into slot[k % 2] (slot_ready: chunk + 1
     * there, 0 when free), and the worker writes those in their turn */
    atomic_size_t claim;
    size_t nchunks;
    char *slot[2];
    size_t slot_cap, slot_len[2];
    atomic_size_t slot_ready[2];
    struct csv_job {
        struct job *j;
        int rc, err_no;   /* csv_write's, and errno after it */
        ofm_error commit; /* the commit's message */
    } cj;
} job;

/* A PiG block computed in a second thread while the OFM's is; with
 * extra, its channels and its kinetics' (the table made by the calling
 * thread over the reserved outputs) are counted into q and their CSV cells
 * made there too (tail: room for them; NULL without a CSV), so the calling
 * thread only splices them into its rows. */
typedef struct pig_job {
    ofm_pig_stream *pig;
    size_t f0, n;
    const ofm_outputs *out;
    const ofm_outputs *reserved; /* what out must be for extra's table */
    ofm_outputs extra;           /* PiG's and its kinetics' channels */
    ofm_quality *q;
    char *tail;
    size_t *tail_end;
    int extra_done;              /* q counted and tail made */
    ofm_error err;
    int rc;
} pig_job;

static void pig_block_run(void *arg)
{
    pig_job *p = arg;
    ofm_error_clear(&p->err);
    p->rc = ofm_pig_stream_block(p->pig, p->f0, p->n, &p->out, &p->err);
    if (p->rc || !p->q || !p->reserved || p->out != p->reserved)
        return; /* the calling thread counts and formats, as without */
    if ((p->rc = ofm_quality_count_block(p->q, &p->extra, &p->err)))
        return;
    if (p->tail)
        ofm_outputs_csv_cells(&p->extra, p->n, p->tail, p->tail_end);
    p->extra_done = 1;
}

/* pj's table of PiG's reserved channels and its kinetics' (frames f0 on),
 * the quality's entries for them and room for their CSV cells, made on
 * this thread (so that PiG's thread allocates nothing). 0, or -1 when
 * anything is missing: PiG's thread then leaves them to this one. */
static int pig_extra(job *j, pig_job *pj)
{
    const ofm_outputs *r = ofm_pig_stream_reserved(j->pig);
    size_t nk = j->kin ? j->kin->nchannels : 0;
    if (!r || r->nframes != pj->n || !j->qview)
        return -1;
    size_t n = r->nchannels + nk;
    if (n > j->ptab_cap) {
        ofm_channel *t = realloc(j->ptab, n * sizeof *t);
        if (!t)
            return -1;
        j->ptab = t;
        j->ptab_cap = n;
    }
    memcpy(j->ptab, r->channels, r->nchannels * sizeof *r->channels);
    process_kinetics_block(j->kin, pj->f0, j->ptab + r->nchannels);
    pj->extra = *r;
    pj->extra.channels = j->ptab;
    pj->extra.nchannels = n;
    pj->extra.quality = NULL;
    /* the entries now (none of the frames): only ranges are added there */
    ofm_outputs none = pj->extra;
    none.nframes = 0;
    ofm_error ignored;
    if (ofm_quality_count_block(j->qview, &none, &ignored) != OFM_OK)
        return -1;
    if (j->have_csv) {
        size_t size = ofm_outputs_csv_cells_size(&pj->extra, pj->n);
        if (size == (size_t)-1)
            return -1;
        if (size > j->tail_cap || pj->n > j->tail_frames) {
            free(j->tail);
            free(j->tail_end);
            j->tail = malloc(size ? size : 1);
            j->tail_end = malloc((pj->n ? pj->n : 1) * sizeof *j->tail_end);
            j->tail_cap = j->tail && j->tail_end ? size : 0;
            j->tail_frames = j->tail_cap ? pj->n : 0;
            if (!j->tail_cap)
                return -1;
        }
        pj->tail = j->tail;
        pj->tail_end = j->tail_end;
    }
    pj->reserved = r;
    pj->q = j->qview;
    return 0;
}

/* The model's errors name the trial, as ofm_run_dynamic_c3d()'s do. */
static int name_source(const job *j, int rc, ofm_error *err)
{
    if (rc && j->source && err && !strstr(err->msg, j->source))
        ofm_error_prefix(err, "%s: ", j->source);
    return rc;
}

/* The view of an OFM block (may be NULL) and a PiG block of the same
 * frames. */
static int make_view(job *j, const ofm_outputs *o, const ofm_outputs *p,
                     int counted, ofm_error *err)
{
    size_t nk = j->kin ? j->kin->nchannels : 0;
    size_t n = (o ? o->nchannels : 0) + p->nchannels + nk;
    if (n > j->view_cap) {
        ofm_channel *ch = realloc(j->view.channels, n * sizeof *ch);
        if (!ch)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        j->view.channels = ch;
        j->view_cap = n;
    }
    const ofm_outputs *f = o ? o : p;
    j->view.nframes = f->nframes;
    j->view.first_frame = f->first_frame;
    j->view.rate = f->rate;
    j->view.version = f->version;
    j->view.nchannels = 0;
    if (o) {
        memcpy(j->view.channels, o->channels, o->nchannels * sizeof *o->channels);
        j->view.nchannels = o->nchannels;
    }
    memcpy(j->view.channels + j->view.nchannels, p->channels,
           p->nchannels * sizeof *p->channels);
    size_t off = j->view.nchannels;
    j->view.nchannels += p->nchannels;
    /* PiG's kinetics after its kinematics: the block's frames of the trial's */
    process_kinetics_block(j->kin, j->next - f->nframes, j->view.channels + j->view.nchannels);
    j->view.nchannels += nk;
    if (counted)
        return OFM_OK; /* by PiG's thread */
    ofm_outputs pk = *p; /* PiG's and its kinetics'; the OFM's counts its own */
    pk.channels = j->view.channels + off;
    pk.nchannels = j->view.nchannels - off;
    return ofm_quality_count_block(j->qview, &pk, err);
}

/* Write the CSV rows [i0, i0 + n) of the current block: 0, or -1 with
 * errno set. */
static int csv_write(job *j, size_t i0, size_t n)
{
    errno = 0;
    return j->tail_ok ? ofm_outputs_csv_rows_tail(j->csv.f, j->cur,
                                                  j->cur->nchannels - j->tail_nch, i0, n,
                                                  j->tail, j->tail_end)
                      : ofm_outputs_csv_rows(j->csv.f, j->cur, i0, n);
}

static int csv_fail(const job *j, int err_no, ofm_error *err)
{
    return ofm_error_set(err, OFM_EIO, "%s: cannot write: %s", j->csv.path,
                         strerror(err_no ? err_no : EIO));
}

/* Every byte of the CSV handed to the file: 0, or -1 with errno set (a
 * failed write shows here at the latest, not only when it is closed). */
static int csv_flush(job *j)
{
    errno = 0;
    return fflush(j->csv.f) != 0 || ferror(j->csv.f) ? -1 : 0;
}

enum { CSV_CHUNK = 16 };

/* Frames of chunk k of a block of n frames. */
static size_t chunk_frames(size_t n, size_t k)
{
    size_t i0 = k * CSV_CHUNK;
    return n - i0 < CSV_CHUNK ? n - i0 : CSV_CHUNK;
}

/* Wait, spinning, until *a holds want (the other thread is running the
 * work that stores it). */
static void spin_until(atomic_size_t *a, size_t want)
{
    for (unsigned i = 1; atomic_load_explicit(a, memory_order_acquire) != want; i++) {
        plat_cpu_relax();
        if ((i & 1023) == 0)
            plat_thread_yield();
    }
}

/* The worker's turn for the chunks [k0, k1) this thread formatted: each
 * written (unless a write failed before) and its slot freed. 0, or -1
 * with errno set. */
static int csv_owner_chunks(job *j, size_t k0, size_t k1, int failed)
{
    for (size_t k = k0; k < k1; k++) {
        int s = (int)(k & 1);
        spin_until(&j->slot_ready[s], k + 1);
        if (!failed) {
            errno = 0;
            failed = fwrite(j->slot[s], 1, j->slot_len[s], j->csv.f) != j->slot_len[s];
        }
        atomic_store_explicit(&j->slot_ready[s], 0, memory_order_release);
    }
    return failed ? -1 : 0;
}

/* The worker's job: every CSV row of the current block, chunk by chunk in
 * order (those this thread claimed from its slots), flushed after the
 * trial's last. The same bytes as the rows written in one call. */
static void csv_run(void *arg)
{
    struct csv_job *c = arg;
    job *j = c->j;
    size_t n = j->cur->nframes, done = 0; /* chunks [0, done) written */
    int failed = 0, err_no = 0;
    for (;;) {
        size_t k = atomic_fetch_add_explicit(&j->claim, 1, memory_order_acq_rel);
        if (k >= j->nchunks)
            break;
        if (csv_owner_chunks(j, done, k, failed) != 0 && !failed) {
            failed = 1;
            err_no = errno;
        }
        if (!failed && csv_write(j, k * CSV_CHUNK, chunk_frames(n, k)) != 0) {
            failed = 1;
            err_no = errno;
        }
        done = k + 1;
    }
    if (csv_owner_chunks(j, done, j->nchunks, failed) != 0 && !failed) {
        failed = 1;
        err_no = errno;
    }
    c->rc = failed ? -1 : 0;
    if (c->rc == 0 && j->next >= j->nframes) {
        c->rc = csv_flush(j);
        err_no = errno;
    }
    c->err_no = err_no;
}

/* While the worker writes the posted rows: claim chunks of them and format
 * them here, for the worker to write (only once it has taken the job, so
 * that it is there to empty the slots). */
static void csv_help(job *j)
{
    if (!j->slot[0] || !plat_worker_taken(j->worker))
        return;
    const ofm_outputs *o = j->cur;
    size_t n = o->nframes, nown = j->tail_ok ? o->nchannels - j->tail_nch : o->nchannels;
    for (;;) {
        size_t k = atomic_fetch_add_explicit(&j->claim, 1, memory_order_acq_rel);
        if (k >= j->nchunks)
            return;
        int s = (int)(k & 1);
        spin_until(&j->slot_ready[s], 0);
        j->slot_len[s] = ofm_outputs_csv_rows_mem(j->slot[s], o, nown, k * CSV_CHUNK,
                                                  chunk_frames(n, k),
                                                  j->tail_ok ? j->tail : NULL, j->tail_end);
        atomic_store_explicit(&j->slot_ready[s], k + 1, memory_order_release);
    }
}

/* Room in the two slots for CSV_CHUNK rows of the current block; without
 * it (too large, out of memory) this thread does not help. */
static void csv_slots(job *j)
{
    size_t cells = ofm_outputs_csv_cells_size(j->cur, CSV_CHUNK);
    size_t need = cells == (size_t)-1 || cells > (size_t)-1 / 2 ? 0 : cells + 26 * CSV_CHUNK;
    if (j->slot[0] && need <= j->slot_cap)
        return;
    free(j->slot[0]);
    free(j->slot[1]);
    j->slot[0] = j->slot[1] = NULL;
    j->slot_cap = 0;
    if (!need || !(j->slot[0] = malloc(need)) || !(j->slot[1] = malloc(need))) {
        free(j->slot[0]);
        j->slot[0] = NULL;
        return;
    }
    j->slot_cap = need;
}

/* Hand the current block's CSV rows to the worker (when the plan says so
 * and the header is written); after the trial's last block the worker
 * rests once it is done. Where the worker takes no job, serve() writes the
 * rows itself. */
static void csv_post(job *j)
{
    j->csv_covered = 0;
    if (!j->csv_async || !j->csv_ready || !j->cur)
        return;
    j->cj.j = j;
    j->cj.rc = 0;
    j->cj.err_no = 0;
    csv_slots(j);
    j->nchunks = (j->cur->nframes + CSV_CHUNK - 1) / CSV_CHUNK;
    atomic_store(&j->claim, 0);
    atomic_store(&j->slot_ready[0], 0);
    atomic_store(&j->slot_ready[1], 0);
    j->csv_covered = plat_worker_submit(j->worker, csv_run, &j->cj) == 0;
    if (j->next >= j->nframes)
        plat_worker_rest(j->worker); /* its last job: no more to spin for */
}

/* The posted CSV rows have been written (by the worker, or here now if it
 * had not taken them): their error, if any. Before the current block
 * changes, and before the CSV file is closed. */
static int csv_wait(job *j, ofm_error *err)
{
    if (!j->csv_covered)
        return OFM_OK;
    j->csv_covered = 0;
    csv_help(j);
    plat_worker_wait(j->worker);
    return j->cj.rc ? csv_fail(j, j->cj.err_no, err) : OFM_OK;
}

/* The worker's last job: the CSV flushed, closed and renamed into place. */
static void csv_commit_run(void *arg)
{
    struct csv_job *c = arg;
    ofm_error_clear(&c->commit);
    c->rc = outfile_commit(&c->j->csv, &c->commit);
}

/* The C3D is written, not yet in place (c3d_ready): the CSV's rows must
 * be too, flushed, or the C3D is not put in place either (neither output
 * is left); then, with the worker, the CSV is put in place there while the
 * C3D is here. */
static int csv_before_rename(void *ctx, ofm_error *err)
{
    job *j = ctx;
    int rc = csv_wait(j, err);
    if (rc || !j->have_csv)
        return rc;
    if (csv_flush(j) != 0)
        return csv_fail(j, errno, err);
    if (!j->csv_async)
        return OFM_OK;
    ofm_error_clear(&j->cj.commit);
    j->cj.rc = 0;
    j->csv_committing = plat_worker_submit(j->worker, csv_commit_run, &j->cj) == 0;
    plat_worker_rest(j->worker);
    return OFM_OK;
}

/* The CSV's commit posted by csv_before_rename has run: its result (0 when
 * none was posted). */
static int csv_commit_wait(job *j, ofm_error *err)
{
    if (!j->csv_committing)
        return OFM_OK;
    j->csv_committing = 0;
    j->have_csv = 0; /* committed or aborted there */
    plat_worker_wait(j->worker);
    if (j->cj.rc && err)
        *err = j->cj.commit;
    return j->cj.rc;
}

/* The current block with frames left, fetching the next when needed. */
static int current(job *j, ofm_error *err)
{
    while (!j->cur || j->used == j->cur->nframes) {
        int wrc = csv_wait(j, err); /* the rows it writes are this block's */
        if (wrc)
            return wrc;
        const ofm_outputs *o = NULL, *p = NULL;
        size_t f0 = j->next, n;
        int rc;
        j->used = 0;
        j->cur = NULL;
        j->tail_ok = 0;
        if (j->st && j->pig && j->worker && j->next < j->nframes) {
            /* both models on the block, side by side */
            pig_job pj;
            memset(&pj, 0, sizeof pj);
            pj.pig = j->pig;
            pj.f0 = f0;
            pj.n = j->nframes - f0 < j->block ? j->nframes - f0 : j->block;
            pj.out = NULL;
            /* the block's memory made here, from this thread's heap: a
             * second thread's first malloc takes a fresh arena, every page
             * of it a page fault (about 140 on Default's pair, at several
             * us each). A failure is the block's own to report. */
            ofm_error ignored;
            if (ofm_pig_stream_reserve(j->pig, f0, pj.n, &ignored) == OFM_OK &&
                pig_extra(j, &pj) != 0) {
                pj.q = NULL; /* counted and formatted here */
                pj.tail = NULL;
            }
            int posted = plat_worker_submit(j->worker, pig_block_run, &pj) == 0;
            if (!posted)
                pig_block_run(&pj);
            rc = ofm_stream_next(j->st, &o, err);
            if (posted)
                plat_worker_wait(j->worker); /* or run here if not taken */
            if (f0 + pj.n >= j->nframes && !j->csv_async)
                plat_worker_rest(j->worker); /* the last block: no more jobs */
            if (rc)
                return name_source(j, rc, err);
            if (pj.rc) {
                if (err)
                    *err = pj.err;
                return name_source(j, pj.rc, err);
            }
            if (!o || o->nframes != pj.n)
                return ofm_error_set(err, OFM_EUSAGE, "outputs: the models' blocks differ");
            j->next = f0 + pj.n;
            if ((rc = make_view(j, o, pj.out, pj.extra_done, err)))
                return name_source(j, rc, err);
            j->tail_nch = pj.extra.nchannels;
            j->tail_ok = pj.extra_done && pj.tail &&
                         o->nchannels + j->tail_nch == j->view.nchannels;
            j->cur = &j->view;
            csv_post(j);
            continue;
        }
        if (j->st) {
            if ((rc = ofm_stream_next(j->st, &o, err)))
                return name_source(j, rc, err);
            if (!o)
                return ofm_error_set(err, OFM_EUSAGE, "outputs: the trial ended early");
            n = o->nframes;
        } else {
            if (j->next >= j->nframes)
                return ofm_error_set(err, OFM_EUSAGE, "outputs: the trial ended early");
            n = j->nframes - j->next < j->block ? j->nframes - j->next : j->block;
        }
        j->next = f0 + n;
        if (!j->pig) {
            j->cur = o;
            csv_post(j);
            continue;
        }
        if ((rc = ofm_pig_stream_block(j->pig, f0, n, &p, err)) ||
            (rc = make_view(j, o, p, 0, err)))
            return name_source(j, rc, err);
        j->cur = &j->view;
        csv_post(j);
    }
    return OFM_OK;
}

/* The whole trial's quality into j->quality once its last block is made
 * (else it stays NULL). With PiG: the OFM stream's (its channels and
 * markers) joined with PiG's channels counted block by block. 0, or
 * OFM_ENOMEM. */
static int quality_done(job *j, ofm_error *err)
{
    if (j->quality || !j->pig) {
        if (!j->quality)
            j->quality = ofm_stream_take_quality(j->st);
        return OFM_OK;
    }
    if (j->next < j->nframes)
        return OFM_OK;
    ofm_quality *oq = j->st ? ofm_stream_take_quality(j->st) : NULL;
    if (j->st && !oq)
        return OFM_OK;
    j->quality = process_quality_join(oq, j->qview, err);
    j->qview = NULL;
    process_kinetics_quality(j->quality, &j->kin_info);
    return j->quality ? OFM_OK : OFM_ENOMEM;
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
        if (j->have_csv && !j->csv_covered && csv_write(j, j->used, k) != 0)
            return csv_fail(j, errno, err);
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
    int rc = quality_done(j, err);
    if (rc)
        return rc;
    if (!j->quality)
        return ofm_error_set(err, OFM_EUSAGE, "outputs: no data quality");
    rc = check_valid(j, c, err);
    return rc ? rc : ofm_quality_to_c3d(j->quality, c, err);
}

/* The calibration and Plug-in Gait's values into c's PROCESSING, as the
 * output carries them. */
static int put_processing(const job *j, ofm_c3d *c, const ofm_calib *cal,
                          const ofm_pig_values *pv, ofm_error *err)
{
    if (!j->st && !j->pig)
        return OFM_OK;
    int rc = ofm_session_to_c3d(j->st ? cal : NULL, j->pig ? pv : NULL, c, err);
    if (rc == OFM_OK) /* which Vicon plug-in's rules (archive.h) */
        rc = ofm_stream_rules_to_c3d(j->st, c, err);
    return rc;
}

static int run(job *j, ofm_c3d *c, const ofm_calib *cal, const ofm_pig_values *pv,
               const char *out_c3d, size_t block, ofm_error *err)
{
    int rc;
    /* the first block gives the channel names and kinds */
    if ((rc = current(j, err)))
        return rc;
    const ofm_outputs *o = j->cur;
    errno = 0;
    if (j->have_csv && ofm_outputs_csv_header(j->csv.f, o) != 0)
        return csv_fail(j, errno, err);
    j->csv_ready = 1;
    csv_post(j); /* the first block's rows, beside the C3D's writing */
    if (!out_c3d) {
        if ((rc = serve(j, c->nframes, NULL, err)) || (rc = quality_done(j, err)))
            return rc;
        return check_valid(j, c, err);
    }
    /* the whole trial's quality: a trial of one block has it now; a longer
     * one after its last block, so its OFM_QUALITY group is set late, once
     * the data section is written (ofm_c3d_write_with_late) */
    if ((rc = quality_done(j, err)))
        return rc;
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
        if (!(labels[i] = late ? ofm_text_dup(o->channels[i].name)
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
        rc = put_processing(j, c, cal, pv, err);
    if (rc == OFM_OK) /* which Vicon plug-in's rules (archive.h) */
        rc = ofm_stream_rules_to_c3d(j->st, c, err);
    c3d_ready ready = {csv_before_rename, j};
    if (rc == OFM_OK)
        rc = c3d_write_with_ready(c, nch, (const char *const *)labels, NULL, block, fill, j,
                                  late ? late_quality : NULL, j,
                                  j->have_csv ? &ready : NULL, out_c3d, err);
    for (size_t i = 0; late && i < nch; i++)
        free(labels[i]);
    free(labels);
    return rc;
}

/* Open the models' streams: the OFM's (as the mode and calibration allow)
 * and Plug-in Gait's (as the plan says). */
static int open_streams(job *j, ofm_c3d *c, const char *source, const ofm_calib *cal,
                        const ofm_settings *over, const ofm_settings *pig_over,
                        size_t block, ofm_pig_values *pv, ofm_process_info *info,
                        ofm_error *err)
{
    int mode = process_pig_mode(pig_over ? pig_over : over), run = 0, rc;
    ofm_settings mode_only;
    const ofm_settings *vals = pig_over;
    if (!vals) { /* only the mode: the caller merged the trial into over */
        ofm_settings_init(&mode_only);
        mode_only.pig_mode = mode;
        vals = &mode_only;
    }
    if (mode != OFM_PIG_OFF &&
        (rc = process_pig_plan(c, source, cal, vals, 0, &run, pv, info, err)))
        return name_source(j, rc, err);
    if (process_ofm_runs(mode, cal) || (!run && mode != OFM_PIG_ONLY)) {
        if (!cal)
            return ofm_error_set(err, OFM_EUSAGE,
                                 "ofm_process_c3d: no calibration for the OFM");
        if ((rc = ofm_stream_open_c3d(c, source, cal, over, block, &j->st, err)))
            return name_source(j, rc, err);
        if (info)
            info->ofm = 1;
    }
    if (!run)
        return OFM_OK;
    if ((rc = ofm_pig_stream_open_c3d(c, source, pv, 0, &j->pig, err))) {
        if (mode != OFM_PIG_AUTO || !j->st)
            return name_source(j, rc, err);
        if (info) /* auto: the OFM's outputs stand */
            snprintf(info->pig_note, sizeof info->pig_note, "Plug-in Gait not run: %.560s",
                     err->msg);
        ofm_error_clear(err);
        return OFM_OK;
    }
    if (!(j->qview = ofm_quality_new(c->nframes, c->first_frame)))
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    if (info) {
        info->pig = 1;
        info->pig_values = *pv;
        process_pig_note(info, pv, ofm_pig_stream_progression(j->pig));
    }
    return OFM_OK;
}

/* PiG's kinetics once its stream is open (or not: on is then an error). */
static int open_kinetics(job *j, const ofm_c3d *c, const char *source,
                         const ofm_settings *over, const ofm_settings *pig_over,
                         const ofm_pig_values *pv, ofm_process_info *info, ofm_error *err)
{
    int rc = process_kinetics_open(c, source, pig_over ? pig_over : over, j->pig, pv, &j->kin,
                                   &j->kin_info, err);
    if (rc)
        return name_source(j, rc, err);
    if (info) {
        info->kinetics = j->kin != NULL;
        snprintf(info->kinetics_note, sizeof info->kinetics_note, "%s", j->kin_info.note);
    }
    return OFM_OK;
}

int ofm_process_c3d(ofm_c3d *c, const char *source, const ofm_calib *cal,
                    const ofm_settings *over, const ofm_settings *pig_over,
                    const char *out_c3d, const char *out_csv, size_t block,
                    unsigned flags, ofm_process_info *info, ofm_quality **quality,
                    ofm_error *err)
{
    ofm_session_opts o = {flags, NULL};
    return ofm_process_c3d_opts(c, source, cal, over, pig_over, out_c3d, out_csv, block,
                                &o, info, quality, err);
}

int ofm_process_c3d_opts(ofm_c3d *c, const char *source, const ofm_calib *cal,
                         const ofm_settings *over, const ofm_settings *pig_over,
                         const char *out_c3d, const char *out_csv, size_t block,
                         const ofm_session_opts *opts, ofm_process_info *info,
                         ofm_quality **quality, ofm_error *err)
{
    if (quality)
        *quality = NULL;
    if (info)
        memset(info, 0, sizeof *info);
    if (!c)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ofm_process_c3d_files: no trial or calibration");
    if (!cal && process_pig_mode(pig_over ? pig_over : over) != OFM_PIG_ONLY)
        return ofm_error_set(err, OFM_EUSAGE,
                             "ofm_process_c3d_files: no trial or calibration");
    /* the CSV written over the C3D would lose it (both would "succeed") */
    if (out_c3d && out_csv && ofm_same_path(out_c3d, out_csv))
        return ofm_error_set(err, OFM_EUSAGE,
                             "refusing to write %s twice: the C3D and CSV "
                             "outputs are the same file", out_c3d);
    job j;
    ofm_pig_values pv;
    memset(&j, 0, sizeof j);
    j.source = source;
    j.nframes = c->nframes;
    j.first_frame = c->first_frame;
    /* the OFM stream's block rule (ofm_stream_open) */
    j.block = block ? block : c->nframes <= 4096 ? 4096 : 1024;
    int rc = ofm_c3d_point_mm(c, &j.mm, err);
    if (rc == OFM_OK && c->nframes == 0)
        rc = ofm_error_set(err, OFM_EMODEL, "walking trial has no frames");
    if (rc == OFM_OK)
        rc = open_streams(&j, c, source, cal, over, pig_over, block, &pv, info, err);
    if (rc == OFM_OK)
        rc = open_kinetics(&j, c, source, over, pig_over, &pv, info, err);
    if (rc != OFM_OK) {
        ofm_stream_close(j.st);
        ofm_pig_stream_close(j.pig);
        ofm_quality_free(j.qview);
        ofm_outputs_free(j.kin);
        return name_source(&j, rc, err);
    }
    if (out_csv && (rc = outfile_open(&j.csv, out_csv, err)) == OFM_OK)
        j.have_csv = 1;
    /* both models: PiG's blocks beside the OFM's (OFM_SESSION_THREADS) */
    plat_worker *own = NULL;
    j.worker = process_worker(opts, j.st && j.pig, &own);
    j.csv_async = j.have_csv && out_c3d && j.worker;
    if (rc == OFM_OK)
        rc = run(&j, c, cal, &pv, out_c3d, block, err);
    int wrc = csv_wait(&j, rc ? NULL : err); /* before the CSV is closed */
    if (rc == OFM_OK)
        rc = wrc;
    /* the CSV put in place by the worker (the C3D's rename has been tried:
     * when only that failed, the new CSV stays) */
    wrc = csv_commit_wait(&j, rc ? NULL : err);
    if (rc == OFM_OK)
        rc = wrc;
    plat_worker_stop(own);
    if (info && j.st)
        snprintf(info->warning, sizeof info->warning, "%s", ofm_stream_warning(j.st));
    ofm_stream_close(j.st);
    ofm_pig_stream_close(j.pig);
    ofm_outputs_free(j.kin);
    free(j.view.channels);
    free(j.ptab);
    free(j.tail);
    free(j.tail_end);
    free(j.slot[0]);
    free(j.slot[1]);
    if (j.have_csv) {
        if (rc == OFM_OK)
            rc = outfile_commit(&j.csv, err);
        else
            outfile_abort(&j.csv);
    }
    ofm_quality_free(j.qview);
    if (quality)
        *quality = j.quality;
    else
        ofm_quality_free(j.quality);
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
    ofm_process_info info;
    if (warning && warning_size)
        warning[0] = '\0';
    int rc = ofm_process_c3d(c, source, cal, overrides, NULL, out_c3d, out_csv, block, 0,
                             &info, quality, err);
    if (warning && warning_size)
        snprintf(warning, warning_size, "%s", info.warning);
    return rc;
}
