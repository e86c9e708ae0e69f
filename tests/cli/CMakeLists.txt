# Tests of the vgt-sim command line: end to end, running the built program (test_vgt_sim.cpp),
# and in process, linking its subcommands' library vgt_sim_cli (test_jog_cli.cpp).
add_executable(vgt_cli_tests test_vgt_sim.cpp test_vgt_sim_clearance.cpp test_jog_cli.cpp test_jog_cell.cpp)
target_compile_definitions(vgt_cli_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vgt_cli_tests PRIVATE vgt_sim_cli vgt::core nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(vgt_cli_tests PRIVATE VGT_SIM_PATH="$<TARGET_FILE:vgt-sim>")
add_dependencies(vgt_cli_tests vgt-sim)
vgt_set_warnings(vgt_cli_tests)
gtest_discover_tests(vgt_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "cli")

# vgt-drive-sim is built with Qt (VGT_BUILD_GUI) only; so are the tests of its command line.
if(VGT_BUILD_GUI AND TARGET vgt-drive-sim)
  add_executable(vgt_drive_sim_cli_tests test_vgt_drive_sim.cpp)
  target_link_libraries(vgt_drive_sim_cli_tests PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(vgt_drive_sim_cli_tests PRIVATE VGT_DRIVE_SIM_PATH="$<TARGET_FILE:vgt-drive-sim>")
  add_dependencies(vgt_drive_sim_cli_tests vgt-drive-sim)
  vgt_set_warnings(vgt_drive_sim_cli_tests)
  gtest_discover_tests(vgt_drive_sim_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "cli")
endif()
