/*
 * validate.c — the folders and files of a validation tree, Plug-in
 * Gait's angles against a Vicon-processed reference, and one subject
 * folder validated whole (ofm/validate.h), with flat accessors for the
 * bindings.
 */
#include "process/process_priv.h"

#include "ofm/capi.h"
#include "ofm/validate.h"
#include "platform/platform.h"
#include "util/text.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const ofm_validate_trial_names[3] = {"static.c3d", "dynamic.c3d",
                                                 "dynamic_processed.c3d"};
static const char *const TRIAL_WHAT[3] = {
    "the static trial", "the walking trial",
    "Vicon's processed walking trial, the reference"};

/* ---- the folders and files ---------------------------------------------- */

static int ends_c3d(const char *name)
{
    return strlen(name) > 4 && ofm_text_ends_nocase(name, ".c3d");
}

/* How many of the three trial names dir holds (as anything). */
static int trial_names_in(const char *dir)
{
    int k = 0;
    for (int i = 0; i < 3; i++) {
        char p[4400];
        plat_stat st;
        if (snprintf(p, sizeof p, "%s/%s", dir, ofm_validate_trial_names[i]) >=
            (int)sizeof p)
            continue;
        if (plat_stat_path(p, &st) != 0 || st.kind != PLAT_MISSING)
            k++;
    }
    return k;
}

/* 1 when dir or a folder in it holds one of the trial names. */
static int names_below(const char *dir)
{
    if (trial_names_in(dir))
        return 1;
    plat_dir *d = plat_dir_open(dir);
    const char *e;
    int found = 0;
    while (d && !found && (e = plat_dir_next(d)) != NULL) {
        char p[4400];
        plat_stat st;
        if (e[0] == '.' || snprintf(p, sizeof p, "%s/%s", dir, e) >= (int)sizeof p)
            continue;
        if (plat_stat_path(p, &st) == 0 && st.kind == PLAT_DIR)
            found = trial_names_in(p) > 0;
    }
    if (d)
        plat_dir_close(d);
    return found;
}

int ofm_validate_is_archive(const char *path)
{
    plat_stat st;
    if (plat_stat_path(path, &st) != 0 || st.kind == PLAT_MISSING)
        return 0; /* the subject mode reports it */
    if (st.kind == PLAT_REGULAR)
        return 1;
    if (st.kind != PLAT_DIR || names_below(path))
        return 0;
    plat_dir *d = plat_dir_open(path);
    const char *e;
    int any = 0;
    while (d && !any && (e = plat_dir_next(d)) != NULL)
        any = e[0] != '.' && ends_c3d(e);
    if (d)
        plat_dir_close(d);
    return any;
}

/* e->rc and e->error when the folder cannot be a subject: unreadable, or
 * one of the three trials missing, dangling or not a file. */
static void check_subject(ofm_validate_entry *s)
{
    plat_dir *d = plat_dir_open(s->path);
    if (!d) {
        s->rc = OFM_EIO;
        snprintf(s->error, sizeof s->error, "%s: cannot read the folder: %s", s->path,
                 strerror(errno));
        return;
    }
    plat_dir_close(d);
    for (int i = 0; i < 3; i++) {
        char p[4400];
        plat_stat st;
        snprintf(p, sizeof p, "%s/%s", s->path, ofm_validate_trial_names[i]);
        const char *why = NULL;
        if (plat_stat_path(p, &st) != 0)
            why = strerror(errno);
        else if (st.kind == PLAT_MISSING)
            why = "missing (or a dangling link)";
        else if (st.kind == PLAT_DIR)
            why = "is a folder";
        else if (st.kind != PLAT_REGULAR)
            why = "not a regular file";
        if (why) {
            s->rc = OFM_EIO;
            snprintf(s->error, sizeof s->error, "%.4000s: %s; it is %s", p, why,
                     TRIAL_WHAT[i]);
            return;
        }
    }
}

