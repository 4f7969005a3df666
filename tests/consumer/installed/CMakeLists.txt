# SPDX-License-Identifier: MIT
# Consumer of an installed sidiff: find_package(sidiff CONFIG REQUIRED), and with SIDIFF_REQUIRE_C
# (the Debian package's test) the C API's package too: find_package(sidiff_c).
cmake_minimum_required(VERSION 3.18)
project(sidiff_consumer_installed LANGUAGES C CXX)
find_package(sidiff 0.1 CONFIG REQUIRED)
if(NOT sidiff_LICENSE STREQUAL "MIT")
  message(FATAL_ERROR "sidiff's package config: sidiff_LICENSE is '${sidiff_LICENSE}', expected MIT")
endif()
add_executable(app ../app.cpp)
target_link_libraries(app PRIVATE sidiff::sidiff)
if(SIDIFF_REQUIRE_C)
  find_package(sidiff_c 0.1 CONFIG REQUIRED)
  add_executable(app_c ../app_c.c)
  target_link_libraries(app_c PRIVATE sidiff::c m)
  set_target_properties(app_c PROPERTIES LINKER_LANGUAGE CXX)  # the C API is C++ inside: libstdc++
endif()
