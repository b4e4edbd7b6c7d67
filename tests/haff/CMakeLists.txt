add_executable(test_qi test_qi.c)
target_link_libraries(test_qi haff_lib gv_testlib)
add_test(NAME haff_qi COMMAND test_qi)
set_tests_properties(haff_qi PROPERTIES LABELS "unit")
