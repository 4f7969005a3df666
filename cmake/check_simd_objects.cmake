# SPDX-License-Identifier: MIT
# The one-definition proof of sidiff::simd (cmake/simd.cmake, src/simd/kernels.inc),
# run on the variants' object files after every build of the library and by
# ctest (simd.objects_export_only_their_table):
#
#   cmake -DNM=<nm> -DOBJECTS="a.o;b.o;..." -P check_simd_objects.cmake
#
# Each object kernels_<variant>.cpp.o must
# - define no weak symbol (W, w, V, v, u: an inline or template function or
#   variable the linker could merge with another translation unit's copy),
#   except DW.ref.__gxx_personality_v0 (the address of the C++ runtime's
#   personality routine, data and the same in every object);
# - define exactly one global symbol, its table sidiff::simd::<variant>::kernels;
# - reference nothing but libm's pow/powf, the mem* builtins, the C++
#   personality routine (and the sanitizers' hooks in a sanitizer build): no
#   allocation, no exception, no I/O.
if(NOT NM OR NOT OBJECTS)
  message(FATAL_ERROR "check_simd_objects.cmake: needs -DNM=... -DOBJECTS=...")
endif()
set(failures "")
set(checked 0)
foreach(obj IN LISTS OBJECTS)
  get_filename_component(file "${obj}" NAME)
  if(NOT file MATCHES "^kernels_([a-z0-9]+)\\.cpp\\.o(bj)?$")
    continue()
  endif()
  set(variant "${CMAKE_MATCH_1}")
  math(EXPR checked "${checked} + 1")
  execute_process(COMMAND "${NM}" -C "${obj}" OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "check_simd_objects.cmake: ${NM} failed on ${obj}")
  endif()
  string(REPLACE "\n" ";" lines "${out}")
  set(globals 0)
  foreach(line IN LISTS lines)
    if(line MATCHES "^[0-9a-fA-F]* *([A-Za-z?-]) (.*)$")
      set(type "${CMAKE_MATCH_1}")
      set(sym "${CMAKE_MATCH_2}")
    else()
      continue()
    endif()
    if(type STREQUAL "U")
      if(NOT sym MATCHES "^(pow|powf|memcpy|memmove|memset|__gxx_personality_v0|__stack_chk_fail|_GLOBAL_OFFSET_TABLE_|__(asan|ubsan|sanitizer)_.*)$")
        string(APPEND failures "\n  ${file}: references ${sym}")
      endif()
    elseif(type MATCHES "^[WwVvu]$")
      if(NOT sym STREQUAL "DW.ref.__gxx_personality_v0")
        string(APPEND failures "\n  ${file}: weak symbol ${type} ${sym}")
      endif()
    elseif(type MATCHES "^[A-Z]$")
      if(sym STREQUAL "sidiff::simd::${variant}::kernels")
        math(EXPR globals "${globals} + 1")
      elseif(NOT sym MATCHES "^(__odr_asan|___asan)")  # the address sanitizer's own globals
        string(APPEND failures "\n  ${file}: global symbol ${type} ${sym}")
      endif()
    endif()
  endforeach()
  if(NOT globals EQUAL 1)
    string(APPEND failures "\n  ${file}: does not define sidiff::simd::${variant}::kernels once")
  endif()
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "check_simd_objects.cmake: no kernels_<variant> object among ${OBJECTS}")
endif()
if(failures)
  message(FATAL_ERROR "sidiff::simd: a variant's object shares code with other translation units "
                      "(build the kernels with optimisation, so that `flatten` inlines everything):${failures}")
endif()
message(STATUS "sidiff::simd: ${checked} variant objects export only their table, no weak symbol")
