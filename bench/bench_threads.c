/*
 * bench_threads.c — what a helper thread buys on this machine for work of
 * the size `ofm process` hands one (Plug-in Gait's static calibration and
 * dynamic block beside the OFM's: about 0.5-1.5 ms each).
 *
 *   bench_threads [RUNS [MS]]     (defaults 20 runs, bursts of 2 ms)
 *
 * Prints, over RUNS rounds (each after a 20 ms pause, so the machine's
 * other processors have gone idle as between two trials):
 *  - how long a new thread takes to start running (plat_thread_start to its
 *    first instruction), the calling thread busy meanwhile;
 *  - two bursts of MS ms of arithmetic one after the other, and the same
 *    two bursts on two threads (the calling thread and a new one).
 * On a machine whose idle processors wake at once the second is about
 * half the first; where a sleeping processor waits for a timer tick, a
 * short burst's helper starts too late to help. Medians and the range.
 */
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>

enum { MAXRUNS = 200 };

typedef struct burst {
    long n;           /* loop iterations */
    double started;   /* plat_now() at its first instruction */
    volatile double sink;
} burst;

static void spin(void *arg)
{
    burst *b = arg;
    b->started = plat_now();
    double x = 0.0;
    for (long i = 0; i < b->n; i++)
        x += (double)i * 1e-9;
    b->sink = x;
}

static void pause_ms(double ms)
{
    /* idle, not busy: the processors are to sleep as between trials */
    plat_sleep_ms((unsigned)ms);
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void show(const char *what, double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    printf("%-44s median %7.3f ms  min %7.3f  max %7.3f\n", what, v[n / 2], v[0], v[n - 1]);
}

int main(int argc, char **argv)
{
    int runs = argc > 1 ? atoi(argv[1]) : 20;
    double ms = argc > 2 ? atof(argv[2]) : 2.0;
    if (runs < 1 || runs > MAXRUNS || !(ms > 0.0 && ms < 1000.0)) {
        fprintf(stderr, "usage: bench_threads [RUNS (1-%d) [MS (0-1000)]]\n", MAXRUNS);
        return 2;
    }
    /* iterations for one burst of ms */
    burst cal = {1000000, 0.0, 0.0};
    double t0 = plat_now();
    spin(&cal);
    double per = (plat_now() - t0) / (double)cal.n;
    long n = (long)(ms * 1e-3 / per);
    double start[MAXRUNS], serial[MAXRUNS], twin[MAXRUNS];
    for (int r = 0; r < runs; r++) {
        burst a = {n, 0.0, 0.0}, b = {n, 0.0, 0.0};
        pause_ms(20.0);
        double s0 = plat_now();
        spin(&a);
        spin(&b);
        serial[r] = (plat_now() - s0) * 1e3;
        pause_ms(20.0);
        plat_thread *t = NULL;
        double p0 = plat_now();
        if (plat_thread_start(&t, spin, &b) != 0) {
            fprintf(stderr, "bench_threads: no thread could be started\n");
            return 1;
        }
        spin(&a);
        plat_thread_join(t);
        twin[r] = (plat_now() - p0) * 1e3;
        start[r] = (b.started - p0) * 1e3;
    }
    printf("%d rounds, bursts of %.2f ms, after 20 ms idle each:\n", runs, ms);
    show("a new thread starts running after", start, runs);
    show("two bursts, one after the other", serial, runs);
    show("two bursts, on two threads", twin, runs);
    return 0;
}
