/* main.c — `ofm` entry point: dispatch to the sub-commands of cli.h. */
#include "cli/cli.h"
#include "cli/cli_opt.h"

#include "ofm/error.h"
#include "platform/platform.h"
#include "util/text.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"static", cmd_static, "calibrate a static trial"},
    {"dynamic", cmd_dynamic, "process a walking trial with a calibration"},
    {"process", cmd_process, "static + dynamic in one step"},
    {"demo", cmd_demo, "make a synthetic trial with known angles and process it"},
    {"validate", cmd_validate, "compare v1.0 with Vicon over a folder of subjects"},
    {"compare", cmd_compare, "per-channel RMSE between two processed trials"},
    {"plot", cmd_plot, "plot the OFM angles of a processed trial (SVG/PNG)"},
    {"batch", cmd_batch, "process every walking trial of a session tree"},
    {"events", cmd_events, "read, detect and write foot strike and foot off"},
    {"cycles", cmd_cycles, "gait cycles of processed trials, time-normalised (CSV)"},
    {"norms", cmd_norms, "build a normative band from control trials"},
    {"report", cmd_report, "the clinical foot report of a session (HTML)"},
    {"c3d", cmd_c3d, "inspect, export or copy a C3D file"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: ofm <command> [options]   (ofm help <command> for more)\n"
               "       ofm --version\n\n"
               "Oxford Foot Model, v1.0 (Vicon plug-in) and v1.1 (as published).\n\n"
               "commands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-9s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\nexit status: 0 ok, 2 usage, 3 i/o, 4 bad file format, "
               "5 model (missing marker or subject value), 6 out of memory\n");
}

/* The message is shown through ofm_text_fputs: it names files, labels and
 * parameters taken from the user's files, whose bytes could otherwise
 * drive the terminal (ESC / OSC sequences). A message longer than the
 * buffer is cut. */
int cli_fail(const char *cmd, int code, const char *fmt, ...)
{
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    cli_eprintf("ofm %s: %s\n", cmd, msg);
    return code;
}

/* Like fprintf(stderr, ...), with every line of the text shown through
 * ofm_text_escape (newlines kept): warnings and notes quote file names,
 * labels and values from the user's files. The text goes out in one write
 * (stderr is unbuffered). A text longer than the buffer is cut. */
int cli_eprintf(const char *fmt, ...)
{
    char msg[4096];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    char out[4 * sizeof msg]; /* an escape is 4 bytes for 1 */
    size_t len = 0;
    char *line = msg;
    for (char *nl;; line = nl + 1) {
        nl = strchr(line, '\n');
        if (nl)
            *nl = '\0';
        size_t k = ofm_text_escape(out + len, sizeof out - len, line);
        len += k < sizeof out - len ? k : strlen(out + len); /* cut */
        if (!nl)
            break;
        if (len + 1 < sizeof out)
            out[len++] = '\n';
    }
    fwrite(out, 1, len, stderr);
    return n;
}

int cli_is_help(const char *arg)
{
    return arg && (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0);
}

/* Everything a command printed must have reached standard output: a full
 * disk, a closed pipe's EPIPE aside (SIGPIPE ends us first) or /dev/full
 * turns a successful run into exit 3. The one place every command ends. */
static int finish_stdout(const char *cmd, int rc)
{
    int bad = ferror(stdout) != 0, e = 0;
    errno = 0;
    if (fflush(stdout) != 0)
        bad = 1;
    e = errno;
    if (fclose(stdout) != 0) {
        bad = 1;
        if (!e)
            e = errno;
    }
    if (!bad)
        return rc;
    fprintf(stderr, "ofm%s%s: error writing to standard output%s%s\n",
            cmd ? " " : "", cmd ? cmd : "", e ? ": " : "", e ? strerror(e) : "");
    return rc ? rc : OFM_EIO;
}

static int dispatch(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return OFM_EUSAGE;
    }
    if (strcmp(argv[1], "help") == 0 && argc >= 3) {
        /* ofm help CMD [SUB]: CMD's help, as ofm CMD [SUB] --help */
        char *args[8];
        int n = 0;
        for (int i = 2; i < argc && n < 6; i++)
            args[n++] = argv[i];
        args[n++] = "--help";
        args[n] = NULL;
        for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
            if (strcmp(argv[2], commands[i].name) == 0)
                return commands[i].run(n, args);
        fprintf(stderr, "ofm help: unknown command '%s'\n", argv[2]);
        usage(stderr);
        return OFM_EUSAGE;
    }
    if (cli_is_help(argv[1]) || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "version") == 0) {
        cli_print_version();
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "ofm: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return OFM_EUSAGE;
}

int main(int argc, char **argv)
{
    plat_heap_keep(); /* freed memory is reused, not faulted in again */
    argv = plat_utf8_argv(argc, argv); /* Windows: UTF-8 file names */
    plat_signals_install(); /* a signal removes the temporary outputs */
    plat_stdio_binary();    /* Windows: "\n", not "\r\n", on stdout */
    int rc = dispatch(argc, argv);
    return finish_stdout(argc >= 2 && argv[1][0] != '-' ? argv[1] : NULL, rc);
}
