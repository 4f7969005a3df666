# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.18)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release is -O2 (CMake's default is -O3), as Debian builds its packages and as the benchmarks, the SIMD
# kernels and the aarch64 tree are compiled: the module's process() measured no slower (paper-adaptive
# and scaled, then named robust, three runs each, within the machine's noise), and a fifth less CPU to compile (GCC 12:
# bindings/baselines.cpp 27 -> 21 s, src/sidiff_stream.cpp 27 -> 22 s). A parent project's or the
# user's setting is kept (set before this project is configured).
foreach(_lang C CXX)
  if(NOT DEFINED CMAKE_${_lang}_FLAGS_RELEASE)
    set(CMAKE_${_lang}_FLAGS_RELEASE "-O2 -DNDEBUG" CACHE STRING "Flags of the Release build")
  endif()
endforeach()
# The version is written here only: CMake generates sidiff/version.hpp and python/sidiff/_version.py
# from it, and pyproject.toml reads it from this line.
project(sidiff VERSION 0.1.0 DESCRIPTION "Semi-implicit θ-adaptive homogeneous differentiator" LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SIDIFF_TOP_LEVEL ON)
else()
  set(SIDIFF_TOP_LEVEL OFF)
endif()

option(SIDIFF_BUILD_TESTS "Build the C++ tests and register the Python tests in ctest" ${SIDIFF_TOP_LEVEL})
option(SIDIFF_BUILD_UNIT_TESTS "With SIDIFF_BUILD_TESTS: the C++ unit and real-time test programs (Catch2, no allocation, no exception)" ON)
option(SIDIFF_BUILD_EXAMPLES "With SIDIFF_BUILD_TESTS: the examples (examples/), built and run as tests" ON)
option(SIDIFF_PACKAGE_TESTS "With SIDIFF_BUILD_TESTS: the package tests (consumer projects, the firmware preset, the Debian packages)" ON)
option(SIDIFF_BUILD_PYTHON "Build the pybind11 module sidiff._core" ${SIDIFF_TOP_LEVEL})
option(SIDIFF_BUILD_TOOLS "Build the sidiff_stream command-line program and the benchmark" ${SIDIFF_TOP_LEVEL})
option(SIDIFF_BUILD_BENCH "Build the benchmark programs (make bench)" ${SIDIFF_BUILD_TOOLS})
option(SIDIFF_INSTALL "Generate the install rules and the package configuration" ON)
option(SIDIFF_BUILD_C "Build the C API (static library sidiff::c)" ON)
option(SIDIFF_C_FLOAT "C API scalar: float instead of double" OFF)
set(SIDIFF_C_MAX_HP_ORDER 8 CACHE STRING "C API: the largest high-pass order the cascade object holds (1 ... 8; docs/firmware.md)")
option(SIDIFF_C_FAST_POWF "C API in float: powers through detail::fast_powf instead of powf (docs/firmware.md)" OFF)
option(SIDIFF_BUILD_MCU "Cross-built Cortex-M4F test programs (tests/mcu; with cmake/toolchains/arm-none-eabi-cortex-m4f.cmake)" OFF)

if(SIDIFF_TOP_LEVEL)
  # Explicit -std=c++17 on every command line (GCC 12 would default to
  # gnu++17 silently; clang-tidy and other compilers would not).
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
endif()

# Release unless told otherwise, at the top level only: as a subproject (add_subdirectory,
# FetchContent) the build type is the parent project's to choose.
if(SIDIFF_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The library: header-only, C++17, Eigen.
add_library(sidiff INTERFACE)
add_library(sidiff::sidiff ALIAS sidiff)
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/sidiff/version.hpp @ONLY)
if(NOT SKBUILD)  # a wheel has its version in its metadata (pyproject.toml reads this file)
  configure_file(cmake/_version.py.in ${CMAKE_CURRENT_SOURCE_DIR}/python/sidiff/_version.py @ONLY)
endif()
target_include_directories(sidiff INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:include>)
target_compile_features(sidiff INTERFACE cxx_std_17)
target_link_libraries(sidiff INTERFACE Eigen3::Eigen)