static int cmp_entry(const void *a, const void *b)
{
    return strcmp(((const ofm_validate_entry *)a)->name,
                  ((const ofm_validate_entry *)b)->name);
}

/* The last name of path (trailing separators left out), its length. */
static const char *base_name(const char *p, int *len)
{
    size_t n = strlen(p);
    while (n > 1 && plat_path_is_sep(p[n - 1]))
        n--;
    const char *s = p + n;
    while (s > p && !plat_path_is_sep(s[-1]))
        s--;
    *len = (int)(p + n - s);
    return s;
}

/* A new zeroed entry at the end of *list; NULL when out of memory. */
static ofm_validate_entry *push(ofm_validate_entry **list, size_t *n, size_t *cap)
{
    if (*n == *cap) {
        size_t nc = *cap ? *cap * 2 : 8;
        ofm_validate_entry *nl = realloc(*list, nc * sizeof *nl);
        if (!nl)
            return NULL;
        *list = nl;
        *cap = nc;
    }
    ofm_validate_entry *e = &(*list)[(*n)++];
    memset(e, 0, sizeof *e);
    return e;
}

/* One entry in the folder root: a subject folder (archive 0) or a C3D
 * file (archive 1); 0 to leave it out. */
static int listed(const char *root, const char *name, int archive, const char *skip,
                  ofm_validate_entry *e)
{
    if (name[0] == '.' || (archive && !ends_c3d(name)))
        return 0;
    if (snprintf(e->path, sizeof e->path, "%s/%s", root, name) >= (int)sizeof e->path)
        return 0;
    snprintf(e->name, sizeof e->name, "%s", name);
    if (archive)
        return 1;
    plat_stat st;
    if (plat_stat_path(e->path, &st) != 0) {
        e->rc = OFM_EIO;
        snprintf(e->error, sizeof e->error, "%s: cannot examine: %s", e->path,
                 strerror(errno));
    } else if (st.kind == PLAT_MISSING) {
        e->rc = OFM_EIO;
        snprintf(e->error, sizeof e->error, "%s: dangling link (its target does not "
                 "exist)", e->path);
    } else if (st.kind != PLAT_DIR) {
        return 0; /* a file beside the subjects */
    } else if (skip && plat_same_file(e->path, skip) == 1) {
        return 0;
    } else if (trial_names_in(e->path) == 0) {
        e->ignored = 1;
        snprintf(e->error, sizeof e->error, "%s: not a subject folder (no static.c3d, "
                 "dynamic.c3d or dynamic_processed.c3d), ignored", e->path);
    } else {
        check_subject(e);
    }
    return 1;
}

int ofm_validate_list(const char *root, int archive, const char *skip,
                      ofm_validate_entry **out, size_t *n, ofm_error *err)
{
    *out = NULL;
    *n = 0;
    plat_stat rs;
    if (plat_stat_path(root, &rs) != 0)
        return ofm_error_set(err, OFM_EIO, "%s: %s", root, strerror(errno));
    if (rs.kind == PLAT_MISSING)
        return ofm_error_set(err, OFM_EIO, "%s: no such %s", root,
                             archive ? "file or folder" : "folder");
    size_t cap = 0;
    ofm_validate_entry *list = NULL, *e;
    if (archive ? rs.kind == PLAT_REGULAR : trial_names_in(root) > 0) {
        if (!archive && rs.kind != PLAT_DIR)
            goto notdir;
        if (!(e = push(&list, n, &cap)))
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        int len;
        const char *b = base_name(root, &len);
        snprintf(e->name, sizeof e->name, "%.*s", len, b);
        snprintf(e->path, sizeof e->path, "%s", root);
        if (!archive)
            check_subject(e);
        *out = list;
        return OFM_OK;
    }
    if (rs.kind != PLAT_DIR)
        goto notdir;
    plat_dir *d = plat_dir_open(root);
    if (!d)
        return ofm_error_set(err, OFM_EIO, "%s: cannot read the folder: %s", root,
                             strerror(errno));
    const char *name;
    while ((name = plat_dir_next(d)) != NULL) {
        if (!(e = push(&list, n, &cap))) {
            free(list);
            plat_dir_close(d);
            *n = 0;
            return ofm_error_set(err, OFM_ENOMEM, "out of memory");
        }
        if (!listed(root, name, archive, skip, e))
            (*n)--;
    }
    plat_dir_close(d);
    size_t subjects = 0;
    for (size_t i = 0; i < *n; i++)
        subjects += !list[i].ignored;
    if (!archive && subjects == 0) {
        free(list);
        *n = 0;
        return ofm_error_set(err, OFM_EIO, "%s: no subject folder with static.c3d, "
                             "dynamic.c3d and dynamic_processed.c3d", root);
    }
    if (*n)
        qsort(list, *n, sizeof *list, cmp_entry);
    *out = list;
    return OFM_OK;
notdir:
    return ofm_error_set(err, OFM_EUSAGE, "%s: not a folder (give the folder of "
                         "subjects, or one subject's folder)", root);
}

