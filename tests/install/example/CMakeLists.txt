# A user's project built against an installed gvbox with find_package (tests/install).
cmake_minimum_required(VERSION 3.18)
project(gvbox_example LANGUAGES C)
find_package(gvbox 0.1 REQUIRED)
add_executable(example example.c)
target_link_libraries(example PRIVATE gvbox::haff gvbox::md)
