# URDF export: the generated description read back by liburdfdom (the reference reader, linked
# into this test only) and by check_urdf, and compared with vgt's own forward kinematics.
find_package(urdfdom REQUIRED)
find_program(VGT_CHECK_URDF check_urdf REQUIRED)
add_executable(vgt_urdf_tests test_urdf_export.cpp test_urdf_cli.cpp)
target_include_directories(vgt_urdf_tests SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(vgt_urdf_tests PRIVATE vgt::core ${urdfdom_LIBRARIES} GTest::gtest GTest::gtest_main)
target_compile_definitions(vgt_urdf_tests PRIVATE VGT_SIM_PATH="$<TARGET_FILE:vgt-sim>"
                           VGT_CHECK_URDF_PATH="${VGT_CHECK_URDF}")
target_include_directories(vgt_urdf_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
add_dependencies(vgt_urdf_tests vgt-sim)
vgt_set_warnings(vgt_urdf_tests)
gtest_discover_tests(vgt_urdf_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "urdf")
