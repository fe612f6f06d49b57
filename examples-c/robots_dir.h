/* Where the examples find the shipped robots and paths by default: the installed tpj's
 * share/tpj/robots (tpj_ROBOTS_DIR of its CMake package, passed by examples-c/CMakeLists.txt),
 * so that they run from any working directory; the source tree's robots/ when an example
 * is compiled by hand without it. */
#ifndef TPJ_EXAMPLES_ROBOTS_DIR_H
#define TPJ_EXAMPLES_ROBOTS_DIR_H
#ifndef TPJ_ROBOTS_DIR
#define TPJ_ROBOTS_DIR "robots"
#endif
#endif
