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
#   api/       the public interface gvbox_md.h (run a scene, read a run)
# Every folder is on the include path, so #include "md_x.h" works from anywhere.
set(MD_DIRS core force integrate neighbor observe protocol sweep cli api)
set(MD_LIB_SRCS core/md_params.c core/md_system.c neighbor/md_neighbor.c force/md_force.c
    integrate/md_integrator.c observe/md_observe.c protocol/md_protocol.c
    protocol/md_checkpoint.c protocol/md_batch.c sweep/md_sweep.c observe/md_output.c
    observe/md_output_phase.c cli/md_bench.c cli/md_lammps.c api/gvbox_md.c
    core/md_threads.c) # the worker pool of the threaded force loop and integrator updates
list(TRANSFORM MD_DIRS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE MD_INCLUDE_DIRS)
# gv_md: the static library (installed as libgvbox_md.a); gvbox_md: the shared one
# (libgvbox_md.so.MAJOR), exporting only the public interface api/gvbox_md.h.
add_library(gv_md STATIC ${MD_LIB_SRCS})
target_include_directories(gv_md PUBLIC "$<BUILD_INTERFACE:${MD_INCLUDE_DIRS}>"
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gv_md PUBLIC gv_common GSL::gsl cjson Threads::Threads ${MATH_LIB})
set_target_properties(gv_md PROPERTIES OUTPUT_NAME gvbox_md EXPORT_NAME md_static)
if(GV_SHARED)
  add_library(gvbox_md SHARED ${MD_LIB_SRCS})
  target_include_directories(gvbox_md PUBLIC "$<BUILD_INTERFACE:${MD_INCLUDE_DIRS}>"
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(gvbox_md PUBLIC gvbox_common PRIVATE GSL::gsl cjson Threads::Threads
                        ${MATH_LIB})
  gv_shared_library(gvbox_md md HIDDEN)
endif()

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
