# SPDX-License-Identifier: MIT
# C++ tests (Catch2), the real-time checks, the golden files through
# sidiff_stream, and the Python tests (pytest), all under one ctest.
find_package(Catch2 REQUIRED)
include(Catch)

# Cross-compiled (cmake/toolchains/aarch64-linux-gnu.cmake, `make cross-aarch64`):
# ctest runs the target's programs through CMAKE_CROSSCOMPILING_EMULATOR
# (qemu-aarch64). add_test(COMMAND <target>) and catch_discover_tests do that
# themselves; the cmake -P scripts below get it as EMULATOR (empty natively).
set(SIDIFF_EMULATOR "")
if(CMAKE_CROSSCOMPILING)
  set(SIDIFF_EMULATOR "${CMAKE_CROSSCOMPILING_EMULATOR}")
  # Under the emulator (10-50 times slower) the longest loops of a few checks
  # are shortened (SIDIFF_TEST_EMULATED: the fast power's sweep); what they
  # check stays the same.
  add_compile_definitions(SIDIFF_TEST_EMULATED=1)
endif()
# The real-time checks' step counts (test_no_alloc.cpp, test_bank_no_alloc.cpp) are shortened
# under the emulator and under the sanitizers (-O0 and instrumented, 20-50 times slower: 72 s of
# the sanitizer tree's ctest at 10^5 steps a configuration): SIDIFF_TEST_SHORT. The same bursts of
# bad samples (every 1000 steps, an infinity every 5000) run, fewer times each.
if(CMAKE_CROSSCOMPILING OR SIDIFF_SANITIZED)
  add_compile_definitions(SIDIFF_TEST_SHORT=1)
endif()

set(SIDIFF_PYTHON "${Python3_EXECUTABLE}")
if(NOT SIDIFF_PYTHON)
  set(SIDIFF_PYTHON /usr/bin/python3)
endif()

