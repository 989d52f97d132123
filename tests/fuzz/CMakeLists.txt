# libFuzzer targets (built with -DICEJAM_FUZZ=ON and clang; tests/fuzz/README.md).
# Each is also a ctest test, label "fuzz", that fuzzes it for
# ICEJAM_FUZZ_SECONDS from its seeds and fails on any finding.
set(ICEJAM_FUZZ_SECONDS 25 CACHE STRING "Seconds each fuzz test runs its target")
foreach(t fuzz_scene fuzz_survey fuzz_msg fuzz_log)
  add_executable(${t} ${t}.c)
  target_link_libraries(${t} PRIVATE icejam::common)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
endforeach()
# icejam-export's main under another name, with the fuzzer's main.
add_executable(fuzz_export fuzz_export.c ${PROJECT_SOURCE_DIR}/tools/export.c)
target_compile_definitions(fuzz_export PRIVATE main=icejam_export_main)
target_link_libraries(fuzz_export PRIVATE icejam_export_lib)
target_compile_options(fuzz_export PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_export PRIVATE -fsanitize=fuzzer)
add_executable(fuzz_seeds fuzz_seeds.c)
target_link_libraries(fuzz_seeds PRIVATE icejam::common)

set(run ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh)
set(work ${CMAKE_CURRENT_BINARY_DIR})
set(src ${PROJECT_SOURCE_DIR})
add_test(NAME fuzz.scene COMMAND bash ${run} $<TARGET_FILE:fuzz_scene> ${ICEJAM_FUZZ_SECONDS}
  ${work}/scene ${CMAKE_CURRENT_SOURCE_DIR}/corpus/scene ${src}/launch/scenes ${src}/tests/coupling)
add_test(NAME fuzz.survey COMMAND bash ${run} $<TARGET_FILE:fuzz_survey> ${ICEJAM_FUZZ_SECONDS}
  ${work}/survey ${CMAKE_CURRENT_SOURCE_DIR}/corpus/survey)
add_test(NAME fuzz.msg COMMAND bash ${run} --seeds $<TARGET_FILE:fuzz_seeds> msg
  $<TARGET_FILE:fuzz_msg> ${ICEJAM_FUZZ_SECONDS} ${work}/msg)
add_test(NAME fuzz.log COMMAND bash ${run} --seeds $<TARGET_FILE:fuzz_seeds> log
  $<TARGET_FILE:fuzz_log> ${ICEJAM_FUZZ_SECONDS} ${work}/log)
add_test(NAME fuzz.export COMMAND bash ${run} --seeds $<TARGET_FILE:fuzz_seeds> log
  $<TARGET_FILE:fuzz_export> ${ICEJAM_FUZZ_SECONDS} ${work}/export)
set_tests_properties(fuzz.export PROPERTIES ENVIRONMENT FUZZ_NO_LEAKS=1)
set_tests_properties(fuzz.scene fuzz.survey fuzz.msg fuzz.log fuzz.export PROPERTIES
  LABELS "fuzz" TIMEOUT 600)
