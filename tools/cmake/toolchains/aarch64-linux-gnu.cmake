# Cross build for 64-bit Arm Linux (Debian's crossbuild-essential-arm64), run under qemu-user.
#
#   cmake -S . -B build/aarch64 -DCMAKE_TOOLCHAIN_FILE=tools/cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DFMCWTRACK_FFT=eigen -DFMCWTRACK_GTEST_SOURCE_DIR=/usr/src/googletest
#
# CMAKE_CROSSCOMPILING_EMULATOR makes ctest (and add_test) run every test executable as
# `qemu-aarch64 -L /usr/aarch64-linux-gnu <test>`; -L points qemu's dynamic loader at the
# target's glibc/libstdc++ that crossbuild-essential-arm64 installs there.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(FMCWTRACK_CROSS_TRIPLE aarch64-linux-gnu)
set(CMAKE_C_COMPILER ${FMCWTRACK_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${FMCWTRACK_CROSS_TRIPLE}-g++)

set(CMAKE_FIND_ROOT_PATH /usr/${FMCWTRACK_CROSS_TRIPLE})
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/${FMCWTRACK_CROSS_TRIPLE})

# Programs (qemu, python) come from the host; libraries and headers only from the target tree,
# so nothing of the host's x86-64 libraries can be linked by mistake.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# CMake packages from both: Eigen3Config.cmake lives on the host (/usr/share/eigen3/cmake) and
# Eigen is header-only, so the host's copy is the target's copy. Its target only adds
# -I/usr/include/eigen3 (no host library, no other host header directory).
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
