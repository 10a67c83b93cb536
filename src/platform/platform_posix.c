/* platform_posix.c — platform.h on POSIX (Linux, macOS, BSD). */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE 1 /* O_NOFOLLOW, O_CLOEXEC in older glibc */
#if defined(__linux__)
#define _GNU_SOURCE 1 /* sched_getcpu, CPU_SET, pthread_attr_setaffinity_np */
#endif
#include "platform/platform.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <sched.h> /* sched_yield */
#include <signal.h>
#include <spawn.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>
#include <sys/mman.h>
#include <sys/resource.h>
#if defined(__linux__)
#include <sys/syscall.h> /* SYS_fallocate */
#endif
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h> /* mallopt */
#endif

extern char **environ; /* posix_spawn's environment: ours */

#ifndef O_CLOEXEC
#define O_CLOEXEC 0
#endif
#ifndef O_NOFOLLOW
#define O_NOFOLLOW 0
#endif

/* ---- files ---------------------------------------------------------------- */

FILE *plat_fopen(const char *path, const char *mode)
{
    return fopen(path, mode);
}

static void fill_stat(const struct stat *s, plat_stat *st)
{
    st->kind = S_ISREG(s->st_mode) ? PLAT_REGULAR
               : S_ISDIR(s->st_mode) ? PLAT_DIR
                                     : PLAT_OTHER;
    st->size = s->st_size > 0 ? (uint64_t)s->st_size : 0;
#if defined(__APPLE__)
    st->mtime_ns = (int64_t)s->st_mtimespec.tv_sec * 1000000000 + s->st_mtimespec.tv_nsec;
#else
    st->mtime_ns = (int64_t)s->st_mtim.tv_sec * 1000000000 + s->st_mtim.tv_nsec;
#endif
    st->dev = (uint64_t)s->st_dev;
    st->ino = (uint64_t)s->st_ino;
}

int plat_stat_path(const char *path, plat_stat *st)
{
    struct stat s;
    memset(st, 0, sizeof *st);
    if (stat(path, &s) != 0) {
        if (errno == ENOENT || errno == ENOTDIR) {
            st->kind = PLAT_MISSING;
            return 0;
        }
        return -1;
    }
    fill_stat(&s, st);
    return 0;
}

int plat_stat_file(FILE *f, plat_stat *st)
{
    struct stat s;
    memset(st, 0, sizeof *st);
    if (fstat(fileno(f), &s) != 0)
        return -1;
    fill_stat(&s, st);
    return 0;
}

int plat_same_file(const char *a, const char *b)
{
    plat_stat sa, sb;
    if (plat_stat_path(a, &sa) != 0 || plat_stat_path(b, &sb) != 0 ||
        sa.kind == PLAT_MISSING || sb.kind == PLAT_MISSING)
        return -1;
    return sa.dev == sb.dev && sa.ino == sb.ino;
}

int plat_dir_writable(const char *dir)
{
    struct stat s;
    return stat(dir, &s) == 0 && S_ISDIR(s.st_mode) && access(dir, W_OK | X_OK) == 0;
}

int plat_remove(const char *path)
{
    return unlink(path);
}

int plat_rmdir(const char *path)
{
    return rmdir(path);
}

int plat_mkdir(const char *path)
{
    return mkdir(path, 0777);
}

int plat_path_is_sep(char c)
{
    return c == '/';
}

size_t plat_path_root(const char *path)
{
    return path[0] == '/' ? 1 : 0;
}

int plat_mkdtemp(char *templ)
{
    return mkdtemp(templ) ? 0 : -1;
}

int plat_realpath(const char *path, char *out, size_t size)
{
    char *r = realpath(path, NULL);
    if (!r)
        return -1;
    size_t n = strlen(r);
    if (n >= size) {
        free(r);
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(out, r, n + 1);
    free(r);
    return 0;
}

struct plat_dir {
    DIR *d;
};

plat_dir *plat_dir_open(const char *path)
{
    DIR *d = opendir(path);
    if (!d)
        return NULL;
    plat_dir *p = malloc(sizeof *p);
    if (!p) {
        closedir(d);
        errno = ENOMEM;
        return NULL;
    }
    p->d = d;
    return p;
}

const char *plat_dir_next(plat_dir *p)
{
    struct dirent *e;
    while ((e = readdir(p->d)) != NULL)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0)
            return e->d_name;
    return NULL;
}

