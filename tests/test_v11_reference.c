/*
 * test_v11_reference.c — OFM v1.1 on the Default trial against the openOFM
 * Python v1.1 (data/openofm/Default/reference-openofm-python-v1.1.csv,
 * frames 191-395; skipped without the shared data).
 *
 *  - HFTBA, FFTBA, FFHFA, HXFFA (every component, both sides) and
 *    ArchHeightIndex: RMSE <= 0.001 (deg / index units);
 *  - WFTBA (openOFM's whole foot, not in the paper): RMSE <= 0.001;
 *  - TIBA: the Python takes each angle as the arcsine of one dot product;
 *    ours is the exact zxy decomposition. The coronal component is exact in
 *    both (asin of M21), so Y must agree to 0.001; X and Z differ by second
 *    order terms and must stay below 2 deg everywhere.
 */
#include "ofm/c3d.h"
#include "ofm/model.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXCOLS 64
#define MAXROWS 400

typedef struct csv {
    int ncols;
    char name[MAXCOLS][40];
    int nrows;
    double v[MAXROWS][MAXCOLS];
} csv;

static int csv_read(const char *path, csv *c)
{
    FILE *f = fopen(path, "r");
    char line[8192];
    if (!f)
        return -1;
    memset(c, 0, sizeof *c);
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return -1;
    }
    for (char *tok = strtok(line, ",\r\n"); tok && c->ncols < MAXCOLS; tok = strtok(NULL, ",\r\n"))
        snprintf(c->name[c->ncols++], sizeof c->name[0], "%s", tok);
    while (c->nrows < MAXROWS && fgets(line, sizeof line, f)) {
        char *p = line;
        for (int k = 0; k < c->ncols; k++) {
            char *end;
            double x = strtod(p, &end);
            c->v[c->nrows][k] = end == p ? NAN : x;
            p = strchr(end, ',');
            if (!p)
                break;
            p++;
        }
        c->nrows++;
    }
    fclose(f);
    return 0;
}

static int csv_col(const csv *c, const char *name)
{
    for (int k = 0; k < c->ncols; k++)
        if (strcmp(c->name[k], name) == 0)
            return k;
    return -1;
}

/* RMSE and max |diff| of our component `comp` against a reference column,
 * frames matched by number. Returns the number of frames compared. */
static size_t diff(const ofm_outputs *o, const char *chan, int comp, const csv *r,
                   const char *col, double *rmse, double *maxd)
{
    const ofm_channel *ch = ofm_outputs_find(o, chan);
    int k = csv_col(r, col), kf = csv_col(r, "frame");
    size_t n = 0;
    double ss = 0;
    *rmse = *maxd = NAN;
    if (!ch || k < 0 || kf < 0)
        return 0;
    *maxd = 0;
    for (int i = 0; i < r->nrows; i++) {
        long f = (long)r->v[i][kf] - o->first_frame;
        if (f < 0 || (size_t)f >= o->nframes)
            continue;
        double a = ch->xyz[3 * (size_t)f + (size_t)comp], b = r->v[i][k];
        if (!isfinite(a) || !isfinite(b)) {
            *maxd = INFINITY; /* one side valid, the other not */
            continue;
        }
        ss += (a - b) * (a - b);
        *maxd = fmax(*maxd, fabs(a - b));
        n++;
    }
    *rmse = n ? sqrt(ss / (double)n) : NAN;
    return n;
}

/* all4 = 0: version 1.1; 1: version 1.0 with the four v1.1 switches */
static ofm_outputs *run_default(const char *dir, int all4)
{
    char sp[1100], dp[1100];
    ofm_c3d *cs = NULL, *cd = NULL;
    ofm_trial *ts = NULL, *td = NULL;
    ofm_calib *cal = NULL;
    ofm_outputs *out = NULL;
    ofm_error err;
    ofm_settings set;
    snprintf(sp, sizeof sp, "%s/static.c3d", dir);
    snprintf(dp, sizeof dp, "%s/dynamic.c3d", dir);
    ofm_settings_init(&set);
    int ok = ofm_c3d_read(sp, &cs, &err) == 0 && ofm_c3d_read(dp, &cd, &err) == 0 &&
             ofm_trial_from_c3d(cs, sp, &ts, &err) == 0 &&
             ofm_trial_from_c3d(cd, dp, &td, &err) == 0;
    CHECK_MSG(ok, "reading Default: %s", err.msg);
    if (ok) {
        ofm_settings_from_c3d(cs, &set);
        set.version = OFM_V1_1;
        if (all4) {
            set.version = OFM_V1_0;
            set.replace4 = 0;
            set.single_tibia = set.new_hindfoot_flat = set.new_hallux = 1;
        }
        ok = ofm_calibrate(ts, &set, &cal, &err) == 0 &&
             ofm_process_dynamic(td, cal, NULL, &out, &err) == 0;
        CHECK_MSG(ok, "v1.1 on Default: %s", err.msg);
    }
    ofm_calib_free(cal);
    ofm_trial_free(ts);
    ofm_trial_free(td);
    ofm_c3d_free(cs);
    ofm_c3d_free(cd);
    return out;
}

