# cmake/packaging.cmake — release archives with CPack, made from what
# `cmake --install` installs (program, libraries, headers, pkg-config file,
# man page, docs):
#   Linux:   cd build && cpack       -> openofm-VERSION-Linux-x86_64.tar.gz
#            (ofm statically linked: OFM_STATIC_EXE, runs on any x86-64 Linux)
#   Windows: cd build-win && cpack   -> openofm-VERSION-win64.zip
#            (the MinGW-w64 cross build: ofm.exe, ofm.dll + import library)
# tests/stage_packages.sh unpacks each into an empty folder and runs `ofm demo`.
include(GNUInstallDirs)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/LICENSE
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
  FILES_MATCHING PATTERN "*.md")

set(CPACK_PACKAGE_NAME openofm)
set(CPACK_PACKAGE_VENDOR "the openofm authors")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Oxford Foot Model (v1.0 as Vicon's plug-in, v1.1 as published) and C3D library")
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_SOURCE_DIR}/LICENSE)
set(CPACK_RESOURCE_FILE_README ${CMAKE_SOURCE_DIR}/README.md)
if(WIN32)
  set(CPACK_GENERATOR ZIP)
  set(CPACK_SYSTEM_NAME win64)
else()
  set(CPACK_GENERATOR TGZ)
  set(CPACK_SYSTEM_NAME ${CMAKE_SYSTEM_NAME}-${CMAKE_SYSTEM_PROCESSOR})
endif()
set(CPACK_PACKAGE_FILE_NAME ${CPACK_PACKAGE_NAME}-${PROJECT_VERSION}-${CPACK_SYSTEM_NAME})
set(CPACK_INCLUDE_TOPLEVEL_DIRECTORY ON)   # one folder openofm-VERSION-SYSTEM/
set(CPACK_ARCHIVE_THREADS 1)
include(CPack)
