# libFuzzer targets (built by tools/fuzz with clang). Every tests/fuzz/fuzz_<name>.cpp becomes the
# executable fuzz_<name>; it includes fuzz_support.hpp and defines fuzz_seeds() and
# LLVMFuzzerTestOneInput(). The core is built here too, instrumented for coverage and with
# ASan + UBSan, so the fuzzer sees inside it.
cmake_minimum_required(VERSION 3.16)
project(fmcwtrack_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "libFuzzer needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
set(FMCWTRACK_FUZZ_SANITIZERS address,undefined)
add_compile_options(-fsanitize=fuzzer-no-link,${FMCWTRACK_FUZZ_SANITIZERS}
  -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=${FMCWTRACK_FUZZ_SANITIZERS})

set(FMCWTRACK_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(FMCWTRACK_PYTHON OFF CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. fmcwtrack EXCLUDE_FROM_ALL)

file(GLOB FMCWTRACK_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FMCWTRACK_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE fmcwtrack_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
