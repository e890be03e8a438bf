# The rule of docs/architecture.md, checked rather than hoped: the modules that run beside a real
# robot (common, calibration, twin, link, live, prior, learner) never include the simulator, and their targets
# never link it, nor Bullet's dynamics. Run by ctest (structure.module_rule):
#   cmake -DSOURCE_DIR=<repo> -DLINKS_FILE=<build>/module_links.txt -P check_module_rule.cmake
# LINKS_FILE holds, per line, "<target>: <its link libraries and interface link libraries>",
# written at configure time by tests/CMakeLists.txt. Exits non-zero naming every file and line,
# or every target and the path by which it reaches the simulator.

cmake_minimum_required(VERSION 3.25)  # IN_LIST and the policies of the project

set(real_modules common calibration twin link live prior learner)
set(real_targets whirl_common whirl_calibration whirl_twin whirl_link whirl_live whirl_prior whirl_learner)
# What only the simulator may use: its own headers and Bullet's dynamics.
set(forbidden_include_regex "#[ \t]*include[ \t]*[<\"]([^>\"]*/)?(whirl/sim/|sim/include/|BulletDynamics/|btBulletDynamicsCommon)")
set(forbidden_targets whirl_sim whirl::sim whirl_bullet whirl::bullet BulletDynamics-float64 BulletDynamics)

set(failures "")

# 1. Includes.
foreach(module IN LISTS real_modules)
  if(NOT IS_DIRECTORY "${SOURCE_DIR}/${module}")
    continue()
  endif()
  file(GLOB_RECURSE files "${SOURCE_DIR}/${module}/*.h" "${SOURCE_DIR}/${module}/*.cc")
  foreach(file IN LISTS files)
    file(STRINGS "${file}" lines REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS lines)
      if(line MATCHES "${forbidden_include_regex}")
        file(RELATIVE_PATH rel "${SOURCE_DIR}" "${file}")
        string(APPEND failures "${rel}: includes the simulator: ${line}\n")
      endif()
    endforeach()
  endforeach()
endforeach()

# 2. Links: the closure of each real target's link libraries over the targets of LINKS_FILE.
if(NOT EXISTS "${LINKS_FILE}")
  message(FATAL_ERROR "${LINKS_FILE}: missing (configure the build first)")
endif()
file(STRINGS "${LINKS_FILE}" link_lines)
set(known "")
foreach(line IN LISTS link_lines)
  if(line MATCHES "^([^:]+): ?(.*)$")
    set(target "${CMAKE_MATCH_1}")
    # $<LINK_ONLY:x> (a static library's private dependencies) still links x.
    string(REGEX REPLACE "\\$<LINK_ONLY:([^>]*)>" "\\1" deps "${CMAKE_MATCH_2}")
    string(REPLACE ";" " " deps "${deps}")
    separate_arguments(deps UNIX_COMMAND "${deps}")
    list(REMOVE_DUPLICATES deps)
    set(links_${target} ${deps})
    list(APPEND known ${target})
  endif()
endforeach()
foreach(target IN LISTS real_targets)
  if(NOT target IN_LIST known)
    continue()  # a module not built (yet)
  endif()
  set(queue ${target})
  set(seen ${target})
  set(via_${target} "${target}")
  while(queue)
    list(POP_FRONT queue current)
    foreach(dep IN LISTS links_${current})
      string(REGEX REPLACE "^whirl::" "whirl_" dep_target "${dep}")
      if(dep IN_LIST forbidden_targets OR dep_target IN_LIST forbidden_targets)
        string(APPEND failures "${target} links the simulator: ${via_${current}} -> ${dep}\n")
        continue()
      endif()
      if(dep_target IN_LIST known AND NOT dep_target IN_LIST seen)
        list(APPEND seen ${dep_target})
        list(APPEND queue ${dep_target})
        set(via_${dep_target} "${via_${current}} -> ${dep_target}")
      endif()
    endforeach()
  endwhile()
endforeach()

if(failures)
  message(FATAL_ERROR "the real-robot modules reach the simulator (docs/architecture.md):\n${failures}")
endif()
list(LENGTH known n_targets)
message(STATUS "module rule holds: ${real_modules} include no simulator header; "
               "${n_targets} targets checked, none of ${real_targets} links whirl_sim or Bullet's dynamics")
