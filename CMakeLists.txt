cmake_minimum_required(VERSION 3.25)

# The one place the version is set; everything else (--version, the About box, the packages)
# reads it from here through the generated vgt/version.hpp.
project(vgt
  VERSION 0.1.0
  DESCRIPTION "Operator console and kinematics core for variable-geometry-truss manipulators"
  HOMEPAGE_URL "https://example.invalid/vgt"
  LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VGT_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(VGT_BUILD_GUI "Build the Qt operator console and the Qt-based backends" ON)
option(VGT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VGT_BUILD_BENCH "Build the Google Benchmark programs in tests/bench" ON)
option(VGT_BUILD_DDS "Build the DDS layer (core/dds, ROS 2-compatible topics) when Cyclone DDS is found" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(VgtWarnings)
include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(core)
if(VGT_BUILD_DDS)
  find_package(CycloneDDS QUIET)
  if(CycloneDDS_FOUND)
    add_subdirectory(core/dds)
  else()
    message(STATUS "Cyclone DDS not found (cyclonedds-dev, cyclonedds-tools): core/dds is not built")
  endif()
endif()
if(VGT_BUILD_GUI)
  find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets SerialBus)
  # The CAN backend (CANopen/CiA 402 over Qt SerialBus) is the one part of the core that needs Qt.
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/core/can/CMakeLists.txt")
    add_subdirectory(core/can)
  endif()
  add_subdirectory(widgets)
endif()
add_subdirectory(app)

if(VGT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

add_subdirectory(installer)
