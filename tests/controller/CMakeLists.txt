# Controller tests: plain C++, no Qt. (The jog subcommand of vgt-sim is tested in tests/cli.)
file(GLOB VGT_CONTROLLER_TEST_SOURCES CONFIGURE_DEPENDS test_*.cpp)
add_executable(vgt_controller_tests ${VGT_CONTROLLER_TEST_SOURCES})
target_compile_definitions(vgt_controller_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vgt_controller_tests PRIVATE vgt::core nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
# Tests of private headers (sincos.hpp, controller/task_spectrum.hpp).
target_include_directories(vgt_controller_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
vgt_set_warnings(vgt_controller_tests)
gtest_discover_tests(vgt_controller_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "controller")

# Tools for docs/paper-run.md (not tests): a stand-alone runner of the jog subcommand, the
# independent feasible-travel search, and the PNG plot of joints against their limits. No test
# runs them, so the sanitizer builds leave them out.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  return()
endif()
add_executable(vgt-jog tools/jog_main.cpp)
target_link_libraries(vgt-jog PRIVATE vgt_sim_cli vgt::core nlohmann_json::nlohmann_json)
vgt_set_warnings(vgt-jog)

add_executable(vgt-feasible-travel tools/feasible_travel.cpp)
target_link_libraries(vgt-feasible-travel PRIVATE vgt::core)
vgt_set_warnings(vgt-feasible-travel)

# The plot tool draws with QPainter; built only where Qt 6 Gui is installed.
find_package(Qt6 6.4 QUIET COMPONENTS Gui)
if(Qt6Gui_FOUND)
  add_executable(vgt-plot-joints tools/plot_joints.cpp)
  target_link_libraries(vgt-plot-joints PRIVATE vgt::core Qt6::Gui)
  vgt_set_warnings(vgt-plot-joints)
endif()
