/*
 * bench_kinetics.c — time of the Plug-in Gait inverse dynamics core
 * (ofm_kinetics_run: both legs, all 18 channels) on a Vicon trial with force
 * plates, fed with the trial's PiG bones (segment frames and joint centres)
 * and Vicon's ground reaction, i.e. exactly the work kinetics adds to
 * `ofm process` once frames and wrenches exist. Prints the median (and
 * min/max) of N runs in ms, and the same for the trial repeated to 100x its
 * length (scaling). Then the force-plate part on the same trial: reading
 * the plates (ofm_plates_read) and the ground reaction per foot
 * (ofm_grf_compute: box averages, contacts, stances, the automatic
 * assignment, the per-frame wrench; the AJC from the trial's xTIO bone),
 * and the two together with the core fed by our ground reaction: what
 * `--kinetics` adds to `ofm process` once the PiG kinematics exist.
 * Last, the whole combined pass in process (ofm_process_c3d: the OFM from
 * the trial's own calibration, Plug-in Gait, C3D and CSV written to a
 * temporary folder; then the C3D alone) with Kinetics off and on, in turn: the difference of
 * the medians is what kinetics add to `ofm process`, writing included.
 *
 *   bench_kinetics [trial.c3d [N]]
 * Defaults: ../shared/data/events/biomechZoo_HC002D06.c3d (2 plates, 255
 * frames at 100 Hz), N = 200. Target: median <= 1 ms.
 */
#include "ofm/c3d.h"
#include "ofm/forceplate.h"
#include "ofm/process.h"
#include "pig/grf.h"
#include "pig/kinetics.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static long point_of(const ofm_c3d *c, const char *name)
{
    for (size_t p = 0; p < c->npoints; p++) {
        const char *l = c->point_labels[p], *colon = strrchr(l, ':');
        if (strcmp(l, name) == 0 || (colon && strcmp(colon + 1, name) == 0))
            return (long)p;
    }
    return -1;
}

/* Point `name` (times scale) over rep copies of the trial: rep * n * 3. */
static double *traj(const ofm_c3d *c, const char *name, double scale, size_t rep)
{
    long p = point_of(c, name);
    double *x = p < 0 ? NULL : malloc(rep * c->nframes * 3 * sizeof *x);
    for (size_t r = 0; x && r < rep; r++)
        for (size_t f = 0; f < c->nframes; f++) {
            const float *s = ofm_c3d_sample(c, f, (size_t)p);
            for (int k = 0; k < 3; k++)
                x[3 * (r * c->nframes + f) + k] = ofm_c3d_sample_valid(s) ? s[k] * scale : NAN;
        }
    return x;
}

static geom_frame *bone(const ofm_c3d *c, const char *prefix, size_t rep)
{
    static const char *const tag[4] = {"O", "A", "L", "P"};
    double *t[4];
    for (int k = 0; k < 4; k++) {
        char name[16];
        snprintf(name, sizeof name, "%s%s", prefix, tag[k]);
        t[k] = traj(c, name, 1.0, rep);
    }
    size_t n = rep * c->nframes;
    geom_frame *f = t[0] && t[1] && t[2] && t[3] ? malloc(n * sizeof *f) : NULL;
    for (size_t i = 0; f && i < n; i++)
        for (int a = 0; a < 3; a++) {
            double d[3];
            v3_sub(d, t[a + 1] + 3 * i, t[0] + 3 * i);
            v3_unit(f[i].ax[a], d);
        }
    for (int k = 0; k < 4; k++)
        free(t[k]);
    return f;
}

/* Median time (ms) of nrun runs on the trial repeated rep times; -1 on
 * failure. plates: 0 the core alone on Vicon's GRF; 1 the plates and the
 * ground reaction alone (rep must be 1); 2 plates, ground reaction and
 * the core on it. */
