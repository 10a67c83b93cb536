"""Locating the openofm C library and declaring the C functions used (ctypes).

The library (libofm.so; ofm.dll on Windows, libofm.dylib on macOS) is
loaded from, in order:
  1. $OFM_LIBRARY when set: that file and nothing else (a missing or
     unloadable file is an ImportError naming it, never a fallback);
  2. this package's folder, where `pip install ./python` puts it;
  3. build*/ of the source tree this package sits in (a development
     checkout: `cmake --build build`);
  4. the system loader's search path.
Only the flat accessors of include/ofm/capi.h and a few model.h/c3d.h calls
are used, so no C struct layout is mirrored here except ofm_error (int +
char[1024]).
"""
import ctypes
import glob
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))


class OFMError(Exception):
    """An openofm library call failed; .code is the OFM_E* number."""

    def __init__(self, message, code=0):
        super().__init__(message)
        self.code = code


class Error(ctypes.Structure):
    _fields_ = [("code", ctypes.c_int), ("msg", ctypes.c_char * 1024)]


def library_names(platform=sys.platform):
    """File names of the library on a platform, in the order tried."""
    if platform == "win32":
        # ofm.dll as the Windows zip ships it; libofm.dll is MinGW's default name
        return ("ofm.dll", "libofm.dll")
    if platform == "darwin":
        return ("libofm.dylib", "libofm.0.dylib")
    return ("libofm.so", "libofm.so.0")


_NAMES = library_names()


def _candidates(names=_NAMES):
    """Paths tried after $OFM_LIBRARY: this package's folder, build*/ of
    the source tree, then bare names for the system loader."""
    for name in names:
        yield os.path.join(_HERE, name)
    repo = os.path.dirname(os.path.dirname(_HERE))
    for d in ["build"] + sorted(os.path.basename(p) for p in glob.glob(os.path.join(repo, "build*"))):
        for name in names:
            yield os.path.join(repo, d, name)
    for name in names:
        yield name


def _load():
    env = os.environ.get("OFM_LIBRARY")
    if env:
        if not os.path.isfile(env):
            raise ImportError("OFM_LIBRARY=%s: no such file (unset OFM_LIBRARY to use the "
                              "library installed with the package)" % env, path=env)
        try:
            return ctypes.CDLL(os.path.abspath(env))
        except OSError as e:
            raise ImportError("OFM_LIBRARY=%s: cannot load it (%s)" % (env, e), path=env)
    tried = []
    for path in _candidates():
        if os.path.sep in path and not os.path.exists(path):
            tried.append(path)
            continue
        try:
            return ctypes.CDLL(path)
        except OSError as e:
            tried.append("%s (%s)" % (path, e))
    raise ImportError("the openofm library (%s) was not found: install the package with "
                      "`pip install ./python` from the repository root, build it "
                      "(cmake --build build) or set OFM_LIBRARY. Tried: %s"
                      % (_NAMES[0], ", ".join(tried)))


lib = _load()
library_path = lib._name   # the file loaded, for messages and tests

_P = ctypes.c_void_p
_S = ctypes.c_size_t
_D = ctypes.c_double
_I = ctypes.c_int
_L = ctypes.c_long
_C = ctypes.c_char_p
_E = ctypes.POINTER(Error)
_DP = ctypes.POINTER(ctypes.c_double)


def _decl(name, restype, *argtypes):
    f = getattr(lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)
    globals()[name] = f


_decl("ofm_c3d_read", _I, _C, ctypes.POINTER(_P), _E)
_decl("ofm_c3d_free", None, _P)
_decl("ofm_settings_set", _I, _P, _C, _C, _E)
_decl("ofm_settings_load", _I, _C, _P, _E)
_decl("ofm_calib_free", None, _P)
_decl("ofm_calib_write", _I, _P, _C, _E)
_decl("ofm_calib_read", _I, _C, ctypes.POINTER(_P), _E)
_decl("ofm_calib_from_c3d", _I, _P, _C, ctypes.POINTER(_P), _E)
_decl("ofm_outputs_free", None, _P)
_decl("ofm_diff_series", None, _DP, _L, _S, _DP, _L, _S, _I, _P)

_decl("ofm_run_static", _I, _C, _P, ctypes.POINTER(_P), _E)
_decl("ofm_run_dynamic", _I, _C, _P, _P, ctypes.POINTER(_P), _E)
_decl("ofm_capi_settings_new", _P)
_decl("ofm_capi_settings_free", None, _P)

for _n, _r in [("nframes", _S), ("npoints", _S), ("first_frame", _L),
               ("point_rate", _D), ("nanalog", _S), ("analog_per_frame", _S),
               ("analog_rate", _D), ("ngroups", _S)]:
    _decl("ofm_capi_c3d_" + _n, _r, _P)
