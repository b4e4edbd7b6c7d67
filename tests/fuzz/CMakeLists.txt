# tests/fuzz: libFuzzer targets (clang only, -DGV_FUZZ=ON). The bounded run is a CTest test with
# the label "fuzz", which the quick start and CI exclude; run it by hand:
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DGV_FUZZ=ON && cmake --build build-fuzz -j2
#   ctest --test-dir build-fuzz -L fuzz --output-on-failure
add_executable(fuzz_scene fuzz_scene.c)
target_link_libraries(fuzz_scene PRIVATE haff_lib gv_md)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
set(GV_FUZZ_SECONDS 600 CACHE STRING "seconds of the bounded fuzz run")
# new inputs go to a corpus in the build tree; the seed corpus in the sources is only read
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus)
add_test(NAME fuzz_scene
         COMMAND fuzz_scene ${CMAKE_CURRENT_BINARY_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus
                 -max_total_time=${GV_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/)
set_tests_properties(fuzz_scene PROPERTIES LABELS "fuzz" TIMEOUT 7200)

# sweep files (md sweep's parser and point validation) and md outputs (haff compare's reader)
foreach(t sweep mdrun)
  add_executable(fuzz_${t} fuzz_${t}.c)
  target_link_libraries(fuzz_${t} PRIVATE gv_md gv_common)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_${t})
  add_test(NAME fuzz_${t}
           COMMAND fuzz_${t} ${CMAKE_CURRENT_BINARY_DIR}/corpus_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus_${t}
                   -max_total_time=${GV_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${t}-)
  set_tests_properties(fuzz_${t} PROPERTIES LABELS "fuzz" TIMEOUT 7200)
endforeach()

# command lines: md's (md/md_main.c) and haff's (haff/cli/main.c, and the option parsing of
# haff/cli/cmd_asymptotics.c, cmd_bench.c, cmd_fit.c, analysis/compare.c and paper.c). The targets compile the programs'
# sources in (fuzz_argv_*.c, with main renamed and stand-ins for the first step of work);
# an input is the arguments, one per line or NUL-separated.
set(FUZZ_HAFF_SCENE_C ${CMAKE_CURRENT_BINARY_DIR}/haff_default_scene.c)
add_custom_command(OUTPUT ${FUZZ_HAFF_SCENE_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/data/haff/default.scene
          -DOUT=${FUZZ_HAFF_SCENE_C} -DNAME=haff_default_scene -P ${CMAKE_SOURCE_DIR}/common/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/data/haff/default.scene ${CMAKE_SOURCE_DIR}/common/embed.cmake)
add_executable(fuzz_argv_md fuzz_argv_md.c fuzz_argv_util.c)
target_link_libraries(fuzz_argv_md PRIVATE gv_md)
add_executable(fuzz_argv_haff fuzz_argv_haff.c ${CMAKE_SOURCE_DIR}/haff/cli/args.c fuzz_argv_haff_asymptotics.c fuzz_argv_haff_bench.c
               fuzz_argv_haff_compare.c
               fuzz_argv_haff_fit.c fuzz_argv_haff_paper.c fuzz_argv_util.c ${FUZZ_HAFF_SCENE_C})
target_link_libraries(fuzz_argv_haff PRIVATE haff_lib)
target_include_directories(fuzz_argv_haff PRIVATE ${CMAKE_SOURCE_DIR}/haff/cli)
target_compile_definitions(fuzz_argv_haff PRIVATE
  HAFF_SCIPY_SCRIPT="${CMAKE_SOURCE_DIR}/haff/bench_scipy.py")
foreach(t argv_md argv_haff)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_${t})
  # -close_fd_mask=3: the programs' help and messages (libFuzzer's own output stays)
  add_test(NAME fuzz_${t}
           COMMAND fuzz_${t} ${CMAKE_CURRENT_BINARY_DIR}/corpus_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus_${t}
                   -max_total_time=${GV_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -max_len=8192 -close_fd_mask=3 -dict=${CMAKE_CURRENT_SOURCE_DIR}/${t}.dict
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/${t}-)
  set_tests_properties(fuzz_${t} PROPERTIES LABELS "fuzz" TIMEOUT 7200)
endforeach()
