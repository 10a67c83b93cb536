/*
 * cli_demo.c — `ofm demo [DIR] [--direction D] [--noise MM] [--seed N]
 * [--cycles N] [--version 1.0|1.1|both]`: make the synthetic static and
 * walking trials of ofm/synth.h, write them as C3D, read them back like any
 * session, calibrate and process them with v1.1 and v1.0, write the
 * processed C3D and CSV files, and print how far the recovered angles are
 * from the imposed ones and how far v1.0 is from v1.1.
 *
 * Without DIR everything is written into a fresh temporary folder beside
 * ./ofm-demo and then renamed into ./ofm-demo file by file, so an
 * interrupted run leaves no half-written demo and a rerun replaces only the
 * demo's own files. Needs no shared data: this is the first command to try.
 */
#include "cli/cli.h"
#include "cli/cli_common.h"
#include "cli/cli_opt.h"

#include "ofm/c3d.h"
#include "ofm/cycles.h"
#include "ofm/error.h"
#include "ofm/gait.h"
#include "ofm/kinetics.h"
#include "ofm/model.h"
#include "ofm/pig.h"
#include "ofm/process.h"
#include "ofm/report.h"
#include "ofm/synth.h"
#include "platform/platform.h"
#include "util/outfile.h"
#include "util/text.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEFAULT_DIR "ofm-demo"

/* The synthetic walk's plates: plate 1 under the left foot's first whole
 * stance, plate 2 under the right's (docs/synthetic.md). */
#define DEMO_PLATES "L=1,R=2"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: ofm demo [DIR] [--direction +X|-X|+Y|-Y] [--noise MM] [--seed N]\n"
            "                [--cycles N] [--model 1.0|1.1|both] [--pig on|off]\n\n"
            "Build a synthetic subject whose joint angles are known (docs/synthetic.md),\n"
            "write static.c3d and dynamic.c3d, process them with OFM v1.1 and v1.0 and\n"
            "print max |recovered - imposed| per joint and the v1.0 - v1.1 differences,\n"
            "and Plug-in Gait's angles and kinetics (the walk has two force plates)\n"
            "against the imposed ones.\n"
            "Outputs: static.c3d, dynamic.c3d, imposed.csv, dynamic-v1.1.c3d/.csv,\n"
            "dynamic-v1.0.c3d/.csv (the OFM, Plug-in Gait's angles, bones and kinetics,\n"
            "as ofm process writes them), cycles and the clinical report of each\n"
            "version in DIR (default ./" DEFAULT_DIR ").\n\n"
            "options:\n"
            "  --direction D   lab walking direction (default +X)\n"
            "  --noise MM      Gaussian marker noise, sigma in mm (default 0)\n"
            "  --seed N        noise seed (default 1)\n"
            "  --cycles N      strides, 1-63 (default 3)\n"
            "  --model V       1.0, 1.1 or both (default both); --version V is an alias\n"
            "  --pig on|off    Plug-in Gait in the outputs and reports (default on; off:\n"
            "                  the OFM alone, as ofm process --pig off)\n"
            "  --force         write into a folder that holds other files (replacing\n"
            "                  its static.c3d, dynamic.c3d, ...); without it DIR must\n"
            "                  be new, empty or an earlier demo's\n"
            "  -h, --help      this help\n"
            "  --version       the program's version\n");
}

/* Everything the demo writes; STAMP marks a folder as the demo's own. */
#define STAMP ".ofm-demo"
static const char *const FILES[] = {"static.c3d",       "dynamic.c3d",      "imposed.csv",
                                    "dynamic-v1.1.c3d", "dynamic-v1.1.csv", "dynamic-v1.0.c3d",
                                    "dynamic-v1.0.csv", "cycles-v1.1.csv",  "report-v1.1.html",
                                    "cycles-v1.0.csv",  "report-v1.0.html", STAMP,
                                    "dynamic_processed.c3d"};
#define NFILES (sizeof FILES / sizeof FILES[0])

static int is_demo_file(const char *name)
{
    for (size_t i = 0; i < NFILES; i++)
        if (strcmp(name, FILES[i]) == 0)
            return 1;
    return 0;
}

/* May the demo write its files into dir? Yes when it does not exist, is
 * empty, or an earlier demo made it (its stamp: the demo's files there are
 * the demo's, anything else is left alone): a lab's own static.c3d and
 * dynamic.c3d are never replaced without --force. 0, or the exit status
 * after the message. */
