# ABI discipline of an installed tpj, checked on the files a user links against:
#  - the dynamic symbols libtpj.so defines are exactly the functions tpj.h declares (no
#    leaked Rust symbols, nothing undocumented, nothing declared but missing);
#  - its SONAME is libtpj.so.<TPJ_VERSION_MAJOR of the header>.
#
#   cmake -DLIBRARY=/prefix/lib/libtpj.so.X.Y.Z -DHEADER=/prefix/include/tpj.h -P abi_surface.cmake
foreach(var LIBRARY HEADER)
  if(NOT EXISTS "${${var}}")
    message(FATAL_ERROR "${var} '${${var}}' does not exist")
  endif()
endforeach()

execute_process(COMMAND nm -D --defined-only "${LIBRARY}"
  OUTPUT_VARIABLE nm_out RESULT_VARIABLE nm_rc)
if(NOT nm_rc EQUAL 0)
  message(FATAL_ERROR "nm -D failed on ${LIBRARY}")
endif()
string(REGEX MATCHALL "[0-9a-f]+ [A-Za-z] [^\n]+" symbol_lines "${nm_out}")
set(exported "")
foreach(line IN LISTS symbol_lines)
  string(REGEX REPLACE "^[0-9a-f]+ [A-Za-z] " "" name "${line}")
  list(APPEND exported "${name}")
endforeach()

file(READ "${HEADER}" header)
# Declarations only: lines that start with a type. Comments and the convenience macros
# (#define tpj_plan_options_default(...)) name functions too, but are no symbols.
string(REGEX MATCHALL "\n[A-Za-z][^\n(]*tpj_[a-z0-9_]+\\(" declarations "${header}")
string(REGEX MATCHALL "tpj_[a-z0-9_]+\\(" calls "${declarations}")
set(declared "")
foreach(call IN LISTS calls)
  string(REPLACE "(" "" name "${call}")
  list(APPEND declared "${name}")
endforeach()
list(REMOVE_DUPLICATES declared)
list(SORT exported)
list(SORT declared)

set(leaked "${exported}")
list(REMOVE_ITEM leaked ${declared})
set(missing "${declared}")
list(REMOVE_ITEM missing ${exported})
if(leaked OR missing)
  message(FATAL_ERROR "exported symbols differ from tpj.h:\n  exported but not declared: ${leaked}\n  declared but not exported: ${missing}")
endif()
list(LENGTH declared count)

string(REGEX MATCH "#define TPJ_VERSION_MAJOR ([0-9]+)" _ "${header}")
set(major "${CMAKE_MATCH_1}")
execute_process(COMMAND readelf -d "${LIBRARY}" OUTPUT_VARIABLE dynamic)
string(REGEX MATCH "Library soname: \\[([^]]+)\\]" _ "${dynamic}")
if(NOT CMAKE_MATCH_1 STREQUAL "libtpj.so.${major}")
  message(FATAL_ERROR "SONAME is '${CMAKE_MATCH_1}', the header's ABI major is ${major}: expected libtpj.so.${major}")
endif()
message(STATUS "${count} exported symbols, all declared in tpj.h; SONAME libtpj.so.${major}")
