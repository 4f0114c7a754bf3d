# Fuzzing (docs/fuzzing.md): a fixed budget of libFuzzer on the case-file reader and on the
# message decoder (label slow: scripts/fuzz.sh builds build/fuzz with clang-14 first, a few
# minutes, then runs one process with seed 1: 30000 case files, about 10 min on two loaded
# cores; 200000 messages, about 2 min). No crash, hang (an input over 10 s), sanitizer report
# or leak may come out of it. The inputs it ever found are unit tests of this build:
# core_test_fuzz_case_file_regressions, coupling_test_fuzz_message_regressions.
set(FSI_FUZZ_RUNS_case_file 30000)
set(FSI_FUZZ_RUNS_messages 200000)
foreach(target case_file messages)
  add_test(NAME fuzz_budget_${target}
    COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh --target ${target}
      --runs ${FSI_FUZZ_RUNS_${target}} --seed 1)
  set_tests_properties(fuzz_budget_${target} PROPERTIES LABELS "slow;fuzz" TIMEOUT 3600
    RESOURCE_LOCK fuzz_build)
endforeach()
