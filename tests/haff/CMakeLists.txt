add_executable(test_qi test_qi.c)
target_link_libraries(test_qi haff_lib gv_testlib)
add_test(NAME haff_qi COMMAND test_qi)
set_tests_properties(haff_qi PROPERTIES LABELS "unit")
add_executable(test_compressible test_compressible.c)
target_link_libraries(test_compressible haff_lib gv_testlib)
add_test(NAME haff_compressible COMMAND test_compressible)
set_tests_properties(haff_compressible PROPERTIES LABELS "unit")
add_executable(test_kinetic test_kinetic.c)
target_link_libraries(test_kinetic haff_lib gv_testlib)
add_test(NAME haff_kinetic COMMAND test_kinetic)
set_tests_properties(haff_kinetic PROPERTIES LABELS "unit")

# the bed over one vibration cycle (kinetic_cycle.h, periodic.h) and haff cycle: the viscosities'
# limits, the right-hand sides against an independent transcription, the energy budget, grid and
# time-step convergence, independence from the start and the method, md like for like, bad input
set(HAFF_CYCLE_SCRATCH ${CMAKE_BINARY_DIR}/test-scratch/haff-cycle)
file(MAKE_DIRECTORY ${HAFF_CYCLE_SCRATCH})
add_executable(test_cycle test_cycle.c)
target_link_libraries(test_cycle haff_lib gv_testlib)
add_test(NAME haff_cycle COMMAND test_cycle ${CMAKE_SOURCE_DIR} $<TARGET_FILE:haff> ${HAFF_CYCLE_SCRATCH})
set_tests_properties(haff_cycle PROPERTIES LABELS "unit")

# the I0 approximations of `haff asymptotics` against mpmath's 40-digit values and their proved
# error bounds, the paper's T(y) against the exact one; then the command line
add_executable(test_asymptotics test_asymptotics.c)
target_link_libraries(test_asymptotics haff_lib gv_testlib cjson)
add_test(NAME haff_asymptotics COMMAND test_asymptotics ${CMAKE_SOURCE_DIR})
set_tests_properties(haff_asymptotics PROPERTIES LABELS "unit")
set(HAFF_ASYM_SCRATCH ${CMAKE_BINARY_DIR}/test-scratch/haff-asymptotics)
file(MAKE_DIRECTORY ${HAFF_ASYM_SCRATCH})
add_test(NAME haff_asymptotics_cli
  COMMAND test_asymptotics ${CMAKE_SOURCE_DIR} $<TARGET_FILE:haff> ${HAFF_ASYM_SCRATCH})
set_tests_properties(haff_asymptotics_cli PROPERTIES LABELS "cli")

set(HAFF_CLI_SCRATCH ${CMAKE_BINARY_DIR}/test-scratch/haff-cli)
file(MAKE_DIRECTORY ${HAFF_CLI_SCRATCH})
add_executable(test_haff_cli test_haff_cli.c)
target_link_libraries(test_haff_cli gv_testlib cjson)
add_test(NAME haff_cli COMMAND test_haff_cli $<TARGET_FILE:haff> ${HAFF_CLI_SCRATCH} ${CMAKE_SOURCE_DIR})
set_tests_properties(haff_cli PROPERTIES LABELS "cli")

# haff fit's least squares recovers known QI constants from synthetic noisy data
add_executable(test_fit test_fit.c)
target_link_libraries(test_fit haff_lib gv_testlib)
add_test(NAME haff_fit COMMAND test_fit)
set_tests_properties(haff_fit PROPERTIES LABELS "unit")

# haff paper's rules: the local maximum of T(y) and the scaling fit, on hand-built inputs
add_executable(test_paper test_paper.c)
target_link_libraries(test_paper haff_lib gv_testlib)
add_test(NAME haff_paper COMMAND test_paper)
set_tests_properties(haff_paper PROPERTIES LABELS "unit")

# the quick reproduction of the paper from data/md (tables, figures, intervals against scan.csv)
set(REPRO_SCRATCH ${CMAKE_BINARY_DIR}/test-scratch/reproduce)
file(MAKE_DIRECTORY ${REPRO_SCRATCH})
add_test(NAME reproduce_quick
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce.sh ${CMAKE_BINARY_DIR}/bin ${REPRO_SCRATCH} ${CMAKE_SOURCE_DIR})
set_tests_properties(reproduce_quick PROPERTIES LABELS "cli")

# haff fit --closure haff: the haff closure's invariance under equal t, sqrt(r/gamma), r d/a,
# the bottom-cell average, recovery of known constants through the real solver
add_executable(test_fit_haff test_fit_haff.c)
target_link_libraries(test_fit_haff haff_lib gv_testlib)
add_test(NAME haff_fit_haff COMMAND test_fit_haff)
set_tests_properties(haff_fit_haff PROPERTIES LABELS "unit")

# haff fit --closure haff on the command line: --json, --save then haff solve --scene and
# haff compare with the constants, runs without a solution, bad input (exit 2)
set(HAFF_FIT_CLI_SCRATCH ${CMAKE_BINARY_DIR}/test-scratch/haff-fit-cli)
file(MAKE_DIRECTORY ${HAFF_FIT_CLI_SCRATCH})
add_executable(test_fit_cli test_fit_cli.c)
target_link_libraries(test_fit_cli gv_testlib cjson)
add_test(NAME haff_fit_cli COMMAND test_fit_cli $<TARGET_FILE:haff> ${HAFF_FIT_CLI_SCRATCH} ${CMAKE_SOURCE_DIR})
set_tests_properties(haff_fit_cli PROPERTIES LABELS "cli")

# haff compare --plot: the figure of one stored md run against kinetic and qi (a PNG, a bad
# path refused, no temporary directory left); skipped without gnuplot
add_executable(test_compare_plot test_compare_plot.c)
target_link_libraries(test_compare_plot haff_lib gv_testlib)
add_test(NAME haff_compare_plot COMMAND test_compare_plot ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch/compare-plot)
set_tests_properties(haff_compare_plot PROPERTIES LABELS "unit" SKIP_RETURN_CODE 77)

# the closure registry against the shared schema's `closure` key (what md validates with)
add_executable(test_registry test_registry.c)
target_link_libraries(test_registry haff_lib gv_testlib)
add_test(NAME haff_registry COMMAND test_registry)
set_tests_properties(haff_registry PROPERTIES LABELS "unit")

# the public C interface (gvbox.h, gvbox_haff.h, gvbox_md.h) against the functions it wraps,
# on the static libraries (the sanitizer build checks it too)
add_executable(test_api test_api.c)
target_link_libraries(test_api haff_lib gv_md gv_testlib Threads::Threads)
add_test(NAME api COMMAND test_api ${CMAKE_SOURCE_DIR})
set_tests_properties(api PROPERTIES LABELS "unit")
