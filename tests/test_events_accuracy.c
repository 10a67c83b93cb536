/* test_events_accuracy.c — detected events against the lab's on sample_09
 * (60 Hz, two force plates, eight events set in the lab) and on variants of
 * it made here: no heel marker (ANK), subject-prefixed labels, first frame
 * 306, the lab turned 180 and 90 degrees about the vertical, the floor 8 mm
 * up, 30 Hz (every other frame), 120 Hz (frames interpolated), and each
 * heel marker lost for 0.4 s around a foot strike.
 *
 * For every trial and method it removes the events, detects, pairs each
 * lab event with the nearest detected event of its side and kind, and
 * prints the errors; extras are detected events paired with no lab event
 * inside the span of the lab's events (+/- 0.2 s: the lab marks only the
 * strides it uses). Methods: auto, kinematic, force, and plain Zeni for
 * comparison. The limits sit just above what was measured (numbers in
 * docs/gait.md): margins are stated beside each. */
#include "ofm/gait.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct stats {
    double sum_fs, sum_fo;
    size_t n_fs, n_fo, n_lab, within, extra, found;
} stats;

static void add_stats(stats *a, const stats *b)
{
    a->sum_fs += b->sum_fs;
    a->sum_fo += b->sum_fo;
    a->n_fs += b->n_fs;
    a->n_fo += b->n_fo;
    a->n_lab += b->n_lab;
    a->within += b->within;
    a->extra += b->extra;
    a->found += b->found;
}

static void print_stats(const char *name, const stats *s)
{
    printf("%-28s FS %5.1f ms (%zu)  FO %5.1f ms (%zu)  within 50 ms %5.1f %%  extra %5.1f %%\n",
           name, s->n_fs ? 1000.0 * s->sum_fs / (double)s->n_fs : 0.0, s->n_fs,
           s->n_fo ? 1000.0 * s->sum_fo / (double)s->n_fo : 0.0, s->n_fo,
           s->n_lab ? 100.0 * (double)s->within / (double)s->n_lab : 0.0,
           s->found ? 100.0 * (double)s->extra / (double)s->found : 0.0);
}

/* Pair lab events with detected ones; print per-event errors. */
static stats score(const ofm_events *lab, const ofm_events *det, int verbose)
{
    stats s;
    memset(&s, 0, sizeof s);
    double lo = INFINITY, hi = -INFINITY;
    int *used = calloc(det->n + 1, sizeof *used);
    if (!used)
        return s;
    for (size_t i = 0; i < lab->n; i++) {
        const ofm_event *l = &lab->ev[i];
        ofm_event_kind k = ofm_event_kind_of(l);
        if (k == OFM_EVENT_OTHER)
            continue;
        lo = fmin(lo, l->time);
        hi = fmax(hi, l->time);
        s.n_lab++;
        long best = -1;
        for (size_t j = 0; j < det->n; j++) {
            const ofm_event *d = &det->ev[j];
            if (d->context == l->context && ofm_event_kind_of(d) == k &&
                (best < 0 || fabs(d->time - l->time) < fabs(det->ev[best].time - l->time)))
                best = (long)j;
        }
        double e = best >= 0 ? det->ev[best].time - l->time : INFINITY;
        if (best >= 0 && fabs(e) <= 0.25)
            used[best] = 1;
        if (fabs(e) <= 0.25) {
            if (k == OFM_EVENT_FOOT_STRIKE) {
                s.sum_fs += fabs(e);
                s.n_fs++;
            } else {
                s.sum_fo += fabs(e);
                s.n_fo++;
            }
        }
        if (fabs(e) <= 0.050 + 1e-9)
            s.within++;
        if (verbose)
            printf("    %-5s %-11s lab %.4f s  error %+7.1f ms%s\n",
                   ofm_event_context_name(l->context), l->label, l->time,
                   isfinite(e) ? 1000.0 * e : 0.0, isfinite(e) ? "" : " (missed)");
    }
    for (size_t j = 0; j < det->n; j++) {
        const ofm_event *d = &det->ev[j];
        if (d->time < lo - 0.2 || d->time > hi + 0.2)
            continue;
        s.found++;
        if (!used[j])
            s.extra++;
    }
    free(used);
    return s;
}

/* ---- variants -------------------------------------------------------- */

enum { V_PLAIN, V_ANK, V_PREFIX, V_FIRST306, V_ROT180, V_ROT90, V_FLOOR, V_30HZ, V_120HZ,
       V_HEEL_GAP, NV };
static const char *const vnames[NV] = {"sample_09", "no heel (ANK)", "prefix Matt:", "first frame 306",
                                       "turned 180 deg", "turned 90 deg (Y)", "floor +8 mm", "30 Hz",
                                       "120 Hz", "heels lost 0.4 s"};

static void rename_point(ofm_c3d *c, const char *from, const char *to)
{
    long p = ofm_c3d_point_index(c, from);
    if (p < 0)
        return;
    char *s = malloc(strlen(to) + 1);
    if (!s)
        return;
    strcpy(s, to);
    free(c->point_labels[p]);
    c->point_labels[p] = s;
}