_decl("ofm_capi_c3d_point_label", _C, _P, _S)
_decl("ofm_capi_c3d_point_desc", _C, _P, _S)
_decl("ofm_capi_c3d_points", None, _P, _DP)
_decl("ofm_capi_c3d_residuals", None, _P, _DP)
_decl("ofm_capi_c3d_analog_label", _C, _P, _S)
_decl("ofm_capi_c3d_analog", _DP, _P)
_decl("ofm_capi_c3d_group_name", _C, _P, _S)
_decl("ofm_capi_c3d_nparams", _S, _P, _S)
_decl("ofm_capi_c3d_param_name", _C, _P, _S, _S)
_decl("ofm_capi_c3d_param_type", _I, _P, _S, _S)
_decl("ofm_capi_c3d_param_ndim", _I, _P, _S, _S)
_decl("ofm_capi_c3d_param_dim", _I, _P, _S, _S, _I)
_decl("ofm_capi_c3d_param_data", _P, _P, _S, _S)

_decl("ofm_capi_calib_version", _I, _P)
_decl("ofm_capi_calib_side_present", _I, _P, _I)
_decl("ofm_capi_calib_foot_length", _D, _P, _I)
_decl("ofm_capi_calib_npoints", _S, _P)
_decl("ofm_capi_calib_point", _I, _P, _S, ctypes.POINTER(_C), ctypes.POINTER(_I),
      ctypes.POINTER(_C), _DP)
_decl("ofm_capi_calib_nvalues", _S, _P)
_decl("ofm_capi_calib_value", _I, _P, _S, ctypes.POINTER(_C), _DP)

for _n, _r in [("nframes", _S), ("first_frame", _L), ("rate", _D),
               ("version", _I), ("nchannels", _S)]:
    _decl("ofm_capi_outputs_" + _n, _r, _P)
_decl("ofm_capi_outputs_name", _C, _P, _S)
_decl("ofm_capi_outputs_kind", _I, _P, _S)
_decl("ofm_capi_outputs_data", _DP, _P, _S)


def _decl_optional(name, restype, *argtypes):
    """As _decl, for an accessor newer than some built libraries: when the
    loaded library lacks it, calls return None (no warning to show)."""
    try:
        _decl(name, restype, *argtypes)
    except AttributeError:
        globals()[name] = lambda *args: None


class ValidateEntry(ctypes.Structure):
    """ofm_validate_entry (include/ofm/validate.h)."""
    _fields_ = [("name", ctypes.c_char * 256), ("path", ctypes.c_char * 4096),
                ("rc", ctypes.c_int), ("error", ctypes.c_char * 4400),
                ("ignored", ctypes.c_int)]


_decl_optional("ofm_validate_list", _I, _C, _I, _C,
               ctypes.POINTER(ctypes.POINTER(ValidateEntry)), ctypes.POINTER(_S), _E)
_decl_optional("ofm_validate_list_free", None, ctypes.POINTER(ValidateEntry))
_decl_optional("ofm_run_dynamic_files", _I, _C, _P, _P, _C, _C, ctypes.c_char_p, _S, _E)
_decl_optional("ofm_capi_calib_warning", _C, _P)
_decl_optional("ofm_capi_events_file", _P, _C, _I, _I, _I, _E)
_decl_optional("ofm_capi_events_file_settings", _P, _C, _P, _I, _I, _I, _E)
_decl_optional("ofm_capi_events_count", _S, _P)
_decl_optional("ofm_capi_events_get", _I, _P, _S, ctypes.POINTER(_I), ctypes.POINTER(_C),
               _DP, ctypes.POINTER(_L), ctypes.POINTER(_I), ctypes.POINTER(_I))
_decl_optional("ofm_capi_events_free", None, _P)
_decl_optional("ofm_capi_outputs_warning", _C, _P)
_decl_optional("ofm_capi_sessions_scan", _P, _C, _C, _C, _I, _E)
_decl_optional("ofm_capi_sessions_scan_opts", _P, _C, _C, _C, _I, _I, _E)
_decl_optional("ofm_capi_sessions_count", _S, _P)
_decl_optional("ofm_capi_sessions_trial_count", _S, _P)
_decl_optional("ofm_capi_sessions_get", _I, _P, _S, ctypes.POINTER(_C), ctypes.POINTER(_C),
               ctypes.POINTER(_C), ctypes.POINTER(_C))
_decl_optional("ofm_capi_sessions_trial", _I, _P, _S, ctypes.POINTER(_C), ctypes.POINTER(_C),
               ctypes.POINTER(_L), ctypes.POINTER(_I), ctypes.POINTER(_C))
_decl_optional("ofm_capi_sessions_free", None, _P)


