/*
 * test_validate_capi.c — one subject's and one archive trial's validation
 * in the library (ofm_validate_subject, ofm_validate_trial_check) and the
 * flat accessors the bindings read them through, on the shared Default
 * subject: Vicon's dynamic_processed.c3d holds 16 OFM channels (8 per
 * foot) and 12 Plug-in Gait angle channels over 205 frames, and its PiG ran
 * with 14 mm markers where the file records 8 mm (the knee's rows are the
 * diameter's: not judged, the pelvis's judged). What validating refuses
 * (v1.1, PiG only, no folder) is refused here too; nothing leaks (ASan).
 */
#include "ofm/validate.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int find_row(const ofm_validate_result *r, const char *name)
{
    for (size_t i = 0; i < r->nrows; i++)
        if (strcmp(r->rows[i].name, name) == 0)
            return (int)i;
    return -1;
}

static void subject(const char *dir)
{
    ofm_validate_result r;
    ofm_outputs *ours = NULL;
    ofm_c3d *ref = NULL;
    ofm_error err;
    CHECK(ofm_validate_subject(dir, NULL, &r, &ours, &ref, &err) == OFM_OK);
    CHECK(ours != NULL && ref != NULL);
    CHECK(r.nrows == 28 && r.npig == 12 && r.ncompared == 28);
    CHECK(r.nframes == 205 && r.frames_compared == 205);
    CHECK(r.pig && r.pv.check == OFM_PIG_REF_DIAMETER);
    int knee = find_row(&r, "RKneeAngles"), pelvis = find_row(&r, "RPelvisAngles");
    CHECK(knee >= 0 && !r.rows[knee].judged && r.rows[knee].pig);
    CHECK(pelvis >= 0 && r.rows[pelvis].judged);
    CHECK(r.worst >= 0 && r.rows[r.worst].judged && isfinite(r.mean_nrmse));
    /* the worst is the largest judged NRMSE, the mean over them */
    double sum = 0, max = 0;
    size_t n = 0;
    for (size_t i = 0; i < r.nrows; i++)
        for (int k = 0; r.rows[i].judged && k < (r.rows[i].scalar ? 1 : 3); k++)
            if (isfinite(r.rows[i].d[k].nrmse)) {
                sum += r.rows[i].d[k].nrmse;
                n++;
                max = r.rows[i].d[k].nrmse > max ? r.rows[i].d[k].nrmse : max;
            }
    CHECK(n > 0 && r.mean_nrmse == sum / (double)n);
    CHECK(r.rows[r.worst].d[r.worst_comp].nrmse == max);
    ofm_outputs_free(ours);
    ofm_c3d_free(ref);

    /* the accessors give the same rows; out of range is -1 */
    ofm_validate_result *h = ofm_capi_validate_subject(dir, NULL, &err);
    CHECK(h != NULL);
    CHECK(ofm_capi_validate_nrows(h) == r.nrows);
    for (size_t i = 0; h && i < r.nrows; i++) {
        const char *name = NULL;
        int scalar = -1, pig = -1, computed = -1, judged = -1;
        const ofm_diff *d = NULL;
        CHECK(ofm_capi_validate_row(h, i, &name, &scalar, &pig, &computed, &judged, &d) == 0);
        CHECK(name && strcmp(name, r.rows[i].name) == 0 && scalar == r.rows[i].scalar &&
              pig == r.rows[i].pig && computed == r.rows[i].computed &&
              judged == r.rows[i].judged);
        CHECK(d && memcmp(d, r.rows[i].d, sizeof r.rows[i].d) == 0);
    }
    CHECK(ofm_capi_validate_row(h, r.nrows, NULL, NULL, NULL, NULL, NULL, NULL) == -1);
    size_t nframes = 0, ncompared = 0, frames = 0, npig = 0;
    double mean = 0, worst = 0, md = 0;
    long wrow = -2;
    int wcomp = -1, ran = -1;
    const char *from = NULL, *check = NULL, *note = NULL;
    CHECK(ofm_capi_validate_summary(h, &nframes, &ncompared, &frames, &mean, &wrow,
                                    &wcomp) == 0);
    CHECK(nframes == r.nframes && ncompared == r.ncompared && frames == r.frames_compared &&
          mean == r.mean_nrmse && wrow == r.worst && wcomp == r.worst_comp);
    const ofm_validate_pig *p = ofm_capi_validate_subject_pig(h);
    CHECK(ofm_capi_validate_pig(p, &ran, &md, &from, &npig, &check, &worst, &note) == 0);
    CHECK(ran == 1 && md == 8.0 && npig == 12 && strcmp(check, "marker diameter") == 0);
    CHECK(from && from[0] && note && strstr(note, "14") != NULL);
    CHECK(ofm_capi_validate_pig_row(p, 12, NULL, NULL, NULL, NULL, NULL) == -1);
    CHECK(ofm_capi_validate_warning(h) && ofm_capi_validate_warning(h)[0] == '\0');
    ofm_capi_validate_free(h);
    CHECK(ofm_capi_validate_nrows(NULL) == 0 && ofm_capi_validate_warning(NULL) == NULL);
    CHECK(ofm_capi_validate_pig(NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL) == -1);

    /* with PiG off, the OFM's rows alone, the same numbers */
    ofm_settings off;
    ofm_settings_init(&off);
    off.pig_mode = OFM_PIG_OFF;
    ofm_validate_result o;
    CHECK(ofm_validate_subject(dir, &off, &o, NULL, NULL, &err) == OFM_OK);
    CHECK(o.nrows == 16 && o.npig == 0 && !o.pig);
    for (size_t i = 0; i < o.nrows && i < r.nrows; i++)
        CHECK(memcmp(&o.rows[i], &r.rows[i], sizeof o.rows[i]) == 0);
}

