/* test_platform.c — src/platform/: glob, temporary files + replace, file
 * kinds, folders, threads, UTF-8 names, running a program with its output
 * redirected. Portable: runs on Linux and, cross
 * built, under Wine. */
#include "platform/platform.h"
#include "util/outfile.h"

#include "testutil.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static void test_glob(void)
{
    CHECK(plat_glob_match("*static*", "subject01_static.c3d"));
    CHECK(plat_glob_match("*static*", "static"));
    CHECK(!plat_glob_match("*static*", "statik.c3d"));
    CHECK(plat_glob_match("cal?.c3d", "cal1.c3d"));
    CHECK(!plat_glob_match("cal?.c3d", "cal.c3d"));
    CHECK(plat_glob_match("cal[0-9].c3d", "cal7.c3d"));
    CHECK(!plat_glob_match("cal[0-9].c3d", "calx.c3d"));
    CHECK(plat_glob_match("cal[!0-9].c3d", "calx.c3d"));
    CHECK(!plat_glob_match("cal[!0-9].c3d", "cal5.c3d"));
    CHECK(plat_glob_match("a\\*b", "a*b"));
    CHECK(!plat_glob_match("a\\*b", "axb"));
    CHECK(plat_glob_match("[ab", "[ab"));        /* unclosed set: literal */
    CHECK(plat_glob_match("*a*b*c*", "xxaxxbxxcxx"));
    CHECK(!plat_glob_match("*a*b*c*", "xxaxxcxxbxx"));
    CHECK(plat_glob_match("", ""));
    CHECK(!plat_glob_match("", "a"));
    CHECK(plat_glob_match("P\xc3\xa4*", "P\xc3\xa4tient"));
    /* many stars on a long miss stay fast (no exponential backtracking) */
    char name[2001];
    memset(name, 'a', 2000);
    name[2000] = '\0';
    CHECK(!plat_glob_match("*a*a*a*a*a*a*a*a*a*a*b", name));
}

