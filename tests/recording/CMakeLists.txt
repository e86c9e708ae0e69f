# Recording tests: the MCAP writer and reader (test_mcap_*.cpp) and the session recorder and
# its reader (test_session_*.cpp). Plain C++, no Qt. Files written here are also read by the
# MCAP project's reference reader (mcap_reference/, @mcap/core on Node.js) where Node is found.
find_package(Threads REQUIRED)
file(GLOB VGT_MCAP_TEST_SOURCES CONFIGURE_DEPENDS test_mcap_*.cpp)
add_executable(vgt_mcap_tests ${VGT_MCAP_TEST_SOURCES})
target_link_libraries(vgt_mcap_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main Threads::Threads
                      nlohmann_json::nlohmann_json)
target_compile_definitions(vgt_mcap_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The CRC test checks the core's private record layout helpers (core/src/recording/).
target_include_directories(vgt_mcap_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
vgt_set_warnings(vgt_mcap_tests)
gtest_discover_tests(vgt_mcap_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "recording")

# The MCAP project's reference reader (@mcap/core on Node.js), for tests that check files
# independently of McapReader. Its Node project is copied into the build tree and installed
# there by the test "mcap_reference.install" (npm ci, from the committed package-lock.json),
# the setup of the fixture "mcap_reference". A test that reads files with it:
#   vgt_use_mcap_reference(<target>)   compile definitions for mcap_reference/reference_reader.hpp
#   gtest_discover_tests(<target> ... PROPERTIES FIXTURES_REQUIRED mcap_reference ...)
# VGT_MCAP_REFERENCE_DIR is the installed project (summarize.mjs and node_modules), empty when
# node or npm was not found at configure time; the fixture then only says so and the tests
# using reference_reader.hpp skip.
find_program(VGT_NODE_EXECUTABLE NAMES node nodejs)
find_program(VGT_NPM_EXECUTABLE NAMES npm)
set(reference_source "${CMAKE_CURRENT_SOURCE_DIR}/mcap_reference")
if(VGT_NODE_EXECUTABLE AND VGT_NPM_EXECUTABLE)
  set(VGT_MCAP_REFERENCE_DIR "${CMAKE_CURRENT_BINARY_DIR}/mcap_reference" CACHE INTERNAL
      "The installed MCAP reference reader (summarize.mjs, node_modules)")
  foreach(f package.json package-lock.json summarize.mjs)
    configure_file("${reference_source}/${f}" "${VGT_MCAP_REFERENCE_DIR}/${f}" COPYONLY)
  endforeach()
  add_test(NAME mcap_reference.install
           COMMAND ${VGT_NPM_EXECUTABLE} ci --no-audit --no-fund --prefer-offline
           WORKING_DIRECTORY "${VGT_MCAP_REFERENCE_DIR}")
  set_tests_properties(mcap_reference.install PROPERTIES TIMEOUT 300)
else()
  set(VGT_MCAP_REFERENCE_DIR "" CACHE INTERNAL "The installed MCAP reference reader")
  message(STATUS "MCAP reference reader: node or npm not found; the reference tests will skip")
  add_test(NAME mcap_reference.install COMMAND ${CMAKE_COMMAND} -E echo
           "MCAP reference reader: node or npm not found at configure time; the reference tests skip")
endif()
set_tests_properties(mcap_reference.install PROPERTIES FIXTURES_SETUP mcap_reference LABELS "recording")

function(vgt_use_mcap_reference target)
  target_include_directories(${target} PRIVATE "${PROJECT_SOURCE_DIR}/tests/recording/mcap_reference")
  if(VGT_MCAP_REFERENCE_DIR)
    target_compile_definitions(${target} PRIVATE VGT_NODE_EXECUTABLE="${VGT_NODE_EXECUTABLE}"
                               VGT_MCAP_REFERENCE_DIR="${VGT_MCAP_REFERENCE_DIR}")
  endif()
endfunction()

add_executable(vgt_mcap_reference_tests mcap_reference/test_mcap_reference.cpp)
target_link_libraries(vgt_mcap_reference_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_include_directories(vgt_mcap_reference_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
vgt_use_mcap_reference(vgt_mcap_reference_tests)
vgt_set_warnings(vgt_mcap_reference_tests)
gtest_discover_tests(vgt_mcap_reference_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "recording" FIXTURES_REQUIRED mcap_reference)

# The session recorder's own tests: no Node needed. Its reference-reader test is a target of
# its own, so that only it waits for (and depends on) the reader's installation.
file(GLOB VGT_SESSION_TEST_SOURCES CONFIGURE_DEPENDS test_session_*.cpp)
list(FILTER VGT_SESSION_TEST_SOURCES EXCLUDE REGEX "test_session_reference\\.cpp$")
add_executable(vgt_session_reference_tests test_session_reference.cpp)
target_link_libraries(vgt_session_reference_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main
                      Threads::Threads nlohmann_json::nlohmann_json)
target_compile_definitions(vgt_session_reference_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vgt_use_mcap_reference(vgt_session_reference_tests)
vgt_set_warnings(vgt_session_reference_tests)
gtest_discover_tests(vgt_session_reference_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "recording" FIXTURES_REQUIRED mcap_reference)
if(VGT_SESSION_TEST_SOURCES)
  add_executable(vgt_session_recording_tests ${VGT_SESSION_TEST_SOURCES})
  target_link_libraries(vgt_session_recording_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main
                        Threads::Threads nlohmann_json::nlohmann_json)
  target_compile_definitions(vgt_session_recording_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  vgt_set_warnings(vgt_session_recording_tests)
  # One label ("session-recording", which `ctest -L recording` matches too): a list of labels
  # does not survive gtest_discover_tests' PROPERTIES. The tsan test preset selects it.
  gtest_discover_tests(vgt_session_recording_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "session-recording")
endif()

# `vgt-sim jog --mcap` and `vgt-sim export`, end to end through the built program, with the
# file checked by the reference reader (here rather than in tests/cli: the fixture is here).
# Label "cli-recording": `ctest -L cli` and `ctest -L recording` both select it.
if(TARGET vgt-sim)
  add_executable(vgt_sim_recording_tests cli_vgt_sim_recording.cpp)
  target_link_libraries(vgt_sim_recording_tests PRIVATE vgt::core GTest::gtest GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(vgt_sim_recording_tests PRIVATE VGT_SIM_PATH="$<TARGET_FILE:vgt-sim>")
  target_include_directories(vgt_sim_recording_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
  add_dependencies(vgt_sim_recording_tests vgt-sim)
  vgt_use_mcap_reference(vgt_sim_recording_tests)
  vgt_set_warnings(vgt_sim_recording_tests)
  gtest_discover_tests(vgt_sim_recording_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "cli-recording" FIXTURES_REQUIRED mcap_reference)
endif()
