/*
 * test_grf_vicon.c — the ground reaction per foot (src/pig/grf.h) against
 * Vicon's own L/RGroundReactionForce, L/RGroundReactionMoment and
 * L/RNormalisedGRF on the shared Vicon trials with force plates:
 *  - the automatic plate assignment against the one recovered from Vicon's
 *    GRF (the plate whose box-averaged force Vicon's equals, frame by
 *    frame), and the plate stances against the trial's (lab) events;
 *  - every channel frame by frame: worst max and RMS over x, y, z, and the
 *    frames valid on one side only (validity: Vicon's rule of grf.h);
 *  - the ankle joint centre is Vicon's own (the xTIO bone, float32) so
 *    that no Plug-in Gait kinematics are needed; the ankle marker instead
 *    is reported (not asserted);
 *  - the progression axis by Plug-in Gait's rule (PIG_NOTES 9.7) and the
 *    NormalisedGRF axis by the file's software version (grf.h).
 * Trials where the automatic rule cannot decide (a foot not wholly on the
 * plate: two Nexus 1.4 trials) are run again with the assignment Vicon
 * used given as the override, as a user would with --plates. Prints the
 * per-channel table of docs/kinetics.md (OFM_GRF_VERBOSE=1: per trial).
 */
#include "testutil.h"

#include "ofm/c3d.h"
#include "ofm/forceplate.h"
#include "ofm/gait.h"
#include "pig/grf.h"
#include "pig/kinetics.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Asserted (about 2-3x the worst achieved, docs/kinetics.md); the issue's
 * targets are 1e-5 N/kg and 5e-3 N.mm/kg. */
#define TOL_GRF 2e-6  /* N/kg */
#define TOL_GRM 1.5e-3 /* N.mm/kg */
#define TOL_NGRF 3e-5 /* % body weight */
#define MATCH 2e-4    /* N/kg: Vicon's GRF equals a plate's */
#define EVENT_FRAMES 3.0 /* a stance's ends from the lab's events (the lab's
                          * own plate threshold: 0-3 frames measured) */

typedef struct trial {
    const char *name;
    int vicon_kinetics;   /* 0: Vicon's GRF not comparable (treadmill) */
    const char *override; /* NULL, or the --plates that reproduce Vicon's */
    const char *expect;   /* automatic assignment expected */
    const char *vicon;    /* plates Vicon's GRF uses (from its values) */
    long known_mis[2];    /* validity mismatches expected per side (the
                             override's run when there is one) */
    int ngrf_filled;      /* NormalisedGRF gap-filled in the file: its
                             validity is not Vicon's (values still compared) */
} trial;

