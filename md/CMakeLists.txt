# md/: two-dimensional soft-disk molecular dynamics of the vibrated bed (library + CLI).
add_library(gv_md STATIC md_params.c md_system.c md_neighbor.c md_force.c md_integrator.c
            md_observe.c md_protocol.c md_checkpoint.c md_batch.c md_output.c md_bench.c)
target_include_directories(gv_md PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gv_md PUBLIC gv_common GSL::gsl cjson Threads::Threads ${MATH_LIB})

add_executable(md md_main.c)
target_link_libraries(md PRIVATE gv_md)
