# `cmake --install build --prefix P`: the choreo executable, the library (libchoreo_core.a,
# libchoreo_ml.a), the public header include/choreo/choreo.h with the torch-free headers it
# includes, a CMake package (find_package(choreo) -> choreo::choreo) and a pkg-config file.
# tests/install/installed_example.sh checks all of it from a fresh consumer (ctest -R Install).
include(CMakePackageConfigHelpers)

# Every header include/choreo/choreo.h reaches, by folder (g++ -MM -I src include/choreo/choreo.h).
# A public header that starts including another one must add it here: the installed example
# then fails to compile until it does.
set(CHOREO_PUBLIC_HEADERS
  edit/clean_feet.h edit/fill_request.h edit/foot_contacts.h edit/stitch.h
  export/bvh_export.h export/bvh_writer.h export/character_export.h export/rig_map.h
  generate/fill.h generate/latent_paths.h generate/rnn_generate.h generate/sigma_fit.h
  generate/vae_vary.h
  models/model.h models/model_file.h models/options.h
  motion/body_regions.h motion/error.h motion/io.h motion/motion.h
  preprocess/body.h preprocess/canonical.h preprocess/pca.h preprocess/pipeline.h
  preprocess/placement.h
  train/distributed_options.h train/evaluate.h train/trainer.h)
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
