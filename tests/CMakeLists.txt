# Tests: one program per module (tests/common, tests/haff, tests/md) plus CLI and regression
# tests. Labels: "unit", "cli", "slow" (long checks; CI may skip with -LE slow), "bench",
# "mutation" and "fuzz" (run by hand; the quick start and CI exclude them).
add_subdirectory(common)
add_subdirectory(haff)
add_subdirectory(md)
if(GV_FUZZ)
  add_subdirectory(fuzz)
endif()

# The installed library as a user meets it (tests/install/test_install.sh): cmake --install
# into a temporary prefix, then a program built against it with pkg-config and with
# find_package(gvbox). Not in sanitizer or fuzz builds (their libraries need the sanitizer
# runtime in every program that links them).
if(GV_SHARED AND NOT GV_SANITIZE AND NOT GV_FUZZ)
  add_test(NAME install
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch/install)
  set_tests_properties(install PROPERTIES LABELS "cli" TIMEOUT 300)
  # The Python module (common/python/gvbox) against the programs, with pytest, on Debian's
  # interpreter (python3-numpy and python3-pytest, installed by the quick start); the module
  # is staged in BUILD/python by common/CMakeLists.txt.
  find_program(GV_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(GV_PYTHON3 NAMES python3)
  add_test(NAME python
           COMMAND ${GV_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python PROPERTIES LABELS "cli" TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GVBOX_BIN=${CMAKE_BINARY_DIR}/bin;GVBOX_SRC=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;GV_NO_PROGRESS=1")
endif()

# The mutation check (tests/mutate.sh): plants wrong changes in the sources one at a time and
# requires the suite to fail on each. Minutes long and it edits source files while it runs:
# label "mutation", which the quick start's test command (and so CI) excludes.
add_test(NAME mutation_check COMMAND bash ${CMAKE_SOURCE_DIR}/tests/mutate.sh ${CMAKE_BINARY_DIR}/../build-mutate
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(mutation_check PROPERTIES LABELS "mutation" TIMEOUT 1800)
