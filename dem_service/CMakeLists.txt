# The ice process: a static library (tests, benchmark, coupling link it) and
# two executables.
add_library(icejam_dem_lib STATIC dem.c dem_floes.c dem_place.c dem_list.c dem_integrate.c dem_exposure.c dem_step.c dem_sections.c dem_contact.c dem_walls.c dem_fluid.c dem_output.c dem_checkpoint.c dem_release.c dem_sleep.c coupled.c)
target_include_directories(icejam_dem_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(icejam_dem_lib PUBLIC icejam_common icejam_options OpenMP::OpenMP_C)

add_executable(icejam-dem main.c)
target_link_libraries(icejam-dem PRIVATE icejam_dem_lib)

add_executable(icejam-bench-dem bench.c)
target_link_libraries(icejam-bench-dem PRIVATE icejam_dem_lib)
