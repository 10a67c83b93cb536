/*
 * events.c — the gait event list and its C3D form (EVENT group, header
 * events). Conventions in include/ofm/gait.h.
 */
#include "ofm/gait.h"
#include "util/text.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

long ofm_event_frame(double time, double rate)
{
    double f = time * rate;
    if (!isfinite(f) || f > 2e9 || f < -2e9)
        return 0;
    return lround(f) + 1;
}

double ofm_event_time(long frame, double rate)
{
    return rate > 0.0 ? (double)(frame - 1) / rate : 0.0;
}

ofm_event_kind ofm_event_kind_of(const ofm_event *e)
{
    if (ofm_text_eq_nocase(e->label, "Foot Strike"))
        return OFM_EVENT_FOOT_STRIKE;
    if (ofm_text_eq_nocase(e->label, "Foot Off"))
        return OFM_EVENT_FOOT_OFF;
    if (e->context != OFM_CONTEXT_GENERAL && e->label[0] == '\0') {
        if (e->icon_id == 1)
            return OFM_EVENT_FOOT_STRIKE;
        if (e->icon_id == 2)
            return OFM_EVENT_FOOT_OFF;
    }
    return OFM_EVENT_OTHER;
}

const char *ofm_event_context_name(ofm_event_context c)
{
    return c == OFM_CONTEXT_LEFT ? "Left" : c == OFM_CONTEXT_RIGHT ? "Right" : "General";
}

static void copy_str(char *dst, size_t size, const char *src)
{
    snprintf(dst, size, "%s", src);
}

ofm_event ofm_event_make(ofm_event_context ctx, ofm_event_kind kind,
                         double time, double rate, ofm_event_source src)
{
    ofm_event e;
    memset(&e, 0, sizeof e);
    e.context = ctx;
    e.time = time;
    e.frame = ofm_event_frame(time, rate);
    e.source = src;
    if (kind == OFM_EVENT_FOOT_STRIKE) {
        copy_str(e.label, sizeof e.label, "Foot Strike");
        copy_str(e.description, sizeof e.description,
                 "The moment any part of the foot first contacts the floor");
        e.icon_id = 1;
    } else if (kind == OFM_EVENT_FOOT_OFF) {
        copy_str(e.label, sizeof e.label, "Foot Off");
        copy_str(e.description, sizeof e.description,
                 "The moment the foot leaves the floor");
        e.icon_id = 2;
    } else {
        copy_str(e.label, sizeof e.label, "Event");
    }
    return e;
}

/* ---- the list ---------------------------------------------------------- */

void ofm_events_init(ofm_events *e)
{
    e->n = e->cap = 0;
    e->ev = NULL;
}

void ofm_events_free(ofm_events *e)
{
    free(e->ev);
    ofm_events_init(e);
}

int ofm_events_add(ofm_events *e, const ofm_event *ev, ofm_error *err)
{
    if (e->n == e->cap) {
        size_t cap = e->cap ? 2 * e->cap : 16;
        ofm_event *p = realloc(e->ev, cap * sizeof *p);
        if (!p)
            return ofm_error_set(err, OFM_ENOMEM, "out of memory for %zu events", cap);
        e->ev = p;
        e->cap = cap;
    }
    e->ev[e->n++] = *ev;
    return 0;
}

static int before(const ofm_event *a, const ofm_event *b)
{
    if (a->time != b->time)
        return a->time < b->time;
    return a->context < b->context;
}

/* Stable merge of the sorted runs a[0..na) and b[0..nb) into out. */
static void merge(ofm_event *out, const ofm_event *a, size_t na,
                  const ofm_event *b, size_t nb)
{
    size_t i = 0, j = 0, k = 0;
    while (i < na && j < nb)
        out[k++] = before(&b[j], &a[i]) ? b[j++] : a[i++];
    while (i < na)
        out[k++] = a[i++];
    while (j < nb)
        out[k++] = b[j++];
}

