# The flags cargo-fuzz sets for libFuzzer with AddressSanitizer (sourced by tests/fuzz/run.sh
# and tests/fuzz/asan_matrix.sh): coverage instrumentation for libFuzzer's feedback, ASan.
# With --target given, RUSTFLAGS reach only the target's crates, not build scripts or macros.
FUZZ_TARGET_TRIPLE="$(rustc +nightly -vV | sed -n 's/^host: //p')"
FUZZ_SANCOV="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
FUZZ_ASAN="-Zsanitizer=address -Cforce-frame-pointers"
export FUZZ_TARGET_TRIPLE FUZZ_SANCOV FUZZ_ASAN
