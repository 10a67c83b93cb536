/*
 * platform.h — the one place openofm reaches the operating system.
 *
 * Everything outside src/platform/ uses ISO C plus these functions; no other
 * file includes an OS header (unistd.h, sys/stat.h, dirent.h, pthread.h,
 * signal.h, windows.h ...). CMake compiles platform_posix.c or
 * platform_win.c for the target (the only place the OS is chosen), and
 * glob.c and paths.c (portable ISO C) for both.
 *
 * Owns:
 *   - files by UTF-8 path (on Windows through the wide-character API):
 *     open, kind/size/identity, remove, mkdir, folder listing, canonical path;
 *   - exclusive temporary files beside a target and their atomic replace;
 *   - the list of live temporary files and the handlers that remove them on
 *     SIGINT/SIGTERM/SIGHUP (Windows: Ctrl-C, Ctrl-Break, console close).
 *     This list is process-wide state: a signal handler cannot be handed
 *     a context. The other is the reaper (plat_reaper_start), which every
 *     plat_temp_commit() of the process must see without a context passed
 *     through the writers;
 *   - threads and mutexes;
 *   - glob matching (own matcher, identical on every OS);
 *   - finding and running a program and waiting for it;
 *   - a monotonic clock, "is this stream a terminal", UTF-8 argv;
 *   - the C library's heap policy for a short run (plat_heap_keep).
 *
 * Errors: functions returning int give 0 on success and -1 with errno set
 * (Windows errors are mapped to the nearest errno), unless stated.
 * Paths are UTF-8 and use '/' (Windows also accepts '\\').
 */
#ifndef OFM_PLATFORM_H
#define OFM_PLATFORM_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* ---- files ---------------------------------------------------------------- */

/* fopen() by UTF-8 path ("rb", "wb", ...); NULL with errno on failure. */
FILE *plat_fopen(const char *path, const char *mode);

typedef enum plat_kind {
    PLAT_MISSING = 0, /* nothing at that path */
    PLAT_REGULAR,     /* a regular file */
    PLAT_DIR,         /* a folder */
    PLAT_OTHER        /* FIFO, device node, socket, console ... */
} plat_kind;

typedef struct plat_stat {
    plat_kind kind;
    uint64_t size;     /* bytes, for a regular file */
    int64_t mtime_ns;  /* modification time, ns since 1970 */
    uint64_t dev, ino; /* identity: equal pairs are the same file */
} plat_stat;

/* What path names, following symlinks. A missing path (or a dangling
 * symlink) is success with kind PLAT_MISSING; -1 for other errors. */
int plat_stat_path(const char *path, plat_stat *st);

/* The same for an open stream. */
int plat_stat_file(FILE *f, plat_stat *st);

/* 1 when a and b both exist and are the same file (hard links and symlinks
 * included), 0 when both exist and differ, -1 when either is missing or
 * cannot be examined. */
int plat_same_file(const char *a, const char *b);

/* 1 when the folder dir exists and a new file can be created in it. */
int plat_dir_writable(const char *dir);

/* Remove a file (not a folder). */
int plat_remove(const char *path);

/* Remove an empty folder. */
int plat_rmdir(const char *path);

/* Create one folder (errno EEXIST when something is there). */
int plat_mkdir(const char *path);

/* Create path and its missing parents; 0 when path is a folder after it.
 * One implementation (paths.c) on top of plat_mkdir and the two below. */
int plat_mkdir_p(const char *path);

/* 1 when c separates folder names in a path: '/', and on Windows '\\'. */
int plat_path_is_sep(char c);

/* Length of path's root, the part no folder is made for: "/" -> 1 on
 * POSIX; "C:" 2, "C:\\" 3, "\\" 1 on Windows; 0 for a relative path. */
size_t plat_path_root(const char *path);

/* Create a new private folder named templ with its trailing "XXXXXX"
 * replaced by random characters (as mkdtemp). */
int plat_mkdtemp(char *templ);

/* Absolute canonical path of an existing path into out (size bytes). */
int plat_realpath(const char *path, char *out, size_t size);

/* Folder listing: names in no order, "." and ".." skipped. The name
 * returned by plat_dir_next() lives until the next call. */
typedef struct plat_dir plat_dir;
plat_dir *plat_dir_open(const char *path);      /* NULL with errno */
const char *plat_dir_next(plat_dir *d);         /* NULL at the end */
void plat_dir_close(plat_dir *d);

/* ---- temporary file + atomic replace -------------------------------------- */

