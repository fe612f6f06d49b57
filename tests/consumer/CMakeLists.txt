# A project outside the tpj tree that uses an installed tpj through its CMake package:
#
#   cmake -S tests/consumer -B build/consumer -DCMAKE_PREFIX_PATH=/tmp/tpj
#   cmake --build build/consumer && ctest --test-dir build/consumer
#
# It builds the same C program against the shared and the static library, and a C++
# program, all with warnings as errors in strict C99 and C++17.
cmake_minimum_required(VERSION 3.16)
project(tpj_consumer C CXX)

find_package(tpj 0.1 CONFIG REQUIRED)
enable_testing()

set(strict -Wall -Wextra -Wpedantic -Werror)
add_executable(consumer consumer.c)
add_executable(consumer_static consumer.c)
add_executable(consumer_cpp consumer.cpp)
set_target_properties(consumer consumer_static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
set_target_properties(consumer_cpp PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(consumer PRIVATE tpj::tpj m)
target_link_libraries(consumer_static PRIVATE tpj::tpj_static m)
target_link_libraries(consumer_cpp PRIVATE tpj::tpj)
foreach(target consumer consumer_static consumer_cpp)
  target_compile_options(${target} PRIVATE ${strict})
  add_test(NAME ${target} COMMAND ${target})
endforeach()
