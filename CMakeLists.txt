cmake_minimum_required(VERSION 3.25)
project(whirl VERSION 0.1.0 LANGUAGES C CXX)  # C: FindMPI, for VTK under PCL

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WHIRL_BUILD_TESTS "Build the ctest suite" ON)
option(WHIRL_BUILD_BENCHMARKS "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)

# Unity builds: each target's sources compiled in batches of 6, so that the headers every file
# includes (Eigen, OpenCV, nlohmann-json, gtest) are parsed once per batch, not once per file; the
# sources stay cut along their phases. The few files with PCL, Ceres or libtorch stay alone
# (SKIP_UNITY_BUILD_INCLUSION in their CMakeLists), so that no batch carries those headers.
# -DCMAKE_UNITY_BUILD=OFF builds file by file (as a developer editing one file may prefer).
set(CMAKE_UNITY_BUILD ON CACHE BOOL "Compile each target's sources in batches")
set(CMAKE_UNITY_BUILD_BATCH_SIZE 6)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d photo)
find_package(Ceres 2 REQUIRED)
find_package(apriltag REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# VTK (pulled in by PCL io) links MPI::MPI_C without finding it itself (Debian 12).
find_package(MPI COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io filters kdtree search)
find_package(urdfdom REQUIRED)
find_package(assimp REQUIRED)
# libtorch (Debian's libtorch-dev), for the learner's policies and TorchScript encoders only.
find_package(Torch REQUIRED PATHS /usr/lib/x86_64-linux-gnu/cmake/Torch)

# Debian's BulletConfig.cmake gives relative paths; the double-precision build matches Eigen's
# doubles. Imported targets keep the flags in one place: bullet_collision (GJK, convex hulls) for
# the twin, bullet (with the dynamics) for the simulator alone.
add_library(whirl_bullet_collision INTERFACE)
target_include_directories(whirl_bullet_collision SYSTEM INTERFACE /usr/include/bullet)
target_compile_definitions(whirl_bullet_collision INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(whirl_bullet_collision INTERFACE BulletCollision-float64 LinearMath-float64)
add_library(whirl::bullet_collision ALIAS whirl_bullet_collision)
add_library(whirl_bullet INTERFACE)
target_link_libraries(whirl_bullet INTERFACE BulletDynamics-float64 whirl_bullet_collision)
add_library(whirl::bullet ALIAS whirl_bullet)

add_subdirectory(common)
add_subdirectory(calibration)
add_subdirectory(twin)
add_subdirectory(link)
add_subdirectory(live)
add_subdirectory(prior)
add_subdirectory(learner)
add_subdirectory(sim)
add_subdirectory(apps)

if(WHIRL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(WHIRL_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
