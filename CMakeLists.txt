cmake_minimum_required(VERSION 3.16)
project(openofm VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OFM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OFM_FUZZ "Build libFuzzer targets (clang only)" OFF)
option(OFM_TESTS "Build the test suite" ON)
option(OFM_BENCH "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra -Werror)
# Link-time optimisation of Release builds with GCC (also MinGW): the
# model's small geometry and arithmetic functions inline across files (ofm
# dynamic on a 10,000-frame walk: 3 % fewer instructions). The same double
# operations in the same order, so the same bits. Fat objects: libofm.a also
# links where the linker knows no LTO (mkoctfile, a user's own toolchain).
option(OFM_LTO "Link-time optimisation in Release builds (GCC)" ON)
if(OFM_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release" AND CMAKE_C_COMPILER_ID STREQUAL "GNU"
   AND NOT OFM_SANITIZE AND NOT OFM_FUZZ)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT OFM_IPO OUTPUT OFM_IPO_WHY LANGUAGES C)
  if(OFM_IPO)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
    add_compile_options(-ffat-lto-objects)
  else()
    message(STATUS "no link-time optimisation: ${OFM_IPO_WHY}")
  endif()
endif()
# No fused multiply-add contraction: the same double arithmetic on every
# target (src/util/detmath.h), so Windows and Linux outputs are identical.
add_compile_options(-ffp-contract=off)
# sqrt() sets no errno: the square roots the model takes inline, with no
# branch to the library for a negative argument (the value is the same
# IEEE-754 sqrt either way; nothing here reads errno after sqrt).
add_compile_options(-fno-math-errno)
add_compile_definitions(_POSIX_C_SOURCE=200809L OFM_VERSION_STRING="${PROJECT_VERSION}")
if(MINGW)
  # MinGW-w64's own C99 printf family (%zu, %lld, %g exactly as glibc
  # prints them), not msvcrt's: outputs are byte-identical to Linux's.
  add_compile_definitions(__USE_MINGW_ANSI_STDIO=1)
endif()
if(OFM_FUZZ)
  # Instrument the library for coverage; fuzz targets add the driver.
  # UB stops the run at its first report, so a fuzz run (check.sh) fails on it.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OFM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Core library: libc and libm only. Every .c under src/ except the CLI
# (gait cycles and bands in src/gait, the report and figures in src/report).
file(GLOB_RECURSE OFM_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/c3d/*.c ${CMAKE_SOURCE_DIR}/src/geom/*.c
  ${CMAKE_SOURCE_DIR}/src/model/*.c ${CMAKE_SOURCE_DIR}/src/util/*.c
  ${CMAKE_SOURCE_DIR}/src/subject/*.c ${CMAKE_SOURCE_DIR}/src/forceplate/*.c
  ${CMAKE_SOURCE_DIR}/src/synth/*.c
  ${CMAKE_SOURCE_DIR}/src/pig/*.c ${CMAKE_SOURCE_DIR}/src/process/*.c
  ${CMAKE_SOURCE_DIR}/src/gait/*.c ${CMAKE_SOURCE_DIR}/src/report/*.c)
# The platform module: the one place the operating system is chosen.
if(WIN32)
  set(OFM_PLATFORM_SOURCE ${CMAKE_SOURCE_DIR}/src/platform/platform_win.c)
  set(OFM_PLATFORM_LIBS shell32 psapi)
else()
  set(OFM_PLATFORM_SOURCE ${CMAKE_SOURCE_DIR}/src/platform/platform_posix.c)
  find_package(Threads REQUIRED)
  set(OFM_PLATFORM_LIBS Threads::Threads)
endif()
list(APPEND OFM_CORE_SOURCES ${CMAKE_SOURCE_DIR}/src/platform/glob.c
  ${CMAKE_SOURCE_DIR}/src/platform/paths.c ${CMAKE_SOURCE_DIR}/src/platform/worker.c
  ${OFM_PLATFORM_SOURCE})

add_library(ofm_objects OBJECT ${OFM_CORE_SOURCES})
target_include_directories(ofm_objects PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/src)
set_target_properties(ofm_objects PROPERTIES POSITION_INDEPENDENT_CODE ON C_VISIBILITY_PRESET default)

add_library(ofm_static STATIC $<TARGET_OBJECTS:ofm_objects>)
set_target_properties(ofm_static PROPERTIES OUTPUT_NAME ofm)
target_include_directories(ofm_static PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ofm_static PUBLIC m ${OFM_PLATFORM_LIBS})

add_library(ofm_shared SHARED $<TARGET_OBJECTS:ofm_objects>)
set_target_properties(ofm_shared PROPERTIES OUTPUT_NAME ofm VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
if(WIN32)
  # ofm.dll (no "lib"), import library libofm.dll.a beside the static libofm.a
  set_target_properties(ofm_shared PROPERTIES PREFIX "")
endif()
target_include_directories(ofm_shared PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(ofm_shared PUBLIC m ${OFM_PLATFORM_LIBS})

# Command line program build/ofm.
file(GLOB OFM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.c)
add_executable(ofm ${OFM_CLI_SOURCES})
target_include_directories(ofm PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ofm PRIVATE ofm_static)
# A statically linked `ofm` starts faster (no dynamic loader, no libc/libm
# relocations: about 35 fewer page faults and 0.5 ms a run here) and runs
# anywhere as one file. Used when the toolchain can link -static (not with
# the sanitizers, not on macOS); OFM_STATIC_EXE=OFF gives a dynamic one.
option(OFM_STATIC_EXE "Link the ofm program statically where the platform allows" ON)
if(OFM_STATIC_EXE AND NOT APPLE AND NOT OFM_SANITIZE AND NOT OFM_FUZZ)
  include(CheckCSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -static)
  set(CMAKE_REQUIRED_LIBRARIES m)
  check_c_source_compiles("#include <math.h>\n#include <stdio.h>\nint main(int c, char **v) { (void)v; printf(\"%g\", sqrt((double)c)); return 0; }" OFM_CAN_LINK_STATIC)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  unset(CMAKE_REQUIRED_LIBRARIES)
  if(OFM_CAN_LINK_STATIC)
    target_link_options(ofm PRIVATE -static)
  endif()
endif()

# Install: library, headers, program, pkg-config file, man page.
include(GNUInstallDirs)
install(TARGETS ofm ofm_static ofm_shared
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ofm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The .pc file finds the prefix from its own place, so `cmake --install
# --prefix DIR` (which does not re-configure) still gives right paths.
file(RELATIVE_PATH OFM_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(${CMAKE_SOURCE_DIR}/openofm.pc.in ${CMAKE_BINARY_DIR}/openofm.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/openofm.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(EXISTS ${CMAKE_SOURCE_DIR}/docs/ofm.1)
  install(FILES docs/ofm.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
# Docs, and the release archives (cpack): cmake/packaging.cmake
include(cmake/packaging.cmake)

if(OFM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OFM_BENCH)
  add_subdirectory(bench)
endif()
# MATLAB/Octave MEX gateway: built with mkoctfile when found (matlab/CMakeLists.txt)
option(OFM_MEX "Build the Octave MEX gateway into build/matlab/ when mkoctfile is found" ON)
if(OFM_MEX AND NOT OFM_SANITIZE AND NOT OFM_FUZZ AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(matlab)
endif()
if(OFM_FUZZ)
  add_subdirectory(fuzz)
endif()
