# vgt::core — the manipulator model, virtual serial kinematics, module kinematics and the
# resolved-rate controller. Plain C++20 with Eigen and nlohmann-json; no Qt.
file(GLOB VGT_BUILTIN_CONFIGS CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/resources/configs/*.json")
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

# Installation for integrators (component "dev": the -dev package). The CMake package files
# (vgtConfig.cmake, the exported vgtTargets) are installed by installer/CMakeLists.txt.
install(TARGETS vgt_core EXPORT vgtTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/vgt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/vgt/version.hpp"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vgt COMPONENT dev)