void ofm_events_sort(ofm_events *e)
{
    /* stable; a merge sort (bottom-up, runs of 1, 2, 4 ...) for a long
     * list: detection on a long trial gives hundreds of events, each of
     * about 260 bytes, appended side by side, and an insertion sort moved
     * them n^2 / 4 times (5 % of a 100,000-frame run) */
    ofm_event *tmp = e->n > 16 ? malloc(e->n * sizeof *tmp) : NULL;
    if (tmp) {
        ofm_event *src = e->ev, *dst = tmp;
        for (size_t w = 1; w < e->n; w *= 2) {
            for (size_t lo = 0; lo < e->n; lo += 2 * w) {
                size_t mid = lo + w < e->n ? lo + w : e->n;
                size_t hi = lo + 2 * w < e->n ? lo + 2 * w : e->n;
                merge(dst + lo, src + lo, mid - lo, src + mid, hi - mid);
            }
            ofm_event *t = src;
            src = dst;
            dst = t;
        }
        if (src != e->ev)
            memcpy(e->ev, src, e->n * sizeof *tmp);
        free(tmp);
        return;
    }
    /* a short list (or no memory for the merge): insertion sort */
    for (size_t i = 1; i < e->n; i++) {
        ofm_event t = e->ev[i];
        size_t j = i;
        while (j > 0 && before(&t, &e->ev[j - 1])) {
            e->ev[j] = e->ev[j - 1];
            j--;
        }
        e->ev[j] = t;
    }
}

static int matches(const ofm_event *ev, int ctx, int kind)
{
    return (ctx < 0 || (int)ev->context == ctx) &&
           (kind < 0 || (int)ofm_event_kind_of(ev) == kind);
}

void ofm_events_remove(ofm_events *e, int ctx, int kind)
{
    size_t k = 0;
    for (size_t i = 0; i < e->n; i++)
        if (!matches(&e->ev[i], ctx, kind == OFM_EVENT_OTHER ? -1 : kind))
            e->ev[k++] = e->ev[i];
    e->n = k;
}

