/* platform_win.c — platform.h on Windows (wide-character API, Win32
 * threads, console control handler). Builds with MinGW-w64 and MSVC. */
#define _CRT_RAND_S /* rand_s() */
#define WIN32_LEAN_AND_MEAN
#include "platform/platform.h"

#include <windows.h>
#include <shellapi.h> /* CommandLineToArgvW */
#include <psapi.h>    /* GetProcessMemoryInfo */

#include <errno.h>
#include <fcntl.h>
#include <io.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>

/* ---- UTF-8 <-> UTF-16 ----------------------------------------------------- */

/* malloc'd wide copy of UTF-8 s, '/' kept (Win32 accepts both); NULL with
 * errno EINVAL (not UTF-8) or ENOMEM. */
static wchar_t *widen(const char *s)
{
    int n = MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, s, -1, NULL, 0);
    if (n <= 0) {
        errno = EINVAL;
        return NULL;
    }
    wchar_t *w = malloc((size_t)n * sizeof *w);
    if (!w) {
        errno = ENOMEM;
        return NULL;
    }
    MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, s, -1, w, n);
    return w;
}

/* malloc'd UTF-8 copy of wide w. */
static char *narrow(const wchar_t *w)
{
    int n = WideCharToMultiByte(CP_UTF8, 0, w, -1, NULL, 0, NULL, NULL);
    if (n <= 0) {
        errno = EINVAL;
        return NULL;
    }
    char *s = malloc((size_t)n);
    if (!s) {
        errno = ENOMEM;
        return NULL;
    }
    WideCharToMultiByte(CP_UTF8, 0, w, -1, s, n, NULL, NULL);
    return s;
}

static int map_error(DWORD e)
{
    switch (e) {
    case ERROR_FILE_NOT_FOUND:
    case ERROR_PATH_NOT_FOUND:
    case ERROR_INVALID_NAME:
    case ERROR_BAD_NETPATH:
        return ENOENT;
    case ERROR_ACCESS_DENIED:
    case ERROR_SHARING_VIOLATION:
    case ERROR_LOCK_VIOLATION:
        return EACCES;
    case ERROR_FILE_EXISTS:
    case ERROR_ALREADY_EXISTS:
        return EEXIST;
    case ERROR_DIR_NOT_EMPTY:
        return ENOTEMPTY;
    case ERROR_NOT_ENOUGH_MEMORY:
    case ERROR_OUTOFMEMORY:
        return ENOMEM;
    case ERROR_DISK_FULL:
    case ERROR_HANDLE_DISK_FULL:
        return ENOSPC;
    case ERROR_FILENAME_EXCED_RANGE:
        return ENAMETOOLONG;
    case ERROR_DIRECTORY:
        return ENOTDIR;
    default:
        return EIO;
    }
}

static int fail_win(void)
{
    errno = map_error(GetLastError());
    return -1;
}

/* ---- files ---------------------------------------------------------------- */

FILE *plat_fopen(const char *path, const char *mode)
{
    wchar_t *wp = widen(path), *wm = widen(mode);
    FILE *f = NULL;
    if (wp && wm && strcmp(mode, "rb") == 0) {
        /* read with every sharing flag: FILE_SHARE_DELETE lets the Ctrl-C
         * handler delete a temporary file this process reads back (the C3D
         * writer's spilled data section); _wfopen denies deleting it */
        HANDLE h = CreateFileW(wp, GENERIC_READ,
                               FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE, NULL,
                               OPEN_EXISTING, FILE_ATTRIBUTE_NORMAL, NULL);
        if (h == INVALID_HANDLE_VALUE) {
            errno = map_error(GetLastError());
        } else {
            int fd = _open_osfhandle((intptr_t)h, _O_RDONLY | _O_BINARY);
            f = fd >= 0 ? _fdopen(fd, "rb") : NULL;
            if (!f) {
                if (fd >= 0)
                    _close(fd);
                else
                    CloseHandle(h);
                errno = EMFILE;
            }
        }
    } else if (wp && wm) {
        f = _wfopen(wp, wm);
    }
    int e = errno;
    free(wp);
    free(wm);
    errno = e;
    return f;
}

