# md/: two-dimensional soft-disk molecular dynamics of the vibrated bed (library + CLI).
add_library(gv_md STATIC md_params.c md_system.c md_neighbor.c md_force.c md_integrator.c
            md_observe.c md_protocol.c md_checkpoint.c md_batch.c md_sweep.c md_output.c md_output_phase.c md_bench.c)
target_include_directories(gv_md PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gv_md PUBLIC gv_common GSL::gsl cjson Threads::Threads ${MATH_LIB})
# the worker pool of the threaded force loop and integrator updates (md.h, "threads")
target_sources(gv_md PRIVATE md_threads.c)

add_executable(md md_main.c)
target_link_libraries(md PRIVATE gv_md)

# MPI (Debian's Open MPI): `md sweep` under mpirun deals points out over the ranks. On by
# default when CMake finds it; -DGV_MPI=OFF builds without.
find_package(MPI COMPONENTS C QUIET)
option(GV_MPI "Build md sweep with MPI (mpirun)" ${MPI_C_FOUND})
if(GV_MPI)
  if(NOT MPI_C_FOUND)
    message(FATAL_ERROR "GV_MPI=ON but no MPI C library found (apt-get install libopenmpi-dev)")
  endif()
  target_link_libraries(md PRIVATE MPI::MPI_C)
  target_compile_definitions(md PRIVATE GV_HAVE_MPI=1)
endif()
message(STATUS "md sweep with MPI: ${GV_MPI}")
