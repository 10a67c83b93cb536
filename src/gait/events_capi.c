/*
 * events_capi.c — the event list for language bindings (see the flat
 * accessors of include/ofm/gait.h).
 *
 * Owns: the ofm_events made by ofm_capi_events_file() until
 * ofm_capi_events_free().
 */
#include "ofm/gait.h"
#include "ofm/settings.h"

#include <stdlib.h>

ofm_events *ofm_capi_events_file(const char *path, int detect, int method, int replace,
                                 ofm_error *err)
{
    return ofm_capi_events_file_settings(path, NULL, detect, method, replace, err);
}

ofm_events *ofm_capi_events_file_settings(const char *path, const ofm_settings *s,
                                          int detect, int method, int replace,
                                          ofm_error *err)
{
    if (!path)
        return ofm_error_set(err, OFM_EUSAGE, "events: no path"), NULL;
    if (method < OFM_DETECT_AUTO || method > OFM_DETECT_ZENI)
        return ofm_error_set(err, OFM_EUSAGE, "events: method %d is not one of 0-3", method),
               NULL;
    ofm_c3d *c = NULL;
    if (ofm_trial_c3d_read(path, s, &c, NULL, 0, err))
        return NULL;
    ofm_events *e = malloc(sizeof *e);
    int rc;
    if (!e) {
        ofm_c3d_free(c);
        return ofm_error_set(err, OFM_ENOMEM, "out of memory"), NULL;
    }
    if (detect)
        rc = ofm_events_update(c, (ofm_detect_method)method, replace != 0, e, NULL, NULL, err);
    else
        rc = ofm_events_read(c, e, err);
    ofm_c3d_free(c);
    if (rc) {
        ofm_error_prefix(err, "%s: ", path);
        ofm_events_free(e);
        free(e);
        return NULL;
    }
    return e;
}

size_t ofm_capi_events_count(const ofm_events *e)
{
    return e ? e->n : 0;
}

int ofm_capi_events_get(const ofm_events *e, size_t i, int *context, const char **label,
                        double *time, long *frame, int *icon_id, int *source)
{
    if (!e || i >= e->n)
        return -1;
    const ofm_event *v = &e->ev[i];
    if (context)
        *context = (int)v->context;
    if (label)
        *label = v->label;
    if (time)
        *time = v->time;
    if (frame)
        *frame = v->frame;
    if (icon_id)
        *icon_id = v->icon_id;
    if (source)
        *source = (int)v->source;
    return 0;
}

void ofm_capi_events_free(ofm_events *e)
{
    if (!e)
        return;
    ofm_events_free(e);
    free(e);
}