static int64_t filetime_ns(FILETIME t)
{
    int64_t v = (int64_t)(((uint64_t)t.dwHighDateTime << 32) | t.dwLowDateTime);
    return (v - INT64_C(116444736000000000)) * 100; /* 1601 -> 1970, 100 ns */
}

static int stat_handle(HANDLE h, plat_stat *st)
{
    BY_HANDLE_FILE_INFORMATION fi;
    DWORD type = GetFileType(h);
    memset(st, 0, sizeof *st);
    if (type != FILE_TYPE_DISK) { /* console, NUL, pipe, serial port */
        st->kind = PLAT_OTHER;
        return 0;
    }
    if (!GetFileInformationByHandle(h, &fi))
        return fail_win();
    st->kind = (fi.dwFileAttributes & FILE_ATTRIBUTE_DIRECTORY) ? PLAT_DIR : PLAT_REGULAR;
    st->size = ((uint64_t)fi.nFileSizeHigh << 32) | fi.nFileSizeLow;
    st->mtime_ns = filetime_ns(fi.ftLastWriteTime);
    st->dev = fi.dwVolumeSerialNumber;
    st->ino = ((uint64_t)fi.nFileIndexHigh << 32) | fi.nFileIndexLow;
    return 0;
}

int plat_stat_path(const char *path, plat_stat *st)
{
    memset(st, 0, sizeof *st);
    wchar_t *w = widen(path);
    if (!w)
        return -1;
    /* no access rights needed to read attributes; BACKUP_SEMANTICS opens
     * folders too; symlinks are followed */
    HANDLE h = CreateFileW(w, 0, FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE, NULL,
                           OPEN_EXISTING, FILE_FLAG_BACKUP_SEMANTICS, NULL);
    free(w);
    if (h == INVALID_HANDLE_VALUE) {
        DWORD e = GetLastError();
        if (e == ERROR_FILE_NOT_FOUND || e == ERROR_PATH_NOT_FOUND ||
            e == ERROR_INVALID_NAME) {
            st->kind = PLAT_MISSING;
            return 0;
        }
        errno = map_error(e);
        return -1;
    }
    int rc = stat_handle(h, st);
    CloseHandle(h);
    return rc;
}

int plat_stat_file(FILE *f, plat_stat *st)
{
    intptr_t h = _get_osfhandle(_fileno(f));
    if (h == -1) {
        errno = EBADF;
        return -1;
    }
    return stat_handle((HANDLE)h, st);
}

int plat_same_file(const char *a, const char *b)
{
    plat_stat sa, sb;
    if (plat_stat_path(a, &sa) != 0 || plat_stat_path(b, &sb) != 0 ||
        sa.kind == PLAT_MISSING || sb.kind == PLAT_MISSING)
        return -1;
    if (sa.kind == PLAT_OTHER || sb.kind == PLAT_OTHER)
        return sa.kind == sb.kind && strcmp(a, b) == 0;
    return sa.dev == sb.dev && sa.ino == sb.ino;
}

int plat_dir_writable(const char *dir)
{
    plat_stat st;
    if (plat_stat_path(dir, &st) != 0 || st.kind != PLAT_DIR)
        return 0;
    wchar_t *w = widen(dir);
    if (!w)
        return 0;
    DWORD attr = GetFileAttributesW(w);
    free(w);
    /* Windows has no cheap "may I create here"; the read-only attribute on
     * a folder does not forbid it either, so existing is the test */
    return attr != INVALID_FILE_ATTRIBUTES;
}

int plat_remove(const char *path)
{
    wchar_t *w = widen(path);
    if (!w)
        return -1;
    BOOL ok = DeleteFileW(w);
    free(w);
    return ok ? 0 : fail_win();
}

