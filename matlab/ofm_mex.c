/*
 * ofm_mex.c — the MATLAB / Octave gateway to libofm, one MEX function
 * behind the +openofm package (the .m files in matlab/+openofm are the user interface):
 *
 *   c          = ofm_mex('read_c3d', path)
 *   cal        = ofm_mex('static',  static_path, name, value, ...)
 *   [out,info] = ofm_mex('dynamic', walk_path, calib, name, value, ...)
 *   [out,info] = ofm_mex('process', static_path, walk_path, name, value, ...)
 *   [ev,info]  = ofm_mex('events',  walk_path, 'Method', m, 'Replace', tf)
 *   r          = ofm_mex('cycles',  {processed_path, ...}, 'Points', n)
 *
 * Plain MEX API only (mxArray, mx*, mexErrMsgIdAndTxt), so it compiles
 * unchanged with MATLAB's mex (matlab/build_mex.m) and Octave's
 * `mkoctfile --mex` (CMake, into build/matlab/).
 *
 * Options, names case-insensitive, mirror ofm's flags; precedence as on the
 * command line: options > the Settings file > the C3D's PROCESSING group.
 *   'Model' '1.0'|'1.1'             --version
 *   'HindFootFlat' 'L'|'R'|'both'|'none' ('left', 'right'; any case),
 *   'UseFloorFF' (same values)
 *   'MarkerDiameter' mm             --marker-diameter
 *   'Settings' file                 --settings (openOFM's settings.yml)
 *   'Set' 'NAME=VALUE' | {'NAME=VALUE', ...} | {'NAME', value; ...}   --set
 *   'NoReplace4' | 'Replace4' | 'SingleTibia' | 'NewHindFootFlat' |
 *   'NewHallux' | 'GapFill', true/false                    the switches
 *   any PROCESSING name ('RKneeWidth', 87)                  as --set
 * calib (dynamic) is the struct openofm.static returns (its field `text` is
 * the calibration file) or a file name: a text calibration or a C3D holding
 * one, as `ofm dynamic --calib`.
 *
 * events: the trial's own events plus detected foot strikes and foot offs for
 * each side that has none ('Replace', true: all sides detected anew), as
 * `ofm events`; 'Method' 'auto' (force plates where one foot is on a plate,
 * markers elsewhere), 'kinematic', 'force' or 'zeni' (Zeni et al. 2008 as
 * published, for comparison). ev has column fields context,
 * label, description, time (s from the capture start), frame (the file's
 * numbering), icon_id, source ('file', 'kinematic', 'force'); info has
 * ndetected, nkinematic, nforce, nplates, note.
 *
 * cycles: gait cycles of processed trials (foot strike to the next foot
 * strike of a side, from each file's EVENT group), as `ofm cycles`: r has
 * points, percent, version, trials, channels, cycles (struct array: trial,
 * side, cycle, foot_strike, next_foot_strike, foot_off (NaN: none),
 * foot_off_pct, stride_time, cadence, stance_pct, curves.CH (points x 3),
 * discrete.CH.MEASURE (1 x 3)), mean.Left.CH / sd / n, excluded (struct
 * array: trial, side, cycle, channel, reason).
 *
 * Results: outputs are a struct whose fields are Vicon's channel names, each
 * frames x 3 double with NaN where invalid; info has first_frame, rate,
 * version, warning (a skipped foot is not an error; the .m files warn).
 *
 * Errors: a library failure raises a MATLAB error with the library's one-line
 * message and the identifier openofm:usage|io|format|model|nomem (from the
 * OFM_E* code). Everything the library allocated is freed before the error is
 * raised (mexErrMsgIdAndTxt does not return); mxArrays and mxArrayToString
 * strings are freed by MATLAB when the call ends, normally or by an error.
 *
 * Ownership: every ofm_c3d / ofm_settings / ofm_calib / ofm_outputs made here
 * is freed before the call returns. No state survives between calls.
 */
#include "mex.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ofm/c3d.h"
#include "ofm/capi.h"
#include "ofm/cycles.h"
#include "ofm/error.h"
#include "ofm/gait.h"
#include "ofm/model.h"

/* -DOFM_MEX_VERSION=0.1.0 (a bare token: mkoctfile drops quotes) */
#define OFM_STR_(x) #x
#define OFM_STR(x) OFM_STR_(x)
#ifdef OFM_MEX_VERSION
#define OFM_MEX_VERSION_TEXT OFM_STR(OFM_MEX_VERSION)
#else
#define OFM_MEX_VERSION_TEXT "unknown"
#endif

/* ---- errors --------------------------------------------------------------- */

static const char *error_id(int code)
{
    switch (code) {
    case OFM_EUSAGE: return "openofm:usage";
    case OFM_EIO: return "openofm:io";
    case OFM_EFORMAT: return "openofm:format";
    case OFM_EMODEL: return "openofm:model";
    case OFM_ENOMEM: return "openofm:nomem";
    default: return "openofm:error";
    }
}

/* Raise err as a MATLAB error. Call only with nothing of the library's left
 * to free. The message is copied: err may live on the C stack. */
static void throw_error(int code, const ofm_error *err)
{
    static const char fallback[] = "openofm: unknown error";
    if ((code < OFM_EUSAGE || code > OFM_ENOMEM) && err->code >= OFM_EUSAGE &&
        err->code <= OFM_ENOMEM)
        code = err->code; /* the documented code the message came with */
    char msg[sizeof err->msg];
    snprintf(msg, sizeof msg, "%s", err->msg[0] ? err->msg : fallback);
    mexErrMsgIdAndTxt(error_id(code), "%s", msg);
}

static int usage(ofm_error *err, const char *fmt, const char *arg)
{
    return ofm_error_set(err, OFM_EUSAGE, fmt, arg);
}

/* ---- arguments ------------------------------------------------------------ */

static int is_text(const mxArray *a)
{
    return a && mxIsChar(a) && mxGetM(a) <= 1;
}

/* 1 when the char row a holds a NUL character: as a C string it would end
 * there ('walk.c3d' + char(0) + 'x' would open walk.c3d), so it is no
 * text the library can take. */
static int has_nul(const mxArray *a)
{
    const mxChar *c = mxGetChars(a);
    size_t n = mxGetNumberOfElements(a);
    for (size_t i = 0; c && i < n; i++)
        if (c[i] == 0)
            return 1;
    return 0;
}

/* A char row as a C string (mxFree'd by MATLAB at the latest when the call
 * ends); NULL if a is not one, or holds a NUL. */
static char *text_of(const mxArray *a)
{
    return is_text(a) && !has_nul(a) ? mxArrayToString(a) : NULL;
}

/* A real numeric or logical scalar. */
static int scalar_of(const mxArray *a, double *out)
{
    if (!a || mxGetNumberOfElements(a) != 1 || mxIsComplex(a) ||
        !(mxIsNumeric(a) || mxIsLogical(a)))
        return -1;
    *out = mxGetScalar(a);
    return 0;
}

