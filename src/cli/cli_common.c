/* cli_common.c — settings flags and output safety (see cli_common.h). */
/* realpath() is an XSI function in glibc */
#define _XOPEN_SOURCE 700
#include "cli/cli_common.h"

#include "cli/cli.h"

#include <errno.h>
#include <signal.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef PATH_MAX
#define PATH_MAX 4096
#endif

void cli_settings_begin(ofm_settings *over)
{
    ofm_settings_init(over);
}

/* "--name VALUE" or "--name=VALUE": the value, or NULL when argv[*i] is not
 * this flag. *missing is set when the flag is there but its value is not. */
static const char *flag_value(int argc, char **argv, int *i, const char *name,
                              int *missing)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return NULL;
    if (a[n] == '=')
        return a + n + 1;
    if (a[n] != '\0')
        return NULL;
    if (*i + 1 >= argc) {
        *missing = 1;
        return NULL;
    }
    return argv[++*i];
}

/* L|R|both|none into the two sides of a flag pair. */
static int set_sides(ofm_settings *s, const char *lname, const char *rname,
                     const char *flag, const char *v, ofm_error *err)
{
    int l, r;
    if (strcmp(v, "L") == 0 || strcmp(v, "l") == 0 || strcmp(v, "left") == 0)
        l = 1, r = 0;
    else if (strcmp(v, "R") == 0 || strcmp(v, "r") == 0 || strcmp(v, "right") == 0)
        l = 0, r = 1;
    else if (strcmp(v, "both") == 0)
        l = 1, r = 1;
    else if (strcmp(v, "none") == 0)
        l = 0, r = 0;
    else
        return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not L, R, both or none",
                             flag, v);
    ofm_settings_set(s, lname, l ? "1" : "0", NULL);
    ofm_settings_set(s, rname, r ? "1" : "0", NULL);
    return OFM_OK;
}

static int load_under(const char *path, ofm_settings *over, ofm_error *err)
{
    ofm_settings file;
    ofm_settings_init(&file);
    int rc = ofm_settings_load(path, &file, err);
    if (rc)
        return rc;
    ofm_settings_merge(&file, over); /* flags already given stay on top */
    *over = file;
    return OFM_OK;
}

int cli_settings_arg(int argc, char **argv, int *i, ofm_settings *over,
                     ofm_error *err)
{
    static const struct {
        const char *flag, *name, *value;
    } switches[] = {
        {"--no-replace4", "Replace4", "0"},
        {"--replace4", "Replace4", "1"},
        {"--single-tibia", "SingleTibia", "1"},
        {"--new-hindfoot-flat", "NewHindFootFlat", "1"},
        {"--new-hallux", "NewHallux", "1"},
        {"--gap-fill", "GapFill", "1"},
    };
    const char *a = argv[*i];
    if (strncmp(a, "--", 2) != 0)
        return 0;
    for (size_t k = 0; k < sizeof switches / sizeof switches[0]; k++)
        if (strcmp(a, switches[k].flag) == 0) {
            if (ofm_settings_set(over, switches[k].name, switches[k].value, err))
                return -1;
            return 1;
        }
    int missing = 0, start = *i;
    const char *v;
    if ((v = flag_value(argc, argv, i, "--settings", &missing))) {
        return load_under(v, over, err) ? -1 : 1;
    } else if ((v = flag_value(argc, argv, i, "--version", &missing))) {
        if (strcmp(v, "1.0") != 0 && strcmp(v, "1.1") != 0) {
            ofm_error_set(err, OFM_EUSAGE, "--version: '%s' is not 1.0 or 1.1", v);
            return -1;
        }
        ofm_settings_set(over, "version", v, NULL);
        return 1;
    } else if ((v = flag_value(argc, argv, i, "--set", &missing))) {
        const char *eq = strchr(v, '=');
        char name[64];
        if (!eq || eq == v || (size_t)(eq - v) >= sizeof name) {
            ofm_error_set(err, OFM_EUSAGE, "--set: expected NAME=VALUE, got '%s'", v);
            return -1;
        }
        memcpy(name, v, (size_t)(eq - v));
        name[eq - v] = '\0';
        if (ofm_settings_set(over, name, eq + 1, err) != 0) {
            ofm_error_prefix(err, "--set: ");
            return -1;
        }
        return 1;
    } else if ((v = flag_value(argc, argv, i, "--hindfoot-flat", &missing))) {
        return set_sides(over, "LHindFootFlat", "RHindFootFlat", "--hindfoot-flat",
                         v, err) ? -1 : 1;
    } else if ((v = flag_value(argc, argv, i, "--use-floor-ff", &missing))) {
        return set_sides(over, "LUseFloorFF", "RUseFloorFF", "--use-floor-ff", v,
                         err) ? -1 : 1;
    } else if ((v = flag_value(argc, argv, i, "--marker-diameter", &missing))) {
        char *end;
        double d = strtod(v, &end);
        if (end == v || *end || !(d > 0.0 && d < 1000.0)) {
            ofm_error_set(err, OFM_EUSAGE,
                          "--marker-diameter: '%s' is not a diameter in mm", v);
            return -1;
        }
        ofm_settings_set(over, "MarkerDiameter", v, NULL);
        return 1;
    }
    if (missing) {
        ofm_error_set(err, OFM_EUSAGE, "%s needs a value", argv[start]);
        return -1;
    }
    return 0;
}

int cli_settings_end(ofm_settings *over, ofm_error *err)
{
    (void)over;
    ofm_error_clear(err);
    return OFM_OK;
}

void cli_dynamic_settings(const ofm_c3d *c, const ofm_calib *cal,
                          const ofm_settings *over, ofm_settings *out)
{
    ofm_settings_init(out);
    if (c)
        ofm_settings_from_c3d(c, out);
    if (cal)
        ofm_settings_merge(out, &cal->settings);
    if (over)
        ofm_settings_merge(out, over);
}