void plat_dir_close(plat_dir *p)
{
    if (p) {
        closedir(p->d);
        free(p);
    }
}

/* ---- randomness for temporary names ---------------------------------------- */

/* splitmix64's finaliser: a bijection that spreads every input bit */
static uint64_t mix64(uint64_t v)
{
    v ^= v >> 30;
    v *= 0xbf58476d1ce4e5b9u;
    v ^= v >> 27;
    v *= 0x94d049bb133111ebu;
    return v ^ (v >> 31);
}

/* A name part for a temporary file: a key read from /dev/urandom once per
 * process (where there is none, a chroot: clock and pid), mixed with the
 * pid and a counter, so that each name costs no system call. The name is
 * created exclusively (O_EXCL, O_NOFOLLOW), so a guessed or repeated one
 * only costs another try. */
static uint64_t random64(void)
{
    static atomic_uint_fast64_t key;
    static atomic_int keyed;
    static atomic_uint_fast64_t counter;
    if (!atomic_load(&keyed)) {
        uint64_t v = 0;
        int fd = open("/dev/urandom", O_RDONLY | O_CLOEXEC);
        ssize_t n = -1;
        if (fd >= 0) {
            n = read(fd, &v, sizeof v);
            close(fd);
        }
        if (n != (ssize_t)sizeof v) {
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            v = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 30);
        }
        atomic_store(&key, v); /* two threads at once: either key will do */
        atomic_store(&keyed, 1);
    }
    uint64_t c = (uint64_t)atomic_fetch_add(&counter, 1);
    return mix64(atomic_load(&key) ^ ((uint64_t)getpid() << 40) ^ mix64(c + 0x9E3779B97F4A7C15u));
}

/* ---- registry of live temporary files (removed on a signal) -------------- */

#define NSLOTS 1024
static _Atomic(char *) slots[NSLOTS];
/* Threads add and remove under reg_lock, so that one never reads a name
 * another is freeing (reg_remove compares the names); the signal handler
 * takes no lock: it only takes pointers out (and never frees them). */
static pthread_mutex_t reg_lock = PTHREAD_MUTEX_INITIALIZER;

static void reg_add(const char *name)
{
    char *copy = strdup(name);
    if (!copy)
        return; /* not registered: only a signal would leave it behind */
    pthread_mutex_lock(&reg_lock);
    for (size_t i = 0; i < NSLOTS && copy; i++) {
        char *expect = NULL;
        if (atomic_compare_exchange_strong(&slots[i], &expect, copy))
            copy = NULL;
    }
    pthread_mutex_unlock(&reg_lock);
    free(copy); /* every slot taken */
}

static void reg_remove(const char *name)
{
    pthread_mutex_lock(&reg_lock);
    for (size_t i = 0; i < NSLOTS; i++) {
        char *p = atomic_load(&slots[i]);
        if (p && strcmp(p, name) == 0) {
            /* whoever takes the pointer owns it: the handler may have */
            char *mine = atomic_exchange(&slots[i], NULL);
            free(mine);
            break;
        }
    }
    pthread_mutex_unlock(&reg_lock);
}

