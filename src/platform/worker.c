/*
 * worker.c — the helper thread of worker.h: one job slot, claimed by an
 * atomic compare-and-swap; a bounded spin, then a condition variable.
 *
 * The slot's state (only these moves):
 *   IDLE --submit--> POSTED --worker claims--> RUNNING --ends--> DONE
 *   POSTED --owner claims (wait)--> OWNER --ends--> IDLE
 *   DONE --wait--> IDLE
 * fn and arg are written by the owner while the slot is IDLE (the worker
 * reads them only after claiming, so never meanwhile). POSTED is stored
 * and DONE is stored under the mutex, so a thread that checks the state
 * under the mutex and then waits on the condition cannot miss the store.
 */
#include "platform/worker.h"
#include "platform/platform.h"

#include <stdatomic.h>
#include <stdlib.h>

enum { IDLE, POSTED, RUNNING, DONE, OWNER };

struct plat_worker {
    atomic_int state;
    atomic_int stop;  /* the owner asks the thread to end */
    atomic_int rest;  /* the owner says no job comes soon: block */
    atomic_int detached; /* with stop: the thread frees w as it ends */
    atomic_ulong ran; /* jobs the helper ran */
    void (*fn)(void *);
    void *arg;
    void (*first)(void *); /* run by the thread before its first job */
    void *first_arg;
    double spin_s;
    plat_mutex *m;
    plat_cond *job_cv;  /* POSTED or stop, for the helper */
    plat_cond *done_cv; /* DONE, for the owner */
    plat_thread *t;
};

/* Spin until the state is `want`, at most w->spin_s seconds (the clock
 * read every 64 pauses; the processor offered to other threads every
 * 1024). 1 when reached; 0 on time out or, for the helper, when asked to
 * stop or rest. */
static int spin_for(plat_worker *w, int want, int helper)
{
    if (w->spin_s <= 0.0)
        return 0;
    double t0 = plat_now();
    for (unsigned i = 1;; i++) {
        if (atomic_load_explicit(&w->state, memory_order_acquire) == want)
            return 1;
        if (helper && (atomic_load_explicit(&w->stop, memory_order_relaxed) ||
                       atomic_load_explicit(&w->rest, memory_order_relaxed)))
            return 0;
        plat_cpu_relax();
        if ((i & 63) == 0) {
            if (plat_now() - t0 > w->spin_s)
                return 0;
            if ((i & 1023) == 0)
                plat_thread_yield(); /* a loaded machine: let others run */
        }
    }
}

static void worker_free(plat_worker *w)
{
    plat_cond_free(w->done_cv);
    plat_cond_free(w->job_cv);
    plat_mutex_free(w->m);
    free(w);
}

static void worker_main(void *p)
{
    plat_worker *w = p;
    if (w->first)
        w->first(w->first_arg);
    for (;;) {
        if (!spin_for(w, POSTED, 1)) {
            plat_mutex_lock(w->m);
            while (atomic_load(&w->state) != POSTED && !atomic_load(&w->stop))
                plat_cond_wait(w->job_cv, w->m);
            plat_mutex_unlock(w->m);
        }
        int expect = POSTED;
        if (atomic_compare_exchange_strong(&w->state, &expect, RUNNING)) {
            w->fn(w->arg);
            atomic_fetch_add_explicit(&w->ran, 1, memory_order_relaxed);
            plat_mutex_lock(w->m);
            atomic_store(&w->state, DONE);
            plat_cond_signal(w->done_cv);
            plat_mutex_unlock(w->m);
        } else if (atomic_load(&w->stop)) {
            /* stop never comes with a job posted (see stop) */
            if (atomic_load(&w->detached)) {
                /* the owner's last touch of w is its unlock in release */
                plat_mutex_lock(w->m);
                plat_mutex_unlock(w->m);
                worker_free(w);
            }
            return;
        }
        /* else the owner took it: wait for the next */
    }
}

plat_worker *plat_worker_start(double spin_s)
{
    return plat_worker_start_first(spin_s, NULL, NULL);
}

plat_worker *plat_worker_start_first(double spin_s, void (*first)(void *), void *arg)
{
    plat_worker *w = calloc(1, sizeof *w);
    if (!w)
        return NULL;
    w->first = first;
    w->first_arg = arg;
    atomic_init(&w->state, IDLE);
    atomic_init(&w->stop, 0);
    atomic_init(&w->rest, 0);
    atomic_init(&w->detached, 0);
    atomic_init(&w->ran, 0);
    w->spin_s = spin_s > 1.0 ? 1.0 : spin_s > 0.0 ? spin_s : 0.0;
    w->m = plat_mutex_new();
    w->job_cv = plat_cond_new();
    w->done_cv = plat_cond_new();
    if (!w->m || !w->job_cv || !w->done_cv || plat_thread_start(&w->t, worker_main, w) != 0) {
        plat_cond_free(w->done_cv);
        plat_cond_free(w->job_cv);
        plat_mutex_free(w->m);
        free(w);
        return NULL;
    }
    return w;
}

int plat_worker_submit(plat_worker *w, void (*fn)(void *), void *arg)
{
    if (!w || !fn || atomic_load(&w->state) != IDLE)
        return -1;
    w->fn = fn;
    w->arg = arg;
    atomic_store(&w->rest, 0);
    plat_mutex_lock(w->m);
    atomic_store(&w->state, POSTED);
    plat_cond_signal(w->job_cv);
    plat_mutex_unlock(w->m);
    return 0;
}

int plat_worker_wait(plat_worker *w)
{
    if (!w)
        return -1;
    int expect = POSTED;
    if (atomic_compare_exchange_strong(&w->state, &expect, OWNER)) {
        w->fn(w->arg); /* not taken yet: run here, at once */
        atomic_store(&w->state, IDLE);
        return 1;
    }
    if (expect == IDLE || expect == OWNER)
        return -1; /* nothing posted */
    if (expect == RUNNING && !spin_for(w, DONE, 0)) {
        plat_mutex_lock(w->m);
        while (atomic_load(&w->state) != DONE)
            plat_cond_wait(w->done_cv, w->m);
        plat_mutex_unlock(w->m);
    }
    atomic_store(&w->state, IDLE);
    return 0;
}

int plat_worker_taken(const plat_worker *w)
{
    if (!w)
        return 0;
    int st = atomic_load_explicit(&((plat_worker *)w)->state, memory_order_acquire);
    return st == RUNNING || st == DONE;
}

void plat_worker_rest(plat_worker *w)
{
    if (w)
        atomic_store(&w->rest, 1);
}

unsigned long plat_worker_jobs_run(const plat_worker *w)
{
    return w ? atomic_load(&((plat_worker *)w)->ran) : 0;
}

void plat_worker_stop(plat_worker *w)
{
    if (!w)
        return;
    plat_worker_wait(w); /* a job still posted: run (or waited for) now */
    plat_mutex_lock(w->m);
    atomic_store(&w->stop, 1);
    plat_cond_signal(w->job_cv);
    plat_mutex_unlock(w->m);
    plat_thread_join(w->t);
    worker_free(w);
}

void plat_worker_release(plat_worker *w)
{
    if (!w)
        return;
    plat_worker_wait(w); /* a job still posted: run (or waited for) now */
    plat_thread *t = w->t; /* w may be gone once the thread sees stop */
    plat_mutex_lock(w->m);
    atomic_store(&w->detached, 1);
    atomic_store(&w->stop, 1);
    plat_cond_signal(w->job_cv);
    plat_mutex_unlock(w->m);
    plat_thread_detach(t);
}