# The C API: a static library (sidiff::c) for firmware and C callers, built
# without exceptions or RTTI, and a shared variant for foreign-function use.
if(SIDIFF_BUILD_C)
  get_property(SIDIFF_SHARED_OK GLOBAL PROPERTY TARGET_SUPPORTS_SHARED_LIBS)
  # The sources are compiled once (position-independent) for both libraries.
  add_library(sidiff_c_objects OBJECT src/sidiff_c.cpp src/sidiff_methods.cpp)
  target_link_libraries(sidiff_c_objects PRIVATE sidiff)
  # -ffp-contract=off as SIDIFF_FP_FLAGS below: on a target with a fused
  # multiply-add (aarch64, for one) GCC fuses by default, and the C API then
  # differed from the C++ programs and from x86-64 in the last bits (aarch64:
  # every row of the golden inputs, up to 1.6e-13 of a column's scale).
  target_compile_options(sidiff_c_objects PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)
  target_compile_definitions(sidiff_c_objects PRIVATE SIDIFF_C_MAX_HP_ORDER=${SIDIFF_C_MAX_HP_ORDER})
  if(SIDIFF_C_FLOAT)
    target_compile_definitions(sidiff_c_objects PUBLIC SIDIFF_C_FLOAT)
  endif()
  if(SIDIFF_C_FAST_POWF)
    target_compile_definitions(sidiff_c_objects PRIVATE SIDIFF_C_FAST_POWF=1)
  endif()
  set_target_properties(sidiff_c_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  set(SIDIFF_C_KINDS STATIC)
  if(SIDIFF_SHARED_OK)  # not on a bare-metal target
    list(APPEND SIDIFF_C_KINDS SHARED)
  endif()
  foreach(kind IN LISTS SIDIFF_C_KINDS)
    if(kind STREQUAL "STATIC")
      set(lib sidiff_c)
    else()
      set(lib sidiff_c_shared)
    endif()
    add_library(${lib} ${kind} $<TARGET_OBJECTS:sidiff_c_objects>)
    target_link_libraries(${lib} PRIVATE sidiff)
    target_include_directories(${lib} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
    if(SIDIFF_C_FLOAT)
      target_compile_definitions(${lib} PUBLIC SIDIFF_C_FLOAT)
    endif()
    set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON OUTPUT_NAME ${lib} LINKER_LANGUAGE CXX)
  endforeach()
  if(TARGET sidiff_c_shared)
    set_target_properties(sidiff_c_shared PROPERTIES OUTPUT_NAME sidiff_c)
  endif()
  add_library(sidiff::c ALIAS sidiff_c)
endif()

# Installation: headers and an arch-independent, relocatable package config
# (share/cmake/sidiff): find_package(sidiff CONFIG) then sidiff::sidiff.
if(SIDIFF_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(SIDIFF_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/sidiff)
  # simd.hpp declares the entry points of sidiff::simd, a static library of
  # the build (the bindings, the tools), not installed: left out.
  # Components (the Debian packages of `make package`, below): dev (headers, package configs, the C
  # library, the licence) and tools (sidiff_stream, sidiff_image).
  install(DIRECTORY include/sidiff DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "simd.hpp" EXCLUDE)
  install(FILES ${PROJECT_BINARY_DIR}/generated/sidiff/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sidiff
          COMPONENT dev)
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/licenses/sidiff COMPONENT dev)  # share/licenses/sidiff
  install(TARGETS sidiff EXPORT sidiffTargets COMPONENT dev)
  install(EXPORT sidiffTargets NAMESPACE sidiff:: DESTINATION ${SIDIFF_CMAKE_DIR} COMPONENT dev)
  configure_package_config_file(cmake/sidiffConfig.cmake.in ${PROJECT_BINARY_DIR}/sidiffConfig.cmake
    INSTALL_DESTINATION ${SIDIFF_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sidiffConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/sidiffConfig.cmake ${PROJECT_BINARY_DIR}/sidiffConfigVersion.cmake
    DESTINATION ${SIDIFF_CMAKE_DIR} COMPONENT dev)
  if(TARGET sidiff_c)
    # The C library (static) is built for one architecture: its package config, sidiff_c, lives in the
    # library folder (lib/<multiarch>/cmake/sidiff_c), apart from the arch-independent one of the headers.
    set(SIDIFF_C_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sidiff_c)
    set_target_properties(sidiff_c PROPERTIES EXPORT_NAME c)  # sidiff::c, as in the build tree
    install(TARGETS sidiff_c EXPORT sidiffCTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
    install(EXPORT sidiffCTargets NAMESPACE sidiff:: DESTINATION ${SIDIFF_C_CMAKE_DIR} COMPONENT dev)
    configure_package_config_file(cmake/sidiff_cConfig.cmake.in ${PROJECT_BINARY_DIR}/sidiff_cConfig.cmake
      INSTALL_DESTINATION ${SIDIFF_C_CMAKE_DIR})
    write_basic_package_version_file(${PROJECT_BINARY_DIR}/sidiff_cConfigVersion.cmake COMPATIBILITY SameMajorVersion)
    install(FILES ${PROJECT_BINARY_DIR}/sidiff_cConfig.cmake ${PROJECT_BINARY_DIR}/sidiff_cConfigVersion.cmake
      DESTINATION ${SIDIFF_C_CMAKE_DIR} COMPONENT dev)
  endif()
endif()

# Warnings for the project's own targets (not forced on users of the library).
# -ffp-contract=off: no fused multiply-add, so that results do not depend on
# the optimisation level and match the NumPy reference operation by operation.
set(SIDIFF_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
set(SIDIFF_FP_FLAGS -ffp-contract=off)
# A tree built with sanitizers (the asan-ubsan preset): without optimisation already, so the -O0/-O2
# determinism check and the toy method's plumbing stay with the main tree.
if(CMAKE_CXX_FLAGS MATCHES "sanitize")
  set(SIDIFF_SANITIZED ON)
else()
  set(SIDIFF_SANITIZED OFF)
endif()

# A program of the project's own on the library, with the warnings and the
# floating-point flags: sidiff_program(NAME SOURCE...).
function(sidiff_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sidiff::sidiff)
  target_compile_options(${name} PRIVATE ${SIDIFF_WARNINGS} ${SIDIFF_FP_FLAGS})
endfunction()

# The run-time dispatch between instruction-set variants of the bank kernels
# and of the cascade's processing over an array (sidiff::simd, cmake/simd.cmake).
if(SIDIFF_BUILD_PYTHON OR SIDIFF_BUILD_TOOLS OR SIDIFF_BUILD_BENCH OR SIDIFF_BUILD_TESTS)
  include(cmake/simd.cmake)
endif()

if(SIDIFF_BUILD_TOOLS)
  sidiff_program(sidiff_stream src/sidiff_stream.cpp)
  sidiff_program(sidiff_image src/sidiff_image.cpp)  # cascade images for firmware (docs/firmware.md)
  target_link_libraries(sidiff_stream PRIVATE sidiff::simd)
  if(SIDIFF_INSTALL)
    install(TARGETS sidiff_stream sidiff_image RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
    # Their manual pages (docs/man), compressed as Debian's policy asks (gzip -9n: no name, no time stamp).
    file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/man)
    foreach(_page IN ITEMS sidiff_stream.1 sidiff_image.1)
      set(_src ${CMAKE_CURRENT_SOURCE_DIR}/docs/man/${_page})
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_src})  # compressed again when edited
      execute_process(COMMAND gzip -9nc INPUT_FILE ${_src} OUTPUT_FILE ${PROJECT_BINARY_DIR}/man/${_page}.gz
                      RESULT_VARIABLE _gzip_rc)
      if(_gzip_rc EQUAL 0)
        install(FILES ${PROJECT_BINARY_DIR}/man/${_page}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT tools)
      else()
        install(FILES ${_src} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT tools)
      endif()
    endforeach()
  endif()
  if(SIDIFF_BUILD_TESTS AND NOT SIDIFF_SANITIZED)
    # The same program without optimisation, on the headers' inline cascade
    # (not the dispatched kernels): the determinism test compares its output
    # with the optimised, dispatched one byte for byte.
    add_executable(sidiff_stream_O0 src/sidiff_stream.cpp)
    target_link_libraries(sidiff_stream_O0 PRIVATE sidiff::sidiff)
    target_compile_options(sidiff_stream_O0 PRIVATE ${SIDIFF_FP_FLAGS} -O0)
    target_compile_definitions(sidiff_stream_O0 PRIVATE SIDIFF_STREAM_INLINE=1)
  endif()

endif()

if(SIDIFF_BUILD_BENCH)
  sidiff_program(sidiff_bench bench/bench.cpp)
  target_compile_options(sidiff_bench PRIVATE -O2)
  target_link_libraries(sidiff_bench PRIVATE sidiff::simd)
  sidiff_program(sidiff_soak bench/soak.cpp)
  target_compile_options(sidiff_soak PRIVATE -O2)
  # The same benchmark for this machine's instruction set (AVX, AVX-512, ...),
  # on the headers' inline code: what firmware compiled for its CPU gets, the
  # figures the dispatched kernels of the default build are compared with.
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native SIDIFF_HAS_MARCH_NATIVE)
  if(SIDIFF_HAS_MARCH_NATIVE)
    add_executable(sidiff_bench_native bench/bench.cpp)
    target_link_libraries(sidiff_bench_native PRIVATE sidiff::sidiff)
    target_compile_options(sidiff_bench_native PRIVATE ${SIDIFF_FP_FLAGS} -O2 -march=native)
    target_compile_definitions(sidiff_bench_native PRIVATE SIDIFF_BENCH_INLINE=1)
  endif()
  # Built by `make bench` and `make soak` (the target sidiff_benchmarks), not by every build: they
  # measure, they test nothing, and they take a minute of compiling.
  set(SIDIFF_BENCH_PROGRAMS sidiff_bench sidiff_soak)
  if(TARGET sidiff_bench_native)
    list(APPEND SIDIFF_BENCH_PROGRAMS sidiff_bench_native)
  endif()
  set_target_properties(${SIDIFF_BENCH_PROGRAMS} PROPERTIES EXCLUDE_FROM_ALL ON)
  add_custom_target(sidiff_benchmarks DEPENDS ${SIDIFF_BENCH_PROGRAMS})
endif()

if(SIDIFF_BUILD_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  # The NumPy the module is built with: pybind11 reads NumPy's C API at run time, and under another
  # major version its dtype checks fail in confusing ways, so sidiff/__init__.py compares the two.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy; print(numpy.__version__)"
                  OUTPUT_VARIABLE SIDIFF_NUMPY_BUILT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  # The module's sources (built again with the tests' toy method: tests/CMakeLists.txt, "toy"). With
  # pybind11's link-time optimisation, which also makes the build cheaper: the code of pybind11's
  # templates is emitted once at the link rather than in every file (measured: 115 s of CPU to build
  # the module, 159 s without LTO).
  set(SIDIFF_CORE_SOURCES bindings/module.cpp bindings/config.cpp bindings/cascade.cpp bindings/baselines.cpp
                          bindings/bank.cpp bindings/simd.cpp)
  pybind11_add_module(_core ${SIDIFF_CORE_SOURCES})
  target_link_libraries(_core PRIVATE sidiff::sidiff sidiff::simd)
  target_compile_options(_core PRIVATE ${SIDIFF_FP_FLAGS})
  target_compile_definitions(_core PRIVATE "SIDIFF_NUMPY_BUILT=\"${SIDIFF_NUMPY_BUILT}\"")
  if(SKBUILD)
    # Wheel build (pyproject.toml, scikit-build-core): into the package.
    install(TARGETS _core LIBRARY DESTINATION sidiff)
  else()
    # Put the module in the package, where PYTHONPATH=python finds it (or elsewhere, for a second build tree).
    set(SIDIFF_PYTHON_MODULE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/python/sidiff CACHE PATH "Where sidiff._core is built")
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SIDIFF_PYTHON_MODULE_DIR})
  endif()
