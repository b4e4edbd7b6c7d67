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