static void on_signal(int sig)
{
    for (size_t i = 0; i < NSLOTS; i++) {
        char *p = atomic_exchange(&slots[i], NULL);
        if (p)
            unlink(p); /* async-signal-safe; p is leaked, we are ending */
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

int plat_signals_install(void)
{
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        struct sigaction sa, old;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        for (size_t k = 0; k < sizeof sigs / sizeof sigs[0]; k++)
            sigaddset(&sa.sa_mask, sigs[k]);
        sa.sa_flags = SA_RESETHAND;
        if (sigaction(sigs[i], NULL, &old) != 0)
            return -1;
        if (old.sa_handler == SIG_IGN) /* e.g. nohup: keep ignoring */
            continue;
        if (sigaction(sigs[i], &sa, NULL) != 0)
            return -1;
    }
    return 0;
}

/* ---- temporary file + atomic replace ------------------------------------- */

FILE *plat_temp_create(const char *target, char *tmp, size_t tmpsize)
{
    for (int attempt = 0; attempt < 64; attempt++) {
        int n = snprintf(tmp, tmpsize, "%s.tmp-%016llx", target,
                         (unsigned long long)random64());
        if (n < 0 || (size_t)n >= tmpsize) {
            errno = ENAMETOOLONG;
            return NULL;
        }
        /* O_EXCL: never an existing file, never through a symlink */
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0) {
            if (errno == EEXIST)
                continue;
            return NULL;
        }
        reg_add(tmp);
        FILE *f = fdopen(fd, "wb");
        if (!f) {
            int e = errno;
            close(fd);
            plat_temp_discard(tmp);
            errno = e;
            return NULL;
        }
        return f;
    }
    errno = EEXIST;
    return NULL;
}

int plat_file_reserve(FILE *f, unsigned long long bytes)
{
#if defined(__linux__) && defined(SYS_fallocate)
    /* the system call, not posix_fallocate(), which glibc emulates by
     * writing every block where the file system has no fallocate */
    if (!f || bytes == 0 || bytes > (unsigned long long)INT64_MAX)
        return -1;
    return syscall(SYS_fallocate, fileno(f), 0, (off_t)0, (off_t)bytes) == 0 ? 0 : -1;
#else
    (void)f;
    (void)bytes;
    return -1;
#endif
}

int plat_copy_rest(FILE *from, FILE *to)
{
#if defined(__linux__) && defined(SYS_copy_file_range)
    if (!from || !to || fflush(to) != 0)
        return -1;
    int in = fileno(from), out = fileno(to);
    /* the stream's own position, where its buffer left off */
    off_t at = ftello(from);
    if (at < 0 || lseek(in, at, SEEK_SET) != at)
        return -1;
    int copied = 0;
    for (;;) {
        long n = syscall(SYS_copy_file_range, in, (void *)0, out, (void *)0,
                         (size_t)1 << 30, 0u);
        if (n > 0) {
            copied = 1;
            continue;
        }
        if (n == 0)
            break;
        if (errno == EINTR)
            continue;
        /* not on this kernel or file system: the caller's loop, unless
         * some data went already */
        if (!copied && (errno == ENOSYS || errno == EXDEV || errno == EINVAL ||
                        errno == EOPNOTSUPP || errno == EBADF))
            return lseek(in, at, SEEK_SET) == at ? 1 : -1;
        return -1;
    }
    /* the stream's position follows the descriptor's */
    return fseeko(from, 0, SEEK_END) == 0 ? 0 : -1;
#else
    (void)from;
    (void)to;
    return 1;
#endif
}

/* ---- the reaper: replaced files let go on a thread of its own ---------- */

/* Process-wide, as the temporary-file list (platform.h says why): a
 * queue of open files that plat_temp_commit() replaced, closed by
 * REAPERS threads. On when started (before a batch's worker threads
 * exist), off when stopped (after they are joined), so `on` changes only
 * while no other thread commits; the queue itself is under the mutex.
 *
 * The last close of a replaced file frees its blocks, and on ext4
 * mounted with `discard` it waits there for the device's discard, one
 * old file after another: that wait is what the threads take off the
 * committing thread. They are woken when REAPER_WAKE files are queued,
 * or when the queued files hold REAPER_WAKE_BYTES (their disk space comes
 * back only when they are closed), and then close all there are; two of
 * them overlap their discards: `ofm batch` replacing 500 outputs, paired
 * runs, one thread 1,500 trials/s, two 1,522; two woken for every file
 * 1,480, at 16 files 1,512. A reaper at a lower priority (nice 10:
 * 1,402 against 1,500) or SCHED_BATCH (1,292) falls behind, and the
 * committing threads wait (docs/performance.md, "Large writes, and
 * replacing outputs").
 * Whatever is queued is closed at plat_reaper_stop(). */
