# libFuzzer targets (QBAL_FUZZ=ON, clang only: the `fuzz` preset). Everything in the build is
# compiled with coverage instrumentation and ASan + UBSan (top-level CMakeLists.txt); only these
# executables link libFuzzer's main. scripts/fuzz.sh seeds their corpora and runs them.
foreach(target fuzz_problem_file fuzz_number_text)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE qbal fmt::fmt qbal_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
