/* cli_common.c — settings flags and output safety (see cli_common.h). */
#include "cli/cli_common.h"
#include "util/paths.h"

#include "cli/cli.h"
#include "ofm/capi.h"
#include "ofm/forceplate.h"
#include "ofm/process.h"
#include "c3d/c3d_file.h"
#include "platform/platform.h"
#include "util/text.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define CLI_PATH_MAX 4096

enum {
    S_SETTINGS = CLI_SETTINGS_ID, S_MODEL, S_SET, S_HINDFOOT_FLAT, S_USE_FLOOR_FF,
    S_MARKER_DIAMETER, S_NO_REPLACE4, S_REPLACE4, S_SINGLE_TIBIA,
    S_NEW_HINDFOOT_FLAT, S_NEW_HALLUX, S_GAP_FILL, S_SUBJECT, S_PLUGIN,
    S_VICON_RERUNS, S_NO_GAP_FILL, S_PIG, S_PIG_MARKER_DIAMETER, S_PIG_FLAT_FOOT,
    S_KINETICS, S_PLATES
};

const cli_opt cli_settings_opts[] = {
    {"settings", 0, CLI_VALUE, S_SETTINGS},
    {"subject", 0, CLI_VALUE, S_SUBJECT},
    {"model", 0, CLI_VALUE, S_MODEL},
    {"set", 0, CLI_VALUE, S_SET},
    {"hindfoot-flat", 0, CLI_VALUE, S_HINDFOOT_FLAT},
    {"use-floor-ff", 0, CLI_VALUE, S_USE_FLOOR_FF},
    {"marker-diameter", 0, CLI_VALUE, S_MARKER_DIAMETER},
    {"no-replace4", 0, CLI_FLAG, S_NO_REPLACE4},
    {"replace4", 0, CLI_FLAG, S_REPLACE4},
    {"single-tibia", 0, CLI_FLAG, S_SINGLE_TIBIA},
    {"new-hindfoot-flat", 0, CLI_FLAG, S_NEW_HINDFOOT_FLAT},
    {"new-hallux", 0, CLI_FLAG, S_NEW_HALLUX},
    {"gap-fill", 0, CLI_OPTIONAL, S_GAP_FILL},
    {"no-gap-fill", 0, CLI_FLAG, S_NO_GAP_FILL},
    {"plugin", 0, CLI_VALUE, S_PLUGIN},
    {"vicon-reruns", 0, CLI_VALUE, S_VICON_RERUNS},
    {"pig", 0, CLI_VALUE, S_PIG},
    {"pig-marker-diameter", 0, CLI_VALUE, S_PIG_MARKER_DIAMETER},
    {"pig-flat-foot", 0, CLI_VALUE, S_PIG_FLAT_FOOT},
    {"kinetics", 0, CLI_VALUE, S_KINETICS},
    {"plates", 0, CLI_VALUE, S_PLATES},
};
const size_t cli_settings_nopts = sizeof cli_settings_opts / sizeof cli_settings_opts[0];

void cli_settings_state_init(cli_settings_state *st)
{
    ofm_settings_init(&st->flags);
    ofm_settings_init(&st->files);
    ofm_settings_init(&st->subject);
}

void cli_settings_resolve(const cli_settings_state *st, ofm_settings *out)
{
    *out = st->subject;
    ofm_settings_merge(out, &st->files);
    ofm_settings_merge(out, &st->flags);
}

