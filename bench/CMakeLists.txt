# choreo-bench: throughput measurements that are not tests (no timing is ever asserted).
# Each subcommand lives in its own bench_NAME.cpp and registers itself in bench_main.cpp.
# Results and the commands that produced them: docs/benchmarks.md.
file(GLOB CHOREO_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(choreo-bench ${CHOREO_BENCH_SOURCES})
target_include_directories(choreo-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(choreo-bench PRIVATE choreo_core CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(choreo-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-train-bench (models helper): training throughput, RNN modes, peak memory. Its source
# lives in bench/train/ so the glob above does not pull a second main() into choreo-bench.
add_executable(choreo-train-bench train/train_bench.cpp)
target_link_libraries(choreo-train-bench PRIVATE choreo_ml fmt::fmt)
set_target_properties(choreo-train-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-generate-bench (generation helper): frames/s of the fast LSTM+MDN loop vs the plain
# LibTorch module loop, and the time of one VAE variation. Source in bench/generate/ (kept out of
# the glob above). Results: docs/generation.md.
add_executable(choreo-generate-bench generate/generate_bench.cpp)
target_link_libraries(choreo-generate-bench PRIVATE choreo_ml fmt::fmt)
set_target_properties(choreo-generate-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-distributed-bench (distributed helper): data-parallel throughput of 1 vs 2 ranks on
# loopback Gloo and the gradient volume per step. Source in bench/distributed/ (kept out of the
# glob above). Results: docs/distributed.md.
add_executable(choreo-distributed-bench distributed/distributed_bench.cpp)
target_link_libraries(choreo-distributed-bench PRIVATE choreo_ml)
set_target_properties(choreo-distributed-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-studio-load (load helper): four clients varying, generating and importing against a
# real `choreo studio` while a training job runs, vs one client; RSS and training steps/s.
# Source in bench/studio/ (kept out of the glob above); the load generator itself is
# tests/studio/load_client.cpp, shared with the studio load test. Results: docs/reliability.md.
# It talks HTTP only, so it needs cpp-httplib and JSON, not the choreo libraries.
add_executable(choreo-studio-load studio/studio_load_bench.cpp
  ${PROJECT_SOURCE_DIR}/tests/studio/load_client.cpp)
target_include_directories(choreo-studio-load PRIVATE
  ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests/studio)
target_compile_definitions(choreo-studio-load PRIVATE
  CHOREO_EXE="$<TARGET_FILE:choreo>"
  CHOREO_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_link_libraries(choreo-studio-load PRIVATE PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
  Threads::Threads)
add_dependencies(choreo-studio-load choreo)
set_target_properties(choreo-studio-load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-live-bench (live helper): `choreo live` on loopback for 60 s at 60 fps: drops,
# inter-bundle interval p50/p99 at a receiver thread, CPU use. Source in bench/live/ (kept out
# of the glob above). Results: docs/benchmarks.md, "Live".
add_executable(choreo-live-bench live/live_bench.cpp)
target_link_libraries(choreo-live-bench PRIVATE choreo_live fmt::fmt)
set_target_properties(choreo-live-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-partner-live-bench (duet helper): a duet partner answering a held-out lead replayed
# over OSC, on loopback: drops, time per partner frame, placement of the received follower.
# Source in bench/duet/. Results: docs/benchmarks.md, "Duets".
add_executable(choreo-partner-live-bench duet/partner_live_bench.cpp)
target_link_libraries(choreo-partner-live-bench PRIVATE choreo_live fmt::fmt)
set_target_properties(choreo-partner-live-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# choreo-fill-bench (fill helper): directed generation on held-out takes: gaps filled by every
# method and scored against the real frames (issue 32). Source in bench/fill/ (kept out of the
# glob above); bench/fill/run.sh trains the models it reads. Results: docs/benchmarks.md, "Fill".
add_executable(choreo-fill-bench fill/fill_bench.cpp)
target_link_libraries(choreo-fill-bench PRIVATE choreo_ml CLI11::CLI11 fmt::fmt)
target_precompile_headers(choreo-fill-bench REUSE_FROM choreo_ml)
set_target_properties(choreo-fill-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
