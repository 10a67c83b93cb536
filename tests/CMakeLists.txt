# Every tests/test_*.c is one test program linked with the static library.
# A program exits 77 to report itself skipped (e.g. ../shared is absent).
file(GLOB OFM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
# Every one is built for Windows too (tests/windows_check.sh runs them under
# Wine): a test reaches the system only through src/platform/ and drives the
# command line with test_run_cli() (plat_run), never a shell; a check that
# needs a POSIX-only object (a FIFO ...) lives in a tests/cli_*.sh script.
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

# One direction of dependency between the library's folders (lowest first:
# platform util geom c3d forceplate subject model synth pig process gait report cli).
add_test(NAME lint_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint_layers.sh)
set_tests_properties(lint_layers PROPERTIES ENVIRONMENT "OFM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