int plat_rmdir(const char *path)
{
    wchar_t *w = widen(path);
    if (!w)
        return -1;
    BOOL ok = RemoveDirectoryW(w);
    free(w);
    return ok ? 0 : fail_win();
}

int plat_mkdir(const char *path)
{
    wchar_t *w = widen(path);
    if (!w)
        return -1;
    BOOL ok = CreateDirectoryW(w, NULL);
    free(w);
    return ok ? 0 : fail_win();
}

int plat_path_is_sep(char c)
{
    return c == '/' || c == '\\';
}

size_t plat_path_root(const char *path)
{
    if (path[0] && path[1] == ':')
        return plat_path_is_sep(path[2]) ? 3 : 2;
    return plat_path_is_sep(path[0]) ? 1 : 0;
}

static uint64_t random64(void)
{
    unsigned int a = 0, b = 0;
    if (rand_s(&a) != 0 || rand_s(&b) != 0) {
        /* no rand_s: clock and counter (the name is still exclusive) */
        static volatile LONG counter;
        LARGE_INTEGER t;
        QueryPerformanceCounter(&t);
        a = (unsigned int)t.QuadPart ^ (unsigned int)GetCurrentProcessId();
        b = (unsigned int)InterlockedIncrement(&counter) * 2654435761u;
    }
    return ((uint64_t)a << 32) | b;
}

