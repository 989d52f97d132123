# The hydraulic process icejam-flow: the models as a library (linked by the
# tests and by the coupled mode), the executable and a benchmark.
add_library(icejam_flow_lib STATIC
  flow_section.c pm_core.c preissmann.c diffusive.c flow_models.c
  prescribed_ice.c standalone.c)
target_include_directories(icejam_flow_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(icejam_flow_lib PUBLIC icejam::common icejam_klu icejam_options)

# The coupled mode lives in coupled.c (coupling work); until it exists the
# stub says "coupled mode not available" and exits 2.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/coupled.c)
  set(ICEJAM_FLOW_COUPLED coupled.c)
else()
  set(ICEJAM_FLOW_COUPLED coupled_stub.c)
endif()
add_executable(icejam-flow main.c ${ICEJAM_FLOW_COUPLED})
target_link_libraries(icejam-flow PRIVATE icejam_flow_lib)

add_executable(icejam-bench-flow bench_flow.c)
target_link_libraries(icejam-bench-flow PRIVATE icejam_flow_lib)
