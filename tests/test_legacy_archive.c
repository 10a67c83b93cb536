/*
 * test_legacy_archive.c — the 12 walks of ../shared/data/events/
 * biomechZoo_*.c3d (children, Nexus 2.2.3: Vicon's older OFM plug-in's
 * outputs and calibration in PROCESSING) checked against openofm with the
 * calibration each holds (ofm_archive_check, ofm/archive.h): every trial
 * processed; the older plug-in found in each; the runs of Vicon's pipeline
 * its HE1 shows per foot; with ViconReruns auto every OFM channel within
 * the target of Vicon's on every frame (frame 0 apart where 2 or more runs
 * are rebuilt) on the 11 trials where a run count fits (HC030A05's right
 * HE1 fits none: reported, its left checked); with one run (the model as it
 * should be) the hindfoot differs as Vicon's defect makes it; with the 2020
 * rules (REPLACE4 without the last frame) the other channels differ too.
 * Prints the per-trial table docs/model-v1.0.md quotes. Skips (77) without
 * ../shared.
 */
#include "ofm/archive.h"
#include "ofm/c3d.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const TRIALS[] = {
    "HC002D06", "HC030A05", "HC031A06", "HC032A03", "HC033A10", "HC036A10",
    "HC038A11", "HC039A17", "HC040A14", "HC044A15", "HC050A11", "HC055A09"};
enum { NTRIALS = sizeof TRIALS / sizeof TRIALS[0], NCH = 8 };

/* Achieved (ViconReruns auto, the 11 trials + HC030A05's left foot):
 * hindfoot angles (HFTFL, HFTBA, FFHFA) 9.2e-4 deg, the other angles
 * 3.2e-5 deg, ArchHeightIndex 3.9e-6 % of foot length. Limits: the
 * issue's target (1e-3 deg, the precision of Vicon's 6-digit %-values)
 * for the hindfoot, about 3x the achieved level for the rest. */
#define LIM_HINDFOOT 1e-3
#define LIM_OTHER 1e-4
#define LIM_ARCH 1e-5

static int hindfoot(const char *ch)
{
    return strstr(ch, "HFTFL") || strstr(ch, "HFTBA") || strstr(ch, "FFHFA");
}

/* Largest |difference| of a channel over its components (NaN: none). */
static double worst_of(const ofm_archive_channel *ch)
{
    double w = NAN;
    for (int k = 0; k < (ch->scalar ? 1 : 3); k++)
        if (ch->d[k].n && !(ch->d[k].max_abs <= w))
            w = ch->d[k].max_abs;
    return w;
}

/* Largest |difference| of channel base (both feet, or one foot: side 'L',
 * 'R'; 0 both) in t. */
static double worst_channel(const ofm_archive_trial *t, const char *base, char side)
{
    double w = NAN;
    for (size_t i = 0; i < t->nchannels; i++) {
        const ofm_archive_channel *ch = &t->channels[i];
        if (strcmp(ch->name + 1, base) != 0 || (side && ch->name[0] != side))
            continue;
        double x = worst_of(ch);
        if (!(x <= w))
            w = x;
    }
    return w;
}

