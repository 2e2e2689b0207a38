# Built by the `fuzz` preset only (clang, libFuzzer, ASan + UBSan).
add_executable(fuzz_problem_loader fuzz_problem_loader.cpp)
# The library's core (src/CMakeLists.txt): the loaders and what they call, not the solvers. The
# whole archive, not only the members the loader needs, so that a core file calling a solver
# fails here.
target_link_libraries(fuzz_problem_loader PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,vsaopt_core>")
target_link_options(fuzz_problem_loader PRIVATE -fsanitize=fuzzer)
