# The prior from a human video (paper, "Extracting Human Priors"): hand detections and depth →
# the hand's track, the contact segment, the track in B, the waypoints and f_map's Ψ, kept within
# the robot's reach. Runs on real videos; never the simulator.
add_library(whirl_prior
  src/contact.cc
  src/detections.cc
  src/f_map.cc
  src/hand_track.cc
  src/lifting.cc
  src/prior.cc
  src/prior_file.cc
  src/reach.cc
  src/savitzky_golay.cc
  src/waypoints.cc
)
add_library(whirl::prior ALIAS whirl_prior)
target_include_directories(whirl_prior PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_prior
  PUBLIC whirl::twin whirl::calibration whirl::common Eigen3::Eigen opencv_core
  PRIVATE opencv_imgcodecs nlohmann_json::nlohmann_json yaml-cpp)