/* A value given for a setting, as text for ofm_settings_set: a char row
 * as is, a scalar as %.17g, a logical as 1/0. */
static int value_text(const mxArray *a, char *buf, size_t size)
{
    double v;
    if (is_text(a)) {
        char *s = text_of(a);
        if (!s)
            return -1;
        snprintf(buf, size, "%s", s);
        mxFree(s);
        return 0;
    }
    if (scalar_of(a, &v) != 0)
        return -1;
    if (mxIsLogical(a))
        snprintf(buf, size, "%d", v != 0);
    else
        snprintf(buf, size, "%.17g", v);
    return 0;
}

static int eq_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++) {
        char x = *a >= 'A' && *a <= 'Z' ? (char)(*a - 'A' + 'a') : *a;
        char y = *b >= 'A' && *b <= 'Z' ? (char)(*b - 'A' + 'a') : *b;
        if (x != y)
            return 0;
    }
    return *a == *b;
}

/* 'L'|'R'|'both'|'none' (or 'left', 'right'; any case) into the pair's two
 * sides, as --hindfoot-flat (ofm_settings_set_sides). */
static int set_sides(ofm_settings *over, const char *option, const mxArray *value,
                     ofm_error *err)
{
    char v[16];
    if (!is_text(value) || value_text(value, v, sizeof v) != 0)
        return usage(err, "%s: give 'L', 'R', 'both' or 'none'", option);
    return ofm_settings_set_sides(over, option, v, option, err);
}

/* 'Set' value: 'NAME=VALUE', a cell of those, or an n x 2 cell {NAME, value}. */
static int set_one(ofm_settings *over, const char *assignment, ofm_error *err)
{
    char buf[512];
    snprintf(buf, sizeof buf, "%s", assignment);
    char *eq = strchr(buf, '=');
    if (!eq || eq == buf)
        return usage(err, "Set: '%s' is not NAME=VALUE", assignment);
    *eq = '\0';
    return ofm_settings_set(over, buf, eq + 1, err);
}

static int apply_set(ofm_settings *over, const mxArray *v, ofm_error *err)
{
    char name[128], value[512];
    if (is_text(v)) {
        if (value_text(v, value, sizeof value) != 0)
            return usage(err, "%s: not text", "Set");
        return set_one(over, value, err);
    }
    if (!mxIsCell(v))
        return usage(err, "%s: give 'NAME=VALUE', a cell of them or {NAME, value; ...}",
                     "Set");
    size_t m = mxGetM(v), n = mxGetN(v);
    /* {NAME, value; ...}: two columns whose first holds names without '=' */
    int rows = n == 2 && m >= 1 && is_text(mxGetCell(v, 0)) &&
               value_text(mxGetCell(v, 0), name, sizeof name) == 0 && !strchr(name, '=');
    if (rows) {
        for (size_t i = 0; i < m; i++) {
            const mxArray *k = mxGetCell(v, i), *x = mxGetCell(v, i + m);
            if (!is_text(k) || value_text(k, name, sizeof name) != 0 ||
                value_text(x, value, sizeof value) != 0)
                return usage(err, "%s: each row is {NAME, value}", "Set");
            int rc = ofm_settings_set(over, name, value, err);
            if (rc)
                return rc;
        }
        return 0;
    }
    for (size_t i = 0; i < m * n; i++) {
        const mxArray *x = mxGetCell(v, i);
        if (!is_text(x) || value_text(x, value, sizeof value) != 0)
            return usage(err, "%s: each cell is 'NAME=VALUE'", "Set");
        int rc = set_one(over, value, err);
        if (rc)
            return rc;
    }
    return 0;
}

static const struct {
    const char *option, *setting; /* on = 1 unless inverted */
    int inverted;
} SWITCHES[] = {
    {"NoReplace4", "Replace4", 1},      {"Replace4", "Replace4", 0},
    {"SingleTibia", "SingleTibia", 0},  {"NewHindFootFlat", "NewHindFootFlat", 0},
    {"NewHallux", "NewHallux", 0},      {"GapFill", "GapFill", 0},
};

static int apply_option(ofm_settings *over, const char *name, const mxArray *v,
                        ofm_error *err)
{
    char text[512];
    double x;
    if (eq_nocase(name, "Model") || eq_nocase(name, "Version")) {
        if (is_text(v)) {
            if (value_text(v, text, sizeof text) != 0)
                return usage(err, "%s: give '1.0' or '1.1'", name);
        } else if (scalar_of(v, &x) == 0 && (x == 1.0 || x == 1.1)) {
            snprintf(text, sizeof text, "%s", x == 1.0 ? "1.0" : "1.1");
        } else {
            return usage(err, "%s: give '1.0' or '1.1'", name);
        }
        if (strcmp(text, "1.0") != 0 && strcmp(text, "1.1") != 0 && strcmp(text, "1") != 0)
            return ofm_error_set(err, OFM_EUSAGE, "%s: '%s' is not 1.0 or 1.1", name, text);
        return ofm_settings_set(over, "version", strcmp(text, "1.1") == 0 ? "1.1" : "1.0",
                                err);
    }
    if (eq_nocase(name, "HindFootFlat"))
        return set_sides(over, "HindFootFlat", v, err);
    if (eq_nocase(name, "UseFloorFF"))
        return set_sides(over, "UseFloorFF", v, err);
    if (eq_nocase(name, "MarkerDiameter")) {
        if (scalar_of(v, &x) != 0 || mxIsLogical(v) || !isfinite(x) || x <= 0)
            return usage(err, "%s: give a diameter in mm (a number > 0)", "MarkerDiameter");
        snprintf(text, sizeof text, "%.17g", x);
        return ofm_settings_set(over, "MarkerDiameter", text, err);
    }
    if (eq_nocase(name, "Set"))
        return apply_set(over, v, err);
    for (size_t k = 0; k < sizeof SWITCHES / sizeof SWITCHES[0]; k++) {
        if (!eq_nocase(name, SWITCHES[k].option))
            continue;
        if (scalar_of(v, &x) != 0 || (x != 0 && x != 1))
            return usage(err, "%s: give true or false", SWITCHES[k].option);
        int on = (x != 0) != SWITCHES[k].inverted;
        return ofm_settings_set(over, SWITCHES[k].setting, on ? "1" : "0", err);
    }
    /* any PROCESSING name: RKneeWidth, 87 (the library names unknown ones) */
    if (value_text(v, text, sizeof text) != 0)
        return usage(err, "%s: give a number, true/false or text", name);
    return ofm_settings_set(over, name, text, err);
}

/* Name/value pairs a[0..n) into a new *out (the Settings file first, then the
 * options over it). *out is NULL on failure. */
