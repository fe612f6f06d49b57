# Examples of using tpj from C and C++, built against an installed tpj exactly as a user's
# project is:
#
#   scripts/install --prefix /tmp/tpj
#   cmake -S examples-c -B build/examples -DCMAKE_PREFIX_PATH=/tmp/tpj \
#         -DTPJ_SIM_MASTER_LIBRARY=$PWD/target/release/libtpj_sim_master.so   (for 06)
#   cmake --build build/examples
cmake_minimum_required(VERSION 3.16)
project(tpj_examples C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_CXX_STANDARD 17)

# tpj::tpj: libtpj.so with include/tpj.h and include/tpj.hpp; tpj_ROBOTS_DIR: the
# installed robots, the examples' defaults wherever they are run from.
find_package(tpj 0.2 CONFIG REQUIRED)
add_compile_definitions(TPJ_ROBOTS_DIR="${tpj_ROBOTS_DIR}")

add_compile_options($<$<COMPILE_LANGUAGE:C>:-Wall> $<$<COMPILE_LANGUAGE:C>:-Wextra>
                    $<$<COMPILE_LANGUAGE:C>:-Werror> $<$<COMPILE_LANGUAGE:C>:-pedantic>)

add_executable(01_plan_and_sample 01_plan_and_sample.c)
target_link_libraries(01_plan_and_sample PRIVATE tpj::tpj)

# 03 runs its servo loop in a POSIX thread and finds the real malloc with dlsym.
find_package(Threads REQUIRED)
add_executable(03_controller_loop 03_controller_loop.c)
set_target_properties(03_controller_loop PROPERTIES C_EXTENSIONS OFF)
target_compile_options(03_controller_loop PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(03_controller_loop PRIVATE tpj::tpj Threads::Threads ${CMAKE_DL_LIBS} m)

# 05 executes on EtherCAT (emulated drives by default); a thread watches for Ctrl-C.
add_executable(05_execute 05_execute.c)
set_target_properties(05_execute PROPERTIES C_EXTENSIONS OFF)
target_link_libraries(05_execute PRIVATE tpj::tpj Threads::Threads)

# 06 drives a master of its own through master.h. Linked here against
# libtpj_sim_master.so (crates/tpj-sim-master: master.h on emulated drives, built by
# cargo), named by TPJ_SIM_MASTER_LIBRARY; a SOEM application links its own master.h
# implementation instead.
set(TPJ_SIM_MASTER_LIBRARY "" CACHE FILEPATH "libtpj_sim_master.so (cargo's release build)")
option(TPJ_REQUIRE_SIM_MASTER "fail when TPJ_SIM_MASTER_LIBRARY is not given" OFF)
if(EXISTS "${TPJ_SIM_MASTER_LIBRARY}")
  add_library(tpj_sim_master SHARED IMPORTED)
  set_target_properties(tpj_sim_master PROPERTIES IMPORTED_LOCATION "${TPJ_SIM_MASTER_LIBRARY}"
                                                  IMPORTED_NO_SONAME TRUE)
  add_executable(06_own_master 06_own_master.c)
  set_target_properties(06_own_master PROPERTIES C_EXTENSIONS OFF)
  target_link_libraries(06_own_master PRIVATE tpj::tpj tpj_sim_master Threads::Threads ${CMAKE_DL_LIBS} m)
else()
  set(_why "06_own_master is not built: TPJ_SIM_MASTER_LIBRARY ('${TPJ_SIM_MASTER_LIBRARY}') is not libtpj_sim_master.so; build it with cargo build --release -p tpj-sim-master and pass -DTPJ_SIM_MASTER_LIBRARY=<target>/release/libtpj_sim_master.so")
  if(TPJ_REQUIRE_SIM_MASTER)
    message(FATAL_ERROR "${_why}")
  endif()
  message(WARNING "${_why}")
endif()

# KDL and kdl_parser as Debian packages them (liborocos-kdl-dev, libkdl-parser-dev).
# kdl_parser's own CMake package drags in the ROS 2 build system, so it is found by hand.
option(TPJ_REQUIRE_KDL "fail when KDL or kdl_parser is missing" OFF)
find_package(orocos_kdl QUIET)
find_package(Eigen3 QUIET)
find_library(KDL_PARSER_LIBRARY kdl_parser)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
if(orocos_kdl_FOUND AND Eigen3_FOUND AND KDL_PARSER_LIBRARY AND KDL_PARSER_INCLUDE_DIR)
  add_executable(02_kdl_crosscheck 02_kdl_crosscheck.cpp)
  set_target_properties(02_kdl_crosscheck PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(02_kdl_crosscheck PRIVATE -Wall -Wextra -Wpedantic -Werror)
  target_include_directories(02_kdl_crosscheck PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${KDL_PARSER_INCLUDE_DIR})
  target_link_libraries(02_kdl_crosscheck PRIVATE tpj::tpj ${orocos_kdl_LIBRARIES} ${KDL_PARSER_LIBRARY} Eigen3::Eigen)
else()
  set(_missing "")
  if(NOT orocos_kdl_FOUND)
    list(APPEND _missing "liborocos-kdl-dev (orocos_kdl)")
  endif()
  if(NOT KDL_PARSER_LIBRARY OR NOT KDL_PARSER_INCLUDE_DIR)
    list(APPEND _missing "libkdl-parser-dev (kdl_parser)")
  endif()
  if(NOT Eigen3_FOUND)
    list(APPEND _missing "libeigen3-dev (Eigen3)")
  endif()
  list(JOIN _missing ", " _missing)
  set(_why "02_kdl_crosscheck is not built: missing ${_missing}; on Debian: apt-get install liborocos-kdl-dev libkdl-parser-dev libeigen3-dev")
  if(TPJ_REQUIRE_KDL)
    message(FATAL_ERROR "${_why}")
  endif()
  message(WARNING "${_why}")
endif()

# 04 needs Eigen (libeigen3-dev) but not KDL.
if(Eigen3_FOUND)
  add_executable(04_replace_topp_stage 04_replace_topp_stage.cpp)
  set_target_properties(04_replace_topp_stage PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(04_replace_topp_stage PRIVATE -Wall -Wextra -Wpedantic -Werror)
  target_link_libraries(04_replace_topp_stage PRIVATE tpj::tpj Eigen3::Eigen)
else()
  set(_why "04_replace_topp_stage is not built: missing libeigen3-dev (Eigen3); on Debian: apt-get install libeigen3-dev")
  if(TPJ_REQUIRE_KDL)
    message(FATAL_ERROR "${_why}")
  endif()
  message(WARNING "${_why}")
endif()