static double measure(const ofm_c3d *c, size_t rep, int nrun, int plates, double *lo,
                      double *hi)
{
    size_t n = rep * c->nframes;
    double bm = 0, used = 0, corner = 0, centre[3] = {0, 0, 0};
    ofm_c3d_param_number(c, "PROCESSING", "Bodymass", 0, &bm);
    ofm_c3d_param_number(c, "FORCE_PLATFORM", "USED", 0, &used);
    for (size_t q = 0; q < 4 && used > 0; q++)
        for (int a = 0; a < 3; a++)
            if (ofm_c3d_param_number(c, "FORCE_PLATFORM", "CORNERS", q * 3 + a, &corner) == 0)
                centre[a] += corner / 4;
    ofm_kin_input in;
    memset(&in, 0, sizeof in);
    in.nframes = n;
    in.rate = c->point_rate;
    in.bodymass = bm;
    in.pelvis = bone(c, "PEL", rep);
    void *own[40];
    size_t nown = 0;
    own[nown++] = (void *)in.pelvis;
    unsigned char *stance[2];
    for (int s = 0; s < 2; s++) {
        char p[32];
        ofm_kin_leg *lg = &in.leg[s];
        snprintf(p, sizeof p, "%cFE", "LR"[s]);
        own[nown++] = (void *)(lg->femur = bone(c, p, rep));
        snprintf(p, sizeof p, "%cTI", "LR"[s]);
        own[nown++] = (void *)(lg->tibia = bone(c, p, rep));
        snprintf(p, sizeof p, "%cFO", "LR"[s]);
        own[nown++] = (void *)(lg->foot = bone(c, p, rep));
        snprintf(p, sizeof p, "%cFEP", "LR"[s]);
        own[nown++] = (void *)(lg->hjc = traj(c, p, 1, rep));
        snprintf(p, sizeof p, "%cFEO", "LR"[s]);
        own[nown++] = (void *)(lg->kjc = traj(c, p, 1, rep));
        snprintf(p, sizeof p, "%cTIO", "LR"[s]);
        own[nown++] = (void *)(lg->ajc = traj(c, p, 1, rep));
        lg->foot_length = 200;
        snprintf(p, sizeof p, "%cGroundReactionForce", "LR"[s]);
        own[nown++] = (void *)(lg->grf = traj(c, p, bm, rep));
        snprintf(p, sizeof p, "%cGroundReactionMoment", "LR"[s]);
        double *at = malloc(n * 3 * sizeof *at);
        own[nown++] = (void *)(lg->grm = traj(c, p, bm, rep));
        own[nown++] = at;
        for (size_t i = 0; at && i < n; i++)
            memcpy(at + 3 * i, centre, sizeof centre);
        lg->grm_at = at;
        own[nown++] = stance[s] = calloc(n, 1);
        lg->stance = stance[s];
    }
    double *out[OFM_KIN_NCHANNELS], *t = malloc((size_t)nrun * sizeof *t), med = -1;
    int ok = t != NULL;
    for (size_t k = 0; k < OFM_KIN_NCHANNELS; k++)
        ok = ok && (out[k] = malloc(n * 3 * sizeof **out)) != NULL;
    for (size_t k = 0; k < nown; k++)
        ok = ok && own[k] != NULL;
    ofm_error err;
    const double *ajc[2] = {in.leg[0].ajc, in.leg[1].ajc};
    for (int r = 0; ok && r < nrun; r++) {
        double t0 = plat_now();
        ofm_plates ps;
        ofm_grf g;
        memset(&g, 0, sizeof g);
        if (plates) {
            if (ofm_plates_read(c, &ps, &err) != 0) {
                fprintf(stderr, "bench_kinetics: %s\n", err.msg);
                ok = 0;
                break;
            }
            if (ofm_grf_compute(c, &ps, ajc, NULL, &g, NULL, &err) != 0) {
                fprintf(stderr, "bench_kinetics: %s\n", err.msg);
                ofm_plates_free(&ps);
                ok = 0;
                break;
            }
        }
        if (plates == 2)
            for (int s = 0; s < 2; s++) {
                in.leg[s].grf = g.force[s];
                in.leg[s].grm = g.moment[s];
                in.leg[s].grm_at = g.at[s];
            }
        if (plates != 1 && ofm_kinetics_run(&in, out, &err) != 0) {
            fprintf(stderr, "bench_kinetics: %s\n", err.msg);
            ok = 0;
        }
        if (plates) {
            ofm_grf_free(&g);
            ofm_plates_free(&ps);
        }
        t[r] = (plat_now() - t0) * 1e3;
    }

    if (ok) {
        qsort(t, (size_t)nrun, sizeof *t, cmp);
        med = t[nrun / 2];
        *lo = t[0];
        *hi = t[nrun - 1];
    } else {
        fprintf(stderr, "bench_kinetics: the trial lacks PiG bones or GRF, or memory\n");
    }
    for (size_t k = 0; k < OFM_KIN_NCHANNELS && t; k++)
        free(out[k]);
    for (size_t k = 0; k < nown; k++)
        free(own[k]);
    free(t);
    return med;
}

