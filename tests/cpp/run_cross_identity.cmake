# SPDX-License-Identifier: MIT
# Cross tree: run the cross-built sidiff_stream (STREAM, under EMULATOR) and
# the host's (HOST_STREAM) on the golden input NAME with its ARGS, in double
# and with --float, and require the two outputs to be the same byte for byte.
#
# The one exception is the kalman baseline. Its steady-state design
# (include/sidiff/baselines/kalman.hpp: the Riccati doubling in 3×3 Eigen
# products and inverses, once at construction) goes through Eigen's
# vectorised kernels, and Eigen's NEON multiply-add (pmadd) is the fused
# vfmaq_f64 intrinsic wherever __ARM_FEATURE_FMA is defined, which is every
# aarch64 target: -ffp-contract=off, which keeps the compiler from fusing,
# does not reach an intrinsic. SSE2 on x86-64 multiplies and rounds, then
# adds. The gain differs by up to 5 ulp (paper defaults: 0.80873027499567596,
# 3.1629032375118178, 6.184977364620253 on x86-64; 0.80873027499567607,
# 3.1629032375118196, 6.1849773646202513 on aarch64), the filter's outputs by
# at most 3.8e-14 of the column's scale (measured: baseline_kf_bursts_noisy
# 3.8e-14, baseline_kf_paper 8.3e-15), 2.6e4 times inside the golden
# tolerance. Built with -U__ARM_FEATURE_FMA (Eigen then uses the unfused
# vmlaq_f64) the aarch64 output is the x86-64 one byte for byte. In float the
# gain is the double design rounded to float, which has so far absorbed the
# difference (identical). So for kalman the outputs must agree within the
# golden tolerance (golden_compare: 1e-9 of each column's scale, `valid`
# exactly); every other method's, the cascade's in particular, bit for bit.
separate_arguments(arg_list UNIX_COMMAND "${ARGS}")
file(MAKE_DIRECTORY ${OUT})
set(tolerant FALSE)
if(ARGS MATCHES "--method +kalman")
  set(tolerant TRUE)
endif()
foreach(scalar IN ITEMS double float)
  set(extra "")
  if(scalar STREQUAL "float")
    set(extra --float)
  endif()
  set(target_out ${OUT}/${NAME}.${scalar}.target.csv)
  set(host_out ${OUT}/${NAME}.${scalar}.host.csv)
  execute_process(COMMAND ${EMULATOR} ${STREAM} ${arg_list} ${extra}
    INPUT_FILE ${DATA}/${NAME}.in.csv OUTPUT_FILE ${target_out} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NAME} (${scalar}): the cross-built sidiff_stream failed (${rc})")
  endif()
  execute_process(COMMAND ${HOST_STREAM} ${arg_list} ${extra}
    INPUT_FILE ${DATA}/${NAME}.in.csv OUTPUT_FILE ${host_out} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NAME} (${scalar}): the host's sidiff_stream ${HOST_STREAM} failed (${rc})")
  endif()
  file(SIZE ${target_out} bytes)
  if(bytes LESS 1000)
    message(FATAL_ERROR "${NAME} (${scalar}): output too short (${bytes} bytes)")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${target_out} ${host_out} RESULT_VARIABLE differ)
  if(differ EQUAL 0)
    message(STATUS "${NAME} (${scalar}): identical, ${bytes} bytes")
  elseif(tolerant)
    execute_process(COMMAND ${EMULATOR} ${COMPARE} ${target_out} ${host_out}
      OUTPUT_VARIABLE report ERROR_VARIABLE report RESULT_VARIABLE rc)
    string(STRIP "${report}" report)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "${NAME} (${scalar}): differs beyond the golden tolerance: ${report}")
    endif()
    message(STATUS "${NAME} (${scalar}): differs within the golden tolerance (kalman design, fused multiply-add in Eigen's NEON kernels): ${report}")
  else()
    message(FATAL_ERROR "${NAME} (${scalar}): the outputs differ (${target_out}, ${host_out})")
  endif()
endforeach()