void ofm_validate_list_free(ofm_validate_entry *list)
{
    free(list);
}

/* ---- Plug-in Gait against the reference --------------------------------- */

/* Component holding a scalar: Vicon stores it in Z, others may use X. */
static int scalar_component(const double *xyz, size_t n)
{
    for (size_t f = 0; f < n; f++)
        if (isfinite(xyz[f * 3 + 2]) && xyz[f * 3 + 2] != 0.0)
            return 2;
    return 0;
}

/* Scalar series moved to component 0 of a fresh nframes*3 array. */
static double *scalar_copy(const double *xyz, size_t n)
{
    int k = scalar_component(xyz, n);
    double *v = malloc((n ? n : 1) * 3 * sizeof *v);
    if (!v)
        return NULL;
    for (size_t f = 0; f < n; f++) {
        v[f * 3] = xyz[f * 3 + k];
        v[f * 3 + 1] = v[f * 3 + 2] = NAN;
    }
    return v;
}

int ofm_validate_compare_channel(const ofm_outputs *ours, const ofm_c3d *ref,
                                 const char *name, int scalar, ofm_validate_row *r)
{
    double *v = ofm_c3d_channel(ref, name, NULL);
    if (!v)
        return 0;
    memset(r, 0, sizeof *r);
    snprintf(r->name, sizeof r->name, "%s", name);
    r->scalar = scalar;
    r->judged = 1;
    for (int k = 0; k < 3; k++)
        ofm_diff_series(NULL, 0, 0, NULL, 0, 0, k, &r->d[k]);
    const ofm_channel *o = ours ? ofm_outputs_find(ours, name) : NULL;
    if (o && o->xyz) {
        r->computed = 1;
        if (scalar) {
            double *a = scalar_copy(o->xyz, ours->nframes);
            double *b = scalar_copy(v, ref->nframes);
            if (a && b)
                ofm_diff_series(a, ours->first_frame, ours->nframes, b,
                                ref->first_frame, ref->nframes, 0, &r->d[0]);
            free(a);
            free(b);
        } else {
            for (int k = 0; k < 3; k++)
                ofm_diff_series(o->xyz, ours->first_frame, ours->nframes, v,
                                ref->first_frame, ref->nframes, k, &r->d[k]);
        }
    }
    free(v);
    return 1;
}

/* Largest |difference| of a row over its compared components. */
static double row_worst(const ofm_validate_row *r)
{
    double m = 0;
    for (int k = 0; r->computed && k < (r->scalar ? 1 : 3); k++)
        if (r->d[k].n > 0 && r->d[k].max_abs > m)
            m = r->d[k].max_abs;
    return m;
}

