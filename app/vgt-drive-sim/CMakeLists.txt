# vgt-drive-sim: emulated CiA 402 drives (one CANopen node per actuator) on a Qt SerialBus
# interface, so that the CAN backend runs end to end without hardware.
add_executable(vgt-drive-sim main.cpp)
target_link_libraries(vgt-drive-sim PRIVATE vgt::can_emulator vgt::can vgt::core Qt6::Core)
vgt_set_warnings(vgt-drive-sim)
install(TARGETS vgt-drive-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
