# Tools: the log exporter, the launcher's progress monitor, the coupling
# benchmark, and the figures script (Python, run with /usr/bin/python3).
# icejam-export: the options and main (export.c) on the library of its
# stages (the log's two passes and checks, the verdict, results.h5, the CSV
# tables, ParaView), which tests/fuzz links with export.c too.
add_library(icejam_export_lib STATIC export_log.c export_report.c export_h5.c tables.c paraview.c)
target_include_directories(icejam_export_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(icejam_export_lib PUBLIC icejam_common)
add_executable(icejam-export export.c)
target_link_libraries(icejam-export PRIVATE icejam_export_lib)

add_executable(icejam-monitor monitor.c)
target_link_libraries(icejam-monitor PRIVATE icejam_common)


# A stand-in partner that speaks the protocol with a trivial model: the
# coupling tests use it where the real services are not needed.
add_executable(icejam-fakepeer fakepeer.c)
target_link_libraries(icejam-fakepeer PRIVATE icejam_common)

# The run's logger: every message into an LCM event log, with a subscription
# queue deep enough for a logger kept off the CPU a while (lcm-logger's is 30).
add_executable(icejam-logger logger.c)
target_link_libraries(icejam-logger PRIVATE icejam_common)

# A run's key (common/auth.c) for processes started by hand; launch/run.sh
# makes its own.
add_executable(icejam-key keygen.c)
target_link_libraries(icejam-key PRIVATE icejam_common)

# tools/example_flow.py uses the Python types messages/CMakeLists.txt generates
# into BUILD/python (target icejam_lcm_python).
