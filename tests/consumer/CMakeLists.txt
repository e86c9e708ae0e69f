# Installs this build tree into a scratch prefix, checks that the public headers and no private
# ones are there, builds the stand-alone project in project/ against it with find_package(vgt)
# (every installed header on its own, and a jog through the runtime) and runs it.
# The consumer is built with this build's compiler and flags, so that it links against the
# static core of whatever build runs it. The asan test preset leaves the installer label out:
# packages and their consumers are the release build's, and the core's code runs under the
# sanitizers in every other suite.
set(VGT_CONSUMER_WORK "${CMAKE_CURRENT_BINARY_DIR}/work")
add_test(NAME installer.consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${VGT_CONSUMER_WORK}
    -DPROJECT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/project
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run-consumer.cmake)
set_tests_properties(installer.consumer PROPERTIES
  LABELS "installer"
  TIMEOUT 600
  # cmake --install and cpack read the same build tree and write its install manifest.
  RESOURCE_LOCK vgt_install_tree
  FAIL_REGULAR_EXPRESSION "CONSUMER FAILED")
