# The studio's browser test: the real `choreo studio` driven in Debian's headless Chromium by
# playwright-core (web/tests/e2e.mjs). Included from tests/CMakeLists.txt; label `browser`.
# Needs node, web/node_modules (npm ci --prefix web) and web/dist (npm run build --prefix web).
find_program(CHOREO_NODE node)
if(CHOREO_NODE AND EXISTS "${PROJECT_SOURCE_DIR}/web/node_modules/playwright-core" AND EXISTS /usr/bin/chromium)
  add_test(NAME studio_browser
           COMMAND ${CHOREO_NODE} ${PROJECT_SOURCE_DIR}/web/tests/e2e.mjs $<TARGET_FILE:choreo>)
  set_tests_properties(studio_browser PROPERTIES
    LABELS browser
    TIMEOUT 600
    ENVIRONMENT "CHOREO_SHARED_DIR=${CHOREO_SHARED_DIR};CHOREO_ARTIFACTS=${PROJECT_BINARY_DIR}/test-artifacts;CHOREO_WEB_DIST=${PROJECT_SOURCE_DIR}/web/dist")
else()
  message(STATUS "studio_browser test off: needs node, web/node_modules (npm ci --prefix web) and /usr/bin/chromium")
endif()
