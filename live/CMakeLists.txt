# The live sessions a person runs in a real kitchen (docs/live-training.md): through the Stretch
# link only — capturing a calibration dataset, re-checking a calibration, the scene at the
# robot's posture, recording a demonstration, and the gates and resets of live training. Runs
# beside the real robot: never the simulator (tests/structure/check_module_rule.cmake checks it).
add_library(whirl_live
  src/calibration_capture.cc
  src/camera_match.cc
  src/live_experiment.cc
  src/live_scene.cc
  src/recorder.cc
  src/robot_session.cc
  src/session_robot.cc
)
add_library(whirl::live ALIAS whirl_live)
target_include_directories(whirl_live PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_live
  PUBLIC whirl::learner whirl::link whirl::prior whirl::twin whirl::calibration whirl::common
         nlohmann_json::nlohmann_json opencv_core
  PRIVATE opencv_imgcodecs opencv_imgproc)
