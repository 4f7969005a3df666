# SPDX-License-Identifier: MIT
# sidiff_stream built with the toy method (toy_method.hpp): it offers it, configures
# it by params and runs it as every method runs. -DSTREAM=<sidiff_stream_toy> -DWORK=<dir>
# -DEMULATOR=<the cross tree's emulator, empty natively>
file(WRITE ${WORK}/toy_in.csv "y\n1\n2\n")
execute_process(COMMAND ${EMULATOR} ${STREAM} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT help MATCHES "\\|cascade\\|([a-z0-9_]+\\|)*toy ")  # the last of the list
  message(FATAL_ERROR "--help does not offer the toy method:\n${help}")
endif()
execute_process(COMMAND ${EMULATOR} ${STREAM} --method toy --set h=1 INPUT_FILE ${WORK}/toy_in.csv OUTPUT_VARIABLE out
                RESULT_VARIABLE rc)
# Seeded from y = 1 (x = 1, v = 0), then p = 1, r = 1: x = 1.5, v = k2 r / h = 0.1.
set(expected "t,y,position,velocity,acceleration,valid\n1,1,1,0,0,1\n2,2,1.5,0.10000000000000001,0,1\n")
if(NOT rc EQUAL 0 OR NOT out STREQUAL expected)
  message(FATAL_ERROR "--method toy: status ${rc}, output\n${out}\nexpected\n${expected}")
endif()
execute_process(COMMAND ${EMULATOR} ${STREAM} --method toy --set params.k3=1 INPUT_FILE ${WORK}/toy_in.csv
                ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 2 OR NOT err MATCHES "unknown parameter of method 'toy'; allowed: k1, k2")
  message(FATAL_ERROR "--set params.k3: status ${rc}, ${err}")
endif()
execute_process(COMMAND ${EMULATOR} ${STREAM} --method toy --set params.k1=0 INPUT_FILE ${WORK}/toy_in.csv
                ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 2 OR NOT err MATCHES "params.k1: out of range")
  message(FATAL_ERROR "--set params.k1=0: status ${rc}, ${err}")
endif()
