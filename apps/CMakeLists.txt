add_executable(whirl main.cc)
target_link_libraries(whirl PRIVATE whirl::calibration CLI11::CLI11 nlohmann_json::nlohmann_json)
