# Core kinematics and configuration tests: plain C++, no Qt.
file(GLOB VGT_UNIT_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(vgt_core_tests ${VGT_UNIT_TEST_SOURCES})
target_link_libraries(vgt_core_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main)
target_compile_definitions(vgt_core_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vgt_set_warnings(vgt_core_tests)
gtest_discover_tests(vgt_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "core")