static int settings_from(int n, const mxArray *a[], ofm_settings **out, ofm_error *err)
{
    *out = NULL;
    if (n % 2 != 0)
        return ofm_error_set(err, OFM_EUSAGE, "options come in name/value pairs "
                                              "(%d arguments given)", n);
    for (int i = 0; i < n; i += 2)
        if (!is_text(a[i]))
            return ofm_error_set(err, OFM_EUSAGE, "option %d: a name must be text", i / 2 + 1);
    ofm_settings *s = ofm_capi_settings_new();
    if (!s)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory");
    int rc = 0;
    char name[128];
    for (int i = 0; i < n && !rc; i += 2) {
        value_text(a[i], name, sizeof name);
        if (!eq_nocase(name, "Settings"))
            continue;
        char *path = text_of(a[i + 1]);
        rc = path ? ofm_settings_load(path, s, err)
                  : usage(err, "%s: give a file name", "Settings");
        if (path)
            mxFree(path);
    }
    for (int i = 0; i < n && !rc; i += 2) {
        value_text(a[i], name, sizeof name);
        if (!eq_nocase(name, "Settings"))
            rc = apply_option(s, name, a[i + 1], err);
    }
    if (rc) {
        ofm_capi_settings_free(s);
        return rc;
    }
    *out = s;
    return 0;
}

/* ---- results -------------------------------------------------------------- */

static mxArray *cellstr_row(size_t n, const char *(*get)(const void *, size_t),
                            const void *obj)
{
    mxArray *c = mxCreateCellMatrix(1, (mwSize)n);
    for (size_t i = 0; i < n; i++) {
        const char *s = get(obj, i);
        mxSetCell(c, (mwIndex)i, mxCreateString(s ? s : ""));
    }
    return c;
}

static const char *point_label(const void *c, size_t i) { return ofm_capi_c3d_point_label(c, i); }
static const char *point_desc(const void *c, size_t i) { return ofm_capi_c3d_point_desc(c, i); }
static const char *analog_label(const void *c, size_t i) { return ofm_capi_c3d_analog_label(c, i); }

static mxArray *scalar(double v)
{
    return mxCreateDoubleScalar(v);
}

/* One C3D parameter's value: text as a char row (one string) or a column
 * cell of strings (trailing blanks removed); numbers as a double array of
 * the parameter's dimensions (C3D's first dimension varies fastest, as in
 * MATLAB). */
static mxArray *param_value(const ofm_c3d *c, size_t g, size_t i)
{
    int type = ofm_capi_c3d_param_type(c, g, i), nd = ofm_capi_c3d_param_ndim(c, g, i);
    const void *data = ofm_capi_c3d_param_data(c, g, i);
    size_t count = 1;
    int dims[8];
    if (nd < 0 || nd > 7)
        nd = 0;
    for (int k = 0; k < nd; k++) {
        dims[k] = ofm_capi_c3d_param_dim(c, g, i, k);
        count *= dims[k] > 0 ? (size_t)dims[k] : 0;
    }
    if (type == -1) {
        const char *s = data;
        size_t w = nd >= 1 ? (size_t)dims[0] : count;
        size_t nstr = w ? count / w : 0;
        if (!s || count == 0)
            return mxCreateString("");
        mxArray *cell = nd <= 1 ? NULL : mxCreateCellMatrix((mwSize)nstr, 1);
        for (size_t k = 0; k < nstr; k++) {
            char buf[256];
            size_t len = w < sizeof buf - 1 ? w : sizeof buf - 1;
            memcpy(buf, s + k * w, len);
            while (len > 0 && (buf[len - 1] == ' ' || buf[len - 1] == '\0'))
                len--;
            buf[len] = '\0';
            for (size_t j = 0; j < len; j++)   /* MATLAB strings: no NUL, ASCII here */
                if (buf[j] == '\0' || (unsigned char)buf[j] > 127)
                    buf[j] = '?';
            if (!cell)
                return mxCreateString(buf);
            mxSetCell(cell, (mwIndex)k, mxCreateString(buf));
        }
        return cell;
    }
    mwSize mdims[8] = {1, 1};
    int mnd = nd < 2 ? 2 : nd;
    if (nd == 1)
        mdims[0] = (mwSize)dims[0];
    for (int k = 0; nd >= 2 && k < nd; k++)
        mdims[k] = (mwSize)dims[k];
    if (!data)
        return mxCreateDoubleMatrix(0, 0, mxREAL);
    mxArray *a = mxCreateNumericArray((mwSize)mnd, mdims, mxDOUBLE_CLASS, mxREAL);
    double *out = mxGetPr(a);
    for (size_t k = 0; k < count; k++) {
        if (type == 1)
            out[k] = ((const signed char *)data)[k];
        else if (type == 2)
            out[k] = ((const short *)data)[k];
        else
            out[k] = ((const float *)data)[k];
    }
    return a;
}

/* {group, name, value} rows of every parameter (the .m file makes a struct). */
static mxArray *parameters(const ofm_c3d *c)
{
    size_t n = 0;
    for (size_t g = 0; g < ofm_capi_c3d_ngroups(c); g++)
        n += ofm_capi_c3d_nparams(c, g);
    mxArray *cell = mxCreateCellMatrix((mwSize)n, 3);
    size_t row = 0;
    for (size_t g = 0; g < ofm_capi_c3d_ngroups(c); g++) {
        const char *gname = ofm_capi_c3d_group_name(c, g);
        for (size_t i = 0; i < ofm_capi_c3d_nparams(c, g); i++, row++) {
            const char *pname = ofm_capi_c3d_param_name(c, g, i);
            mxSetCell(cell, (mwIndex)row, mxCreateString(gname ? gname : ""));
            mxSetCell(cell, (mwIndex)(row + n), mxCreateString(pname ? pname : ""));
            mxSetCell(cell, (mwIndex)(row + 2 * n), param_value(c, g, i));
        }
    }
    return cell;
}

static const char *C3D_FIELDS[] = {"labels", "descriptions", "points", "residuals",
                                   "rate", "first_frame", "analog", "analog_labels",
                                   "analog_rate", "parameters"};

/* The C3D as a struct; points is frames x 3 x points (NaN invalid). Builds
 * only mxArrays: c stays the caller's. */
