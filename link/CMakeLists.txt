# The Stretch link (docs/robot-link.md): protocol v1 between the learner and a robot — the real
# Stretch's bridge or `whirl sim serve` — the robot side's server, the learner's client (a
# twin::Robot) and the keys. Runs beside the real robot: never the simulator
# (tests/structure/check_module_rule.cmake checks it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ REQUIRED IMPORTED_TARGET libzmq)
find_package(Threads REQUIRED)

add_library(whirl_link
  src/client.cc
  src/keys.cc
  src/link_robot.cc
  src/messages.cc
  src/protocol.cc
  src/server.cc
  src/server_requests.cc
  src/twin_wire.cc
)
add_library(whirl::link ALIAS whirl_link)
target_include_directories(whirl_link PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_link
  PUBLIC whirl::twin nlohmann_json::nlohmann_json opencv_core
  PRIVATE PkgConfig::ZMQ opencv_imgcodecs Threads::Threads)