void ofm_validate_pig_compare(const ofm_outputs *ours, int ran,
                              const ofm_pig_values *v, const ofm_c3d *ref,
                              ofm_validate_pig *out)
{
    memset(out, 0, sizeof *out);
    out->ran = ran && v;
    if (out->ran)
        out->values = *v;
    for (int j = 0; j < OFM_PIG_NANGLES; j++)
        for (int side = 1; side >= 0; side--) {
            char name[40];
            const char *base = ofm_pig_angle_name(j);
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', base);
            ofm_validate_row *r = &out->rows[out->nrows];
            if (ofm_validate_compare_channel(out->ran ? ours : NULL, ref, name,
                                             strcmp(base, "AbsAnkleAngle") == 0, r)) {
                r->pig = 1;
                out->nrows++;
            }
        }
    if (!out->nrows)
        return;
    for (size_t i = 0; i < out->nrows; i++)
        if (row_worst(&out->rows[i]) > out->worst)
            out->worst = row_worst(&out->rows[i]);
    if (!out->ran) {
        snprintf(out->note, sizeof out->note, "Plug-in Gait did not run (its markers "
                 "or subject values are missing: --pig on says which), but the "
                 "reference has %zu PiG channel(s)", out->nrows);
        out->check = OFM_PIG_REF_DIFFERS;
        return;
    }
    out->check = ofm_pig_reference_check(ref, v, out->worst, out->note,
                                         sizeof out->note);
    if (out->check == OFM_PIG_REF_DIAMETER &&
        v->marker_diameter_from == OFM_PIG_MD_SETTING)
        out->check = OFM_PIG_REF_DIFFERS; /* the user's own diameter: judged */
    /* a row at float level (the pelvis: no diameter in it) stays judged */
    for (size_t i = 0; i < out->nrows; i++) {
        const ofm_validate_row *r = &out->rows[i];
        int moved = out->check == OFM_PIG_REF_DIAMETER;
        if (out->check == OFM_PIG_REF_OFFSETS)
            for (int j = 0; j < OFM_PIG_NANGLES; j++)
                moved |= ofm_pig_angle_uses_foot(j) &&
                         strcmp(r->name + 1, ofm_pig_angle_name(j)) == 0;
        out->rows[i].judged = !(moved && row_worst(r) > OFM_PIG_FLOAT_LEVEL_DEG);
    }
}

int ofm_validate_has_pig(const ofm_c3d *c)
{
    for (int j = 0; c && j < OFM_PIG_NANGLES; j++)
        for (int side = 0; side < 2; side++) {
            char name[40];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L', ofm_pig_angle_name(j));
            if (ofm_c3d_channel_index(c, name) >= 0)
                return 1;
        }
    return 0;
}

int ofm_validate_pig_stored(const ofm_c3d *c, const char *source,
                            const ofm_settings *over, ofm_validate_pig *out,
                            ofm_error *err)
{
    ofm_settings s;
    ofm_settings_init(&s);
    if (over)
        s = *over;
    s.pig_mode = OFM_PIG_AUTO; /* a trial PiG cannot run on is a note, not an error */
    ofm_process_info info;
    memset(&info, 0, sizeof info);
    ofm_pig_values v;
    ofm_outputs *o = NULL;
    ofm_trial *t = NULL;
    ofm_error e;
    ofm_error_clear(&e);
    int run = 0;
    int rc = process_pig_plan(c, source, NULL, &s, 0, &run, &v, &info, &e);
    if (rc == OFM_OK && run) {
        rc = ofm_pig_trial_from_c3d(c, source, &t, &e);
        if (rc == OFM_OK)
            rc = ofm_pig_process(t, &v, 0, &o, &e);
        ofm_trial_free(t);
        if (rc == OFM_ENOMEM) {
            ofm_outputs_free(o);
            return ofm_error_set(err, OFM_ENOMEM, "%s", e.msg);
        }
        if (rc) {
            snprintf(info.pig_note, sizeof info.pig_note, "Plug-in Gait not run: %.560s",
                     e.msg);
            run = 0;
        }
    }
    ofm_validate_pig_compare(o, run && o, &v, c, out);
    ofm_outputs_free(o);
    if (!out->ran && out->nrows && info.pig_note[0])
        snprintf(out->note, sizeof out->note, "%.500s; the file has %zu PiG channel(s)",
                 info.pig_note, out->nrows);
    return OFM_OK;
}

