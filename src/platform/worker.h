/*
 * worker.h — one helper thread, started ahead of its jobs and kept awake
 * between them, that runs the jobs one owner thread hands it; a job the
 * helper has not taken yet when its result is needed is run by the owner
 * itself.
 *
 * Why: on a small virtual machine a thread just created, or woken from a
 * blocking wait, may start running a millisecond or more later (measured
 * here: 0.7-1.8 ms, up to 4.3 ms; bench/bench_threads.c). Jobs of half a
 * millisecond handed to such a thread never run beside the caller's own
 * work. A worker started before the program reads its input has its
 * start-up hidden behind that reading; between jobs it spins (with the
 * processor's pause hint) for at most `spin_s` seconds, so a job posted
 * meanwhile is taken within microseconds, and only then falls back to a
 * blocking wait: no unbounded spin, no busy processor once the jobs end.
 *
 * Exactly one thread runs each job: the worker and the owner's
 * plat_worker_wait() claim a posted job with one atomic compare-and-swap,
 * and the loser of the race does not run it. A job must therefore give
 * the same result whichever thread runs it (allocate nothing it could not
 * also allocate on the owner's thread; touch no state of the owner's that
 * the owner uses before plat_worker_wait()).
 *
 *   plat_worker *w = plat_worker_start(0.004); // NULL: no thread, still usable
 *   int posted = plat_worker_submit(w, fn, arg) == 0;
 *   ... the owner's own work ...
 *   if (posted) plat_worker_wait(w);    // fn(arg) has run
 *   else fn(arg);
 *   plat_worker_stop(w);
 *
 * One job at a time; one owner thread (the one that submits, waits and
 * stops). The worker allocates nothing after plat_worker_start().
 */
#ifndef OFM_PLATFORM_WORKER_H
#define OFM_PLATFORM_WORKER_H

typedef struct plat_worker plat_worker;

/* Start the helper thread; between jobs it spins at most spin_s seconds
 * (0: blocks at once; at most 1 s) before it blocks. NULL when the thread
 * or its memory cannot be had: every call below takes NULL (submit then
 * refuses, and the owner runs its jobs itself). */
plat_worker *plat_worker_start(double spin_s);

/* The same, the thread first running first(arg) (may be NULL): work of
 * its own before any job, such as faulting in memory the owner will use
 * (plat_heap_prefault). A job posted meanwhile waits for it or is run by
 * the owner (plat_worker_wait), as ever. */
plat_worker *plat_worker_start_first(double spin_s, void (*first)(void *), void *arg);

/* Post fn(arg) for the helper. 0: posted (plat_worker_wait() must follow
 * before arg's results are read, before another submit and before stop);
 * -1: not posted (w NULL, or a job already posted and not waited for):
 * nothing will run fn unless the owner does. */
int plat_worker_submit(plat_worker *w, void (*fn)(void *), void *arg);

/* Return once the posted job has run: by the helper (it spins a bounded
 * time for the end, then blocks), or here on the owner's thread when the
 * helper had not claimed it yet. 1 when it ran here, 0 when the helper
 * ran it, -1 when nothing was posted. */
int plat_worker_wait(plat_worker *w);

/* 1 when the helper has taken the posted job (it runs, or has run, it
 * to its end: the owner may then wait on work the job does for it), 0 when
 * it has not yet (or nothing is posted). Only the owner calls it. */
int plat_worker_taken(const plat_worker *w);

/* Tell the helper that no job comes soon: it stops spinning and blocks
 * until the next submit (or stop), so it costs no processor time while
 * the owner does a long stretch of work of its own. */
void plat_worker_rest(plat_worker *w);

/* Jobs the helper itself ran since start (for tests and benchmarks). */
unsigned long plat_worker_jobs_run(const plat_worker *w);

/* End the helper (a job posted and not waited for is waited for first),
 * join its thread and free w. NULL does nothing. */
void plat_worker_stop(plat_worker *w);

/* The same without waiting for the thread to end (0.1-0.2 ms on the
 * machines measured: its wake-up and exit on another processor): it frees
 * w itself as it ends. For an owner about to exit; w must not be used
 * after. NULL does nothing. */
void plat_worker_release(plat_worker *w);

#endif
