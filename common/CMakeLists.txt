# common/: errors, scenes, outputs with provenance, progress, statistics, test helpers.
set(GV_BUILD_INFO_C ${CMAKE_BINARY_DIR}/gen/gv_build_info.c)
add_custom_target(gv_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GV_BUILD_INFO_C}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${GV_BUILD_INFO_C}
  COMMENT "Recording the git hash")

add_library(gv_common STATIC gv_error.c gv_grain.c gv_keys.c gv_lammps.c gv_mdrun.c gv_opt.c gv_scene.c gv_output.c gv_util.c ${GV_BUILD_INFO_C})
add_dependencies(gv_common gv_build_info)
target_include_directories(gv_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gv_common PUBLIC cjson GSL::gsl SUNDIALS::generic ${MATH_LIB})

add_library(gv_testlib STATIC gv_test.c)
target_include_directories(gv_testlib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gv_testlib PUBLIC gv_common cjson ${MATH_LIB})
