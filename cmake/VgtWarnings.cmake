# Warnings are set per target, never globally, so that third-party code keeps its own flags.
# -Wnull-dereference is left out: with GCC 12 at -O3 it reports false positives inside Eigen.
function(vgt_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(VGT_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
    # GCC 12 at -O3 reports these three through inlined Eigen and libstdc++ code (std::string
    # concatenation, std::variant copies, Eigen::Transform temporaries) where nothing is wrong;
    # each has broken the Release build at least once. They stay warnings, to be read, not
    # errors that a correct change cannot avoid.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      target_compile_options(${target} PRIVATE
        -Wno-error=maybe-uninitialized -Wno-error=restrict -Wno-error=stringop-overflow)
    endif()
  endif()
endfunction()
