# The simulated kitchen: tasks, Bullet physics, the execution error, the simulated camera and
# calibration views, the simulated person, the simulated Stretch, prior trials, and the set-up
# and counting of experiments and studies. Nothing outside sim/, tests/, bench/ and apps/
# includes it.
add_library(whirl_sim
  src/calibration_views.cc
  src/execution_error.cc
  src/human_body.cc
  src/human_demo.cc
  src/human_detector.cc
  src/human_motion.cc
  src/human_plan.cc
  src/illumination.cc
  src/intrinsics_error.cc
  src/kitchen_view.cc
  src/physics.cc
  src/physics_grasp.cc
  src/physics_io.cc
  src/physics_kitchen.cc
  src/prior_study.cc
  src/prior_trial.cc
  src/recording_detector.cc
  src/rgbd_camera.cc
  src/served_stretch.cc
  src/session_gap.cc
  src/setup.cc
  src/sim_task.cc
  src/simulated_robot.cc
  src/study.cc
  src/study_cells.cc
  src/tag_image.cc
  src/task.cc
)
add_library(whirl::sim ALIAS whirl_sim)
target_include_directories(whirl_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_sim
  PUBLIC whirl::learner whirl::link whirl::twin whirl::calibration whirl::common Eigen3::Eigen opencv_core
         nlohmann_json::nlohmann_json
  PRIVATE whirl::live whirl::bullet urdfdom::urdfdom_model yaml-cpp opencv_imgproc opencv_imgcodecs)
