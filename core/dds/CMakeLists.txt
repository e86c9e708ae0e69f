# vgt::dds — the runtime on a DDS domain (Eclipse Cyclone DDS, its C API: Debian 12 has no
# cyclonedds-cxx): the participant and its loopback configuration, and the state on ROS 2
# topics with ROS 2's own types. Plain C++, no Qt. docs/distributed.md.
#
# The types are generated from idl/ by Cyclone's idlc at build time (C sources, into the build
# tree) and make a library of their own, vgt_dds_types, that a reader written from the IDL
# alone links without the publisher (tests/dds's subscriber does).
enable_language(C)
find_package(Threads REQUIRED)

set(VGT_DDS_IDL
  idl/builtin_interfaces.idl idl/std_msgs.idl idl/sensor_msgs.idl idl/geometry_msgs.idl
  idl/vgt_msgs.idl idl/vgt_console.idl)
# ROS 2's messages are final (XCDR1, no member headers), which is what rmw_cyclonedds writes.
idlc_generate(TARGET vgt_dds_idl FILES ${VGT_DDS_IDL} DEFAULT_EXTENSIBILITY final
              INCLUDES "${CMAKE_CURRENT_SOURCE_DIR}/idl")
add_library(vgt_dds_types STATIC)
add_library(vgt::dds_types ALIAS vgt_dds_types)
set_target_properties(vgt_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The generated sources are the interface library's INTERFACE sources: linked privately, they
# are compiled here only, and the generated headers' folder is published by hand.
target_link_libraries(vgt_dds_types PRIVATE vgt_dds_idl PUBLIC CycloneDDS::ddsc)
# SYSTEM: generated code, not ours to lint or warn about.
target_include_directories(vgt_dds_types SYSTEM PUBLIC "${CMAKE_CURRENT_BINARY_DIR}")

add_library(vgt_dds src/participant.cpp src/ros_topics.cpp src/security.cpp)
add_library(vgt::dds ALIAS vgt_dds)
set_target_properties(vgt_dds PROPERTIES EXPORT_NAME dds OUTPUT_NAME vgt-dds POSITION_INDEPENDENT_CODE ON)
target_include_directories(vgt_dds PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The recorder's names for the backend states (core/src/recording/session_codec.hpp) are the
# core's own header, not installed.
target_include_directories(vgt_dds PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(vgt_dds PUBLIC vgt::core CycloneDDS::ddsc PRIVATE vgt_dds_types
                      nlohmann_json::nlohmann_json)
target_compile_features(vgt_dds PUBLIC cxx_std_20)
vgt_set_warnings(vgt_dds)
