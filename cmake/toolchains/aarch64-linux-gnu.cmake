# SPDX-License-Identifier: MIT
# Cross-compilation to 64-bit Arm Linux with Debian's cross toolchain
# (g++-aarch64-linux-gnu), the programs run by ctest under QEMU user mode
# (qemu-user): `make cross-aarch64`, or
#   cmake -S . -B build/aarch64 --toolchain cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DSIDIFF_BUILD_PYTHON=OFF -DSIDIFF_BUILD_BENCH=OFF
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(SIDIFF_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${SIDIFF_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${SIDIFF_CROSS_TRIPLE}-g++)

# The target's C library, loader and libstdc++ (Debian's libc6-dev-arm64-cross
# and friends, pulled in by g++-aarch64-linux-gnu).
set(SIDIFF_CROSS_ROOT /usr/${SIDIFF_CROSS_TRIPLE})

# add_test(COMMAND <target>), catch_discover_tests and the cmake -P test
# scripts (tests/CMakeLists.txt) run the target's programs through this.
# -L: where qemu finds ld-linux-aarch64.so.1 and the shared libraries.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-${CMAKE_SYSTEM_PROCESSOR};-L;${SIDIFF_CROSS_ROOT})

# Libraries and headers from the target's root only; programs (cmake, the
# emulator) from the host. Packages from both: the only ones the cross tree
# looks for, Eigen3 (/usr/share/eigen3/cmake) and Catch2 v2
# (/usr/lib/cmake/Catch2, with its Catch module), are header-only and
# architecture-independent, so the host's copies serve the target.
set(CMAKE_FIND_ROOT_PATH ${SIDIFF_CROSS_ROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
