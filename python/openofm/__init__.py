"""openofm — the Oxford Foot Model (v1.0 as Vicon's plug-in, v1.1 as
published) through ctypes on libofm.so. No compiled extension.

    import openofm
    trial = openofm.read_c3d("dynamic.c3d")          # C3D contents
    cal = openofm.static("static.c3d", version="1.0", RHindFootFlat=True)
    angles = openofm.dynamic("dynamic.c3d", cal)       # {"RHFTBA": (n,3) array}
    angles = openofm.process("static.c3d", "dynamic.c3d", version="1.1")
    report = openofm.validate("Data_Validate")         # RMSE/NRMSE vs Vicon
    cyc = openofm.cycles(["walk01.ofm.c3d"])            # gait cycles, 0-100 %

Errors raise openofm.OFMError carrying the library's message. A foot the
library skips (a marker missing) is not an error: static(), dynamic() and
process() issue an openofm.OFMWarning (warnings.warn) with its message and
go on with the other foot. Invalid samples are NaN. The C library is the one
`pip install ./python` put in this package, or $OFM_LIBRARY, or build*/ of
the source tree (openofm/_lib.py).
"""
import ctypes
import math
import numbers
import os
import warnings

import numpy as np

from . import _lib
from ._lib import OFMError

__all__ = ["OFMError", "OFMWarning", "C3D", "Calibration", "read_c3d", "static", "dynamic",
           "process", "dynamic_to_files", "validate", "ValidateSubject", "rmse", "cycles", "events", "sessions"]

_TYPES = {-1: "char", 1: "byte", 2: "int16", 4: "float"}


def _path(p):
    """A path as the C library takes it: bytes without an embedded NUL (C
    would stop at it: 'dynamic.c3d\\0zzz' would open dynamic.c3d)."""
    b = os.fsencode(p)
    if b"\0" in b:
        raise ValueError("path %r contains a NUL character" % (p,))
    return b


def _text(v):
    """A name or value for the C library: UTF-8 without an embedded NUL."""
    b = v.encode("utf-8") if isinstance(v, str) else bytes(v)
    if b"\0" in b:
        raise ValueError("%r contains a NUL character" % (v,))
    return b


def _frame_number(name, v):
    """A 1-based C3D frame number (a whole number, |v| < 2**31): ctypes would
    wrap a larger one silently (2**64 becomes 0)."""
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise TypeError("%s must be a whole number (a frame number), not %r" % (name, v))
    v = int(v)
    if not -(2 ** 31) < v < 2 ** 31:
        raise ValueError("%s = %d is not a C3D frame number (|n| < 2**31)" % (name, v))
    return v


def _same_target(a, b):
    """Whether two output paths name one file (existing or not)."""
    a, b = os.fsdecode(a), os.fsdecode(b)
    try:
        if os.path.exists(a) and os.path.exists(b):
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def _s(b):
    return b.decode("utf-8", "replace") if b is not None else None


class OFMWarning(UserWarning):
    """The library processed a trial only in part (one foot skipped: a
    marker or the calibration of that foot missing); str() is its message,
    prefixed by the file."""


def _warn(path, message, stacklevel):
    """warnings.warn the library's one-line warning, if any."""
    if message:
        warnings.warn(OFMWarning("%s: %s" % (os.fsdecode(path), message)),
                      stacklevel=stacklevel + 1)


def _is_c3d(path):
    """A C3D header: byte 2 is the key 0x50 (as the CLI's --calib tells a
    C3D from a text calibration, whose first line is a '#' comment)."""
    try:
        with open(path, "rb") as f:
            head = f.read(2)
    except OSError:
        return False  # the library's read reports it
    return len(head) == 2 and head[1] == 0x50 and head[0] != ord("#")