int cli_settings_option(cli_settings_state *st, const char *cmd, int id,
                        const char *name, const char *v, const char **file,
                        ofm_error *err)
{
    static const struct {
        int id;
        const char *name, *value;
    } switches[] = {
        {S_NO_REPLACE4, "Replace4", "0"},
        {S_REPLACE4, "Replace4", "1"},
        {S_SINGLE_TIBIA, "SingleTibia", "1"},
        {S_NEW_HINDFOOT_FLAT, "NewHindFootFlat", "1"},
        {S_NEW_HALLUX, "NewHallux", "1"},
        {S_NO_GAP_FILL, "GapFill", "none"},
    };
    ofm_settings *over = &st->flags;
    *file = NULL;
    for (size_t k = 0; k < sizeof switches / sizeof switches[0]; k++)
        if (id == switches[k].id)
            return ofm_settings_set(over, switches[k].name, switches[k].value, err);
    switch (id) {
    case S_GAP_FILL: /* --gap-fill = auto; --gap-fill=auto|rigid|none */
        if (v && !ofm_text_eq_nocase(v, "auto") && !ofm_text_eq_nocase(v, "rigid") &&
            !ofm_text_eq_nocase(v, "none"))
            return ofm_error_set(err, OFM_EUSAGE,
                                 "%s: '%s' is not auto, rigid or none", name, v);
        return ofm_settings_set(over, "GapFill", v ? v : "auto", err);
    case S_SETTINGS: {
        ofm_settings f;
        char note[512];
        ofm_settings_init(&f);
        int rc = ofm_settings_load_noted(v, &f, note, sizeof note, err);
        if (rc)
            return rc;
        if (note[0])
            cli_eprintf("ofm %s: note: %s: not used by the model: %s\n", cmd, v, note);
        ofm_settings_merge(&st->files, &f); /* a later file wins */
        *file = v;
        return OFM_OK;
    }
    case S_SUBJECT: {
        char note[1024];
        int rc = ofm_settings_load_subject(v, &st->subject, note, sizeof note, err);
        if (rc)
            return rc;
        if (note[0]) /* once per file, not per trial */
            cli_eprintf("ofm %s: note: %s: %s\n", cmd, v, note);
        *file = v;
        return OFM_OK;
    }
    case S_MODEL:
        if (strcmp(v, "1.0") != 0 && strcmp(v, "1.1") != 0)
            return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not 1.0 or 1.1", name, v);
        return ofm_settings_set(over, "version", v, err);
    case S_SET: {
        const char *eq = strchr(v, '=');
        char key[64];
        if (!eq || eq == v || (size_t)(eq - v) >= sizeof key)
            return ofm_error_set(err, OFM_EUSAGE, "%s: expected NAME=VALUE, got '%s'",
                                 name, v);
        memcpy(key, v, (size_t)(eq - v));
        key[eq - v] = '\0';
        int rc = ofm_settings_set(over, key, eq + 1, err);
        if (rc)
            ofm_error_prefix(err, "%s: ", name);
        return rc;
    }
    case S_HINDFOOT_FLAT:
        return ofm_settings_set_sides(over, "HindFootFlat", v, name, err);
    case S_USE_FLOOR_FF:
        return ofm_settings_set_sides(over, "UseFloorFF", v, name, err);
    case S_PLUGIN:
    case S_VICON_RERUNS: {
        int rc = ofm_settings_set(over, id == S_PLUGIN ? "Plugin" : "ViconReruns",
                                  v, err);
        if (rc)
            ofm_error_prefix(err, "%s: ", name);
        return rc;
    }
    case S_MARKER_DIAMETER:
    case S_PIG_MARKER_DIAMETER: {
        char *end;
        double d = strtod(v, &end);
        if (end == v || *end || !(d > 0.0 && d < (id == S_PIG_MARKER_DIAMETER ? 100.0 : 1000.0)))
            return ofm_error_set(err, OFM_EUSAGE,
                                 "%s: '%s' is not a diameter in mm", name, v);
        return ofm_settings_set(over, id == S_PIG_MARKER_DIAMETER ? "PiGMarkerDiameter"
                                                                : "MarkerDiameter",
                                v, err);
    }
    case S_PIG:
        if (ofm_pig_mode_parse(v) < 0)
            return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not on, off, only or auto",
                                 name, v);
        return ofm_settings_set(over, "PiG", v, err);
    case S_PIG_FLAT_FOOT:
        return ofm_settings_set_sides(over, "FlatFoot", v, name, err);
    case S_KINETICS:
        if (ofm_kinetics_mode_parse(v) < 0)
            return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not on, off or auto", name, v);
        return ofm_settings_set(over, "Kinetics", v, err);
    case S_PLATES: {
        unsigned mask[2]; /* the syntax here, the plates once the trial is read */
        if (ofm_fp_assignment_parse(v, 0, mask, err) != OFM_OK) {
            ofm_error_prefix(err, "%s: ", name);
            return OFM_EUSAGE;
        }
        return ofm_settings_set(over, "ForcePlates", v, err);
    }
    }
    return ofm_error_set(err, OFM_EUSAGE, "%s: not a settings option", name);
}

