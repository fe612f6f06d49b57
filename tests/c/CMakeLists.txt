# C and C++ tests of the C ABI, built with the system compilers against an installed tpj
# (include/tpj.h, libtpj.so, the CMake package) and run by ctest; scripts/test-c does all
# of this:
#
#   scripts/install --prefix /tmp/tpj
#   cmake -S tests/c -B target/c-tests -DCMAKE_PREFIX_PATH=/tmp/tpj \
#         -DTPJ_SIM_MASTER_LIBRARY=$PWD/target/release/libtpj_sim_master.so
#   cmake --build target/c-tests && ctest --test-dir target/c-tests
cmake_minimum_required(VERSION 3.16)
project(tpj_c_tests C CXX)

get_filename_component(TPJ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(TPJ_ROOT "${TPJ_ROOT}" CACHE PATH "tpj source tree (robots, paths)")
find_package(tpj 0.2 CONFIG REQUIRED)
find_package(Threads REQUIRED)
# The KDL cross-check is part of the suite: it must not silently drop out.
set(TPJ_REQUIRE_KDL ON CACHE BOOL "fail when KDL or kdl_parser is missing" FORCE)
# So is the example of a master of one's own: scripts/test-c passes the shim cargo built.
set(TPJ_REQUIRE_SIM_MASTER ON CACHE BOOL "fail when TPJ_SIM_MASTER_LIBRARY is not given" FORCE)

add_subdirectory("${TPJ_ROOT}/examples-c" examples)
enable_testing()

foreach(test plan_limits errors stats plan_report null_arguments nonfinite sizes struct_sizes plan_options last_error threads executor end_state time_law position_limits robot_identity mass_matrix cycle)
  add_executable(${test} ${test}.c)
  target_include_directories(${test} PRIVATE "${TPJ_ROOT}/examples-c")
  target_compile_options(${test} PRIVATE -Wall -Wextra -Werror -pedantic)
  target_link_libraries(${test} PRIVATE tpj::tpj Threads::Threads m)
endforeach()

# tpj.hpp over the whole C API, as C++17 and as C++20, with conversion warnings as errors.
foreach(std 17 20)
  add_executable(cpp_api_${std} cpp_api.cpp)
  set_target_properties(cpp_api_${std} PROPERTIES CXX_STANDARD ${std} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_options(cpp_api_${std} PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Werror)
  target_link_libraries(cpp_api_${std} PRIVATE tpj::tpj Threads::Threads)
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
add_test(NAME plan_report COMMAND plan_report ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv)
add_test(NAME null_arguments COMMAND null_arguments ${R}/industrial6.urdf)
add_test(NAME nonfinite COMMAND nonfinite ${R}/industrial6.urdf)
add_test(NAME sizes COMMAND sizes ${R}/industrial6.urdf)
add_test(NAME struct_sizes COMMAND struct_sizes ${R}/industrial6.urdf)
add_test(NAME plan_options COMMAND plan_options ${R}/industrial6.urdf)
add_test(NAME last_error COMMAND last_error)
add_test(NAME threads COMMAND threads ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv)
add_test(NAME executor COMMAND executor ${R}/industrial6.urdf)
add_test(NAME end_state COMMAND end_state ${R}/industrial6.urdf)
add_test(NAME time_law COMMAND time_law ${R}/industrial6.urdf)
add_test(NAME position_limits COMMAND position_limits ${R}/ur5e.urdf)
add_test(NAME mass_matrix COMMAND mass_matrix ${R}/industrial6.urdf)
add_test(NAME robot_identity COMMAND robot_identity ${R}/ur5e.urdf)
add_test(NAME cycle COMMAND cycle ${R}/industrial6.urdf)
add_test(NAME cpp_api_17 COMMAND cpp_api_17 ${R}/ur5e.urdf ${R}/industrial6.urdf)
add_test(NAME cpp_api_20 COMMAND cpp_api_20 ${R}/ur5e.urdf ${R}/industrial6.urdf)
add_test(NAME example_plan_and_sample COMMAND 01_plan_and_sample ${R}/industrial6.urdf)
# With no arguments, from a directory without robots/: the installed robots are found.
add_test(NAME example_defaults_from_anywhere COMMAND 01_plan_and_sample WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME example_controller_loop_defaults COMMAND 03_controller_loop --no-sleep WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME example_controller_loop COMMAND 03_controller_loop ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv --no-sleep)
# One second of the real 1 ms loop (sleeping to deadlines, SCHED_FIFO where permitted).
add_test(NAME example_controller_loop_realtime COMMAND 03_controller_loop ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv --cycles 1000)
add_test(NAME example_execute COMMAND 05_execute ${R}/industrial6.urdf sim:6 ${CMAKE_CURRENT_BINARY_DIR}/execute_record.csv)
# A controller's own master (emulated drives behind master.h) stepping tpj_cycle_step: to
# the end within the following-error limit, and stopped mid-motion (the program checks).
add_test(NAME example_own_master COMMAND 06_own_master ${R}/industrial6.urdf sim:6)
add_test(NAME example_own_master_stop COMMAND 06_own_master ${R}/industrial6.urdf sim:6 --stop-at 0.3)
add_test(NAME example_replace_topp_stage COMMAND 04_replace_topp_stage ${R}/industrial6.urdf ${R}/paths/industrial6_pick.csv)
# Random states and a jerk-limited trajectory along each shipped path (<robot>_<name>.csv).
foreach(path industrial6_fig6 industrial6_pick industrial6_short ur5e_pick ur5e_short panda_pick panda_short)
  string(REGEX REPLACE "_[^_]*$" "" robot "${path}")
  add_test(NAME kdl_crosscheck_${path} COMMAND 02_kdl_crosscheck ${R}/${robot}.urdf ${R}/paths/${path}.csv --samples 300)
endforeach()
# The same with a 3.5 kg payload on the tip (tpj_robot_set_payload vs a KDL segment).
add_test(NAME kdl_crosscheck_ur5e_payload COMMAND 02_kdl_crosscheck ${R}/ur5e.urdf ${R}/paths/ur5e_pick.csv
  --samples 300 --payload 3.5,0.01,-0.02,0.08,0.02,0.001,-0.002,0.03,0.0005,0.015)
add_test(NAME abi_surface COMMAND ${CMAKE_COMMAND}
  -DLIBRARY=$<TARGET_FILE:tpj::tpj> -DHEADER=$<TARGET_PROPERTY:tpj::tpj,INTERFACE_INCLUDE_DIRECTORIES>/tpj.h
  -P ${CMAKE_CURRENT_SOURCE_DIR}/abi_surface.cmake)

# ==== Sanitizer and valgrind runs ====================================================
# The whole suite above (tests and examples) once more, in a build tree of its own, with
# one of these options:
#
#   -DTPJ_SANITIZE=ON  every test and example compiled and linked with AddressSanitizer
#                      and UndefinedBehaviorSanitizer; any report fails its test.
#   -DTPJ_VALGRIND=ON  every test program run under valgrind memcheck; an error or a
#                      definite leak fails its test (suppressions: valgrind.supp). The
#                      tests that plan long paths run a lighter argument set instead
#                      (<test>_valgrind, the original shown as disabled).
#
# libtpj.so (Rust) is not instrumented by the sanitizers; the C and C++ code is, and
# libtpj's heap goes through the checking allocator in both runs.
option(TPJ_SANITIZE "build the tests and examples with ASan and UBSan" OFF)
option(TPJ_VALGRIND "run the tests under valgrind memcheck" OFF)
if(TPJ_SANITIZE AND TPJ_VALGRIND)
  message(FATAL_ERROR "TPJ_SANITIZE and TPJ_VALGRIND need separate build trees")
endif()

# Every program built here and in examples-c.
get_property(_tpj_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
get_property(_tpj_example_targets DIRECTORY "${TPJ_ROOT}/examples-c" PROPERTY BUILDSYSTEM_TARGETS)
set(_tpj_programs "")
foreach(_tpj_target IN LISTS _tpj_targets _tpj_example_targets)
  get_target_property(_tpj_type ${_tpj_target} TYPE)
  if(_tpj_type STREQUAL "EXECUTABLE")
    list(APPEND _tpj_programs ${_tpj_target})
  endif()
endforeach()

if(TPJ_SANITIZE)
  foreach(_tpj_target IN LISTS _tpj_programs)
    set_property(TARGET ${_tpj_target} APPEND PROPERTY COMPILE_OPTIONS
      -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
    set_property(TARGET ${_tpj_target} APPEND PROPERTY LINK_OPTIONS -fsanitize=address,undefined)
  endforeach()
  get_property(_tpj_tests DIRECTORY PROPERTY TESTS)
  set_property(TEST ${_tpj_tests} APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1"
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
endif()

if(TPJ_VALGRIND)
  find_program(TPJ_VALGRIND_COMMAND valgrind)
  if(NOT TPJ_VALGRIND_COMMAND)
    message(FATAL_ERROR "TPJ_VALGRIND: valgrind not found (Debian: apt-get install valgrind)")
  endif()
  # CMake puts a target's CROSSCOMPILING_EMULATOR in front of every add_test command that
  # names that target, so this wraps exactly the test programs (not the cmake/sh checks).
  # somalloc=nouserintercepts: 03_controller_loop defines malloc itself (to count
  # allocations) and forwards to the C library's, which memcheck then checks.
  set(_tpj_memcheck ${TPJ_VALGRIND_COMMAND} --tool=memcheck -q --error-exitcode=1
    --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite
    --soname-synonyms=somalloc=nouserintercepts
    --suppressions=${CMAKE_CURRENT_SOURCE_DIR}/valgrind.supp)
  foreach(_tpj_target IN LISTS _tpj_programs)
    set_property(TARGET ${_tpj_target} PROPERTY CROSSCOMPILING_EMULATOR ${_tpj_memcheck})
  endforeach()
  # Lighter argument sets (memcheck is 30-50x slower; planning the long paths with the
  # jerk method would take minutes): the short paths of every robot, and the
  # KDL cross-check's random states without a path on the robots of the long paths.
  set(_tpj_heavy plan_limits example_replace_topp_stage)
  add_test(NAME plan_limits_valgrind COMMAND plan_limits
    ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv
    ${R}/ur5e.urdf ${R}/paths/ur5e_short.csv
    ${R}/panda.urdf ${R}/paths/panda_short.csv)
  add_test(NAME example_replace_topp_stage_valgrind COMMAND 04_replace_topp_stage
    ${R}/industrial6.urdf ${R}/paths/industrial6_short.csv)
  foreach(path industrial6_fig6 industrial6_pick ur5e_pick panda_pick)
    string(REGEX REPLACE "_[^_]*$" "" robot "${path}")
    list(APPEND _tpj_heavy kdl_crosscheck_${path})
    add_test(NAME kdl_crosscheck_${path}_valgrind COMMAND 02_kdl_crosscheck ${R}/${robot}.urdf --samples 300)
  endforeach()
  list(APPEND _tpj_heavy kdl_crosscheck_ur5e_payload)
  add_test(NAME kdl_crosscheck_ur5e_payload_valgrind COMMAND 02_kdl_crosscheck ${R}/ur5e.urdf --samples 300
    --payload 3.5,0.01,-0.02,0.08,0.02,0.001,-0.002,0.03,0.0005,0.015)
  set_tests_properties(${_tpj_heavy} PROPERTIES DISABLED TRUE)
  # `executor` asserts the lost-frame window's limit only where the servo loop runs in
  # real time (tests/c/executor.c, fault_criteria).
  set_tests_properties(executor PROPERTIES ENVIRONMENT TPJ_TEST_MEMCHECK=1)
endif()
if(TPJ_SANITIZE OR TPJ_VALGRIND)
  # The programs that run a 1 ms servo loop on emulated drives, each alone: under the
  # instrumentation their cycles come late and lose replies (the examples tolerate that:
  # they count lost frames and overruns but do not stop on them), and beside the other
  # instrumented tests on two cores twenty cycles in a row can go without a reply, which
  # is a lost link; and `executor`, whose one-in-25 dropped frames must stay within 10
  # per 100 cycles, lost 11 in one window under valgrind (the frames of late cycles time
  # out too; that limit is no longer asserted there, see above).
  set_tests_properties(example_execute example_own_master example_own_master_stop
    executor struct_sizes PROPERTIES RUN_SERIAL TRUE)
endif()
# ==== end of the sanitizer and valgrind runs ==========================================
