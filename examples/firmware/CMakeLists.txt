# Firmware-style example for a bare-metal Arm core (tools/cmake/toolchains/arm-none-eabi.cmake):
# static buffers, configure once from a sealed arena, then a per-frame loop that never allocates.
# It links and is measured with arm-none-eabi-size (tools/cross); it does not run.
add_executable(fmcwtrack_firmware main.cpp runtime.cpp)
target_link_libraries(fmcwtrack_firmware PRIVATE fmcwtrack_core fmcwtrack_flags)
set_target_properties(fmcwtrack_firmware PROPERTIES SUFFIX ".elf")
target_link_options(fmcwtrack_firmware PRIVATE
  -Wl,-Map=$<TARGET_FILE_DIR:fmcwtrack_firmware>/fmcwtrack_firmware.map)
