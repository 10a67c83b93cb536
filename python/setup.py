"""Build of the openofm Python package: the C library compiled into it.

`pip install ./python` (run from the repository root; pip >= 21.3 builds in
place) or `python3 -m build --wheel --no-isolation` (run in python/)
compiles the library sources of ../src (every .c under src/ except the
command line in src/cli/; in src/platform/ the files for this operating
system) with the headers of ../include into one shared library shipped
inside the package: openofm/libofm.so (ofm.dll on Windows, libofm.dylib on
macOS). The loader (openofm/_lib.py) finds it there, so an installed
package needs neither PYTHONPATH nor OFM_LIBRARY.

The sources are referenced by absolute path, at build time only. A copy of
python/ alone (an old pip that copies the tree to a temporary folder, or an
sdist) has no ../src: the build then stops and says so.
"""
import glob
import os
import re
import sys
from concurrent.futures import ThreadPoolExecutor

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SRC = os.path.join(ROOT, "src")
INCLUDE = os.path.join(ROOT, "include")
WINDOWS = sys.platform == "win32"

if not os.path.isfile(os.path.join(INCLUDE, "ofm", "model.h")) or not os.path.isdir(SRC):
    sys.exit("openofm setup.py: the C sources are not at %s and %s. Build from the "
             "openofm repository: `pip install ./python` from its root (pip >= 21.3 "
             "builds in place), not from a copy of python/ alone." % (SRC, INCLUDE))


def _version():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        m = re.search(r"project\(\s*openofm\s+VERSION\s+([0-9.]+)", f.read())
    if not m:
        sys.exit("openofm setup.py: no project(openofm VERSION ...) in %s/CMakeLists.txt" % ROOT)
    return m.group(1)


def _platform_file_wanted(name):
    """src/platform/: *win* files are the Windows implementation, *posix*
    files the POSIX one, any other file is shared."""
    base = os.path.basename(name).lower()
    if "win" in base:
        return WINDOWS
    if "posix" in base:
        return not WINDOWS
    return True


def _sources():
    out = []
    for path in sorted(glob.glob(os.path.join(SRC, "**", "*.c"), recursive=True)):
        rel = os.path.relpath(path, SRC).replace(os.sep, "/")
        if rel.startswith("cli/"):
            continue
        if rel.startswith("platform/") and not _platform_file_wanted(rel):
            continue
        out.append(path)
    return out


def _headers():
    return sorted(glob.glob(os.path.join(INCLUDE, "ofm", "*.h"))
                  + glob.glob(os.path.join(SRC, "**", "*.h"), recursive=True))


def _exported_names():
    """ofm_* functions declared in the public headers (MSVC exports only
    what it is told; MinGW and ELF export every non-static symbol)."""
    names = set()
    for h in glob.glob(os.path.join(INCLUDE, "ofm", "*.h")):
        with open(h, encoding="utf-8") as f:
            names.update(re.findall(r"\b(ofm_\w+)\s*\(", f.read()))
    return sorted(names)


if WINDOWS:
    LIBNAME = "ofm.dll"
elif sys.platform == "darwin":
    LIBNAME = "libofm.dylib"
else:
    LIBNAME = "libofm.so"


class BuildSharedLibrary(build_ext):
    """build_ext that links a plain C shared library (no Python module init,
    no libpython) named LIBNAME inside the package."""

    def build_extension(self, ext):
        # Absolute paths are set only now: setuptools refuses them in
        # setup() arguments (its file lists are for a self-contained tree).
        ext.sources = _sources()
        ext.depends = _headers()
        if self.compiler.compiler_type == "msvc":
            ext.export_symbols = _exported_names()
            ext.extra_compile_args = ["/std:c11"]
        else:
            ext.extra_compile_args = ["-std=c11"] + ([] if WINDOWS else ["-pthread"])
            ext.extra_link_args = [] if WINDOWS else ["-pthread"]
        self._compile_in_parallel()
        super().build_extension(ext)

    def _compile_in_parallel(self):
        """setuptools compiles one source after another: run one compile per
        source on os.cpu_count() threads (each a compiler process)."""
        jobs = os.cpu_count() or 1
        serial = self.compiler.compile
        if jobs < 2 or getattr(serial, "ofm_parallel", False):
            return

        def compile_all(sources, *args, **kwargs):
            with ThreadPoolExecutor(jobs) as pool:
                parts = list(pool.map(lambda src: serial([src], *args, **kwargs), sources))
            return [obj for part in parts for obj in part]

        compile_all.ofm_parallel = True
        self.compiler.compile = compile_all

    def get_ext_filename(self, ext_name):
        return os.path.join(*ext_name.split(".")[:-1], LIBNAME)

    def get_export_symbols(self, ext):
        return ext.export_symbols

    def get_libraries(self, ext):
        return ext.libraries


class BuildPyWithLicense(build_py):
    """Ship the repository's LICENSE inside the package (MIT asks for it)."""

    def run(self):
        super().run()
        self.copy_file(os.path.join(ROOT, "LICENSE"),
                       os.path.join(self.build_lib, "openofm", "LICENSE"))


VERSION = _version()
library = Extension(
    "openofm.libofm",
    sources=[],
    include_dirs=[INCLUDE, SRC],
    define_macros=[("OFM_VERSION_STRING", '"%s"' % VERSION)]
    + ([] if WINDOWS else [("_POSIX_C_SOURCE", "200809L")]),
    libraries=["shell32"] if WINDOWS else ["m"],   # as CMake's OFM_PLATFORM_LIBS
)

setup(
    version=VERSION,
    packages=["openofm"],
    license_files=[],   # LICENSE is ../LICENSE: BuildPyWithLicense ships it
    ext_modules=[library],
    cmdclass={"build_ext": BuildSharedLibrary, "build_py": BuildPyWithLicense},
    zip_safe=False,
)