size_t ofm_events_count(const ofm_events *e, int ctx, int kind)
{
    size_t k = 0;
    for (size_t i = 0; i < e->n; i++)
        k += matches(&e->ev[i], ctx, kind) ? 1u : 0u;
    return k;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

size_t ofm_events_frames(const ofm_events *e, ofm_event_context ctx,
                         ofm_event_kind kind, long *frames, size_t max)
{
    size_t k = 0;
    for (size_t i = 0; i < e->n; i++)
        if (matches(&e->ev[i], (int)ctx, (int)kind)) {
            if (k < max)
                frames[k] = e->ev[i].frame;
            k++;
        }
    qsort(frames, k < max ? k : max, sizeof *frames, cmp_long);
    return k;
}

/* ---- reading ------------------------------------------------------------- */

static ofm_event_context parse_context(const char *s)
{
    if (ofm_text_eq_nocase(s, "Left"))
        return OFM_CONTEXT_LEFT;
    if (ofm_text_eq_nocase(s, "Right"))
        return OFM_CONTEXT_RIGHT;
    return OFM_CONTEXT_GENERAL;
}

/* Number of strings in a char parameter (second dimension; 1 for one
 * string), 0 when absent. */
static size_t nstrings(const ofm_c3d *c, const char *name)
{
    const ofm_c3d_param *p = ofm_c3d_find_param(c, "EVENT", name);
    if (!p || p->type != OFM_C3D_CHAR)
        return 0;
    if (p->ndim < 2)
        return p->ndim == 1 && p->dims[0] > 0 ? 1 : 0;
    return p->dims[0] > 0 ? p->count / (size_t)p->dims[0] : 0;
}

static void opt_string(const ofm_c3d *c, const char *name, size_t i,
                       char *buf, size_t size)
{
    if (i >= nstrings(c, name) ||
        ofm_c3d_param_string(c, "EVENT", name, i, buf, size))
        buf[0] = '\0';
}

static int opt_int(const ofm_c3d *c, const char *name, size_t i, int dflt)
{
    double v;
    if (ofm_c3d_param_number(c, "EVENT", name, i, &v) || !isfinite(v) ||
        fabs(v) > 1e6)
        return dflt;
    return (int)v;
}

static int read_group(const ofm_c3d *c, const char *name, ofm_events *out,
                      ofm_error *err)
{
    const ofm_c3d_param *times = ofm_c3d_find_param(c, "EVENT", "TIMES");
    double used_d = -1.0;
    int has_used = ofm_c3d_param_number(c, "EVENT", "USED", 0, &used_d) == 0;
    if (!times) /* no times, no events (a file cut short loses TIMES) */
        return 0;
    /* 2 x N; or flat, 2N values as (minutes, seconds) pairs for N
     * CONTEXTS and LABELS (Vicon Nexus 1.4 and Workstation write that) */
    int flat = times->type != OFM_C3D_CHAR && times->ndim == 1 && times->count >= 2 &&
               times->count % 2 == 0 && nstrings(c, "CONTEXTS") == times->count / 2 &&
               nstrings(c, "LABELS") == times->count / 2;
    if (!flat && (times->type == OFM_C3D_CHAR || times->ndim < 1 || times->dims[0] != 2 ||
                  (times->ndim == 1 && times->count != 2)))
        return ofm_error_set(err, OFM_EFORMAT,
                             "%s: EVENT:TIMES is not 2 x N (minutes, seconds)", name);
    size_t n = times->count / 2;
    /* TIMES, CONTEXTS and LABELS of one length are a consistent set: read
     * it whatever USED says (writers that edit the set often leave USED
     * stale: Default's files carry USED = 0). Otherwise USED counts, up to
     * what TIMES holds. */
    int consistent = nstrings(c, "CONTEXTS") == n && nstrings(c, "LABELS") == n;
    if (has_used && !consistent) {
        if (!(used_d >= 0.0))
            return ofm_error_set(err, OFM_EFORMAT, "%s: EVENT:USED is %g", name, used_d);
        if (used_d < (double)n)
            n = (size_t)used_d;
    }
    if (n == 0)
        return 0;
    if (nstrings(c, "CONTEXTS") < n || nstrings(c, "LABELS") < n)
        return ofm_error_set(err, OFM_EFORMAT,
                             "%s: EVENT:CONTEXTS or EVENT:LABELS has fewer than %zu strings",
                             name, n);
    for (size_t i = 0; i < n; i++) {
        ofm_event e;
        memset(&e, 0, sizeof e);
        char ctx[64];
        opt_string(c, "CONTEXTS", i, ctx, sizeof ctx);
        e.context = parse_context(ctx);
        opt_string(c, "LABELS", i, e.label, sizeof e.label);
        opt_string(c, "DESCRIPTIONS", i, e.description, sizeof e.description);
        opt_string(c, "SUBJECTS", i, e.subject, sizeof e.subject);
        e.icon_id = opt_int(c, "ICON_IDS", i, 0);
        e.generic_flag = opt_int(c, "GENERIC_FLAGS", i, 0);
        double mins = 0.0, secs = 0.0;
        if (ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i, &mins) ||
            ofm_c3d_param_number(c, "EVENT", "TIMES", 2 * i + 1, &secs))
            return ofm_error_set(err, OFM_EFORMAT, "%s: EVENT:TIMES is not numeric", name);
        e.time = mins * 60.0 + secs;
        if (!isfinite(e.time) || fabs(e.time) > 1e7)
            return ofm_error_set(err, OFM_EFORMAT,
                                 "%s: EVENT:TIMES of event %zu is not a time (%g min %g s)",
                                 name, i + 1, mins, secs);
        e.frame = ofm_event_frame(e.time, c->point_rate);
        e.source = OFM_SOURCE_FILE;
        int rc = ofm_events_add(out, &e, err);
        if (rc)
            return rc;
    }
    return 0;
}