static const trial trials[] = {
    {"gaitalytics_test_small", 1, NULL, "L=2,R=1+4", "L=2,R=1+4", {0, 0}, 0},
    {"biomechZoo_HC002D06", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC030A05", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC031A06", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC032A03", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC033A10", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC036A10", 1, NULL, "L=2,R=1", "L=2,R=1", {0, 0}, 0},
    {"biomechZoo_HC038A11", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC039A17", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC040A14", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC044A15", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC050A11", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"biomechZoo_HC055A09", 1, NULL, "L=1,R=2", "L=1,R=2", {0, 0}, 0},
    {"BTKData_FunctionalWalk", 1, NULL, "L=2+3,R=1", "L=2+3,R=1", {0, 0}, 0},
    {"BTKData_PiG_Motion3_FF", 1, NULL, "L=1+3,R=2", "L=1+3,R=2", {0, 0}, 1},
    /* the right heel lands 50 mm behind plate 1, and the left heel lands
     * on plate 2 within 30 mm of plate 1: undecided */
    {"BTKData_PiG_Motion-FlatFoot-Full", 1, "L=2,R=1", "L=2,R=-", "L=2,R=1", {0, 0}, 0},
    /* the left toe leaves plate 2 over its front edge: undecided */
    {"BTKData_PiG_Motion-FlatFoot-One", 1, "L=2,R=1", "L=-,R=1", "L=2,R=1", {0, 0}, 0},
    /* the left heel lands behind plate 1: undecided; the right foot's
     * markers are missing while it stands on plate 2, and Vicon gives that
     * plate to the left foot for the 22 frames its ankle passes over it */
    {"BTKData_PiG_Motion-FlatFoot-Hole", 1, "L=1,R=2", "L=-,R=-", "L=1+2,R=2", {22, 0}, 0},
    /* Vicon's GRF there is not the plates' box average (up to 10 N off):
     * the assignment and the events only */
    {"gaitalytics_treadmill_events", 0, NULL, "L=1,R=2", "", {0, 0}, 0},
};
#define NTRIALS (sizeof trials / sizeof trials[0])

static int verbose;

enum { Q_GRF = 0, Q_GRM = 1, Q_NGRF = 2 };
static const char *const qname[3] = {"GroundReactionForce", "GroundReactionMoment",
                                     "NormalisedGRF"};
static double worst_max[2][3], worst_rms[2][3];
static long total_mis[2][3];

/* ---- file helpers --------------------------------------------------------- */

static double *trajectory(const ofm_c3d *c, const char *name)
{
    long p = test_point_of(c, name);
    if (p < 0)
        return NULL;
    double *x = malloc(c->nframes * 3 * sizeof *x);
    for (size_t f = 0; x && f < c->nframes; f++) {
        const float *s = ofm_c3d_sample(c, f, (size_t)p);
        for (int k = 0; k < 3; k++)
            x[3 * f + k] = ofm_c3d_sample_valid(s) ? s[k] : NAN;
    }
    return x;
}

static double *side_traj(const ofm_c3d *c, int side, const char *name)
{
    char full[48];
    snprintf(full, sizeof full, "%c%s", "LR"[side], name);
    return trajectory(c, full);
}

/* Plug-in Gait's progression axis (PIG_NOTES 9.7): LASI's travel when over
 * 800 mm, else the way the pelvis faces over the middle tenth. */
static void progression(const ofm_c3d *c, double x[3])
{
    double *lasi = trajectory(c, "LASI"), *rasi = trajectory(c, "RASI");
    double *sacr = trajectory(c, "SACR"), *lpsi = trajectory(c, "LPSI"),
           *rpsi = trajectory(c, "RPSI");
    size_t n = c->nframes;
    double d[2] = {0, 0};
    long f0 = -1, f1 = -1;
    for (size_t i = 0; lasi && i < n; i++)
        if (!isnan(lasi[3 * i])) {
            if (f0 < 0)
                f0 = (long)i;
            f1 = (long)i;
        }
    if (f0 >= 0)
        for (int k = 0; k < 2; k++)
            d[k] = lasi[3 * f1 + k] - lasi[3 * f0 + k];
    if (!(hypot(d[0], d[1]) > 800.0)) {
        d[0] = d[1] = 0;
        for (size_t i = n * 45 / 100; lasi && rasi && i <= n * 55 / 100 && i < n; i++) {
            double back[2];
            int ok = 0;
            if (sacr && !isnan(sacr[3 * i])) {
                back[0] = sacr[3 * i];
                back[1] = sacr[3 * i + 1];
                ok = 1;
            } else if (lpsi && rpsi && !isnan(lpsi[3 * i]) && !isnan(rpsi[3 * i])) {
                back[0] = (lpsi[3 * i] + rpsi[3 * i]) / 2;
                back[1] = (lpsi[3 * i + 1] + rpsi[3 * i + 1]) / 2;
                ok = 1;
            }
            if (!ok || isnan(lasi[3 * i]) || isnan(rasi[3 * i]))
                continue;
            for (int k = 0; k < 2; k++)
                d[k] += (lasi[3 * i + k] + rasi[3 * i + k]) / 2 - back[k];
        }
    }
    x[0] = x[1] = x[2] = 0;
    if (fabs(d[0]) >= fabs(d[1]))
        x[0] = d[0] > 0 ? 1 : -1;
    else
        x[1] = d[1] > 0 ? 1 : -1;
    free(lasi);
    free(rasi);
    free(sacr);
    free(lpsi);
    free(rpsi);
}

/* ---- comparison --------------------------------------------------------------- */

static long compare(const double *ours, const double *vic, size_t n, double *mx, double *rms,
                    const char *what)
{
    long mis = 0, nb = 0;
    double m = 0, s = 0;
    for (size_t i = 0; i < n; i++) {
        int a = !isnan(ours[3 * i]), b = vic && !isnan(vic[3 * i]);
        if (a != b) {
            if (verbose && mis < 4)
                printf("      %s frame %zu: ours %s, Vicon's %s\n", what, i,
                       a ? "valid" : "invalid", b ? "valid" : "invalid");
            mis++;
            continue;
        }
        if (!a)
            continue;
        for (int k = 0; k < 3; k++) {
            double d = fabs(ours[3 * i + k] - vic[3 * i + k]);
            m = d > m ? d : m;
            s += d * d;
        }
        nb += 3;
    }
    *mx = m;
    *rms = nb ? sqrt(s / (double)nb) : 0.0;
    return mis;
}

/* The plates whose box-averaged force Vicon's GRF of each side equals in
 * some frame; *unmatched counts Vicon's valid frames that equal none. */
static void vicon_assignment(const ofm_c3d *c, const ofm_plates *ps, double bm,
                             unsigned mask[2], long *unmatched)
{
    *unmatched = 0;
    for (int s = 0; s < 2; s++) {
        mask[s] = 0;
        double *g = side_traj(c, s, "GroundReactionForce");
        for (size_t f = 0; g && f < c->nframes; f++) {
            if (isnan(g[3 * f]))
                continue;
            int hit = 0;
            for (size_t p = 0; p < ps->n; p++) {
                ofm_wrench w;
                if (ofm_plate_wrench_frame(c, ps, &ps->plate[p], f, &w) != 0)
                    continue;
                int eq = 1;
                for (int a = 0; a < 3; a++)
                    eq = eq && fabs(w.force[a] / bm - g[3 * f + a]) < MATCH;
                if (eq) {
                    mask[s] |= 1u << p;
                    hit = 1;
                }
            }
            *unmatched += !hit;
        }
        free(g);
    }
}

static void mask_text(const unsigned m[2], char *buf, size_t size)
{
    size_t len = 0;
    for (int s = 0; s < 2; s++) {
        len += (size_t)snprintf(buf + len, size - len, "%s%c=", s ? "," : "", "LR"[s]);
        int any = 0;
        for (unsigned p = 0; p < 32; p++)
            if (m[s] >> p & 1u) {
                len += (size_t)snprintf(buf + len, size - len, "%s%u", any ? "+" : "", p + 1);
                any = 1;
            }
        if (!any)
            len += (size_t)snprintf(buf + len, size - len, "-");
    }
}

/* Each contact given to a foot begins at one of that side's lab Foot
 * Strikes and ends at its next Foot Off (within EVENT_FRAMES frames), unless
 * loaded at a trial end. */
static void check_events(const char *name, const ofm_c3d *c, const ofm_grf_report *rep)
{
    ofm_events ev;
    ofm_error err;
    ofm_error_clear(&err);
    CHECK(ofm_events_read(c, &ev, &err) == 0);
    size_t checked = 0;
    for (size_t i = 0; i < rep->nnotes; i++) {
        const ofm_grf_note *nt = &rep->note[i];
        if (nt->side < 0)
            continue;
        ofm_event_context ctx = nt->side == 0 ? OFM_CONTEXT_LEFT : OFM_CONTEXT_RIGHT;
        for (int end = 0; end < 2; end++) {
            double t = end ? nt->t_off : nt->t_on;
            if (isnan(t))
                continue;
            double best = INFINITY;
            for (size_t k = 0; k < ev.n; k++) {
                const ofm_event *e = &ev.ev[k];
                ofm_event_kind kind = ofm_event_kind_of(e);
                if (e->context != ctx ||
                    kind != (end ? OFM_EVENT_FOOT_OFF : OFM_EVENT_FOOT_STRIKE))
                    continue;
                double d = fabs(e->time - t) * c->point_rate;
                best = d < best ? d : best;
            }
            if (verbose)
                printf("    plate %zu %c %s at %.3f s: lab event %.2f frames away\n",
                       nt->plate + 1, "LR"[nt->side], end ? "off" : "on", t, best);
            CHECK_MSG(best <= EVENT_FRAMES,
                      "%s: plate %zu %s contact %s at %.3f s has no %s lab event within %g "
                      "frames (nearest %.2f)", name, nt->plate + 1, nt->side ? "R" : "L",
                      end ? "ends" : "starts", t, end ? "Foot Off" : "Foot Strike",
                      EVENT_FRAMES, best);
            checked++;
        }
    }
    printf("  %zu contact ends of the assigned stances at the lab's events (<= %g frames)\n",
           checked, EVENT_FRAMES);
    ofm_events_free(&ev);
}

/* NormalisedGRF from Vicon's own GRF with our axis rule: checks the rule
 * where our GRF is not comparable (the treadmill: Nexus 2.14, progression
 * by the pelvis). */
static void check_ngrf_axis(const trial *t, const ofm_c3d *c)
{
    size_t n = c->nframes;
    double prog[3], xax[3];
    progression(c, prog);
    ofm_grf_ngrf_axis(prog, ofm_grf_ngrf_legacy(c, NULL, 0), xax);
    for (int s = 0; s < 2; s++) {
        double *g = side_traj(c, s, "GroundReactionForce");
        double *vic = side_traj(c, s, "NormalisedGRF"), mx = 0;
        size_t nb = 0;
        for (size_t f = 0; g && vic && f < n; f++) {
            if (isnan(g[3 * f]) || isnan(vic[3 * f]))
                continue;
            double one[3];
            ofm_kin_normalised_grf(1, g + 3 * f, xax, s, one);
            for (int a = 0; a < 3; a++)
                mx = fmax(mx, fabs(one[a] - vic[3 * f + a]));
            nb++;
        }
        printf("  %cNormalisedGRF from Vicon's GRF: max %.2e over %zu frames\n", "LR"[s], mx, nb);
        CHECK_MSG(g && vic && nb > 0 && mx <= TOL_NGRF,
                  "%s %cNormalisedGRF from Vicon's GRF with x = %+g %+g: max %.3g", t->name,
                  "LR"[s], xax[0], xax[1], mx);
        free(g);
        free(vic);
    }
}

/* ---- one trial --------------------------------------------------------------- */

/* Compare our channels with Vicon's; returns the validity mismatches of
 * GroundReactionForce per side in mis[]. */
static void compare_channels(const trial *t, const ofm_c3d *c, const ofm_grf *g, double bm,
                             int assert_values, long mis_out[2])
{
    size_t n = c->nframes;
    double prog[3], xax[3];
    char why[160];
    progression(c, prog);
    int legacy = ofm_grf_ngrf_legacy(c, why, sizeof why);
    ofm_grf_ngrf_axis(prog, legacy, xax);
    printf("  progression %+g %+g; NormalisedGRF x %+g %+g (%s)\n", prog[0], prog[1], xax[0],
           xax[1], why);
    double *f = malloc(n * 3 * sizeof *f), *m = malloc(n * 3 * sizeof *m);
    for (int s = 0; s < 2; s++) {
        ofm_grf_channels(g, s, bm, f, m);
        double *ours[3] = {f, m, NULL};
        double *ng = malloc(n * 3 * sizeof *ng);
        ofm_kin_normalised_grf(n, f, xax, s, ng);
        ours[2] = ng;
        for (int q = 0; q < 3; q++) {
            double *vic = side_traj(c, s, qname[q]), mx, rms;
            char what[48];
            snprintf(what, sizeof what, "%c%s", "LR"[s], qname[q]);
            CHECK_MSG(vic != NULL, "%s lacks %s", t->name, what);
            long mis = compare(ours[q], vic, n, &mx, &rms, what);
            printf("  %-21s max %.2e rms %.2e mismatches %ld\n", what, mx, rms, mis);
            if (q == Q_GRF)
                mis_out[s] = mis;
            else if (!(q == Q_NGRF && t->ngrf_filled))
                CHECK_MSG(mis == mis_out[s], "%s %s: %ld mismatches, GRF has %ld", t->name,
                          what, mis, mis_out[s]);
            if (assert_values) {
                double tol = q == Q_GRF ? TOL_GRF : q == Q_GRM ? TOL_GRM : TOL_NGRF;
                CHECK_MSG(mx <= tol, "%s %s: max %.3g > %.3g", t->name, what, mx, tol);
                if (mx > worst_max[s][q])
                    worst_max[s][q] = mx;
                if (rms > worst_rms[s][q])
                    worst_rms[s][q] = rms;
                if (!(q == Q_NGRF && t->ngrf_filled))
                    total_mis[s][q] += mis;
            }
            free(vic);
        }
        free(ng);
    }
    free(f);
    free(m);
}

static void run_trial(const trial *t)
{
    char rel[128];
    snprintf(rel, sizeof rel, "data/events/%s.c3d", t->name);
    ofm_c3d *c = NULL;
    ofm_error err;
    ofm_error_clear(&err);
    if (ofm_c3d_read(test_shared_path(rel), &c, &err) != 0) {
        CHECK_MSG(0, "%s: %s", rel, err.msg);
        return;
    }
    double bm = 0;
    CHECK(ofm_c3d_param_number(c, "PROCESSING", "Bodymass", 0, &bm) == 0 && bm > 0);
    ofm_plates ps;
    CHECK(ofm_plates_read(c, &ps, &err) == 0);
    printf("%s: %zu frames, %g Hz, %zu plates, Bodymass %g kg\n", t->name, c->nframes,
           c->point_rate, ps.n, bm);
    double *ajc[2] = {side_traj(c, 0, "TIO"), side_traj(c, 1, "TIO")};
    CHECK_MSG(ajc[0] && ajc[1], "%s: no LTIO/RTIO (Vicon's AJC)", t->name);

    /* automatic */
    ofm_grf g;
    ofm_grf_report rep;
    CHECK(ofm_grf_compute(c, &ps, (const double *const *)ajc, NULL, &g, &rep, &err) == 0);
    unsigned vm[2];
    long unmatched;
    char vtext[64];
    vicon_assignment(c, &ps, bm, vm, &unmatched);
    mask_text(vm, vtext, sizeof vtext);
    printf("  automatic: %s\n", rep.summary);
    printf("  Vicon's (from its GRF): %s%s\n", vtext,
           t->vicon_kinetics ? "" : " (not comparable)");
    for (size_t i = 0; verbose && i < rep.nnotes; i++)
        printf("    contact plate %zu frames %zu..%zu: %c %s\n", rep.note[i].plate + 1,
               rep.note[i].f_on, rep.note[i].f_off, rep.note[i].side < 0 ? '-' : "LR"[rep.note[i].side],
               rep.note[i].why);
    CHECK_MSG(strcmp(rep.assignment, t->expect) == 0, "%s: automatic assignment %s, expected %s",
              t->name, rep.assignment, t->expect);
    if (t->vicon_kinetics) {
        CHECK_MSG(unmatched == 0, "%s: %ld of Vicon's GRF frames match no plate", t->name,
                  unmatched);
        CHECK_MSG(strcmp(vtext, t->vicon) == 0, "%s: Vicon's assignment %s, expected %s",
                  t->name, vtext, t->vicon);
        if (t->override)
            CHECK_MSG(rep.nundecided > 0 && strstr(rep.summary, "undecided"),
                      "%s: the automatic rule should leave a contact undecided", t->name);
    }
    check_events(t->name, c, &rep);
    check_ngrf_axis(t, c);
    long mis[2] = {0, 0};
    if (t->vicon_kinetics && !t->override) {
        compare_channels(t, c, &g, bm, 1, mis);
        for (int s = 0; s < 2; s++)
            CHECK_MSG(mis[s] == t->known_mis[s], "%s %cGroundReactionForce: %ld validity "
                      "mismatches, expected %ld", t->name, "LR"[s], mis[s], t->known_mis[s]);
        /* the ankle marker instead of the AJC: a diagnostic */
        ofm_grf gm;
        CHECK(ofm_grf_compute(c, &ps, NULL, NULL, &gm, NULL, &err) == 0);
        long mm = 0;
        for (int s = 0; s < 2; s++)
            for (size_t f = 0; f < c->nframes; f++)
                mm += isnan(gm.force[s][3 * f]) != isnan(g.force[s][3 * f]);
        printf("  with the ankle markers for the AJC: %ld frames differ\n", mm);
        ofm_grf_free(&gm);
    }
    ofm_grf_free(&g);

    if (t->override) {
        unsigned mask[2];
        CHECK(ofm_fp_assignment_parse(t->override, ps.n, mask, &err) == 0);
        ofm_grf_opts opt = {mask, NULL};
        CHECK(ofm_grf_compute(c, &ps, (const double *const *)ajc, &opt, &g, &rep, &err) == 0);
        printf("  override %s: %s\n", t->override, rep.summary);
        CHECK_MSG(rep.manual && strcmp(rep.assignment, t->override) == 0,
                  "%s: with %s the plates used are %s", t->name, t->override,
                  rep.assignment);
        compare_channels(t, c, &g, bm, 1, mis);
        for (int s = 0; s < 2; s++)
            CHECK_MSG(mis[s] == t->known_mis[s], "%s %cGroundReactionForce (override): %ld "
                      "validity mismatches, expected %ld", t->name, "LR"[s], mis[s],
                      t->known_mis[s]);
        ofm_grf_free(&g);
    }
    free(ajc[0]);
    free(ajc[1]);
    ofm_plates_free(&ps);
    ofm_c3d_free(c);
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("needs ../shared (Vicon-processed trials with force plates in data/events/)");
    const char *v = getenv("OFM_GRF_VERBOSE");
    verbose = v ? atoi(v) : 0;
    for (size_t k = 0; k < NTRIALS; k++)
        run_trial(&trials[k]);
    printf("\nworst over the trials with Vicon kinetics (max / RMS over x, y, z; N/kg, "
           "N.mm/kg, %% BW):\n");
    for (int s = 0; s < 2; s++)
        for (int q = 0; q < 3; q++)
            printf("  %c%-21s %.2e / %.2e  mismatches %ld\n", "LR"[s], qname[q],
                   worst_max[s][q], worst_rms[s][q], total_mis[s][q]);
    return test_finish();
}