static void rotate(ofm_c3d *c, int deg)
{
    double cs = deg == 180 ? -1.0 : 0.0, sn = deg == 180 ? 0.0 : 1.0;
    for (size_t i = 0; i < c->nframes * c->npoints; i++) {
        float *s = c->points + 4 * i;
        if (s[3] < 0)
            continue;
        double x = s[0], y = s[1];
        s[0] = (float)(cs * x - sn * y);
        s[1] = (float)(sn * x + cs * y);
    }
    ofm_c3d_param *p = ofm_c3d_find_param(c, "FORCE_PLATFORM", "CORNERS");
    if (p && p->type == OFM_C3D_FLOAT)
        for (size_t i = 0; i + 2 < p->count; i += 3) {
            float *v = (float *)p->data + i;
            double x = v[0], y = v[1];
            v[0] = (float)(cs * x - sn * y);
            v[1] = (float)(sn * x + cs * y);
        }
}

/* Keep every other frame (rate / 2), or insert a mean between frames. */
static void resample(ofm_c3d *c, int up)
{
    size_t np = c->npoints, n = c->nframes;
    if (!up) {
        size_t m = n / 2;
        for (size_t f = 0; f < m; f++)
            memmove(c->points + f * np * 4, c->points + 2 * f * np * 4, np * 4 * sizeof(float));
        c->nframes = m;
        c->point_rate /= 2.0;
        c->analog_per_frame *= 2;   /* the analog samples stay as they are */
        return;
    }
    if (c->analog_per_frame % 2)
        return;
    size_t m = 2 * n - 1;
    float *pts = malloc(m * np * 4 * sizeof(float));
    if (!pts)
        return;
    for (size_t f = 0; f < n; f++)
        memcpy(pts + 2 * f * np * 4, c->points + f * np * 4, np * 4 * sizeof(float));
    for (size_t f = 0; f + 1 < n; f++)
        for (size_t p = 0; p < np; p++) {
            const float *a = c->points + (f * np + p) * 4, *b = a + np * 4;
            float *o = pts + ((2 * f + 1) * np + p) * 4;
            if (a[3] < 0 || b[3] < 0) {
                o[0] = o[1] = o[2] = 0;
                o[3] = -1;
            } else
                for (int k = 0; k < 4; k++)
                    o[k] = 0.5f * (a[k] + b[k]);
        }
    free(c->points);
    c->points = pts;
    c->nframes = m;
    c->point_rate *= 2.0;
    c->analog_per_frame /= 2;     /* drops the last frame's analog tail */
}

static ofm_c3d *variant(const char *path, int v, ofm_events *lab)
{
    ofm_c3d *c = NULL;
    ofm_error err;
    if (ofm_c3d_read(path, &c, &err))
        return NULL;
    if (ofm_events_read(c, lab, &err)) {
        ofm_c3d_free(c);
        return NULL;
    }
    switch (v) {
    case V_ANK:
        rename_point(c, "LHEE", "LHEEL_OFF");
        rename_point(c, "RHEE", "RHEEL_OFF");
        break;
    case V_PREFIX:
        for (size_t p = 0; p < c->npoints; p++) {
            char buf[256];
            snprintf(buf, sizeof buf, "Matt:%s", c->point_labels[p]);
            rename_point(c, c->point_labels[p], buf);
        }
        break;
    case V_FIRST306: {
        c->first_frame = 306;
        for (size_t i = 0; i < lab->n; i++) {
            lab->ev[i].time += 305.0 / c->point_rate;
            lab->ev[i].frame += 305;
        }
        break;
    }
    case V_ROT180:
        rotate(c, 180);
        break;
    case V_ROT90:
        rotate(c, 90);
        break;
    case V_FLOOR:
        for (size_t i = 0; i < c->nframes * c->npoints; i++)
            if (c->points[4 * i + 3] >= 0)
                c->points[4 * i + 2] += 8.0f;
        break;
    case V_30HZ:
        resample(c, 0);
        break;
    case V_120HZ:
        resample(c, 1);
        break;
    case V_HEEL_GAP: {
        /* each heel marker lost for 0.4 s around one of its foot strikes
         * (frames 95-118 left, 130-153 right): ANK stands in there */
        long l = ofm_c3d_point_index(c, "LHEE"), r = ofm_c3d_point_index(c, "RHEE");
        for (size_t f = 94; f < 118 && l >= 0 && r >= 0; f++) {
            float *a = ofm_c3d_sample(c, f, (size_t)l), *b = ofm_c3d_sample(c, f + 35, (size_t)r);
            a[0] = a[1] = a[2] = b[0] = b[1] = b[2] = 0.0f;
            a[3] = b[3] = -1.0f;
        }
        break;
    }
    default:
        break;
    }
    /* the lab's events removed: detection starts from none */
    ofm_events none;
    ofm_events_init(&none);
    CHECK(ofm_events_write(c, &none, &err) == 0);
    return c;
}

