# Built by the `fuzz` preset only (clang, libFuzzer, ASan + UBSan).
add_executable(fuzz_problem_loader fuzz_problem_loader.cpp)
target_link_libraries(fuzz_problem_loader PRIVATE vsaopt)
target_link_options(fuzz_problem_loader PRIVATE -fsanitize=fuzzer)
