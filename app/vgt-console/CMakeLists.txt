# vgt-console: the operator console. The start-up and the main window live in a small library
# (vgt_console_app) so that tests/gui can drive exactly what the program runs.
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets SerialBus)
add_library(vgt_console_app STATIC
  start_options.cpp start_options.hpp session.cpp session.hpp start_dialog.cpp start_dialog.hpp
  main_window.cpp main_window.hpp self_test.cpp self_test.hpp self_test_report.cpp
  self_test_report.hpp console_app.cpp console_app.hpp)
set_target_properties(vgt_console_app PROPERTIES AUTOMOC ON)
target_include_directories(vgt_console_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# vgt::can: the "can" backend, registered at startup and created by name like "sim".
target_link_libraries(vgt_console_app PUBLIC vgt::widgets vgt::core vgt::remote_console Qt6::Widgets
                      PRIVATE vgt::can Qt6::SerialBus)
vgt_set_warnings(vgt_console_app)

add_executable(vgt-console main.cpp)
target_link_libraries(vgt-console PRIVATE vgt_console_app)
vgt_set_warnings(vgt-console)
install(TARGETS vgt-console RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
