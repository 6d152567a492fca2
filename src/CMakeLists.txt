# Libraries by stage, so that tests of the data layer never compile LibTorch headers:
#   choreo_core   motion/ preprocess/ eval/ export/ compose/ edit/ duet/   (no torch)
#   choreo_ml     models/ train/ generate/            (LibTorch, precompiled headers)
#   choreo_studio studio/                             (HTTP server, SQLite workspace)
#   choreo_live   live/                               (OSC streaming, liblo; torch-free sources)
#   choreo        cli/                                (the executable: parses flags, calls the above)
# Sources are globbed per folder: a new file pair in a stage folder joins its library.

file(GLOB CHOREO_CORE_SOURCES CONFIGURE_DEPENDS
  motion/*.cpp preprocess/*.cpp eval/*.cpp export/*.cpp compose/*.cpp edit/*.cpp duet/*.cpp)
add_library(choreo_core STATIC ${CHOREO_CORE_SOURCES})
# Installed, the stage folders sit under include/choreo/ (see choreo_install below), so that the
# headers' own "motion/motion.h" includes resolve there as they do here.
target_include_directories(choreo_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/choreo>
  ${EIGEN3_INCLUDE_DIR})
target_link_libraries(choreo_core PUBLIC nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
target_include_directories(choreo_core SYSTEM PUBLIC /usr/include/eigen3)
# `choreo render` inlines three.js from the studio's npm install (scripts/setup.sh runs it).
# Absolute paths go on the one file that uses them: on the whole target they would change every
# object's ccache key whenever the checkout moves (a fresh CI clone).
set_source_files_properties(export/html_player.cpp PROPERTIES COMPILE_DEFINITIONS
  CHOREO_THREE_JS="${PROJECT_SOURCE_DIR}/web/node_modules/three/build/three.module.js")

file(GLOB CHOREO_ML_SOURCES CONFIGURE_DEPENDS models/*.cpp train/*.cpp train/families/*.cpp generate/*.cpp)
add_library(choreo_ml STATIC ${CHOREO_ML_SOURCES})
target_link_libraries(choreo_ml PUBLIC choreo_core ${TORCH_LIBRARIES})
target_precompile_headers(choreo_ml PRIVATE <torch/torch.h>)

# choreo::choreo, the library other programs link (include/choreo/choreo.h): the data layer and
# the models, training and generation; the studio, `choreo live` and the CLI stay private.
add_library(choreo_library INTERFACE)
target_include_directories(choreo_library INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(choreo_library INTERFACE choreo_ml)
set_target_properties(choreo_library PROPERTIES EXPORT_NAME choreo)
add_library(choreo::choreo ALIAS choreo_library)

file(GLOB CHOREO_STUDIO_SOURCES CONFIGURE_DEPENDS studio/*.cpp)
add_library(choreo_studio STATIC ${CHOREO_STUDIO_SOURCES})
target_include_directories(choreo_studio PUBLIC ${HTTPLIB_INCLUDE_DIR})
# Debian's httplib.h declares only; the implementation is libcpp-httplib (pkg-config cpp-httplib).
target_link_libraries(choreo_studio PUBLIC choreo_ml choreo_live SQLite::SQLite3 PkgConfig::HTTPLIB)
set_source_files_properties(studio/server.cpp PROPERTIES COMPILE_DEFINITIONS
  CHOREO_WEB_DIST="${PROJECT_SOURCE_DIR}/web/dist")

# `choreo live`: liblo encodes and decodes OSC (Debian liblo-dev); no LibTorch header is compiled.
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
file(GLOB CHOREO_LIVE_SOURCES CONFIGURE_DEPENDS live/*.cpp)
add_library(choreo_live STATIC ${CHOREO_LIVE_SOURCES})
target_link_libraries(choreo_live PUBLIC choreo_ml PkgConfig::LIBLO)

file(GLOB CHOREO_CLI_SOURCES CONFIGURE_DEPENDS cli/*.cpp)
add_executable(choreo ${CHOREO_CLI_SOURCES})
target_link_libraries(choreo PRIVATE choreo_studio choreo_live CLI11::CLI11)
set_target_properties(choreo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