int main(void)
{
    const char *dir = test_shared_path("data/openofm/Default");
    if (!test_shared_dir())
        test_skip("shared data not found");
    char dirbuf[1024];
    snprintf(dirbuf, sizeof dirbuf, "%s", dir);
    char refp[1200];
    snprintf(refp, sizeof refp, "%s/reference-openofm-python-v1.1.csv", dirbuf);
    static csv ref;
    if (csv_read(refp, &ref) != 0)
        test_skip("reference-openofm-python-v1.1.csv not found");
    CHECK(ref.nrows == 205);
    ofm_outputs *o = run_default(dirbuf, 0);
    if (!o)
        return test_finish();

    static const char *const exact[] = {"HFTBA", "FFTBA", "FFHFA", "HXFFA"};
    printf("channel      RMSE X    max X     RMSE Y    max Y     RMSE Z    max Z\n");
    for (int side = 0; side < 2; side++) {
        char s = side ? 'R' : 'L';
        for (size_t c = 0; c < 6; c++) {
            const char *nm = c < 4 ? exact[c] : c == 4 ? "WFTBA" : "TIBA";
            char chan[32];
            snprintf(chan, sizeof chan, "%c%s", s, nm);
            printf("%-10s", chan);
            for (int k = 0; k < 3; k++) {
                char col[40];
                double rmse, maxd;
                snprintf(col, sizeof col, "%s_%c", chan, "XYZ"[k]);
                size_t n = diff(o, chan, k, &ref, col, &rmse, &maxd);
                printf("  %.2e  %.2e", rmse, maxd);
                CHECK_MSG(n == 205, "%s: %zu frames compared", col, n);
                if (c < 5 || (c == 5 && k == 1))
                    CHECK_MSG(rmse <= 0.001, "%s RMSE %g", col, rmse);
                if (c == 5)
                    CHECK_MSG(maxd < 2.0, "%s max %g", col, maxd);
            }
            printf("\n");
        }
        char chan[32];
        double rmse, maxd;
        snprintf(chan, sizeof chan, "%cArchHeightIndex", s);
        size_t n = diff(o, chan, 2, &ref, chan, &rmse, &maxd); /* value in Z */
        printf("%-18s RMSE %.2e max %.2e\n", chan, rmse, maxd);
        CHECK(n == 205);
        CHECK_MSG(rmse <= 0.001, "%s RMSE %g", chan, rmse);
    }
    /* the hallux coronal angle is identically zero in v1.1 */
    for (int side = 0; side < 2; side++) {
        const ofm_channel *h = ofm_outputs_find(o, side ? "RHXFFA" : "LHXFFA");
        double worst = 0;
        for (size_t f = 0; h && f < o->nframes; f++)
            if (isfinite(h->xyz[3 * f + 2]))
                worst = fmax(worst, fabs(h->xyz[3 * f + 2]));
        CHECK(h != NULL);
        CHECK_MSG(worst < 1e-9, "HXFFA Z up to %g", worst);
    }
    /* Table 6 relabelling changes no values: v1.0 with the four switches
     * gives v1.1's numbers (docs/model-v1.1.md derives it) */
    ofm_outputs *a = run_default(dirbuf, 1);
    static const char *const same[] = {"TIBA", "HFTBA", "FFTBA", "FFHFA", "HXFFA"};
    double worst = 0;
    for (int side = 0; a && side < 2; side++)
        for (int c = 0; c < 5; c++) {
            char chan[32];
            snprintf(chan, sizeof chan, "%c%s", side ? 'R' : 'L', same[c]);
            const ofm_channel *x = ofm_outputs_find(a, chan), *y = ofm_outputs_find(o, chan);
            CHECK_MSG(x && y, "%s missing", chan);
            for (size_t f = 0; x && y && f < o->nframes; f++)
                for (int k = 0; k < 3; k++) {
                    double d = fabs(x->xyz[3 * f + k] - y->xyz[3 * f + k]);
                    worst = isfinite(d) ? fmax(worst, d) : INFINITY;
                }
        }
    printf("v1.0 + 4 switches vs v1.1 on Default: max |diff| %.2e deg\n", worst);
    CHECK(a != NULL);
    CHECK_MSG(worst < 1e-9, "relabelled v1.0 differs from v1.1 by %g", worst);
    ofm_outputs_free(a);
    ofm_outputs_free(o);
    return test_finish();
}
