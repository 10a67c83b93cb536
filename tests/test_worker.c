/*
 * test_worker.c — the helper thread of src/platform/worker.h: every job
 * runs exactly once whoever claims it, its results are seen by the owner
 * after plat_worker_wait(), both claim paths happen (the helper's and the
 * owner's), stop with no job, with a job not waited for and right after
 * start, a NULL worker, a second submit refused, the spin bounded (a
 * helper left without jobs uses no processor after its spin time), the
 * first() hook before any job, plat_worker_taken, and release (the thread
 * ends and frees itself, nobody waiting).
 */
#include "platform/platform.h"
#include "platform/worker.h"
#include "testutil.h"

#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

#define NVAL 64

typedef struct work {
    atomic_int runs;     /* times the job ran: must end at 1 */
    atomic_int started;  /* set as it starts */
    atomic_int *release; /* the job waits for it (NULL: no wait) */
    double hold_s;       /* or it runs this long */
    unsigned seed;
    unsigned val[NVAL];  /* plain memory written by the job */
} work;

static void job(void *p)
{
    work *w = p;
    atomic_fetch_add(&w->runs, 1);
    atomic_store(&w->started, 1);
    double t0 = plat_now();
    if (w->release)
        while (!atomic_load(w->release) && plat_now() - t0 < 10.0)
            plat_cpu_relax();
    while (plat_now() - t0 < w->hold_s)
        plat_cpu_relax();
    unsigned x = w->seed;
    for (int i = 0; i < NVAL; i++) {
        x = x * 1664525u + 1013904223u;
        w->val[i] = x;
    }
}

static int vals_ok(const work *w)
{
    unsigned x = w->seed;
    for (int i = 0; i < NVAL; i++) {
        x = x * 1664525u + 1013904223u;
        if (w->val[i] != x)
            return 0;
    }
    return 1;
}

static void work_init(work *w, unsigned seed)
{
    memset(w, 0, sizeof *w);
    atomic_init(&w->runs, 0);
    atomic_init(&w->started, 0);
    w->seed = seed;
}

/* Some arithmetic of the owner's own between submit and wait (0: none):
 * the claims race at every distance. */
static volatile unsigned sink;
static void busy(unsigned n)
{
    unsigned x = n;
    for (unsigned i = 0; i < n; i++)
        x = x * 747796405u + 2891336453u;
    sink = x;
}

/* Many jobs: each exactly once, its values seen; owner + helper = all. */
static void test_many(double spin_s, int n, unsigned *owner_runs, unsigned *helper_runs)
{
    plat_worker *w = plat_worker_start(spin_s);
    CHECK(w != NULL);
    unsigned owner = 0, bad = 0, notposted = 0;
    for (int i = 0; i < n; i++) {
        work wk;
        work_init(&wk, (unsigned)i * 2654435761u);
        if (plat_worker_submit(w, job, &wk) != 0) {
            notposted++;
            continue;
        }
        busy((unsigned)(i % 7) * (unsigned)(i % 13) * 40u);
        int r = plat_worker_wait(w);
        owner += r == 1;
        if (r < 0 || atomic_load(&wk.runs) != 1 || !vals_ok(&wk))
            bad++;
    }
    CHECK_MSG(notposted == 0, "%u of %d jobs refused", notposted, n);
    CHECK_MSG(bad == 0, "%u of %d jobs not run exactly once with their values", bad, n);
    unsigned helper = (unsigned)plat_worker_jobs_run(w);
    CHECK_MSG(owner + helper == (unsigned)n, "owner %u + helper %u != %d jobs", owner,
              helper, n);
    CHECK(plat_worker_wait(w) == -1); /* nothing posted any more */
    plat_worker_stop(w);
    *owner_runs = owner;
    *helper_runs = helper;
}

/* The helper's path for certain: the owner waits until the job has
 * started (on the helper: it is not the owner's) before plat_worker_wait,
 * and the job is held until the owner releases it (wait must then block
 * or spin until the end, not run it again). */
