# What runs beside the real robot: the robot model, IK, Ψ and its trajectory, the scene, the
# screen and the gate in front of a Robot, and the shape renderer the robot's mask needs. Never
# the simulator (tests/check_module_rule.cmake checks it).
add_library(whirl_twin
  src/action.cc
  src/collision_geometry.cc
  src/config.cc
  src/dry_run.cc
  src/mesh_loader.cc
  src/robot_model.cc
  src/safety_filter.cc
  src/scene.cc
  src/screen.cc
  src/shape_renderer.cc
  src/stretch_ik.cc
  src/trajectory.cc
  src/urdf_tree.cc
)
add_library(whirl::twin ALIAS whirl_twin)
target_include_directories(whirl_twin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_twin
  PUBLIC whirl::calibration whirl::common Eigen3::Eigen opencv_core
  PRIVATE whirl::bullet_collision urdfdom::urdfdom_model assimp::assimp yaml-cpp opencv_imgproc
          nlohmann_json::nlohmann_json)
