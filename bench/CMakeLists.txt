# Every bench/bench_*.c is one benchmark program (not run by ctest).
file(GLOB OFM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
# They reach the operating system only through the platform module
# (bench_util.h), so all of them build for Windows too.
foreach(src ${OFM_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ofm_static)
endforeach()
