# SPDX-License-Identifier: MIT
# Consumer that adds sidiff's source tree with add_subdirectory (FetchContent
# works the same way): sidiff's tests and bindings stay off (not top level).
cmake_minimum_required(VERSION 3.18)
project(sidiff_consumer_subdirectory LANGUAGES CXX)
add_subdirectory(${SIDIFF_SOURCE_DIR} sidiff EXCLUDE_FROM_ALL)
if(TARGET _core OR TARGET sidiff_tests)
  message(FATAL_ERROR "sidiff built its bindings or tests as a subproject")
endif()
add_executable(app ../app.cpp)
target_link_libraries(app PRIVATE sidiff::sidiff)