static int check_folder(const char *dir, int force)
{
    plat_stat st;
    if (plat_stat_path(dir, &st) != 0)
        return cli_fail("demo", OFM_EIO, "%s: %s", dir, strerror(errno));
    if (st.kind == PLAT_MISSING)
        return 0;
    if (st.kind != PLAT_DIR)
        return cli_fail("demo", OFM_EUSAGE, "%s: not a folder", dir);
    plat_dir *d = plat_dir_open(dir);
    if (!d)
        return cli_fail("demo", OFM_EIO, "%s: cannot read the folder: %s", dir,
                        strerror(errno));
    char foreign[256] = "", ours[64] = ""; /* a first name of each kind */
    int stamp = 0;
    const char *e;
    while ((e = plat_dir_next(d)) != NULL) {
        if (strcmp(e, STAMP) == 0)
            stamp = 1;
        else if (!is_demo_file(e) && !foreign[0])
            snprintf(foreign, sizeof foreign, "%s", e);
        else if (is_demo_file(e) && !ours[0])
            snprintf(ours, sizeof ours, "%s", e);
    }
    plat_dir_close(d);
    if (force || stamp || (!foreign[0] && !ours[0]))
        return 0;
    const char *other = foreign[0] ? foreign : ours;
    return cli_fail("demo", OFM_EUSAGE,
                    "refusing to write into %s: it holds %s and was not made "
                    "by ofm demo; give a new or empty folder, or --force to "
                    "write the demo's files there (replacing any static.c3d, "
                    "dynamic.c3d, ...)",
                    dir, other);
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static void join(char *buf, size_t n, const char *dir, const char *file)
{
    snprintf(buf, n, "%s/%s", dir, file);
}

/* imposed.csv: frame, <side><joint>_X/_Y/_Z, <side>ArchHeightIndex */
static int write_truth(const ofm_synth *sy, const char *path, ofm_error *err)
{
    outfile o;
    int rc = outfile_open(&o, path, err);
    if (rc)
        return rc;
    FILE *f = o.f;
    fprintf(f, "frame");
    for (int side = 0; side < 2; side++) {
        for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
            for (int k = 0; k < 3; k++)
                fprintf(f, ",%c%s_%c", side ? 'R' : 'L', ofm_synth_joint_name(j), "XYZ"[k]);
        fprintf(f, ",%cArchHeightIndex", side ? 'R' : 'L');
    }
    fputc('\n', f);
    for (size_t i = 0; i < sy->dyn->nframes; i++) {
        fprintf(f, "%ld", sy->dyn->first_frame + (long)i);
        for (int side = 0; side < 2; side++) {
            for (int j = 0; j < OFM_SYNTH_NJOINTS; j++)
                for (int k = 0; k < 3; k++)
                    fprintf(f, ",%.9f", sy->truth[side][j][3 * i + (size_t)k]);
            fprintf(f, ",%.9f", sy->arch_height_index[side]);
        }
        fputc('\n', f);
    }
    return outfile_commit(&o, err);
}

/* Put the imposed gait events into the written walking trial (Nexus's
 * EVENT layout), so that every output made from it carries them. */
static int write_events(const ofm_synth *sy, const char *path, ofm_error *err)
{
    ofm_c3d *c = NULL;
    ofm_events ev;
    ofm_events_init(&ev);
    int rc = ofm_c3d_read(path, &c, err);
    for (size_t i = 0; !rc && i < sy->nevents; i++) {
        const ofm_synth_event *t = &sy->events[i];
        double time = t->time + (double)(c->first_frame - 1) / c->point_rate;
        ofm_event e = ofm_event_make(t->side == OFM_RIGHT ? OFM_CONTEXT_RIGHT : OFM_CONTEXT_LEFT,
                                     t->foot_off ? OFM_EVENT_FOOT_OFF : OFM_EVENT_FOOT_STRIKE,
                                     time, c->point_rate, OFM_SOURCE_FILE);
        rc = ofm_events_add(&ev, &e, err);
    }
    if (!rc)
        rc = ofm_events_write(c, &ev, err);
    if (!rc)
        rc = ofm_c3d_write(c, path, err);
    ofm_events_free(&ev);
    ofm_c3d_free(c);
    return rc;
}

/* dynamic_processed.c3d: the walking trial (events included) with the
 * imposed angles as its OFM channels, laid out as Vicon's processed trial,
 * so that `ofm validate DIR` compares openofm v1.0 with a known truth. It
 * is not Vicon's output: PROCESSING:OFMReference says what it is, and the
 * truth follows the v1.1 definitions (HXFFA Z is 0; v1.0's is not). */
static int write_reference(const ofm_synth *sy, const char *from, const char *path,
                           ofm_error *err)
{
    ofm_c3d *c = NULL;
    int rc = ofm_c3d_read(from, &c, err);
    if (rc)
        return rc;
    ofm_outputs *o = ofm_outputs_new(c->nframes, c->point_rate, c->first_frame, OFM_V1_1);
    if (!o)
        rc = ofm_error_set(err, OFM_ENOMEM, "out of memory");
    for (int side = 0; !rc && side < 2; side++) {
        char name[40];
        for (int j = 0; !rc && j < OFM_SYNTH_NJOINTS; j++) {
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_synth_joint_name(j));
            double *v = ofm_outputs_add(o, name, OFM_OUT_ANGLE, err);
            if (!v)
                rc = err->code ? err->code : OFM_ENOMEM;
            for (size_t f = 0; v && f < 3 * c->nframes && f < 3 * sy->dyn->nframes; f++)
                v[f] = sy->truth[side][j][f];
        }
        snprintf(name, sizeof name, "%cArchHeightIndex", side ? 'R' : 'L');
        double *v = rc ? NULL : ofm_outputs_add(o, name, OFM_OUT_SCALAR, err);
        if (!rc && !v)
            rc = err->code ? err->code : OFM_ENOMEM;
        for (size_t f = 0; v && f < c->nframes; f++) {
            v[3 * f] = v[3 * f + 1] = 0.0;
            v[3 * f + 2] = sy->arch_height_index[side]; /* in Z, as Vicon */
        }
    }
    static const char *const what[] = {
        "ofm demo: the imposed angles (v1.1 definitions), not Vicon output"};
    if (!rc)
        rc = ofm_outputs_to_c3d(o, c, err);
    if (!rc)
        rc = ofm_c3d_set_strings(c, "PROCESSING", "OFMReference", 1, what, err);
    if (!rc)
        rc = ofm_c3d_write(c, path, err);
    ofm_outputs_free(o);
    ofm_c3d_free(c);
    return rc;
}

