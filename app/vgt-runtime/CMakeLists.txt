# vgt-runtime: the headless runtime service (docs/distributed.md), with a systemd unit
# (installer/systemd). Built with the DDS layer; Qt Core only, for the CAN backend's bus thread.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core)
add_executable(vgt-runtime main.cpp)
target_link_libraries(vgt-runtime PRIVATE vgt::remote_console vgt::can vgt::core Qt6::Core)
vgt_set_warnings(vgt-runtime)
install(TARGETS vgt-runtime RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