#define REAPER_MAX 64
#define REAPERS 2
#define REAPER_WAKE 16
#define REAPER_WAKE_BYTES ((long long)64 << 20)
static struct {
    pthread_mutex_t m;
    pthread_cond_t c;
    int fds[REAPER_MAX];
    long long bytes[REAPER_MAX], held; /* each file's size, their sum */
    size_t n;
    int on, stop, nt;
    pthread_t t[REAPERS];
} reaper = {.m = PTHREAD_MUTEX_INITIALIZER, .c = PTHREAD_COND_INITIALIZER};

static void *reaper_main(void *unused)
{
    (void)unused;
    pthread_mutex_lock(&reaper.m);
    for (;;) {
        while (reaper.n == 0 && !reaper.stop)
            pthread_cond_wait(&reaper.c, &reaper.m);
        if (reaper.n == 0)
            break; /* stopped, and nothing left */
        int fd = reaper.fds[--reaper.n];
        reaper.held -= reaper.bytes[reaper.n];
        pthread_mutex_unlock(&reaper.m);
        close(fd); /* the last reference: the old file's blocks are freed here */
        pthread_mutex_lock(&reaper.m);
    }
    pthread_mutex_unlock(&reaper.m);
    return NULL;
}

int plat_reaper_start(void)
{
#if defined(__linux__)
    if (reaper.on)
        return 1;
    /* the thread takes no signal: they go where they went before */
    sigset_t all, saved;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &saved);
    reaper.stop = 0;
    reaper.n = 0;
    reaper.held = 0;
    reaper.nt = 0;
    while (reaper.nt < REAPERS &&
           pthread_create(&reaper.t[reaper.nt], NULL, reaper_main, NULL) == 0)
        reaper.nt++;
    pthread_sigmask(SIG_SETMASK, &saved, NULL);
    reaper.on = reaper.nt > 0;
    return reaper.on;
#else
    return 0; /* the discard wait it avoids is ext4's */
#endif
}

void plat_reaper_stop(void)
{
    if (!reaper.on)
        return;
    pthread_mutex_lock(&reaper.m);
    reaper.stop = 1;
    pthread_cond_broadcast(&reaper.c);
    pthread_mutex_unlock(&reaper.m);
    for (int i = 0; i < reaper.nt; i++)
        pthread_join(reaper.t[i], NULL);
    reaper.on = 0;
}

/* The file at target, open (read-only, not followed, a regular file), for
 * the reaper to close after the rename, and its size; -1 when there is
 * none or no reaper. */
static int reaper_hold(const char *target, long long *size)
{
    *size = 0;
    if (!reaper.on)
        return -1;
    int fd = open(target, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_NOFOLLOW | O_CLOEXEC);
    struct stat st;
    if (fd >= 0 && (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))) {
        close(fd);
        fd = -1;
    }
    if (fd >= 0)
        *size = (long long)st.st_size;
    return fd;
}

static void reaper_give(int fd, long long size)
{
    if (fd < 0)
        return;
    pthread_mutex_lock(&reaper.m);
    int queued = reaper.n < REAPER_MAX;
    if (queued) {
        reaper.bytes[reaper.n] = size;
        reaper.fds[reaper.n++] = fd;
        reaper.held += size;
        if (reaper.n >= REAPER_WAKE || reaper.held >= REAPER_WAKE_BYTES)
            pthread_cond_broadcast(&reaper.c);
    }
    pthread_mutex_unlock(&reaper.m);
    if (!queued)
        close(fd); /* the queue is full: this thread waits, as without it */
}

int plat_temp_commit(const char *tmp, const char *target)
{
    long long old_size;
    int old = reaper_hold(target, &old_size);
    sigset_t set, saved;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, &saved);
    int rc = rename(tmp, target);
    int e = errno;
    if (rc == 0)
        reg_remove(tmp);
    pthread_sigmask(SIG_SETMASK, &saved, NULL);
    reaper_give(old, old_size);
    errno = e;
    return rc;
}

void plat_temp_discard(const char *tmp)
{
    unlink(tmp);
    reg_remove(tmp);
}

int plat_replace(const char *from, const char *to)
{
    return rename(from, to);
}

/* ---- threads -------------------------------------------------------------- */

