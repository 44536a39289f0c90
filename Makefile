# timpanist — top-level build.
#
#   make deps    install the Debian packages the project needs (when missing)
#   make         build server/timpanistd and the Pd externals
#   make test    build and run every test suite (unit, Pd, integration)
#   make check-asan  the unit and integration tests against a build with
#                AddressSanitizer and UndefinedBehaviorSanitizer (clang, -O1 -g)
#                in build/asan/; fails on any sanitizer report, leaks included
#   make demo    render data/scores/demo.score into out/
#   make run     start the daemon and open patches/timpanist.pd with audio
#   make bench   benchmarks (physics, synthesis, OSC); never part of make test
#   make data    regenerate the synthetic gesture database in data/gestures/
#   make fuzz    the libFuzzer targets, each for FUZZ_SECONDS (tests/fuzz/)

SHELL := /bin/bash
CC ?= cc
CXX ?= c++
PREFIX ?= /usr/local
DESTDIR ?=

WARN := -Wall -Wextra
CFLAGS ?= -O2 -g
CXXFLAGS ?= -O2 -g
ALL_CFLAGS := -std=c11 $(WARN) -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE $(CFLAGS)
ALL_CXXFLAGS := -std=c++14 $(WARN) $(CXXFLAGS)
CPPFLAGS_ALL := -Iserver -Ipd-externals/synth $(shell pkg-config --cflags ode liblo sndfile 2>/dev/null) $(CPPFLAGS)
LIBS := -lode -llo -lsndfile -lpthread -lm

# Debian 12 packages (DESIGN.md) and what the tests and tools use besides.
DEB_PACKAGES := libode-dev liblo-dev liblo-tools puredata-core puredata-dev \
	libsndfile1-dev catch2 pd-lib-builder gnuplot-nox fluidsynth fluid-soundfont-gm \
	pkg-config xvfb xauth imagemagick clang libclang-rt-14-dev valgrind