/* Header events: "RHS", "LTO", "RIC", "LFO", "LFS" ... */
static void header_event(const ofm_c3d_event *h, double rate, ofm_event *e)
{
    memset(e, 0, sizeof *e);
    char lab[8];
    size_t k = 0;
    for (size_t i = 0; i < 4 && h->label[i]; i++)
        if (h->label[i] != ' ')
            lab[k++] = (char)toupper((unsigned char)h->label[i]);
    lab[k] = '\0';
    ofm_event_kind kind = OFM_EVENT_OTHER;
    ofm_event_context ctx = OFM_CONTEXT_GENERAL;
    if (k == 3 && (lab[0] == 'L' || lab[0] == 'R')) {
        const char *s = lab + 1;
        if (!strcmp(s, "HS") || !strcmp(s, "IC") || !strcmp(s, "FS"))
            kind = OFM_EVENT_FOOT_STRIKE;
        else if (!strcmp(s, "TO") || !strcmp(s, "FO"))
            kind = OFM_EVENT_FOOT_OFF;
        if (kind != OFM_EVENT_OTHER)
            ctx = lab[0] == 'L' ? OFM_CONTEXT_LEFT : OFM_CONTEXT_RIGHT;
    }
    *e = ofm_event_make(ctx, kind, h->time, rate, OFM_SOURCE_FILE);
    if (kind == OFM_EVENT_OTHER) {
        copy_str(e->label, sizeof e->label, lab);
        e->description[0] = '\0';
    }
}

int ofm_events_read(const ofm_c3d *c, ofm_events *out, ofm_error *err)
{
    ofm_events_init(out);
    const char *name = "C3D";
    int rc = read_group(c, name, out, err);
    if (rc)
        return rc; /* OFM_EFORMAT (the group) or OFM_ENOMEM */
    if (out->n == 0)
        for (size_t i = 0; i < c->nevents; i++) {
            ofm_event e;
            /* what EVENT:TIMES would refuse (read_group) is no time:
             * skipped, so the events written back read back */
            if (!isfinite(c->events[i].time) || fabs(c->events[i].time) > 1e7)
                continue;
            header_event(&c->events[i], c->point_rate, &e);
            if ((rc = ofm_events_add(out, &e, err)) != 0)
                return rc;
        }
    ofm_events_sort(out);
    return 0;
}

/* ---- writing ----------------------------------------------------------- */

/* n strings as one char parameter of width w (at least 1). */
static int set_strings(ofm_c3d *c, const char *group, const char *pname,
                       size_t n, const char *(*get)(const void *, size_t),
                       const void *ctx, size_t minw, ofm_error *err)
{
    size_t w = minw;
    for (size_t i = 0; i < n; i++) {
        size_t l = strlen(get(ctx, i));
        if (l > w)
            w = l;
    }
    if (w > 255)
        w = 255;
    size_t m = n ? n : 1;
    char *buf = malloc(w * m);
    if (!buf)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory writing %s:%s", group, pname);
    memset(buf, ' ', w * m);
    for (size_t i = 0; i < n; i++) {
        const char *s = get(ctx, i);
        size_t l = strlen(s);
        memcpy(buf + i * w, s, l < w ? l : w);
    }
    int dims[2] = {(int)w, (int)n};
    int rc = ofm_c3d_set_param(c, group, pname, "", OFM_C3D_CHAR, 2, dims, buf, err);
    free(buf);
    return rc;
}

static const char *ev_context(const void *p, size_t i)
{
    return ofm_event_context_name(((const ofm_events *)p)->ev[i].context);
}
static const char *ev_label(const void *p, size_t i)
{
    return ((const ofm_events *)p)->ev[i].label;
}
static const char *ev_desc(const void *p, size_t i)
{
    return ((const ofm_events *)p)->ev[i].description;
}
static const char *ev_subject(const void *p, size_t i)
{
    return ((const ofm_events *)p)->ev[i].subject;
}
static const char *const ctx_labels[3] = {"Left", "Right", "General"};
static const char *const ctx_descs[3] = {"Left side", "Right side",
                                         "For other events"};
static const char *ctx_label(const void *p, size_t i)
{
    (void)p;
    return ctx_labels[i];
}
static const char *ctx_desc(const void *p, size_t i)
{
    (void)p;
    return ctx_descs[i];
}