void cli_dynamic_settings(const ofm_c3d *c, const ofm_calib *cal,
                          const ofm_settings *over, ofm_settings *out)
{
    ofm_dynamic_settings(c, cal, over, out);
}

const char *cli_fmt_num(char *buf, double x, int decimals)
{
    if (!isfinite(x))
        snprintf(buf, CLI_NUM_SIZE, "-");
    else if (x == 0.0)
        snprintf(buf, CLI_NUM_SIZE, "0");
    else if (fabs(x) < 0.01)
        snprintf(buf, CLI_NUM_SIZE, "%.3e", x);
    else
        snprintf(buf, CLI_NUM_SIZE, "%.*f", decimals, x);
    return buf;
}

/* path without its last component into out ("a/b/c" -> "a/b"); 0 when
 * nothing is left. */
static int parent_of(const char *path, char *out, size_t size)
{
    size_t n = strlen(path);
    while (n > 1 && plat_path_is_sep(path[n - 1]))
        n--;
    while (n > 0 && !plat_path_is_sep(path[n - 1]))
        n--;
    while (n > 1 && plat_path_is_sep(path[n - 1]))
        n--;
    if (n == 0 || n >= size)
        return 0;
    memcpy(out, path, n);
    out[n] = '\0';
    return 1;
}

int cli_make_dirs(const char *path, int *made)
{
    char p[4096];
    *made = 0;
    if (snprintf(p, sizeof p, "%s", path) >= (int)sizeof p) {
        errno = ENAMETOOLONG;
        return -1;
    }
    for (;;) {
        plat_stat st;
        if (plat_stat_path(p, &st) != 0 || st.kind != PLAT_MISSING)
            break;
        ++*made;
        char up[4096];
        if (!parent_of(p, up, sizeof up))
            break;
        memcpy(p, up, strlen(up) + 1);
    }
    return plat_mkdir_p(path);
}

/* rmdir every empty folder under dir, depth first (files are kept). */
static void remove_empty_tree(const char *dir, int depth)
{
    plat_dir *d = depth < 64 ? plat_dir_open(dir) : NULL;
    if (!d)
        return;
    char names[64][256];
    size_t n = 0;
    const char *e;
    while ((e = plat_dir_next(d)) != NULL && n < 64)
        if (strlen(e) < sizeof names[0])
            memcpy(names[n++], e, strlen(e) + 1);
    plat_dir_close(d);
    for (size_t i = 0; i < n; i++) {
        char sub[4400];
        plat_stat st;
        if (snprintf(sub, sizeof sub, "%s/%s", dir, names[i]) >= (int)sizeof sub)
            continue;
        if (plat_stat_path(sub, &st) == 0 && st.kind == PLAT_DIR) {
            remove_empty_tree(sub, depth + 1);
            plat_rmdir(sub);
        }
    }
}

void cli_unmake_dirs(const char *path, int made)
{
    char p[4096];
    if (made <= 0 || snprintf(p, sizeof p, "%s", path) >= (int)sizeof p)
        return;
    remove_empty_tree(p, 0);
    for (int i = 0; i < made; i++) {
        if (plat_rmdir(p) != 0)
            return;
        char up[4096];
        if (!parent_of(p, up, sizeof up))
            return;
        memcpy(p, up, strlen(up) + 1);
    }
}

