# Examples of using tpj from C and C++ against the shipped header and the built library.
#
#   cargo build --release
#   cmake -S examples-c -B build/examples && cmake --build build/examples
#
# TPJ_ROOT is the tpj source tree (include/tpj.h), TPJ_LIB_DIR the folder holding the
# built libtpj.so (default: TPJ_ROOT/target/release).
cmake_minimum_required(VERSION 3.16)
project(tpj_examples C CXX)

set(TPJ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." CACHE PATH "tpj source tree")
set(TPJ_LIB_DIR "${TPJ_ROOT}/target/release" CACHE PATH "folder holding libtpj.so")
set(CMAKE_C_STANDARD 11)
set(CMAKE_CXX_STANDARD 17)

# libtpj.so carries the SONAME libtpj.so.<ABI major>: programs linked against it look for
# that name at run time, so provide it in a folder on their run path.
set(TPJ_RUNTIME_DIR "${CMAKE_CURRENT_BINARY_DIR}/tpj-runtime")
file(MAKE_DIRECTORY "${TPJ_RUNTIME_DIR}")
file(CREATE_LINK "${TPJ_LIB_DIR}/libtpj.so" "${TPJ_RUNTIME_DIR}/libtpj.so.0" SYMBOLIC)
add_library(tpj SHARED IMPORTED GLOBAL)
set_target_properties(tpj PROPERTIES
  IMPORTED_LOCATION "${TPJ_LIB_DIR}/libtpj.so"
  IMPORTED_SONAME "libtpj.so.0"
  INTERFACE_INCLUDE_DIRECTORIES "${TPJ_ROOT}/include"
  INTERFACE_LINK_OPTIONS "LINKER:-rpath,${TPJ_RUNTIME_DIR}")

add_compile_options($<$<COMPILE_LANGUAGE:C>:-Wall> $<$<COMPILE_LANGUAGE:C>:-Wextra>
                    $<$<COMPILE_LANGUAGE:C>:-Werror> $<$<COMPILE_LANGUAGE:C>:-pedantic>)

add_executable(01_plan_and_sample 01_plan_and_sample.c)
target_link_libraries(01_plan_and_sample PRIVATE tpj)

add_executable(03_controller_loop 03_controller_loop.c)
target_link_libraries(03_controller_loop PRIVATE tpj)

# KDL and kdl_parser as Debian packages them (liborocos-kdl-dev, libkdl-parser-dev).
# kdl_parser's own CMake package drags in the ROS 2 build system, so it is found by hand.
option(TPJ_REQUIRE_KDL "fail when KDL or kdl_parser is missing" OFF)
find_package(orocos_kdl QUIET)
find_package(Eigen3 QUIET)
find_library(KDL_PARSER_LIBRARY kdl_parser)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
if(orocos_kdl_FOUND AND Eigen3_FOUND AND KDL_PARSER_LIBRARY AND KDL_PARSER_INCLUDE_DIR)
  add_executable(02_kdl_crosscheck 02_kdl_crosscheck.cpp)
  target_compile_options(02_kdl_crosscheck PRIVATE -Wall -Wextra -Werror)
  target_include_directories(02_kdl_crosscheck PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${KDL_PARSER_INCLUDE_DIR})
  target_link_libraries(02_kdl_crosscheck PRIVATE tpj ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY} Eigen3::Eigen)
elseif(TPJ_REQUIRE_KDL)
  message(FATAL_ERROR "KDL (liborocos-kdl-dev), kdl_parser (libkdl-parser-dev) or Eigen (libeigen3-dev) not found")
else()
  message(STATUS "KDL or kdl_parser not found: 02_kdl_crosscheck is not built")
endif()
