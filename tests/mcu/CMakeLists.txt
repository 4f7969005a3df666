# SPDX-License-Identifier: MIT
# Cortex-M4F test programs (SIDIFF_BUILD_MCU, cross-built with
# cmake/toolchains/arm-none-eabi-cortex-m4f.cmake; `make mcu`, run by
# `make test`), run under QEMU's mps2-an386 board with semihosting:
#   golden_runner[_fastpow].elf  the float C API on the golden inputs (run_golden_mcu.py)
#   mcu_cost.elf                  instructions, object bytes and stack per step (run_mcu.py)
#   app_*.elf                     minimal applications whose flash run_mcu.py reports
#   image_check.elf               a cascade image made on the host against the target's own design
# The C API is the top-level sidiff_c, built as the `firmware` preset builds it
# (MinSizeRel: -Os, -fno-exceptions -fno-rtti, float).
enable_language(ASM)
set(MCU_LD ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld)
set(MCU_FLAGS -Wall -Wextra -Wconversion -Werror -ffp-contract=off)

add_library(mcu_startup OBJECT startup.cpp)
target_compile_options(mcu_startup PRIVATE ${MCU_FLAGS})

# The C API with the libm-free float power (SIDIFF_C_FAST_POWF).
add_library(sidiff_c_fastpow STATIC ${PROJECT_SOURCE_DIR}/src/sidiff_c.cpp)
target_link_libraries(sidiff_c_fastpow PRIVATE sidiff)
target_include_directories(sidiff_c_fastpow PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_options(sidiff_c_fastpow PRIVATE -fno-exceptions -fno-rtti -ffp-contract=off)  # as sidiff_c
target_compile_definitions(sidiff_c_fastpow PUBLIC SIDIFF_C_FLOAT PRIVATE SIDIFF_C_MAX_HP_ORDER=${SIDIFF_C_MAX_HP_ORDER}
                           SIDIFF_C_FAST_POWF=1)

# mcu_program(NAME SPECS SOURCE LIBS...): an ELF on the start-up code and the board's linker script.
function(mcu_program name specs source)
  add_executable(${name} ${source} $<TARGET_OBJECTS:mcu_startup>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_link_libraries(${name} PRIVATE sidiff ${ARGN} m)
  target_compile_options(${name} PRIVATE ${MCU_FLAGS})
  target_link_options(${name} PRIVATE -T${MCU_LD} -nostartfiles --specs=${specs} -Wl,-Map=${name}.map)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS ${MCU_LD})
endfunction()

mcu_program(golden_runner rdimon.specs golden_runner.cpp sidiff_c)
mcu_program(golden_runner_fastpow rdimon.specs golden_runner.cpp sidiff_c_fastpow)
mcu_program(mcu_cost nosys.specs mcu_cost.cpp sidiff_c)
target_compile_options(mcu_cost PRIVATE -O2)  # the speed build (after MinSizeRel's -Os)
mcu_program(app_empty nosys.specs app_empty.cpp)
mcu_program(app_capi nosys.specs app_capi.cpp sidiff_c)
mcu_program(app_capi_fastpow nosys.specs app_capi.cpp sidiff_c_fastpow)

# Designed on the host: the paper's adaptive cascade as a float image (the
# host's sidiff_image), loaded on the target.
set(SIDIFF_HOST_IMAGE "" CACHE FILEPATH "The host's sidiff_image (the cascade image of app_image and image_check)")
set(MCU_IMAGE ${CMAKE_CURRENT_BINARY_DIR}/paper_adaptive_image.h)
add_custom_command(OUTPUT ${MCU_IMAGE}
  COMMAND ${SIDIFF_HOST_IMAGE} --float --name g_image --preset paper-adaptive > ${MCU_IMAGE}
  DEPENDS ${SIDIFF_HOST_IMAGE} COMMENT "cascade image (host's sidiff_image)")
add_custom_target(mcu_image DEPENDS ${MCU_IMAGE})
mcu_program(app_image nosys.specs app_image.c sidiff_c)
mcu_program(app_image_fastpow nosys.specs app_image.c sidiff_c_fastpow)
mcu_program(image_check rdimon.specs image_check.c sidiff_c)
foreach(t app_image app_image_fastpow image_check)
  add_dependencies(${t} mcu_image)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  target_compile_options(${t} PRIVATE $<$<COMPILE_LANGUAGE:C>:-std=c11>)
endforeach()

find_program(SIDIFF_QEMU_ARM qemu-system-arm REQUIRED)
find_program(SIDIFF_ARM_SIZE arm-none-eabi-size REQUIRED)
set(SIDIFF_PYTHON /usr/bin/python3 CACHE FILEPATH "Host Python for the MCU test drivers")
set(SIDIFF_HOST_STREAM "" CACHE FILEPATH "The host's sidiff_stream (its --float run is compared with the target's)")

foreach(variant "" "_fastpow")
  add_test(NAME mcu.golden${variant}
    COMMAND ${SIDIFF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_golden_mcu.py --qemu ${SIDIFF_QEMU_ARM}
            --elf $<TARGET_FILE:golden_runner${variant}> --golden ${PROJECT_SOURCE_DIR}/tests/data/golden
            --work ${CMAKE_CURRENT_BINARY_DIR}/golden${variant} --host-stream ${SIDIFF_HOST_STREAM}
            --report ${PROJECT_BINARY_DIR}/mcu_golden${variant}.json --max-hp-order ${SIDIFF_C_MAX_HP_ORDER})
endforeach()
add_test(NAME mcu.cost
  COMMAND ${SIDIFF_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_mcu.py --qemu ${SIDIFF_QEMU_ARM} --size ${SIDIFF_ARM_SIZE}
          --cost $<TARGET_FILE:mcu_cost> --empty $<TARGET_FILE:app_empty> --capi $<TARGET_FILE:app_capi>
          --capi-fastpow $<TARGET_FILE:app_capi_fastpow> --image $<TARGET_FILE:app_image>
          --image-fastpow $<TARGET_FILE:app_image_fastpow>
          --image-check $<TARGET_FILE:image_check> --out ${PROJECT_BINARY_DIR}/mcu.json)
set_tests_properties(mcu.cost PROPERTIES DEPENDS "mcu.golden;mcu.golden_fastpow")