void cli_settings_usage(FILE *f)
{
    fputs("settings options (command line > --settings files > --subject file >\n"
          "the C3D's PROCESSING group; names and units: docs/settings.md):\n"
          "  --settings FILE           openOFM settings.yml (subject_params:,\n"
          "                            processing:); repeatable, a later file wins\n"
          "  --subject FILE            Vicon subject file: .mp ($Name = value) or\n"
          "                            .vsk (Nexus), under --settings files and flags\n"
          "  --model 1.0|1.1           model version (default 1.0, Vicon's plug-in);\n"
          "                            --version 1.0|1.1 is an alias\n"
          "  --set NAME=VALUE          any subject value or option by its PROCESSING\n"
          "                            name, e.g. --set RKneeWidth=87, repeatable\n"
          "  --marker-diameter MM      MarkerDiameter\n"
          "  --hindfoot-flat L|R|both|none   L/RHindFootFlat\n"
          "  --use-floor-ff L|R|both|none    L/RUseFloorFF\n"
          "  --no-replace4, --replace4 REPLACE4 cluster smoothing off / on\n"
          "  --single-tibia            v1.1 single tibia segment\n"
          "  --new-hindfoot-flat       v1.1 hindfoot-flat definition\n"
          "  --new-hallux              v1.1 hallux definition\n"
          "  --gap-fill[=auto|rigid|none]  fill marker gaps before the model:\n"
          "                            auto (--gap-fill alone) learns from the rest\n"
          "                            of the trial and leaves a gap it cannot fill\n"
          "                            well missing; rigid: the cluster's rigid fit;\n"
          "                            default none (v1.0: REPLACE4 as Vicon; v1.1:\n"
          "                            missing outputs); --no-gap-fill = none\n"
          "  --plugin 2020|legacy|auto Vicon OFM plug-in whose rules v1.0 follows:\n"
          "                            legacy = the older one (Nexus 2.2.3 archives);\n"
          "                            auto (default): from the files' parameters\n"
          "  --vicon-reruns K|auto     legacy: rebuild the heel of K runs of Vicon's\n"
          "                            pipeline (auto: the count the trial's HE1\n"
          "                            shows); default 1, the model as it should be\n"
          "Plug-in Gait (its lower body beside the OFM, docs/model-pig.md):\n"
          "  --pig on|off|only|auto    run it too (on), not (off), alone (only), or\n"
          "                            when the markers and values are there (auto,\n"
          "                            the default)\n"
          "  --pig-marker-diameter MM  PiGMarkerDiameter: the diameter PiG's pipeline\n"
          "                            used (not the OFM's MarkerDiameter); default:\n"
          "                            SEG:MARKER_DIAMETER, PROCESSING:MarkerDiameter,\n"
          "                            else 14\n"
          "  --pig-flat-foot L|R|both|none   L/RFlatFoot (static trial)\n"
          "  --kinetics on|off|auto    Plug-in Gait kinetics (docs/kinetics.md): auto\n"
          "                            (default) when PiG runs, the trial has force\n"
          "                            plates and Bodymass is known\n"
          "  --plates L=1,R=2+4        the force plates of each foot (1-based, '-'\n"
          "                            none) instead of the automatic assignment\n",
          f);
}

/* ---- output safety -------------------------------------------------------- */

int cli_same_file(const char *a, const char *b)
{
    return ofm_same_path(a, b);
}

/* 0 when the folder that will hold path exists and can take a new file. */
static int folder_writable(const char *path, char *dir, size_t size)
{
    ofm_path_dir(path, dir, size);
    errno = 0;
    if (plat_dir_writable(dir))
        return 0;
    if (!errno)
        errno = ENOTDIR;
    return -1;
}

