# The hydraulic process icejam-flow: the models as a library (linked by the
# tests and by the coupled mode), the executable and a benchmark.
# coupled.c: the coupled mode and the open-loop replay (--replay-ice).
add_library(icejam_flow_lib STATIC
  flow_section.c flow_ice.c pm_core.c preissmann.c diffusive.c fv.c flow_models.c
  prescribed_ice.c standalone.c coupled.c implicit.c flow_output.c)
target_include_directories(icejam_flow_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(icejam_flow_lib PUBLIC icejam::common icejam_klu icejam_options)

add_executable(icejam-flow main.c)
target_link_libraries(icejam-flow PRIVATE icejam_flow_lib)

add_executable(icejam-bench-flow bench_flow.c)
target_link_libraries(icejam-bench-flow PRIVATE icejam_flow_lib)
