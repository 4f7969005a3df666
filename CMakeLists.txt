cmake_minimum_required(VERSION 3.18)
project(sidiff VERSION 0.1.0 DESCRIPTION "Semi-implicit θ-adaptive homogeneous differentiator" LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SIDIFF_TOP_LEVEL ON)
else()
  set(SIDIFF_TOP_LEVEL OFF)
endif()

option(SIDIFF_BUILD_TESTS "Build the C++ tests and register the Python tests in ctest" ${SIDIFF_TOP_LEVEL})
option(SIDIFF_BUILD_PYTHON "Build the pybind11 module sidiff._core" ${SIDIFF_TOP_LEVEL})
option(SIDIFF_BUILD_TOOLS "Build the sidiff_stream command-line program and the benchmark" ${SIDIFF_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The library: header-only, C++17, Eigen.
add_library(sidiff INTERFACE)
add_library(sidiff::sidiff ALIAS sidiff)
target_include_directories(sidiff INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(sidiff INTERFACE cxx_std_17)
target_link_libraries(sidiff INTERFACE Eigen3::Eigen)

# Warnings for the project's own targets (not forced on users of the library).
# -ffp-contract=off: no fused multiply-add, so that results do not depend on
# the optimisation level and match the NumPy reference operation by operation.
set(SIDIFF_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
set(SIDIFF_FP_FLAGS -ffp-contract=off)

if(SIDIFF_BUILD_TOOLS)
  add_executable(sidiff_stream src/sidiff_stream.cpp)
  target_link_libraries(sidiff_stream PRIVATE sidiff::sidiff)
  target_compile_options(sidiff_stream PRIVATE ${SIDIFF_WARNINGS} ${SIDIFF_FP_FLAGS})

  add_executable(sidiff_bench bench/bench.cpp)
  target_link_libraries(sidiff_bench PRIVATE sidiff::sidiff)
  target_compile_options(sidiff_bench PRIVATE ${SIDIFF_WARNINGS} ${SIDIFF_FP_FLAGS} -O2)
  # The same benchmark for this machine's instruction set (AVX, AVX-512, ...):
  # what firmware compiled for its CPU gets; the SIMD bank depends on it.
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SIDIFF_HAS_MARCH_NATIVE)
  if(SIDIFF_HAS_MARCH_NATIVE)
    add_executable(sidiff_bench_native bench/bench.cpp)
    target_link_libraries(sidiff_bench_native PRIVATE sidiff::sidiff)
    target_compile_options(sidiff_bench_native PRIVATE ${SIDIFF_FP_FLAGS} -O2 -march=native)
  endif()
endif()

if(SIDIFF_BUILD_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    bindings/module.cpp
    bindings/config.cpp
    bindings/cascade.cpp
    bindings/filters.cpp
    bindings/baselines.cpp
    bindings/bank.cpp)
  target_link_libraries(_core PRIVATE sidiff::sidiff)
  target_compile_options(_core PRIVATE ${SIDIFF_FP_FLAGS})
  # Put the module in the package, where PYTHONPATH=python finds it.
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python/sidiff)
endif()

if(SIDIFF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