static void test_helper_path(void)
{
    plat_worker *w = plat_worker_start(0.002);
    CHECK(w != NULL);
    atomic_int release;
    atomic_init(&release, 0);
    for (int k = 0; k < 3; k++) {
        work wk;
        work_init(&wk, 17u + (unsigned)k);
        if (k == 2)
            wk.hold_s = 0.03; /* the owner waits past its spin: blocks */
        else
            wk.release = &release;
        atomic_store(&release, 0);
        CHECK(plat_worker_submit(w, job, &wk) == 0);
        double t0 = plat_now();
        while (!atomic_load(&wk.started) && plat_now() - t0 < 10.0)
            plat_sleep_ms(1);
        CHECK_MSG(atomic_load(&wk.started), "the helper did not take a job in 10 s");
        /* a second job while one is posted or running: refused */
        work other;
        work_init(&other, 5);
        CHECK(plat_worker_submit(w, job, &other) == -1);
        CHECK(atomic_load(&other.runs) == 0);
        atomic_store(&release, 1);
        CHECK(plat_worker_wait(w) == 0); /* the helper ran it */
        CHECK(atomic_load(&wk.runs) == 1 && vals_ok(&wk));
        if (k == 1)
            plat_sleep_ms(20); /* the helper's spin ends: it blocks, then is woken */
    }
    CHECK(plat_worker_jobs_run(w) == 3);
    plat_worker_stop(w);
}

/* Stop: right after start, with no job, with a job posted and not waited
 * for (it runs once, before stop returns); rest; a NULL worker. */
static void test_stop(void)
{
    for (int i = 0; i < 20; i++)
        plat_worker_stop(plat_worker_start(i % 2 ? 0.004 : 0.0));
    plat_worker *w = plat_worker_start(0.004);
    CHECK(w != NULL);
    plat_sleep_ms(2);
    plat_worker_stop(w); /* no job ever */
    for (int i = 0; i < 20; i++) {
        work wk;
        work_init(&wk, 99u + (unsigned)i);
        w = plat_worker_start(i % 2 ? 0.004 : 0.0);
        CHECK(w != NULL);
        CHECK(plat_worker_submit(w, job, &wk) == 0);
        if (i % 3 == 0)
            plat_worker_rest(w);
        plat_worker_stop(w);
        CHECK(atomic_load(&wk.runs) == 1 && vals_ok(&wk));
    }
    /* rest, then more jobs: taken or run by the owner, once each */
    w = plat_worker_start(0.004);
    for (int i = 0; i < 50; i++) {
        work wk;
        work_init(&wk, (unsigned)i);
        plat_worker_rest(w);
        CHECK(plat_worker_submit(w, job, &wk) == 0);
        busy(2000);
        CHECK(plat_worker_wait(w) >= 0);
        CHECK(atomic_load(&wk.runs) == 1 && vals_ok(&wk));
    }
    plat_worker_stop(w);
    /* NULL: nothing posted, nothing to wait for */
    work wk;
    work_init(&wk, 1);
    CHECK(plat_worker_submit(NULL, job, &wk) == -1);
    CHECK(plat_worker_wait(NULL) == -1);
    plat_worker_rest(NULL);
    CHECK(plat_worker_jobs_run(NULL) == 0);
    plat_worker_stop(NULL);
    CHECK(atomic_load(&wk.runs) == 0);
}

/* The first() hook: it runs once, on the helper, before the helper takes
 * its first job (a job posted meanwhile waits for it or is the owner's);
 * plat_worker_taken says when the helper has the job. Release: the thread
 * ends on its own and frees the worker (ASan's leak check and TSan run
 * this), a job posted and not waited for runs once before release
 * returns, right after start too. */
typedef struct first_arg {
    atomic_int runs;
    atomic_int done;
} first_arg;

static void first_fn(void *p)
{
    first_arg *f = p;
    atomic_fetch_add(&f->runs, 1);
    plat_sleep_ms(2); /* long enough for the owner's submit to come first */
    atomic_store(&f->done, 1);
}

typedef struct order_job {
    first_arg *f;
    atomic_int first_done_at_start;
    work w;
} order_job;

static void order_run(void *p)
{
    order_job *o = p;
    atomic_store(&o->first_done_at_start, atomic_load(&o->f->done));
    job(&o->w);
}

