# cmake/mingw-w64.cmake — cross-build openofm for Windows x86-64 with
# MinGW-w64 from Debian (package gcc-mingw-w64-x86-64):
#   cmake --toolchain cmake/mingw-w64.cmake -S . -B build-win
#   cmake --build build-win -j2
# gives ofm.dll + libofm.dll.a (import library), libofm.a, ofm.exe, the
# benchmarks and the tests. When Wine is installed, ctest runs the test
# programs through cmake/wine-run.sh (CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Windows)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(OFM_MINGW_PREFIX x86_64-w64-mingw32 CACHE STRING "MinGW-w64 target triplet")
set(CMAKE_C_COMPILER ${OFM_MINGW_PREFIX}-gcc)
set(CMAKE_RC_COMPILER ${OFM_MINGW_PREFIX}-windres)
set(CMAKE_FIND_ROOT_PATH /usr/${OFM_MINGW_PREFIX})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)

# Wine: wine64 on PATH, else Debian's /usr/lib/wine/wine64.
find_program(OFM_WINE NAMES wine64 wine PATHS /usr/lib/wine NO_CMAKE_FIND_ROOT_PATH)
if(OFM_WINE)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_LIST_DIR}/wine-run.sh)
endif()
