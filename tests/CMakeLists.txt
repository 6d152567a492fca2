# One test binary per library stage; every test is discovered so ctest runs them in parallel.
#   unit   fast tests of the data layer (also run under the sanitizer preset)
#   ml     tiny models trained on slices of real data
#   cli    the real `choreo` executable run on real and generated files
#   studio the HTTP API on an ephemeral port
find_package(GTest REQUIRED)
include(GoogleTest)

set(CHOREO_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding data/ and peers/")

function(choreo_test_binary name label)
  file(GLOB sources CONFIGURE_DEPENDS ${ARGN})
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources} test_support.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
  set(CHOREO_LAST_TEST_TARGET ${name} PARENT_SCOPE)
endfunction()

# Only test_support.cpp knows where things are: absolute paths on every test object would
# change their ccache keys whenever the checkout moves (a fresh CI clone).
set_source_files_properties(test_support.cpp PROPERTIES COMPILE_DEFINITIONS
  "CHOREO_SHARED_DIR=\"${CHOREO_SHARED_DIR}\";CHOREO_EXE=\"$<TARGET_FILE:choreo>\"")

choreo_test_binary(choreo_unit_tests unit unit/*_test.cpp)
if(TARGET choreo_unit_tests)
  target_link_libraries(choreo_unit_tests PRIVATE choreo_core)
endif()

choreo_test_binary(choreo_ml_tests ml ml/*_test.cpp)
if(TARGET choreo_ml_tests)
  target_link_libraries(choreo_ml_tests PRIVATE choreo_ml)
  target_precompile_headers(choreo_ml_tests REUSE_FROM choreo_ml)
  add_dependencies(choreo_ml_tests choreo)  # settings_test.cpp reads `choreo train --help`
endif()

choreo_test_binary(choreo_cli_tests cli cli/*_test.cpp)
if(TARGET choreo_cli_tests)
  target_link_libraries(choreo_cli_tests PRIVATE choreo_core)
  add_dependencies(choreo_cli_tests choreo)
endif()

choreo_test_binary(choreo_studio_tests studio studio/*_test.cpp)
if(TARGET choreo_studio_tests)
  target_link_libraries(choreo_studio_tests PRIVATE choreo_studio)
  # The load generator of load_test.cpp (also compiled into bench/ choreo-studio-load).
  target_sources(choreo_studio_tests PRIVATE studio/load_client.cpp)
  add_dependencies(choreo_studio_tests choreo)
endif()

# The studio in real headless Chromium (label browser); switches itself off when node,
# web/node_modules or /usr/bin/chromium is missing.
include(${CMAKE_CURRENT_SOURCE_DIR}/studio/browser.cmake)

# GLB export read by the clients that will open it (web/tests/gltf-clients.mjs): the Khronos glTF
# validator and three.js's GLTFLoader, in Node and in headless Chromium.
if(CHOREO_NODE AND EXISTS "${PROJECT_SOURCE_DIR}/web/node_modules/gltf-validator")
  add_test(NAME gltf_clients
           COMMAND ${CHOREO_NODE} ${PROJECT_SOURCE_DIR}/web/tests/gltf-clients.mjs $<TARGET_FILE:choreo>)
  set_tests_properties(gltf_clients PROPERTIES
    LABELS "export;browser"
    TIMEOUT 300
    ENVIRONMENT "CHOREO_SHARED_DIR=${CHOREO_SHARED_DIR};CHOREO_ARTIFACTS=${PROJECT_BINARY_DIR}/test-artifacts")
else()
  message(STATUS "gltf_clients test off: needs node and web/node_modules (npm ci --prefix web)")
endif()

# The same exports imported by Blender (Debian's blender, headless; tests/blender/).
find_program(CHOREO_BLENDER blender)
if(CHOREO_BLENDER)
  add_test(NAME blender_clients
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender/blender_check.sh $<TARGET_FILE:choreo> ${CHOREO_SHARED_DIR})
  set_tests_properties(blender_clients PROPERTIES LABELS export TIMEOUT 600)
else()
  message(STATUS "blender_clients test off: needs Debian's blender (scripts/setup.sh installs it)")
endif()

# `choreo live` (src/live): OSC on loopback with receivers inside the tests, and the real
# executable under SIGTERM.
choreo_test_binary(choreo_live_tests live live/*_test.cpp)
if(TARGET choreo_live_tests)
  target_link_libraries(choreo_live_tests PRIVATE choreo_live)
  add_dependencies(choreo_live_tests choreo)
endif()

# The library as another program links it (label install; cmake/install.cmake): install into a
# scratch prefix, build examples/dance against find_package(choreo), run it.
add_test(NAME Install.ExampleBuildsAndRuns
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/installed_example.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install-scratch)
set_tests_properties(Install.ExampleBuildsAndRuns PROPERTIES LABELS install TIMEOUT 900)
