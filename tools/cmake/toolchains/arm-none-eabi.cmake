# Bare-metal Arm (Debian's gcc-arm-none-eabi + libnewlib-arm-none-eabi +
# libstdc++-arm-none-eabi-newlib). Builds the core as a static library and the firmware example;
# nothing runs.
#
#   cmake -S . -B build/arm-none-eabi -DCMAKE_TOOLCHAIN_FILE=tools/cmake/toolchains/arm-none-eabi.cmake \
#         -DFMCWTRACK_FFT=eigen -DFMCWTRACK_NO_EXCEPTIONS=ON
#
# FMCWTRACK_ARM_CPU picks the core (both have a hardware FPU, hard-float ABI):
#   cortex-r5f (default): the safety MCU class of TI's automotive radar SoCs (AWR294x; the
#                         AWR1443/16xx/18xx MSS is the R4F, same ISA); VFPv3-D16, Thumb-2.
#   cortex-m7:            FPv5-D16 (single and double precision), Thumb-2.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(FMCWTRACK_ARM_CPU "cortex-r5f" CACHE STRING "Target core: cortex-r5f or cortex-m7")
set_property(CACHE FMCWTRACK_ARM_CPU PROPERTY STRINGS cortex-r5f cortex-m7)
if(FMCWTRACK_ARM_CPU STREQUAL "cortex-r5f")
  set(_fmcwtrack_cpu_flags "-mcpu=cortex-r5 -mfpu=vfpv3-d16 -mfloat-abi=hard -mthumb")
elseif(FMCWTRACK_ARM_CPU STREQUAL "cortex-m7")
  set(_fmcwtrack_cpu_flags "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
else()
  message(FATAL_ERROR "FMCWTRACK_ARM_CPU must be cortex-r5f or cortex-m7, not '${FMCWTRACK_ARM_CPU}'")
endif()

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_AR arm-none-eabi-ar CACHE FILEPATH "")
set(CMAKE_RANLIB arm-none-eabi-ranlib CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "size tool for the footprint report")

# There is no OS to link a test program against during compiler checks.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Every function and object in its own section so the linker drops what the firmware does not
# call (--gc-sections); this is what makes the size report mean "what this firmware needs".
set(CMAKE_C_FLAGS_INIT "${_fmcwtrack_cpu_flags} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${_fmcwtrack_cpu_flags} -ffunction-sections -fdata-sections")
# newlib-nano (small printf/malloc, libstdc++_nano) and nosys stubs for the syscalls
# (_write, _sbrk, ...): the firmware provides its own _sbrk over a static arena.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_fmcwtrack_cpu_flags} --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Eigen is header-only: its CMake package on the host is fine for the target (see the aarch64
# toolchain file).
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
