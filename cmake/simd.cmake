# SPDX-License-Identifier: MIT
# sidiff::simd: the bank kernels and the cascade's processing over an array,
# compiled for three instruction sets and chosen at run time from CPUID
# (include/sidiff/simd.hpp, src/simd/). Used by the Python module, sidiff_stream,
# the benchmark and the tests; included from the top-level CMakeLists.txt.
#
# Each variant is one translation unit (src/simd/kernels_<variant>.cpp) with
# the project's warnings and floating-point flags (-ffp-contract=off, so that no
# multiply-add is fused where the source does not ask for one):
#   sse2    the x86-64 baseline (the only variant elsewhere)
#   avx2    -mavx2 -mfma
#   avx512  -mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma
# EIGEN_MAX_STATIC_ALIGN_BYTES=16 for the kernels and everything that links
# them: Eigen's fixed-size members get the baseline's alignment in every
# variant, so that the objects have one layout.
include(CheckCXXCompilerFlag)
set(SIDIFF_SIMD_AVX2_FLAGS -mavx2 -mfma)
set(SIDIFF_SIMD_AVX512_FLAGS -mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma)
set(SIDIFF_SIMD_VARIANTS sse2)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_SIZEOF_VOID_P EQUAL 8)
  check_cxx_compiler_flag("-mavx2 -mfma" SIDIFF_CXX_HAS_AVX2)
  check_cxx_compiler_flag("-mavx512f -mavx512dq -mavx512bw -mavx512vl -mavx2 -mfma" SIDIFF_CXX_HAS_AVX512)
  if(SIDIFF_CXX_HAS_AVX2)
    list(APPEND SIDIFF_SIMD_VARIANTS avx2)
  endif()
  if(SIDIFF_CXX_HAS_AVX512)
    list(APPEND SIDIFF_SIMD_VARIANTS avx512)
  endif()
endif()

# The variants' objects (an object library, so that the symbol check of
# tests/CMakeLists.txt can name them), then the static library with the dispatcher.
set(_sidiff_simd_sources)
foreach(v IN LISTS SIDIFF_SIMD_VARIANTS)
  list(APPEND _sidiff_simd_sources src/simd/kernels_${v}.cpp)
endforeach()
add_library(sidiff_simd_kernels OBJECT ${_sidiff_simd_sources})
target_link_libraries(sidiff_simd_kernels PRIVATE sidiff)
target_compile_options(sidiff_simd_kernels PRIVATE ${SIDIFF_WARNINGS} ${SIDIFF_FP_FLAGS})
target_compile_definitions(sidiff_simd_kernels PRIVATE EIGEN_MAX_STATIC_ALIGN_BYTES=16)
set_target_properties(sidiff_simd_kernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
if("avx2" IN_LIST SIDIFF_SIMD_VARIANTS)
  set_source_files_properties(src/simd/kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "${SIDIFF_SIMD_AVX2_FLAGS}")
endif()
if("avx512" IN_LIST SIDIFF_SIMD_VARIANTS)
  set_source_files_properties(src/simd/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS "${SIDIFF_SIMD_AVX512_FLAGS}")
endif()

add_library(sidiff_simd STATIC src/simd/dispatch.cpp $<TARGET_OBJECTS:sidiff_simd_kernels>)
add_library(sidiff::simd ALIAS sidiff_simd)
target_link_libraries(sidiff_simd PUBLIC sidiff)
target_compile_definitions(sidiff_simd PUBLIC EIGEN_MAX_STATIC_ALIGN_BYTES=16)
target_compile_options(sidiff_simd PRIVATE ${SIDIFF_WARNINGS} ${SIDIFF_FP_FLAGS})
set_target_properties(sidiff_simd PROPERTIES POSITION_INDEPENDENT_CODE ON)
foreach(v avx2 avx512)
  string(TOUPPER ${v} V)
  if(v IN_LIST SIDIFF_SIMD_VARIANTS)
    target_compile_definitions(sidiff_simd PRIVATE SIDIFF_SIMD_HAS_${V}=1)
  endif()
endforeach()
message(STATUS "sidiff: SIMD variants built: ${SIDIFF_SIMD_VARIANTS}")

# The variants' objects may share no code with other translation units
# (cmake/check_simd_objects.cmake): `flatten` needs the optimiser, so they are
# always built with -O2 (a Debug build included; -O2 rather than Release's
# -O3: the avx512 bank measured 8.4 against 9.7 ns per channel-sample, the
# others alike), and every build of the library checks them.
target_compile_options(sidiff_simd_kernels PRIVATE -O2)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # With -g, GCC's variable tracking gives up on the flattened kernels (a note for each) after a try that
  # doubles their compile time.
  target_compile_options(sidiff_simd_kernels PRIVATE -fno-var-tracking-assignments)
endif()
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=")
  # A sanitizer tree (preset asan-ubsan): the kernels are built without instrumentation. Flattened and
  # instrumented, one variant took over two minutes to compile; the sanitizers still run the same
  # code inline in the test programs, which compare it with the kernels (tests/cpp/test_simd.cpp).
  target_compile_options(sidiff_simd_kernels PRIVATE -fno-sanitize=all)
endif()
add_custom_command(TARGET sidiff_simd POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:sidiff_simd_kernels>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_simd_objects.cmake
  VERBATIM)
