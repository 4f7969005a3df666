# SPDX-License-Identifier: MIT
# Consumer that brings sidiff in with FetchContent (here from a local source
# directory; a GIT_REPOSITORY/URL works the same way).
cmake_minimum_required(VERSION 3.18)
project(sidiff_consumer_fetchcontent LANGUAGES CXX)
include(FetchContent)
FetchContent_Declare(sidiff SOURCE_DIR ${SIDIFF_SOURCE_DIR})
FetchContent_MakeAvailable(sidiff)
if(TARGET _core OR TARGET sidiff_tests)
  message(FATAL_ERROR "sidiff built its bindings or tests as a subproject")
endif()
add_executable(app ../app.cpp)
target_link_libraries(app PRIVATE sidiff::sidiff)