/* Create a new file exclusively (O_CREAT|O_EXCL; Windows CREATE_NEW) in the
 * folder of target, named target + ".tmp-" + 16 random hex digits, and open
 * it for binary writing. An existing file or symlink at that name is never
 * opened or followed (another random name is tried). The name is written to
 * tmp (tmpsize bytes: strlen(target) + 32 is enough) and registered, so a
 * signal removes the file (see plat_signals_install). Give it back with
 * plat_temp_commit() or plat_temp_discard(). NULL with errno on failure. */
FILE *plat_temp_create(const char *target, char *tmp, size_t tmpsize);

/* Atomically replace target by the closed temporary file tmp (rename();
 * Windows MoveFileExW with MOVEFILE_REPLACE_EXISTING) and unregister it.
 * Signals are held only around this step, so an interrupted run leaves
 * either the old target or the complete new one. On failure tmp is still
 * there and registered: discard it. */
int plat_temp_commit(const char *tmp, const char *target);

/* The reaper. On ext4 with the `discard` mount option the last reference
 * to a replaced file frees its blocks and waits for the discard, and
 * without help that reference is dropped inside plat_temp_commit's
 * rename (measured: most of the time `ofm batch` workers spent asleep
 * when every output replaced an older one). Between plat_reaper_start()
 * and plat_reaper_stop(), plat_temp_commit() holds the old target open
 * across the rename and hands it to one thread that closes it, so the
 * committing thread goes on (a queue of 64; when full, it closes itself).
 * Process-wide, like the temporary-file list: start it before the threads
 * that commit exist and stop it after they are joined; stop waits for
 * every close. Returns 1 when started; 0 where there is nothing to do
 * (not Linux, Windows) or no thread, and commits are as before. */
int plat_reaper_start(void);
void plat_reaper_stop(void);

/* Give the open, still empty file f its final size of `bytes` before it is
 * written, where the system can (Linux: fallocate(2)); 0 when done, -1 when
 * not (nothing changed, and nothing is lost: the file grows as it is
 * written). On ext4 a file whose blocks are allocated up front needs no
 * write-back of its data when it is renamed over an existing one (the
 * "replace" case of every re-run): a walking trial's C3D is written about
 * 10 % faster. Windows: not done. */
int plat_file_reserve(FILE *f, unsigned long long bytes);

/* The rest of `from` (from its position to its end) appended to `to` by
 * the kernel, with no copy through this process (Linux: copy_file_range;
 * `to` flushed first, `from` read from its stream position; both end past
 * the data). 0 when
 * done; 1 when the system cannot (nothing was copied: the caller copies
 * itself); -1 on an I/O error (errno says which). Windows: 1. */
int plat_copy_rest(FILE *from, FILE *to);

/* Remove the temporary file tmp and unregister it. */
void plat_temp_discard(const char *tmp);

/* Atomic rename of a finished file over another (no registration). */
int plat_replace(const char *from, const char *to);

/* ---- signals -------------------------------------------------------------- */

/* Install handlers (once per process; the command line calls it, a library
 * user may): on SIGINT, SIGTERM or SIGHUP (Windows: Ctrl-C, Ctrl-Break,
 * console close) every registered temporary file is removed, then the
 * process ends as the signal would have ended it. */
int plat_signals_install(void);

/* ---- threads -------------------------------------------------------------- */

typedef struct plat_thread plat_thread;
typedef struct plat_mutex plat_mutex;

/* Start fn(arg) in a new thread; *t is released by plat_thread_join(),
 * or by plat_thread_detach(). */
int plat_thread_start(plat_thread **t, void (*fn)(void *), void *arg);
void plat_thread_join(plat_thread *t);
/* Let the thread run to its end unjoined: what t holds is released when
 * fn returns (now, when it has). t must not be used after. */
void plat_thread_detach(plat_thread *t);

/* A mutex (malloc'd; NULL when out of memory), released by plat_mutex_free. */
plat_mutex *plat_mutex_new(void);
void plat_mutex_lock(plat_mutex *m);
void plat_mutex_unlock(plat_mutex *m);
void plat_mutex_free(plat_mutex *m);

/* A condition variable (malloc'd; NULL when out of memory), released by
 * plat_cond_free. plat_cond_wait releases m (held by the caller), sleeps
 * until signalled (or spuriously: wait in a loop on the condition) and
 * holds m again when it returns. */
typedef struct plat_cond plat_cond;
plat_cond *plat_cond_new(void);
void plat_cond_wait(plat_cond *c, plat_mutex *m);
void plat_cond_signal(plat_cond *c);
void plat_cond_free(plat_cond *c);

/* A hint to the processor inside a spin-wait loop (x86 PAUSE, Arm YIELD;
 * nothing elsewhere): the loop then takes less of the core's power and of
 * its other hardware thread. Never sleeps. */
void plat_cpu_relax(void);

