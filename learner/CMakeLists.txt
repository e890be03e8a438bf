# The loop and what it learns with: encoders, the agent-agnostic cost, policies, the store,
# evaluation. Links neither the simulator nor Bullet (tests/structure/check_module_rule.cmake).
add_library(whirl_learner
  src/agent_agnostic.cc
  src/evaluation.cc
  src/experiment_store.cc
  src/policy.cc
  src/robot_pool.cc
  src/torchscript_encoder.cc
  src/video_encoder.cc
  src/whirl.cc
  src/whirl_config.cc
)
add_library(whirl::learner ALIAS whirl_learner)
target_include_directories(whirl_learner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_learner
  PUBLIC whirl::prior whirl::twin whirl::calibration Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_photo nlohmann_json::nlohmann_json yaml-cpp
          ${TORCH_LIBRARIES})
# libtorch's headers are heavy: only src/policy.cc and src/torchscript_encoder.cc include them.

# Alone in their translation units: the only files with libtorch.
set_source_files_properties(src/policy.cc src/torchscript_encoder.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
