# C and C++ tests of the C ABI, built with the system compilers against an installed tpj
# (include/tpj.h, libtpj.so, the CMake package) and run by ctest; scripts/test-c does all
# of this:
#
#   scripts/install --prefix /tmp/tpj
#   cmake -S tests/c -B target/c-tests -DCMAKE_PREFIX_PATH=/tmp/tpj
#   cmake --build target/c-tests && ctest --test-dir target/c-tests
cmake_minimum_required(VERSION 3.16)
project(tpj_c_tests C CXX)

get_filename_component(TPJ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(TPJ_ROOT "${TPJ_ROOT}" CACHE PATH "tpj source tree (robots, paths)")
find_package(tpj 0.1 CONFIG REQUIRED)
find_package(Threads REQUIRED)
# The KDL cross-check is part of the suite: it must not silently drop out.
set(TPJ_REQUIRE_KDL ON CACHE BOOL "fail when KDL or kdl_parser is missing" FORCE)

add_subdirectory("${TPJ_ROOT}/examples-c" examples)
enable_testing()

foreach(test plan_limits errors stats)
  add_executable(${test} ${test}.c)
  target_include_directories(${test} PRIVATE "${TPJ_ROOT}/examples-c")
  target_compile_options(${test} PRIVATE -Wall -Wextra -Werror -pedantic)
  target_link_libraries(${test} PRIVATE tpj::tpj Threads::Threads m)
endforeach()

set(R "${TPJ_ROOT}/robots")
add_test(NAME plan_limits COMMAND plan_limits
  ${R}/industrial6.urdf ${R}/paths/industrial6_fig6.csv
  ${R}/industrial6.urdf ${R}/paths/industrial6_pick.csv
  ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv
  ${R}/ur5e.urdf ${R}/paths/ur5e_pick.csv
  ${R}/ur5e.urdf ${R}/paths/ur5e_short.csv
  ${R}/panda.urdf ${R}/paths/panda_pick.csv
  ${R}/panda.urdf ${R}/paths/panda_short.csv)
add_test(NAME errors COMMAND errors ${R}/industrial6.urdf)
add_test(NAME stats COMMAND stats ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv)
add_test(NAME example_plan_and_sample COMMAND 01_plan_and_sample ${R}/industrial6.urdf)
add_test(NAME example_controller_loop COMMAND 03_controller_loop ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv --no-sleep)
foreach(robot industrial6 ur5e panda)
  add_test(NAME kdl_crosscheck_${robot} COMMAND 02_kdl_crosscheck ${R}/${robot}.urdf 300)
endforeach()
add_test(NAME abi_surface COMMAND ${CMAKE_COMMAND}
  -DLIBRARY=$<TARGET_FILE:tpj::tpj> -DHEADER=$<TARGET_PROPERTY:tpj::tpj,INTERFACE_INCLUDE_DIRECTORIES>/tpj.h
  -P ${CMAKE_CURRENT_SOURCE_DIR}/abi_surface.cmake)