static int write_context_group(ofm_c3d *c, ofm_error *err)
{
    if (ofm_c3d_find_group(c, "EVENT_CONTEXT"))
        return 0;
    int16_t used = 3, icons[3] = {0, 0, 0};
    int16_t colours[9] = {192, 0, 0, 0, 192, 0, 0, 0, 192};
    int d3[1] = {3}, d33[2] = {3, 3};
    if (ofm_c3d_set_param(c, "EVENT_CONTEXT", "USED", "", OFM_C3D_INT16, 0, NULL, &used, err) ||
        ofm_c3d_set_param(c, "EVENT_CONTEXT", "ICON_IDS", "", OFM_C3D_INT16, 1, d3, icons, err) ||
        set_strings(c, "EVENT_CONTEXT", "LABELS", 3, ctx_label, NULL, 16, err) ||
        set_strings(c, "EVENT_CONTEXT", "DESCRIPTIONS", 3, ctx_desc, NULL, 32, err) ||
        ofm_c3d_set_param(c, "EVENT_CONTEXT", "COLOURS", "", OFM_C3D_INT16, 2, d33, colours, err))
        return -1;
    return 0;
}

int ofm_events_write(ofm_c3d *c, const ofm_events *ev, ofm_error *err)
{
    /* a limit of the format (a dimension is one byte), not of the call */
    if (ev->n > OFM_EVENTS_MAX)
        return ofm_error_set(err, OFM_EFORMAT,
                             "%zu events: more than the %d a C3D EVENT group holds", ev->n,
                             OFM_EVENTS_MAX);
    size_t n = ev->n;
    size_t m = n ? n : 1;
    float *times = calloc(2 * m, sizeof *times);
    int16_t *icons = calloc(m, sizeof *icons);
    int8_t *flags = calloc(m, sizeof *flags);
    int rc = OFM_ENOMEM;
    if (!times || !icons || !flags) {
        ofm_error_set(err, OFM_ENOMEM, "out of memory writing %zu events", n);
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        double t = ev->ev[i].time;
        double mins = floor(t / 60.0);
        if (t >= 0.0 && t < 60.0)
            mins = 0.0;
        times[2 * i] = (float)mins;
        times[2 * i + 1] = (float)(t - 60.0 * mins);
        icons[i] = (int16_t)ev->ev[i].icon_id;
        flags[i] = (int8_t)(ev->ev[i].generic_flag != 0);
    }
    int16_t used = (int16_t)n;
    int dn[1] = {(int)n}, dt[2] = {2, (int)n};
    if (ofm_c3d_set_param(c, "EVENT", "USED", "", OFM_C3D_INT16, 0, NULL, &used, err) ||
        set_strings(c, "EVENT", "CONTEXTS", n, ev_context, ev, 16, err) ||
        set_strings(c, "EVENT", "LABELS", n, ev_label, ev, 32, err) ||
        set_strings(c, "EVENT", "DESCRIPTIONS", n, ev_desc, ev, 80, err) ||
        set_strings(c, "EVENT", "SUBJECTS", n, ev_subject, ev, 32, err) ||
        ofm_c3d_set_param(c, "EVENT", "ICON_IDS", "", OFM_C3D_INT16, 1, dn, icons, err) ||
        ofm_c3d_set_param(c, "EVENT", "GENERIC_FLAGS", "", OFM_C3D_BYTE, 1, dn, flags, err) ||
        ofm_c3d_set_param(c, "EVENT", "TIMES", "", OFM_C3D_FLOAT, 2, dt, times, err) ||
        write_context_group(c, err)) {
        rc = err && err->code ? err->code : OFM_ENOMEM;
        goto done;
    }
    rc = 0;
done:
    free(times);
    free(icons);
    free(flags);
    return rc;
}

/* ---- keep or detect ---------------------------------------------------- */

