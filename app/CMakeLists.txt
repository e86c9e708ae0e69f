# One folder per program. Programs that need Qt are built only with VGT_BUILD_GUI.
add_subdirectory(vgt-sim)
foreach(program vgt-drive-sim vgt-console vgt-runtime)
  if(VGT_BUILD_GUI AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${program}/CMakeLists.txt")
    add_subdirectory(${program})
  endif()
endforeach()