static mxArray *c3d_struct(const ofm_c3d *c, ofm_error *err)
{
    size_t nf = ofm_capi_c3d_nframes(c), np = ofm_capi_c3d_npoints(c);
    size_t na = ofm_capi_c3d_nanalog(c), per = ofm_capi_c3d_analog_per_frame(c);
    if (np && nf > (size_t)-1 / 3 / np)
        return ofm_error_set(err, OFM_ENOMEM, "out of memory"), NULL;
    double *xyz = malloc((nf * np * 3 + 1) * sizeof *xyz);
    double *res = malloc((nf * np + 1) * sizeof *res);
    if (!xyz || !res) {
        free(xyz);
        free(res);
        ofm_error_set(err, OFM_ENOMEM, "out of memory (%zu frames x %zu points)", nf, np);
        return NULL;
    }
    ofm_capi_c3d_points(c, xyz);
    ofm_capi_c3d_residuals(c, res);
    mxArray *s = mxCreateStructMatrix(1, 1, sizeof C3D_FIELDS / sizeof C3D_FIELDS[0],
                                      C3D_FIELDS);
    mwSize dims[3] = {(mwSize)nf, 3, (mwSize)np};
    mxArray *pts = mxCreateNumericArray(3, dims, mxDOUBLE_CLASS, mxREAL);
    mxArray *rs = mxCreateDoubleMatrix((mwSize)nf, (mwSize)np, mxREAL);
    double *p = mxGetPr(pts), *r = mxGetPr(rs);
    for (size_t f = 0; f < nf; f++)
        for (size_t j = 0; j < np; j++) {
            for (int k = 0; k < 3; k++)
                p[f + nf * (k + 3 * j)] = xyz[(f * np + j) * 3 + k];
            r[f + nf * j] = res[f * np + j];
        }
    free(xyz);
    free(res);
    const double *an = ofm_capi_c3d_analog(c);
    size_t ns = an ? nf * per : 0;
    mxArray *ana = mxCreateDoubleMatrix((mwSize)ns, (mwSize)(an ? na : 0), mxREAL);
    double *ap = mxGetPr(ana);
    for (size_t i = 0; an && i < ns; i++)
        for (size_t ch = 0; ch < na; ch++)
            ap[i + ns * ch] = an[i * na + ch];
    mxSetField(s, 0, "labels", cellstr_row(np, point_label, c));
    mxSetField(s, 0, "descriptions", cellstr_row(np, point_desc, c));
    mxSetField(s, 0, "points", pts);
    mxSetField(s, 0, "residuals", rs);
    mxSetField(s, 0, "rate", scalar(ofm_capi_c3d_point_rate(c)));
    mxSetField(s, 0, "first_frame", scalar((double)ofm_capi_c3d_first_frame(c)));
    mxSetField(s, 0, "analog", ana);
    mxSetField(s, 0, "analog_labels", cellstr_row(na, analog_label, c));
    mxSetField(s, 0, "analog_rate", scalar(ofm_capi_c3d_analog_rate(c)));
    mxSetField(s, 0, "parameters", parameters(c));
    return s;
}

static const char *version_text(int v)
{
    return v == 11 ? "1.1" : "1.0";
}

static const char *CAL_FIELDS[] = {"version", "side_present", "foot_length", "values",
                                   "points", "warning", "text"};
static const char *POINT_FIELDS[] = {"name", "side", "segment", "xyz"};

/* The calibration as a struct; `text` is the calibration file (what
 * dynamic() parses back). */
static mxArray *calib_struct(const ofm_calib *cal, ofm_error *err)
{
    char *text = NULL;
    if (ofm_calib_format(cal, &text, NULL, err) != 0)
        return NULL;
    mxArray *s = mxCreateStructMatrix(1, 1, sizeof CAL_FIELDS / sizeof CAL_FIELDS[0],
                                      CAL_FIELDS);
    mxSetField(s, 0, "text", mxCreateString(text));
    free(text);
    mxSetField(s, 0, "version", mxCreateString(version_text(ofm_capi_calib_version(cal))));
    mxArray *side = mxCreateLogicalMatrix(1, 2), *len = mxCreateDoubleMatrix(1, 2, mxREAL);
    for (int k = 0; k < 2; k++) {
        mxGetLogicals(side)[k] = ofm_capi_calib_side_present(cal, k) != 0;
        mxGetPr(len)[k] = ofm_capi_calib_foot_length(cal, k);
    }
    mxSetField(s, 0, "side_present", side);   /* [left right] */
    mxSetField(s, 0, "foot_length", len);     /* mm, [left right] */
    size_t nv = ofm_capi_calib_nvalues(cal), np = ofm_capi_calib_npoints(cal);
    mxArray *values = mxCreateCellMatrix((mwSize)nv, 2);
    for (size_t i = 0; i < nv; i++) {
        const char *name = NULL;
        double v = NAN;
        ofm_capi_calib_value(cal, i, &name, &v);
        mxSetCell(values, (mwIndex)i, mxCreateString(name ? name : ""));
        mxSetCell(values, (mwIndex)(i + nv), scalar(v));
    }
    mxSetField(s, 0, "values", values);
    mxArray *pts = mxCreateStructMatrix((mwSize)np, 1, 4, POINT_FIELDS);
    for (size_t i = 0; i < np; i++) {
        const char *name = NULL, *seg = NULL;
        int sd = 0;
        mxArray *xyz = mxCreateDoubleMatrix(1, 3, mxREAL);
        ofm_capi_calib_point(cal, i, &name, &sd, &seg, mxGetPr(xyz));
        mxSetField(pts, (mwIndex)i, "name", mxCreateString(name ? name : ""));
        mxSetField(pts, (mwIndex)i, "side", mxCreateString(sd ? "R" : "L"));
        mxSetField(pts, (mwIndex)i, "segment", mxCreateString(seg ? seg : ""));
        mxSetField(pts, (mwIndex)i, "xyz", xyz);
    }
    mxSetField(s, 0, "points", pts);
    const char *w = ofm_capi_calib_warning(cal);
    mxSetField(s, 0, "warning", mxCreateString(w ? w : ""));
    return s;
}

static const char *INFO_FIELDS[] = {"first_frame", "rate", "version", "warning", "nframes"};

/* Outputs as {channel: frames x 3} and the info struct. */
static void outputs_structs(const ofm_outputs *o, mxArray **out, mxArray **info)
{
    size_t nc = ofm_capi_outputs_nchannels(o), nf = ofm_capi_outputs_nframes(o);
    const char **names = mxCalloc(nc + 1, sizeof *names);
    for (size_t i = 0; i < nc; i++)
        names[i] = ofm_capi_outputs_name(o, i);
    *out = mxCreateStructMatrix(1, 1, (int)nc, names);
    mxFree((void *)names);
    for (size_t i = 0; i < nc; i++) {
        const double *d = ofm_capi_outputs_data(o, i);
        mxArray *a = mxCreateDoubleMatrix((mwSize)nf, 3, mxREAL);
        double *p = mxGetPr(a);
        for (size_t f = 0; f < nf; f++)
            for (int k = 0; k < 3; k++)
                p[f + nf * k] = d ? d[f * 3 + k] : NAN;
        mxSetFieldByNumber(*out, 0, (int)i, a);
    }
    *info = mxCreateStructMatrix(1, 1, 5, INFO_FIELDS);
    const char *w = ofm_capi_outputs_warning(o);
    mxSetField(*info, 0, "first_frame", scalar((double)ofm_capi_outputs_first_frame(o)));
    mxSetField(*info, 0, "rate", scalar(ofm_capi_outputs_rate(o)));
    mxSetField(*info, 0, "version", mxCreateString(version_text(ofm_capi_outputs_version(o))));
    mxSetField(*info, 0, "warning", mxCreateString(w ? w : ""));
    mxSetField(*info, 0, "nframes", scalar((double)nf));
}

