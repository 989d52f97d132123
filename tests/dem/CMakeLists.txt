# DEM verification tests: answers computed independently in each test.
set(DEM_TESTS bank float buoyancy impact hertz incline rotation pier_drag sections survey settle threads scene_errors numerics pairs bedplane exposure listskip release packfile sleep bedgrid tunnel damped_step pflow)
foreach(t ${DEM_TESTS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.c)
    add_executable(test_dem_${t} test_${t}.c)
    target_include_directories(test_dem_${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
    target_link_libraries(test_dem_${t} PRIVATE icejam_dem_lib)
    add_test(NAME dem_${t} COMMAND test_dem_${t})
    set_tests_properties(dem_${t} PROPERTIES TIMEOUT 120)
  endif()
endforeach()

# the validate build's assertions fire (dem_step.c validate_step): only there
if(ICEJAM_VALIDATE)
  add_executable(test_dem_validate test_validate.c)
  target_include_directories(test_dem_validate PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(test_dem_validate PRIVATE icejam_dem_lib)
  add_test(NAME dem_validate COMMAND test_dem_validate)
  set_tests_properties(dem_validate PROPERTIES TIMEOUT 60)
endif()

add_test(NAME dem_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(dem_cli PROPERTIES TIMEOUT 60)

# the seepage law across the two models: the flow's state into the DEM
add_executable(test_dem_seepage test_seepage.c)
target_include_directories(test_dem_seepage PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dem_seepage PRIVATE icejam_dem_lib icejam_flow_lib)
add_test(NAME dem_seepage COMMAND test_dem_seepage)
set_tests_properties(dem_seepage PROPERTIES TIMEOUT 120)
add_executable(test_dem_seepage_chain test_seepage_chain.c)
target_include_directories(test_dem_seepage_chain PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dem_seepage_chain PRIVATE icejam_dem_lib icejam_flow_lib)
add_test(NAME dem_seepage_chain COMMAND test_dem_seepage_chain)
set_tests_properties(dem_seepage_chain PROPERTIES TIMEOUT 120)
# the implicit coupling's rollback of a window: the DEM and the fv model redo a window bit for bit
add_executable(test_dem_rollback test_rollback.c)
target_include_directories(test_dem_rollback PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dem_rollback PRIVATE icejam_dem_lib icejam_flow_lib)
add_test(NAME dem_rollback COMMAND test_dem_rollback)
set_tests_properties(dem_rollback PROPERTIES TIMEOUT 120)
# The intrinsic forms against the plain-C ones: with AVX (x86-64-v3) the
# lanes of dem_v4.h are AVX registers; without AVX GCC lowers the same lane
# code to SSE2 or scalars. A second copy of the DEM library built with
# -mno-avx (which wins over -march whatever the order) gives the plain-C
# forms within this build: dem_pairs_scalar writes the pair records' hashes
# and dem_samebits_plain the scenes' state hashes, dem_pairs_lanes and
# dem_samebits (the native library) must give the same ones.
if(ICEJAM_ARCH STREQUAL "x86-64-v3" OR (ICEJAM_ARCH STREQUAL "auto" AND ICEJAM_HOST_X86_64_V3))
  get_target_property(dem_srcs icejam_dem_lib SOURCES)
  get_target_property(dem_dir icejam_dem_lib SOURCE_DIR)
  list(TRANSFORM dem_srcs PREPEND ${dem_dir}/)
  add_library(icejam_dem_lib_scalar STATIC ${dem_srcs})
  target_include_directories(icejam_dem_lib_scalar PUBLIC ${dem_dir})
  target_link_libraries(icejam_dem_lib_scalar PUBLIC icejam_common icejam_options OpenMP::OpenMP_C)
  target_compile_options(icejam_dem_lib_scalar PUBLIC -mno-avx)
  # plain: test PLAIN (the program on the plain-C library) writes the
  # hashes, test NATIVE (the program NATIVE_EXE of this build) must give them
  function(icejam_plain_compare src plain native native_exe)
    add_executable(test_${plain} ${src})
    target_include_directories(test_${plain} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
    target_link_libraries(test_${plain} PRIVATE icejam_dem_lib_scalar)
    set(ref ${CMAKE_CURRENT_BINARY_DIR}/${plain}.txt)
    add_test(NAME ${plain} COMMAND test_${plain} --write ${ref})
    set_tests_properties(${plain} PROPERTIES TIMEOUT 120 FIXTURES_SETUP ${plain}_ref)
    add_test(NAME ${native} COMMAND ${native_exe} --expect ${ref})
    set_tests_properties(${native} PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED ${plain}_ref)
  endfunction()
  # the pair records (test_pairs.c) and whole scenes (test_samebits.c)
  icejam_plain_compare(test_pairs.c dem_pairs_scalar dem_pairs_lanes test_dem_pairs)
  icejam_plain_compare(test_samebits.c dem_samebits_plain dem_samebits test_dem_samebits)
endif()
# dem_v4.h's intrinsic forms against its plain-C forms (DEM_V4_PLAIN), lane by lane
add_executable(test_dem_v4_ops test_v4_ops.c v4/v4_native.c v4/v4_plain.c)
target_include_directories(test_dem_v4_ops PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${PROJECT_SOURCE_DIR}/dem_service)
target_link_libraries(test_dem_v4_ops PRIVATE icejam_common icejam_options m)
add_test(NAME dem_v4_ops COMMAND test_dem_v4_ops)
set_tests_properties(dem_v4_ops PROPERTIES TIMEOUT 60)
# (every build: the scenes' hashes, which launch/test.sh compares across the
# native and the baseline build)
add_executable(test_dem_samebits test_samebits.c)
target_include_directories(test_dem_samebits PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dem_samebits PRIVATE icejam_dem_lib)
# the same incline and energy-balance tests on the Hertz-Mindlin law
add_test(NAME dem_incline_hertz COMMAND test_dem_incline hertz_mindlin)
add_test(NAME dem_settle_hertz COMMAND test_dem_settle hertz_mindlin)
set_tests_properties(dem_incline_hertz dem_settle_hertz PROPERTIES TIMEOUT 120)
# The planar bed's closed forms (plane_closed, plane_law in dem_walls.c: the
# linear law's specialisation) against the general path: the DEM built with
# DEM_BED_CHECK evaluates every bed contact both ways, on the plane and by
# the triangle search with combine_static, and aborts (bed_check) when the
# overlaps differ by > 1e-10 m or the forces, torques, energies or the
# spring by more than 1e-7 of their size (+ k_n 1e-12): the settling pack
# of dem_settle, every bed contact of every step.
get_target_property(DEM_LIB_SOURCES icejam_dem_lib SOURCES)
list(TRANSFORM DEM_LIB_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/dem_service/)
add_library(icejam_dem_bedcheck STATIC EXCLUDE_FROM_ALL ${DEM_LIB_SOURCES})
target_include_directories(icejam_dem_bedcheck PUBLIC ${PROJECT_SOURCE_DIR}/dem_service)
target_link_libraries(icejam_dem_bedcheck PUBLIC icejam_common icejam_options OpenMP::OpenMP_C)
target_compile_definitions(icejam_dem_bedcheck PRIVATE DEM_BED_CHECK=1)
add_executable(test_dem_settle_bedcheck test_settle.c)
target_include_directories(test_dem_settle_bedcheck PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(test_dem_settle_bedcheck PRIVATE icejam_dem_bedcheck)
add_test(NAME dem_settle_bedcheck COMMAND test_dem_settle_bedcheck)
set_tests_properties(dem_settle_bedcheck PROPERTIES TIMEOUT 120)
icejam_scale_timeouts()