struct plat_thread {
    pthread_t t;
    void (*fn)(void *);
    void *arg;
    /* 0 running, 1 fn returned, 2 detached: of thread_main's end and
     * plat_thread_detach, the later one frees the struct */
    atomic_int fin;
#if defined(__linux__) && defined(CPU_SETSIZE)
    int placed;       /* started on `away`: widen to `allowed` first */
    cpu_set_t allowed; /* the processors the process may use */
#endif
};

struct plat_mutex {
    pthread_mutex_t m;
};

static void *thread_main(void *p)
{
    plat_thread *t = p;
#if defined(__linux__) && defined(CPU_SETSIZE)
    if (t->placed) /* running now: free to go anywhere the process may */
        pthread_setaffinity_np(pthread_self(), sizeof t->allowed, &t->allowed);
#endif
    t->fn(t->arg);
    if (atomic_exchange(&t->fin, 1) == 2)
        free(t); /* detached: nobody joins */
    return NULL;
}

/* A new thread is queued on its creator's processor (Linux wakes it
 * there), where it waits until the creator is preempted, even with
 * another processor idle: on a 2-processor virtual machine 0.7-3 ms
 * (perf sched timehist), longer than the jobs handed to it. So it is
 * started on the processors other than the creator's, when the process
 * may use another, and widened back to all of them once it runs. 0 when
 * *a says where; -1 to start it with no placement. */
static int place_away(plat_thread *t, pthread_attr_t *a)
{
#if defined(__linux__) && defined(CPU_SETSIZE)
    t->placed = 0;
    int here = sched_getcpu();
    if (here < 0 || here >= CPU_SETSIZE ||
        sched_getaffinity(0, sizeof t->allowed, &t->allowed) != 0)
        return -1;
    cpu_set_t away = t->allowed;
    CPU_CLR(here, &away);
    if (CPU_COUNT(&away) == 0 || pthread_attr_init(a) != 0)
        return -1;
    if (pthread_attr_setaffinity_np(a, sizeof away, &away) != 0) {
        pthread_attr_destroy(a);
        return -1;
    }
    t->placed = 1;
    return 0;
#else
    (void)t;
    (void)a;
    return -1;
#endif
}

int plat_thread_start(plat_thread **out, void (*fn)(void *), void *arg)
{
    plat_thread *t = malloc(sizeof *t);
    *out = NULL;
    if (!t) {
        errno = ENOMEM;
        return -1;
    }
    t->fn = fn;
    t->arg = arg;
    atomic_init(&t->fin, 0);
    pthread_attr_t a;
    int placed = place_away(t, &a) == 0;
    int e = pthread_create(&t->t, placed ? &a : NULL, thread_main, t);
    if (placed)
        pthread_attr_destroy(&a);
    if (e != 0 && placed) { /* not allowed there after all: anywhere */
#if defined(__linux__) && defined(CPU_SETSIZE)
        t->placed = 0;
#endif
        e = pthread_create(&t->t, NULL, thread_main, t);
    }
    if (e != 0) {
        free(t);
        errno = e;
        return -1;
    }
    *out = t;
    return 0;
}

void plat_thread_join(plat_thread *t)
{
    if (t) {
        pthread_join(t->t, NULL);
        free(t);
    }
}

void plat_thread_detach(plat_thread *t)
{
    if (!t)
        return;
    pthread_detach(t->t);
    if (atomic_exchange(&t->fin, 2) == 1)
        free(t); /* fn has returned already */
}

plat_mutex *plat_mutex_new(void)
{
    plat_mutex *m = malloc(sizeof *m);
    if (m && pthread_mutex_init(&m->m, NULL) != 0) {
        free(m);
        return NULL;
    }
    return m;
}

void plat_mutex_lock(plat_mutex *m)
{
    pthread_mutex_lock(&m->m);
}

void plat_mutex_unlock(plat_mutex *m)
{
    pthread_mutex_unlock(&m->m);
}

void plat_mutex_free(plat_mutex *m)
{
    if (m) {
        pthread_mutex_destroy(&m->m);
        free(m);
    }
}

struct plat_cond {
    pthread_cond_t c;
};

