# Instrumented checks (docs/fuzzing.md), each in its own build folder beside build/:
#   make fuzz [FUZZ_S=60] [FUZZERS="pcd las"] [FUZZ_SEED=1]   libFuzzer + ASan + UBSan (clang) on
#       every parser of outside data, FUZZ_S seconds each (tests/fuzz/run_fuzzers.sh); exits 1 on
#       a finding. FUZZ_SEED 0 lets libFuzzer pick a seed per run; CI fixes it, so that its run
#       repeats the start of a longer local run with the same seed instead of a new random walk.
#   make sanitize   ASan + UBSan build running the unit, stage and fuzz-corpus tests (not e2e).
FUZZ_BUILD ?= build-fuzz
FUZZ_S ?= 60
FUZZ_SEED ?= 0
FUZZERS ?=
FUZZ_PACKAGES := clang libfuzzer-14-dev
SANITIZE_BUILD ?= build-sanitize
# ASan's leak checker is on; UBSan reports abort (-fno-sanitize-recover) with a stack.
SANITIZE_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$(abspath tests/lsan.supp)

.PHONY: fuzz fuzz-build sanitize
fuzz-build:
	$(call apt_install,$(BUILD_PACKAGES) $(FUZZ_PACKAGES))
	@# Not -Werror: the warning flags are tuned for g++, clang takes some of them differently.
	@# -O1 with assertions on (no NDEBUG): Eigen's index checks and our asserts fire too.
	[ -f $(FUZZ_BUILD)/CMakeCache.txt ] || CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) \
	  -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 -DCMAKE_C_FLAGS_RELEASE=-O1 \
	  -DHYBRIDMAP_FUZZ=ON
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target hm_fuzzers

fuzz: fuzz-build
	FUZZ_SEED=$(FUZZ_SEED) tests/fuzz/run_fuzzers.sh $(FUZZ_BUILD) $(FUZZ_S) $(FUZZERS)

# Not -Werror (the last -D wins over CI's): g++ 12 with -fsanitize at -O3 warns
# maybe-uninitialized inside libstdc++'s <regex> (false positives of the instrumented code);
# the warnings are checked by make test's ordinary build.
sanitize: deps
	[ -f $(SANITIZE_BUILD)/CMakeCache.txt ] || cmake -S . -B $(SANITIZE_BUILD) \
	  -DCMAKE_BUILD_TYPE=Release -DHYBRIDMAP_SANITIZE=ON $(CMAKE_FLAGS) -DHYBRIDMAP_WERROR=OFF
	cmake --build $(SANITIZE_BUILD) -j$(JOBS)
	@status=0; for d in unit stage fuzz; do \
	  (cd $(SANITIZE_BUILD)/tests/$$d && $(SANITIZE_ENV) ctest --output-on-failure -j$(JOBS) \
	    --timeout 1800) || status=1; \
	done; echo "== sanitize: $$([ $$status -eq 0 ] && echo all passed || echo FAILED)"; \
	exit $$status