const char *ofm_validate_pig_check_name(int check)
{
    static const char *const names[] = {"agrees", "marker diameter", "differs",
                                        "static offsets"};
    return check >= 0 && check < (int)(sizeof names / sizeof names[0]) ? names[check]
                                                                         : "";
}

/* ---- one subject folder --------------------------------------------------- */

const char *const ofm_validate_channels[OFM_VALIDATE_NCHANNELS] = {
    "TIBA", "HFTBA", "FFTBA", "FFHFA", "HXFFA", "HFTFL", "FETBA", "ArchHeightIndex"};

int ofm_validate_check_settings(const ofm_settings *over, ofm_error *err)
{
    if (over && over->version == OFM_V1_1)
        return ofm_error_set(err, OFM_EUSAGE, "Vicon's plug-in is v1.0: model 1.1 "
                             "cannot be validated against it");
    if (over && over->pig_mode == OFM_PIG_ONLY)
        return ofm_error_set(err, OFM_EUSAGE, "PiG mode only: validate compares the "
                             "OFM (and Plug-in Gait beside it: PiG on, off or auto)");
    return OFM_OK;
}

/* Calibrate on dir's static trial and process its walking trial as `ofm
 * process` does, v1.0; then read the reference. *ours and *ref set on
 * OFM_OK only. */
static int run_subject(const char *dir, const ofm_settings *over,
                       ofm_validate_result *out, ofm_outputs **ours, ofm_c3d **ref,
                       ofm_error *err)
{
    char path[4400];
    ofm_calib *cal = NULL;
    ofm_c3d *c = NULL;
    ofm_outputs *o = NULL;
    /* the combined pass, as ofm process runs it: the OFM's outputs are
     * those of ofm_run_static() + ofm_run_dynamic_c3d(), PiG's beside them
     * with over's PiG settings over the calibration's */
    ofm_process_info info;
    memset(&info, 0, sizeof info);
    snprintf(path, sizeof path, "%s/%s", dir, ofm_validate_trial_names[0]);
    int rc = ofm_trial_c3d_read(path, over, &c, NULL, 0, err);
    if (rc == OFM_OK)
        rc = ofm_calibrate_session_c3d(c, OFM_SESSION_CONSUME, path, over, &cal, NULL,
                                       err);
    ofm_c3d_free(c);
    c = NULL;
    if (rc == OFM_OK) { /* read as the static: over's markers: map too */
        snprintf(path, sizeof path, "%s/%s", dir, ofm_validate_trial_names[1]);
        rc = ofm_trial_c3d_read(path, over, &c, NULL, 0, err);
    }
    if (rc == OFM_OK) {
        ofm_settings dyn;
        ofm_dynamic_settings(c, cal, over, &dyn);
        rc = ofm_process_trial_c3d(c, path, cal, &dyn, over, 0, &o, &info, err);
        out->pig = info.pig;
        out->pig_values = info.pig_values;
    }
    ofm_c3d_free(c);
    ofm_calib_free(cal);
    if (rc == OFM_OK) {
        snprintf(path, sizeof path, "%s/%s", dir, ofm_validate_trial_names[2]);
        rc = ofm_c3d_read(path, ref, err);
    }
    if (rc != OFM_OK) {
        ofm_outputs_free(o);
        return rc;
    }
    out->nframes = o->nframes;
    snprintf(out->warning, sizeof out->warning, "%s", o->warning);
    *ours = o;
    return OFM_OK;
}