void cli_settings_usage(FILE *f)
{
    fputs("settings options (command line > --settings file > the C3D's PROCESSING\n"
          "group; names and units: docs/settings.md):\n"
          "  --settings FILE           openOFM settings.yml (subject_params:,\n"
          "                            processing:)\n"
          "  --version 1.0|1.1         model version (default 1.0, Vicon's plug-in)\n"
          "  --set NAME=VALUE          any subject value or option by its PROCESSING\n"
          "                            name, e.g. --set RKneeWidth=87, repeatable\n"
          "  --marker-diameter MM      MarkerDiameter\n"
          "  --hindfoot-flat L|R|both|none   L/RHindFootFlat\n"
          "  --use-floor-ff L|R|both|none    L/RUseFloorFF\n"
          "  --no-replace4, --replace4 REPLACE4 cluster smoothing off / on\n"
          "  --single-tibia            v1.1 single tibia segment\n"
          "  --new-hindfoot-flat       v1.1 hindfoot-flat definition\n"
          "  --new-hallux              v1.1 hallux definition\n"
          "  --gap-fill                fill missing cluster markers by a rigid fit\n",
          f);
}

/* ---- output safety -------------------------------------------------------- */

/* Canonical form of a path that may not exist yet: realpath of its folder
 * plus its base name. 0 on success. */
static int canonical(const char *p, char *out, size_t size)
{
    char dir[PATH_MAX], real[PATH_MAX];
    const char *slash = strrchr(p, '/');
    const char *base = slash ? slash + 1 : p;
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == p)
        snprintf(dir, sizeof dir, "/");
    else
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - p), p);
    if (!realpath(dir, real))
        return -1;
    if (!*base || strcmp(base, ".") == 0 || strcmp(base, "..") == 0)
        return -1;
    if ((size_t)snprintf(out, size, "%s/%s", strcmp(real, "/") ? real : "", base) >= size)
        return -1;
    return 0;
}

int cli_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    int ea = stat(a, &sa) == 0, eb = stat(b, &sb) == 0;
    if (ea && eb)
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    if (ea != eb)
        return 0; /* one exists, the other does not */
    char ca[PATH_MAX + 256], cb[PATH_MAX + 256];
    if (canonical(a, ca, sizeof ca) == 0 && canonical(b, cb, sizeof cb) == 0)
        return strcmp(ca, cb) == 0;
    return strcmp(a, b) == 0;
}

/* 0 when the folder that will hold path exists and can take a new file. */
static int folder_writable(const char *path, char *dir, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, size, ".");
    else if (slash == path)
        snprintf(dir, size, "/");
    else
        snprintf(dir, size, "%.*s", (int)(slash - path), path);
    return access(dir, W_OK | X_OK);
}

int cli_check_outputs(const char *cmd, const char *const *outs, size_t nouts,
                      const char *const *ins, size_t nins)
{
    for (size_t o = 0; o < nouts; o++) {
        struct stat st;
        char dir[PATH_MAX];
        if (!outs[o] || strcmp(outs[o], "-") == 0)
            continue;
        /* every output's folder is checked before the first is written, so
         * a bad later path does not leave the earlier outputs behind */
        if (folder_writable(outs[o], dir, sizeof dir) != 0)
            return cli_fail(cmd, OFM_EIO, "cannot write %s: folder %s: %s",
                            outs[o], dir, strerror(errno));
        if (stat(outs[o], &st) == 0 && S_ISDIR(st.st_mode))
            return cli_fail(cmd, OFM_EUSAGE, "refusing to write %s: it is a folder",
                            outs[o]);
        for (size_t k = 0; k < nins; k++)
            if (ins[k] && cli_same_file(outs[o], ins[k]))
                return cli_fail(cmd, OFM_EUSAGE,
                                "refusing to write %s: it is the same file as "
                                "input %s", outs[o], ins[k]);
        for (size_t k = o + 1; k < nouts; k++)
            if (outs[k] && cli_same_file(outs[o], outs[k]))
                return cli_fail(cmd, OFM_EUSAGE,
                                "refusing to write %s twice: outputs %s and %s "
                                "are the same file", outs[o], outs[o], outs[k]);
    }
    return OFM_OK;
}

/* ---- calibration input ---------------------------------------------------- */

int cli_read_calib(const char *path, ofm_calib **out, ofm_error *err)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return ofm_error_set(err, OFM_EIO, "%s: cannot open: %s", path,
                             strerror(errno));
    unsigned char head[2] = {0, 0};
    size_t n = fread(head, 1, 2, f);
    fclose(f);
    /* a C3D header: word 1 is the parameter block, byte 2 the key 0x50 */
    if (n == 2 && head[1] == 0x50 && head[0] != '#') {
        ofm_c3d *c = NULL;
        int rc = ofm_c3d_read(path, &c, err);
        if (rc)
            return rc;
        rc = ofm_calib_from_c3d(c, path, out, err);
        ofm_c3d_free(c);
        return rc;
    }
    return ofm_calib_read(path, out, err);
}

void cli_signals_hold(cli_signals *s)
{
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    sigprocmask(SIG_BLOCK, &set, &s->saved);
}

void cli_signals_release(const cli_signals *s)
{
    sigprocmask(SIG_SETMASK, &s->saved, NULL);
}

void cli_quality_warnings(const char *cmd, const char *path,
                          const ofm_quality *q, int replace4)
{
    char line[1024];
    for (size_t i = 0; q && i < q->nentries; i++)
        if (ofm_quality_warning(q, i, replace4 != 0, line, sizeof line))
            fprintf(stderr, "ofm %s: warning: %s: %s\n", cmd, path, line);
}
