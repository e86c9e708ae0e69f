# Driver of the installer.consumer test (cmake -P). Every step must succeed; a failing step
# prints "CONSUMER FAILED" and stops with a non-zero exit.
foreach(v BUILD_DIR WORK_DIR PROJECT_DIR GENERATOR)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "CONSUMER FAILED: ${v} not set")
  endif()
endforeach()

set(prefix "${WORK_DIR}/prefix")
set(build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(step name)
  message(STATUS "consumer: ${name}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "CONSUMER FAILED: ${name} (exit ${rc})")
  endif()
endfunction()

step("install the build tree into ${prefix}"
  ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")

foreach(f include/vgt/version.hpp include/vgt/config.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "CONSUMER FAILED: ${f} was not installed")
  endif()
endforeach()
file(GLOB_RECURSE config_files "${prefix}/*/vgtConfig.cmake")
if(NOT config_files)
  message(FATAL_ERROR "CONSUMER FAILED: no vgtConfig.cmake under ${prefix}")
endif()

set(args -S "${PROJECT_DIR}" -B "${build}" -G "${GENERATOR}"
  "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON")
if(CXX_COMPILER)
  list(APPEND args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(BUILD_TYPE)
  list(APPEND args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
endif()
list(APPEND args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}")
step("configure the consumer against the installed package" ${CMAKE_COMMAND} ${args})
step("build the consumer" ${CMAKE_COMMAND} --build "${build}")

execute_process(COMMAND "${build}/vgt_consumer" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "CONSUMER FAILED: vgt_consumer exited ${rc}")
endif()