plat_cond *plat_cond_new(void)
{
    plat_cond *c = malloc(sizeof *c);
    if (c && pthread_cond_init(&c->c, NULL) != 0) {
        free(c);
        return NULL;
    }
    return c;
}

void plat_cond_wait(plat_cond *c, plat_mutex *m)
{
    pthread_cond_wait(&c->c, &m->m);
}

void plat_cond_signal(plat_cond *c)
{
    pthread_cond_signal(&c->c);
}

void plat_cond_free(plat_cond *c)
{
    if (c) {
        pthread_cond_destroy(&c->c);
        free(c);
    }
}

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h> /* _mm_pause */
void plat_cpu_relax(void)
{
    _mm_pause();
}
#elif defined(__aarch64__) || defined(__arm__)
void plat_cpu_relax(void)
{
    __asm__ __volatile__("yield" ::: "memory");
}
#else
void plat_cpu_relax(void)
{
}
#endif

void plat_thread_yield(void)
{
    sched_yield();
}

/* ---- programs ------------------------------------------------------------- */

int plat_find_program(const char *prog, char *out, size_t size)
{
    if (strchr(prog, '/')) {
        if ((size_t)snprintf(out, size, "%s", prog) < size && access(out, X_OK) == 0)
            return 1;
        return 0;
    }
    const char *path = getenv("PATH");
    if (!path)
        return 0;
    while (*path) {
        const char *end = strchr(path, ':');
        size_t n = end ? (size_t)(end - path) : strlen(path);
        if (n > 0 && (size_t)snprintf(out, size, "%.*s/%s", (int)n, path, prog) < size &&
            access(out, X_OK) == 0)
            return 1;
        path += n;
        if (*path == ':')
            path++;
    }
    return 0;
}

int plat_run(const char *path, const char *const *argv, const char *out, int *status)
{
    return plat_run_redirect(path, argv, out, NULL, status);
}

/* One way to start a child: posix_spawn, which reports a program that
 * cannot be run (or an output that cannot be opened) as an error, so that
 * is -1, never status 127. */
int plat_run_usage(const char *path, const char *const *argv, const char *out,
                   const char *err, int *status, plat_usage *use)
{
    posix_spawn_file_actions_t fa;
    if (posix_spawn_file_actions_init(&fa) != 0)
        return -1;
    int ok = 1;
    if (out)
        ok &= posix_spawn_file_actions_addopen(&fa, 1, out, O_WRONLY | O_CREAT | O_TRUNC,
                                               0666) == 0;
    if (err && out && strcmp(err, out) == 0)
        ok &= posix_spawn_file_actions_adddup2(&fa, 1, 2) == 0;
    else if (err)
        ok &= posix_spawn_file_actions_addopen(&fa, 2, err, O_WRONLY | O_CREAT | O_TRUNC,
                                               0666) == 0;
    pid_t pid = -1;
    fflush(NULL);
    double t0 = plat_now();
    int rc = ok ? posix_spawn(&pid, path, &fa, NULL, (char *const *)argv, environ) : EINVAL;
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
        errno = rc;
        return -1;
    }
    int st = 0;
    struct rusage ru;
    while (wait4(pid, &st, 0, &ru) < 0) {
        if (errno != EINTR)
            return -1;
    }
    if (use) {
        use->wall_s = plat_now() - t0;
        use->cpu_s = (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
#if defined(__APPLE__)
        use->peak_kb = (long)(ru.ru_maxrss / 1024); /* bytes there */
#else
        use->peak_kb = (long)ru.ru_maxrss;
#endif
    }
    *status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return 0;
}

int plat_run_redirect(const char *path, const char *const *argv, const char *out,
                      const char *err, int *status)
{
    return plat_run_usage(path, argv, out, err, status, NULL);
}

const char *plat_null_device(void)
{
    return "/dev/null";
}

void plat_sync(void)
{
    sync();
}

/* ---- misc ----------------------------------------------------------------- */

double plat_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

