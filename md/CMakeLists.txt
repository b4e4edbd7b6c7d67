# md/: two-dimensional soft-disk molecular dynamics of the vibrated bed (library + CLI).
# The library gv_md, a folder per role:
#   core/      parameters and the system: md_params (scene schema, validation, contact
#              quantities), md_system (state, insertion, plates), md_threads (worker pool),
#              md.h (the umbrella header)
#   force/     the contact laws and their tables, walls, gravity (md_force.c)
#   integrate/ the integrators' tables, Gear and velocity Verlet (md_integrator.c)
#   neighbor/  cell lists and the Verlet list with a skin (md_neighbor.c)
#   observe/   what a run measures and writes: md_observe (cell statistics), md_output
#              (fields.csv, summary.json), md_output_phase (phase and species tables)
#   protocol/  the paper's protocol and runs that survive being killed: md_protocol, md_run.h,
#              md_checkpoint, md_batch (runs on worker threads)
#   sweep/     parameter sweeps (md_sweep)
#   cli/       the program md: md_main.c (every command), md_bench (timing for `md bench`)
# Every folder is on the include path, so #include "md_x.h" works from anywhere.
set(MD_DIRS core force integrate neighbor observe protocol sweep cli)
add_library(gv_md STATIC core/md_params.c core/md_system.c neighbor/md_neighbor.c force/md_force.c
            integrate/md_integrator.c observe/md_observe.c protocol/md_protocol.c
            protocol/md_checkpoint.c protocol/md_batch.c sweep/md_sweep.c observe/md_output.c
            observe/md_output_phase.c cli/md_bench.c cli/md_lammps.c)
list(TRANSFORM MD_DIRS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE MD_INCLUDE_DIRS)
target_include_directories(gv_md PUBLIC ${MD_INCLUDE_DIRS})
target_link_libraries(gv_md PUBLIC gv_common GSL::gsl cjson Threads::Threads ${MATH_LIB})
# the worker pool of the threaded force loop and integrator updates (md.h, "threads")
target_sources(gv_md PRIVATE core/md_threads.c)

add_executable(md cli/md_main.c)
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
