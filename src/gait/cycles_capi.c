/* cycles_capi.c — flat accessors of an ofm_cycles set for bindings
 * (declared at the end of ofm/cycles.h). */
#include "ofm/cycles.h"

#include "util/paths.h"

#include <stdio.h>

#include <string.h>

int ofm_capi_cycles_add_file(ofm_cycles *s, const char *path, ofm_error *err)
{
    if (!s || !path)
        return ofm_error_set(err, OFM_EUSAGE, "cycles: no set or no path");
    ofm_c3d *c = NULL;
    int rc = ofm_c3d_read(path, &c, err);
    if (rc != OFM_OK)
        return rc;
    rc = ofm_cycles_add_c3d(s, c, ofm_path_base(path), err);
    ofm_c3d_free(c);
    return rc;
}

int ofm_cycles_add_files(ofm_cycles *s, const char *const *paths, size_t n, char *folder,
                         size_t folder_size, ofm_error *err)
{
    if (folder && folder_size)
        folder[0] = '\0';
    if (!s || (n && !paths))
        return ofm_error_set(err, OFM_EUSAGE, "cycles: no set or no paths");
    for (size_t i = 0; i < n; i++)
        if (!paths[i])
            return ofm_error_set(err, OFM_EUSAGE, "cycles: path %zu is NULL", i + 1);
    ofm_path_names pn;
    int rc = ofm_path_names_make(paths, n, &pn, err);
    if (rc == OFM_OK && folder && folder_size)
        snprintf(folder, folder_size, "%s", pn.folder);
    for (size_t i = 0; i < n && rc == OFM_OK; i++) {
        ofm_c3d *c = NULL;
        rc = ofm_c3d_read(paths[i], &c, err);
        if (rc == OFM_OK)
            rc = ofm_cycles_add_c3d(s, c, pn.name[i], err);
        ofm_c3d_free(c);
    }
    ofm_path_names_free(&pn);
    return rc;
}

size_t ofm_capi_cycles_ncycles(const ofm_cycles *s) { return s ? s->ncycles : 0; }
size_t ofm_capi_cycles_ntrials(const ofm_cycles *s) { return s ? s->ntrials : 0; }
size_t ofm_capi_cycles_npoints(const ofm_cycles *s) { return s ? s->npoints : 0; }
int ofm_capi_cycles_version(const ofm_cycles *s) { return s ? (int)s->version : 0; }

const char *ofm_capi_cycles_trial_name(const ofm_cycles *s, size_t t)
{
    return s && t < s->ntrials ? s->trials[t].name : NULL;
}

const char *ofm_capi_cycles_trial_subject(const ofm_cycles *s, size_t t)
{
    return s && t < s->ntrials ? s->trials[t].subject : NULL;
}

int ofm_capi_cycles_info(const ofm_cycles *s, size_t i, size_t *trial,
                         int *side, int *number, long *frames, double *st)
{
    if (!s || i >= s->ncycles)
        return -1;
    const ofm_cycle *c = &s->cycles[i];
    *trial = c->trial;
    *side = c->side;
    *number = c->number;
    frames[0] = c->strike;
    frames[1] = c->next_strike;
    frames[2] = c->foot_off;
    st[0] = c->stride_time;
    st[1] = c->cadence;
    st[2] = c->stance_pct;
    st[3] = c->foot_off_pct;
    return 0;
}

const double *ofm_capi_cycles_curve(const ofm_cycles *s, size_t i)
{
    return s && i < s->ncycles ? s->cycles[i].curve : NULL;
}

const double *ofm_capi_cycles_discrete(const ofm_cycles *s, size_t i)
{
    return s && i < s->ncycles ? s->cycles[i].discrete : NULL;
}

const double *ofm_capi_cycles_mean(const ofm_cycles *s, int side)
{
    return s && (side == 0 || side == 1) ? s->mean[side] : NULL;
}

const double *ofm_capi_cycles_sd(const ofm_cycles *s, int side)
{
    return s && (side == 0 || side == 1) ? s->sd[side] : NULL;
}

size_t ofm_capi_cycles_nmean(const ofm_cycles *s, int side, size_t ch)
{
    if (!s || (side != 0 && side != 1) || ch >= OFM_CYCLE_NCHANNELS)
        return 0;
    return s->nmean[side][ch];
}

size_t ofm_capi_cycles_nexcluded(const ofm_cycles *s)
{
    return s ? s->nexcluded : 0;
}

int ofm_capi_cycles_excluded(const ofm_cycles *s, size_t i, size_t *cycle,
                             size_t *ch, const char **reason)
{
    if (!s || i >= s->nexcluded)
        return -1;
    *cycle = s->excluded[i].cycle;
    *ch = s->excluded[i].channel;
    *reason = s->excluded[i].reason;
    return 0;
}