/* ofm_process_c3d on c with Kinetics off and on, nrun each in turn, the
 * C3D written and the CSV too when csv: medians into med[2] (ms); 0, or
 * -1. */
static int measure_pass(ofm_c3d *c, const char *path, int nrun, int csv, double med[2])
{
    ofm_error err;
    ofm_calib *cal = NULL;
    char dir[512], oc3d[600], ocsv[600];
    if (ofm_session_calib_from_c3d(c, path, &cal, &err) != 0) {
        fprintf(stderr, "bench_kinetics: %s\n", err.msg);
        return -1;
    }
    if (bench_tmpdir(dir, sizeof dir, "kinetics") != 0) {
        ofm_calib_free(cal);
        return -1;
    }
    snprintf(oc3d, sizeof oc3d, "%s/out.c3d", dir);
    snprintf(ocsv, sizeof ocsv, "%s/out.csv", dir);
    double *t = malloc(2 * (size_t)nrun * sizeof *t);
    int rc = t ? 0 : -1;
    for (int i = 0; rc == 0 && i < 2 * nrun; i++) {
        int on = i % 2;
        ofm_settings over;
        ofm_settings_init(&over);
        ofm_settings_set(&over, "PiG", "on", &err);
        ofm_settings_set(&over, "Kinetics", on ? "on" : "off", &err);
        ofm_process_info info;
        double t0 = plat_now();
        if (ofm_process_c3d(c, path, cal, &over, &over, oc3d, csv ? ocsv : NULL, 0, 0, &info,
                            NULL, &err) !=
                0 ||
            info.kinetics != on) {
            fprintf(stderr, "bench_kinetics: %s\n", err.msg);
            rc = -1;
        }
        t[(size_t)on * (size_t)nrun + (size_t)(i / 2)] = (plat_now() - t0) * 1e3;
    }
    for (int k = 0; rc == 0 && k < 2; k++) {
        qsort(t + (size_t)k * (size_t)nrun, (size_t)nrun, sizeof *t, cmp);
        med[k] = t[(size_t)k * (size_t)nrun + (size_t)nrun / 2];
    }
    free(t);
    bench_remove_tree(dir);
    ofm_calib_free(cal);
    return rc;
}

int main(int argc, char **argv)
{
    const char *path =
        argc > 1 ? argv[1] : "../shared/data/events/biomechZoo_HC002D06.c3d";
    int nrun = argc > 2 ? atoi(argv[2]) : 200;
    if (nrun < 1)
        nrun = 1;
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(path, &c, &err) != 0) {
        fprintf(stderr, "bench_kinetics: %s\n", err.msg);
        return 3;
    }
    double lo, hi, med = measure(c, 1, nrun, 0, &lo, &hi);
    if (med < 0) {
        ofm_c3d_free(c);
        return 5;
    }
    printf("kinetics core, %s: %zu frames, median %.3f ms (min %.3f, max %.3f) over %d runs "
           "(target <= 1 ms)\n",
           path, c->nframes, med, lo, hi, nrun);
    int nlong = nrun / 20 < 3 ? 3 : nrun / 20;
    med = measure(c, 100, nlong, 0, &lo, &hi);
    printf("the same repeated 100x: %zu frames, median %.2f ms (min %.2f, max %.2f) over %d runs\n",
           100 * c->nframes, med, lo, hi, nlong);
    double mp = measure(c, 1, nrun, 1, &lo, &hi);
    printf("force plates + ground reaction per foot: median %.3f ms (min %.3f, max %.3f)\n", mp,
           lo, hi);
    double mall = measure(c, 1, nrun, 2, &lo, &hi);
    printf("plates + ground reaction + kinetics core: median %.3f ms (min %.3f, max %.3f) "
           "(target <= 1 ms)\n", mall, lo, hi);
    double pass[2];
    int np = nrun / 4 < 20 ? 20 : nrun / 4;
    for (int csv = 0; csv < 2; csv++) {
        if (measure_pass(c, path, np, csv, pass) == 0)
            printf("ofm_process_c3d (OFM + PiG, %s): kinetics off median %.3f ms, on %.3f "
                   "ms: kinetics add %.3f ms (target <= 1 ms), %d runs each\n",
                   csv ? "C3D + CSV" : "C3D", pass[0], pass[1], pass[1] - pass[0], np);
        else
            med = -1;
    }
    if (mp < 0 || mall < 0)
        med = -1;
    ofm_c3d_free(c);
    return med < 0 ? 5 : 0;
}
