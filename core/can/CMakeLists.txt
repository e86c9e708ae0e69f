# vgt::can — the CANopen (CiA 301 / CiA 402) master that implements vgt::Backend over Qt
# SerialBus. It is the one part of the core that needs Qt, so it is its own target and is built
# only with VGT_BUILD_GUI. The drive emulator behind vgt-drive-sim and the CAN tests is a library
# of its own (emulator/), outside the product.
file(GLOB VGT_CAN_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(vgt_can ${VGT_CAN_SOURCES})
add_library(vgt::can ALIAS vgt_can)
set_target_properties(vgt_can PROPERTIES EXPORT_NAME can OUTPUT_NAME vgt-can POSITION_INDEPENDENT_CODE ON)
target_include_directories(vgt_can PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vgt_can PUBLIC vgt::core Qt6::Core Qt6::SerialBus PRIVATE nlohmann_json::nlohmann_json)
# The core's JSON reader (core/src/json_reader.hpp) is private to the sources, not installed.
target_include_directories(vgt_can PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_features(vgt_can PUBLIC cxx_std_20)
vgt_set_warnings(vgt_can)

add_subdirectory(emulator)
