cmake_minimum_required(VERSION 3.16)
project(fmcwtrack VERSION 0.1.0 LANGUAGES C CXX)

# Options default to "is this the top-level project" (fmt/nlohmann_json style).
set(FMCWTRACK_IS_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(FMCWTRACK_IS_TOP_LEVEL ON)
endif()
set(FMCWTRACK_TESTS_DEFAULT ${FMCWTRACK_IS_TOP_LEVEL})
if(SKBUILD)
  set(FMCWTRACK_TESTS_DEFAULT OFF)
endif()
# Bare metal (arm-none-eabi toolchain): nothing can run, so no tests by default; the firmware
# example is what proves the core links there.
set(FMCWTRACK_BARE_METAL OFF)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(FMCWTRACK_BARE_METAL ON)
  set(FMCWTRACK_TESTS_DEFAULT OFF)
endif()

set(FMCWTRACK_FFT "fftw" CACHE STRING "FFT backend: fftw (FFTW 3, GPL) or eigen (kissfft inside Eigen)")
set_property(CACHE FMCWTRACK_FFT PROPERTY STRINGS fftw eigen)
option(FMCWTRACK_PYTHON "Build the pybind11 extension fmcwtrack._core" ${SKBUILD})
option(FMCWTRACK_PYTHON_INPLACE "Put the extension into python/fmcwtrack (development builds)" OFF)
option(FMCWTRACK_BUILD_TESTS "Build the C++ tests" ${FMCWTRACK_TESTS_DEFAULT})
option(FMCWTRACK_INSTALL "Generate the install/export rules" ${FMCWTRACK_IS_TOP_LEVEL})
option(FMCWTRACK_WERROR "Treat warnings as errors" OFF)
option(FMCWTRACK_NO_EXCEPTIONS "Build with -fno-exceptions -fno-rtti" OFF)
option(FMCWTRACK_SANITIZE "Build with ASan + UBSan" OFF)
option(FMCWTRACK_EIGEN_NO_MALLOC
  "Compile the core and the tests with EIGEN_RUNTIME_NO_MALLOC and live Eigen asserts, so that fmcwtrack::test::EigenNoMalloc aborts on any Eigen heap allocation" OFF)
option(FMCWTRACK_FP_CONTRACT_OFF
  "Compile with -ffp-contract=off: no compiler-made FMA, so scalar code gives the same bits on x86-64 and aarch64 (docs/ecu.md)" ON)
option(FMCWTRACK_EIGEN_DONT_VECTORIZE
  "Define EIGEN_DONT_VECTORIZE for the core and its users: Eigen's NEON code fuses multiply-adds, so only this makes aarch64 bit-identical to x86-64 (docs/ecu.md)" OFF)
option(FMCWTRACK_BUILD_FIRMWARE "Build the bare-metal firmware example (examples/firmware)" ${FMCWTRACK_BARE_METAL})

if(NOT FMCWTRACK_FFT STREQUAL "fftw" AND NOT FMCWTRACK_FFT STREQUAL "eigen")
  message(FATAL_ERROR "FMCWTRACK_FFT must be fftw or eigen, not '${FMCWTRACK_FFT}'")
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(FMCWTRACK_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(FMCWTRACK_FFT STREQUAL "fftw")
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)
endif()

# Warning and language flags shared by every target of ours.
add_library(fmcwtrack_flags INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(fmcwtrack_flags INTERFACE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wconversion -Wshadow>)
  if(FMCWTRACK_WERROR)
    target_compile_options(fmcwtrack_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Werror>)
  endif()
  if(FMCWTRACK_NO_EXCEPTIONS)
    target_compile_options(fmcwtrack_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
  endif()
  if(FMCWTRACK_SANITIZE)
    # float-cast-overflow is not part of gcc's "undefined" group; the TI .cfg parser once hit it.
    target_compile_options(fmcwtrack_flags INTERFACE -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(fmcwtrack_flags INTERFACE -fsanitize=address,undefined,float-cast-overflow)
  endif()
  if(FMCWTRACK_FP_CONTRACT_OFF)
    target_compile_options(fmcwtrack_flags INTERFACE -ffp-contract=off)
  endif()
  if(FMCWTRACK_EIGEN_NO_MALLOC)
    # Eigen checks is_malloc_allowed() only through eigen_assert, which NDEBUG (Release) compiles
    # out: -UNDEBUG (placed after the build type's -DNDEBUG) keeps it, and Eigen's index checks,
    # alive. Core and tests get the same definition, so Eigen's inline allocators agree (ODR).
    target_compile_definitions(fmcwtrack_flags INTERFACE EIGEN_RUNTIME_NO_MALLOC)
    target_compile_options(fmcwtrack_flags INTERFACE -UNDEBUG)
  endif()
endif()

# The core: every .cpp under cpp/src; files ending in _fftw.cpp / _eigenfft.cpp belong to one
# FFT backend only.
file(GLOB_RECURSE FMCWTRACK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
if(FMCWTRACK_FFT STREQUAL "fftw")
  list(FILTER FMCWTRACK_CORE_SOURCES EXCLUDE REGEX "_eigenfft\\.cpp$")
else()
  list(FILTER FMCWTRACK_CORE_SOURCES EXCLUDE REGEX "_fftw\\.cpp$")
endif()
add_library(fmcwtrack_core STATIC ${FMCWTRACK_CORE_SOURCES})
add_library(fmcwtrack::core ALIAS fmcwtrack_core)
target_include_directories(fmcwtrack_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fmcwtrack_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:fmcwtrack_flags>)
target_compile_features(fmcwtrack_core PUBLIC cxx_std_17)
if(FMCWTRACK_FFT STREQUAL "fftw")
  target_compile_definitions(fmcwtrack_core PUBLIC FMCWTRACK_FFT_FFTW=1)
  target_link_libraries(fmcwtrack_core PUBLIC PkgConfig::FFTW3F)
else()
  target_compile_definitions(fmcwtrack_core PUBLIC FMCWTRACK_FFT_EIGEN=1)
endif()
if(FMCWTRACK_NO_EXCEPTIONS)
  target_compile_definitions(fmcwtrack_core PUBLIC FMCWTRACK_NO_EXCEPTIONS=1)
endif()
if(FMCWTRACK_EIGEN_DONT_VECTORIZE)
  # PUBLIC: every translation unit that sees the core's Eigen types must agree.
  target_compile_definitions(fmcwtrack_core PUBLIC EIGEN_DONT_VECTORIZE)
endif()
set_target_properties(fmcwtrack_core PROPERTIES EXPORT_NAME core)

if(FMCWTRACK_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB FMCWTRACK_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/bindings/*.cpp)
  pybind11_add_module(_core MODULE ${FMCWTRACK_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE fmcwtrack_core fmcwtrack_flags)
  target_compile_definitions(_core PRIVATE FMCWTRACK_VERSION="${PROJECT_VERSION}")
  if(SKBUILD)
    install(TARGETS _core DESTINATION fmcwtrack)
  elseif(FMCWTRACK_PYTHON_INPLACE)
    set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python/fmcwtrack)
  endif()
endif()

if(FMCWTRACK_INSTALL AND NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(TARGETS fmcwtrack_core EXPORT fmcwtrackTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY cpp/include/fmcwtrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT fmcwtrackTargets NAMESPACE fmcwtrack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fmcwtrack)
  configure_package_config_file(cpp/cmake/fmcwtrackConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/fmcwtrackConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fmcwtrack)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fmcwtrackConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fmcwtrackConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/fmcwtrackConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fmcwtrack)
endif()

if(FMCWTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(FMCWTRACK_BUILD_FIRMWARE)
  add_subdirectory(examples/firmware)
endif()
