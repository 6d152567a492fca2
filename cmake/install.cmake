# `cmake --install build --prefix P`: the choreo executable, the library (libchoreo_core.a,
# libchoreo_ml.a), the public header include/choreo/choreo.h with the torch-free headers it
# includes, a CMake package (find_package(choreo) -> choreo::choreo) and a pkg-config file.
# tests/install/installed_example.sh checks all of it from a fresh consumer (ctest -R Install).
include(CMakePackageConfigHelpers)

# Every header include/choreo/choreo.h reaches: its "..." includes, followed through src/ at
# configure time (re-run when any of them changes), so a public header that starts including
# another installs it too; the installed example (ctest -R Install) checks the result compiles.
set(CHOREO_PUBLIC_HEADERS)
set(pending ${PROJECT_SOURCE_DIR}/include/choreo/choreo.h)
while(pending)
  list(POP_FRONT pending file)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(STRINGS ${file} includes REGEX "^#include \"[^\"]+\"")
  foreach(line IN LISTS includes)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
    if(NOT header IN_LIST CHOREO_PUBLIC_HEADERS AND EXISTS ${PROJECT_SOURCE_DIR}/src/${header})
      list(APPEND CHOREO_PUBLIC_HEADERS ${header})
      list(APPEND pending ${PROJECT_SOURCE_DIR}/src/${header})
    endif()
  endforeach()
endwhile()
foreach(header ${CHOREO_PUBLIC_HEADERS})
  get_filename_component(folder ${header} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/src/${header}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/choreo/${folder})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/include/choreo/choreo.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/choreo)

install(TARGETS choreo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS choreo_core choreo_ml choreo_library EXPORT choreoTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(CHOREO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/choreo)
install(EXPORT choreoTargets NAMESPACE choreo:: DESTINATION ${CHOREO_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/choreoConfig.cmake.in
  ${PROJECT_BINARY_DIR}/choreoConfig.cmake INSTALL_DESTINATION ${CHOREO_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/choreoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/choreoConfig.cmake ${PROJECT_BINARY_DIR}/choreoConfigVersion.cmake
        DESTINATION ${CHOREO_CMAKE_DIR})

# pkg-config: the static libraries need LibTorch's own on the link line (Debian's libtorch-dev
# ships no .pc file of its own).
file(RELATIVE_PATH CHOREO_PC_UP /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(${PROJECT_SOURCE_DIR}/cmake/choreo.pc.in ${PROJECT_BINARY_DIR}/choreo.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/choreo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