int cli_check_outputs(const char *cmd, const char *const *outs, size_t nouts,
                      const char *const *ins, size_t nins)
{
    for (size_t o = 0; o < nouts; o++) {
        plat_stat st;
        char dir[CLI_PATH_MAX];
        if (!outs[o] || strcmp(outs[o], "-") == 0)
            continue;
        /* every output's folder is checked before the first is written, so
         * a bad later path does not leave the earlier outputs behind */
        if (folder_writable(outs[o], dir, sizeof dir) != 0)
            return cli_fail(cmd, OFM_EIO, "cannot write %s: folder %s: %s",
                            outs[o], dir, strerror(errno));
        if (plat_stat_path(outs[o], &st) == 0 && st.kind == PLAT_DIR)
            return cli_fail(cmd, OFM_EUSAGE, "refusing to write %s: it is a folder",
                            outs[o]);
        /* a FIFO, device node or socket is never replaced (as root,
         * -o /dev/null must not become a regular file) */
        if (st.kind == PLAT_OTHER)
            return cli_fail(cmd, OFM_EUSAGE,
                            "refusing to write %s: not a regular file (a FIFO, "
                            "device or socket is never replaced)", outs[o]);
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
    FILE *f;
    size_t size;
    int orc = ofm_input_open(path, "calibration", &f, &size, err); /* regular only */
    if (orc)
        return orc;
    unsigned char head[2] = {0, 0};
    size_t n = fread(head, 1, 2, f);
    fclose(f);
    /* a C3D header: word 1 is the parameter block, byte 2 the key 0x50 */
    if (n == 2 && head[1] == 0x50 && head[0] != '#') {
        ofm_c3d *c = NULL;
        int rc = ofm_c3d_read(path, &c, err);
        if (rc)
            return rc;
        rc = ofm_session_calib_from_c3d(c, path, out, err);
        ofm_c3d_free(c);
        return rc;
    }
    return ofm_calib_read(path, out, err);
}

void cli_quality_warnings(const char *cmd, const char *path,
                          const ofm_quality *q, int replace4)
{
    char line[1024];
    if (q && q->nframes && q->valid_frames == 0)
        return; /* no frame valid: the trial's one error says it, not each output */
    for (size_t i = 0; q && i < q->nentries; i++)
        if (ofm_quality_warning(q, i, replace4 != 0, line, sizeof line))
            cli_eprintf("ofm %s: warning: %s: %s\n", cmd, path, line);
}

/* ---- events of the walking trial ---------------------------------------- */

int cli_events_option(const char *cmd, const char *name, const char *value,
                      ofm_events_mode *mode)
{
    if (ofm_events_mode_parse(value, mode) != 0)
        return cli_fail(cmd, OFM_EUSAGE, "%s is keep, detect or none, not '%s'", name, value);
    return 0;
}

int cli_trial_events(ofm_c3d *c, ofm_events_mode mode, char *msg, size_t msgsize,
                     size_t *ndetected, ofm_error *err)
{
    size_t kept = 0, det = 0;
    ofm_detect_info info;
    msg[0] = '\0';
    int rc = ofm_events_prepare(c, mode, &kept, &det, &info, err);
    if (ndetected)
        *ndetected = rc ? 0 : det;
    if (rc)
        return rc;
    if (det && kept)
        snprintf(msg, msgsize, "kept the trial's %zu events; detected %zu for the side "
                 "without any (%zu from force plates, %zu from markers)", kept, det,
                 info.nforce, info.nkinematic);
    else if (det)
        snprintf(msg, msgsize, "%s: detected %zu (%zu from force plates, %zu from markers)",
                 mode == OFM_EVENTS_DETECT ? "--events detect" : "no events in the trial",
                 det, info.nforce, info.nkinematic);
    else if (!kept && mode != OFM_EVENTS_NONE && mode != OFM_EVENTS_KEEP)
        snprintf(msg, msgsize, "no events in the trial and none detected%s%.400s%s",
                 info.note[0] ? " (" : "", info.note, info.note[0] ? ")" : "");
    else if (kept && mode == OFM_EVENTS_DEFAULT && info.note[0])
        snprintf(msg, msgsize, "kept the trial's %zu events; %.400s", kept, info.note);
    return 0;
}
