# Cross build for 32-bit Arm Linux (Debian's crossbuild-essential-armhf: ARMv7-A, VFPv3-D16,
# hard float), run under qemu-user. Not an ECU target itself: it is the way to *run* the C++
# tests where size_t, long and pointers are 32 bits wide, as on the bare-metal Cortex-R5F/M7
# target (arm-none-eabi.cmake), which cannot run them. Same use as aarch64-linux-gnu.cmake.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(FMCWTRACK_CROSS_TRIPLE arm-linux-gnueabihf)
set(CMAKE_C_COMPILER ${FMCWTRACK_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${FMCWTRACK_CROSS_TRIPLE}-g++)

set(CMAKE_FIND_ROOT_PATH /usr/${FMCWTRACK_CROSS_TRIPLE})
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm;-L;/usr/${FMCWTRACK_CROSS_TRIPLE})

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Eigen's header-only CMake package from the host (see aarch64-linux-gnu.cmake).
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
