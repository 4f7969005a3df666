# SPDX-License-Identifier: MIT
# ctest driver: configure and build the `firmware` preset in a temporary tree.
file(REMOVE_RECURSE ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} --preset firmware -B ${WORK} RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "firmware preset: configure failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK} --target sidiff_c RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "firmware preset: build failed")
endif()
if(NOT EXISTS ${WORK}/libsidiff_c.a)
  message(FATAL_ERROR "firmware preset: no libsidiff_c.a")
endif()
