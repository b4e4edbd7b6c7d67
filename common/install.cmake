# install.cmake (included by the top-level CMakeLists.txt): what `cmake --install` puts under
# the prefix:
#   bin/                      haff, md
#   LIBDIR/                   libgvbox_{common,haff,md}.so.MAJOR.MINOR.PATCH (SONAME .so.MAJOR,
#                             with the .so link) and libgvbox_{common,haff,md}.a
#   include/gvbox/            gvbox.h, gvbox_haff.h, gvbox_md.h (the public interface)
#   LIBDIR/pkgconfig/         gvbox-common.pc, gvbox-haff.pc, gvbox-md.pc, gvbox.pc (all)
#   LIBDIR/cmake/gvbox/       find_package(gvbox): gvbox::common, gvbox::haff, gvbox::md
#                             (shared); with COMPONENTS static also gvbox::common_static,
#                             gvbox::haff_static, gvbox::md_static
#   GV_PYTHON_DIR/gvbox/      the Python module (ctypes over the shared libraries)
# The pkg-config files and the CMake package are relocatable: they find the prefix from
# their own place, so `cmake --install build --prefix P` works for any P.

# the public header's version is the project's
file(STRINGS ${CMAKE_SOURCE_DIR}/common/gvbox.h gv_hdr_version REGEX "#define GVBOX_VERSION_STRING")
if(NOT gv_hdr_version MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "common/gvbox.h: ${gv_hdr_version}, but the project is ${PROJECT_VERSION}")
endif()
file(STRINGS ${CMAKE_SOURCE_DIR}/common/gv_build_info.h gv_info_version REGEX "GV_PROJECT_VERSION")
if(NOT gv_info_version MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "common/gv_build_info.h: ${gv_info_version}, but the project is ${PROJECT_VERSION}")
endif()

install(TARGETS haff md RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_SOURCE_DIR}/common/gvbox.h ${CMAKE_SOURCE_DIR}/haff/api/gvbox_haff.h
              ${CMAKE_SOURCE_DIR}/md/api/gvbox_md.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gvbox)
set(gv_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/gvbox)
install(TARGETS gv_common haff_lib gv_md EXPORT gvboxStaticTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT gvboxStaticTargets NAMESPACE gvbox:: DESTINATION ${gv_cmake_dir})
if(GV_SHARED)
  install(TARGETS gvbox_common gvbox_haff gvbox_md EXPORT gvboxTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT gvboxTargets NAMESPACE gvbox:: DESTINATION ${gv_cmake_dir})
endif()

