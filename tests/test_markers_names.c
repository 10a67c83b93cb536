/* test_markers_names.c — marker names of other labs' conventions and the
 * user's `markers:` map (settings.yml; include/ofm/settings.h).
 *
 * On a synthetic walking trial (ofm/synth.h, Vicon names), the events
 * detected (every method) are the same when the feet's and pelvis's
 * markers carry Helen Hayes / Motion Analysis names (L.Heel, L.TO,
 * V.Sacral), Visual3D/Qualisys-style names (L_FCC, L_FM2, L_IPS) or a
 * sides as suffixes (Heel_L), and the note names the markers used; with
 * names no convention knows, detection falls back on other markers (the
 * note does not name those labels), and a `markers:` section read from settings.yml maps them back so
 * the same events come out. The map's refusals: a label given to two
 * names, an empty label, too many names.
 */
#include "ofm/gait.h"
#include "ofm/settings.h"
#include "ofm/synth.h"
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void relabel(ofm_c3d *c, const char *from, const char *to)
{
    long p = ofm_c3d_point_index(c, from);
    CHECK_MSG(p >= 0, "synthetic trial has %s", from);
    if (p < 0)
        return;
    char *s = malloc(strlen(to) + 1);
    if (!s)
        return;
    strcpy(s, to);
    free(c->point_labels[p]);
    c->point_labels[p] = s;
}

/* The same events (side, kind, frame) in a and b. */
static int same_events(const ofm_events *a, const ofm_events *b)
{
    if (a->n != b->n)
        return 0;
    for (size_t i = 0; i < a->n; i++)
        if (a->ev[i].context != b->ev[i].context || a->ev[i].frame != b->ev[i].frame ||
            ofm_event_kind_of(&a->ev[i]) != ofm_event_kind_of(&b->ev[i]) ||
            fabs(a->ev[i].time - b->ev[i].time) > 1e-9)
            return 0;
    return 1;
}

static ofm_c3d *trial(ofm_synth **sy)
{
    ofm_synth_opts o;
    ofm_synth_opts_init(&o);
    o.rate = 100;
    o.cycles = 4;
    o.static_frames = 10;
    ofm_error err;
    ofm_error_clear(&err);
    *sy = NULL;
    if (ofm_synth_make(&o, sy, &err))
        return NULL;
    ofm_c3d *c = NULL;
    if (ofm_synth_trial_to_c3d((*sy)->dyn, &(*sy)->settings, &c, &err))
        return NULL;
    return c;
}

typedef struct naming {
    const char *what;
    const char *from[8], *to[8];
    const char *used; /* expected in the note */
} naming;

static const naming NAMINGS[] = {
    {"Helen Hayes",
     {"LHEE", "LTOE", "RHEE", "RTOE", "LPSI", "RPSI", NULL},
     {"L.Heel", "L.TO", "R.Heel", "R.TO", "L.PSIS", "R.PSIS", NULL},
     "L.Heel/L.TO"},
    {"Visual3D",
     {"LHEE", "LTOE", "RHEE", "RTOE", "LPSI", "RPSI", NULL},
     {"L_FCC", "L_FM2", "R_FCC", "R_FM2", "L_IPS", "R_IPS", NULL},
     "L_FCC/L_FM2"},
    {"metatarsal heads",
     {"LHEE", "LTOE", "RHEE", "RTOE", NULL},
     {"LCAL", "LMTH2", "RCAL", "RMET2", NULL},
     "LCAL/LMTH2"},
    {"suffixed sides",
     {"LHEE", "LTOE", "RHEE", "RTOE", NULL},
     {"Heel_L", "Toe_L", "Heel_R", "Toe_R", NULL},
     "Heel_L/Toe_L"},
};

