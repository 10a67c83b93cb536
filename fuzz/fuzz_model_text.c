/*
 * fuzz_model_text.c — libFuzzer target for the text formats the model
 * reads: settings.yml (ofm_settings_parse), the calibration file
 * (ofm_calib_parse) and Vicon's subject file .mp (ofm_settings_parse_mp).
 * The first byte picks the format.
 *
 * Any input must be refused with a message or accepted; accepted settings
 * hold no value a subject cannot have (ofm_settings_impossible: a file's
 * impossible value is refused naming its line); an accepted calibration
 * holds only finite points within 10 m and must survive the C3D
 * PROCESSING round trip. Seeds: YAML 1.1 forms (octal, hex, 1e1, tRuE, a
 * null section), .mp files with a BOM, a value twice, hex, UTF-16.
 */
#include "ofm/model.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static void settings_case(const char *text, size_t len)
{
    ofm_settings s;
    ofm_error err;
    ofm_settings_init(&s);
    if (ofm_settings_parse(text, len, "fuzz.yml", &s, &err) != 0) {
        if (err.msg[0] == '\0' || strncmp(err.msg, "fuzz.yml", 8) != 0)
            abort();
        return;
    }
    double v;
    for (size_t i = 0; ofm_settings_name(i); i++)
        if (ofm_settings_get(&s, ofm_settings_name(i), &v) == 0 && v != v)
            abort(); /* a set value is never NaN */
    if (ofm_settings_impossible(&s, NULL))
        abort(); /* refused with its line instead */
}

static void mp_case(const char *text, size_t len)
{
    ofm_settings s;
    ofm_error err;
    char note[256];
    ofm_settings_init(&s);
    if (ofm_settings_parse_mp(text, len, "fuzz.mp", &s, note, sizeof note, &err) != 0) {
        if (err.msg[0] == '\0' || strncmp(err.msg, "fuzz.mp", 7) != 0)
            abort();
        return;
    }
    if (memchr(note, '\0', sizeof note) == NULL)
        abort(); /* the note is always terminated */
    double v;
    for (size_t i = 0; ofm_settings_name(i); i++)
        if (ofm_settings_get(&s, ofm_settings_name(i), &v) == 0 && v != v)
            abort();
    if (ofm_settings_impossible(&s, NULL))
        abort();
}

static void calib_case(const char *text, size_t len)
{
    ofm_calib *cal = NULL;
    ofm_error err;
    if (ofm_calib_parse(text, len, "fuzz.calib", &cal, &err) != 0) {
        if (cal != NULL || err.msg[0] == '\0')
            abort();
        return;
    }
    for (size_t i = 0; i < cal->npoints; i++)
        for (int k = 0; k < 3; k++)
            if (!(fabs(cal->points[i].xyz[k]) <= 10000.0))
                abort(); /* NaN, infinite or absurd points are refused */
    ofm_c3d *c = ofm_c3d_new(1, 100.0, 1);
    if (c && ofm_calib_to_c3d(cal, c, &err) == 0) {
        ofm_calib *back = NULL;
        int rc = ofm_calib_from_c3d(c, "fuzz.c3d", &back, &err);
        if (rc == 0 && back->npoints != cal->npoints)
            abort();
        if (rc != 0 && cal->npoints != 0)
            abort(); /* points were written, so a calibration is there */
        ofm_calib_free(back);
    }
    ofm_c3d_free(c);
    ofm_calib_free(cal);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0)
        return 0;
    if (data[0] % 3 == 1)
        calib_case((const char *)data + 1, size - 1);
    else if (data[0] % 3 == 2)
        mp_case((const char *)data + 1, size - 1);
    else
        settings_case((const char *)data + 1, size - 1);
    return 0;
}
