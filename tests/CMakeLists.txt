# Every tests/test_*.c is one test program linked with the static library.
# A program exits 77 to report itself skipped (e.g. ../shared is absent).
file(GLOB OFM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
if(WIN32)
  # Tests that need POSIX (a sh to drive ofm through system(), mkfifo,
  # open_memstream ...) are not built for Windows: they run on Linux, and
  # tests/windows_check.sh compares the Linux and Windows outputs. Found by
  # their POSIX includes or calls, or the comment "test-needs: posix".
  set(OFM_POSIX_ONLY_TESTS test_cycles test_quality test_report test_c3d_limits)
  foreach(src ${OFM_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    file(STRINGS ${src} marker REGEX "test-needs: posix|#include <(spawn|unistd|dirent|sys/[a-z]+)\\.h>|mkfifo|open_memstream")
    if(marker OR name IN_LIST OFM_POSIX_ONLY_TESTS)
      list(REMOVE_ITEM OFM_TEST_SOURCES ${src})
      list(APPEND OFM_SKIPPED_TESTS ${name})
    endif()
  endforeach()
  message(STATUS "Windows: not built (need POSIX): ${OFM_SKIPPED_TESTS}")
endif()
foreach(src ${OFM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/testutil.c)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ofm_static)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "OFM_SOURCE_DIR=${CMAKE_SOURCE_DIR};OFM_BUILD_DIR=${CMAKE_BINARY_DIR};OFM_CLI=$<TARGET_FILE:ofm>")
endforeach()

# Shell-level tests of the command line: tests/cli_*.sh
file(GLOB OFM_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
foreach(sh ${OFM_CLI_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${sh})
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "OFM_SOURCE_DIR=${CMAKE_SOURCE_DIR};OFM_BUILD_DIR=${CMAKE_BINARY_DIR};OFM_CLI=$<TARGET_FILE:ofm>")
endforeach()

# Python package tests (Debian's python3 + python3-numpy), when available.
find_program(OFM_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT OFM_SANITIZE AND OFM_SYSTEM_PYTHON AND EXISTS ${CMAKE_SOURCE_DIR}/python/tests)
  add_test(NAME python_package
    COMMAND ${OFM_SYSTEM_PYTHON} -m unittest discover -s ${CMAKE_SOURCE_DIR}/python/tests -t ${CMAKE_SOURCE_DIR}/python -v)
  set_tests_properties(python_package PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT "OFM_LIBRARY=$<TARGET_FILE:ofm_shared>;PYTHONPATH=${CMAKE_SOURCE_DIR}/python;OFM_SOURCE_DIR=${CMAKE_SOURCE_DIR};OFM_CLI=$<TARGET_FILE:ofm>")
endif()

# Portability rules of the sources (OS headers only in src/platform/, no
# bare compiler extensions, no platform-dependent libm calls).
add_test(NAME lint_portable COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint_portable.sh)
set_tests_properties(lint_portable PROPERTIES ENVIRONMENT "OFM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