# The C++ unit and real-time test programs (Catch2; no allocation, no exception), the bank's and
# the dispatch's included: SIDIFF_BUILD_UNIT_TESTS. `make test` builds and runs them in the sanitizer
# tree (AddressSanitizer and UBSan), not again in the main tree: the main tree's C++ runs are the
# optimised tools and module (golden files, C API, Python tests), and the unit tests' ~170 s of
# compiling (GCC 12, then at -O3) are spent once.
if(SIDIFF_BUILD_UNIT_TESTS)
  # Catch2's runner (its main), compiled once for every Catch2 program, without optimisation: after
  # test_baselines.cpp the longest translation unit of the tests to compile (GCC 12: 39 s of CPU at
  # -O1, 29 s at -O0), and it holds no code of the project's, only the runner's registration and reports.
  add_library(sidiff_catch_main OBJECT cpp/main.cpp)
  target_link_libraries(sidiff_catch_main PUBLIC Catch2::Catch2)
  target_compile_options(sidiff_catch_main PRIVATE ${SIDIFF_WARNINGS} -O0)
  if(SIDIFF_SANITIZED)
    # Nor instrumented: the runner is not under test (57 s of CPU with ASan and UBSan, GCC 12).
    target_compile_options(sidiff_catch_main PRIVATE -fno-sanitize=all)
  endif()

  # A Catch2 program (sidiff_program, see the top-level CMakeLists.txt) whose
  # test cases ctest runs one by one, named PREFIX<test case>.
  function(sidiff_catch_tests name prefix)
    sidiff_program(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE sidiff_catch_main Catch2::Catch2)
    catch_discover_tests(${name} TEST_PREFIX "${prefix}")
  endfunction()

  sidiff_catch_tests(sidiff_tests "cpp."
    cpp/test_config.cpp
    cpp/test_stage.cpp
    cpp/test_butterworth.cpp
    cpp/test_cascade.cpp
    cpp/test_baselines.cpp
    cpp/test_methods.cpp
    cpp/test_firmware.cpp)

  # Test files that instantiate the same templates are compiled together, one translation unit a
  # group (CMake's unity build): the cascade's tests 53 -> 34 s of CPU, the configuration's and the
  # firmware's 40 -> 31 s, the bank's and the dispatch's 52 -> 30 s (GCC 12, -O3), in each of the
  # three trees that build them. test_baselines.cpp stays alone: it shares little with the others and
  # is the longest file to compile. The files of a group share one anonymous namespace, so their
  # helpers must not share a name.
  function(sidiff_unity_groups target)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
    foreach(group IN LISTS ARGN)
      string(REPLACE "+" ";" files "${group}")
      foreach(f IN LISTS files)
        set_source_files_properties(cpp/${f}.cpp TARGET_DIRECTORY ${target} PROPERTIES UNITY_GROUP "${group}")
      endforeach()
    endforeach()
  endfunction()
  sidiff_unity_groups(sidiff_tests test_cascade+test_methods+test_stage+test_butterworth test_config+test_firmware)

  # Zero heap allocations in 10^5 steps: every operator new form replaced, the
  # malloc family wrapped by the linker, Eigen's run-time check on
  # (tests/cpp/counting_new.hpp).
  function(sidiff_count_allocations target)
    target_link_options(${target} PRIVATE -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign)
  endfunction()
  sidiff_program(test_no_alloc cpp/test_no_alloc.cpp)
  target_link_libraries(test_no_alloc PRIVATE sidiff::simd)
  if(TARGET sidiff::c)  # the C API's methods in caller memory too
    target_link_libraries(test_no_alloc PRIVATE sidiff::c)
    target_compile_definitions(test_no_alloc PRIVATE SIDIFF_TEST_C_API=1)
  endif()
  sidiff_count_allocations(test_no_alloc)
  add_test(NAME realtime.no_alloc COMMAND test_no_alloc)

  # The headers in a firmware-like translation unit.
  sidiff_program(test_no_exceptions cpp/test_no_exceptions.cpp)
  target_compile_options(test_no_exceptions PRIVATE -fno-exceptions -fno-rtti)
  add_test(NAME realtime.no_exceptions COMMAND test_no_exceptions)

  # The multi-channel bank: its own Catch2 executable and no-allocation check;
  # with them, the run-time dispatch of the bank and cascade kernels (sidiff::simd).
  sidiff_catch_tests(bank_tests "bank." cpp/test_bank.cpp cpp/test_simd.cpp)
  sidiff_unity_groups(bank_tests test_bank+test_simd)
  target_link_libraries(bank_tests PRIVATE sidiff::simd)
  sidiff_program(test_bank_no_alloc cpp/test_bank_no_alloc.cpp)
  target_link_libraries(test_bank_no_alloc PRIVATE sidiff::simd)
  sidiff_count_allocations(test_bank_no_alloc)
  add_test(NAME realtime.bank_no_alloc COMMAND test_bank_no_alloc)
  set_tests_properties(realtime.bank_no_alloc PROPERTIES COST 300)  # 20 s (every variant's kernels): early

  # The dispatch on a CPU that lacks the wide variants (as SIDIFF_SIMD_LIMIT makes it look):
  # select() refuses them and SIDIFF_SIMD=avx512 falls back to sse2 with one line on stderr;
  # then each variant forced through SIDIFF_SIMD, the [simd] tests run under it.
  add_test(NAME simd.limit_sse2_fallback COMMAND bank_tests "[simd]")
  set_tests_properties(simd.limit_sse2_fallback PROPERTIES ENVIRONMENT "SIDIFF_SIMD_LIMIT=sse2;SIDIFF_SIMD=avx512")
  foreach(v IN LISTS SIDIFF_SIMD_VARIANTS)
    add_test(NAME simd.forced_${v} COMMAND bank_tests "[simd]")
    set_tests_properties(simd.forced_${v} PROPERTIES ENVIRONMENT "SIDIFF_SIMD=${v}")
  endforeach()
