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

# command lines: md's (md/cli/md_main.c, compiled in with main renamed and md_sweep_load stopped)
# and haff's: each haff command's parse step (haff/cli/cmd_*.h), called directly, and main()
# for the rest. The command sources (HAFF_CLI_SRCS, haff/CMakeLists.txt) are compiled here
# once more with gv_check_output_path replaced by fuzz_check_output_path (fuzz_argv.h); an
# input is the arguments, one per line or NUL-separated.
set(FUZZ_HAFF_SCENE_C ${CMAKE_CURRENT_BINARY_DIR}/haff_default_scene.c)
add_custom_command(OUTPUT ${FUZZ_HAFF_SCENE_C}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/data/haff/default.scene
          -DOUT=${FUZZ_HAFF_SCENE_C} -DNAME=haff_default_scene -P ${CMAKE_SOURCE_DIR}/common/embed.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/data/haff/default.scene ${CMAKE_SOURCE_DIR}/common/embed.cmake)
add_executable(fuzz_argv_md fuzz_argv_md.c fuzz_argv_util.c)
target_link_libraries(fuzz_argv_md PRIVATE gv_md)
add_library(fuzz_haff_cli OBJECT ${HAFF_CLI_SRCS})
target_link_libraries(fuzz_haff_cli PUBLIC haff_lib)
target_include_directories(fuzz_haff_cli PUBLIC ${CMAKE_SOURCE_DIR}/haff/cli)
target_compile_definitions(fuzz_haff_cli PRIVATE gv_check_output_path=fuzz_check_output_path
  HAFF_SCIPY_SCRIPT="${CMAKE_SOURCE_DIR}/haff/bench_scipy.py")
add_executable(fuzz_argv_haff fuzz_argv_haff.c fuzz_argv_util.c ${FUZZ_HAFF_SCENE_C})
target_link_libraries(fuzz_argv_haff PRIVATE fuzz_haff_cli haff_lib)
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
