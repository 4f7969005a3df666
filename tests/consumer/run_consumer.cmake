# SPDX-License-Identifier: MIT
# ctest driver for the consumer projects.
#   MODE=installed:    install the build tree into a temporary prefix (with the
#                      licence), then configure, build and run the consumer
#                      against it (which checks sidiff_LICENSE).
#   MODE=subdirectory: configure, build and run the add_subdirectory consumer.
#   MODE=fetchcontent: the same with FetchContent.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
if(MODE STREQUAL "installed")
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK}/prefix
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install failed")
  endif()
  if(NOT EXISTS ${WORK}/prefix/share/cmake/sidiff/sidiffConfig.cmake)
    message(FATAL_ERROR "no arch-independent package config in share/cmake/sidiff")
  endif()
  if(NOT EXISTS ${WORK}/prefix/share/licenses/sidiff/LICENSE)
    message(FATAL_ERROR "no licence in share/licenses/sidiff")
  endif()
  file(READ ${WORK}/prefix/share/licenses/sidiff/LICENSE licence)
  if(NOT licence MATCHES "^MIT License\n")
    message(FATAL_ERROR "share/licenses/sidiff/LICENSE is not the MIT licence")
  endif()
  # Relocatable: move the prefix before using it.
  file(RENAME ${WORK}/prefix ${WORK}/moved-prefix)
  set(extra -DCMAKE_PREFIX_PATH=${WORK}/moved-prefix)
  set(src ${SOURCE_DIR}/tests/consumer/installed)
else()
  set(extra -DSIDIFF_SOURCE_DIR=${SOURCE_DIR})
  set(src ${SOURCE_DIR}/tests/consumer/${MODE})
endif()
# No build type: the consumer is compiled without optimisation (half the compile time of -O3). What
# these tests check is the packaging (the targets, their usage requirements, the licence); the
# program checks its velocity to 1 mm/s, not to the bit. Only the consumer's program is built
# (--target app): the add_subdirectory and FetchContent consumers would otherwise build sidiff's C
# library too, which the package.deb test builds a consumer against.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${src} -B ${WORK}/build ${extra} -DCMAKE_BUILD_TYPE=
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer configure failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build --target app RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer build failed")
endif()
execute_process(COMMAND ${WORK}/build/app RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "consumer program failed")
endif()