def check(rc, err):
    """Raise OFMError with the library's message when rc != 0, its code one
    of the documented 2..6 (the error record's when rc is not one)."""
    if rc != 0:
        code = rc if 2 <= rc <= 6 else (err.code if 2 <= err.code <= 6 else rc)
        raise OFMError(err.msg.decode("utf-8", "replace"), code)


class Diff(ctypes.Structure):
    """Mirror of ofm_diff (include/ofm/compare.h)."""
    _fields_ = [("n", ctypes.c_size_t), ("rmse", ctypes.c_double),
                ("range", ctypes.c_double), ("nrmse", ctypes.c_double),
                ("max_abs", ctypes.c_double)]


# one subject validated (include/ofm/validate.h, flat accessors)
_decl_optional("ofm_capi_validate_subject", _P, _C, _P, _E)
_decl_optional("ofm_capi_validate_nrows", _S, _P)
_decl_optional("ofm_capi_validate_row", _I, _P, _S, ctypes.POINTER(_C), ctypes.POINTER(_I),
               ctypes.POINTER(_I), ctypes.POINTER(_I), ctypes.POINTER(_I),
               ctypes.POINTER(ctypes.POINTER(Diff)))
_decl_optional("ofm_capi_validate_summary", _I, _P, ctypes.POINTER(_S), ctypes.POINTER(_S),
               ctypes.POINTER(_S), _DP, ctypes.POINTER(_L), ctypes.POINTER(_I))
_decl_optional("ofm_capi_validate_subject_pig", _P, _P)
_decl_optional("ofm_capi_validate_pig", _I, _P, ctypes.POINTER(_I), _DP, ctypes.POINTER(_C),
               ctypes.POINTER(_S), ctypes.POINTER(_C), _DP, ctypes.POINTER(_C))
_decl_optional("ofm_capi_validate_pig_row", _I, _P, _S, ctypes.POINTER(_C), ctypes.POINTER(_I),
               ctypes.POINTER(_I), ctypes.POINTER(_I), ctypes.POINTER(ctypes.POINTER(Diff)))
_decl_optional("ofm_validate_is_archive", _I, _C)
_decl_optional("ofm_capi_validate_trial", _P, _C, _P, _E)
_decl_optional("ofm_capi_validate_trial_info", _I, _P, ctypes.POINTER(_I), ctypes.POINTER(_S),
               ctypes.POINTER(_C), ctypes.POINTER(_C), ctypes.POINTER(_S))
_decl_optional("ofm_capi_validate_trial_channel", _I, _P, _S, ctypes.POINTER(_C),
               ctypes.POINTER(_I), ctypes.POINTER(_I), ctypes.POINTER(ctypes.POINTER(Diff)))
_decl_optional("ofm_capi_validate_trial_pig", _P, _P)
_decl_optional("ofm_capi_validate_trial_free", None, _P)
_decl_optional("ofm_capi_validate_warning", _C, _P)
_decl_optional("ofm_capi_validate_free", None, _P)
_decl_optional("ofm_validate_check_settings", _I, _P, _E)


# gait cycles (include/ofm/cycles.h)
_decl_optional("ofm_cycles_new", _P, _S, _E)
_decl_optional("ofm_cycles_free", None, _P)
_decl_optional("ofm_cycles_compute_means", _I, _P, _E)
_decl_optional("ofm_cycle_channel_name", _C, _S)
_decl_optional("ofm_cycles_has_channel", _I, _P, _S)
_decl_optional("ofm_discrete_name", _C, _I)
_decl_optional("ofm_capi_cycles_add_file", _I, _P, _C, _E)
_decl_optional("ofm_cycles_add_files", _I, _P, ctypes.POINTER(_C), _S, ctypes.c_char_p, _S, _E)
for _n, _r in [("ncycles", _S), ("ntrials", _S), ("npoints", _S), ("version", _I),
               ("nexcluded", _S)]:
    _decl_optional("ofm_capi_cycles_" + _n, _r, _P)
_decl_optional("ofm_capi_cycles_trial_name", _C, _P, _S)
_decl_optional("ofm_capi_cycles_trial_subject", _C, _P, _S)
_decl_optional("ofm_capi_cycles_info", _I, _P, _S, ctypes.POINTER(_S), ctypes.POINTER(_I),
               ctypes.POINTER(_I), ctypes.POINTER(_L), _DP)
_decl_optional("ofm_capi_cycles_curve", _DP, _P, _S)
_decl_optional("ofm_capi_cycles_discrete", _DP, _P, _S)
_decl_optional("ofm_capi_cycles_mean", _DP, _P, _I)
_decl_optional("ofm_capi_cycles_sd", _DP, _P, _I)
_decl_optional("ofm_capi_cycles_nmean", _S, _P, _I, _S)
_decl_optional("ofm_capi_cycles_excluded", _I, _P, _S, ctypes.POINTER(_S), ctypes.POINTER(_S),
               ctypes.POINTER(_C))