static void refusals(const char *dir)
{
    ofm_validate_result r;
    ofm_outputs *ours = (ofm_outputs *)&r; /* set to NULL on any failure */
    ofm_error err;
    ofm_settings s;
    ofm_settings_init(&s);
    s.version = OFM_V1_1;
    CHECK(ofm_validate_subject(dir, &s, &r, &ours, NULL, &err) == OFM_EUSAGE);
    CHECK(ours == NULL && strstr(err.msg, "v1.0") != NULL);
    ofm_settings_init(&s);
    s.pig_mode = OFM_PIG_ONLY;
    CHECK(ofm_validate_check_settings(&s, &err) == OFM_EUSAGE);
    CHECK(ofm_validate_check_settings(NULL, &err) == OFM_OK);
    CHECK(ofm_validate_subject(NULL, NULL, &r, NULL, NULL, &err) == OFM_EUSAGE);
    CHECK(ofm_capi_validate_subject(NULL, NULL, &err) == NULL && err.code == OFM_EUSAGE);
    /* a folder without the trials: the static trial named */
    CHECK(ofm_validate_subject("no/such/folder", NULL, &r, NULL, NULL, &err) == OFM_EIO);
    CHECK(strstr(err.msg, "no/such/folder/static.c3d") != NULL);
    CHECK(ofm_capi_validate_trial("no/such/trial.c3d", NULL, &err) == NULL);
    CHECK(err.code == OFM_EIO && strstr(err.msg, "no/such/trial.c3d") != NULL);
}

static void trial(const char *path)
{
    ofm_error err;
    ofm_validate_trial *t = ofm_capi_validate_trial(path, NULL, &err);
    CHECK(t != NULL);
    int ignored = -1;
    size_t nframes = 0, nch = 0, npig = 0;
    const char *plugin = NULL, *why = NULL, *check = NULL;
    CHECK(ofm_capi_validate_trial_info(t, &ignored, &nframes, &plugin, &why, &nch) == 0);
    CHECK(ignored == 0 && nframes == 205 && plugin != NULL && why != NULL && nch == 16);
    for (size_t i = 0; i < nch; i++) {
        const char *name = NULL;
        int scalar = -1, computed = -1;
        const ofm_diff *d = NULL;
        CHECK(ofm_capi_validate_trial_channel(t, i, &name, &scalar, &computed, &d) == 0);
        CHECK(name && computed == 1 && d && d[0].n > 0);
        CHECK(scalar == (strstr(name, "ArchHeightIndex") != NULL));
    }
    CHECK(ofm_capi_validate_trial_channel(t, nch, NULL, NULL, NULL, NULL) == -1);
    const ofm_validate_pig *p = ofm_capi_validate_trial_pig(t);
    CHECK(ofm_capi_validate_pig(p, NULL, NULL, NULL, &npig, &check, NULL, NULL) == 0);
    CHECK(npig == 12 && strcmp(check, "marker diameter") == 0);
    int judged = -1;
    const char *name = NULL;
    CHECK(ofm_capi_validate_pig_row(p, 0, &name, NULL, NULL, &judged, NULL) == 0);
    CHECK(name && strcmp(name, "RPelvisAngles") == 0 && judged == 1);
    ofm_capi_validate_trial_free(t);
    ofm_capi_validate_trial_free(NULL);
    CHECK(ofm_capi_validate_trial_info(NULL, NULL, NULL, NULL, NULL, NULL) == -1);
    CHECK(ofm_capi_validate_trial_pig(NULL) == NULL);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("no shared data (../shared/data/openofm/Default, or $OFM_SHARED)");
    char dir[4096], ref[4200];
    snprintf(dir, sizeof dir, "%s", test_shared_path("data/openofm/Default"));
    snprintf(ref, sizeof ref, "%s/dynamic_processed.c3d", dir);
    if (!test_exists(ref))
        test_skip("no Default subject in ../shared/data/openofm");
    subject(dir);
    refusals(dir);
    trial(ref);
    return test_finish();
}