void plat_sleep_ms(unsigned ms)
{
    struct timespec ts = {(time_t)(ms / 1000), (long)(ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

double plat_cpu_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

long plat_peak_rss_kb(void)
{
    struct rusage u;
    if (getrusage(RUSAGE_SELF, &u) != 0)
        return 0;
#if defined(__APPLE__)
    return u.ru_maxrss / 1024; /* bytes there */
#else
    return u.ru_maxrss;
#endif
}

int plat_ncpu(void)
{
#if defined(__linux__) && defined(CPU_SETSIZE)
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0)
        return CPU_COUNT(&set);
#endif
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 4096 ? 4096 : (int)n;
}

int plat_isatty(FILE *f)
{
    return isatty(fileno(f));
}

#if defined(__GLIBC__) && defined(__linux__) && defined(MADV_HUGEPAGE)
/* Back the heap from the next 2 MiB boundary on with transparent huge
 * pages where the system allows them (madvise mode): one fault and one
 * 2 MiB clear instead of 512 faults of 4 KiB, each of which costs 1.5 us
 * on one virtual machine and 8-9 us on another (Default's pair: 1,037
 * faults -> about 50). A block that stays allocated and untouched (address
 * space only) fills the heap up to the boundary, so the run's allocations
 * start on it; one allocation of HEAP_THP_SPAN, freed at once, grows the
 * heap past it. The span covers the arrays of a 100,000-frame trial (an 8
 * MiB one left a 10,000-frame trial 6,000 faults of 4 KiB beyond it: 11.7
 * -> 6.4 us a frame with 256 MiB); plat_heap_keep() keeps every block in
 * the heap (no mmap, no trim below 512 MiB), so all of it is advised.
 * Pages never touched cost nothing but address space; RSS counts the
 * touched ones in 2 MiB steps. */
#define HEAP_THP_PAGE ((uintptr_t)2 << 20)
#define HEAP_THP_SPAN ((size_t)256 << 20)
/* The advised span [start, end), for plat_heap_prefault: written once by
 * heap_thp() (the command line's first call, before any thread starts),
 * only read after. */
static struct {
    uintptr_t start, end;
} heap_span;

static void heap_thp(void)
{
    /* volatile: an allocation whose pointer is never used may be dropped
     * by the compiler */
    void *volatile here = malloc(64);
    if (!here)
        return;
    uintptr_t after = (uintptr_t)here + 80; /* the next chunk's data */
    uintptr_t start = (after + HEAP_THP_PAGE - 1) & ~(HEAP_THP_PAGE - 1);
    if (start - after > 4096) {
        void *volatile hold = malloc((size_t)(start - after) - 16);
        (void)hold; /* kept for the whole run */
    }
    void *volatile grow = malloc(HEAP_THP_SPAN);
    free(grow);
    free(here);
    uintptr_t top = (uintptr_t)sbrk(0);
    if (top == (uintptr_t)-1)
        return;
    uintptr_t end = top & ~(HEAP_THP_PAGE - 1);
    if (end > start && madvise((void *)start, (size_t)(end - start), MADV_HUGEPAGE) == 0) {
        heap_span.start = start;
        heap_span.end = end;
    }
}
#endif

int plat_heap_prefault(size_t bytes)
{
#if defined(__GLIBC__) && defined(__linux__) && defined(MADV_HUGEPAGE) && \
    defined(MADV_POPULATE_WRITE)
    uintptr_t start = heap_span.start, end = heap_span.end;
    if (start == 0 || end <= start)
        return -1;
    size_t n = bytes < (size_t)(end - start) ? bytes : (size_t)(end - start);
    n &= ~(size_t)(HEAP_THP_PAGE - 1);
    return n && madvise((void *)start, n, MADV_POPULATE_WRITE) == 0 ? 0 : -1;
#else
    (void)bytes;
    return -1;
#endif
}

int plat_heap_keep(void)
{
#if defined(__GLIBC__)
    int ok = mallopt(M_MMAP_MAX, 0) == 1 && /* no threshold then matters */
             mallopt(M_TRIM_THRESHOLD, 512 << 20) == 1 &&
             mallopt(M_TOP_PAD, 1 << 20) == 1;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (ok)
        heap_thp();
#endif
    return ok;
#else
    return 0;
#endif
}

void plat_stdio_binary(void)
{
}

char **plat_utf8_argv(int argc, char **argv)
{
    (void)argc;
    return argv;
}
