/* test_c3d_edit.c — adding point channels in bulk keeps the old samples and
 * makes the new ones invalid, and a written file reads back the same. */
#include "ofm/c3d.h"
#include "testutil.h"

#include <stdlib.h>
#include <string.h>

int main(void)
{
    ofm_error err;
    ofm_error_clear(&err);
    ofm_c3d *c = ofm_c3d_new(5, 100.0, 10);
    CHECK(c != NULL);
    if (!c)
        return test_finish();
    CHECK(ofm_c3d_add_point(c, "A", "first", &err) == 0);
    for (size_t f = 0; f < c->nframes; f++) {
        float *s = ofm_c3d_sample(c, f, 0);
        s[0] = (float)f;
        s[1] = 2.0f * (float)f;
        s[2] = -1.0f;
        s[3] = 0.5f;
    }
    const char *labels[] = {"B", "C", "D"};
    const char *descs[] = {"b", "c", "d"};
    CHECK(ofm_c3d_add_points(c, 3, labels, descs, &err) == 1);
    CHECK(ofm_c3d_add_points(c, 1, labels, NULL, &err) == 4); /* no description */
    CHECK(c->npoints == 5);
    CHECK(ofm_c3d_point_index(c, "C") == 2);
    CHECK(strcmp(c->point_descs[3], "d") == 0 && strcmp(c->point_descs[4], "") == 0);
    for (size_t f = 0; f < c->nframes; f++) {
        const float *a = ofm_c3d_sample(c, f, 0);
        CHECK(a[0] == (float)f && a[1] == 2.0f * (float)f && a[2] == -1.0f && a[3] == 0.5f);
        for (size_t p = 1; p < c->npoints; p++)
            CHECK(ofm_c3d_sample(c, f, p)[3] < 0);
    }
    CHECK(ofm_c3d_add_points(c, 0, labels, NULL, &err) == -1);

    void *buf = NULL;
    size_t len = 0;
    CHECK(ofm_c3d_write_mem(c, &buf, &len, &err) == 0);
    ofm_c3d *r = NULL;
    CHECK(buf && ofm_c3d_read_mem(buf, len, "edited", &r, &err) == 0);
    CHECK(r && r->npoints == 5 && r->nframes == 5);
    for (size_t f = 0; r && f < r->nframes; f++) {
        CHECK(ofm_c3d_sample(r, f, 0)[1] == 2.0f * (float)f);
        CHECK(ofm_c3d_sample(r, f, 3)[3] < 0);
    }
    CHECK(r && strcmp(r->point_labels[3], "D") == 0);
    ofm_c3d_free(r);
    free(buf);
    ofm_c3d_free(c);
    return test_finish();
}
