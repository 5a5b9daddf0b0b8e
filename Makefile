# femdem: the two set-up commands are `make demo` and `make test`.
# Both install missing Debian packages (as root), configure and build first.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

# The unit and fem tests again in a build with AddressSanitizer and UndefinedBehaviorSanitizer (any
# report fails the test: halt_on_error, no recovery).
SANITIZE_BUILD ?= build-sanitize
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# Every test but the long physics / workflow / plot runs, the install test (a consumer build
# against sanitized libraries) and MPI (OpenMPI's own allocations trip the leak checker).
SANITIZE_TESTS := -LE "physics|workflow|plot" -E "install|mpi|getting-started"

# Every file reader fuzzed for FUZZ_SECONDS each, from its committed corpus (fuzz/corpus/);
# new inputs go to a scratch corpus, so the committed one is never modified by a run.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
# target:runs. A fixed seed and a fixed number of runs make the CI run reproducible (the same
# inputs every time, as checked here); FUZZ_SECONDS caps each target's time.
FUZZ_TARGETS := fuzz_rev_config:100000 fuzz_couple_scene:30000 fuzz_fem_scene:20000 \
                fuzz_gmsh_mesh:700 fuzz_rev_h5:2000 fuzz_exchange_h5:2000 \
                fuzz_checkpoint_h5:2000

.PHONY: all deps configure build test test-fast test-sanitize test-fuzz demo clean format

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: test-fast test-sanitize test-fuzz

test-fast: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1500

test-sanitize: deps
	@cmake -S . -B $(SANITIZE_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_C_FLAGS="$(SANITIZE_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_SHARED_LINKER_FLAGS="$(SANITIZE_FLAGS)" > /dev/null
	@cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 1500 $(SANITIZE_TESTS)

demo: build
	@bash scripts/demo.sh $(BUILD) results

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

test-fuzz: deps
	@CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DFEMDEM_FUZZ=ON > /dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_all
	@for tr in $(FUZZ_TARGETS); do t=$${tr%%:*}; runs=$${tr##*:}; \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$t $(FUZZ_BUILD)/findings/$$t; \
	  echo "fuzz: $$t, $$runs runs (at most $(FUZZ_SECONDS) s)"; \
	  ( cd $(FUZZ_BUILD)/findings/$$t && ../../bin/$$t -runs=$$runs -max_total_time=$(FUZZ_SECONDS) \
	      -seed=1 -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
	      ../../corpus/$$t $(CURDIR)/fuzz/corpus/$$t > ../$$t.log 2>&1 ) \
	    || { tail -40 $(FUZZ_BUILD)/findings/$$t.log; exit 1; }; \
	  grep -E "stat::number_of_executed_units|stat::new_units_added" $(FUZZ_BUILD)/findings/$$t.log; \
	done

clean:
	rm -rf $(BUILD) $(SANITIZE_BUILD) $(FUZZ_BUILD)