static void test_first_release(void)
{
    for (int i = 0; i < 6; i++) {
        first_arg f;
        atomic_init(&f.runs, 0);
        atomic_init(&f.done, 0);
        plat_worker *w = plat_worker_start_first(i % 2 ? 0.004 : 0.0, first_fn, &f);
        CHECK(w != NULL);
        order_job o;
        o.f = &f;
        atomic_init(&o.first_done_at_start, 0);
        work_init(&o.w, 700u + (unsigned)i);
        CHECK(plat_worker_taken(w) == 0); /* nothing posted */
        CHECK(plat_worker_submit(w, order_run, &o) == 0);
        if (i < 3) { /* the helper's path: wait until it has the job */
            double t0 = plat_now();
            while (!atomic_load(&o.w.started) && plat_now() - t0 < 10.0)
                plat_sleep_ms(1);
            CHECK_MSG(atomic_load(&o.w.started) && plat_worker_taken(w) == 1,
                      "the helper did not take the job in 10 s");
            CHECK(atomic_load(&o.first_done_at_start) == 1);
        }
        int ran_here = plat_worker_wait(w);
        CHECK(ran_here >= 0 && atomic_load(&o.w.runs) == 1 && vals_ok(&o.w));
        CHECK(plat_worker_taken(w) == 0); /* waited for: the slot is free */
        if (ran_here == 0)
            CHECK(atomic_load(&o.first_done_at_start) == 1);
        plat_worker_stop(w);
        CHECK(atomic_load(&f.runs) == 1);
    }
    for (int i = 0; i < 40; i++) {
        work wk;
        work_init(&wk, 900u + (unsigned)i);
        plat_worker *w = plat_worker_start(i % 2 ? 0.004 : 0.0);
        CHECK(w != NULL);
        if (i % 4 != 0)
            CHECK(plat_worker_submit(w, job, &wk) == 0);
        if (i % 4 == 2) {
            CHECK(plat_worker_wait(w) >= 0);
            CHECK(plat_worker_submit(w, job, &wk) == 0); /* a second, not waited for */
        }
        if (i % 5 == 0)
            plat_sleep_ms(1); /* the helper spinning or blocked when released */
        plat_worker_release(w);
        int want = i % 4 == 0 ? 0 : i % 4 == 2 ? 2 : 1;
        CHECK_MSG(atomic_load(&wk.runs) == want && (!want || vals_ok(&wk)),
                  "release: a job ran %d times, not %d", atomic_load(&wk.runs), want);
    }
    plat_worker_release(NULL);
    plat_sleep_ms(20); /* the released threads end (and free) before exit */
}

/* The spin is bounded: a helper without jobs spins spin_s, then blocks,
 * so over 200 ms of the owner's sleep it uses about spin_s of processor
 * (asserted: under a quarter of the 200 ms; an unbounded spin uses all). */
static void test_bounded_spin(void)
{
    plat_worker *w = plat_worker_start(0.005);
    CHECK(w != NULL);
    double c0 = plat_cpu_seconds();
    plat_sleep_ms(200);
    double used = plat_cpu_seconds() - c0;
    CHECK_MSG(used < 0.05, "an idle helper used %.1f ms of processor in 200 ms", used * 1e3);
    /* after a job too: it spins again, then blocks */
    work wk;
    work_init(&wk, 3);
    CHECK(plat_worker_submit(w, job, &wk) == 0);
    CHECK(plat_worker_wait(w) >= 0);
    c0 = plat_cpu_seconds();
    plat_sleep_ms(200);
    used = plat_cpu_seconds() - c0;
    CHECK_MSG(used < 0.05, "a helper after its job used %.1f ms of processor in 200 ms",
              used * 1e3);
    plat_worker_stop(w);
}

int main(void)
{
    unsigned o1, h1, o2, h2;
    test_many(0.004, 20000, &o1, &h1); /* spinning: the helper takes many */
    test_many(0.0, 2000, &o2, &h2);    /* blocking at once: the owner mostly */
    printf("test_worker: spinning helper: owner ran %u, helper %u; blocking helper: "
           "owner %u, helper %u\n", o1, h1, o2, h2);
    /* the owner's claim path: a blocked helper is woken far later than the
     * owner's compare-and-swap right after submit */
    CHECK_MSG(o1 + o2 > 0, "the owner never ran a job the helper had not taken");
    test_helper_path();
    test_stop();
    test_first_release();
    test_bounded_spin();
    return test_finish();
}