class C3D(dict):
    """Contents of a C3D file; a dict with keys labels, descriptions,
    points (frames x points x 3, NaN invalid), residuals (frames x points),
    rate, first_frame, analog (frames*per_frame x channels), analog_labels,
    analog_rate, parameters ({"GROUP": {"NAME": value}}). Keys are also
    attributes (c.points)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name)

    def point(self, label):
        """frames x 3 array of one point channel by label."""
        return self["points"][:, self["labels"].index(label), :]


def _param_value(c, g, i):
    t = _lib.ofm_capi_c3d_param_type(c, g, i)
    nd = _lib.ofm_capi_c3d_param_ndim(c, g, i)
    dims = [_lib.ofm_capi_c3d_param_dim(c, g, i, k) for k in range(nd)]
    count = 1
    for d in dims:
        count *= d
    data = _lib.ofm_capi_c3d_param_data(c, g, i)
    if count == 0 or not data:
        return "" if t == -1 else np.zeros(0)
    if t == -1:
        raw = ctypes.string_at(data, count)
        if nd <= 1:
            return raw.decode("latin-1").rstrip(" \0")
        w = dims[0]
        strings = [raw[k:k + w].decode("latin-1").rstrip(" \0")
                   for k in range(0, count, w)]
        return strings
    ctype = {1: ctypes.c_int8, 2: ctypes.c_int16, 4: ctypes.c_float}[t]
    arr = np.ctypeslib.as_array(ctypes.cast(data, ctypes.POINTER(ctype)), shape=(count,)).copy()
    if nd == 0:
        return arr[0].item()
    # C3D dimensions are Fortran-ordered (first varies fastest)
    return arr.reshape(tuple(reversed(dims)))


def read_c3d(path):
    """Read a C3D file; see C3D for the keys."""
    err = _lib.Error()
    h = ctypes.c_void_p()
    _lib.check(_lib.ofm_c3d_read(_path(path), ctypes.byref(h), ctypes.byref(err)), err)
    try:
        return _c3d_from_handle(h)
    finally:
        _lib.ofm_c3d_free(h)


def _c3d_from_handle(h):
    nf = _lib.ofm_capi_c3d_nframes(h)
    npt = _lib.ofm_capi_c3d_npoints(h)
    pts = np.empty((nf, npt, 3), dtype=np.float64)
    res = np.empty((nf, npt), dtype=np.float64)
    if nf and npt:
        _lib.ofm_capi_c3d_points(h, pts.ctypes.data_as(_lib._DP))
        _lib.ofm_capi_c3d_residuals(h, res.ctypes.data_as(_lib._DP))
    na = _lib.ofm_capi_c3d_nanalog(h)
    per = _lib.ofm_capi_c3d_analog_per_frame(h)
    ap = _lib.ofm_capi_c3d_analog(h)
    if ap and na and per and nf:
        analog = np.ctypeslib.as_array(ap, shape=(nf * per, na)).copy()
    else:
        analog = np.zeros((0, na))
    params = {}
    for g in range(_lib.ofm_capi_c3d_ngroups(h)):
        gname = _s(_lib.ofm_capi_c3d_group_name(h, g))
        group = params.setdefault(gname, {})
        for i in range(_lib.ofm_capi_c3d_nparams(h, g)):
            group[_s(_lib.ofm_capi_c3d_param_name(h, g, i))] = _param_value(h, g, i)
    return C3D(
        labels=[_s(_lib.ofm_capi_c3d_point_label(h, i)) for i in range(npt)],
        descriptions=[_s(_lib.ofm_capi_c3d_point_desc(h, i)) or "" for i in range(npt)],
        points=pts, residuals=res,
        rate=_lib.ofm_capi_c3d_point_rate(h),
        first_frame=_lib.ofm_capi_c3d_first_frame(h),
        analog=analog,
        analog_labels=[_s(_lib.ofm_capi_c3d_analog_label(h, i)) for i in range(na)],
        analog_rate=_lib.ofm_capi_c3d_analog_rate(h),
        parameters=params)


class _Settings:
    """An ofm_settings owned by Python: settings file < keyword options."""

    def __init__(self, version=None, settings=None, options=None):
        self.h = _lib.ofm_capi_settings_new()
        if not self.h:
            raise OFMError("out of memory", 6)
        err = _lib.Error()
        if settings is not None:
            _lib.check(_lib.ofm_settings_load(_path(settings), self.h,
                                              ctypes.byref(err)), err)
        for name, value in (options or {}).items():
            if isinstance(value, bool):
                value = "1" if value else "0"
            _lib.check(_lib.ofm_settings_set(self.h, _text(name), _text(str(value)),
                                             ctypes.byref(err)), err)
        if version is not None:
            _lib.check(_lib.ofm_settings_set(self.h, b"version", _text(str(version)),
                                             ctypes.byref(err)), err)

    def __del__(self):
        if getattr(self, "h", None):
            _lib.ofm_capi_settings_free(self.h)
            self.h = None


class Calibration:
    """Result of openofm.static(): the static calibration (owned C object).

    Attributes: version ("1.0"/"1.1"), side_present {"L": bool, "R": bool},
    foot_length {"L": mm, "R": mm}, points (list of dicts name, side,
    segment, xyz), values ({name: value}), warning ("" or the library's
    line saying a foot was skipped). save(path) writes the text calibration
    file `ofm dynamic` reads; Calibration.load(path) reads one, or a C3D
    holding a calibration (Vicon's static_processed.c3d, the --c3d output
    of `ofm static`, any openofm output), as `ofm dynamic --calib` does.
    """

    def __init__(self, handle):
        self._h = handle

    def __del__(self):
        if getattr(self, "_h", None):
            _lib.ofm_calib_free(self._h)
            self._h = None

    @property
    def version(self):
        return "1.1" if _lib.ofm_capi_calib_version(self._h) == 11 else "1.0"

    @property
    def warning(self):
        return _s(_lib.ofm_capi_calib_warning(self._h)) or ""

    @property
    def side_present(self):
        return {"L": bool(_lib.ofm_capi_calib_side_present(self._h, 0)),
                "R": bool(_lib.ofm_capi_calib_side_present(self._h, 1))}

    @property
    def foot_length(self):
        return {"L": _lib.ofm_capi_calib_foot_length(self._h, 0),
                "R": _lib.ofm_capi_calib_foot_length(self._h, 1)}

    @property
    def points(self):
        out = []
        name, seg, side = ctypes.c_char_p(), ctypes.c_char_p(), ctypes.c_int()
        xyz = (ctypes.c_double * 3)()
        for i in range(_lib.ofm_capi_calib_npoints(self._h)):
            if _lib.ofm_capi_calib_point(self._h, i, ctypes.byref(name), ctypes.byref(side),
                                         ctypes.byref(seg), xyz) == 0:
                out.append({"name": _s(name.value), "side": "LR"[side.value],
                            "segment": _s(seg.value), "xyz": tuple(xyz)})
        return out

    @property
    def values(self):
        out = {}
        name, val = ctypes.c_char_p(), ctypes.c_double()
        for i in range(_lib.ofm_capi_calib_nvalues(self._h)):
            if _lib.ofm_capi_calib_value(self._h, i, ctypes.byref(name), ctypes.byref(val)) == 0:
                out[_s(name.value)] = val.value
        return out

    def save(self, path):
        err = _lib.Error()
        _lib.check(_lib.ofm_calib_write(self._h, _path(path), ctypes.byref(err)), err)

    @classmethod
    def load(cls, path):
        err = _lib.Error()
        h = ctypes.c_void_p()
        p = _path(path)
        if not _is_c3d(path):
            _lib.check(_lib.ofm_calib_read(p, ctypes.byref(h), ctypes.byref(err)), err)
            return cls(h)
        c = ctypes.c_void_p()
        _lib.check(_lib.ofm_c3d_read(p, ctypes.byref(c), ctypes.byref(err)), err)
        try:
            _lib.check(_lib.ofm_calib_from_c3d(c, p, ctypes.byref(h), ctypes.byref(err)), err)
        finally:
            _lib.ofm_c3d_free(c)
        return cls(h)

    def __repr__(self):
        return "<openofm.Calibration v%s sides=%s>" % (
            self.version, "".join(k for k, v in self.side_present.items() if v))


def static(path, version="1.0", settings=None, **options):
    """Calibrate on a static trial. options are PROCESSING names
    (RHindFootFlat=True, MarkerDiameter=14); they win over the settings.yml
    file `settings`, which wins over the file's C3D PROCESSING group. A foot
    whose markers are missing is skipped with an OFMWarning."""
    return _static(path, version, settings, options, 2)


def _static(path, version, settings, options, stacklevel):
    s = _Settings(version, settings, options)
    err = _lib.Error()
    h = ctypes.c_void_p()
    _lib.check(_lib.ofm_run_static(_path(path), s.h, ctypes.byref(h), ctypes.byref(err)), err)
    cal = Calibration(h)
    _warn(path, cal.warning, stacklevel + 1)
    return cal


def _outputs_dict(h):
    n = _lib.ofm_capi_outputs_nframes(h)
    out = {}
    for i in range(_lib.ofm_capi_outputs_nchannels(h)):
        name = _s(_lib.ofm_capi_outputs_name(h, i))
        p = _lib.ofm_capi_outputs_data(h, i)
        out[name] = (np.ctypeslib.as_array(p, shape=(n, 3)).copy()
                     if p and n else np.zeros((n, 3)))
    return out


def dynamic(path, calib, with_info=False, settings=None, **options):
    """Process a walking trial with a Calibration. Returns {channel: frames x
    3 array} keyed by Vicon's names ("RHFTBA", "LArchHeightIndex", modeled
    markers ...), NaN where invalid. with_info=True returns (dict, info)
    with info = {"first_frame", "rate", "version", "warning"}. A foot that
    cannot be processed (a marker missing, or not in the calibration) is
    skipped with an OFMWarning; its channels stay NaN. calib=None with
    PiG="only" runs Plug-in Gait alone from the subject values and static
    offsets the trial's PROCESSING holds, as `ofm dynamic TRIAL --pig
    only`. settings: a settings.yml under the options, as `ofm dynamic
    --settings` (its markers: map renames the trial's labels first)."""
    return _dynamic(path, calib, with_info, options, 2, settings)


def _pig_alone(options):
    """PiG="only": Plug-in Gait from the trial's own values, no calibration."""
    v = options.get("PiG")
    return isinstance(v, str) and v.strip().lower() == "only"


def _calib_handle(calib, options):
    """calib's handle; None (no calibration) only with PiG="only", as `ofm
    dynamic TRIAL --pig only` runs from the values the trial stores."""
    if calib is None and _pig_alone(options):
        return None
    if not isinstance(calib, Calibration):
        raise TypeError("calib must be an openofm.Calibration (or None with PiG=\"only\")")
    return calib._h


def _dynamic(path, calib, with_info, options, stacklevel, settings=None, version=None):
    ch = _calib_handle(calib, options)
    s = _Settings(version, settings, options)
    err = _lib.Error()
    h = ctypes.c_void_p()
    _lib.check(_lib.ofm_run_dynamic(_path(path), ch, s.h, ctypes.byref(h),
                                    ctypes.byref(err)), err)
    try:
        out = _outputs_dict(h)
        info = {"first_frame": _lib.ofm_capi_outputs_first_frame(h),
                "rate": _lib.ofm_capi_outputs_rate(h),
                "version": "1.1" if _lib.ofm_capi_outputs_version(h) == 11 else "1.0",
                "warning": _s(_lib.ofm_capi_outputs_warning(h)) or ""}
    finally:
        _lib.ofm_outputs_free(h)
    _warn(path, info["warning"], stacklevel + 1)
    return (out, info) if with_info else out


def dynamic_to_files(path, calib, c3d=None, csv=None, settings=None, **options):
    """Process a walking trial with a Calibration and write the outputs to
    c3d (the trial with the OFM channels and the calibration, as `ofm
    dynamic -o`) and/or csv (as `--csv`), block by block: memory does not
    grow with the outputs, for trials too long to hold them. Returns the
    warning ("" or the skipped-foot line, also issued as an OFMWarning).
    settings: a settings.yml under the options, as for dynamic()."""
    ch = _calib_handle(calib, options)
    if c3d is None and csv is None:
        raise ValueError("dynamic_to_files: give c3d, csv or both")
    s = _Settings(None, settings, options)
    err = _lib.Error()
    buf = ctypes.create_string_buffer(512)
    enc = lambda p: None if p is None else _path(p)
    if c3d is not None and csv is not None and _same_target(c3d, csv):
        raise ValueError("dynamic_to_files: c3d and csv are the same file (%r): the CSV "
                         "would replace the C3D" % (os.fsdecode(c3d),))
    rc = _lib.ofm_run_dynamic_files(_path(path), ch, s.h, enc(c3d), enc(csv),
                                    buf, len(buf), ctypes.byref(err))
    if rc is None:
        raise OFMError("the loaded libofm is too old for dynamic_to_files", 2)
    _lib.check(rc, err)
    warning = _s(buf.value) or ""
    _warn(path, warning, 2)
    return warning


def process(static_path, dynamic_path, version="1.0", settings=None, with_info=False,
            **options):
    """static() then dynamic() in one call (each may warn, see OFMWarning).
    PiG="on"|"off"|"only"|"auto" (docs/model-pig.md) holds for both, as
    `ofm process --pig`: with "off" the walking trial's own PiG values do
    not bring Plug-in Gait back. Kinetics= and ForcePlates=
    (docs/kinetics.md) are the walking trial's, as `ofm process
    --kinetics`, `--plates`. settings reads both trials, as `ofm process
    --settings` (its markers: map renames the walking trial's labels too;
    before, only the static's)."""
    cal = _static(static_path, version, settings, options, 2)
    pig = {k: v for k, v in options.items() if k in ("PiG", "Kinetics", "ForcePlates")}
    return _dynamic(dynamic_path, cal, with_info, pig, 2, settings,
                    cal.version if settings is not None else None)


def rmse(ours, ours_first, reference, ref_first):
    """Per-component comparison of two frames x 3 arrays aligned by their
    1-based first frame numbers: list of 3 dicts n, rmse, range, nrmse,
    max_abs (the library's ofm_diff_series; NaN frames ignored)."""
    ours_first = _frame_number("ours_first", ours_first)
    ref_first = _frame_number("ref_first", ref_first)
    a = np.ascontiguousarray(ours, dtype=np.float64).reshape(-1, 3)
    b = np.ascontiguousarray(reference, dtype=np.float64).reshape(-1, 3)
    res = []
    for k in range(3):
        d = _lib.Diff()
        _lib.ofm_diff_series(a.ctypes.data_as(_lib._DP), ours_first, a.shape[0],
                             b.ctypes.data_as(_lib._DP), ref_first, b.shape[0], k,
                             ctypes.byref(d))
        res.append({"n": d.n, "rmse": d.rmse, "range": d.range, "nrmse": d.nrmse,
                    "max_abs": d.max_abs})
    return res


class ValidateSubject(dict):
    """One subject's comparison in openofm.validate(): {channel: [component
    dicts n, rmse, range, nrmse, max_abs] or None}, with the library's
    verdicts beside the channels as attributes:

    judged      {channel: bool}: False for a Plug-in Gait row whose
                difference is the marker diameter's (or the static
                offsets'), shown but not held to thresholds;
    not_judged  {channel: reason} for those rows (the verdict's line);
    model       {channel: "OFM" or "PiG"};
    summary     the subject's entry of `ofm validate --json`: name,
                frames, channels_compared, frames_compared, mean_nrmse,
                pig_channels (pig_marker_diameter, pig_marker_diameter_from
                when PiG ran; pig_check, pig_max_abs, pig_note when the
                reference has PiG's channels), channels (name, model,
                computed, judged, components with axis, frames, rmse,
                nrmse, range, max_abs; None for NaN), worst (channel, axis,
                nrmse, rmse, or None);
    warning     "" or openofm's line (a foot skipped)."""

    judged = {}
    not_judged = {}
    model = {}
    summary = {}
    warning = ""


def _num(x):
    return x if math.isfinite(x) else None


def _pig_summary(p):
    """A PiG comparison's fields (ofm_capi_validate_pig) by --json's names."""
    ran, md, md_from = ctypes.c_int(), ctypes.c_double(), ctypes.c_char_p()
    nrows, check, worst, note = ctypes.c_size_t(), ctypes.c_char_p(), ctypes.c_double(), \
        ctypes.c_char_p()
    _lib.ofm_capi_validate_pig(p, ctypes.byref(ran), ctypes.byref(md), ctypes.byref(md_from),
                               ctypes.byref(nrows), ctypes.byref(check), ctypes.byref(worst),
                               ctypes.byref(note))
    out = {"pig_channels": nrows.value}
    if ran.value:
        out["pig_marker_diameter"] = _num(md.value)
        out["pig_marker_diameter_from"] = _s(md_from.value)
    if nrows.value:
        out["pig_check"] = _s(check.value)
        out["pig_max_abs"] = _num(worst.value)
        out["pig_note"] = _s(note.value)
    return out


def _row(out, ch, model, scalar, computed, judged, diff, reason):
    """One compared channel into out (its components, or None when openofm
    did not compute it; its verdicts); returns its --json row."""
    comps = [diff[k] for k in range(1 if scalar else 3)]
    out[ch] = ([{"n": c.n, "rmse": c.rmse, "range": c.range, "nrmse": c.nrmse,
                 "max_abs": c.max_abs} for c in comps] if computed else None)
    out.model[ch] = model
    out.judged[ch] = bool(judged)
    if not judged:
        out.not_judged[ch] = reason
    return {"name": ch, "model": model, "computed": bool(computed), "judged": bool(judged),
            "components": [{"axis": None if scalar else "xyz"[k], "frames": c.n,
                            "rmse": _num(c.rmse), "nrmse": _num(c.nrmse),
                            "range": _num(c.range), "max_abs": _num(c.max_abs)}
                           for k, c in enumerate(comps)]}


def _validate_trial(path, name, s):
    """ofm_validate_trial_check() on one archive trial: a ValidateSubject,
    {"error": message}, or None when the file is not a processed trial."""
    err = _lib.Error()
    h = _lib.ofm_capi_validate_trial(_path(path), s.h, ctypes.byref(err))
    if not h:
        return {"error": err.msg.decode("utf-8", "replace")}
    try:
        ignored, nf, nch = ctypes.c_int(), ctypes.c_size_t(), ctypes.c_size_t()
        plugin, why = ctypes.c_char_p(), ctypes.c_char_p()
        _lib.ofm_capi_validate_trial_info(h, ctypes.byref(ignored), ctypes.byref(nf),
                                          ctypes.byref(plugin), ctypes.byref(why),
                                          ctypes.byref(nch))
        if ignored.value:
            return None
        out = ValidateSubject()
        out.judged, out.not_judged, out.model = {}, {}, {}
        p = _lib.ofm_capi_validate_trial_pig(h)
        summary = {"name": name, "frames": nf.value, "plugin": _s(plugin.value),
                   "plugin_why": _s(why.value)}
        summary.update(_pig_summary(p))
        rows = []
        cname, scalar, computed, judged = ctypes.c_char_p(), ctypes.c_int(), ctypes.c_int(), \
            ctypes.c_int()
        diff = ctypes.POINTER(_lib.Diff)()
        for i in range(nch.value):
            if _lib.ofm_capi_validate_trial_channel(h, i, ctypes.byref(cname),
                                                    ctypes.byref(scalar),
                                                    ctypes.byref(computed),
                                                    ctypes.byref(diff)) != 0:
                break
            rows.append(_row(out, _s(cname.value), "OFM", scalar.value, computed.value, 1,
                             diff, ""))
        for i in range(summary["pig_channels"]):
            if _lib.ofm_capi_validate_pig_row(p, i, ctypes.byref(cname), ctypes.byref(scalar),
                                              ctypes.byref(computed), ctypes.byref(judged),
                                              ctypes.byref(diff)) != 0:
                break
            rows.append(_row(out, _s(cname.value), "PiG", scalar.value, computed.value,
                             judged.value, diff, summary.get("pig_note", "")))
        summary["channels"] = rows
        out.summary = summary
        return out
    finally:
        _lib.ofm_capi_validate_trial_free(h)


def _validate_archive(path, s):
    """Each processed trial of an archive (a C3D file, or a folder of them),
    as `ofm validate` checks them."""
    err = _lib.Error()
    lst = ctypes.POINTER(_lib.ValidateEntry)()
    n = ctypes.c_size_t()
    _lib.check(_lib.ofm_validate_list(_path(path), 1, None, ctypes.byref(lst),
                                      ctypes.byref(n), ctypes.byref(err)), err)
    try:
        entries = [(os.fsdecode(lst[i].name), os.fsdecode(lst[i].path)) for i in range(n.value)]
    finally:
        _lib.ofm_validate_list_free(lst)
    report = {}
    for name, p in entries:
        r = _validate_trial(p, name, s)
        if r is not None:
            report[name] = r
    if not report:
        raise OFMError("%s: no processed walking trial (a C3D with OFM or Plug-in Gait output "
                       "channels and the values they ran with in PROCESSING)"
                       % os.fsdecode(path), 5)
    return report


def _validate_subject(d, name, s):
    """ofm_validate_subject() on folder d into a ValidateSubject."""
    err = _lib.Error()
    h = _lib.ofm_capi_validate_subject(_path(d), s.h, ctypes.byref(err))
    if not h:
        return {"error": err.msg.decode("utf-8", "replace")}
    try:
        out = ValidateSubject()
        out.judged, out.not_judged, out.model = {}, {}, {}
        pig = _pig_summary(_lib.ofm_capi_validate_subject_pig(h))
        nf, nc, fc = ctypes.c_size_t(), ctypes.c_size_t(), ctypes.c_size_t()
        mean, wrow, wcomp = ctypes.c_double(), ctypes.c_long(), ctypes.c_int()
        _lib.ofm_capi_validate_summary(h, ctypes.byref(nf), ctypes.byref(nc), ctypes.byref(fc),
                                       ctypes.byref(mean), ctypes.byref(wrow),
                                       ctypes.byref(wcomp))
        summary = {"name": name, "frames": nf.value, "channels_compared": nc.value,
                   "frames_compared": fc.value, "mean_nrmse": _num(mean.value),
                   "pig_channels": pig.pop("pig_channels")}
        summary.update(pig)
        rows = []
        cname, scalar, ispig = ctypes.c_char_p(), ctypes.c_int(), ctypes.c_int()
        computed, judged = ctypes.c_int(), ctypes.c_int()
        diff = ctypes.POINTER(_lib.Diff)()
        for i in range(_lib.ofm_capi_validate_nrows(h)):
            if _lib.ofm_capi_validate_row(h, i, ctypes.byref(cname), ctypes.byref(scalar),
                                          ctypes.byref(ispig), ctypes.byref(computed),
                                          ctypes.byref(judged), ctypes.byref(diff)) != 0:
                break
            rows.append(_row(out, _s(cname.value), "PiG" if ispig.value else "OFM",
                             scalar.value, computed.value, judged.value, diff,
                             summary.get("pig_note", "")))
        summary["channels"] = rows
        w = rows[wrow.value] if 0 <= wrow.value < len(rows) else None
        summary["worst"] = None if w is None else {
            "channel": w["name"], "axis": w["components"][wcomp.value]["axis"],
            "nrmse": w["components"][wcomp.value]["nrmse"],
            "rmse": w["components"][wcomp.value]["rmse"]}
        out.summary = summary
        out.warning = _s(_lib.ofm_capi_validate_warning(h)) or ""
        return out
    finally:
        _lib.ofm_capi_validate_free(h)


def validate(directory, settings=None, **options):
    """Compare v1.0 with Vicon over a Data_Validate-style folder (one folder
    per subject with static.c3d, dynamic.c3d, dynamic_processed.c3d; or the
    folder itself), as `ofm validate` does (the library's
    ofm_validate_subject: the same numbers as its --json). Returns
    {subject: {channel: [3 x {"rmse", "nrmse", "range", "n", "max_abs"}]}}
    (one entry for the scalars ArchHeightIndex and AbsAnkleAngle; None for
    a channel Vicon has that openofm did not compute); a subject that fails
    maps to {"error": message}. Each subject's dict is a ValidateSubject:
    its attributes judged, not_judged (the reason), model, summary (the
    subject's `ofm validate --json` entry) and warning carry the library's
    verdicts. When the reference carries Plug-in Gait's angles (L/R
    PelvisAngles, HipAngles, KneeAngles, AnkleAngles, FootProgressAngles,
    AbsAnkleAngle) they follow the OFM's, in the same shape; PiG runs as
    process() runs it (PiG="auto"; PiG="off" leaves them out;
    PiGMarkerDiameter=14 gives Vicon's usual diameter where the file
    records another, docs/model-pig.md); where the reference's bones show
    another diameter, those rows are not judged. version="1.1" and
    PiG="only" raise OFMError (code 2): Vicon's plug-in is v1.0 and the OFM
    is what is validated, as `ofm validate` refuses them; so do unknown
    options and an unreadable settings file; a missing or unreadable
    directory raises OFMError (code 3). As `ofm validate`, nothing passes
    vacuously: a folder holding some of the three trials but not all, a
    dangling link, and a reference with no OFM channel or frame in common
    map to {"error": message}. A foot openofm skips is an OFMWarning.

    An archive (a C3D file Vicon processed, or a folder of them, without
    static trials) is checked trial by trial as `ofm validate` does
    (ofm_validate_trial_check: the OFM's outputs from the calibration each
    trial's PROCESSING holds, PiG's from its stored values): {trial:
    ValidateSubject} in the same shape, summary holding the trial's
    frames, plugin, plugin_why, pig_* and channels; files with no output
    channel are left out, and none left raises OFMError (code 5)."""
    version = options.pop("version", "1.0")
    if str(version) != "1.0":
        raise OFMError("Vicon's plug-in is v1.0: version=%r cannot be validated against it"
                       % (version,), 2)
    if _lib.ofm_validate_check_settings(None, None) is None:
        raise OFMError("the loaded libofm is too old for validate (rebuild it)", 2)
    s = _Settings(None, settings, options)
    err = _lib.Error()
    _lib.check(_lib.ofm_validate_check_settings(s.h, ctypes.byref(err)), err)
    # an archive: a folder of C3D files without subjects, or one C3D file
    # (another file is refused below, as before, where the CLI fails
    # reading it)
    if _lib.ofm_validate_is_archive(_path(directory)) == 1 and (
            os.path.isdir(directory) or os.fsdecode(directory).lower().endswith(".c3d")):
        return _validate_archive(directory, s)
    if not os.path.isdir(directory):
        why = "not a folder" if os.path.exists(directory) else "No such file or directory"
        raise OFMError("%s: %s" % (os.fsdecode(directory), why), 3)

    # the subjects as `ofm validate` finds them (ofm_validate_list): a
    # folder holding any of the three trials is a subject and must hold all
    # three; a dangling link fails; nothing is skipped silently (a folder
    # with none of them is not a subject)
    lst = ctypes.POINTER(_lib.ValidateEntry)()
    n = ctypes.c_size_t()
    _lib.check(_lib.ofm_validate_list(_path(directory), 0, None, ctypes.byref(lst),
                                      ctypes.byref(n), ctypes.byref(err)), err)
    try:
        entries = [(os.fsdecode(lst[i].name), os.fsdecode(lst[i].path), lst[i].rc,
                    _s(lst[i].error), lst[i].ignored) for i in range(n.value)]
    finally:
        _lib.ofm_validate_list_free(lst)
    report = {}
    for name, d, erc, error, ignored in entries:
        if ignored:
            continue
        if erc:
            report[name] = {"error": error}
            continue
        report[name] = _validate_subject(d, name, s)
        if isinstance(report[name], ValidateSubject):
            _warn(os.path.join(d, "dynamic.c3d"), report[name].warning, 2)
    return report


_NCH = 21         # OFM_CYCLE_NCHANNELS (9 OFM, 5 PiG angles, 6 kinetics, NormalisedGRF)
_NDISC = 8        # OFM_DISC_N
_SIDES = ("Left", "Right")


_EVENT_CONTEXTS = {0: "General", 1: "Left", 2: "Right"}
_EVENT_SOURCES = {0: "file", 1: "kinematic", 2: "force"}
_EVENT_METHODS = {"auto": 0, "kinematic": 1, "force": 2, "zeni": 3}


def events(path, detect=False, method="auto", replace=False, settings=None):
    """Gait events of a C3D file (docs/gait.md), sorted by time: a list of
    dicts context ("Left"/"Right"/"General"), label ("Foot Strike",
    "Foot Off" or the file's own), time (s from the capture start), frame
    (the file's frame number, round(time * rate) + 1), icon_id, source
    ("file", "kinematic", "force").

    detect=False: the events the file has (EVENT group, else header events).
    detect=True: those, plus detected foot strikes and foot offs for each
    side that has none (all sides with replace=True), as `ofm events`;
    method "auto", "kinematic", "force" or "zeni". settings: a settings.yml
    whose `markers:` map renames the trial's labels first, as `ofm events
    --settings FILE` (a lab's own marker names).
    """
    if method not in _EVENT_METHODS:
        raise ValueError("method must be auto, kinematic, force or zeni, not %r" % (method,))
    err = _lib.Error()
    args = (1 if detect else 0, _EVENT_METHODS[method], 1 if replace else 0, ctypes.byref(err))
    if settings is not None:
        s = _Settings(None, settings, None)
        h = _lib.ofm_capi_events_file_settings(_path(path), s.h, *args)
    else:
        h = _lib.ofm_capi_events_file(_path(path), *args)
    if not h:
        raise OFMError(err.msg.decode("utf-8", "replace")
                       or "the loaded libofm has no gait events (rebuild it)", err.code or 3)
    try:
        out = []
        ctx, icon, src = ctypes.c_int(), ctypes.c_int(), ctypes.c_int()
        label, t, fr = ctypes.c_char_p(), ctypes.c_double(), ctypes.c_long()
        for i in range(_lib.ofm_capi_events_count(h)):
            if _lib.ofm_capi_events_get(h, i, ctypes.byref(ctx), ctypes.byref(label),
                                        ctypes.byref(t), ctypes.byref(fr), ctypes.byref(icon),
                                        ctypes.byref(src)) != 0:
                break
            out.append({"context": _EVENT_CONTEXTS.get(ctx.value, "General"),
                        "label": _s(label.value), "time": t.value, "frame": fr.value,
                        "icon_id": icon.value, "source": _EVENT_SOURCES.get(src.value, "file")})
        return out
    finally:
        _lib.ofm_capi_events_free(h)


_TRIAL_STATES = {0: "todo", 1: "ok", 2: "skip", 3: "fail"}


def sessions(root, static_pattern="*static*", out=None, update=False, static_optional=False):
    """The sessions and walking trials under the folder root, as `ofm batch
    -n` finds them (include/ofm/sessions.h; nothing is read or written): a
    folder holding one static trial (the one .c3d matching static_pattern,
    case-insensitive) is a session, its other .c3d files its walking
    trials; *.ofm.c3d and *_processed* files are never inputs; a folder with
    several statics is a failed session. Returns {"sessions": [...],
    "other": [...]}: each session a dict folder, relative, static (None
    when it failed), error (None or why), trials (dicts path, output,
    state "todo"/"skip"/"fail", reason); "other" the files and folders in
    no session (skipped or failed, each with its reason). out: the outputs
    under that folder mirroring the tree (as --out); update=True: trials
    whose output is newer than the trial and its static are "skip" (as -u);
    static_optional=True: a folder of walking trials without a static is a
    session too, its static "" (as `ofm batch --pig only -n`: Plug-in Gait
    from each trial's own values). A root that cannot be searched raises
    OFMError (code 3)."""
    err = _lib.Error()
    args = (_path(root), _path(static_pattern) if static_pattern else None,
            _path(out) if out else None, 1 if update else 0)
    if static_optional:
        h = _lib.ofm_capi_sessions_scan_opts(*args, 1, ctypes.byref(err))
    else:
        h = _lib.ofm_capi_sessions_scan(*args, ctypes.byref(err))
    if not h:
        raise OFMError(err.msg.decode("utf-8", "replace")
                       or "the loaded libofm has no session discovery (rebuild it)",
                       err.code or 3)
    try:
        found = []
        d, rel, st, e = ctypes.c_char_p(), ctypes.c_char_p(), ctypes.c_char_p(), ctypes.c_char_p()
        for k in range(_lib.ofm_capi_sessions_count(h)):
            if _lib.ofm_capi_sessions_get(h, k, ctypes.byref(d), ctypes.byref(rel),
                                          ctypes.byref(st), ctypes.byref(e)) != 0:
                break
            # a failed session's static is None; a session without one
            # (static_optional) has "" and no error
            found.append({"folder": os.fsdecode(d.value), "relative": os.fsdecode(rel.value),
                          "static": (os.fsdecode(st.value) if st.value
                                     else ("" if not e.value else None)),
                          "error": _s(e.value) if e.value else None, "trials": []})
        other = []
        p, o, why = ctypes.c_char_p(), ctypes.c_char_p(), ctypes.c_char_p()
        sess, state = ctypes.c_long(), ctypes.c_int()
        for i in range(_lib.ofm_capi_sessions_trial_count(h)):
            if _lib.ofm_capi_sessions_trial(h, i, ctypes.byref(p), ctypes.byref(o),
                                            ctypes.byref(sess), ctypes.byref(state),
                                            ctypes.byref(why)) != 0:
                break
            t = {"path": os.fsdecode(p.value), "output": os.fsdecode(o.value) if o.value else None,
                 "state": _TRIAL_STATES.get(state.value, "fail"),
                 "reason": _s(why.value) if why.value else None}
            if 0 <= sess.value < len(found):
                found[sess.value]["trials"].append(t)
            else:
                other.append(t)
        return {"sessions": found, "other": other}
    finally:
        _lib.ofm_capi_sessions_free(h)


def cycles(paths, points=101):
    """Gait cycles of processed trials (foot strike to the next foot strike
    of the same side, from each file's events), every OFM angle and
    ArchHeightIndex time-normalised to `points` points (0-100 %) by linear
    interpolation in time; a point next to an invalid frame is NaN (nothing
    is interpolated across a gap). Returns a dict (docs/python.md):

      points, percent (array), version ("1.0"/"1.1"; None when every trial
      is Plug-in Gait alone), trials (names),
      channels (names without side prefix, e.g. "HFTBA"),
      cycles: list of dicts trial, side ("Left"/"Right"), cycle (1, 2, ...),
        foot_strike, next_foot_strike, foot_off (file frame numbers; None),
        foot_off_pct, stride_time, cadence, stance_pct,
        curves {channel: (points, 3) array}, discrete {channel: {measure:
        (3,) array}} (measures at_foot_strike, at_foot_off, stance_min, ...)
      mean, sd: {side: {channel: (points, 3) array}} over the cycles kept,
      n: {side: {channel: cycles in the mean}},
      excluded: list of dicts trial, side, cycle, channel, reason.
    """
    if isinstance(paths, (str, bytes, os.PathLike)):
        paths = [paths]
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= 10001:
        raise ValueError("points must be a whole number from 2 to 10001, not %r" % (points,))
    err = _lib.Error()
    h = _lib.ofm_cycles_new(points, ctypes.byref(err))
    if not h:
        raise OFMError(err.msg.decode("utf-8", "replace")
                       or "the loaded libofm has no gait cycles (rebuild it)", err.code or 3)
    try:
        # named as `ofm cycles` names them (relative to the folder holding
        # them all); one file given twice is refused
        enc = [_path(p) for p in paths]
        arr = (ctypes.c_char_p * max(len(enc), 1))(*enc)
        rc = _lib.ofm_cycles_add_files(h, arr, len(enc), None, 0, ctypes.byref(err))
        if rc is None:  # an older libofm: one file at a time, base names
            for p in enc:
                _lib.check(_lib.ofm_capi_cycles_add_file(h, p, ctypes.byref(err)), err)
        else:
            _lib.check(rc, err)
        _lib.check(_lib.ofm_cycles_compute_means(h, ctypes.byref(err)), err)
        return _cycles_dict(h)
    finally:
        _lib.ofm_cycles_free(h)


def _cycles_dict(h):
    np_ = _lib.ofm_capi_cycles_npoints(h)
    chans = [(k, _s(_lib.ofm_cycle_channel_name(k))) for k in range(_NCH)
             if _lib.ofm_cycles_has_channel(h, k)]
    measures = [_s(_lib.ofm_discrete_name(d)) for d in range(_NDISC)]
    trials = [_s(_lib.ofm_capi_cycles_trial_name(h, t))
              for t in range(_lib.ofm_capi_cycles_ntrials(h))]

    def curve_dict(ptr):
        a = np.ctypeslib.as_array(ptr, shape=(_NCH, 3, np_))
        return {name: a[k].T.copy() for k, name in chans}

    out_cycles = []
    for i in range(_lib.ofm_capi_cycles_ncycles(h)):
        t, side, num = ctypes.c_size_t(), ctypes.c_int(), ctypes.c_int()
        fr = (ctypes.c_long * 3)()
        st = (ctypes.c_double * 4)()
        _lib.ofm_capi_cycles_info(h, i, ctypes.byref(t), ctypes.byref(side), ctypes.byref(num),
                                  fr, st)
        disc = np.ctypeslib.as_array(_lib.ofm_capi_cycles_discrete(h, i),
                                     shape=(_NCH, 3, _NDISC))
        out_cycles.append({
            "trial": trials[t.value], "side": _SIDES[side.value], "cycle": num.value,
            "foot_strike": fr[0], "next_foot_strike": fr[1],
            "foot_off": fr[2] if fr[2] >= 0 else None,
            "stride_time": st[0], "cadence": st[1], "stance_pct": st[2],
            "foot_off_pct": st[3],
            "curves": curve_dict(_lib.ofm_capi_cycles_curve(h, i)),
            "discrete": {name: {m: disc[k, :, d].copy() for d, m in enumerate(measures)}
                         for k, name in chans},
        })
    mean, sd, n = {}, {}, {}
    for side in (0, 1):
        mean[_SIDES[side]] = curve_dict(_lib.ofm_capi_cycles_mean(h, side))
        sd[_SIDES[side]] = curve_dict(_lib.ofm_capi_cycles_sd(h, side))
        n[_SIDES[side]] = {name: _lib.ofm_capi_cycles_nmean(h, side, k) for k, name in chans}
    excluded = []
    for i in range(_lib.ofm_capi_cycles_nexcluded(h)):
        cy, ch, why = ctypes.c_size_t(), ctypes.c_size_t(), ctypes.c_char_p()
        _lib.ofm_capi_cycles_excluded(h, i, ctypes.byref(cy), ctypes.byref(ch), ctypes.byref(why))
        c = out_cycles[cy.value]
        excluded.append({"trial": c["trial"], "side": c["side"], "cycle": c["cycle"],
                         "channel": _s(_lib.ofm_cycle_channel_name(ch.value)),
                         "reason": _s(why.value)})
    ver = _lib.ofm_capi_cycles_version(h)
    return {"points": np_, "percent": np.linspace(0.0, 100.0, np_),
            "version": "1.1" if ver == 11 else "1.0" if ver == 10 else None, "trials": trials,
            "channels": [name for _, name in chans], "cycles": out_cycles,
            "mean": mean, "sd": sd, "n": n, "excluded": excluded}
