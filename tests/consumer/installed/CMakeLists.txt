# SPDX-License-Identifier: MIT
# Consumer of an installed sidiff: find_package(sidiff CONFIG REQUIRED).
cmake_minimum_required(VERSION 3.18)
project(sidiff_consumer_installed LANGUAGES CXX)
find_package(sidiff 0.1 CONFIG REQUIRED)
if(NOT sidiff_LICENSE STREQUAL "MIT")
  message(FATAL_ERROR "sidiff's package config: sidiff_LICENSE is '${sidiff_LICENSE}', expected MIT")
endif()
add_executable(app ../app.cpp)
target_link_libraries(app PRIVATE sidiff::sidiff)