# ---------------------------------------------------------------------------
# The engine (a library with no I/O in its loop), the synthesis library, and
# the shells around them.
SHELL_SRC := $(filter $(wildcard server/*.c),server/main.c server/render.c server/osc.c)
ENGINE_SRC := $(filter-out $(SHELL_SRC),$(wildcard server/*.c))
ENGINE_OBJ := $(ENGINE_SRC:.c=.o)
SHELL_OBJ := $(SHELL_SRC:.c=.o)
SYNTH_SRC := $(wildcard pd-externals/synth/*.c)
SYNTH_OBJ := $(SYNTH_SRC:.c=.o)
SYNTH_CFLAGS := -O3 -ffast-math -fno-finite-math-only

ENGINE_LIB := server/libtimpanist.a
SYNTH_LIB := pd-externals/synth/libtpsynth.a
DAEMON := server/timpanistd

UNIT_SRC := $(wildcard tests/unit/*.cpp)
UNIT_OBJ := $(UNIT_SRC:.cpp=.o)
UNIT_BIN := tests/unit/unit-tests

.PHONY: all deps test check-asan demo run bench data figures samples clean install externals screenshot

all: $(DAEMON) externals

deps:
	@missing=""; for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q 'ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  sudo=""; [ "$$(id -u)" -eq 0 ] || sudo=sudo; \
	  echo "installing:$$missing"; \
	  export DEBIAN_FRONTEND=noninteractive; \
	  $$sudo apt-get install -y -q $$missing || { $$sudo apt-get update -q && $$sudo apt-get install -y -q $$missing; }; \
	fi

server/%.o: server/%.c $(wildcard server/*.h) | deps
	$(CC) $(CPPFLAGS_ALL) $(ALL_CFLAGS) -c $< -o $@

# The installed data directory, the last place the daemon looks for its data.
server/main.o: ALL_CFLAGS += -DTP_DATADIR='"$(PREFIX)/share/timpanist"'

pd-externals/synth/%.o: pd-externals/synth/%.c $(wildcard pd-externals/synth/*.h) | deps
	$(CC) $(CPPFLAGS_ALL) $(ALL_CFLAGS) $(SYNTH_CFLAGS) -c $< -o $@

$(ENGINE_LIB): $(ENGINE_OBJ)
	rm -f $@ && ar rcs $@ $^

$(SYNTH_LIB): $(SYNTH_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(DAEMON): $(SHELL_OBJ) $(ENGINE_LIB) $(SYNTH_LIB)
	$(CC) $(ALL_CFLAGS) -o $@ $(SHELL_OBJ) $(ENGINE_LIB) $(SYNTH_LIB) $(LIBS)

externals: | deps
	@if [ -f pd-externals/Makefile ]; then $(MAKE) -C pd-externals; fi

tests/unit/%.o: tests/unit/%.cpp $(wildcard tests/unit/*.hpp) $(wildcard server/*.h) \
		$(wildcard pd-externals/synth/*.h) | deps
	$(CXX) $(CPPFLAGS_ALL) $(ALL_CXXFLAGS) -c $< -o $@

$(UNIT_BIN): $(UNIT_OBJ) $(ENGINE_LIB) $(SYNTH_LIB)
	$(CXX) $(ALL_CXXFLAGS) -o $@ $(UNIT_OBJ) $(ENGINE_LIB) $(SYNTH_LIB) $(LIBS)

# ---------------------------------------------------------------------------
test: all $(UNIT_BIN)
	@tests/run-all

# ---------------------------------------------------------------------------
# make check-asan: the daemon, both libraries and the unit tests compiled
# again with ASan and UBSan into build/asan/ (the normal objects untouched),
# then tests/run-all's unit and integration suites against those binaries.
# Every sanitizer report goes to build/asan/reports/ (log_path); any file
# there, or a sanitizer line in a suite's log, fails the run. build/asan/data
# links to data/, so the daemon finds it beside itself as server/timpanistd does.
ASAN_DIR := build/asan
# clang (with libclang-rt-14-dev's runtimes) when it is there, else gcc; the
# C and C++ compilers are of one family, so that one sanitizer runtime links.
ASAN_CLANG := $(if $(shell command -v clang++),clang)
ASAN_CC ?= $(if $(ASAN_CLANG),clang,gcc)
ASAN_CXX ?= $(if $(ASAN_CLANG),clang++,g++)
ASAN_FLAGS := -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer \
	-fno-sanitize-recover=undefined
ASAN_CFLAGS := -std=c11 $(WARN) -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE $(ASAN_FLAGS)
# g++ 12 with -fsanitize=address warns falsely inside libstdc++'s <regex>,
# which Catch2 includes (GCC bug 105616).
ASAN_CXXFLAGS := -std=c++14 $(WARN) $(ASAN_FLAGS) $(if $(ASAN_CLANG),,-Wno-maybe-uninitialized)
ASAN_ENGINE_OBJ := $(addprefix $(ASAN_DIR)/,$(ENGINE_OBJ))
ASAN_SHELL_OBJ := $(addprefix $(ASAN_DIR)/,$(SHELL_OBJ))
ASAN_SYNTH_OBJ := $(addprefix $(ASAN_DIR)/,$(SYNTH_OBJ))
ASAN_UNIT_OBJ := $(addprefix $(ASAN_DIR)/,$(UNIT_OBJ))
ASAN_DAEMON := $(ASAN_DIR)/server/timpanistd
ASAN_UNIT_BIN := $(ASAN_DIR)/unit-tests
ASAN_REPORTS := $(ASAN_DIR)/reports

$(ASAN_DIR)/server/%.o: server/%.c $(wildcard server/*.h) | deps
	@mkdir -p $(dir $@)
	$(ASAN_CC) $(CPPFLAGS_ALL) $(ASAN_CFLAGS) -c $< -o $@

$(ASAN_DIR)/server/main.o: ASAN_CFLAGS += -DTP_DATADIR='"$(PREFIX)/share/timpanist"'

$(ASAN_DIR)/pd-externals/synth/%.o: pd-externals/synth/%.c $(wildcard pd-externals/synth/*.h) | deps
	@mkdir -p $(dir $@)
	$(ASAN_CC) $(CPPFLAGS_ALL) $(ASAN_CFLAGS) -ffast-math -fno-finite-math-only -c $< -o $@

$(ASAN_DIR)/tests/unit/%.o: tests/unit/%.cpp $(wildcard tests/unit/*.hpp) $(wildcard server/*.h) \
		$(wildcard pd-externals/synth/*.h) | deps
	@mkdir -p $(dir $@)
	$(ASAN_CXX) $(CPPFLAGS_ALL) $(ASAN_CXXFLAGS) -c $< -o $@

$(ASAN_DIR)/libtimpanist.a: $(ASAN_ENGINE_OBJ)
	rm -f $@ && ar rcs $@ $^

$(ASAN_DIR)/libtpsynth.a: $(ASAN_SYNTH_OBJ)
	rm -f $@ && ar rcs $@ $^

$(ASAN_DAEMON): $(ASAN_SHELL_OBJ) $(ASAN_DIR)/libtimpanist.a $(ASAN_DIR)/libtpsynth.a
	$(ASAN_CC) $(ASAN_FLAGS) -o $@ $^ $(LIBS)

$(ASAN_UNIT_BIN): $(ASAN_UNIT_OBJ) $(ASAN_DIR)/libtimpanist.a $(ASAN_DIR)/libtpsynth.a
	$(ASAN_CXX) $(ASAN_FLAGS) -o $@ $^ $(LIBS)

check-asan: all $(ASAN_DAEMON) $(ASAN_UNIT_BIN)
	@rm -rf $(ASAN_REPORTS) && mkdir -p $(ASAN_REPORTS) && ln -sfn ../../data $(ASAN_DIR)/data
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1:log_path=$(CURDIR)/$(ASAN_REPORTS)/asan \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$(CURDIR)/$(ASAN_REPORTS)/ubsan \
	  UNIT_TESTS=$(ASAN_UNIT_BIN) TIMPANISTD=$(ASAN_DAEMON) TEST_SUITES="unit integration" \
	  SANITIZER_REPORTS=$(ASAN_REPORTS) TP_SANITIZER=address,undefined tests/run-all

data: $(DAEMON)
	@$(MAKE) -C data/tools

# Each benchmark is a script in tests/bench/ that prints its figures.
bench: all $(UNIT_BIN)
	@tests/bench/run

# Fuzzing (tests/fuzz/): libFuzzer targets for the OSC dispatch, the score
# parser and the BVH reader, built with clang and the address and
# undefined-behaviour sanitizers into build/fuzz/, apart from the normal
# build. `make fuzz` runs each for FUZZ_SECONDS or FUZZ_RUNS executions,
# whichever ends first (60 s when neither is given), keeps what it finds in
# tests/fuzz/crashes/ and fails if a target crashed. The replay binaries are
# the same harnesses with a main of their own and no libFuzzer, built with
# $(CC) (replay-TARGET) and with the fuzzers' sanitized objects
# (replay-san-TARGET): tests/integration/fuzz-replay.sh runs every seed and
# regression input through both in make test.
FUZZ_TARGETS := osc score bvh
FUZZ_DIR := build/fuzz
FUZZ_CC ?= clang-14
FUZZ_SECONDS ?=
FUZZ_RUNS ?=
FUZZ_SANITIZE := -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_CFLAGS := -std=c11 $(WARN) -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -g -O1 \
	$(FUZZ_SANITIZE)
FUZZ_DEFINES := -DTP_FUZZ_DATA_DIR='"$(CURDIR)/data"' -DTP_FUZZ_WORK_DIR='"$(CURDIR)/$(FUZZ_DIR)/work"'
FUZZ_ENGINE_OBJ := $(patsubst server/%.c,$(FUZZ_DIR)/obj/%.o,$(ENGINE_SRC))
FUZZ_SUPPORT := tests/fuzz/fuzz_support.c tests/fuzz/fuzz_support.h
FUZZ_BINS := $(FUZZ_TARGETS:%=$(FUZZ_DIR)/fuzz-%)
FUZZ_REPLAYS := $(FUZZ_TARGETS:%=$(FUZZ_DIR)/replay-%) $(FUZZ_TARGETS:%=$(FUZZ_DIR)/replay-san-%)

.PHONY: fuzz fuzz-build fuzz-replay fuzz-seeds
.SECONDARY: $(FUZZ_ENGINE_OBJ)

fuzz: fuzz-build
	@FUZZ_SECONDS='$(FUZZ_SECONDS)' FUZZ_RUNS='$(FUZZ_RUNS)' tests/fuzz/run-fuzz.sh $(FUZZ_TARGETS)

fuzz-build: $(FUZZ_BINS)

fuzz-replay: $(FUZZ_REPLAYS)

$(FUZZ_DIR)/obj/%.o: server/%.c $(wildcard server/*.h) | deps
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CPPFLAGS_ALL) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

$(FUZZ_DIR)/fuzz-%: tests/fuzz/fuzz_%.c $(FUZZ_SUPPORT) $(FUZZ_ENGINE_OBJ)
	$(FUZZ_CC) $(CPPFLAGS_ALL) $(FUZZ_CFLAGS) $(FUZZ_DEFINES) -fsanitize=fuzzer -o $@ \
	  $< tests/fuzz/fuzz_support.c $(FUZZ_ENGINE_OBJ) $(LIBS)

$(FUZZ_DIR)/replay-%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(FUZZ_SUPPORT) $(ENGINE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_ALL) $(ALL_CFLAGS) $(FUZZ_DEFINES) -o $@ \
	  $< tests/fuzz/replay.c tests/fuzz/fuzz_support.c $(ENGINE_LIB) $(LIBS)

# The replay main with the fuzzers' sanitized objects, for the inputs that
# only a sanitizer tells apart (undefined behaviour, a leak, an overrun).
$(FUZZ_DIR)/replay-san-%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(FUZZ_SUPPORT) $(FUZZ_ENGINE_OBJ)
	$(FUZZ_CC) $(CPPFLAGS_ALL) $(FUZZ_CFLAGS) $(FUZZ_DEFINES) -o $@ \
	  $< tests/fuzz/replay.c tests/fuzz/fuzz_support.c $(FUZZ_ENGINE_OBJ) $(LIBS)

# Writes the OSC seeds (tests/fuzz/corpus/osc/) from the messages the
# daemon's integration tests send.
fuzz-seeds: $(FUZZ_DIR)/osc-seeds
	$(FUZZ_DIR)/osc-seeds tests/fuzz/corpus/osc

$(FUZZ_DIR)/osc-seeds: tests/fuzz/osc_seeds.c | deps
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS_ALL) $(ALL_CFLAGS) -o $@ $< -llo

samples: | deps
	@$(MAKE) -C data/samples

# The demo piece and the paper's figures, rendered with the physics and
# plotted with gnuplot into out/.
demo: $(DAEMON)
	@data/tools/figures/render-figures.sh demo $(DAEMON) data out

figures: $(DAEMON)
	@data/tools/figures/render-figures.sh figures $(DAEMON) data out

# The main Pd patch under Xvfb, captured with ImageMagick into out/timpanist.png.
screenshot: all
	@patches/screenshot.sh out/timpanist.png

# The live setup: the daemon in the background, the main patch in Pd with
# audio; the daemon stops when Pd quits.
run: all
	@if [ ! -f patches/timpanist.pd ]; then \
	  echo "make run: patches/timpanist.pd does not exist yet" >&2; exit 1; fi
	@$(DAEMON) serve --data data & daemon=$$!; \
	  trap 'kill -TERM $$daemon 2>/dev/null; wait $$daemon' EXIT INT TERM; \
	  pd -nrt -path pd-externals -open patches/timpanist.pd

# make install [PREFIX=/usr/local] [DESTDIR=]: the daemon, its man page and
# systemd unit, the Pd externals with their help and meta patches, and
# PREFIX/share/timpanist: the data directory's contents (the daemon's default
# data directory, TP_DATADIR of main.c) with patches/ beside them.
PD_EXTERNALS_DIR ?= $(PREFIX)/lib/pd-externals/timpanist
SHARE_DIR := $(PREFIX)/share/timpanist
install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/man/man1 \
	  $(DESTDIR)$(PREFIX)/lib/systemd/system $(DESTDIR)$(SHARE_DIR) $(DESTDIR)$(PD_EXTERNALS_DIR)
	install -m 755 $(DAEMON) $(DESTDIR)$(PREFIX)/bin/timpanistd
	install -m 644 server/timpanistd.1 $(DESTDIR)$(PREFIX)/share/man/man1/timpanistd.1
	sed 's|@PREFIX@|$(PREFIX)|g' server/timpanistd.service \
	  >$(DESTDIR)$(PREFIX)/lib/systemd/system/timpanistd.service
	for f in pd-externals/*.pd_linux pd-externals/*-help.pd pd-externals/*-meta.pd; do \
	  if [ -f "$$f" ]; then install -m 644 "$$f" $(DESTDIR)$(PD_EXTERNALS_DIR)/; fi; done
	if [ -d patches ]; then cp -R patches $(DESTDIR)$(SHARE_DIR)/; fi
	cp -R data/. $(DESTDIR)$(SHARE_DIR)/
	find $(DESTDIR)$(SHARE_DIR) -name '*.o' -delete

clean:
	rm -f server/*.o server/*.a $(DAEMON) pd-externals/synth/*.o pd-externals/synth/*.a
	rm -f tests/unit/*.o $(UNIT_BIN)
	rm -rf out tests/out build
	@if [ -f pd-externals/Makefile ]; then $(MAKE) -C pd-externals clean; fi
	@if [ -f data/tools/Makefile ]; then $(MAKE) -C data/tools clean; fi