int ofm_events_update(const ofm_c3d *c, ofm_detect_method method, int replace,
                      ofm_events *out, size_t *ndetected, ofm_detect_info *info,
                      ofm_error *err)
{
    if (ndetected)
        *ndetected = 0;
    int rc = ofm_events_read(c, out, err);
    if (rc)
        return rc;
    int need[3] = {0, 0, 0};
    for (int s = OFM_CONTEXT_LEFT; s <= OFM_CONTEXT_RIGHT; s++) {
        if (replace) {
            ofm_events_remove(out, s, OFM_EVENT_FOOT_STRIKE);
            ofm_events_remove(out, s, OFM_EVENT_FOOT_OFF);
        }
        need[s] = ofm_events_count(out, s, OFM_EVENT_FOOT_STRIKE) == 0 &&
                  ofm_events_count(out, s, OFM_EVENT_FOOT_OFF) == 0;
    }
    if (!need[OFM_CONTEXT_LEFT] && !need[OFM_CONTEXT_RIGHT])
        return 0;
    ofm_events det;
    ofm_error derr;
    ofm_error_clear(&derr);
    if (ofm_events_detect(c, method, &det, info, &derr)) {
        ofm_events_free(&det);
        if (derr.code == OFM_EMODEL && !replace &&
            ofm_events_count(out, -1, -1) > 0)
            return 0;
        if (err)
            *err = derr;
        return derr.code ? derr.code : OFM_EMODEL;
    }
    for (size_t i = 0; i < det.n; i++)
        if (need[det.ev[i].context]) {
            if ((rc = ofm_events_add(out, &det.ev[i], err)) != 0) {
                ofm_events_free(&det);
                return rc;
            }
            if (ndetected)
                (*ndetected)++;
        }
    ofm_events_free(&det);
    ofm_events_sort(out);
    return 0;
}

int ofm_events_mode_parse(const char *s, ofm_events_mode *out)
{
    if (ofm_text_eq_nocase(s, "keep"))
        *out = OFM_EVENTS_KEEP;
    else if (ofm_text_eq_nocase(s, "detect"))
        *out = OFM_EVENTS_DETECT;
    else if (ofm_text_eq_nocase(s, "none"))
        *out = OFM_EVENTS_NONE;
    else
        return -1;
    return 0;
}

int ofm_events_prepare(ofm_c3d *c, ofm_events_mode mode, size_t *nkept, size_t *ndetected,
                       ofm_detect_info *info, ofm_error *err)
{
    ofm_detect_info local, *in = info ? info : &local;
    memset(in, 0, sizeof *in);
    size_t k = 0, d = 0;
    ofm_events ev;
    int rc = 0;
    if (mode == OFM_EVENTS_NONE) {
        ofm_events_init(&ev);
        rc = ofm_events_write(c, &ev, err);
        free(c->events);
        c->events = NULL;
        c->nevents = 0;
    } else if (mode == OFM_EVENTS_KEEP) {
        /* the groups go to the output as they are; count what is readable */
        if (ofm_events_read(c, &ev, NULL) == 0)
            k = ev.n;
        ofm_events_free(&ev);
    } else {
        ofm_error e2;
        ofm_error_clear(&e2);
        rc = ofm_events_update(c, OFM_DETECT_AUTO, mode == OFM_EVENTS_DETECT, &ev, &d, in, &e2);
        if (rc && mode == OFM_EVENTS_DEFAULT && e2.code != OFM_ENOMEM) {
            /* nothing to detect from (or an unreadable EVENT group): the
             * trial goes on with its groups as they are */
            snprintf(in->note, sizeof in->note, "%.500s", e2.msg);
            rc = 0;
            d = 0;
        } else if (rc) {
            if (err)
                *err = e2;
        } else if (ev.n > OFM_EVENTS_MAX && mode == OFM_EVENTS_DEFAULT) {
            /* the trial keeps its own events: none detected is added */
            snprintf(in->note, sizeof in->note, "%zu detected not added: with them the "
                     "trial would have %zu events, more than the %d a C3D EVENT group "
                     "holds", d, ev.n, OFM_EVENTS_MAX);
            k = ev.n - d;
            d = 0;
        } else {
            k = ev.n - d;
            if (d || mode == OFM_EVENTS_DETECT)
                rc = ofm_events_write(c, &ev, err);
        }
        ofm_events_free(&ev);
    }
    if (nkept)
        *nkept = k;
    if (ndetected)
        *ndetected = d;
    return rc;
}
