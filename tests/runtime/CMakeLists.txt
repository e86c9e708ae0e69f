# Controller runtime and simulated backend tests: plain C++, no Qt. They run in virtual time
# (the loop is stepped by the test) except for the threaded smoke tests; all of them also run
# under ThreadSanitizer (the tsan preset selects the "runtime" label).
find_package(Threads REQUIRED)
file(GLOB VGT_RUNTIME_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(vgt_runtime_tests ${VGT_RUNTIME_TEST_SOURCES})
target_link_libraries(vgt_runtime_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main Threads::Threads
                      nlohmann_json::nlohmann_json)
target_compile_definitions(vgt_runtime_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vgt_set_warnings(vgt_runtime_tests)
gtest_discover_tests(vgt_runtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "runtime")
