# Every bench/bench_*.c is one benchmark program (not run by ctest).
file(GLOB OFM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
if(WIN32)
  # These measure child processes with POSIX tools (fork, wait4, /proc);
  # the in-process benchmarks build everywhere.
  list(FILTER OFM_BENCH_SOURCES EXCLUDE REGEX "bench_(batch|memory|wholeprocess)\\.c$")
endif()
foreach(src ${OFM_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ofm_static)
endforeach()