/* Give the processor to another ready thread, if any (sched_yield,
 * SwitchToThread); returns at once otherwise. */
void plat_thread_yield(void);

/* ---- glob ----------------------------------------------------------------- */

/* 1 when name matches pattern: '*' any run, '?' one character, "[abc]",
 * "[a-z]", "[!x]" a set, '\\' quotes the next character; case-sensitive,
 * '/' is not special (names only). Bytes, so UTF-8 passes through. */
int plat_glob_match(const char *pattern, const char *name);

/* ---- programs ------------------------------------------------------------- */

/* Find an executable named prog on PATH (Windows: also prog.exe); 1 with
 * its path in out, else 0. */
int plat_find_program(const char *prog, char *out, size_t size);

/* Run path with argv (argv[0] is the name, NULL-terminated) and wait; its
 * standard output goes to the file out (created or truncated) when out is
 * not NULL. 0 with *status its exit status (-1 when it did not exit
 * normally), or -1 when it could not be started. */
int plat_run(const char *path, const char *const *argv, const char *out, int *status);

/* plat_run with standard error also redirected: to the file err (created
 * or truncated) when not NULL; err may equal out, and then both streams
 * share the one file, as a shell's "> out 2>&1". */
int plat_run_redirect(const char *path, const char *const *argv, const char *out,
                      const char *err, int *status);

/* What a finished child used: wall-clock seconds from start to exit, CPU
 * seconds (user + system), peak resident memory in KB (0 when unknown). */
typedef struct plat_usage {
    double wall_s, cpu_s;
    long peak_kb;
} plat_usage;

/* plat_run_redirect, and what the child used in *use (the benchmarks'
 * whole-process measurement: posix_spawn + wait4; Windows CreateProcess +
 * GetProcessTimes + GetProcessMemoryInfo). out or err may be
 * plat_null_device() to discard a stream. */
int plat_run_usage(const char *path, const char *const *argv, const char *out,
                   const char *err, int *status, plat_usage *use);

/* The device that discards what is written to it ("/dev/null", "NUL"). */
const char *plat_null_device(void);

/* Ask the system to write every modified file to disk and wait (POSIX
 * sync()); Windows: not done (no such call). */
void plat_sync(void);

/* ---- misc ----------------------------------------------------------------- */

/* Seconds on a monotonic clock. */
double plat_now(void);

/* Sleep (not busy) for about ms milliseconds (the system's timer decides
 * how long exactly). */
void plat_sleep_ms(unsigned ms);

/* CPU seconds (user + system) this process used so far. */
double plat_cpu_seconds(void);

/* Peak resident memory of this process so far, KB (0 when unknown). */
long plat_peak_rss_kb(void);

/* Processors this process may run on (at least 1): its affinity mask
 * where the system has one (Linux sched_getaffinity, Windows the process
 * affinity mask; `taskset -c 0` gives 1), else the processors online. */
int plat_ncpu(void);

/* 1 when f is a terminal. */
int plat_isatty(FILE *f);

/* Keep freed memory in the process for the next allocation instead of
 * giving it back to the system (glibc: every block from the heap, never
 * mmap; no trimming below 512 MiB; the heap grown 1 MiB at a time; on
 * Linux the heap advised for transparent huge pages over its first 256
 * MiB, untouched until used: a 100,000-frame trial at 85 MB). A
 * run allocates and frees the same sizes phase after phase -- calibration,
 * then block after block of the walking trial -- and every page handed
 * back is a page fault when it is touched again (on Default's pair about
 * 120 of 1,150). Peak memory does not grow: freed blocks are reused. The
 * command line calls it first; a library user may. 1 when applied, 0 where
 * the C library has no such knobs (Windows, musl ...). */
int plat_heap_keep(void);

/* Fault in the first `bytes` of the heap span plat_heap_keep() advised
 * for huge pages (its memory unchanged: pages not yet touched are zero
 * either way), so that a thread with nothing else to do yet takes the
 * page faults -- one 2 MiB clear each, 50-200 us on the machines measured
 * -- instead of the thread that will allocate there. The span is the one
 * piece of process-wide state here: set once by plat_heap_keep(), read
 * only afterwards. 0 when done, -1 where there is no such span or the
 * system cannot (no huge pages advised, a kernel before 5.14, Windows). */
int plat_heap_prefault(size_t bytes);

/* Standard output and error write bytes as given (Windows: binary mode,
 * no "\n" -> "\r\n"), so a CSV on stdout is the same file as with -o. */
void plat_stdio_binary(void);

/* The command line as UTF-8: on POSIX argv itself; on Windows rebuilt from
 * the wide command line (the strings live until the process ends). */
char **plat_utf8_argv(int argc, char **argv);

#endif