endif()

# Committed golden files (generated by the NumPy reference, see
# tests/data/README.md), checked through the sidiff_stream program.
# golden_compare is built for the target too and runs under the emulator in a
# cross tree, like sidiff_stream: the tree needs no host compiler, and the
# golden CSV is parsed by the target's strtod.
add_executable(golden_compare cpp/golden_compare.cpp)
target_compile_options(golden_compare PRIVATE ${SIDIFF_WARNINGS})
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data/golden/manifest.txt)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/data/golden/manifest.txt SIDIFF_GOLDEN REGEX "^[^#]")
# One golden file through sidiff_stream: ctest entry `test`, outputs in `out`.
function(sidiff_golden_test test name args out)
  add_test(NAME ${test}
    COMMAND ${CMAKE_COMMAND}
      "-DEMULATOR=${SIDIFF_EMULATOR}"
      -DSTREAM=$<TARGET_FILE:sidiff_stream>
      -DCOMPARE=$<TARGET_FILE:golden_compare>
      -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data/golden
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${out}
      -DNAME=${name}
      "-DARGS=${args}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cpp/run_golden.cmake)
endfunction()
foreach(line IN LISTS SIDIFF_GOLDEN)
  string(REGEX MATCH "^([^ ]+) +(.*)$" _match "${line}")
  set(name "${CMAKE_MATCH_1}")
  set(args "${CMAKE_MATCH_2}")
  sidiff_golden_test(golden.${name} ${name} "${args}" golden)
  # Again with sidiff's wide vector paths disabled (SIDIFF_SIMD_LIMIT=sse2), as a CPU without them
  # runs it (natively: a cross tree's target has one variant).
  if(NOT CMAKE_CROSSCOMPILING)
    sidiff_golden_test(narrow.golden.${name} ${name} "${args}" golden_narrow)
    set_tests_properties(narrow.golden.${name} PROPERTIES ENVIRONMENT "SIDIFF_SIMD_LIMIT=sse2")
  endif()
endforeach()

# Python tests. Not in a cross tree: they load sidiff._core, a module for the host's Python.
# One pytest process a suite, its files spread over SIDIFF_PYTEST_WORKERS processes by pytest-xdist
# (--dist loadfile: a file's tests run in one process, so a module's fixtures are computed once). One
# process a file, as before, spent ~1.5 s of CPU a file on starting Python and importing NumPy, SciPy
# and numba again (measured on 9 files: 36.5 s of CPU one process a file, 22.7 s in one process).
# pytest names each failing test by file and name; `ctest -V -R pytest.library` shows them all.
set(SIDIFF_PYTEST_WORKERS 2 CACHE STRING "Processes a pytest suite of ctest spreads its files over (pytest-xdist)")
if(SIDIFF_BUILD_PYTHON AND NOT CMAKE_CROSSCOMPILING)
  set(SIDIFF_PYTEST ${SIDIFF_PYTHON} -m pytest -q -p no:cacheprovider)
  # One OpenBLAS thread a process: the suites run several processes on the cores, and OpenBLAS's
  # idle threads spin while they wait (test_likelihood.py with test_tune_data.py: 117 s of CPU, 37 of
  # them in the kernel, with its default threads; 60 s with one).
  set(SIDIFF_PYTEST_ENV "SIDIFF_STREAM=$<TARGET_FILE:sidiff_stream>;SIDIFF_BUILD_DIR=${PROJECT_BINARY_DIR};SIDIFF_REQUIRE_ALL=1;OPENBLAS_NUM_THREADS=1;OMP_NUM_THREADS=1")
  set(SIDIFF_LIBRARY_PATH "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${PROJECT_BINARY_DIR}/python_testing")
  # The library's tests (tests/python), but for the wheel's build (test_wheel.py: `make package` runs it,
  # as it compiles the module a second time with PyPI's pybind11; test_distributions.py checks here what
  # the wheels are made of).
  add_test(NAME pytest.library
    COMMAND ${SIDIFF_PYTEST} -n ${SIDIFF_PYTEST_WORKERS} --dist loadfile
            --ignore=${CMAKE_CURRENT_SOURCE_DIR}/python/test_wheel.py ${CMAKE_CURRENT_SOURCE_DIR}/python
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(pytest.library PROPERTIES COST 900 ENVIRONMENT "${SIDIFF_LIBRARY_PATH};${SIDIFF_PYTEST_ENV}")
  # The tests of the comparison lab (the sidiff-lab package, lab/): the lab on the path beside the
  # library, which it imports as any user would.
  add_test(NAME pytest.lab
    COMMAND ${SIDIFF_PYTEST} -n ${SIDIFF_PYTEST_WORKERS} --dist loadfile ${PROJECT_SOURCE_DIR}/lab/tests
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(pytest.lab PROPERTIES COST 800
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${PROJECT_SOURCE_DIR}/lab:${PROJECT_BINARY_DIR}/python_testing;${SIDIFF_PYTEST_ENV}")

  # The golden and SIMD tests a second time with the wide vector paths disabled: NumPy's
  # (NPY_DISABLE_CPU_FEATURES: every AVX and FMA feature this machine has beyond NumPy's
  # baseline and among those NumPy dispatches on, so that its ufuncs run the code a CPU without
  # them runs; naming one it does not dispatch on makes NumPy ignore the list with a warning),
  # OpenBLAS's (OPENBLAS_CORETYPE: its oldest kernels of the architecture) and sidiff's
  # (SIDIFF_SIMD_LIMIT=sse2). A machine with AVX-512 then checks what one without it sees:
  # the golden inputs and outputs must come out byte for byte the same.
  execute_process(
    COMMAND ${SIDIFF_PYTHON} -c "import numpy.core._multiarray_umath as m; d = set(getattr(m, '__cpu_dispatch__', m.__cpu_features__)); print(' '.join(f for f, on in m.__cpu_features__.items() if on and f not in m.__cpu_baseline__ and f in d and (f.startswith('AVX') or f in ('FMA3', 'FMA4', 'F16C', 'XOP'))))"
    OUTPUT_VARIABLE SIDIFF_NPY_WIDE OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _npy_rc)
  if(NOT _npy_rc EQUAL 0)
    set(SIDIFF_NPY_WIDE "")
  endif()
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    set(SIDIFF_BLAS_NARROW "OPENBLAS_CORETYPE=Prescott")
  elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(SIDIFF_BLAS_NARROW "OPENBLAS_CORETYPE=ARMV8")
  else()
    set(SIDIFF_BLAS_NARROW "OPENBLAS_CORETYPE=")
  endif()
  set(SIDIFF_NARROW_FILES "")
  foreach(f test_golden_regenerate.py test_golden_live.py test_simd.py)
    list(APPEND SIDIFF_NARROW_FILES ${CMAKE_CURRENT_SOURCE_DIR}/python/${f})
  endforeach()
  add_test(NAME narrow.pytest COMMAND ${SIDIFF_PYTEST} ${SIDIFF_NARROW_FILES} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(narrow.pytest PROPERTIES COST 700
    ENVIRONMENT "${SIDIFF_LIBRARY_PATH};${SIDIFF_PYTEST_ENV};SIDIFF_SIMD_LIMIT=sse2;NPY_DISABLE_CPU_FEATURES=${SIDIFF_NPY_WIDE};${SIDIFF_BLAS_NARROW}")
endif()

# The one-definition proof (src/simd/kernels.inc): the variants' objects export only their
# table and no weak symbol, and reference no allocation, exception or I/O
# (cmake/check_simd_objects.cmake, also run after every build of sidiff_simd); on x86-64,
# the linked programs hold no AVX instruction outside the avx2/avx512 kernels (cpp/check_simd_isa.py).
add_test(NAME simd.objects_export_only_their_table
  COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:sidiff_simd_kernels>"
          -P ${PROJECT_SOURCE_DIR}/cmake/check_simd_objects.cmake)
list(LENGTH SIDIFF_SIMD_VARIANTS _sidiff_simd_count)
if(_sidiff_simd_count GREATER 1)
  set(SIDIFF_ISA_CHECKED "")
  foreach(t bank_tests test_bank_no_alloc test_no_alloc sidiff_stream)
    if(TARGET ${t})
      list(APPEND SIDIFF_ISA_CHECKED $<TARGET_FILE:${t}>)
    endif()
  endforeach()
  add_test(NAME simd.no_wide_instructions_outside_the_kernels
    COMMAND ${SIDIFF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cpp/check_simd_isa.py --objdump ${CMAKE_OBJDUMP}
            ${SIDIFF_ISA_CHECKED})
endif()

# Consumers: the installed package (find_package), add_subdirectory, FetchContent.
# Not in a cross tree (nor package.firmware_preset below): they configure
# nested CMake projects with the host's default compiler (no toolchain file
# is passed down) and run what they build natively; the main tree runs them,
# and what they check, the arch-independent package, is the same for both.
if(NOT CMAKE_CROSSCOMPILING AND SIDIFF_PACKAGE_TESTS)
  foreach(mode installed subdirectory fetchcontent)
    add_test(NAME package.consumer_${mode}
      COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/consumer_${mode}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  endforeach()
  set_tests_properties(package.consumer_fetchcontent PROPERTIES COST 300)  # 10-20 s: started early
  # The Debian packages (make package): CPack, dpkg-deb, the consumer against the unpacked root. Not in
  # a sanitizer tree: its C library needs the sanitizer runtime that a consumer does not link.
  if(SIDIFF_INSTALL AND SIDIFF_TOP_LEVEL AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
    find_program(SIDIFF_DPKG_DEB dpkg-deb)
    if(SIDIFF_DPKG_DEB)
      add_test(NAME package.deb
        COMMAND ${CMAKE_COMMAND} -DCPACK=${CMAKE_CPACK_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/deb
                -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_deb.cmake)
      set_tests_properties(package.deb PROPERTIES COST 300)
    endif()
  endif()
endif()

# The C API from a C program.
if(SIDIFF_BUILD_C)
  add_executable(test_c_api c/test_c_api.c)
  target_link_libraries(test_c_api PRIVATE sidiff::c m)
  set_target_properties(test_c_api PROPERTIES LINKER_LANGUAGE CXX)
  target_compile_options(test_c_api PRIVATE -Wall -Wextra -Wpedantic -Werror -std=c11)
  add_test(NAME c_api.test COMMAND test_c_api)
  add_executable(test_c_methods c/test_c_methods.c)
  target_link_libraries(test_c_methods PRIVATE sidiff::c m)
  set_target_properties(test_c_methods PROPERTIES LINKER_LANGUAGE CXX)
  target_compile_options(test_c_methods PRIVATE -Wall -Wextra -Wpedantic -Werror -std=c11)
  add_test(NAME c_api.methods COMMAND test_c_methods)
  # A toy method from a test-only header (toy/toy_method.hpp), force-included into the C API and
  # sidiff_stream: with its header and its registry line only, both offer and run it. In the main
  # tree only: what it checks is the registry's plumbing, the same on every target and without
  # sanitizers (under them its two programs took 84 s of the tree's 553 s of compiling, GCC 12).
  if(NOT CMAKE_CROSSCOMPILING AND NOT SIDIFF_SANITIZED)
    set(SIDIFF_TOY -include ${CMAKE_CURRENT_SOURCE_DIR}/toy/toy_method.hpp)
    add_library(sidiff_c_toy STATIC ${PROJECT_SOURCE_DIR}/src/sidiff_c.cpp ${PROJECT_SOURCE_DIR}/src/sidiff_methods.cpp)
    target_link_libraries(sidiff_c_toy PRIVATE sidiff::sidiff)
    target_include_directories(sidiff_c_toy PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_compile_options(sidiff_c_toy PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off -O1 ${SIDIFF_TOY})
    add_executable(test_c_methods_toy c/test_c_methods.c)
    target_link_libraries(test_c_methods_toy PRIVATE sidiff_c_toy m)
    set_target_properties(test_c_methods_toy PROPERTIES LINKER_LANGUAGE CXX)
    target_compile_options(test_c_methods_toy PRIVATE -Wall -Wextra -Wpedantic -Werror -std=c11)
    target_compile_definitions(test_c_methods_toy PRIVATE SIDIFF_TOY_METHOD=1)
    add_test(NAME toy.c_api COMMAND test_c_methods_toy)
    if(TARGET sidiff_stream)
      add_executable(sidiff_stream_toy ${PROJECT_SOURCE_DIR}/src/sidiff_stream.cpp)
      target_link_libraries(sidiff_stream_toy PRIVATE sidiff::sidiff)
      target_compile_options(sidiff_stream_toy PRIVATE ${SIDIFF_FP_FLAGS} -O1 ${SIDIFF_TOY})
      target_compile_definitions(sidiff_stream_toy PRIVATE SIDIFF_STREAM_INLINE=1)
      add_test(NAME toy.stream COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${SIDIFF_EMULATOR}" -DSTREAM=$<TARGET_FILE:sidiff_stream_toy>
                                       -DWORK=${CMAKE_CURRENT_BINARY_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/toy/run_toy_stream.cmake)
    endif()
    # The compiled Python module with the toy (sidiff._core, into toy_python/): test_toy_method.py puts it
    # into a copy of the Python package, regenerates that copy's _schema.py from it (make schema's
    # script) and adds the toy's reference class, as a new method's author does, then finds the toy in
    # sidiff.config, both backends and the command line. Unoptimised and without LTO (NO_EXTRAS): it is
    # there for the registry's plumbing (about 100 s of CPU to compile, GCC 12; compiling only
    # baselines.cpp again and the other files once for it measured the same: they are most of it).
    if(SIDIFF_BUILD_PYTHON AND NOT SKBUILD)
      list(TRANSFORM SIDIFF_CORE_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ OUTPUT_VARIABLE _toy_core_sources)
      pybind11_add_module(sidiff_core_toy NO_EXTRAS ${_toy_core_sources})
      target_link_libraries(sidiff_core_toy PRIVATE sidiff::sidiff sidiff::simd)
      target_compile_options(sidiff_core_toy PRIVATE ${SIDIFF_FP_FLAGS} -O0 ${SIDIFF_TOY})
      target_compile_definitions(sidiff_core_toy PRIVATE "SIDIFF_NUMPY_BUILT=\"${SIDIFF_NUMPY_BUILT}\"")
      set_target_properties(sidiff_core_toy PROPERTIES OUTPUT_NAME _core
                            LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/toy_python)
    endif()
  endif()
  add_executable(test_c_schema c/test_c_schema.cpp)
  target_link_libraries(test_c_schema PRIVATE sidiff::c sidiff::sidiff)
  target_compile_options(test_c_schema PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME c_api.schema COMMAND test_c_schema)
  # The C API against sidiff_stream, byte for byte, on the golden inputs of the
  # paper's two presets (in a cross tree both are the target's, and
  # cross.identical ties sidiff_stream to the host's).
  add_executable(c_api_stream c/c_api_stream.c)
  target_link_libraries(c_api_stream PRIVATE sidiff::c m)
  set_target_properties(c_api_stream PROPERTIES LINKER_LANGUAGE CXX)
  target_compile_options(c_api_stream PRIVATE -Wall -Wextra -Wpedantic -Werror -std=c11)
  if(TARGET sidiff_stream)
    foreach(line IN LISTS SIDIFF_GOLDEN)
      if(line MATCHES "^([^ ]+) +--preset paper-(constant|adaptive)$")
        add_test(NAME c_api.same_as_stream.${CMAKE_MATCH_1}
          COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${SIDIFF_EMULATOR}"
                  -DSTREAM=$<TARGET_FILE:sidiff_stream> -DC_API_STREAM=$<TARGET_FILE:c_api_stream>
                  -DPRESET=${CMAKE_MATCH_2} -DFLOAT=${SIDIFF_C_FLOAT}
                  -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/golden/${CMAKE_MATCH_1}.in.csv
                  -DOUT=${CMAKE_CURRENT_BINARY_DIR}/c_api_same/${CMAKE_MATCH_1}
                  -P ${CMAKE_CURRENT_SOURCE_DIR}/c/run_same_as_stream.cmake)
      endif()
    endforeach()
  endif()
endif()

# The firmware preset configures and builds (float C API, -Os, no exceptions/RTTI).
# Not in a cross tree: the preset is a configuration of its own, with the
# host's default compiler.
if(NOT CMAKE_CROSSCOMPILING AND SIDIFF_PACKAGE_TESTS)
  add_test(NAME package.firmware_preset
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/firmware_preset
            -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_firmware_preset.cmake)
endif()

# Determinism across runs and across -O0/-O2 (see run_determinism.cmake).
if(TARGET sidiff_stream_O0)
  add_test(NAME determinism.O0_O2_runs
    COMMAND ${CMAKE_COMMAND} "-DEMULATOR=${SIDIFF_EMULATOR}"
            -DSTREAM=$<TARGET_FILE:sidiff_stream> -DSTREAM_O0=$<TARGET_FILE:sidiff_stream_O0>
            -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/data/golden/nan_bursts_adaptive.in.csv
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cpp/run_determinism.cmake)
endif()

# Seeded random fuzzing of validation and step(); a short run here, a long
# one behind `make fuzz`. The verdicts are compared with the Python
# validator in tests/python/test_fuzz.py.
sidiff_program(fuzz_cascade fuzz/fuzz_cascade.cpp)
add_test(NAME fuzz.short COMMAND fuzz_cascade 3000 1)

# Cross tree: the target's sidiff_stream (under the emulator) against the
# host's (SIDIFF_HOST_STREAM, the x86-64 build of the main tree) on every
# golden input, in double and with --float, byte for byte
# (cpp/run_cross_identity.cmake says where they may differ and by how much).
if(CMAKE_CROSSCOMPILING AND TARGET sidiff_stream)
  set(SIDIFF_HOST_STREAM "" CACHE FILEPATH "sidiff_stream built for the host, compared with the cross-built one")
  if(SIDIFF_HOST_STREAM)
    foreach(line IN LISTS SIDIFF_GOLDEN)
      string(REGEX MATCH "^([^ ]+) +(.*)$" _match "${line}")
      add_test(NAME cross.identical.${CMAKE_MATCH_1}
        COMMAND ${CMAKE_COMMAND}
          "-DEMULATOR=${SIDIFF_EMULATOR}"
          -DSTREAM=$<TARGET_FILE:sidiff_stream>
          -DHOST_STREAM=${SIDIFF_HOST_STREAM}
          -DCOMPARE=$<TARGET_FILE:golden_compare>
          -DDATA=${CMAKE_CURRENT_SOURCE_DIR}/data/golden
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cross
          -DNAME=${CMAKE_MATCH_1}
          "-DARGS=${CMAKE_MATCH_2}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cpp/run_cross_identity.cmake)
    endforeach()
  else()
    message(STATUS "sidiff: SIDIFF_HOST_STREAM not set, the cross.identical tests are left out")
  endif()
endif()

# The examples (examples/), built and run as tests.
if(SIDIFF_BUILD_EXAMPLES)
  add_subdirectory(${PROJECT_SOURCE_DIR}/examples ${PROJECT_BINARY_DIR}/examples)
endif()
