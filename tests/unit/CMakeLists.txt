# Core kinematics and configuration tests: plain C++, no Qt.
file(GLOB VGT_UNIT_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(vgt_core_tests ${VGT_UNIT_TEST_SOURCES})
target_link_libraries(vgt_core_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main)
# Tests of private headers (sincos.hpp, controller/task_spectrum.hpp).
target_include_directories(vgt_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(vgt_core_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vgt_set_warnings(vgt_core_tests)
gtest_discover_tests(vgt_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "core")
