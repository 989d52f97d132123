# Coupling tests: the endpoint over memq:// (unit), then real processes over
# udpm in private network namespaces (integration, scripts in this folder).
add_executable(test_couple_endpoint test_endpoint.c)
target_link_libraries(test_couple_endpoint PRIVATE icejam_common)
target_include_directories(test_couple_endpoint PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_test(NAME coupling_endpoint COMMAND test_couple_endpoint)
set_tests_properties(coupling_endpoint PROPERTIES TIMEOUT 30 LABELS coupling)

# Integration over real udpm in private network namespaces (skip code 77
# when namespaces are impossible). The fake peer isolates the protocol.
foreach(t fake_loss fake_kill fake_two_runs fake_sections fake_monitor)
  add_test(NAME coupling_${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(coupling_${t} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS coupling)
endforeach()

# Authentication: an intruder without the key, a play-back of the run's own
# datagrams, two hand-started pairs of one scene, two DEMs of one run.
add_test(NAME coupling_auth COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_auth.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_auth PROPERTIES TIMEOUT 150 SKIP_RETURN_CODE 77 LABELS coupling)

# Real services (flow + DEM) on a short jam: both schemes, loss, replay, kill.
add_test(NAME coupling_real COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_real.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_real PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS coupling)
# The same jam with the finite-volume flow model: completes, balances, replay.
add_test(NAME coupling_real_fv COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_real_fv.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_real_fv PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS coupling)
# The README's quick coupled scene (launch/scenes/coupled_short.yaml) runs whole.
add_test(NAME coupling_scenes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_scenes.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_scenes PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS coupling)
# coupling.scheme implicit: iterations logged and within the tolerance,
# balances, reruns and loss bit-identical, the replay, a window that cannot converge.
add_test(NAME coupling_implicit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_implicit.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_implicit PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS coupling)
add_test(NAME coupling_implicit_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_implicit_restart.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_implicit_restart PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS coupling)
# Gauss-seidel at a 1 s window oscillates window to window on the held
# fast-front pack, implicit at the same window does not (against 0.1 s).
add_test(NAME coupling_implicit_front COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_implicit_front.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_implicit_front PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS coupling)
add_test(NAME coupling_launcher COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_launcher.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_launcher PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS coupling)
# The wide equilibrium jam against the jam stability equation (reduced case
# of launch/scenes/jam_equilibrium.yaml; docs/verification.md).
add_test(NAME coupling_jam_equilibrium COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_jam_equilibrium.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_jam_equilibrium PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 LABELS coupling)
# The run's logger: bad command lines, and a logger stalled while a pair runs
# flat out keeps every message (its queue; lcm-logger's 30 would drop them).
add_test(NAME coupling_logger COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_logger.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_logger PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77 LABELS coupling)

# The exporter on crafted logs (counts, string lengths, event headers, a hello
# claiming 2e9 windows): exit codes, never a signal or a giant allocation.
add_executable(test_export_crafted test_export_crafted.c)
target_link_libraries(test_export_crafted PRIVATE icejam_common)
target_include_directories(test_export_crafted PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_test(NAME coupling_export_crafted COMMAND test_export_crafted $<TARGET_FILE:icejam-export>)
set_tests_properties(coupling_export_crafted PROPERTIES TIMEOUT 60 LABELS coupling
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# A full disk for every writer: standalone DEM and flow, the exporter, run.sh.
add_test(NAME coupling_full_disk COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_full_disk.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(coupling_full_disk PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS coupling)
# Checkpoint and restart: a run resumed from a checkpoint against the run
# that never stopped, bit for bit (both schemes); bad checkpoints refused.
# Seven runs through launch/run.sh, each drawing its 13 figures: the timeout
# leaves room for a loaded machine.
add_test(NAME coupling_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_restart PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS coupling)

# Adaptive coupling windows (coupling.window): the controller's law, quiet
# and wave windows, rerun, restart and replay; and against fixed windows.
add_test(NAME coupling_adaptive COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_adaptive.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_adaptive PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS coupling)
add_test(NAME coupling_adaptive_accuracy COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_adaptive_accuracy.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_adaptive_accuracy PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS coupling)

# launch/ensemble.sh: one prepared jam, three perturbed releases, statistics.
add_test(NAME coupling_ensemble COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_ensemble.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_ensemble PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS coupling)
# The accumulation prepared at rest behind a barrier and released on the
# equilibrium criterion, through launch/run.sh.
add_test(NAME coupling_release COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_release.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_release PROPERTIES TIMEOUT 150 SKIP_RETURN_CODE 77 LABELS coupling)

# An external flow model in Python (tools/example_flow.py) through
# launch/run.sh --flow-cmd: both schemes and with loss, the stage exported as sent.
add_test(NAME coupling_external COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_external.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_external PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS coupling)

# Every producer's results file (coupled export, replay, flow and DEM alone)
# against docs/outputs.md's table: names, units, counters, time scales,
# provenance; the replay takes the recorded flow model.
add_test(NAME coupling_outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_outputs.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_outputs PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS coupling)
# launch/run.sh --role on two hosts (two network namespaces joined by a veth
# pair, ttl=1): bit-identical to the single-host run; bad role options refused.
add_test(NAME coupling_hosts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_hosts.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_hosts PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS coupling)
# launch/ensemble.sh --slurm on a single-node Slurm the test starts and stops
# itself: the same members and statistics as the local ensemble.
add_test(NAME coupling_ensemble_slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_ensemble_slurm.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_ensemble_slurm PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS coupling)
# A fast ice run (floes at 5-6 m/s carrying the water in their voids) with
# each flow model: fv runs it, the four-point and diffusive models refuse
# where, when and why, and nothing oscillates from section to section.
add_test(NAME coupling_fast_front COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_fast_front.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_fast_front PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 LABELS coupling)
icejam_scale_timeouts()

# launch/bench.sh report --quick on the reduced default scene: the CSV's
# columns, the reference's zero error, a stage error recomputed, convergence
# in the window; and suggest on a synthetic CSV with a known answer.
add_test(NAME coupling_speed_error COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_speed_error.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_speed_error PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS coupling)
add_test(NAME coupling_suggest COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_suggest.sh ${CMAKE_BINARY_DIR})
set_tests_properties(coupling_suggest PROPERTIES TIMEOUT 60 LABELS coupling)
