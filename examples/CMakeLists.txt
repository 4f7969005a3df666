# SPDX-License-Identifier: MIT
# The examples (README.md, "Examples"), each built and run by ctest as example.<name>: each checks its
# own result and fails the test when it is off (the bound and its reason are in the example).

sidiff_program(example_01_control_loop 01_control_loop.cpp)
add_test(NAME example.01_control_loop COMMAND example_01_control_loop)

sidiff_program(example_05_bank 05_bank.cpp)
add_test(NAME example.05_bank COMMAND example_05_bank)

# The firmware loop: the host's sidiff_image writes the image at build time (not in a cross tree,
# whose sidiff_image runs on the target only).
if(SIDIFF_BUILD_C AND TARGET sidiff_image AND NOT CMAKE_CROSSCOMPILING)
  set(EXAMPLE_IMAGE ${CMAKE_CURRENT_BINARY_DIR}/image.h)
  add_custom_command(OUTPUT ${EXAMPLE_IMAGE}
    COMMAND sidiff_image $<$<BOOL:${SIDIFF_C_FLOAT}>:--float> --name g_image --preset scaled --set h=0.001
            > ${EXAMPLE_IMAGE}
    DEPENDS sidiff_image COMMENT "the example's cascade image (sidiff_image)")
  add_executable(example_02_firmware_image 02_firmware_image.c ${EXAMPLE_IMAGE})
  target_include_directories(example_02_firmware_image PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(example_02_firmware_image PRIVATE sidiff::c m)
  set_target_properties(example_02_firmware_image PROPERTIES LINKER_LANGUAGE CXX)
  target_compile_options(example_02_firmware_image PRIVATE -Wall -Wextra -Wpedantic -Werror -std=c11)
  add_test(NAME example.02_firmware_image COMMAND example_02_firmware_image)
endif()

# The Python examples, with the library of this tree (as the Python tests run).
if(SIDIFF_BUILD_PYTHON AND NOT CMAKE_CROSSCOMPILING)
  foreach(name 03_offline_analysis 04_tune_and_emit)
    set(dir ${CMAKE_CURRENT_BINARY_DIR}/${name})
    file(MAKE_DIRECTORY ${dir})
    add_test(NAME example.${name} COMMAND ${SIDIFF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py ${dir}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(example.${name} PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python")
  endforeach()
endif()