int main(void)
{
    if (!test_shared_dir())
        test_skip("sample_09 not found: set OFM_SHARED or put the shared folder beside the checkout");
    char path[4096];
    snprintf(path, sizeof path, "%s", test_shared_path("data/c3d/c3d.org/sample_09/PlugInC3D.c3d"));
    static const char *const mnames[4] = {"auto", "kinematic", "force", "zeni"};
    stats total[4];
    memset(total, 0, sizeof total);
    for (int m = 0; m < 4; m++) {
        printf("== method %s\n", mnames[m]);
        for (int v = 0; v < NV; v++) {
            ofm_events lab, det;
            ofm_c3d *c = variant(path, v, &lab);
            CHECK_MSG(c != NULL, "variant %s", vnames[v]);
            if (!c) {
                ofm_events_free(&lab);
                continue;
            }
            ofm_error err;
            static const ofm_detect_method methods[4] = {OFM_DETECT_AUTO, OFM_DETECT_KINEMATIC,
                                                         OFM_DETECT_FORCE, OFM_DETECT_ZENI};
            ofm_detect_method method = methods[m];
            int rc = ofm_events_detect(c, method, &det, NULL, &err);
            CHECK_MSG(rc == 0, "%s %s: %s", mnames[m], vnames[v], err.msg);
            /* every event inside the trial's frames */
            for (size_t i = 0; i < det.n; i++)
                CHECK(det.ev[i].frame >= c->first_frame &&
                      det.ev[i].frame < c->first_frame + (long)c->nframes);
            printf("  %s\n", vnames[v]);
            stats s = score(&lab, &det, v == V_PLAIN || v == V_ANK || v == V_HEEL_GAP);
            char name[64];
            snprintf(name, sizeof name, "  %s", vnames[v]);
            print_stats(name, &s);
            if (m != 2)
                CHECK_MSG(s.n_fs + s.n_fo == s.n_lab, "%s %s: a lab event has no detected one",
                          mnames[m], vnames[v]);
            add_stats(&total[m], &s);
            ofm_events_free(&lab);
            ofm_events_free(&det);
            ofm_c3d_free(c);
        }
        print_stats("  all trials", &total[m]);
    }
    const stats *a = &total[0], *k = &total[1], *f = &total[2], *z = &total[3];
#define MEAN_MS(st, w) ((st)->n_##w ? (st)->sum_##w / (double)(st)->n_##w * 1000.0 : 1e9)
    /* limits: measured + about 3 ms (measured: auto FS 5.7 FO 15.0, kinematic
     * FS 14.6 FO 22.5, plain Zeni FS 30.3 FO 19.2 ms over the 10 trials;
     * the markers' foot strikes sit at frames, which costs in the 30 Hz
     * variant, whose lab events lie on the 60 Hz frames: auto 7.7 -> 12.7,
     * kinematic 17.2 -> 29.2 ms there, sample_09 itself 6.7 -> 4.4 and
     * 13.1 -> 12.5 ms).
     * The method is set on the 33 trials of four sources of
     * test_events_labs, not on this one: here the lab's foot offs on the
     * plates lie 13 and 22 ms after the plates' 20 N crossing, which auto
     * reports (the old frame rule gave 9.9 / 9.9 ms here and was worse on
     * those trials), and its heel lands at 60 Hz a frame after the
     * others' (kinematic FS 9.4 ms before). */
    CHECK_MSG(MEAN_MS(a, fs) <= 8.7 && MEAN_MS(a, fo) <= 18.0, "auto: FS %.1f FO %.1f ms",
              MEAN_MS(a, fs), MEAN_MS(a, fo));
    CHECK_MSG(MEAN_MS(k, fs) <= 17.0 && MEAN_MS(k, fo) <= 24.0, "kinematic: FS %.1f FO %.1f ms",
              MEAN_MS(k, fs), MEAN_MS(k, fo));
    /* the refinement is worth its keep: at least 15 ms better than Zeni */
    CHECK_MSG(MEAN_MS(k, fs) + 15.0 <= MEAN_MS(z, fs), "kinematic FS %.1f vs Zeni %.1f ms",
              MEAN_MS(k, fs), MEAN_MS(z, fs));
    CHECK_MSG(a->within * 100 >= 95 * a->n_lab, "auto: %zu of %zu within 50 ms", a->within, a->n_lab);
    CHECK_MSG(k->within * 100 >= 95 * k->n_lab, "kinematic: %zu of %zu within 50 ms", k->within,
              k->n_lab);
    /* plates: the two contacts of every variant, each within one frame */
    CHECK_MSG(f->n_fs + f->n_fo >= 4 * NV, "force: %zu plate events", f->n_fs + f->n_fo);
    CHECK_MSG(f->sum_fs + f->sum_fo <= 0.0171 * (double)(f->n_fs + f->n_fo) + 1e-9,
              "force: mean error above one frame");
    CHECK_MSG(a->extra * 100 <= 5 * a->found, "auto: %zu extra of %zu", a->extra, a->found);
    CHECK_MSG(k->extra * 100 <= 5 * k->found, "kinematic: %zu extra of %zu", k->extra, k->found);
    return test_finish();
}
