# Benchmarks: accuracy against OpenCV's hand-eye solvers, and AprilTag detection speed and corner
# accuracy. Run from the build tree: bench/bench_hand_eye, bench/bench_tag_detection.

add_executable(bench_hand_eye bench_hand_eye.cc)
target_link_libraries(bench_hand_eye PRIVATE whirl::calibration whirl::sim opencv_core opencv_calib3d
                                             CLI11::CLI11)
target_compile_definitions(bench_hand_eye PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_tag_detection bench_tag_detection.cc)
target_link_libraries(bench_tag_detection PRIVATE whirl::calibration whirl::sim opencv_core opencv_imgproc
                                                  apriltag::apriltag apriltag::apriltag-utils
                                                  benchmark::benchmark)
target_compile_definitions(bench_tag_detection PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_lifting bench_lifting.cc)
target_link_libraries(bench_lifting PRIVATE whirl::calibration benchmark::benchmark opencv_core)

add_executable(bench_screen bench_screen.cc)
target_link_libraries(bench_screen PRIVATE whirl::twin whirl::calibration whirl::sim benchmark::benchmark)
target_compile_definitions(bench_screen PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_rgbd bench_rgbd.cc)
target_link_libraries(bench_rgbd PRIVATE whirl::sim benchmark::benchmark opencv_core)
target_compile_definitions(bench_rgbd PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(bench_lifting PRIVATE ${PROJECT_SOURCE_DIR}/tests)

add_executable(bench_physics bench_physics.cc)
target_link_libraries(bench_physics PRIVATE whirl::sim benchmark::benchmark)
target_compile_definitions(bench_physics PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_cost_parts bench_cost_parts.cc)
target_link_libraries(bench_cost_parts PRIVATE whirl::learner whirl::sim opencv_core opencv_imgproc)
target_compile_definitions(bench_cost_parts PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench_cvae_spread bench_cvae_spread.cc)
target_link_libraries(bench_cvae_spread PRIVATE whirl::learner)

add_executable(bench_whirl bench_whirl.cc)
target_link_libraries(bench_whirl PRIVATE whirl::learner whirl::sim opencv_core)
target_compile_definitions(bench_whirl PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The screen side by side with FCL (issue 16): FCL and octomap are for this benchmark only, never a
# dependency of the library; without them it is not built.
find_package(fcl QUIET)
find_package(octomap QUIET)
if(fcl_FOUND AND octomap_FOUND)
  add_executable(bench_screen_fcl bench_screen_fcl.cc)
  target_link_libraries(bench_screen_fcl PRIVATE whirl::twin whirl::calibration whirl::sim fcl ${OCTOMAP_LIBRARIES})
  target_include_directories(bench_screen_fcl SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_compile_definitions(bench_screen_fcl PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(STATUS "FCL or octomap not found (libfcl-dev, liboctomap-dev): bench_screen_fcl is not built")
endif()

# The Stretch link on loopback (issue 18): episode overhead and the state stream.
add_executable(bench_link bench_link.cc)
target_link_libraries(bench_link PRIVATE whirl::link whirl::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(bench_link PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A seeded random mutator over link messages against a RobotServer (issue 18); ctest runs 20 s of
# it, the benchmark run 600 s (docs/robot-link.md, "Fuzzing").
pkg_check_modules(BENCH_ZMQ REQUIRED IMPORTED_TARGET libzmq)
add_executable(fuzz_link fuzz_link.cc)
target_link_libraries(fuzz_link PRIVATE whirl::link PkgConfig::BENCH_ZMQ CLI11::CLI11 nlohmann_json::nlohmann_json)
add_test(NAME link.fuzz_20s COMMAND fuzz_link --seconds 20)
set_tests_properties(link.fuzz_20s PROPERTIES TIMEOUT 300)

add_executable(bench_fit_scaling bench_fit_scaling.cc)
target_link_libraries(bench_fit_scaling PRIVATE whirl::learner)
