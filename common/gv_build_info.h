/* gv_build_info.h: values fixed at build time (the generated gv_build_info.c). */
#ifndef GV_BUILD_INFO_H
#define GV_BUILD_INFO_H
#define GV_PROJECT_VERSION "0.1.0"
extern const char gv_build_git_hash[];
#endif
