# vgt::can_emulator: emulated CiA 402 drives on a Qt SerialBus interface, behind vgt-drive-sim
# and the CAN tests. A test tool, not part of the product: a static library, never installed.
add_library(vgt_can_emulator STATIC
  src/drive_emulator.cpp
  src/emulated_drive.cpp
  src/emulator_bus.cpp
  src/fault_injection.cpp)
add_library(vgt::can_emulator ALIAS vgt_can_emulator)
set_target_properties(vgt_can_emulator PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(vgt_can_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vgt_can_emulator PUBLIC vgt::can vgt::core Qt6::Core Qt6::SerialBus)
target_compile_features(vgt_can_emulator PUBLIC cxx_std_20)
vgt_set_warnings(vgt_can_emulator)