/* ---- calibration argument --------------------------------------------------- */

/* A C3D file: byte 2 is the key 0x50 (as `ofm dynamic --calib` tells it
 * from a text calibration, whose first line is a '#' comment). */
static int file_is_c3d(const char *path)
{
    unsigned char head[2];
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;   /* the reader reports it */
    size_t n = fread(head, 1, 2, f);
    fclose(f);
    return n == 2 && head[1] == 0x50 && head[0] != '#';
}

static int calib_from(const mxArray *a, ofm_calib **out, ofm_error *err)
{
    *out = NULL;
    if (mxIsStruct(a) && mxGetNumberOfElements(a) == 1) {
        const mxArray *t = mxGetField(a, 0, "text");
        char *text = text_of(t);
        if (!text)
            return ofm_error_set(err, OFM_EUSAGE, "calib: a struct from openofm.static "
                                                  "(with its field 'text') or a file name");
        int rc = ofm_calib_parse(text, strlen(text), "calib", out, err);
        mxFree(text);
        return rc;
    }
    char *path = text_of(a);
    if (!path)
        return ofm_error_set(err, OFM_EUSAGE, "calib: a struct from openofm.static or a "
                                              "file name (text calibration or C3D)");
    int rc;
    if (!file_is_c3d(path)) {
        rc = ofm_calib_read(path, out, err);
    } else {
        ofm_c3d *c = NULL;
        rc = ofm_c3d_read(path, &c, err);
        if (!rc)
            rc = ofm_calib_from_c3d(c, path, out, err);
        ofm_c3d_free(c);
    }
    mxFree(path);
    return rc;
}

/* ---- commands --------------------------------------------------------------- */

static char *path_arg(const mxArray *a, const char *what, ofm_error *err)
{
    if (is_text(a) && has_nul(a)) {
        usage(err, "%s: the file name holds a NUL character", what);
        return NULL;
    }
    char *p = text_of(a);
    if (!p || !p[0])
        usage(err, "%s: give a file name (text)", what);
    return p && p[0] ? p : NULL;
}

/* A command's start: err cleared, and a usage error (raised: it does not
 * return) unless the call has the shape `ok` says. */
static void begin(ofm_error *err, int ok, const char *usage_text)
{
    ofm_error_clear(err);
    if (!ok) {
        usage(err, "%s", usage_text);
        throw_error(OFM_EUSAGE, err);
    }
}

/* path_arg, raising its usage error. */
static char *need_path(const mxArray *a, const char *what, ofm_error *err)
{
    char *p = path_arg(a, what, err);
    if (!p)
        throw_error(OFM_EUSAGE, err);
    return p;
}

