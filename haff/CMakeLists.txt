# haff/: Haff's continuum equations of a vibrated bed.
add_library(haff_lib STATIC haff_bvp.c haff_compare.c haff_compare_plot.c haff_compressible.c haff_fit.c haff_kinetic.c haff_model.c haff_paper.c haff_qi.c haff_qi_closure.c haff_relax.c haff_solve.c)
target_include_directories(haff_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(haff_lib PUBLIC gv_common GSL::gsl SUNDIALS::kinsol SUNDIALS::ida SUNDIALS::nvecserial
                      SUNDIALS::sunmatrixband SUNDIALS::sunlinsolband ${MATH_LIB})

# The default scene is data/haff/qi_default.scene, embedded at build time.
set(HAFF_SCENE_C ${CMAKE_BINARY_DIR}/gen/haff_default_scene.c)
add_custom_command(OUTPUT ${HAFF_SCENE_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/data/haff/qi_default.scene
          -DOUT=${HAFF_SCENE_C} -DNAME=haff_default_scene -P ${CMAKE_SOURCE_DIR}/common/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/data/haff/qi_default.scene ${CMAKE_SOURCE_DIR}/common/embed.cmake)

add_executable(haff haff_main.c haff_asymptotics.c haff_bench.c haff_fit_cli.c ${HAFF_SCENE_C})
target_link_libraries(haff haff_lib)
target_compile_definitions(haff PRIVATE
  HAFF_SCIPY_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/bench_scipy.py")
