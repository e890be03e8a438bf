include(GoogleTest)
# Shared test helpers (test_tmp.h).
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

# The module rule (docs/architecture.md): the real-robot modules neither include nor link the
# simulator. Each library's link libraries are written at generate time for the check to follow.
set(module_links "")
foreach(t whirl_common whirl_calibration whirl_twin whirl_link whirl_live whirl_prior whirl_learner whirl_sim
          whirl_bullet whirl_bullet_collision)
  if(TARGET ${t})
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
      string(APPEND module_links "${t}: $<TARGET_PROPERTY:${t},INTERFACE_LINK_LIBRARIES>\n")
    else()
      string(APPEND module_links "${t}: $<TARGET_PROPERTY:${t},LINK_LIBRARIES> $<TARGET_PROPERTY:${t},INTERFACE_LINK_LIBRARIES>\n")
    endif()
  endif()
endforeach()
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/module_links.txt CONTENT "${module_links}")
add_test(NAME structure.module_rule
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DLINKS_FILE=${CMAKE_BINARY_DIR}/module_links.txt
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/structure/check_module_rule.cmake)

# One test binary per module; one source file per library source file.
add_executable(common_tests
  common/file_io_test.cc
  common/json_lines_test.cc
  common/pose_test.cc
  common/statistics_test.cc
)
target_link_libraries(common_tests PRIVATE whirl::common GTest::gtest_main)
gtest_discover_tests(common_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

add_executable(calibration_tests
  calibration/camera_model_test.cc
  calibration/camera_to_base_test.cc
  calibration/dataset_test.cc
  calibration/depth_lifting_test.cc
  calibration/floor_test.cc
  calibration/point_cloud_io_test.cc
  calibration/tag_detector_test.cc
)
# The solver's tests take their data from the one calibration-view generator, the simulator's
# (tests only: the calibration module itself never links whirl::sim).
target_link_libraries(calibration_tests PRIVATE whirl::calibration whirl::sim GTest::gtest_main
                                                opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
target_compile_definitions(calibration_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(calibration_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# End-to-end tests of the command line.
add_test(NAME cli.calibrate
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/calibrate_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.calibrate PROPERTIES TIMEOUT 600)

add_executable(link_tests
  link/keys_test.cc
  link/protocol_test.cc
  link/twin_wire_test.cc
)
target_link_libraries(link_tests PRIVATE whirl::link GTest::gtest_main opencv_core)
target_compile_definitions(link_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(link_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The link against `whirl sim serve` in a child process on loopback (tests/link/*.py, pyzmq from
# Debian's python3-zmq, hence Debian's interpreter): every refusal and the keys; the watchdog
# after a killed or silent client, 20 times each; `whirl train` over the link equals the
# in-process run, and still does after 25 server kills (20 mid-episode, then --resume; 5 between
# episodes, where the learner reconnects).
find_program(WHIRL_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(serve_drawer $<TARGET_FILE:whirl> sim serve --task ${PROJECT_SOURCE_DIR}/assets/tasks/drawer_a.yaml)
add_test(NAME link.conformance
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link/conformance.py
                 --keygen "$<TARGET_FILE:whirl> link keygen" -- ${serve_drawer})
add_test(NAME link.faults.watchdog
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link/faults.py watchdog --repeat 20 -- ${serve_drawer})
add_test(NAME link.train_equals_in_process
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link/faults.py train --kills 0
                 --whirl $<TARGET_FILE:whirl> --task ${PROJECT_SOURCE_DIR}/assets/tasks/drawer_a.yaml)
add_test(NAME link.faults.train
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link/faults.py train --kills 25 --samples 16
                 --whirl $<TARGET_FILE:whirl> --task ${PROJECT_SOURCE_DIR}/assets/tasks/drawer_a.yaml)
# Several robots for one experiment (tests/link/robots.py): one `whirl sim serve` per kitchen, the
# record sorted equals the in-process run's; then one robot killed for good and another killed and
# restarted mid-episode, the learner going on without stopping, the record still equal.
add_test(NAME link.robots.equal
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link/robots.py equal
                 --whirl $<TARGET_FILE:whirl> --tasks-dir ${PROJECT_SOURCE_DIR}/assets/tasks)
add_test(NAME link.robots.faults
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/link/robots.py faults
                 --whirl $<TARGET_FILE:whirl> --tasks-dir ${PROJECT_SOURCE_DIR}/assets/tasks)
set_tests_properties(link.conformance link.faults.watchdog link.train_equals_in_process link.robots.equal
                     link.robots.faults PROPERTIES TIMEOUT 900)
set_tests_properties(link.faults.train PROPERTIES TIMEOUT 1800)
# The bridge on the robot (robot/bridge/, Python): its unit tests, and against its file backend
# the same conformance suite `whirl sim serve` passes, the hello's joints against the simulator's,
# its --self-test and the watchdog faults (robot/bridge/tests/run_conformance.py).
add_test(NAME bridge.unit
         COMMAND ${WHIRL_DEBIAN_PYTHON} -m unittest discover -s ${PROJECT_SOURCE_DIR}/robot/bridge/tests
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME bridge.conformance
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/robot/bridge/tests/run_conformance.py $<TARGET_FILE:whirl>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_executable(live_tests
  live/calibration_capture_test.cc
  live/camera_match_test.cc
)
target_link_libraries(live_tests PRIVATE whirl::live GTest::gtest_main)
target_compile_definitions(live_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(live_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
# A whole live session through the link against the simulated Stretch (tests/live/live_session.py):
# capture, solve, check, scene, record, detect, prior, train for 2 iterations with the operator's
# resets scripted, then Ctrl-C mid-episode and --resume; and the live commands' bad input.
add_test(NAME live.session
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/live/live_session.py
                 --whirl $<TARGET_FILE:whirl> --task ${PROJECT_SOURCE_DIR}/assets/tasks/drawer_a.yaml)
add_test(NAME live.bad_input
         COMMAND ${WHIRL_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/live/live_bad_input.py
                 --whirl $<TARGET_FILE:whirl> --task ${PROJECT_SOURCE_DIR}/assets/tasks/drawer_a.yaml)
set_tests_properties(bridge.conformance live.session live.bad_input PROPERTIES TIMEOUT 900)
add_test(NAME cli.link
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/link_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.link PROPERTIES TIMEOUT 300)

add_executable(twin_tests
  twin/collision_geometry_test.cc
  twin/config_test.cc
  twin/robot_model_test.cc
  twin/scene_test.cc
  twin/screen_test.cc
  twin/screen_brute_force_test.cc
  twin/stretch_ik_test.cc
  twin/stretch_self_collision_test.cc
  twin/trajectory_test.cc
)
target_link_libraries(twin_tests PRIVATE whirl::twin whirl::bullet_collision GTest::gtest_main opencv_core)
target_compile_definitions(twin_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(twin_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
add_test(NAME cli.twin
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/twin_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.twin PROPERTIES TIMEOUT 600)

add_executable(prior_tests
  prior/detections_test.cc
  prior/prior_test.cc
  prior/reach_test.cc
  prior/savitzky_golay_test.cc
)
target_link_libraries(prior_tests PRIVATE whirl::prior GTest::gtest_main opencv_core opencv_imgcodecs)
target_compile_definitions(prior_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(prior_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

add_executable(learner_tests
  learner/agent_agnostic_test.cc
  learner/evaluation_test.cc
  learner/experiment_store_test.cc
  learner/policy_test.cc
  learner/robot_pool_test.cc
  learner/torchscript_encoder_test.cc
  learner/video_encoder_test.cc
  learner/whirl_config_test.cc
  learner/whirl_test.cc
)
target_link_libraries(learner_tests PRIVATE whirl::learner whirl::sim GTest::gtest_main opencv_core opencv_imgcodecs)
target_compile_definitions(learner_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(learner_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
add_executable(sim_tests
  sim/calibration_views_test.cc
  sim/execution_error_test.cc
  sim/human_demo_prior_test.cc
  sim/human_demo_test.cc
  sim/intrinsics_error_test.cc
  sim/kitchen_view_test.cc
  sim/physics_test.cc
  sim/prior_study_test.cc
  sim/prior_trial_test.cc
  sim/rgbd_camera_test.cc
  sim/session_gap_test.cc
  sim/simulated_robot_test.cc
  sim/study_test.cc
  sim/task_test.cc
)
target_link_libraries(sim_tests PRIVATE whirl::sim whirl::bullet GTest::gtest_main opencv_core opencv_imgcodecs)
target_compile_definitions(sim_tests PRIVATE WHIRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
add_test(NAME cli.sim
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sim_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.sim PROPERTIES TIMEOUT 900)
add_test(NAME cli.demo
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/demo_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.demo PROPERTIES TIMEOUT 900)
add_test(NAME cli.train_study
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/train_study_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.train_study PROPERTIES TIMEOUT 900)
add_test(NAME cli.torchscript_encoders
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/torchscript_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.torchscript_encoders PROPERTIES TIMEOUT 900)

# libtorch stays in its own translation unit (see the top-level CMakeLists.txt, "Unity builds").
set_source_files_properties(learner/torchscript_encoder_test.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# --- whirl study on a Slurm cluster (docs/cluster.md): the cells and their merge on counts made
# by hand, and a real single-node Slurm started and stopped by scripts/slurm-start.sh and
# slurm-stop.sh (skipped, 77, when not root).
target_sources(sim_tests PRIVATE sim/study_cells_test.cc)
add_test(NAME cli.study_slurm
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_slurm_cli_test.sh $<TARGET_FILE:whirl>)
set_tests_properties(cli.study_slurm PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# --- end of whirl study on a Slurm cluster