/* The gait cycles and the clinical report of the processed trial of
 * version v: cycles-v1.x.csv and report-v1.x.html in dir (ofm/cycles.h,
 * ofm/report.h). *ncycles: how many cycles the events gave. */
static int demo_report(const char *dir, ofm_version v, size_t *ncycles, ofm_error *err)
{
    const char *tag = v == OFM_V1_1 ? "v1.1" : "v1.0";
    char in[4200], name[64], csv[4200], html[4200], title[96];
    snprintf(name, sizeof name, "dynamic-%s.c3d", tag);
    join(in, sizeof in, dir, name);
    snprintf(name, sizeof name, "cycles-%s.csv", tag);
    join(csv, sizeof csv, dir, name);
    snprintf(name, sizeof name, "report-%s.html", tag);
    join(html, sizeof html, dir, name);
    snprintf(title, sizeof title, "ofm demo: synthetic subject, OFM %s", tag);
    ofm_c3d *c = NULL;
    ofm_cycles *s = ofm_cycles_new(0, err);
    int rc = s ? ofm_c3d_read(in, &c, err) : OFM_ENOMEM;
    if (!rc)
        rc = ofm_cycles_add_c3d(s, c, "dynamic.c3d", err);
    if (!rc)
        rc = ofm_cycles_compute_means(s, err);
    if (!rc)
        rc = ofm_cycles_write_csv(s, csv, err);
    ofm_report_opts ro = {title, "synthetic subject (ofm demo)", NULL, NULL};
    if (!rc)
        rc = ofm_report_write(s, &ro, html, err);
    *ncycles = s ? s->ncycles : 0;
    ofm_cycles_free(s);
    ofm_c3d_free(c);
    return rc;
}

/* One model version: the session calibrated on static.c3d (the OFM and,
 * with pig OFM_PIG_AUTO, Plug-in Gait, as `ofm process` does), the walk
 * written to dynamic-VER.c3d/.csv by the combined pass (the OFM's channels,
 * PiG's angles, bones and kinetics, the data quality), and the OFM's
 * outputs in memory (*out) for the recovery table (bitwise the file's). */
