# Driver of the installer.consumer test (cmake -P). Every step must succeed; a failing step
# prints "CONSUMER FAILED" and stops with a non-zero exit.
foreach(v BUILD_DIR WORK_DIR PROJECT_DIR SOURCE_DIR GENERATOR)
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

# A sample of the public API (the full list: core/CMakeLists.txt), and headers that are the
# core's own: its sources' private headers, and include/ headers outside the API.
foreach(f include/vgt/version.hpp include/vgt/config.hpp include/vgt/manipulator.hpp
          include/vgt/result.hpp include/vgt/step_status.hpp include/vgt/frame.hpp
          include/vgt/controller/resolved_rate_controller.hpp include/vgt/runtime/runtime.hpp
          include/vgt/runtime/resolved_rate_law.hpp include/vgt/hardware/sim_backend.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "CONSUMER FAILED: ${f} was not installed")
  endif()
endforeach()
foreach(f include/vgt/sincos.hpp include/vgt/runtime/simple_rate_law.hpp
          include/vgt/atomic_file.hpp include/vgt/input_file.hpp
          include/vgt/controller/task_spectrum.hpp)
  if(EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "CONSUMER FAILED: ${f} is private to the core and was installed")
  endif()
endforeach()
file(GLOB_RECURSE installed RELATIVE "${prefix}/include" "${prefix}/include/*")
file(GLOB_RECURSE private RELATIVE "${SOURCE_DIR}/core/src" "${SOURCE_DIR}/core/src/*.hpp")
foreach(f IN LISTS private)
  get_filename_component(name "${f}" NAME)
  foreach(i IN LISTS installed)
    get_filename_component(iname "${i}" NAME)
    if(iname STREQUAL name)
      message(FATAL_ERROR "CONSUMER FAILED: ${i} was installed; core/src/${f} is private")
    endif()
  endforeach()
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
