# vgt::core — the manipulator model, virtual serial kinematics, module kinematics and the
# resolved-rate controller. Plain C++20 with Eigen and nlohmann-json; no Qt.
file(GLOB VGT_BUILTIN_CONFIGS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/resources/configs/*.json"
     "${PROJECT_SOURCE_DIR}/resources/configs/obstacles/*.json")
set(VGT_BUILTIN_CPP "${CMAKE_CURRENT_BINARY_DIR}/builtin_configs.cpp")
add_custom_command(
  OUTPUT "${VGT_BUILTIN_CPP}"
  COMMAND ${CMAKE_COMMAND} -DOUT=${VGT_BUILTIN_CPP} -DCONFIG_DIR=${PROJECT_SOURCE_DIR}/resources/configs
          -P "${PROJECT_SOURCE_DIR}/cmake/EmbedConfigs.cmake"
  DEPENDS ${VGT_BUILTIN_CONFIGS} "${PROJECT_SOURCE_DIR}/cmake/EmbedConfigs.cmake"
  COMMENT "Embedding built-in manipulator descriptions")

configure_file(version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/vgt/version.hpp" @ONLY)

# Everything under src/ is Qt-free and belongs to vgt::core; the Qt-based CAN backend lives in
# core/can/ as its own target.
file(GLOB_RECURSE VGT_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(vgt_core ${VGT_CORE_SOURCES} "${VGT_BUILTIN_CPP}")
add_library(vgt::core ALIAS vgt_core)
set_target_properties(vgt_core PROPERTIES EXPORT_NAME core OUTPUT_NAME vgt-core POSITION_INDEPENDENT_CODE ON)
target_include_directories(vgt_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers (the controller's components and workspace, sincos) live next to the sources
# and are not installed.
target_include_directories(vgt_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(Threads REQUIRED)
target_link_libraries(vgt_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(vgt_core PUBLIC cxx_std_20)
vgt_set_warnings(vgt_core)

# The public API, installed for integrators (component "dev": the -dev package): the
# manipulator model and its elements, configuration loading, the resolved-rate controller, the
# runtime with its control laws and backends, and the words they share (Result, StepStatus,
# ControlFrame). Any other header under include/ is the core's own and is not installed. The
# CMake package files (vgtConfig.cmake, the exported vgtTargets) are installed by
# installer/CMakeLists.txt; tests/consumer builds a project against the installed package and
# compiles every installed header on its own.
target_sources(vgt_core PUBLIC
  FILE_SET HEADERS
  BASE_DIRS include "${CMAKE_CURRENT_BINARY_DIR}/include"
  FILES
    "${CMAKE_CURRENT_BINARY_DIR}/include/vgt/version.hpp"
    include/vgt/types.hpp
    include/vgt/result.hpp
    include/vgt/step_status.hpp
    include/vgt/frame.hpp
    include/vgt/chain_step.hpp
    include/vgt/virtual_chain.hpp
    include/vgt/element.hpp
    include/vgt/elements/double_octahedral_module.hpp
    include/vgt/elements/planar_truss_module.hpp
    include/vgt/elements/serial_joint.hpp
    include/vgt/manipulator.hpp
    include/vgt/urdf_export.hpp
    include/vgt/config.hpp
    include/vgt/controller/controller.hpp
    include/vgt/controller/resolved_rate_controller.hpp
    include/vgt/controller/settings.hpp
    include/vgt/controller/obstacle_file.hpp
    include/vgt/controller/clearance.hpp
    include/vgt/hardware/backend.hpp
    include/vgt/hardware/actuator_servo.hpp
    include/vgt/hardware/sim_backend.hpp
    include/vgt/runtime/clock.hpp
    include/vgt/runtime/control_law.hpp
    include/vgt/runtime/resolved_rate_law.hpp
    include/vgt/runtime/program.hpp
    include/vgt/runtime/runtime_config.hpp
    include/vgt/runtime/mode_machine.hpp
    include/vgt/runtime/loop_statistics.hpp
    include/vgt/runtime/program_player.hpp
    include/vgt/runtime/safety_supervisor.hpp
    include/vgt/runtime/clearance_guard.hpp
    include/vgt/runtime/runtime.hpp
    include/vgt/runtime/backend_registry.hpp
    include/vgt/recording/mcap.hpp
    include/vgt/recording/session_recorder.hpp
    include/vgt/recording/session_recording.hpp)
# Not part of the API: headers that a public header still includes for its private members,
# installed at their include path only so that it compiles. Each leaves this list when the
# public header stops including it: runtime.hpp holds its lock-free buffers by value, and
# recording/session_recorder.hpp its rings.
target_sources(vgt_core PUBLIC
  FILE_SET internal_headers TYPE HEADERS
  BASE_DIRS include
  FILES
    include/vgt/runtime/lockfree.hpp)
install(TARGETS vgt_core EXPORT vgtTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
  FILE_SET internal_headers DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