static void cmd_read_c3d(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
{
    ofm_error err;
    begin(&err, nrhs == 1 && nlhs <= 1, "usage: c = openofm.read_c3d(file)");
    char *path = need_path(prhs[0], "read_c3d", &err);
    ofm_c3d *c = NULL;
    int rc = ofm_c3d_read(path, &c, &err);
    if (rc)
        throw_error(rc, &err);
    plhs[0] = c3d_struct(c, &err);
    ofm_c3d_free(c);
    if (!plhs[0])
        throw_error(err.code ? err.code : OFM_ENOMEM, &err);
}

static void cmd_static(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
{
    ofm_error err;
    begin(&err, nrhs >= 1 && nlhs <= 1, "usage: cal = openofm.static(file, name, value, ...)");
    char *path = need_path(prhs[0], "static", &err);
    ofm_settings *over = NULL;
    int rc = settings_from(nrhs - 1, prhs + 1, &over, &err);
    if (rc)
        throw_error(rc, &err);
    ofm_calib *cal = NULL;
    rc = ofm_run_static(path, over, &cal, &err);
    ofm_capi_settings_free(over);
    if (rc)
        throw_error(rc, &err);
    plhs[0] = calib_struct(cal, &err);
    ofm_calib_free(cal);
    if (!plhs[0])
        throw_error(err.code ? err.code : OFM_ENOMEM, &err);
}

/* dynamic: prhs = walk, calib, options; process: static, walk, options. */
static void cmd_dynamic(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[],
                        int process)
{
    ofm_error err;
    begin(&err, nrhs >= 2 && nlhs <= 2,
          process ? "usage: [out, info] = openofm.process(static_file, walk_file, name, value, ...)"
                  : "usage: [out, info] = openofm.dynamic(walk_file, calib, name, value, ...)");
    char *walk = path_arg(prhs[process ? 1 : 0], process ? "process" : "dynamic", &err);
    char *stat = process ? path_arg(prhs[0], "process", &err) : NULL;
    if (!walk || (process && !stat))
        throw_error(OFM_EUSAGE, &err);
    ofm_settings *over = NULL;
    int rc = settings_from(nrhs - 2, prhs + 2, &over, &err);
    if (rc)
        throw_error(rc, &err);
    ofm_calib *cal = NULL;
    /* dynamic with calib [] and 'PiG', 'only': Plug-in Gait alone from the
     * trial's own values, as `ofm dynamic TRIAL --pig only` (no calibration) */
    int alone = !process && mxIsEmpty(prhs[1]) && over && over->pig_mode == OFM_PIG_ONLY;
    rc = process ? ofm_run_static(stat, over, &cal, &err)
         : alone ? OFM_OK
                 : calib_from(prhs[1], &cal, &err);
    ofm_outputs *o = NULL;
    /* process: the options shaped the calibration (as `ofm process`); the
     * PiG mode holds for the walking trial too ('PiG', 'off': its own PiG
     * values do not bring Plug-in Gait back), and so do 'Kinetics' and
     * 'ForcePlates', which only a walking trial uses */
    ofm_settings pig;
    ofm_settings_init(&pig);
    pig.pig_mode = over ? over->pig_mode : -1;
    if (over) {
        pig.kinetics_mode = over->kinetics_mode;
        memcpy(pig.force_plates, over->force_plates, sizeof pig.force_plates);
        /* the Settings file's markers: map reads the walking trial too, as
         * `ofm process --settings` (it renamed the static's labels only) */
        pig.nmarkers = over->nmarkers;
        memcpy(pig.markers, over->markers, sizeof pig.markers);
    }
    if (!rc)
        rc = ofm_run_dynamic(walk, cal,
                             process ? (pig.pig_mode >= 0 || pig.kinetics_mode >= 0 ||
                                                pig.force_plates[0] || pig.nmarkers
                                            ? &pig
                                            : NULL)
                                     : over,
                             &o, &err);
    ofm_capi_settings_free(over);
    ofm_calib_free(cal);
    if (rc) {
        ofm_outputs_free(o);
        throw_error(rc, &err);
    }
    mxArray *out, *info;
    outputs_structs(o, &out, &info);
    ofm_outputs_free(o);
    plhs[0] = out;
    if (nlhs > 1)
        plhs[1] = info;
    else
        mxDestroyArray(info);
}

/* ---- events ----------------------------------------------------------------- */

static const char *EV_FIELDS[] = {"context", "label", "description", "time", "frame",
                                  "icon_id", "source"};
static const char *EVINFO_FIELDS[] = {"ndetected", "nkinematic", "nforce", "nplates", "note"};

static const char *source_name(ofm_event_source s)
{
    return s == OFM_SOURCE_KINEMATIC ? "kinematic" : s == OFM_SOURCE_FORCE ? "force" : "file";
}

static mxArray *events_struct(const ofm_events *ev)
{
    mxArray *s = mxCreateStructMatrix(1, 1, 7, EV_FIELDS);
    mwSize n = (mwSize)ev->n;
    mxArray *ctx = mxCreateCellMatrix(n, 1), *lab = mxCreateCellMatrix(n, 1);
    mxArray *desc = mxCreateCellMatrix(n, 1), *src = mxCreateCellMatrix(n, 1);
    mxArray *t = mxCreateDoubleMatrix(n, 1, mxREAL), *fr = mxCreateDoubleMatrix(n, 1, mxREAL);
    mxArray *icon = mxCreateDoubleMatrix(n, 1, mxREAL);
    for (size_t i = 0; i < ev->n; i++) {
        const ofm_event *e = &ev->ev[i];
        mxSetCell(ctx, (mwIndex)i, mxCreateString(ofm_event_context_name(e->context)));
        mxSetCell(lab, (mwIndex)i, mxCreateString(e->label));
        mxSetCell(desc, (mwIndex)i, mxCreateString(e->description));
        mxSetCell(src, (mwIndex)i, mxCreateString(source_name(e->source)));
        mxGetPr(t)[i] = e->time;
        mxGetPr(fr)[i] = (double)e->frame;
        mxGetPr(icon)[i] = e->icon_id;
    }
    mxSetField(s, 0, "context", ctx);
    mxSetField(s, 0, "label", lab);
    mxSetField(s, 0, "description", desc);
    mxSetField(s, 0, "time", t);
    mxSetField(s, 0, "frame", fr);
    mxSetField(s, 0, "icon_id", icon);
    mxSetField(s, 0, "source", src);
    return s;
}

static int events_options(int n, const mxArray *a[], ofm_detect_method *method,
                          int *replace, ofm_settings **set, ofm_error *err)
{
    char name[64], value[64];
    double x;
    *method = OFM_DETECT_AUTO;
    *replace = 0;
    *set = NULL;
    if (n % 2 != 0)
        return ofm_error_set(err, OFM_EUSAGE, "options come in name/value pairs "
                                              "(%d arguments given)", n);
    for (int i = 0; i < n; i += 2) {
        if (!is_text(a[i]) || value_text(a[i], name, sizeof name) != 0)
            return ofm_error_set(err, OFM_EUSAGE, "option %d: a name must be text", i / 2 + 1);
        if (eq_nocase(name, "Method")) {
            if (!is_text(a[i + 1]) || value_text(a[i + 1], value, sizeof value) != 0)
                value[0] = '\0';
            if (eq_nocase(value, "auto"))
                *method = OFM_DETECT_AUTO;
            else if (eq_nocase(value, "kinematic"))
                *method = OFM_DETECT_KINEMATIC;
            else if (eq_nocase(value, "force"))
                *method = OFM_DETECT_FORCE;
            else if (eq_nocase(value, "zeni"))
                *method = OFM_DETECT_ZENI;
            else
                return usage(err, "%s: give 'auto', 'kinematic', 'force' or 'zeni'", "Method");
        } else if (eq_nocase(name, "Replace")) {
            if (scalar_of(a[i + 1], &x) != 0 || (x != 0 && x != 1))
                return usage(err, "%s: give true or false", "Replace");
            *replace = x != 0;
        } else if (eq_nocase(name, "Settings")) {
            /* its markers: map renames the trial's labels, as `ofm events
             * --settings FILE` */
            char *path = text_of(a[i + 1]);
            if (!path)
                return usage(err, "%s: give a file name", "Settings");
            if (!*set && !(*set = ofm_capi_settings_new())) {
                mxFree(path);
                return ofm_error_set(err, OFM_ENOMEM, "out of memory");
            }
            int rc = ofm_settings_load(path, *set, err);
            mxFree(path);
            if (rc)
                return rc;
        } else {
            return usage(err, "events: unknown option '%s' (Method, Replace, Settings)", name);
        }
    }
    return 0;
}

static void cmd_events(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
{
    ofm_error err;
    begin(&err, nrhs >= 1 && nlhs <= 2,
          "usage: [ev, info] = openofm.events(file, 'Method', m, 'Replace', tf)");
    char *path = need_path(prhs[0], "events", &err);
    ofm_detect_method method;
    int replace;
    ofm_settings *set = NULL;
    /* *set (the 'Settings' file) is the caller's to free, also on failure */
    int rc = events_options(nrhs - 1, prhs + 1, &method, &replace, &set, &err);
    if (rc) {
        ofm_capi_settings_free(set);
        throw_error(rc, &err);
    }
    ofm_c3d *c = NULL;
    rc = ofm_trial_c3d_read(path, set, &c, NULL, 0, &err);
    ofm_capi_settings_free(set);
    if (rc)
        throw_error(rc, &err);
    ofm_events ev;
    ofm_detect_info di;
    size_t ndet = 0;
    memset(&di, 0, sizeof di);
    ofm_events_init(&ev);
    rc = ofm_events_update(c, method, replace, &ev, &ndet, &di, &err);
    ofm_c3d_free(c);
    if (rc) {
        ofm_events_free(&ev);
        throw_error(rc, &err);
    }
    plhs[0] = events_struct(&ev);
    ofm_events_free(&ev);
    if (nlhs > 1) {
        mxArray *info = mxCreateStructMatrix(1, 1, 5, EVINFO_FIELDS);
        mxSetField(info, 0, "ndetected", scalar((double)ndet));
        mxSetField(info, 0, "nkinematic", scalar((double)di.nkinematic));
        mxSetField(info, 0, "nforce", scalar((double)di.nforce));
        mxSetField(info, 0, "nplates", scalar((double)di.nplates));
        mxSetField(info, 0, "note", mxCreateString(di.note));
        plhs[1] = info;
    }
}

/* ---- cycles ----------------------------------------------------------------- */

static const char *SIDE_NAMES[2] = {"Left", "Right"};

/* {channel: points x 3} of a curve laid out [(ch * 3 + comp) * np + p]. */
static mxArray *curves_struct(const ofm_cycles *s, const double *curve)
{
    size_t np = ofm_capi_cycles_npoints(s);
    const char *names[OFM_CYCLE_NCHANNELS];
    size_t idx[OFM_CYCLE_NCHANNELS], n = 0;
    for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++)
        if (ofm_cycles_has_channel(s, ch)) {
            idx[n] = ch;
            names[n++] = ofm_cycle_channel_name(ch);
        }
    mxArray *st = mxCreateStructMatrix(1, 1, (int)n, names);
    for (size_t k = 0; k < n; k++) {
        mxArray *a = mxCreateDoubleMatrix((mwSize)np, 3, mxREAL);
        double *p = mxGetPr(a);
        for (int comp = 0; comp < 3; comp++)
            for (size_t i = 0; i < np; i++)
                p[i + np * comp] = curve ? curve[(idx[k] * 3 + comp) * np + i] : NAN;
        mxSetFieldByNumber(st, 0, (int)k, a);
    }
    return st;
}

/* {channel: {measure: 1 x 3}} of discrete[(ch * 3 + comp) * OFM_DISC_N + d]. */
static mxArray *discrete_struct(const ofm_cycles *s, const double *disc)
{
    const char *names[OFM_CYCLE_NCHANNELS], *measures[OFM_DISC_N];
    size_t idx[OFM_CYCLE_NCHANNELS], n = 0;
    for (int d = 0; d < OFM_DISC_N; d++)
        measures[d] = ofm_discrete_name(d);
    for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++)
        if (ofm_cycles_has_channel(s, ch)) {
            idx[n] = ch;
            names[n++] = ofm_cycle_channel_name(ch);
        }
    mxArray *st = mxCreateStructMatrix(1, 1, (int)n, names);
    for (size_t k = 0; k < n; k++) {
        mxArray *m = mxCreateStructMatrix(1, 1, OFM_DISC_N, measures);
        for (int d = 0; d < OFM_DISC_N; d++) {
            mxArray *v = mxCreateDoubleMatrix(1, 3, mxREAL);
            for (int comp = 0; comp < 3; comp++)
                mxGetPr(v)[comp] = disc ? disc[(idx[k] * 3 + comp) * OFM_DISC_N + d] : NAN;
            mxSetFieldByNumber(m, 0, d, v);
        }
        mxSetFieldByNumber(st, 0, (int)k, m);
    }
    return st;
}

static const char *CYCLE_FIELDS[] = {"trial", "side", "cycle", "foot_strike",
                                     "next_foot_strike", "foot_off", "foot_off_pct",
                                     "stride_time", "cadence", "stance_pct", "curves",
                                     "discrete"};
static const char *EXCL_FIELDS[] = {"trial", "side", "cycle", "channel", "reason"};
static const char *CYCLES_FIELDS[] = {"points", "percent", "version", "trials", "channels",
                                      "cycles", "mean", "sd", "n", "excluded"};
static const char *SIDE_FIELDS[] = {"Left", "Right"};

static const char *trial_name(const void *s, size_t t)
{
    return ofm_capi_cycles_trial_name(s, t);
}

static mxArray *cycles_struct(const ofm_cycles *s)
{
    size_t np = ofm_capi_cycles_npoints(s), nc = ofm_capi_cycles_ncycles(s);
    size_t nt = ofm_capi_cycles_ntrials(s);
    mxArray *r = mxCreateStructMatrix(1, 1, 10, CYCLES_FIELDS);
    mxSetField(r, 0, "points", scalar((double)np));
    mxArray *pct = mxCreateDoubleMatrix((mwSize)np, 1, mxREAL);
    for (size_t i = 0; i < np; i++)
        mxGetPr(pct)[i] = np > 1 ? 100.0 * (double)i / (double)(np - 1) : 0;
    mxSetField(r, 0, "percent", pct);
    /* '' for trials of Plug-in Gait alone (no OFM version) */
    int cv = ofm_capi_cycles_version(s);
    mxSetField(r, 0, "version", mxCreateString(cv ? version_text(cv) : ""));
    mxSetField(r, 0, "trials", cellstr_row(nt, trial_name, s));
    size_t nch = 0;
    for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++)
        nch += ofm_cycles_has_channel(s, ch) != 0;
    mxArray *chans = mxCreateCellMatrix(1, (mwSize)nch);
    for (size_t ch = 0, k = 0; ch < OFM_CYCLE_NCHANNELS; ch++)
        if (ofm_cycles_has_channel(s, ch))
            mxSetCell(chans, (mwIndex)k++, mxCreateString(ofm_cycle_channel_name(ch)));
    mxSetField(r, 0, "channels", chans);

    mxArray *cy = mxCreateStructMatrix((mwSize)nc, 1, 12, CYCLE_FIELDS);
    for (size_t i = 0; i < nc; i++) {
        size_t t = 0;
        int side = 0, number = 0;
        long fr[3] = {0, 0, -1};
        double st[4] = {NAN, NAN, NAN, NAN};
        ofm_capi_cycles_info(s, i, &t, &side, &number, fr, st);
        const char *tn = ofm_capi_cycles_trial_name(s, t);
        mxSetField(cy, (mwIndex)i, "trial", mxCreateString(tn ? tn : ""));
        mxSetField(cy, (mwIndex)i, "side", mxCreateString(SIDE_NAMES[side ? 1 : 0]));
        mxSetField(cy, (mwIndex)i, "cycle", scalar(number));
        mxSetField(cy, (mwIndex)i, "foot_strike", scalar((double)fr[0]));
        mxSetField(cy, (mwIndex)i, "next_foot_strike", scalar((double)fr[1]));
        mxSetField(cy, (mwIndex)i, "foot_off", scalar(fr[2] >= 0 ? (double)fr[2] : NAN));
        mxSetField(cy, (mwIndex)i, "stride_time", scalar(st[0]));
        mxSetField(cy, (mwIndex)i, "cadence", scalar(st[1]));
        mxSetField(cy, (mwIndex)i, "stance_pct", scalar(st[2]));
        mxSetField(cy, (mwIndex)i, "foot_off_pct", scalar(st[3]));
        mxSetField(cy, (mwIndex)i, "curves", curves_struct(s, ofm_capi_cycles_curve(s, i)));
        mxSetField(cy, (mwIndex)i, "discrete",
                   discrete_struct(s, ofm_capi_cycles_discrete(s, i)));
    }
    mxSetField(r, 0, "cycles", cy);

    mxArray *mean = mxCreateStructMatrix(1, 1, 2, SIDE_FIELDS);
    mxArray *sd = mxCreateStructMatrix(1, 1, 2, SIDE_FIELDS);
    mxArray *n = mxCreateStructMatrix(1, 1, 2, SIDE_FIELDS);
    for (int side = 0; side < 2; side++) {
        mxSetFieldByNumber(mean, 0, side, curves_struct(s, ofm_capi_cycles_mean(s, side)));
        mxSetFieldByNumber(sd, 0, side, curves_struct(s, ofm_capi_cycles_sd(s, side)));
        const char *names[OFM_CYCLE_NCHANNELS];
        size_t idx[OFM_CYCLE_NCHANNELS], k = 0;
        for (size_t ch = 0; ch < OFM_CYCLE_NCHANNELS; ch++)
            if (ofm_cycles_has_channel(s, ch)) {
                idx[k] = ch;
                names[k++] = ofm_cycle_channel_name(ch);
            }
        mxArray *ns = mxCreateStructMatrix(1, 1, (int)k, names);
        for (size_t j = 0; j < k; j++)
            mxSetFieldByNumber(ns, 0, (int)j, scalar((double)ofm_capi_cycles_nmean(s, side, idx[j])));
        mxSetFieldByNumber(n, 0, side, ns);
    }
    mxSetField(r, 0, "mean", mean);
    mxSetField(r, 0, "sd", sd);
    mxSetField(r, 0, "n", n);

    size_t ne = ofm_capi_cycles_nexcluded(s);
    mxArray *ex = mxCreateStructMatrix((mwSize)ne, 1, 5, EXCL_FIELDS);
    for (size_t i = 0; i < ne; i++) {
        size_t c = 0, ch = 0, t = 0;
        const char *why = NULL;
        int side = 0, number = 0;
        long fr[3];
        double st[4];
        ofm_capi_cycles_excluded(s, i, &c, &ch, &why);
        ofm_capi_cycles_info(s, c, &t, &side, &number, fr, st);
        const char *tn = ofm_capi_cycles_trial_name(s, t);
        mxSetField(ex, (mwIndex)i, "trial", mxCreateString(tn ? tn : ""));
        mxSetField(ex, (mwIndex)i, "side", mxCreateString(SIDE_NAMES[side ? 1 : 0]));
        mxSetField(ex, (mwIndex)i, "cycle", scalar(number));
        mxSetField(ex, (mwIndex)i, "channel", mxCreateString(ofm_cycle_channel_name(ch)));
        mxSetField(ex, (mwIndex)i, "reason", mxCreateString(why ? why : ""));
    }
    mxSetField(r, 0, "excluded", ex);
    return r;
}