static int run_version(const char *dir, ofm_version v, int pig, ofm_outputs **out,
                       ofm_error *err)
{
    char sp[4200], dp[4200], oc[4200], ov[4200];
    const char *tag = v == OFM_V1_1 ? "v1.1" : "v1.0";
    join(sp, sizeof sp, dir, "static.c3d");
    join(dp, sizeof dp, dir, "dynamic.c3d");
    snprintf(oc, sizeof oc, "%s/dynamic-%s.c3d", dir, tag);
    snprintf(ov, sizeof ov, "%s/dynamic-%s.csv", dir, tag);
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *td = NULL;
    ofm_calib *cal = NULL;
    ofm_settings set;
    int rc;
    *out = NULL;
    ofm_settings_init(&set);
    set.version = v;
    set.pig_mode = pig;
    /* the synthetic stance feet slide under the hip (docs/synthetic.md), so
     * the plates are given, as the recovery table below takes them */
    snprintf(set.force_plates, sizeof set.force_plates, "%s", DEMO_PLATES);
    if ((rc = ofm_c3d_read(sp, &cs, err)) || (rc = ofm_c3d_read(dp, &cd, err)) ||
        (rc = ofm_trial_from_c3d(cd, dp, &td, err)) ||
        (rc = ofm_calibrate_session_c3d(cs, 0, sp, &set, &cal, NULL, err)) ||
        (rc = ofm_process_dynamic(td, cal, NULL, out, err)) ||
        (rc = ofm_process_c3d(cd, dp, cal, &set, NULL, oc, ov, 0, 0, NULL, NULL, err)))
        goto done;
done:
    if (rc) {
        ofm_outputs_free(*out);
        *out = NULL;
        ofm_error_prefix(err, "%s: ", tag);
    }
    ofm_calib_free(cal);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    return rc;
}

static const ofm_channel *chan(const ofm_outputs *o, int side, const char *name)
{
    char full[48];
    snprintf(full, sizeof full, "%c%s", side ? 'R' : 'L', name);
    return o ? ofm_outputs_find(o, full) : NULL;
}

/* max |o - truth| for one component; NAN when the channel is missing. */
static double max_err(const ofm_outputs *o, const ofm_synth *sy, int side, int j, int k)
{
    const ofm_channel *c = chan(o, side, ofm_synth_joint_name(j));
    if (!c)
        return NAN;
    double m = 0;
    for (size_t f = 0; f < o->nframes && f < sy->dyn->nframes; f++) {
        double d = fabs(c->xyz[3 * f + (size_t)k] - sy->truth[side][j][3 * f + (size_t)k]);
        if (!isfinite(d))
            return INFINITY;
        m = fmax(m, d);
    }
    return m;
}

static void print_recovery(const ofm_outputs *o, const ofm_synth *sy, const char *tag)
{
    printf("\n%s: max |recovered - imposed| (deg; arch height index in %% of foot length)\n",
           tag);
    printf("  %-16s %9s %9s %9s   %9s %9s %9s\n", "", "left X", "Y", "Z", "right X", "Y", "Z");
    for (int j = 0; j < OFM_SYNTH_NJOINTS; j++) {
        printf("  %-16s", ofm_synth_joint_name(j));
        for (int side = 0; side < 2; side++) {
            for (int k = 0; k < 3; k++)
                printf(" %9.2g", max_err(o, sy, side, j, k));
            printf(side ? "\n" : "  ");
        }
    }
    printf("  %-16s", "ArchHeightIndex");
    for (int side = 0; side < 2; side++) {
        const ofm_channel *c = chan(o, side, "ArchHeightIndex");
        double m = c ? 0 : NAN;
        for (size_t f = 0; c && f < o->nframes; f++)
            m = fmax(m, fabs(c->xyz[3 * f + 2] - sy->arch_height_index[side]));
        printf(" %9.2g %9s %9s%s", m, "", "", side ? "\n" : "  ");
    }
}

/* Plug-in Gait on the synthetic pair (its markers and the subject's
 * values from static.c3d's PROCESSING, the marker diameter too): *out is
 * the caller's; a failure is said, not fatal (the OFM is the demo's
 * subject). */
/* Plug-in Gait's kinetics of dynamic.c3d in dir (its force plates, plate 1
 * given to the left foot and 2 to the right, as the synthetic walk puts
 * them), with the static offsets of cal; *out NULL and why set on failure
 * (said, not fatal). */
static void run_kinetics(const char *dir, const ofm_pig_values *v, ofm_outputs **out,
                         char *why, size_t size)
{
    char dp[4200];
    join(dp, sizeof dp, dir, "dynamic.c3d");
    ofm_c3d *cd = NULL;
    ofm_pig_stream *st = NULL;
    ofm_error err;
    ofm_kinetics_info info;
    *out = NULL;
    why[0] = '\0';
    if (ofm_c3d_read(dp, &cd, &err) || ofm_pig_stream_open_c3d(cd, dp, v, 0, &st, &err) ||
        ofm_pig_kinetics_c3d(cd, dp, st, v->bodymass, DEMO_PLATES, 1, out, &info, &err))
        snprintf(why, size, "%.200s", err.msg);
    ofm_pig_stream_close(st);
    ofm_c3d_free(cd);
}