static int check(const ofm_c3d *c, const char *name, int plugin, int reruns,
                 ofm_archive_trial *t)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    s.plugin = plugin;
    s.vicon_reruns = reruns;
    int rc = ofm_archive_check(c, name, &s, t, &err);
    CHECK_MSG(rc == OFM_OK, "%s: %s", name, rc ? err.msg : "");
    return rc;
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("../shared is absent (the biomechZoo walks: ../shared/data/events/)");
    printf("per trial, ViconReruns auto: Vicon plug-in, runs its HE1 shows (left, right), "
           "largest |openofm - Vicon| per channel over both feet on every frame\n"
           "(frame 0 apart where 2 or more runs are rebuilt; deg, ArchHeightIndex "
           "in %% of foot length)\n");
    printf("%-9s %-7s %4s %4s", "trial", "plug-in", "kL", "kR");
    for (int c = 0; c < NCH; c++)
        printf(" %9.9s", ofm_archive_channels[c]);
    printf(" %9s %9s %9s\n", "frame 0", "1 run", "2020");
    double worst_hf = 0, worst_other = 0, worst_arch = 0, min_one_run = INFINITY;
    double worst_frame0 = 0;
    int processed = 0, n2020 = 0;
    for (int i = 0; i < NTRIALS; i++) {
        char rel[128];
        snprintf(rel, sizeof rel, "data/events/biomechZoo_%s.c3d", TRIALS[i]);
        const char *path = test_shared_path(rel);
        ofm_c3d *c = NULL;
        ofm_error err;
        if (!path || ofm_c3d_read(path, &c, &err) != OFM_OK) {
            CHECK_MSG(0, "%s: cannot read", rel);
            continue;
        }
        ofm_archive_trial t, one, v2020;
        int rc = check(c, TRIALS[i], OFM_PLUGIN_AUTO, 0, &t);
        int rc1 = check(c, TRIALS[i], OFM_PLUGIN_AUTO, -1, &one);
        int rc2 = check(c, TRIALS[i], OFM_PLUGIN_2020, -1, &v2020);
        ofm_c3d_free(c);
        if (rc || rc1 || rc2) {
            ofm_archive_trial_free(&t);
            ofm_archive_trial_free(&one);
            ofm_archive_trial_free(&v2020);
            continue;
        }
        processed++;
        int fits[2];
        for (int s = 0; s < 2; s++)
            fits[s] = t.found.compared[s] && t.found.k[s] >= 1;
        char k[2][8];
        for (int s = 0; s < 2; s++) {
            if (fits[s])
                snprintf(k[s], sizeof k[s], "%d", t.found.k[s]);
            else
                snprintf(k[s], sizeof k[s], "none");
        }
        printf("%-9s %-7s %4s %4s", TRIALS[i], ofm_plugin_name(t.plugin), k[0], k[1]);
        for (int ch = 0; ch < NCH; ch++)
            printf(" %9.2e", worst_channel(&t, ofm_archive_channels[ch], 0));
        /* the frame 0 left out, the one-run hindfoot, the 2020 rules' tibia
         * and forefoot */
        double f0 = 0, hf1 = 0, w2020 = 0;
        for (size_t j = 0; j < t.nchannels; j++) {
            const ofm_archive_channel *a = &t.channels[j];
            if (isfinite(a->frame0_max))
                f0 = fmax(f0, a->frame0_max);
            CHECK_MSG(a->computed && a->only_file == 0 && a->only_ours == 0,
                      "%s %s: computed %d, valid in the file only %zu, ours only %zu",
                      TRIALS[i], a->name, a->computed, a->only_file, a->only_ours);
            int side = a->name[0] == 'R';
            if (!fits[side])
                continue; /* HC030A05 right: reported only */
            double w = worst_of(a);
            if (a->scalar)
                worst_arch = fmax(worst_arch, w);
            else if (hindfoot(a->name))
                worst_hf = fmax(worst_hf, w);
            else
                worst_other = fmax(worst_other, w);
        }
        for (int s = 0; s < 2; s++) {
            char side = s ? 'R' : 'L';
            if (fits[s] && t.found.k[s] >= 2) {
                hf1 = fmax(hf1, worst_channel(&one, "HFTBA", side));
                hf1 = fmax(hf1, worst_channel(&one, "FFHFA", side));
            }
            w2020 = fmax(w2020, worst_channel(&v2020, "FFTBA", side));
            w2020 = fmax(w2020, worst_channel(&v2020, "TIBA", side));
        }
        worst_frame0 = fmax(worst_frame0, f0);
        if (hf1 > 0)
            min_one_run = fmin(min_one_run, hf1);
        n2020 += w2020 > 1e-3;
        printf(" %9.2e %9.2e %9.2e\n", f0, hf1, w2020);
        CHECK_MSG(t.plugin == OFM_PLUGIN_LEGACY, "%s: the older plug-in not found",
                  TRIALS[i]);
        int hc030 = strcmp(TRIALS[i], "HC030A05") == 0;
        CHECK_MSG(hc030 ? fits[0] && !fits[1] && t.found.compared[1]
                        : fits[0] && fits[1],
                  "%s: run counts %d %d (HC030A05's right alone fits none)", TRIALS[i],
                  t.found.k[0], t.found.k[1]);
        for (int s = 0; s < 2; s++)
            CHECK_MSG(!fits[s] || (t.found.k[s] <= 3 && t.runs[s] == t.found.k[s]),
                      "%s: side %d k %d rebuilt %d", TRIALS[i], s, t.found.k[s],
                      t.runs[s]);
        ofm_archive_trial_free(&t);
        ofm_archive_trial_free(&one);
        ofm_archive_trial_free(&v2020);
    }
    printf("(frame 0: largest |difference| there where 2 or more runs are rebuilt, not "
           "known why; 1 run: largest hindfoot difference (HFTBA, FFHFA) with the heel "
           "of one run where the file's is of 2 or more; 2020: TIBA, FFTBA with the "
           "2020 rules)\n");
    printf("worst: hindfoot %.2e deg (limit %g), other angles %.2e deg (limit %g), "
           "ArchHeightIndex %.2e (limit %g); frame 0 up to %.3f deg; one run: the "
           "hindfoot off by %.3f deg at least; 2020 rules: TIBA/FFTBA off by more "
           "than 1e-3 deg in %d trials\n", worst_hf, LIM_HINDFOOT, worst_other,
           LIM_OTHER, worst_arch, LIM_ARCH, worst_frame0, min_one_run, n2020);
    CHECK_MSG(processed == NTRIALS, "%d of %d trials processed", processed, NTRIALS);
    CHECK(worst_hf > 0 && worst_hf < LIM_HINDFOOT);
    CHECK(worst_other > 0 && worst_other < LIM_OTHER);
    CHECK(worst_arch > 0 && worst_arch < LIM_ARCH);
    /* the rules matter: the heel of one run misses Vicon's re-run files by
     * 0.74 deg or more (achieved); the 2020 REPLACE4 (without the last
     * frame) misses by 7.6e-3 deg or more in 11 trials, not in HC040A14,
     * whose last frames hold none of the markers (the averages agree) */
    CHECK(min_one_run > 0.3);
    CHECK(n2020 >= 11);
    CHECK(worst_frame0 < 0.5);
    return test_finish();
}
