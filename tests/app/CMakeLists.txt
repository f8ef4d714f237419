# The afeis program as a user runs it: exit codes, messages, output.
afeis_add_test(cli_test SOURCES cli_test.cpp LINKS opencv_imgcodecs opencv_imgproc)
target_compile_definitions(cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(cli_test afeis)
# It trains small models: about 75 s under the sanitizers alone, longer beside another test (.ci/run -j2).
afeis_add_test(train_cli_test SOURCES train_cli_test.cpp LINKS opencv_imgcodecs LABELS unit training TIMEOUT 360)
target_compile_definitions(train_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(train_cli_test afeis)
afeis_add_test(file_args_test SOURCES file_args_test.cpp LINKS opencv_imgcodecs)
target_compile_definitions(file_args_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(file_args_test afeis)
afeis_add_test(collect_cli_test SOURCES collect_cli_test.cpp LINKS opencv_imgcodecs opencv_core)
target_compile_definitions(collect_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>"
                           AFEIS_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/test-output")
add_dependencies(collect_cli_test afeis)
# TIMEOUT: the weak model's train, evals and checks render synthetic frames, ~2-3 min under the sanitizers.
afeis_add_test(model_check_cli_test SOURCES model_check_cli_test.cpp LINKS opencv_imgcodecs LABELS unit training TIMEOUT 300)
# GCC 12 at -O1 (the sanitizer build) warns inside <regex>'s own code that a
# std::function "may be used uninitialized": a known false positive (GCC PR 105562).
set_source_files_properties(model_check_cli_test.cpp trials_cli_test.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-maybe-uninitialized)
target_compile_definitions(model_check_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(model_check_cli_test afeis)
# Fine-tuning the shipped model (afeis train --init): about 30 s in Release.
afeis_add_test(finetune_cli_test SOURCES finetune_cli_test.cpp LINKS afeis_cnn opencv_imgcodecs opencv_imgproc LABELS unit training TIMEOUT 360)
target_compile_definitions(finetune_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(finetune_cli_test afeis)
# afeis record, replay, record info, dryrun --mcap: flags and files, no domain joined.
afeis_add_test(record_cli_test SOURCES record_cli_test.cpp LINKS afeis_record)
target_compile_definitions(record_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(record_cli_test afeis)
# The field trials' pieces (variants, classifier, the diver's plan) and the command on a small slice.
afeis_add_test(trials_test SOURCES trials_test.cpp LINKS afeis_trials)
afeis_add_test(trials_cli_test SOURCES trials_cli_test.cpp LINKS opencv_imgcodecs TIMEOUT 300)
target_compile_definitions(trials_cli_test PRIVATE AFEIS_BINARY="$<TARGET_FILE:afeis>")
add_dependencies(trials_cli_test afeis)