static void cmd_cycles(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
{
    ofm_error err;
    double points = OFM_CYCLE_POINTS;
    begin(&err, nrhs >= 1 && nlhs <= 1, "usage: r = openofm.cycles(files, 'Points', n)");
    if ((nrhs - 1) % 2 != 0) {
        ofm_error_set(&err, OFM_EUSAGE, "options come in name/value pairs (%d arguments given)",
                      nrhs - 1);
        throw_error(OFM_EUSAGE, &err);
    }
    for (int i = 1; i < nrhs; i += 2) {
        char name[64];
        if (!is_text(prhs[i]) || value_text(prhs[i], name, sizeof name) != 0 ||
            !eq_nocase(name, "Points")) {
            usage(&err, "cycles: unknown option '%s' (Points)", is_text(prhs[i]) ? name : "?");
            throw_error(OFM_EUSAGE, &err);
        }
        if (scalar_of(prhs[i + 1], &points) != 0 || points != floor(points) || points < 2 ||
            points > OFM_CYCLE_MAX_POINTS) {
            usage(&err, "%s: give a whole number from 2 to 10001", "Points");
            throw_error(OFM_EUSAGE, &err);
        }
    }
    const mxArray *files = prhs[0];
    size_t nfiles = is_text(files) ? 1 : mxIsCell(files) ? mxGetNumberOfElements(files) : 0;
    if (nfiles == 0) {
        usage(&err, "%s", "cycles: give a file name or a cell of file names");
        throw_error(OFM_EUSAGE, &err);
    }
    for (size_t i = 0; !is_text(files) && i < nfiles; i++)
        if (!is_text(mxGetCell(files, (mwIndex)i))) {
            usage(&err, "%s", "cycles: every cell must be a file name (text)");
            throw_error(OFM_EUSAGE, &err);
        }
    char **paths = mxCalloc(nfiles, sizeof *paths);
    for (size_t i = 0; i < nfiles; i++) {
        paths[i] = path_arg(is_text(files) ? files : mxGetCell(files, (mwIndex)i), "cycles",
                            &err);
        if (!paths[i])
            throw_error(OFM_EUSAGE, &err);
    }
    ofm_cycles *s = ofm_cycles_new((size_t)points, &err);
    if (!s)
        throw_error(err.code ? err.code : OFM_ENOMEM, &err);
    /* named as `ofm cycles` names them; one file twice is refused */
    int rc = ofm_cycles_add_files(s, (const char *const *)paths, nfiles, NULL, 0, &err);
    if (!rc)
        rc = ofm_cycles_compute_means(s, &err);
    if (rc) {
        ofm_cycles_free(s);
        throw_error(rc, &err);
    }
    plhs[0] = cycles_struct(s);
    ofm_cycles_free(s);
}

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[])
{
    ofm_error err;
    ofm_error_clear(&err);
    char *cmd = nrhs >= 1 ? text_of(prhs[0]) : NULL;
    if (!cmd) {
        usage(&err, "%s", "ofm_mex: call it through the +openofm functions "
                          "(openofm.read_c3d, static, dynamic, process, events, cycles)");
        throw_error(OFM_EUSAGE, &err);
    }
    if (strcmp(cmd, "read_c3d") == 0)
        cmd_read_c3d(nlhs, plhs, nrhs - 1, prhs + 1);
    else if (strcmp(cmd, "static") == 0)
        cmd_static(nlhs, plhs, nrhs - 1, prhs + 1);
    else if (strcmp(cmd, "dynamic") == 0)
        cmd_dynamic(nlhs, plhs, nrhs - 1, prhs + 1, 0);
    else if (strcmp(cmd, "process") == 0)
        cmd_dynamic(nlhs, plhs, nrhs - 1, prhs + 1, 1);
    else if (strcmp(cmd, "events") == 0)
        cmd_events(nlhs, plhs, nrhs - 1, prhs + 1);
    else if (strcmp(cmd, "cycles") == 0)
        cmd_cycles(nlhs, plhs, nrhs - 1, prhs + 1);
    else if (strcmp(cmd, "version") == 0)
        plhs[0] = mxCreateString(OFM_MEX_VERSION_TEXT);
    else {
        ofm_error_set(&err, OFM_EUSAGE, "ofm_mex: unknown command '%s'", cmd);
        mxFree(cmd);
        throw_error(OFM_EUSAGE, &err);
    }
    mxFree(cmd);
}
