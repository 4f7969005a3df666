# SPDX-License-Identifier: MIT
# Run sidiff_stream on a committed golden input and compare with the committed
# output of the NumPy reference (tolerance in golden_compare.cpp). EMULATOR:
# the command both programs run under in a cross tree (empty natively).
separate_arguments(arg_list UNIX_COMMAND "${ARGS}")
file(MAKE_DIRECTORY ${OUT})
execute_process(
  COMMAND ${EMULATOR} ${STREAM} ${arg_list}
  INPUT_FILE ${DATA}/${NAME}.in.csv
  OUTPUT_FILE ${OUT}/${NAME}.out.csv
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "sidiff_stream failed (${rc}) on ${NAME}")
endif()
execute_process(COMMAND ${EMULATOR} ${COMPARE} ${OUT}/${NAME}.out.csv ${DATA}/${NAME}.out.csv RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "golden mismatch on ${NAME}")
endif()