static void run_pig(const char *dir, ofm_outputs **out, ofm_pig_values *used, char *why,
                    size_t size)
{
    char sp[4200], dp[4200];
    join(sp, sizeof sp, dir, "static.c3d");
    join(dp, sizeof dp, dir, "dynamic.c3d");
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL, *td = NULL;
    ofm_pig_values v;
    ofm_pig_calib cal;
    ofm_error err;
    *out = NULL;
    why[0] = '\0';
    if (ofm_c3d_read(sp, &cs, &err) || ofm_c3d_read(dp, &cd, &err) ||
        ofm_pig_trial_from_c3d(cs, sp, &ts, &err) || ofm_pig_trial_from_c3d(cd, dp, &td, &err) ||
        ofm_pig_values_resolve(cs, sp, NULL, 3, &v, &err) ||
        ofm_pig_calibrate(ts, &v, &cal, &err) || ofm_pig_process(td, &cal.v, 0, out, &err))
        snprintf(why, size, "%.200s", err.msg);
    else
        *used = cal.v;
    ofm_trial_free(ts);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
}

static void print_pig(const ofm_outputs *o, const ofm_synth *sy, const char *why)
{
    printf("\nPlug-in Gait: max |recovered - imposed| (deg; PiG's conventions, its joint "
           "centres\n  and static foot offsets; docs/synthetic.md)\n");
    if (!o) {
        printf("  not run: %s\n", why);
        return;
    }
    printf("  %-16s %9s %9s %9s   %9s %9s %9s\n", "", "left X", "Y", "Z", "right X", "Y", "Z");
    for (int j = 0; j < OFM_SYNTH_NPIG; j++) {
        const char *nm = ofm_synth_pig_name(j);
        printf("  %-16s", nm);
        for (int side = 0; side < 2; side++) {
            const ofm_channel *c = chan(o, side, nm);
            for (int k = 0; k < 3; k++) {
                double m = c ? 0 : NAN;
                for (size_t f = 0; c && f < o->nframes && f < sy->dyn->nframes; f++) {
                    double d = fabs(c->xyz[3 * f + (size_t)k] -
                                    sy->pig_truth[side][j][3 * f + (size_t)k]);
                    m = isfinite(d) ? fmax(m, d) : INFINITY;
                }
                printf(" %9.2g", m);
            }
            printf(side ? "\n" : "  ");
        }
    }
}

/* Recovered against imposed kinetics, over the frames PiG gives (the
 * plates' stances and swing; not the first and last 4 frames, not the
 * stances off the plates) but those within 0.05 s of the ends and those
 * with a plate load below 50 N (the contact threshold decides there; as
 * tests/test_synth_kinetics.c): max |difference|, the largest imposed
 * value and the frames compared. */
static void print_kinetics(const ofm_outputs *o, const ofm_synth *sy, const char *why)
{
    printf("\nPlug-in Gait kinetics: max |recovered - imposed| (per kg: moments N mm/kg, "
           "powers W/kg;\n  imposed: the plates' known load through an independent "
           "Newton-Euler; what is left is\n  PiG's differentiation at 100 Hz; "
           "docs/synthetic.md)\n");
    if (!o) {
        printf("  not run: %s\n", why);
        return;
    }
    printf("  %-12s %9s %9s %9s   %9s %9s %9s   %s\n", "", "left X", "Y", "Z", "right X", "Y",
           "Z", "(largest imposed, frames)");
    for (int j = OFM_SYNTH_KIN_ANKLE_M; j < OFM_SYNTH_NKIN; j++) {
        const char *nm = ofm_synth_kin_name(j);
        printf("  %-12s", nm);
        double big = 0;
        size_t nv = 0;
        for (int side = 0; side < 2; side++) {
            const ofm_channel *c = chan(o, side, nm);
            for (int k = 0; k < 3; k++) {
                double m = c ? 0 : NAN;
                for (size_t f = 0; c && f < o->nframes && f < sy->dyn->nframes; f++) {
                    double r = c->xyz[3 * f + (size_t)k], ld = sy->kin_load[side][f];
                    double tf = (double)f / o->rate, end = (double)(o->nframes - 1) / o->rate;
                    if (!isfinite(r) || (ld > 0 && ld < 50) || tf < 0.05 || tf > end - 0.05)
                        continue;
                    double t = sy->kin_truth[side][j][3 * f + (size_t)k];
                    m = fmax(m, fabs(r - t));
                    big = fmax(big, fabs(t));
                    nv += k == 0;
                }
                if (j >= OFM_SYNTH_KIN_ANKLE_P && k < 2)
                    printf(" %9s", "");
                else
                    printf(" %9.2g", m);
            }
            printf("  ");
        }
        printf(" (%.3g, %zu)\n", big, nv);
    }
}