/* The counts, the worst judged component and the mean NRMSE of out's rows. */
static void summarise(ofm_validate_result *out)
{
    double sum = 0.0;
    size_t count = 0;
    out->worst = -1;
    for (size_t i = 0; i < out->nrows; i++) {
        const ofm_validate_row *r = &out->rows[i];
        int compared = 0;
        for (int k = 0; r->computed && k < (r->scalar ? 1 : 3); k++) {
            if (r->d[k].n > 0 && isfinite(r->d[k].rmse)) {
                compared = 1;
                if (r->d[k].n > out->frames_compared)
                    out->frames_compared = r->d[k].n;
            }
        }
        out->ncompared += (size_t)compared;
    }
    for (size_t i = 0; i < out->nrows; i++) {
        const ofm_validate_row *r = &out->rows[i];
        for (int k = 0; r->judged && k < (r->scalar ? 1 : 3); k++) {
            double x = r->d[k].nrmse;
            if (!isfinite(x))
                continue;
            sum += x;
            count++;
            if (out->worst < 0 || x > out->rows[out->worst].d[out->worst_comp].nrmse) {
                out->worst = (int)i;
                out->worst_comp = k;
            }
        }
    }
    out->mean_nrmse = count ? sum / (double)count : NAN;
}

int ofm_validate_subject(const char *dir, const ofm_settings *over,
                         ofm_validate_result *out, ofm_outputs **ours,
                         ofm_c3d **reference, ofm_error *err)
{
    ofm_outputs *o = NULL;
    ofm_c3d *ref = NULL;
    memset(out, 0, sizeof *out);
    out->worst = -1;
    out->mean_nrmse = NAN;
    if (ours)
        *ours = NULL;
    if (reference)
        *reference = NULL;
    if (!dir)
        return ofm_error_set(err, OFM_EUSAGE, "no subject folder");
    int rc = ofm_validate_check_settings(over, err);
    if (rc != OFM_OK)
        return rc;
    ofm_settings v;
    ofm_settings_init(&v);
    if (over)
        v = *over;
    v.version = OFM_V1_0; /* Vicon's plug-in is v1.0 */
    if ((rc = run_subject(dir, &v, out, &o, &ref, err)) != OFM_OK)
        return rc;
    int with_pig = v.pig_mode != OFM_PIG_OFF;
    for (size_t ch = 0; ch < OFM_VALIDATE_NCHANNELS; ch++)
        for (int side = 1; side >= 0; side--) {
            char name[40];
            snprintf(name, sizeof name, "%c%s", side ? 'R' : 'L',
                     ofm_validate_channels[ch]);
            /* a row when the reference computed it */
            out->nrows += (size_t)ofm_validate_compare_channel(
                o, ref, name, strcmp(ofm_validate_channels[ch], "ArchHeightIndex") == 0,
                &out->rows[out->nrows]);
        }
    if (with_pig) {
        /* PiG's rows, judged by the marker-diameter rule */
        ofm_validate_pig_compare(o, out->pig, &out->pig_values, ref, &out->pv);
        out->npig = out->pv.nrows;
        for (size_t i = 0; i < out->pv.nrows; i++)
            out->rows[out->nrows++] = out->pv.rows[i];
    }
    summarise(out);
    if (out->ncompared == 0) {
        /* nothing compared cannot be a pass */
        if (out->nrows == 0)
            rc = ofm_error_set(err, OFM_EMODEL, "%.4000s/%s: no OFM channel in common "
                               "(it has none of L/R TIBA, HFTBA, FFTBA, FFHFA, HXFFA, "
                               "HFTFL, FETBA, ArchHeightIndex%s)", dir,
                               ofm_validate_trial_names[2],
                               with_pig ? ", nor Plug-in Gait's PelvisAngles ... "
                                          "AbsAnkleAngle" : "");
        else
            rc = ofm_error_set(err, OFM_EMODEL, "%.4000s/%s: no frame where both "
                               "openofm's and Vicon's channels are valid (%zu "
                               "channel(s) in common)", dir, ofm_validate_trial_names[2],
                               out->nrows);
        ofm_outputs_free(o);
        ofm_c3d_free(ref);
        return rc;
    }
    if (ours)
        *ours = o;
    else
        ofm_outputs_free(o);
    if (reference)
        *reference = ref;
    else
        ofm_c3d_free(ref);
    return OFM_OK;
}

