set(GV_TEST_SCRATCH ${CMAKE_BINARY_DIR}/test-scratch)
file(MAKE_DIRECTORY ${GV_TEST_SCRATCH}/common)
add_executable(test_common test_common.c)
target_link_libraries(test_common gv_common gv_testlib)
add_test(NAME common COMMAND test_common ${GV_TEST_SCRATCH}/common)
set_tests_properties(common PROPERTIES LABELS "unit")

# the reader of md outputs against md's writer (round trip, malformed files)
add_executable(test_mdrun test_mdrun.c)
target_link_libraries(test_mdrun gv_md gv_common gv_testlib)
add_test(NAME common_mdrun COMMAND test_mdrun ${GV_TEST_SCRATCH}/mdrun)
set_tests_properties(common_mdrun PROPERTIES LABELS "unit")

# inputs that are not regular files (FIFO, device, directory, links to them) refused by haff
# and md without blocking, and control characters in paths escaped in headers and messages
add_executable(test_inputs test_inputs.c)
target_link_libraries(test_inputs gv_testlib)
add_test(NAME common_inputs
         COMMAND test_inputs $<TARGET_FILE:haff> $<TARGET_FILE:md> ${GV_TEST_SCRATCH}/inputs ${CMAKE_SOURCE_DIR})
set_tests_properties(common_inputs PROPERTIES LABELS "cli" ENVIRONMENT "GV_NO_PROGRESS=1")
