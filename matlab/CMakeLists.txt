# The MATLAB/Octave MEX gateway (ofm_mex.c), compiled with Octave's
# `mkoctfile --mex` into build/matlab/ofm_mex.mex whenever mkoctfile is found
# (Debian: octave liboctave-dev). MATLAB users run matlab/build_mex.m instead.
# Then `addpath matlab; addpath build/matlab` is all a session needs.
# on PATH only (not CMake's system folders): a PATH without Octave builds without it
find_program(OFM_MKOCTFILE mkoctfile NO_CMAKE_SYSTEM_PATH)
set(OFM_MEX_DIR ${CMAKE_BINARY_DIR}/matlab)

if(NOT OFM_MKOCTFILE)
  message(STATUS "mkoctfile not found: the Octave MEX gateway (matlab/) is not built")
  if(OFM_TESTS)
    add_test(NAME octave_mex COMMAND sh -c "echo 'octave_mex skipped: mkoctfile not found (apt-get install octave liboctave-dev)'; exit 77")
    set_tests_properties(octave_mex PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  return()
endif()

set(OFM_MEX_OUT ${OFM_MEX_DIR}/ofm_mex.mex)
add_custom_command(OUTPUT ${OFM_MEX_OUT}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${OFM_MEX_DIR}
  COMMAND ${CMAKE_COMMAND} -E env "CFLAGS=-O2 -std=c11 -Wall -Wextra -Werror"
          ${OFM_MKOCTFILE} --mex -I${CMAKE_SOURCE_DIR}/include
          -DOFM_MEX_VERSION=${PROJECT_VERSION}
          -o ${OFM_MEX_OUT} ${CMAKE_CURRENT_SOURCE_DIR}/ofm_mex.c $<TARGET_FILE:ofm_static>
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ofm_mex.c ofm_static
  COMMENT "Building the Octave MEX gateway build/matlab/ofm_mex.mex (mkoctfile --mex)"
  VERBATIM)
add_custom_target(ofm_mex ALL DEPENDS ${OFM_MEX_OUT})

if(OFM_TESTS)
  add_executable(mex_reference tests/mex_reference.c)
  set_target_properties(mex_reference PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${OFM_MEX_DIR})
  target_link_libraries(mex_reference PRIVATE ofm_static)
  add_test(NAME octave_mex
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_octave_tests.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(octave_mex PROPERTIES SKIP_RETURN_CODE 77)
endif()
