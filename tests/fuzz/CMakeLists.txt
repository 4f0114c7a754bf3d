# libFuzzer targets (FSI_BUILD_FUZZ=ON, clang only: the "fuzz" preset, scripts/fuzz.sh,
# docs/fuzzing.md): the case-file reader and the message decoder, instrumented with the
# fuzzer's coverage and AddressSanitizer + UndefinedBehaviorSanitizer (set for every target
# in the top-level CMakeLists.txt). The same inputs as regression tests of the normal build:
# tests/unit/core/test_fuzz_case_file_regressions.cpp, tests/unit/coupling/
# test_fuzz_message_regressions.cpp.
add_executable(fuzz_case_file fuzz_case_file.cpp)
target_link_libraries(fuzz_case_file PRIVATE fsi_core fsi_project_options)
target_link_options(fuzz_case_file PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_messages fuzz_messages.cpp)
target_link_libraries(fuzz_messages PRIVATE fsi_coupling fsi_project_options)
target_link_options(fuzz_messages PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_message_seeds message_seeds.cpp)
target_link_libraries(fuzz_message_seeds PRIVATE fsi_coupling fsi_project_options)