/* ---- one processed trial of an archive ------------------------------------ */

/* Frames compared in PiG's rows (the most of any component). */
static size_t pig_frames(const ofm_validate_pig *p)
{
    size_t m = 0;
    for (size_t i = 0; i < p->nrows; i++)
        for (int k = 0; p->rows[i].computed && k < 3; k++)
            if (p->rows[i].d[k].n > m)
                m = p->rows[i].d[k].n;
    return m;
}

int ofm_validate_trial_check(const char *path, const ofm_settings *over,
                             ofm_validate_trial *out, ofm_error *err)
{
    ofm_c3d *c = NULL;
    memset(out, 0, sizeof *out);
    if (!path)
        return ofm_error_set(err, OFM_EUSAGE, "no trial");
    /* the model's input: read with over's markers: map, as every command
     * reads a trial (the outputs it is compared with keep their names) */
    int rc = ofm_trial_c3d_read(path, over, &c, NULL, 0, err);
    int ofm = rc == OFM_OK && ofm_archive_is_trial(c);
    int pig = rc == OFM_OK && !(over && over->pig_mode == OFM_PIG_OFF) &&
              ofm_validate_has_pig(c);
    if (rc == OFM_OK && !ofm && !pig) {
        ofm_c3d_free(c);
        out->ignored = 1;
        return OFM_OK;
    }
    if (rc == OFM_OK && ofm)
        rc = ofm_archive_check(c, path, over, &out->t, err);
    if (rc == OFM_OK && pig)
        rc = ofm_validate_pig_stored(c, path, over, &out->pig, err);
    if (rc == OFM_OK && !ofm) {
        out->t.nframes = c->nframes;
        out->t.first_frame = c->first_frame;
        /* PiG's rows alone: nothing compared cannot be a pass */
        if (!out->pig.ran)
            rc = ofm_error_set(err, OFM_EMODEL, "%s: %s", path, out->pig.note);
        else if (pig_frames(&out->pig) == 0)
            rc = ofm_error_set(err, OFM_EMODEL, "%s: no frame where both openofm's "
                               "and the file's Plug-in Gait channels are valid", path);
    }
    ofm_c3d_free(c);
    return rc;
}

void ofm_validate_trial_free(ofm_validate_trial *t)
{
    if (t)
        ofm_archive_trial_free(&t->t);
}

/* ---- flat accessors ----------------------------------------------------- */

ofm_validate_result *ofm_capi_validate_subject(const char *dir, const ofm_settings *over,
                                               ofm_error *err)
{
    ofm_validate_result *v = malloc(sizeof *v);
    if (!v)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory"), NULL;
    if (ofm_validate_subject(dir, over, v, NULL, NULL, err) != OFM_OK) {
        free(v);
        return NULL;
    }
    return v;
}

size_t ofm_capi_validate_nrows(const ofm_validate_result *v)
{
    return v ? v->nrows : 0;
}

/* Row r's fields into the caller's pointers (each may be NULL). */
static void row_fields(const ofm_validate_row *r, const char **name, int *scalar,
                       int *pig, int *computed, int *judged, const ofm_diff **d)
{
    if (name)
        *name = r->name;
    if (scalar)
        *scalar = r->scalar;
    if (pig)
        *pig = r->pig;
    if (computed)
        *computed = r->computed;
    if (judged)
        *judged = r->judged;
    if (d)
        *d = r->d;
}

int ofm_capi_validate_row(const ofm_validate_result *v, size_t i, const char **name,
                          int *scalar, int *pig, int *computed, int *judged,
                          const ofm_diff **d)
{
    if (!v || i >= v->nrows)
        return -1;
    row_fields(&v->rows[i], name, scalar, pig, computed, judged, d);
    return 0;
}

