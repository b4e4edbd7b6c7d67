# tests/md: unit tests of the MD library and tests of the `md` command line.
set(MD_TEST_ENV "GV_NO_PROGRESS=1")

function(md_test name label)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE gv_md gv_testlib)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "${label}" ENVIRONMENT "${MD_TEST_ENV}")
endfunction()

md_test(test_md_collision unit)
