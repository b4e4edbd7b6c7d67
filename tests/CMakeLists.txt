# Tests: one program per module (tests/common, tests/haff, tests/md) plus CLI and regression
# tests. Labels: "unit", "cli", "slow" (long checks; CI may skip with -LE slow), "bench".
add_subdirectory(common)
add_subdirectory(haff)
add_subdirectory(md)
