# libFuzzer targets (QBAL_FUZZ=ON, clang only: the `fuzz` preset). Everything in the build is
# compiled with coverage instrumentation and ASan + UBSan (top-level CMakeLists.txt); only these
# executables link libFuzzer's main. scripts/fuzz.sh seeds their corpora and runs them.
foreach(target fuzz_problem_file fuzz_number_text fuzz_cases_csv)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE qbal fmt::fmt qbal_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The argument parser needs the verbs' option definitions (src/cli, without main.cpp).
add_executable(fuzz_cli_args fuzz_cli_args.cpp)
target_link_libraries(fuzz_cli_args PRIVATE qbal_cli_commands qbal_warnings)
target_link_options(fuzz_cli_args PRIVATE -fsanitize=fuzzer)