static void print_v10_v11(const ofm_outputs *a, const ofm_outputs *b, double noise)
{
    printf("\nv1.0 - v1.1: max |difference| (deg; same sign conventions, see "
           "docs/model-v1.1.md)\n");
    printf("  %-16s %9s %9s %9s   %9s %9s %9s\n", "", "left X", "Y", "Z", "right X", "Y", "Z");
    for (int j = 0; j < OFM_SYNTH_NJOINTS; j++) {
        const char *nm = ofm_synth_joint_name(j);
        printf("  %-16s", nm);
        for (int side = 0; side < 2; side++) {
            const ofm_channel *x = chan(a, side, nm), *y = chan(b, side, nm);
            for (int k = 0; k < 3; k++) {
                double m = x && y ? 0 : NAN;
                for (size_t f = 0; x && y && f < a->nframes && f < b->nframes; f++)
                    m = fmax(m, fabs(x->xyz[3 * f + (size_t)k] - y->xyz[3 * f + (size_t)k]));
                printf(" %9.2g", m);
            }
            printf(side ? "\n" : "  ");
        }
    }
    printf("  (the hallux Z: v1.0's hallux keeps a coronal angle, v1.1's is 0 by\n"
           "   definition; ");
    if (noise > 0)
        printf("with marker noise the rest is mostly REPLACE4, which v1.0\n"
               "   applies to the clusters and v1.1 does not)\n");
    else
        printf("HFTBA and FFTBA differ by up to 0.05 deg because v1.0's\n"
               "   tibia starts from the OFM BodyBuilder model's hip centre (Davis with 28.4\n"
               "   and 18 deg), 0.39 mm from Plug-in Gait's, where the synthetic hips are)\n");
}

/* Move the finished files of tmp into dir (created when absent). */
static int publish(const char *tmp, const char *dir, ofm_error *err)
{
    if (plat_mkdir(dir) != 0 && errno != EEXIST)
        return ofm_error_set(err, OFM_EIO, "%s: cannot create folder: %s", dir, strerror(errno));
    for (size_t i = 0; i < NFILES; i++) {
        char a[4200], b[4200];
        plat_stat st;
        join(a, sizeof a, tmp, FILES[i]);
        join(b, sizeof b, dir, FILES[i]);
        if (plat_stat_path(a, &st) != 0 || st.kind != PLAT_REGULAR)
            continue;
        int rc = outfile_check_target(b, err); /* never over a FIFO or device */
        if (rc)
            return rc;
        if (plat_replace(a, b) != 0)
            return ofm_error_set(err, OFM_EIO, "%s: cannot move into place: %s", b,
                                 strerror(errno));
    }
    plat_rmdir(tmp);
    return OFM_OK;
}

static void cleanup_tmp(const char *tmp)
{
    for (size_t i = 0; i < NFILES; i++) {
        char a[4200];
        join(a, sizeof a, tmp, FILES[i]);
        plat_remove(a);
    }
    plat_rmdir(tmp);
}

/* The stamp that makes a folder the demo's own (check_folder). */
static int write_stamp(const char *dir, ofm_error *err)
{
    char path[4200];
    outfile o;
    join(path, sizeof path, dir, STAMP);
    int rc = outfile_open(&o, path, err);
    if (rc)
        return rc;
    fputs("written by ofm demo: the files of this folder may be replaced by "
          "the next ofm demo\n", o.f);
    return outfile_commit(&o, err);
}

enum { D_DIRECTION = 1, D_NOISE, D_SEED, D_CYCLES, D_MODEL, D_FORCE, D_PIG };

static const cli_opt demo_opts[] = {
    {"direction", 0, CLI_VALUE, D_DIRECTION}, {"noise", 0, CLI_VALUE, D_NOISE},
    {"seed", 0, CLI_VALUE, D_SEED},           {"cycles", 0, CLI_VALUE, D_CYCLES},
    {"model", 0, CLI_VALUE, D_MODEL},         {"force", 0, CLI_FLAG, D_FORCE},
    {"pig", 0, CLI_VALUE, D_PIG},
};

typedef struct demo_args {
    const char *dir;
    int run10, run11, force;
    int pig; /* ofm_pig_mode of the outputs: OFM_PIG_AUTO (on) or OFM_PIG_OFF */
    ofm_synth_opts o;
} demo_args;

