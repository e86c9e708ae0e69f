# CANopen backend and drive emulator tests, over Qt's virtualcan. Each test process gets its
# own virtualcan port (see can_test_support.cpp), so they never share a bus; ctest runs them one at
# a time all the same (RUN_SERIAL, below).
file(GLOB VGT_CAN_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(vgt_can_tests ${VGT_CAN_TEST_SOURCES})
target_link_libraries(vgt_can_tests PRIVATE vgt::can_emulator vgt::can vgt::core GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(vgt_can_tests PRIVATE VGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET vgt-drive-sim)
  add_dependencies(vgt_can_tests vgt-drive-sim)
  target_compile_definitions(vgt_can_tests PRIVATE VGT_DRIVE_SIM="$<TARGET_FILE:vgt-drive-sim>")
endif()
# The jog through vgt-drive-sim runs vgt-sim as a user does (test_jog_through_drives.cpp).
add_dependencies(vgt_can_tests vgt-sim)
target_compile_definitions(vgt_can_tests PRIVATE VGT_SIM_PATH="$<TARGET_FILE:vgt-sim>")
vgt_set_warnings(vgt_can_tests)
# Qt and GLib are not built with TSan: tsan.supp names the reports that run through their
# internals only. The timing bounds of the tests widen by kTimingSlack (can_test_support.hpp).
# (One value per property: gtest_discover_tests splits lists.)
set(VGT_CAN_TSAN_ENV "TSAN_OPTIONS=unset:")
set(VGT_CAN_TEST_FILTER "*")
if(CMAKE_CXX_FLAGS MATCHES "sanitize=thread")
  # The tests that run vgt-drive-sim and vgt-sim as child processes (QProcess) are left out:
  # forking the test process corrupts TSan's view of the parent's mutexes (reports on accesses
  # made under one and the same std::mutex). The master's threads are covered by the rest.
  set(VGT_CAN_TEST_FILTER "-DriveSimProcess.*:JogThroughDrives.*")
  target_compile_definitions(vgt_can_tests PRIVATE VGT_TSAN_BUILD=1)
  set(VGT_CAN_TSAN_ENV "TSAN_OPTIONS=set:halt_on_error=1:second_deadlock_stack=1:history_size=4:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/tsan.supp")
endif()
if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
  target_compile_definitions(vgt_can_tests PRIVATE VGT_ASAN_BUILD=1)
endif()
# One at a time (RUN_SERIAL): most run a runtime at 250 Hz against emulated drives on the wall
# clock, and two of them beside each other on a 2-core machine can starve one of its feedback
# for the 20 ms the runtime tolerates (a "feedback missing" fault that is the machine's, not the
# code's).
gtest_discover_tests(vgt_can_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${VGT_CAN_TEST_FILTER}"
  PROPERTIES LABELS "can" TIMEOUT 120 RUN_SERIAL TRUE ENVIRONMENT "QT_QPA_PLATFORM=offscreen" ENVIRONMENT_MODIFICATION "${VGT_CAN_TSAN_ENV}")
