# whirl::common: the vocabulary every module shares — poses, atomic file writes, the YAML field
# readers, the JSON Lines reader, the seed mixer, small statistics. Depends on nothing of whirl's.
add_library(whirl_common
  src/file_io.cc
  src/json_lines.cc
  src/pose.cc
  src/statistics.cc
  src/yaml_file.cc
)
add_library(whirl::common ALIAS whirl_common)
target_include_directories(whirl_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_common PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)
