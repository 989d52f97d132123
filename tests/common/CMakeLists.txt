foreach(t test_scene test_channel test_h5 test_msg_check test_iqn test_window)
  add_executable(${t} ${t}.c)
  target_link_libraries(${t} PRIVATE icejam::common)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_test(NAME common.${t} COMMAND ${t})
  set_tests_properties(common.${t} PROPERTIES LABELS "common;unit" TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
icejam_scale_timeouts()
