# The Stretch link (docs/robot-link.md): protocol v1 between the learner and a robot — the real
# Stretch's bridge or `whirl sim serve`. Runs beside the real robot: never the simulator
# (tests/structure/check_module_rule.cmake checks it).
add_library(whirl_link
  src/messages.cc
  src/protocol.cc
)
add_library(whirl::link ALIAS whirl_link)
target_include_directories(whirl_link PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(whirl_link PUBLIC nlohmann_json::nlohmann_json)
