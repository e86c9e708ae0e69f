# The DDS layer over loopback: the runtime's ROS 2 topics read by a subscriber in another
# process. Each test process sets CYCLONEDDS_URI to the loopback configuration and takes a DDS
# domain of its own (from its pid), so that tests running in parallel stay apart.
find_package(Threads REQUIRED)

# The subscriber: the generated types and Cyclone only, none of the publisher's code.
add_executable(vgt_dds_echo ros_echo.cpp)
target_link_libraries(vgt_dds_echo PRIVATE vgt::dds_types)
vgt_set_warnings(vgt_dds_echo)

add_executable(vgt_dds_tests test_ros_topics.cpp)
target_link_libraries(vgt_dds_tests PRIVATE vgt::dds vgt::core GTest::gtest GTest::gtest_main
                      Threads::Threads)
target_include_directories(vgt_dds_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_compile_definitions(vgt_dds_tests PRIVATE VGT_DDS_ECHO="$<TARGET_FILE:vgt_dds_echo>")
add_dependencies(vgt_dds_tests vgt_dds_echo)
vgt_set_warnings(vgt_dds_tests)
gtest_discover_tests(vgt_dds_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "dds")

# DDS Security: a PKI made with the openssl command line at test time, a secure writer here and
# readers in another process (vgt_dds_listen, configured by CYCLONEDDS_URI alone).
add_executable(vgt_dds_listen listen.cpp)
target_link_libraries(vgt_dds_listen PRIVATE vgt::dds_types)
vgt_set_warnings(vgt_dds_listen)

add_executable(vgt_dds_security_tests test_dds_security.cpp)
target_link_libraries(vgt_dds_security_tests PRIVATE vgt::dds vgt::dds_types GTest::gtest
                      GTest::gtest_main Threads::Threads)
target_include_directories(vgt_dds_security_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
target_compile_definitions(vgt_dds_security_tests
                           PRIVATE VGT_DDS_LISTEN="$<TARGET_FILE:vgt_dds_listen>")
add_dependencies(vgt_dds_security_tests vgt_dds_listen)
vgt_set_warnings(vgt_dds_security_tests)
gtest_discover_tests(vgt_dds_security_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "dds")

# Distributed operation: vgt-runtime and consoles in separate processes over loopback.
if(TARGET vgt::remote_console AND TARGET vgt-runtime)
  add_executable(vgt_remote_jogger remote_jogger.cpp)
  target_link_libraries(vgt_remote_jogger PRIVATE vgt::remote_console)
  vgt_set_warnings(vgt_remote_jogger)

  add_executable(vgt_remote_tests test_remote_console.cpp)
  target_link_libraries(vgt_remote_tests PRIVATE vgt::remote_console vgt::dds_types vgt::core GTest::gtest
                        GTest::gtest_main Threads::Threads)
  target_compile_definitions(vgt_remote_tests PRIVATE VGT_RUNTIME="$<TARGET_FILE:vgt-runtime>"
                             VGT_REMOTE_JOGGER="$<TARGET_FILE:vgt_remote_jogger>")
  add_dependencies(vgt_remote_tests vgt-runtime vgt_remote_jogger)
  vgt_set_warnings(vgt_remote_tests)
  gtest_discover_tests(vgt_remote_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "dds"
                       TIMEOUT 120)

  # The protocol's encoding and the authority's rules, in one process; FakeConsole is the GUI
  # tests' recording ConsoleBackend (Qt-free).
  add_executable(vgt_console_wire_tests test_console_wire.cpp ../gui/fake_console.cpp)
  target_link_libraries(vgt_console_wire_tests PRIVATE vgt::remote_console vgt::dds_types vgt::core
                        GTest::gtest GTest::gtest_main)
  vgt_set_warnings(vgt_console_wire_tests)
  gtest_discover_tests(vgt_console_wire_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "dds")
endif()
