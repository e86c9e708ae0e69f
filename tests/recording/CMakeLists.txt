# Recording tests: the MCAP writer and reader (test_mcap_*.cpp) and the session recorder and
# its reader (test_session_*.cpp). Plain C++, no Qt. Files written here are also read by the
# MCAP project's reference reader (mcap_reference/, @mcap/core on Node.js) where Node is found.
find_package(Threads REQUIRED)
file(GLOB VGT_MCAP_TEST_SOURCES CONFIGURE_DEPENDS test_mcap_*.cpp)
add_executable(vgt_mcap_tests ${VGT_MCAP_TEST_SOURCES})
target_link_libraries(vgt_mcap_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main Threads::Threads
                      nlohmann_json::nlohmann_json)
target_compile_definitions(vgt_mcap_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vgt_set_warnings(vgt_mcap_tests)
gtest_discover_tests(vgt_mcap_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "recording")

file(GLOB VGT_SESSION_TEST_SOURCES CONFIGURE_DEPENDS test_session_*.cpp)
if(VGT_SESSION_TEST_SOURCES)
  add_executable(vgt_session_recording_tests ${VGT_SESSION_TEST_SOURCES})
  target_link_libraries(vgt_session_recording_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main
                        Threads::Threads nlohmann_json::nlohmann_json)
  target_compile_definitions(vgt_session_recording_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  vgt_set_warnings(vgt_session_recording_tests)
  gtest_discover_tests(vgt_session_recording_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "recording")
endif()
