# libFuzzer targets (configure with CMAKE_CXX_COMPILER=clang++ and -DCHICANE_BUILD_FUZZERS=ON).
add_executable(dbc_parse_fuzzer dbc_parse_fuzzer.cpp)
target_compile_options(dbc_parse_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(dbc_parse_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(dbc_parse_fuzzer PRIVATE chicane_actuation chicane_compile_options)
