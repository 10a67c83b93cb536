# Every bench/bench_*.c is one benchmark program (not run by ctest).
file(GLOB OFM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
if(WIN32)
  # Benchmarks that measure child processes with POSIX tools (fork,
  # posix_spawn, wait4, /proc) are Linux-only; the in-process ones build
  # everywhere. Found by their POSIX includes, so a new one needs no entry.
  foreach(src ${OFM_BENCH_SOURCES})
    file(STRINGS ${src} posix REGEX "#include <(spawn|unistd|dirent|sys/[a-z]+)\\.h>")
    if(posix)
      list(REMOVE_ITEM OFM_BENCH_SOURCES ${src})
    endif()
  endforeach()
endif()
foreach(src ${OFM_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ofm_static)
endforeach()