static int demo_option(void *ctx, int id, const char *name, const char *val)
{
    demo_args *d = ctx;
    double v;
    switch (id) {
    case D_DIRECTION: {
        char up[8];
        size_t n = strlen(val);
        if (n >= sizeof up)
            n = sizeof up - 1;
        for (size_t i = 0; i < n; i++)
            up[i] = (char)(val[i] >= 'a' && val[i] <= 'z' ? val[i] - 'a' + 'A' : val[i]);
        up[n] = '\0';
        if (ofm_synth_parse_direction(up, &d->o.direction) != 0)
            return cli_fail("demo", OFM_EUSAGE, "%s needs +X, -X, +Y or -Y", name);
        break;
    }
    case D_NOISE:
        if (parse_double(val, &v) || v < 0 || v > 100)
            return cli_fail("demo", OFM_EUSAGE, "%s needs a sigma in mm (0-100)", name);
        d->o.noise_mm = v;
        break;
    case D_SEED:
        if (parse_double(val, &v) || v < 0 || v > 1e15 || v != floor(v))
            return cli_fail("demo", OFM_EUSAGE, "%s needs a whole number >= 0", name);
        d->o.seed = (unsigned long long)v;
        break;
    case D_CYCLES:
        /* 4 events a stride: 63 fill the 255 of a C3D EVENT group */
        if (parse_double(val, &v) || v < 1 || v > 63 || v != floor(v))
            return cli_fail("demo", OFM_EUSAGE, "%s needs a whole number 1-63 (4 events a "
                            "stride; a C3D EVENT group holds 255)", name);
        d->o.cycles = (int)v;
        break;
    case D_FORCE:
        d->force = 1;
        break;
    case D_PIG: {
        int m = ofm_pig_mode_parse(val);
        if (m != OFM_PIG_ON && m != OFM_PIG_OFF)
            return cli_fail("demo", OFM_EUSAGE, "%s needs on or off", name);
        d->pig = m == OFM_PIG_ON ? OFM_PIG_AUTO : OFM_PIG_OFF;
        break;
    }
    case D_MODEL:
        if (strcmp(val, "1.0") == 0)
            d->run10 = 1, d->run11 = 0;
        else if (strcmp(val, "1.1") == 0)
            d->run10 = 0, d->run11 = 1;
        else if (ofm_text_eq_nocase(val, "both"))
            d->run10 = 1, d->run11 = 1;
        else
            return cli_fail("demo", OFM_EUSAGE, "%s needs 1.0, 1.1 or both", name);
        break;
    }
    return 0;
}

static int demo_operand(void *ctx, const char *arg)
{
    demo_args *d = ctx;
    if (d->dir)
        return cli_fail("demo", OFM_EUSAGE, "more than one folder ('%s')", arg);
    d->dir = arg;
    return 0;
}