static int count_entries(const char *dir, const char *prefix)
{
    plat_dir *d = plat_dir_open(dir);
    int n = 0;
    const char *e;
    if (!d)
        return -1;
    while ((e = plat_dir_next(d)) != NULL)
        n += strncmp(e, prefix, strlen(prefix)) == 0;
    plat_dir_close(d);
    return n;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = plat_fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static int read_text(const char *path, char *buf, size_t size)
{
    FILE *f = plat_fopen(path, "rb");
    if (!f)
        return -1;
    size_t n = fread(buf, 1, size - 1, f);
    buf[n] = '\0';
    fclose(f);
    return 0;
}

static void test_files(const char *root)
{
    char dir[4200], target[4300], tmp[4400], buf[64];
    /* a UTF-8 folder name, through the wide API on Windows */
    snprintf(dir, sizeof dir, "%s/P\xc3\xa4tient_\xc3\x98rsted/deep/er", root);
    CHECK(plat_mkdir_p(dir) == 0);
    plat_stat st;
    CHECK(plat_stat_path(dir, &st) == 0 && st.kind == PLAT_DIR);
    CHECK(plat_mkdir(dir) != 0 && errno == EEXIST);
    CHECK(plat_mkdir_p(dir) == 0);                  /* already there */
    /* doubled and trailing separators */
    snprintf(tmp, sizeof tmp, "%s//two//levels/", root);
    CHECK(plat_mkdir_p(tmp) == 0);
    snprintf(tmp, sizeof tmp, "%s/two/levels", root);
    CHECK(plat_stat_path(tmp, &st) == 0 && st.kind == PLAT_DIR);
    CHECK(plat_path_is_sep('/') && !plat_path_is_sep('a'));
    CHECK(plat_path_root("rel/x") == 0 && plat_path_root("/x") == 1);

    snprintf(target, sizeof target, "%s/out.csv", dir);
    CHECK(plat_stat_path(target, &st) == 0 && st.kind == PLAT_MISSING);
    write_text(target, "old");
    CHECK(plat_stat_path(target, &st) == 0 && st.kind == PLAT_REGULAR && st.size == 3);
    /* a file in the way: not a folder */
    snprintf(tmp, sizeof tmp, "%s/sub", target);
    errno = 0;
    CHECK(plat_mkdir_p(tmp) != 0 && (errno == ENOTDIR || errno == ENOENT));
    CHECK(plat_mkdir_p(target) != 0 && errno == ENOTDIR);

    /* a temporary is exclusive, beside the target, with a fresh name */
    char tmp2[4400];
    FILE *f = plat_temp_create(target, tmp, sizeof tmp);
    FILE *g = plat_temp_create(target, tmp2, sizeof tmp2);
    CHECK(f && g);
    CHECK(strncmp(tmp, target, strlen(target)) == 0 && strstr(tmp, ".tmp-"));
    CHECK(strcmp(tmp, tmp2) != 0);
    CHECK(count_entries(dir, "out.csv.tmp-") == 2);
    if (f && g) {
        fputs("new", f);
        fclose(f);
        fclose(g);
        /* until the commit the target is the old one */
        CHECK(read_text(target, buf, sizeof buf) == 0 && strcmp(buf, "old") == 0);
        CHECK(plat_temp_commit(tmp, target) == 0);
        CHECK(read_text(target, buf, sizeof buf) == 0 && strcmp(buf, "new") == 0);
        plat_temp_discard(tmp2);
    } else { /* one of the two: closed and removed */
        if (f) {
            fclose(f);
            plat_temp_discard(tmp);
        }
        if (g) {
            fclose(g);
            plat_temp_discard(tmp2);
        }
    }
    CHECK(count_entries(dir, "out.csv.tmp-") == 0);
    CHECK(count_entries(dir, "out.csv") == 1);

    /* the shared writer: a folder as target is refused, nothing left */
    outfile o;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK(outfile_open(&o, dir, &err) == OFM_EUSAGE && strstr(err.msg, "folder"));
    int opened = outfile_open(&o, target, &err) == OFM_OK;
    CHECK(opened);
    if (opened) { /* (a failed open leaves no stream to write to) */
        fputs("third", o.f);
        outfile_abort(&o);
    }
    CHECK(read_text(target, buf, sizeof buf) == 0 && strcmp(buf, "new") == 0);
    opened = outfile_open(&o, target, &err) == OFM_OK;
    CHECK(opened);
    if (opened) {
        fputs("third", o.f);
        CHECK(outfile_commit(&o, &err) == OFM_OK);
    }
    CHECK(read_text(target, buf, sizeof buf) == 0 && strcmp(buf, "third") == 0);
    CHECK(count_entries(dir, "out.csv.tmp-") == 0);

    /* identity */
    char other[4300];
    snprintf(other, sizeof other, "%s/other.csv", dir);
    write_text(other, "x");
    CHECK(plat_same_file(target, target) == 1);
    CHECK(plat_same_file(target, other) == 0);
    char spelled[4400];
    snprintf(spelled, sizeof spelled, "%s/../er/out.csv", dir);
    CHECK(plat_same_file(target, spelled) == 1);
    CHECK(plat_same_file(target, "no/such/file") == -1);
    char real[4096];
    CHECK(plat_realpath(dir, real, sizeof real) == 0 && strstr(real, "P\xc3\xa4tient"));

    /* an open stream */
    f = plat_fopen(target, "rb");
    CHECK(f && plat_stat_file(f, &st) == 0 && st.kind == PLAT_REGULAR && st.size == 5);
    if (f)
        fclose(f);

    /* replace, remove */
    CHECK(plat_replace(other, target) == 0);
    CHECK(read_text(target, buf, sizeof buf) == 0 && strcmp(buf, "x") == 0);
    CHECK(plat_remove(target) == 0);
    CHECK(plat_stat_path(target, &st) == 0 && st.kind == PLAT_MISSING);
    CHECK(plat_rmdir(dir) == 0);

    char templ[4200];
    snprintf(templ, sizeof templ, "%s/tmpdirXXXXXX", root);
    CHECK(plat_mkdtemp(templ) == 0 && strstr(templ, "XXXXXX") == NULL);
    CHECK(plat_stat_path(templ, &st) == 0 && st.kind == PLAT_DIR);
    CHECK(plat_rmdir(templ) == 0);
}

typedef struct counter {
    plat_mutex *m;
    long n;
} counter;

static void bump(void *p)
{
    counter *c = p;
    for (int i = 0; i < 100000; i++) {
        plat_mutex_lock(c->m);
        c->n++;
        plat_mutex_unlock(c->m);
    }
}

static void test_threads(void)
{
    counter c = {plat_mutex_new(), 0};
    plat_thread *t[4];
    CHECK(c.m != NULL);
    for (int i = 0; i < 4; i++)
        CHECK(plat_thread_start(&t[i], bump, &c) == 0);
    for (int i = 0; i < 4; i++)
        plat_thread_join(t[i]);
    CHECK(c.n == 400000);
    plat_mutex_free(c.m);
    CHECK(plat_ncpu() >= 1);
    double a = plat_now(), b = plat_now();
    CHECK(b >= a);
}

/* plat_run and plat_run_redirect, with this program as the child: its
 * "--child-output" mode writes one line to each stream and exits 3. */
static void test_run_programs(void)
{
    const char *bd = getenv("OFM_BUILD_DIR");
    char self[4096], want[4200], out[4200], err[4200];
    snprintf(want, sizeof want, "%s/tests/test_platform", bd ? bd : ".");
    if (!bd || !plat_find_program(want, self, sizeof self)) {
        printf("programs: skipped (OFM_BUILD_DIR/tests/test_platform not found)\n");
        return;
    }
    snprintf(out, sizeof out, "%s/child.out", test_tmpdir());
    snprintf(err, sizeof err, "%s/child.err", test_tmpdir());
    const char *argv[] = {"test_platform", "--child-output", NULL};
    int status = -1;
    CHECK(plat_run_redirect(self, argv, out, err, &status) == 0 && status == 3);
    char *o = test_read_file(out, NULL), *e = test_read_file(err, NULL);
    CHECK_MSG(o && strcmp(o, "to stdout\n") == 0, "stdout: '%s'", o ? o : "(none)");
    CHECK_MSG(e && strcmp(e, "to stderr\n") == 0, "stderr: '%s'", e ? e : "(none)");
    free(o);
    free(e);
    status = -1;   /* one file for both, as "> f 2>&1" */
    CHECK(plat_run_redirect(self, argv, out, out, &status) == 0 && status == 3);
    o = test_read_file(out, NULL);
    CHECK_MSG(o && strcmp(o, "to stdout\nto stderr\n") == 0, "both: '%s'", o ? o : "(none)");
    free(o);
    status = -1;   /* plat_run: standard error inherited */
    CHECK(plat_run(self, argv, out, &status) == 0 && status == 3);
    o = test_read_file(out, NULL);
    CHECK(o && strcmp(o, "to stdout\n") == 0);
    free(o);
    status = -1;   /* plat_run_usage: what the child used */
    plat_usage u = {-1.0, -1.0, -1};
    CHECK(plat_run_usage(self, argv, plat_null_device(), plat_null_device(), &status, &u) ==
              0 &&
          status == 3);
    CHECK_MSG(u.wall_s > 0 && u.cpu_s >= 0 && u.peak_kb >= 0, "usage: wall %g cpu %g peak %ld",
              u.wall_s, u.cpu_s, u.peak_kb);
    snprintf(want, sizeof want, "%s/no-such-program", test_tmpdir());
    CHECK(plat_run(want, argv, NULL, &status) == -1);
    CHECK(plat_run_usage(want, argv, NULL, NULL, &status, &u) == -1);
    snprintf(want, sizeof want, "%s/no/such/dir/out.txt", test_tmpdir());
    CHECK(plat_run_redirect(self, argv, want, NULL, &status) == -1); /* output not made */
}

/* With the reaper on, a commit over an existing file still replaces it at
 * once (the new content is there when commit returns), from two threads
 * at a time, past the reaper's queue of 64; a commit with no old file and
 * one over a folder's name (refused by rename) behave as without it; stop
 * waits, having closed every file it held (the threads are woken only
 * every 16 files: the 160 commits here leave some queued until the stop;
 * counted in /proc/self/fd where there is a reaper), and a second stop does
 * nothing. Where there is no reaper (not Linux) start says 0 and the same
 * holds. */
typedef struct reap_job {
    const char *dir;
    int id, bad;
} reap_job;

static void reap_worker(void *arg)
{
    reap_job *j = arg;
    char target[4300], tmp[4400], buf[64], want[64];
    for (int k = 0; k < 80; k++) {
        snprintf(target, sizeof target, "%s/out%d_%d.txt", j->dir, j->id, k % 5);
        FILE *f = plat_temp_create(target, tmp, sizeof tmp);
        if (!f) {
            j->bad++;
            continue;
        }
        snprintf(want, sizeof want, "run %d of %d", k, j->id);
        fputs(want, f);
        fclose(f);
        if (plat_temp_commit(tmp, target) != 0 || read_text(target, buf, sizeof buf) != 0 ||
            strcmp(buf, want) != 0)
            j->bad++;
    }
}

static void test_reaper(const char *root)
{
    char dir[4200];
    snprintf(dir, sizeof dir, "%s/reaper", root);
    CHECK(plat_mkdir_p(dir) == 0);
    int fds0 = count_entries("/proc/self/fd", ""); /* -1: no such folder */
    int on = plat_reaper_start();
    CHECK(on == 0 || on == 1);
    CHECK(plat_reaper_start() == on); /* started once */
    reap_job a = {dir, 1, 0}, b = {dir, 2, 0};
    plat_thread *t = NULL;
    CHECK(plat_thread_start(&t, reap_worker, &a) == 0);
    reap_worker(&b);
    if (t)
        plat_thread_join(t);
    CHECK_MSG(a.bad == 0 && b.bad == 0, "reaper: %d and %d commits went wrong", a.bad, b.bad);
    char folder[4300], tmp[4400];
    snprintf(folder, sizeof folder, "%s/afolder", dir);
    CHECK(plat_mkdir_p(folder) == 0);
    FILE *f = plat_temp_create(folder, tmp, sizeof tmp);
    CHECK(f != NULL);
    if (f) {
        fclose(f);
        CHECK(plat_temp_commit(tmp, folder) != 0); /* a folder is not replaced */
        plat_temp_discard(tmp);
    }
    plat_reaper_stop();
    plat_reaper_stop();
    int fds1 = count_entries("/proc/self/fd", "");
    /* only with a reaper: Windows has none, and under Wine /proc/self/fd is
     * Wine's own, which opens files as it likes */
    CHECK_MSG(!on || fds0 < 0 || fds1 == fds0,
              "reaper: %d files open before, %d after its stop", fds0, fds1);
    CHECK(count_entries(dir, "out") == 10);
    CHECK(count_entries(dir, "out1_0.txt.tmp-") == 0);
}

/* plat_copy_rest: the rest of a stream read partly (through its buffer)
 * appended to a stream written partly, by the kernel or by the caller's
 * loop when it cannot; the bytes must be the same either way. */
static void test_copy_rest(const char *root)
{
    char a[4200], b[4200];
    snprintf(a, sizeof a, "%s/copy_from.bin", root);
    snprintf(b, sizeof b, "%s/copy_to.bin", root);
    enum { N = 300000 };
    unsigned char *data = malloc(N), *got = malloc(N + 16);
    CHECK(data && got);
    if (!data || !got) {
        free(data);
        free(got);
        return;
    }
    for (size_t i = 0; i < N; i++)
        data[i] = (unsigned char)(i * 131u + (i >> 9));
    FILE *f = plat_fopen(a, "wb");
    CHECK(f && fwrite(data, 1, N, f) == N);
    if (f)
        fclose(f);
    FILE *in = plat_fopen(a, "rb"), *out = plat_fopen(b, "wb");
    CHECK(in && out);
    if (in && out) {
        unsigned char head[1000];
        CHECK(fread(head, 1, sizeof head, in) == sizeof head); /* buffered ahead */
        CHECK(fwrite("HEAD", 1, 4, out) == 4);
        int k = plat_copy_rest(in, out);
        CHECK_MSG(k == 0 || k == 1, "plat_copy_rest: %d", k);
        if (k == 1) { /* the caller's loop, as copy_spill has it */
            size_t n;
            while ((n = fread(got, 1, 65536, in)) > 0)
                CHECK(fwrite(got, 1, n, out) == n);
        }
        CHECK(fgetc(in) == EOF); /* the stream is at the end either way */
        CHECK(fwrite("TAIL", 1, 4, out) == 4);
    }
    if (in)
        fclose(in);
    if (out)
        fclose(out);
    f = plat_fopen(b, "rb");
    size_t n = f ? fread(got, 1, N + 16, f) : 0;
    if (f)
        fclose(f);
    size_t rest = N - 1000;
    CHECK_MSG(n == rest + 8, "copied file has %zu bytes, not %zu", n, rest + 8);
    CHECK(n == rest + 8 && memcmp(got, "HEAD", 4) == 0 &&
          memcmp(got + 4, data + 1000, rest) == 0 && memcmp(got + 4 + rest, "TAIL", 4) == 0);
    free(data);
    free(got);
    plat_remove(a);
    plat_remove(b);
}

int main(int argc, char **argv)
{
    if (argc == 2 && strcmp(argv[1], "--child-output") == 0) {
        plat_stdio_binary(); /* "\n" as written, as ofm does */
        fputs("to stdout\n", stdout);
        fflush(stdout);
        fputs("to stderr\n", stderr);
        return 3;
    }
    test_run_programs();
    test_glob();
    char root[4096];
    snprintf(root, sizeof root, "%s/platform", test_tmpdir());
    CHECK(plat_mkdir_p(root) == 0);
    test_files(root);
    test_threads();
    test_reaper(root);
    test_copy_rest(root);
    return test_finish();
}