int ofm_capi_validate_summary(const ofm_validate_result *v, size_t *nframes,
                              size_t *ncompared, size_t *frames_compared,
                              double *mean_nrmse, long *worst_row, int *worst_comp)
{
    if (!v)
        return -1;
    if (nframes)
        *nframes = v->nframes;
    if (ncompared)
        *ncompared = v->ncompared;
    if (frames_compared)
        *frames_compared = v->frames_compared;
    if (mean_nrmse)
        *mean_nrmse = v->mean_nrmse;
    if (worst_row)
        *worst_row = v->worst;
    if (worst_comp)
        *worst_comp = v->worst_comp;
    return 0;
}

const ofm_validate_pig *ofm_capi_validate_subject_pig(const ofm_validate_result *v)
{
    return v ? &v->pv : NULL;
}

int ofm_capi_validate_pig(const ofm_validate_pig *p, int *ran, double *marker_diameter,
                          const char **diameter_from, size_t *nrows, const char **check,
                          double *worst, const char **note)
{
    if (!p)
        return -1;
    if (ran)
        *ran = p->ran;
    if (marker_diameter)
        *marker_diameter = p->values.marker_diameter;
    if (diameter_from)
        *diameter_from = ofm_pig_md_from_name(p->values.marker_diameter_from);
    if (nrows)
        *nrows = p->nrows;
    if (check)
        *check = ofm_validate_pig_check_name(p->check);
    if (worst)
        *worst = p->worst;
    if (note)
        *note = p->note;
    return 0;
}

int ofm_capi_validate_pig_row(const ofm_validate_pig *p, size_t i, const char **name,
                              int *scalar, int *computed, int *judged, const ofm_diff **d)
{
    if (!p || i >= p->nrows)
        return -1;
    row_fields(&p->rows[i], name, scalar, NULL, computed, judged, d);
    return 0;
}

const char *ofm_capi_validate_warning(const ofm_validate_result *v)
{
    return v ? v->warning : NULL;
}

void ofm_capi_validate_free(ofm_validate_result *v)
{
    free(v);
}

ofm_validate_trial *ofm_capi_validate_trial(const char *path, const ofm_settings *over,
                                            ofm_error *err)
{
    ofm_validate_trial *t = malloc(sizeof *t);
    if (!t)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory"), NULL;
    if (ofm_validate_trial_check(path, over, t, err) != OFM_OK) {
        ofm_capi_validate_trial_free(t);
        return NULL;
    }
    return t;
}

int ofm_capi_validate_trial_info(const ofm_validate_trial *t, int *ignored, size_t *nframes,
                                 const char **plugin, const char **plugin_why,
                                 size_t *nchannels)
{
    if (!t)
        return -1;
    if (ignored)
        *ignored = t->ignored;
    if (nframes)
        *nframes = t->t.nframes;
    if (plugin)
        *plugin = t->t.nchannels ? ofm_plugin_name(t->t.plugin) : NULL;
    if (plugin_why)
        *plugin_why = t->t.plugin_why;
    if (nchannels)
        *nchannels = t->t.nchannels;
    return 0;
}

int ofm_capi_validate_trial_channel(const ofm_validate_trial *t, size_t i, const char **name,
                                    int *scalar, int *computed, const ofm_diff **d)
{
    if (!t || i >= t->t.nchannels)
        return -1;
    const ofm_archive_channel *ch = &t->t.channels[i];
    if (name)
        *name = ch->name;
    if (scalar)
        *scalar = ch->scalar;
    if (computed)
        *computed = ch->computed;
    if (d)
        *d = ch->d;
    return 0;
}

const ofm_validate_pig *ofm_capi_validate_trial_pig(const ofm_validate_trial *t)
{
    return t ? &t->pig : NULL;
}

void ofm_capi_validate_trial_free(ofm_validate_trial *t)
{
    ofm_validate_trial_free(t);
    free(t);
}
