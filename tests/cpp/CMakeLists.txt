# GoogleTest: Debian's libgtest-dev package, or (cross builds) the sources Debian's googletest
# package ships, added as a subdirectory.
set(FMCWTRACK_GTEST_SOURCE_DIR "" CACHE PATH "Build GoogleTest from these sources (e.g. /usr/src/googletest)")
if(FMCWTRACK_GTEST_SOURCE_DIR)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${FMCWTRACK_GTEST_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest ALIAS gtest)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
else()
  find_package(GTest REQUIRED)
endif()

# Test support: an operator new/delete (and, on glibc, malloc) that counts, for the
# no-allocation tests, and the EigenNoMalloc guard (support/eigen_no_malloc.hpp).
# OBJECT, not STATIC: the replacements must be linked into every test even where nothing in the
# test itself refers to them first (an archive member would then be skipped).
add_library(fmcwtrack_test_support OBJECT support/alloc_counter.cpp)
# fmcwtrack_flags: the same warnings, and the same EIGEN_RUNTIME_NO_MALLOC setting as the core.
target_include_directories(fmcwtrack_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fmcwtrack_test_support PUBLIC fmcwtrack_core GTest::gtest PRIVATE fmcwtrack_flags)

# One executable per area: tests/cpp/test_<area>.cpp.
file(GLOB FMCWTRACK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FMCWTRACK_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fmcwtrack_core fmcwtrack_test_support fmcwtrack_flags
    GTest::gtest_main)
  add_test(NAME ${name} COMMAND ${name})
endforeach()

# Consumer project: builds against the installed package with find_package(fmcwtrack CONFIG).
if(FMCWTRACK_INSTALL AND NOT CMAKE_CROSSCOMPILING)
  set(consumer_prefix ${CMAKE_BINARY_DIR}/consumer-install)
  add_test(NAME consumer_install
    COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${consumer_prefix})
  add_test(NAME consumer_build
    COMMAND ${CMAKE_COMMAND} -E env CTEST_OUTPUT_ON_FAILURE=1
            ${CMAKE_CTEST_COMMAND} --build-and-test
            ${CMAKE_SOURCE_DIR}/tests/cmake/consumer ${CMAKE_BINARY_DIR}/consumer-build
            --build-generator ${CMAKE_GENERATOR}
            --build-options -DCMAKE_PREFIX_PATH=${consumer_prefix} -DCMAKE_BUILD_TYPE=Release
            --test-command ${CMAKE_CTEST_COMMAND} --output-on-failure)
  set_tests_properties(consumer_install PROPERTIES FIXTURES_SETUP consumer)
  set_tests_properties(consumer_build PROPERTIES FIXTURES_REQUIRED consumer)
endif()

# Cross-architecture float comparison (tools/cross compares x86-64 with aarch64 under qemu).
add_executable(fp_probe determinism/fp_probe.cpp)
target_link_libraries(fp_probe PRIVATE fmcwtrack_core fmcwtrack_flags)

# The C API test program (tests/c), registered with ctest.
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../c ${CMAKE_CURRENT_BINARY_DIR}/c)

# The whole C++ chain over cubes from a file, for tests/python/test_determinism.py (C++ vs Python).
add_executable(chain_dump determinism/chain_dump.cpp)
target_link_libraries(chain_dump PRIVATE fmcwtrack_core fmcwtrack_flags)