int plat_mkdtemp(char *templ)
{
    size_t n = strlen(templ);
    if (n < 6 || strcmp(templ + n - 6, "XXXXXX") != 0) {
        errno = EINVAL;
        return -1;
    }
    static const char abc[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    for (int attempt = 0; attempt < 64; attempt++) {
        uint64_t r = random64();
        for (int i = 0; i < 6; i++, r /= 36)
            templ[n - 6 + i] = abc[r % 36];
        if (plat_mkdir(templ) == 0)
            return 0;
        if (errno != EEXIST)
            return -1;
    }
    errno = EEXIST;
    return -1;
}

int plat_realpath(const char *path, char *out, size_t size)
{
    wchar_t *w = widen(path);
    if (!w)
        return -1;
    HANDLE h = CreateFileW(w, 0, FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE, NULL,
                           OPEN_EXISTING, FILE_FLAG_BACKUP_SEMANTICS, NULL);
    free(w);
    if (h == INVALID_HANDLE_VALUE)
        return fail_win();
    wchar_t buf[32768];
    DWORD n = GetFinalPathNameByHandleW(h, buf, 32768, FILE_NAME_NORMALIZED);
    CloseHandle(h);
    if (n == 0 || n >= 32768)
        return fail_win();
    wchar_t *p = buf;
    if (wcsncmp(p, L"\\\\?\\UNC\\", 8) == 0) {
        p += 6;
        p[0] = L'\\';
    } else if (wcsncmp(p, L"\\\\?\\", 4) == 0) {
        p += 4;
    }
    for (wchar_t *q = p; *q; q++)
        if (*q == L'\\')
            *q = L'/';
    char *s = narrow(p);
    if (!s)
        return -1;
    size_t len = strlen(s);
    if (len >= size) {
        free(s);
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(out, s, len + 1);
    free(s);
    return 0;
}

struct plat_dir {
    HANDLE h;
    WIN32_FIND_DATAW fd;
    int first;  /* fd holds an entry not yet returned */
    char *name; /* the last name returned (malloc'd) */
};

plat_dir *plat_dir_open(const char *path)
{
    size_t n = strlen(path);
    char *pat = malloc(n + 3);
    if (!pat) {
        errno = ENOMEM;
        return NULL;
    }
    memcpy(pat, path, n);
    if (n && !plat_path_is_sep(path[n - 1]))
        pat[n++] = '/';
    pat[n++] = '*';
    pat[n] = '\0';
    wchar_t *w = widen(pat);
    free(pat);
    if (!w)
        return NULL;
    plat_dir *d = calloc(1, sizeof *d);
    if (!d) {
        free(w);
        errno = ENOMEM;
        return NULL;
    }
    d->h = FindFirstFileW(w, &d->fd);
    free(w);
    if (d->h == INVALID_HANDLE_VALUE) {
        DWORD e = GetLastError();
        free(d);
        errno = e == ERROR_FILE_NOT_FOUND ? ENOENT : map_error(e);
        return NULL;
    }
    d->first = 1;
    return d;
}

const char *plat_dir_next(plat_dir *d)
{
    for (;;) {
        if (!d->first && !FindNextFileW(d->h, &d->fd))
            return NULL;
        d->first = 0;
        if (wcscmp(d->fd.cFileName, L".") == 0 || wcscmp(d->fd.cFileName, L"..") == 0)
            continue;
        free(d->name);
        d->name = narrow(d->fd.cFileName);
        if (d->name)
            return d->name;
    }
}

void plat_dir_close(plat_dir *d)
{
    if (d) {
        FindClose(d->h);
        free(d->name);
        free(d);
    }
}

/* ---- registry of live temporary files (removed on Ctrl-C) ----------------- */

#define NSLOTS 1024
static wchar_t *volatile slots[NSLOTS];
/* Held around each rename: the control handler (its own thread) takes it
 * before removing files, so a rename in progress completes first. */
static CRITICAL_SECTION commit_lock;
static INIT_ONCE commit_once = INIT_ONCE_STATIC_INIT;

static BOOL CALLBACK init_lock(PINIT_ONCE o, PVOID p, PVOID *c)
{
    (void)o;
    (void)p;
    (void)c;
    InitializeCriticalSection(&commit_lock);
    return TRUE;
}

static void lock_commit(int on)
{
    InitOnceExecuteOnce(&commit_once, init_lock, NULL, NULL);
    if (on)
        EnterCriticalSection(&commit_lock);
    else
        LeaveCriticalSection(&commit_lock);
}

/* Threads add and remove under reg_lock, so that one never reads a name
 * another is freeing (reg_remove compares the names); the control handler
 * takes no such lock: it only takes pointers out (and never frees them). */
static SRWLOCK reg_lock = SRWLOCK_INIT;

static void reg_add(const wchar_t *name)
{
    size_t n = wcslen(name) + 1;
    wchar_t *copy = malloc(n * sizeof *copy);
    if (!copy)
        return;
    memcpy(copy, name, n * sizeof *copy);
    AcquireSRWLockExclusive(&reg_lock);
    for (size_t i = 0; i < NSLOTS && copy; i++)
        if (InterlockedCompareExchangePointer((PVOID volatile *)&slots[i], copy, NULL) == NULL)
            copy = NULL;
    ReleaseSRWLockExclusive(&reg_lock);
    free(copy); /* every slot taken */
}

static void reg_remove(const wchar_t *name)
{
    AcquireSRWLockExclusive(&reg_lock);
    for (size_t i = 0; i < NSLOTS; i++) {
        wchar_t *p = slots[i];
        if (p && wcscmp(p, name) == 0) {
            free(InterlockedExchangePointer((PVOID volatile *)&slots[i], NULL));
            break;
        }
    }
    ReleaseSRWLockExclusive(&reg_lock);
}

static BOOL WINAPI on_console(DWORD type)
{
    (void)type;
    lock_commit(1);
    for (size_t i = 0; i < NSLOTS; i++) {
        wchar_t *p = InterlockedExchangePointer((PVOID volatile *)&slots[i], NULL);
        if (p)
            DeleteFileW(p);
    }
    /* keep the lock: no rename may start now. End here with the status
     * Windows' default handler gives (STATUS_CONTROL_C_EXIT), but without
     * its ExitProcess: another thread may hold a stream's lock mid-write,
     * and exit-time flushing would wait for it (and Wine's default handler
     * exits with status 0, a success to the caller). */
    TerminateProcess(GetCurrentProcess(), (UINT)STATUS_CONTROL_C_EXIT);
    return TRUE;
}

int plat_signals_install(void)
{
    return SetConsoleCtrlHandler(on_console, TRUE) ? 0 : fail_win();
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
        wchar_t *w = widen(tmp);
        if (!w)
            return NULL;
        /* CREATE_NEW: fails on any existing name, a symlink included.
         * FILE_SHARE_DELETE: the Ctrl-C handler (another thread) can
         * delete it while this one still writes; without it DeleteFileW
         * fails on the open file and an interrupted run leaves it behind */
        HANDLE h = CreateFileW(w, GENERIC_WRITE, FILE_SHARE_READ | FILE_SHARE_DELETE, NULL,
                               CREATE_NEW,
                               FILE_ATTRIBUTE_NORMAL | FILE_FLAG_OPEN_REPARSE_POINT, NULL);
        if (h == INVALID_HANDLE_VALUE) {
            DWORD e = GetLastError();
            free(w);
            if (e == ERROR_FILE_EXISTS || e == ERROR_ALREADY_EXISTS)
                continue;
            errno = map_error(e);
            return NULL;
        }
        reg_add(w);
        free(w);
        int fd = _open_osfhandle((intptr_t)h, _O_WRONLY | _O_BINARY);
        FILE *f = fd >= 0 ? _fdopen(fd, "wb") : NULL;
        if (!f) {
            if (fd >= 0)
                _close(fd);
            else
                CloseHandle(h);
            plat_temp_discard(tmp);
            errno = EMFILE;
            return NULL;
        }
        return f;
    }
    errno = EEXIST;
    return NULL;
}

static int move_replace(const char *from, const char *to, int unregister)
{
    wchar_t *wf = widen(from), *wt = widen(to);
    int rc = -1;
    if (wf && wt) {
        lock_commit(1);
        if (MoveFileExW(wf, wt, MOVEFILE_REPLACE_EXISTING)) {
            rc = 0;
            if (unregister)
                reg_remove(wf);
        } else {
            errno = map_error(GetLastError());
        }
        lock_commit(0);
    }
    int e = errno;
    free(wf);
    free(wt);
    errno = e;
    return rc;
}

int plat_file_reserve(FILE *f, unsigned long long bytes)
{
    (void)f;
    (void)bytes;
    return -1; /* NTFS allocates as it writes; nothing to gain here */
}

int plat_copy_rest(FILE *from, FILE *to)
{
    (void)from;
    (void)to;
    return 1; /* the caller's read/write loop */
}

int plat_temp_commit(const char *tmp, const char *target)
{
    return move_replace(tmp, target, 1);
}

/* NTFS frees a replaced file's clusters without waiting for the device:
 * no reaper here (platform.h). */
int plat_reaper_start(void)
{
    return 0;
}

void plat_reaper_stop(void)
{
}

void plat_temp_discard(const char *tmp)
{
    wchar_t *w = widen(tmp);
    if (w) {
        DeleteFileW(w);
        reg_remove(w);
        free(w);
    }
}

int plat_replace(const char *from, const char *to)
{
    return move_replace(from, to, 0);
}

/* ---- threads -------------------------------------------------------------- */

struct plat_thread {
    HANDLE h;
    void (*fn)(void *);
    void *arg;
    atomic_int fin; /* as on POSIX: 1 fn returned, 2 detached */
};

struct plat_mutex {
    CRITICAL_SECTION cs;
};

static DWORD WINAPI thread_main(LPVOID p)
{
    plat_thread *t = p;
    t->fn(t->arg);
    if (atomic_exchange(&t->fin, 1) == 2)
        free(t); /* detached: nobody joins */
    return 0;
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
    t->h = CreateThread(NULL, 0, thread_main, t, 0, NULL);
    if (!t->h) {
        free(t);
        return fail_win();
    }
    *out = t;
    return 0;
}

void plat_thread_join(plat_thread *t)
{
    if (t) {
        WaitForSingleObject(t->h, INFINITE);
        CloseHandle(t->h);
        free(t);
    }
}

void plat_thread_detach(plat_thread *t)
{
    if (!t)
        return;
    CloseHandle(t->h); /* the thread runs on */
    if (atomic_exchange(&t->fin, 2) == 1)
        free(t);
}

plat_mutex *plat_mutex_new(void)
{
    plat_mutex *m = malloc(sizeof *m);
    if (m)
        InitializeCriticalSection(&m->cs);
    return m;
}

void plat_mutex_lock(plat_mutex *m)
{
    EnterCriticalSection(&m->cs);
}

void plat_mutex_unlock(plat_mutex *m)
{
    LeaveCriticalSection(&m->cs);
}

void plat_mutex_free(plat_mutex *m)
{
    if (m) {
        DeleteCriticalSection(&m->cs);
        free(m);
    }
}

struct plat_cond {
    CONDITION_VARIABLE cv;
};

plat_cond *plat_cond_new(void)
{
    plat_cond *c = malloc(sizeof *c);
    if (c)
        InitializeConditionVariable(&c->cv);
    return c;
}

void plat_cond_wait(plat_cond *c, plat_mutex *m)
{
    SleepConditionVariableCS(&c->cv, &m->cs, INFINITE);
}

void plat_cond_signal(plat_cond *c)
{
    WakeConditionVariable(&c->cv);
}

void plat_cond_free(plat_cond *c)
{
    free(c); /* a CONDITION_VARIABLE needs no deletion */
}

void plat_cpu_relax(void)
{
    YieldProcessor();
}

void plat_thread_yield(void)
{
    SwitchToThread();
}

/* ---- programs ------------------------------------------------------------- */

static int is_file(const char *p)
{
    plat_stat st;
    return plat_stat_path(p, &st) == 0 && st.kind == PLAT_REGULAR;
}

int plat_find_program(const char *prog, char *out, size_t size)
{
    static const char *const ext[] = {"", ".exe", ".bat", ".cmd"};
    if (strchr(prog, '/') || strchr(prog, '\\')) {
        for (size_t k = 0; k < 2; k++)
            if ((size_t)snprintf(out, size, "%s%s", prog, ext[k]) < size && is_file(out))
                return 1;
        return 0;
    }
    const char *path = getenv("PATH");
    if (!path)
        return 0;
    while (*path) {
        const char *end = strchr(path, ';');
        size_t n = end ? (size_t)(end - path) : strlen(path);
        for (size_t k = 1; n > 0 && k < 4; k++)
            if ((size_t)snprintf(out, size, "%.*s\\%s%s", (int)n, path, prog, ext[k]) < size &&
                is_file(out))
                return 1;
        path += n;
        if (*path == ';')
            path++;
    }
    return 0;
}

/* Append arg to the command line at w (cap wide chars) quoted as
 * CommandLineToArgvW reads it back. Returns the new length or -1. */
static int quote_arg(wchar_t *w, int len, int cap, const wchar_t *arg)
{
    int need_quote = !*arg || wcspbrk(arg, L" \t\"") != NULL;
    if (len && len < cap)
        w[len++] = L' ';
    if (need_quote && len < cap)
        w[len++] = L'"';
    for (const wchar_t *p = arg;; p++) {
        int bs = 0;
        while (*p == L'\\') {
            p++;
            bs++;
        }
        int reps = !*p ? (need_quote ? 2 * bs : bs) : *p == L'"' ? 2 * bs + 1 : bs;
        for (int i = 0; i < reps; i++) {
            if (len >= cap)
                return -1;
            w[len++] = L'\\';
        }
        if (!*p)
            break;
        if (len >= cap)
            return -1;
        w[len++] = *p;
    }
    if (need_quote) {
        if (len >= cap)
            return -1;
        w[len++] = L'"';
    }
    return len;
}

int plat_run(const char *path, const char *const *argv, const char *out, int *status)
{
    return plat_run_redirect(path, argv, out, NULL, status);
}

/* A file for a child's output: created or truncated, inheritable. */
static HANDLE open_out(const char *path)
{
    wchar_t *w = widen(path);
    SECURITY_ATTRIBUTES sa = {sizeof sa, NULL, TRUE}; /* inherited */
    HANDLE h = w ? CreateFileW(w, GENERIC_WRITE, FILE_SHARE_READ | FILE_SHARE_WRITE, &sa,
                               CREATE_ALWAYS, FILE_ATTRIBUTE_NORMAL, NULL)
                 : INVALID_HANDLE_VALUE;
    free(w);
    return h;
}

/* The redirection handles (eh may be fh: shared) and the command line
 * of run_child, given back. */
static void release_child_args(HANDLE fh, HANDLE eh, int shared, wchar_t *cmd,
                               wchar_t *wpath)
{
    if (fh != INVALID_HANDLE_VALUE)
        CloseHandle(fh);
    if (eh != INVALID_HANDLE_VALUE && !shared)
        CloseHandle(eh);
    free(cmd);
    free(wpath);
}

/* plat_run_redirect and plat_run_usage: the child's usage in *use when
 * not NULL. */
static int run_child(const char *path, const char *const *argv, const char *out,
                     const char *err, int *status, plat_usage *use)
{
    enum { CAP = 32767 };
    wchar_t *cmd = malloc(CAP * sizeof *cmd), *wpath = widen(path);
    int len = 0;
    if (!cmd || !wpath) {
        free(cmd);
        free(wpath);
        errno = ENOMEM;
        return -1;
    }
    for (size_t i = 0; argv[i] && len >= 0; i++) {
        wchar_t *a = widen(argv[i]);
        len = a ? quote_arg(cmd, len, CAP - 1, a) : -1;
        free(a);
    }
    if (len < 0) {
        free(cmd);
        free(wpath);
        errno = E2BIG;
        return -1;
    }
    cmd[len] = L'\0';
    int shared = err && out && strcmp(err, out) == 0;
    HANDLE fh = out ? open_out(out) : INVALID_HANDLE_VALUE;
    HANDLE eh = err && !shared ? open_out(err) : shared ? fh : INVALID_HANDLE_VALUE;
    if ((out && fh == INVALID_HANDLE_VALUE) || (err && eh == INVALID_HANDLE_VALUE)) {
        int e = fail_win();
        release_child_args(fh, eh, shared, cmd, wpath);
        return e;
    }
    fflush(NULL);
    STARTUPINFOW si;
    PROCESS_INFORMATION pi;
    memset(&si, 0, sizeof si);
    si.cb = sizeof si;
    int redirect = out || err;
    if (redirect) {
        si.dwFlags = STARTF_USESTDHANDLES;
        si.hStdInput = GetStdHandle(STD_INPUT_HANDLE);
        si.hStdOutput = out ? fh : GetStdHandle(STD_OUTPUT_HANDLE);
        si.hStdError = err ? eh : GetStdHandle(STD_ERROR_HANDLE);
    }
    double t0 = plat_now();
    BOOL ok = CreateProcessW(wpath, cmd, NULL, NULL, redirect, 0, NULL, NULL, &si, &pi);
    DWORD e = GetLastError();
    release_child_args(fh, eh, shared, cmd, wpath);
    if (!ok) {
        errno = map_error(e);
        return -1;
    }
    /* No wait or no exit code (Wine gives no handle for a Unix program it
     * starts): the outcome is unknown, never success. */
    DWORD code = 0;
    int waited = WaitForSingleObject(pi.hProcess, INFINITE) == WAIT_OBJECT_0 &&
                 GetExitCodeProcess(pi.hProcess, &code);
    e = GetLastError();
    if (waited && use) {
        FILETIME c0, x0, k0, u0;
        PROCESS_MEMORY_COUNTERS pmc;
        use->wall_s = plat_now() - t0;
        use->cpu_s = 0.0;
        if (GetProcessTimes(pi.hProcess, &c0, &x0, &k0, &u0)) {
            ULARGE_INTEGER k, u; /* 100 ns units */
            k.LowPart = k0.dwLowDateTime;
            k.HighPart = k0.dwHighDateTime;
            u.LowPart = u0.dwLowDateTime;
            u.HighPart = u0.dwHighDateTime;
            use->cpu_s = (double)(k.QuadPart + u.QuadPart) * 1e-7;
        }
        use->peak_kb = GetProcessMemoryInfo(pi.hProcess, &pmc, sizeof pmc)
                           ? (long)(pmc.PeakWorkingSetSize / 1024)
                           : 0;
    }
    CloseHandle(pi.hThread);
    CloseHandle(pi.hProcess);
    if (!waited) {
        errno = e ? map_error(e) : ECHILD;
        return -1;
    }
    *status = code <= 255 ? (int)code : -1;
    return 0;
}

int plat_run_redirect(const char *path, const char *const *argv, const char *out,
                      const char *err, int *status)
{
    return run_child(path, argv, out, err, status, NULL);
}

int plat_run_usage(const char *path, const char *const *argv, const char *out,
                   const char *err, int *status, plat_usage *use)
{
    return run_child(path, argv, out, err, status, use);
}

const char *plat_null_device(void)
{
    return "NUL";
}

void plat_sync(void)
{
    /* Windows has no call that writes every modified file to disk */
}

/* ---- misc ----------------------------------------------------------------- */

double plat_now(void)
{
    LARGE_INTEGER f, t;
    QueryPerformanceFrequency(&f);
    QueryPerformanceCounter(&t);
    return (double)t.QuadPart / (double)f.QuadPart;
}

void plat_sleep_ms(unsigned ms)
{
    Sleep(ms);
}

double plat_cpu_seconds(void)
{
    FILETIME c, e, k, u;
    if (!GetProcessTimes(GetCurrentProcess(), &c, &e, &k, &u))
        return 0.0;
    uint64_t kk = ((uint64_t)k.dwHighDateTime << 32) | k.dwLowDateTime;
    uint64_t uu = ((uint64_t)u.dwHighDateTime << 32) | u.dwLowDateTime;
    return (double)(kk + uu) * 1e-7;
}

long plat_peak_rss_kb(void)
{
    PROCESS_MEMORY_COUNTERS pmc;
    if (!GetProcessMemoryInfo(GetCurrentProcess(), &pmc, sizeof pmc))
        return 0;
    return (long)(pmc.PeakWorkingSetSize / 1024);
}

int plat_ncpu(void)
{
    DWORD_PTR mine = 0, sys = 0;
    if (GetProcessAffinityMask(GetCurrentProcess(), &mine, &sys) && mine) {
        int n = 0;
        for (; mine; mine &= mine - 1)
            n++;
        return n;
    }
    SYSTEM_INFO si;
    GetSystemInfo(&si);
    return si.dwNumberOfProcessors < 1 ? 1 : (int)si.dwNumberOfProcessors;
}

int plat_isatty(FILE *f)
{
    return _isatty(_fileno(f)) != 0;
}

int plat_heap_keep(void)
{
    return 0; /* the CRT heap has no such knobs */
}

int plat_heap_prefault(size_t bytes)
{
    (void)bytes;
    return -1; /* no advised span (plat_heap_keep) */
}

void plat_stdio_binary(void)
{
    _setmode(_fileno(stdout), _O_BINARY);
    _setmode(_fileno(stderr), _O_BINARY);
}

char **plat_utf8_argv(int argc, char **argv)
{
    int n = 0;
    wchar_t **w = CommandLineToArgvW(GetCommandLineW(), &n);
    if (!w || n != argc) {
        if (w)
            LocalFree(w);
        return argv; /* cannot rebuild: keep the ANSI words */
    }
    char **out = calloc((size_t)n + 1, sizeof *out);
    if (!out) {
        LocalFree(w);
        return argv;
    }
    for (int i = 0; i < n; i++)
        if (!(out[i] = narrow(w[i]))) {
            LocalFree(w);
            return argv; /* out leaks: only at start-up, on no memory */
        }
    LocalFree(w);
    return out; /* lives until the process ends */
}
