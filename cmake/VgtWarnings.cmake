# Warnings are set per target, never globally, so that third-party code keeps its own flags.
# -Wnull-dereference is left out: with GCC 12 at -O3 it reports false positives inside Eigen.
function(vgt_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
    -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
  if(VGT_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
