add_executable(whirl
  main.cc
  calibrate_command.cc
  demo_command.cc
  link_command.cc
  live_command.cc
  live_results.cc
  live_train_command.cc
  plot.cc
  study_command.cc
  study_options.cc
  study_outputs.cc
  study_slurm.cc
  train_command.cc
  train_experiment.cc
  train_robots.cc
  prior_command.cc
  prior_study_command.cc
  sim_command.cc
  sim_sessions_command.cc
  twin_command.cc
  twin_pictures.cc
)
target_compile_definitions(whirl PRIVATE WHIRL_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(whirl PRIVATE whirl::calibration whirl::twin whirl::learner whirl::link whirl::live whirl::sim yaml-cpp CLI11::CLI11 nlohmann_json::nlohmann_json
                                    opencv_core opencv_imgproc opencv_imgcodecs)