int cmd_demo(int argc, char **argv)
{
    demo_args d;
    d.dir = NULL;
    d.run10 = d.run11 = 1;
    d.force = 0;
    d.pig = OFM_PIG_AUTO;
    ofm_synth_opts_init(&d.o);
    d.o.force_plates = 1; /* the walk gains two force plates and a known load */
    d.o.pig_motion = 1;   /* every Plug-in Gait angle component moves */
    cli_cmd c = {"demo", demo_opts, sizeof demo_opts / sizeof demo_opts[0], NULL, usage,
                 demo_option, demo_operand, &d, {0}, 0};
    int prc = cli_parse(&c, argc, argv);
    if (prc >= 0)
        return prc;
    const char *dir = d.dir;
    int run10 = d.run10, run11 = d.run11;
    ofm_synth_opts o = d.o;
    ofm_error err;
    ofm_error_clear(&err);
    char tmp[64] = "";
    const char *work = dir;
    if ((prc = check_folder(dir ? dir : DEFAULT_DIR, d.force)))
        return prc;
    int made = 0; /* folders of DIR this run created */
    if (!dir) {
        snprintf(tmp, sizeof tmp, "./.%s.tmpXXXXXX", DEFAULT_DIR);
        if (plat_mkdtemp(tmp) != 0)
            return cli_fail("demo", OFM_EIO, "cannot create a temporary folder here: %s",
                            strerror(errno));
        work = tmp;
    } else if (cli_make_dirs(dir, &made) != 0) {
        int e = errno;
        cli_unmake_dirs(dir, made);
        return cli_fail("demo", OFM_EIO, "%s: cannot create the folder: %s", dir,
                        strerror(e));
    }
    ofm_synth *sy = NULL;
    ofm_outputs *o10 = NULL, *o11 = NULL;
    char sp[4200], dp[4200], tp[4200];
    join(sp, sizeof sp, work, "static.c3d");
    join(dp, sizeof dp, work, "dynamic.c3d");
    join(tp, sizeof tp, work, "imposed.csv");
    int rc = ofm_synth_make(&o, &sy, &err);
    if (!rc)
        rc = ofm_synth_write(sy, sp, dp, &err);
    if (!rc)
        rc = write_events(sy, dp, &err);
    if (!rc)
        rc = write_truth(sy, tp, &err);
    char rp[4200];
    join(rp, sizeof rp, work, "dynamic_processed.c3d");
    if (!rc)
        rc = write_reference(sy, dp, rp, &err);
    if (!rc)
        rc = write_stamp(work, &err);
    if (!rc && run11)
        rc = run_version(work, OFM_V1_1, d.pig, &o11, &err);
    if (!rc && run10)
        rc = run_version(work, OFM_V1_0, d.pig, &o10, &err);
    ofm_outputs *opig = NULL, *okin = NULL;
    char pig_why[512] = "", kin_why[512] = "";
    ofm_pig_values pig_used;
    if (!rc)
        run_pig(work, &opig, &pig_used, pig_why, sizeof pig_why);
    if (!rc && opig && sy->nplates)
        run_kinetics(work, &pig_used, &okin, kin_why, sizeof kin_why);
    else if (!rc && opig)
        snprintf(kin_why, sizeof kin_why, "no force plates (the walk has no whole stance of "
                 "each foot: more --cycles)");
    else if (!rc)
        snprintf(kin_why, sizeof kin_why, "no Plug-in Gait kinematics");
    size_t ncyc10 = 0, ncyc11 = 0;
    if (!rc && run11)
        rc = demo_report(work, OFM_V1_1, &ncyc11, &err);
    if (!rc && run10)
        rc = demo_report(work, OFM_V1_0, &ncyc10, &err);
    if (!rc && !dir)
        rc = publish(tmp, DEFAULT_DIR, &err);
    if (rc) {
        if (!dir) {
            cleanup_tmp(tmp);
        } else if (made) { /* a failed run leaves no folder it created */
            cleanup_tmp(dir);
            cli_unmake_dirs(dir, made);
        }
        ofm_outputs_free(o10);
        ofm_outputs_free(o11);
        ofm_outputs_free(opig);
        ofm_outputs_free(okin);
        ofm_synth_free(sy);
        return cli_fail("demo", rc, "%s", err.msg);
    }
    const char *shown = dir ? dir : "./" DEFAULT_DIR;
    printf("ofm demo: synthetic subject walking along %s, %d strides at %.0f Hz "
           "(%zu frames), marker noise %.2g mm, marker diameter %.0f mm\n",
           ofm_synth_direction_name(o.direction), o.cycles, o.rate, sy->dyn->nframes,
           o.noise_mm, o.marker_diameter);
    printf("gait events: %zu imposed (foot strike and foot off per side) in dynamic.c3d "
           "and its outputs\n", sy->nevents);
    printf("wrote %s/: static.c3d dynamic.c3d imposed.csv%s%s\n", shown,
           run11 ? " dynamic-v1.1.c3d/.csv" : "", run10 ? " dynamic-v1.0.c3d/.csv" : "");
    printf("%s/dynamic_processed.c3d: the imposed angles in Vicon's layout, a known-truth "
           "reference for\n  ofm validate %s   (not Vicon output; v1.1 definitions, so "
           "v1.0's HXFFA Z differs)\n", shown, shown);
    printf("the clinical report: %s/report-%s.html (%zu gait cycles; the cycles in "
           "cycles-%s.csv)\n", shown, run11 ? "v1.1" : "v1.0", run11 ? ncyc11 : ncyc10,
           run11 ? "v1.1" : "v1.0");
    printf("(the trials went through single-precision C3D files: expect ~1e-4 deg "
           "without noise)\n");
    if (o11)
        print_recovery(o11, sy, "v1.1");
    if (o10 && !o11)
        print_recovery(o10, sy, "v1.0");
    print_pig(opig, sy, pig_why);
    print_kinetics(okin, sy, kin_why);
    if (o10 && o11)
        print_v10_v11(o10, o11, o.noise_mm);
    printf("\nnext: ofm compare %s/dynamic-v1.1.c3d %s/dynamic-v1.0.c3d   "
           "(or ofm plot, docs/synthetic.md)\n",
           shown, shown);
    ofm_outputs_free(o10);
    ofm_outputs_free(opig);
    ofm_outputs_free(okin);
    ofm_outputs_free(o11);
    ofm_synth_free(sy);
    return 0;
}
