cmake_minimum_required(VERSION 3.18)
project(gvbox VERSION 0.1.0 LANGUAGES C)

# Vibrated granular bed: Haff continuum solver (haff/) and 2D soft-sphere MD (md/).
# Dependencies come from Debian: libgsl-dev, libsundials-dev, libcjson-dev.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib) # the shared libraries

option(GV_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(GV_WERROR "Treat warnings as errors" OFF)
option(GV_NATIVE "Tune for this machine (-march=native); off for portable binaries" OFF)
option(GV_FUZZ "Build the libFuzzer targets (clang; everything instrumented with ASan/UBSan)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
                    -Wmissing-prototypes -Wformat=2)
if(GV_WERROR)
  add_compile_options(-Werror)
endif()
if(GV_NATIVE)
  add_compile_options(-march=native)
endif()
if(GV_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GV_FUZZ needs clang (libFuzzer): -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
option(GV_SHARED "Also build the shared libraries gvbox_common, gvbox_haff, gvbox_md" ON)
# A shared library of the public interface: position-independent, versioned with the SONAME
# lib<name>.so.MAJOR, installed with its RPATH at $ORIGIN (it finds libgvbox_common.so beside
# it), exported as gvbox::<export>. HIDDEN: only the functions marked GVBOX_API are exported.
function(gv_shared_library target export visibility)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR} EXPORT_NAME ${export}
    INSTALL_RPATH "$ORIGIN")
  target_compile_definitions(${target} PRIVATE GVBOX_BUILDING=1)
  if(visibility STREQUAL "HIDDEN")
    set_target_properties(${target} PROPERTIES C_VISIBILITY_PRESET hidden)
  endif()
endfunction()

find_package(GSL REQUIRED)
find_package(SUNDIALS 6 REQUIRED COMPONENTS kinsol idas nvecserial sunmatrixband sunlinsolband
             sunmatrixdense sunlinsoldense sunlinsolspgmr)
find_package(cJSON REQUIRED)
find_library(MATH_LIB m REQUIRED)
find_package(Threads REQUIRED)

enable_testing()

add_subdirectory(common)
add_subdirectory(haff)
add_subdirectory(md)
add_subdirectory(tests)
# cmake --install: libraries, headers, the programs, pkg-config files, the CMake package
include(common/install.cmake)

# The paper's figures and tables in one command (data/paper/reproduce.sh): md's sweeps
# (reusing data/md where the scene matches), haff fit, haff paper and the gnuplot figures,
# into build/reproduce. reproduce-quick runs no md (only the points data/md holds).
add_custom_target(reproduce
  COMMAND sh ${CMAKE_SOURCE_DIR}/data/paper/reproduce.sh ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_BINARY_DIR}/reproduce full
  DEPENDS md haff WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} USES_TERMINAL)
add_custom_target(reproduce-quick
  COMMAND sh ${CMAKE_SOURCE_DIR}/data/paper/reproduce.sh ${CMAKE_BINARY_DIR}/bin
          ${CMAKE_BINARY_DIR}/reproduce quick
  DEPENDS md haff WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} USES_TERMINAL)
# The calibration haff ships (data/haff/calibrate.sh): Haff's constants fitted to data/md and
# every closure's measured error against it, regenerated in the source tree.
add_custom_target(calibration
  COMMAND sh ${CMAKE_SOURCE_DIR}/data/haff/calibrate.sh ${CMAKE_BINARY_DIR}/bin
  DEPENDS haff WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} USES_TERMINAL)