# the CMake package
file(WRITE ${CMAKE_BINARY_DIR}/gvboxConfig.cmake
"# gvbox ${PROJECT_VERSION}: find_package(gvbox [COMPONENTS static]).
# Targets: gvbox::common, gvbox::haff, gvbox::md (shared libraries; headers <gvbox/gvbox_haff.h>,
# <gvbox/gvbox_md.h>). COMPONENTS static adds gvbox::common_static, gvbox::haff_static and
# gvbox::md_static, which need GSL, SUNDIALS (6 or later) and cJSON found here.
include(CMakeFindDependencyMacro)
if(EXISTS \${CMAKE_CURRENT_LIST_DIR}/gvboxTargets.cmake)
  include(\${CMAKE_CURRENT_LIST_DIR}/gvboxTargets.cmake)
endif()
if(\"static\" IN_LIST gvbox_FIND_COMPONENTS)
  find_dependency(GSL)
  find_dependency(SUNDIALS 6 COMPONENTS kinsol idas nvecserial sunmatrixband sunlinsolband
                  sunlinsoldense sunmatrixdense sunlinsolspgmr)
  find_dependency(cJSON)
  find_dependency(Threads)
  include(\${CMAKE_CURRENT_LIST_DIR}/gvboxStaticTargets.cmake)
  set(gvbox_static_FOUND TRUE)
endif()
")
include(CMakePackageConfigHelpers)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/gvboxConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/gvboxConfig.cmake ${CMAKE_BINARY_DIR}/gvboxConfigVersion.cmake
        DESTINATION ${gv_cmake_dir})

# pkg-config files, relocatable: prefix from ${pcfiledir} (LIBDIR/pkgconfig)
set(gv_up "")
string(REPLACE "/" ";" gv_libdir_parts "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
foreach(part IN LISTS gv_libdir_parts)
  string(APPEND gv_up "/..")
endforeach()
set(gv_pc_head "prefix=\${pcfiledir}${gv_up}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}
")
set(gv_sundials_libs "-lsundials_kinsol -lsundials_idas -lsundials_nvecserial -lsundials_sunmatrixband -lsundials_sunlinsolband -lsundials_sunlinsolspgmr")
file(WRITE ${CMAKE_BINARY_DIR}/pkgconfig/gvbox-common.pc "${gv_pc_head}
Name: gvbox-common
Description: gvbox (vibrated granular bed): scenes, errors, profiles and tables
Version: ${PROJECT_VERSION}
Requires.private: gsl libcjson
Libs: -L\${libdir} -lgvbox_common
Libs.private: -lsundials_generic -lm
Cflags: -I\${includedir}
")
file(WRITE ${CMAKE_BINARY_DIR}/pkgconfig/gvbox-haff.pc "${gv_pc_head}
Name: gvbox-haff
Description: gvbox continuum theory of a vibrated bed (Haff's equations, kinetic closure)
Version: ${PROJECT_VERSION}
Requires: gvbox-common = ${PROJECT_VERSION}
Requires.private: gsl libcjson
Libs: -L\${libdir} -lgvbox_haff
Libs.private: ${gv_sundials_libs} -lm
Cflags: -I\${includedir}
")
file(WRITE ${CMAKE_BINARY_DIR}/pkgconfig/gvbox-md.pc "${gv_pc_head}
Name: gvbox-md
Description: gvbox 2D soft-disk molecular dynamics of a vibrated bed
Version: ${PROJECT_VERSION}
Requires: gvbox-common = ${PROJECT_VERSION}
Requires.private: gsl libcjson
Libs: -L\${libdir} -lgvbox_md
Libs.private: -lpthread -lm
Cflags: -I\${includedir}
")
file(WRITE ${CMAKE_BINARY_DIR}/pkgconfig/gvbox.pc "${gv_pc_head}
Name: gvbox
Description: gvbox: continuum theory and molecular dynamics of a vibrated granular bed
Version: ${PROJECT_VERSION}
Requires: gvbox-haff = ${PROJECT_VERSION}, gvbox-md = ${PROJECT_VERSION}
Cflags: -I\${includedir}
")
install(FILES ${CMAKE_BINARY_DIR}/pkgconfig/gvbox-common.pc ${CMAKE_BINARY_DIR}/pkgconfig/gvbox-haff.pc
              ${CMAKE_BINARY_DIR}/pkgconfig/gvbox-md.pc ${CMAKE_BINARY_DIR}/pkgconfig/gvbox.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# the Python module: installed with a _config.py that names the libraries' directory relative
# to the module (relocatable like the rest)
if(GV_SHARED)
  set(GV_PYTHON_DIR "lib/python3/dist-packages" CACHE STRING
      "Where `cmake --install` puts the Python module gvbox, relative to the prefix")
  file(RELATIVE_PATH gv_py_rel /p/${GV_PYTHON_DIR}/gvbox /p/${CMAKE_INSTALL_LIBDIR})
  file(WRITE ${CMAKE_BINARY_DIR}/python-install/_config.py
       "# generated by common/install.cmake: the libraries, relative to this module\nLIBDIR = \"${gv_py_rel}\"\n")
  install(FILES ${CMAKE_SOURCE_DIR}/common/python/gvbox/__init__.py
                ${CMAKE_BINARY_DIR}/python-install/_config.py
          DESTINATION ${GV_PYTHON_DIR}/gvbox)
endif()
