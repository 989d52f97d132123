# docs/model.md part 3 cites only code that exists: the map's functions in
# their files, every other cited name in the code (tools/check_doc_functions.py,
# standard library only); the selftest feeds the checker made-up citations
# (a function that does not exist, a wrong file, a row of two functions) and
# passes only when each is caught.
find_program(ICEJAM_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME docs_functions
  COMMAND ${ICEJAM_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/check_doc_functions.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME docs_functions_selftest
  COMMAND ${ICEJAM_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/check_doc_functions.py --selftest
          --root ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_functions docs_functions_selftest PROPERTIES LABELS "docs" TIMEOUT 60)
icejam_scale_timeouts()