endif()

if(SIDIFF_BUILD_MCU)
  enable_testing()
  add_subdirectory(tests/mcu)
endif()

if(SIDIFF_BUILD_TESTS)
  enable_testing()
  if(SIDIFF_BUILD_PYTHON AND NOT SKBUILD)
    # Test-only bindings (Butterworth design, SOS filtering), kept out of the shipped sidiff._core:
    # into the build tree, where the Python tests find them (tests/CMakeLists.txt, conftest.py).
    pybind11_add_module(sidiff_testing bindings/testing_module.cpp bindings/filters.cpp)
    target_link_libraries(sidiff_testing PRIVATE sidiff::sidiff)
    target_compile_options(sidiff_testing PRIVATE ${SIDIFF_FP_FLAGS})
    set_target_properties(sidiff_testing PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python_testing)
  endif()
  add_subdirectory(tests)
endif()

# `make package`: Debian packages made by CPack (cpack -G DEB in the build tree): libsidiff-dev (the
# headers, the CMake package configs, the C library, the licence; Depends on libeigen3-dev) and
# sidiff-tools (sidiff_stream, sidiff_image; Depends from dpkg-shlibdeps). tests/consumer/run_deb.cmake
# unpacks them and builds a consumer against them.
if(SIDIFF_INSTALL AND SIDIFF_TOP_LEVEL AND NOT CMAKE_CROSSCOMPILING)
  set(CPACK_GENERATOR DEB)
  set(CPACK_PACKAGE_NAME sidiff)
  set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "real-time differentiator: velocity and acceleration from a noisy position")
  set(CPACK_PACKAGE_CONTACT "the sidiff authors <sidiff@users.noreply.github.com>")
  set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_CURRENT_SOURCE_DIR}/LICENSE)
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_DEB_COMPONENT_INSTALL ON)
  set(CPACK_COMPONENTS_ALL dev tools)
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SECTION libdevel)
  set(CPACK_DEBIAN_DEV_PACKAGE_NAME libsidiff-dev)
  set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev (>= 3.3)")
  set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME sidiff-tools)
  set(CPACK_DEBIAN_TOOLS_PACKAGE_SECTION science)
  set(CPACK_DEBIAN_TOOLS_PACKAGE_SHLIBDEPS ON)
  # The extended descriptions in lines of at most 80 characters (lintian: extended-description-line-too-long).
  set(CPACK_COMPONENT_DEV_DESCRIPTION
      "The C++17 header-only library (Eigen), its C API as a static library\nand the CMake package configurations (find_package(sidiff)).")
  set(CPACK_COMPONENT_TOOLS_DESCRIPTION
      "sidiff_stream (CSV samples in, estimates out) and sidiff_image\n(configuration images for firmware).")
  # What lintian asks of every binary package (`make package` runs it): the programs stripped (the
  # static C library is not: CMake strips executables and shared libraries only), and in
  # /usr/share/doc/<package> the copyright (the MIT licence) and, for a native package, changelog.gz.
  set(CPACK_STRIP_FILES ON)
  string(TIMESTAMP SIDIFF_DEB_DATE "%a, %d %b %Y %H:%M:%S +0000" UTC)   # SOURCE_DATE_EPOCH when set
  set(SIDIFF_DEB_CHANGELOG ${PROJECT_BINARY_DIR}/deb/changelog)
  file(WRITE ${SIDIFF_DEB_CHANGELOG}
       "sidiff (${PROJECT_VERSION}) unstable; urgency=medium\n\n"
       "  * sidiff ${PROJECT_VERSION}; the changes are listed in CHANGELOG.md of the source.\n\n"
       " -- ${CPACK_PACKAGE_CONTACT}  ${SIDIFF_DEB_DATE}\n")
  execute_process(COMMAND gzip -9nc INPUT_FILE ${SIDIFF_DEB_CHANGELOG} OUTPUT_FILE ${SIDIFF_DEB_CHANGELOG}.gz
                  RESULT_VARIABLE _gzip_rc)
  foreach(_pkg IN ITEMS dev:libsidiff-dev tools:sidiff-tools)
    string(REPLACE ":" ";" _pkg ${_pkg})
    list(GET _pkg 0 _component)
    list(GET _pkg 1 _name)
    install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${_name} RENAME copyright COMPONENT ${_component}
            EXCLUDE_FROM_ALL)
    if(_gzip_rc EQUAL 0)
      install(FILES ${SIDIFF_DEB_CHANGELOG}.gz DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${_name} RENAME changelog.gz
              COMPONENT ${_component} EXCLUDE_FROM_ALL)
    endif()
  endforeach()
  include(CPack)
endif()
