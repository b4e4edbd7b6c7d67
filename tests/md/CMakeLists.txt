# tests/md: unit tests of the MD library and tests of the `md` command line.
set(MD_TEST_ENV "GV_NO_PROGRESS=1")

function(md_test name label)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE gv_md gv_testlib)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${label}" ENVIRONMENT "${MD_TEST_ENV}")
endfunction()

md_test(test_md_collision unit)
md_test(test_md_physics unit)
md_test(test_md_observe unit)
md_test(test_md_derived unit)
md_test(test_md_threads unit)

add_executable(test_md_cli test_md_cli.c)
target_link_libraries(test_md_cli PRIVATE gv_testlib cjson)
add_test(NAME test_md_cli COMMAND test_md_cli $<TARGET_FILE:md> ${CMAKE_CURRENT_BINARY_DIR}/cli_scratch)
set_tests_properties(test_md_cli PROPERTIES LABELS "cli" ENVIRONMENT "${MD_TEST_ENV}")

# regression against data/md (one stored paper scene and 9 more runs, about 3 s in Release)
add_executable(test_md_reference test_md_reference.c)
target_link_libraries(test_md_reference PRIVATE gv_testlib cjson GSL::gsl ${MATH_LIB})
add_test(NAME test_md_reference
         COMMAND test_md_reference $<TARGET_FILE:md> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ref_scratch)
set_tests_properties(test_md_reference PROPERTIES LABELS "cli" ENVIRONMENT "${MD_TEST_ENV}")

# sweeps, parallel runs, MPI, checkpoints and resume through the command line (about 20 s in
# Release); the mpirun comparison runs when md is built with MPI
if(GV_MPI)
  set(MD_MPIRUN ${MPIEXEC_EXECUTABLE})
else()
  set(MD_MPIRUN "")
endif()
add_executable(test_md_scaleout test_md_scaleout.c)
target_link_libraries(test_md_scaleout PRIVATE gv_testlib gv_common cjson)
add_test(NAME test_md_scaleout
         COMMAND test_md_scaleout $<TARGET_FILE:md> ${CMAKE_CURRENT_BINARY_DIR}/scaleout_scratch "${MD_MPIRUN}")
set_tests_properties(test_md_scaleout PROPERTIES LABELS "cli" ENVIRONMENT "${MD_TEST_ENV}")

# the phase-resolved, per-species and area-weighted outputs through the command line, read
# back with common/gv_mdrun (about 3 s in Release)
add_executable(test_md_phase test_md_phase.c)
target_link_libraries(test_md_phase PRIVATE gv_testlib gv_common cjson ${MATH_LIB})
add_test(NAME test_md_phase COMMAND test_md_phase $<TARGET_FILE:md> ${CMAKE_CURRENT_BINARY_DIR}/phase_scratch)
set_tests_properties(test_md_phase PROPERTIES LABELS "cli" ENVIRONMENT "${MD_TEST_ENV}")

# md lammps's deck and the reader of its LAMMPS runs (common/gv_lammps.c) on outputs written by
# the test in LAMMPS's format: values against the definitions, refusals, haff compare with it
# (about 3 s, no LAMMPS)
add_executable(test_md_lammps test_md_lammps.c)
target_link_libraries(test_md_lammps PRIVATE gv_testlib gv_common cjson ${MATH_LIB})
add_test(NAME test_md_lammps
         COMMAND test_md_lammps $<TARGET_FILE:md> $<TARGET_FILE:haff> ${CMAKE_CURRENT_BINARY_DIR}/lammps_scratch)
set_tests_properties(test_md_lammps PROPERTIES LABELS "cli" ENVIRONMENT "${MD_TEST_ENV}")

# real LAMMPS (Debian's lmp) on a short scene from md lammps against md on the same scene:
# bottom cell and y_exp within 3.5 combined sems, and haff compare with both (about 15 s in
# Release on 2 cores); skipped (exit 77) when lmp is not in PATH
add_executable(test_md_lammps_run test_md_lammps_run.c)
target_link_libraries(test_md_lammps_run PRIVATE gv_testlib gv_common cjson ${MATH_LIB})
add_test(NAME test_md_lammps_run
         COMMAND test_md_lammps_run $<TARGET_FILE:md> $<TARGET_FILE:haff> ${CMAKE_CURRENT_BINARY_DIR}/lammps_run_scratch)
set_tests_properties(test_md_lammps_run PROPERTIES LABELS "cli" ENVIRONMENT "${MD_TEST_ENV}"
                     SKIP_RETURN_CODE 77 TIMEOUT 300)
