# The C API test: a C99 program (compiled as C, with the C compiler and strict warnings) that
# uses only fmcwtrack/c_api.h, linked against the C++ core (so the link step uses the C++
# driver, which brings in libstdc++).
add_executable(test_c_api test_c_api.c)
set_target_properties(test_c_api PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                            LINKER_LANGUAGE CXX)
target_compile_options(test_c_api PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Wshadow
                                          -Wstrict-prototypes -Werror)
target_link_libraries(test_c_api PRIVATE fmcwtrack_core fmcwtrack_flags m)
add_test(NAME test_c_api COMMAND test_c_api)
