add_executable(whirl
  main.cc
  calibrate_command.cc
  plot.cc
)
target_link_libraries(whirl PRIVATE whirl::calibration CLI11::CLI11 nlohmann_json::nlohmann_json
                                    opencv_core opencv_imgproc opencv_imgcodecs)
