# Each part keeps its tests in its own folder. tests/ij_test.h is the tiny
# harness: checks with explicit tolerances, a non-zero exit on failure.
# Under the sanitizers every program runs several times slower: each test's
# TIMEOUT is scaled (icejam_scale_timeouts, called at the end of each part);
# the baseline build's DEM (no AVX: the lanes' operations one at a time) runs
# up to twice as long as the native one.
if(ICEJAM_SANITIZE)
  set(ICEJAM_TIMEOUT_SCALE 4)
elseif(ICEJAM_ARCH STREQUAL "baseline")
  set(ICEJAM_TIMEOUT_SCALE 2)
else()
  set(ICEJAM_TIMEOUT_SCALE 1)
endif()
function(icejam_scale_timeouts)
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(t ${tests})
    get_test_property(${t} TIMEOUT v)
    if(v)
      math(EXPR v "${v} * ${ICEJAM_TIMEOUT_SCALE}")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${v})
    endif()
  endforeach()
endfunction()
foreach(part common flow dem coupling python inputs docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
if(ICEJAM_FUZZ)
  add_subdirectory(fuzz)
endif()