static void check_method(ofm_detect_method m, const char *mname)
{
    ofm_synth *sy = NULL;
    ofm_c3d *ref = trial(&sy);
    CHECK(ref != NULL);
    if (!ref) {
        ofm_synth_free(sy);
        return;
    }
    ofm_error err;
    ofm_events want;
    ofm_detect_info info;
    CHECK_MSG(ofm_events_detect(ref, m, &want, &info, &err) == 0, "%s: %s", mname, err.msg);
    CHECK_MSG(want.n >= 6, "%s: %zu events on the Vicon-named trial", mname, want.n);
    for (size_t k = 0; k < sizeof NAMINGS / sizeof NAMINGS[0]; k++) {
        const naming *nm = &NAMINGS[k];
        ofm_synth *s2 = NULL;
        ofm_c3d *c = trial(&s2);
        if (!c) {
            ofm_synth_free(s2);
            continue;
        }
        for (int i = 0; nm->from[i]; i++)
            relabel(c, nm->from[i], nm->to[i]);
        ofm_events got;
        ofm_events_init(&got);
        int rc = ofm_events_detect(c, m, &got, &info, &err);
        CHECK_MSG(rc == 0, "%s %s: %s", mname, nm->what, err.msg);
        CHECK_MSG(rc || same_events(&want, &got), "%s %s: %zu events against %zu", mname,
                  nm->what, got.n, want.n);
        CHECK_MSG(rc || strstr(info.note, nm->used), "%s %s: note '%s' names %s", mname,
                  nm->what, info.note, nm->used);
        ofm_events_free(&got);
        ofm_c3d_free(c);
        ofm_synth_free(s2);
    }

    /* names no convention knows: refused naming the toe; the map fixes it */
    ofm_synth *s3 = NULL;
    ofm_c3d *c = trial(&s3);
    if (c) {
        relabel(c, "LTOE", "Zeh_links");
        relabel(c, "RTOE", "Zeh_rechts");
        relabel(c, "LHEE", "Ferse_links");
        relabel(c, "RHEE", "Ferse_rechts");
        ofm_events got;
        ofm_events_init(&got);
        /* unknown to every convention: the fallbacks (ankle, the OFM's
         * forefoot markers) stand in, never these labels */
        int rc = ofm_events_detect(c, m, &got, &info, &err);
        CHECK_MSG(rc != 0 || !strstr(info.note, "Zeh"), "%s: note '%s'", mname, info.note);
        CHECK_MSG(rc != 0 || !strstr(info.note, "LHEE/LTOE"), "%s: note '%s'", mname,
                  info.note);
        ofm_events_free(&got);
        static const char yml[] = "markers:\n  LTOE: Zeh_links\n  RTOE: Zeh_rechts\n"
                                  "  LHEE: Ferse_links\n  RHEE: Ferse_rechts\n"
                                  "  LKNE: Knie_links\n";
        ofm_settings s;
        ofm_settings_init(&s);
        CHECK_MSG(ofm_settings_parse(yml, strlen(yml), "settings.yml", &s, &err) == 0, "%s",
                  err.msg);
        CHECK_MSG(s.nmarkers == 5, "%zu names mapped", s.nmarkers);
        char note[256];
        int n = ofm_markers_apply(&s, c, note, sizeof note);
        CHECK_MSG(n == 4, "%d markers renamed", n);
        CHECK_MSG(strcmp(note, "Knie_links") == 0, "labels not in the trial: '%s'", note);
        CHECK(ofm_c3d_point_index(c, "LTOE") >= 0 && ofm_c3d_point_index(c, "RHEE") >= 0);
        rc = ofm_events_detect(c, m, &got, &info, &err);
        CHECK_MSG(rc == 0 && same_events(&want, &got), "%s: mapped names: %zu events against %zu",
                  mname, got.n, want.n);
        CHECK_MSG(rc == 0 && strstr(info.note, "LHEE/LTOE"), "%s: note '%s'", mname, info.note);
        ofm_events_free(&got);
        ofm_c3d_free(c);
    }
    ofm_synth_free(s3);
    ofm_events_free(&want);
    ofm_c3d_free(ref);
    ofm_synth_free(sy);
}

static void check_refusals(void)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    static const char twice[] = "markers:\n  LTOE: L.TO\n  RTOE: L.TO\n";
    CHECK(ofm_settings_parse(twice, strlen(twice), "settings.yml", &s, &err) != 0);
    CHECK_MSG(strstr(err.msg, "L.TO") != NULL, "names the label: %s", err.msg);
    ofm_settings_init(&s);
    CHECK(ofm_settings_map_marker(&s, "LTOE", "", &err) == OFM_EUSAGE);
    CHECK(ofm_settings_map_marker(&s, "", "L.TO", &err) == OFM_EUSAGE);
    CHECK(s.nmarkers == 0);
    /* a second entry for a name replaces the first */
    CHECK(ofm_settings_map_marker(&s, "LTOE", "L.TO", &err) == 0);
    CHECK(ofm_settings_map_marker(&s, "ltoe", "L_TOE", &err) == 0);
    CHECK(s.nmarkers == 1 && strcmp(s.markers[0].label, "L_TOE") == 0);
    ofm_settings_init(&s);
    int rc = 0;
    for (int i = 0; i <= OFM_MARKER_MAP_MAX && !rc; i++) {
        char name[16], label[16];
        snprintf(name, sizeof name, "M%d", i);
        snprintf(label, sizeof label, "X%d", i);
        rc = ofm_settings_map_marker(&s, name, label, &err);
    }
    CHECK_MSG(rc == OFM_EUSAGE && s.nmarkers == OFM_MARKER_MAP_MAX, "more than %d names: %d",
              OFM_MARKER_MAP_MAX, rc);
}

int main(void)
{
    check_method(OFM_DETECT_ZENI, "zeni");
    check_method(OFM_DETECT_KINEMATIC, "kinematic");
    check_method(OFM_DETECT_AUTO, "auto");
    check_refusals();
    return test_finish();
}
