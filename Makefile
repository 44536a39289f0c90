# timpanist — top-level build. Every intermediate file goes under build/;
# the products stay where the contract puts them: server/timpanistd, and the
# Pd externals (*.pd_linux) next to their help patches in pd-externals/.
#
#   make deps         install the Debian packages the project needs (when missing)
#   make              build server/timpanistd and the Pd externals
#   make test         build and run every test suite (unit, Pd, integration)
#   make test T=NAME  one suite: unit, pd, integration, or one script's name
#                     (e.g. T=render for tests/integration/render.sh)
#   make test-unit    the unit tests alone; UNIT_ARGS='"test name"' picks tests
#   make check-asan   the unit and integration tests against a build with
#                     AddressSanitizer and UndefinedBehaviorSanitizer (clang,
#                     -O1 -g) in build/asan/; fails on any sanitizer report
#   make demo         render data/scores/demo.score into out/
#   make figures      the paper's figures from data/scores/ into out/
#   make run          start the daemon and open patches/timpanist.pd with audio
#   make bench        benchmarks (physics, synthesis, OSC); never part of make test
#   make data         regenerate the synthetic gesture database in data/gestures/
#   make samples      render the default sample set of [sampler~] (data/samples/)
#   make fuzz         the libFuzzer targets, each for FUZZ_SECONDS (tests/fuzz/)
#   make format       lay out every C and C++ file by .clang-format
#   make screenshot   the main patch and its 3-D view under Xvfb into
#                     out/timpanist.png and out/tp-gem-view.png
#   make install      PREFIX=/usr/local DESTDIR=: daemon, man page, unit, externals, data

SHELL := /bin/bash
CC ?= cc
CXX ?= c++
PREFIX ?= /usr/local
DESTDIR ?=
BUILD := build

# ---------------------------------------------------------------------------
# The compiler flags, once. CFLAGS and CXXFLAGS (optimisation, debugging)
# may be given on the command line; the rest is the project's.
CFLAGS ?= -O2 -g
CXXFLAGS ?= -O2 -g
WARN := -Wall -Wextra
C_DIALECT := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE
CXX_DIALECT := -std=c++14
DEPFLAGS := -MMD -MP
# The synthesis library's numerics: -ffast-math lets the compiler vectorise
# the modal sum, -fno-finite-math-only keeps isnan()/isfinite() working for
# the input checks.
SYNTH_NUMERICS := -O3 -ffast-math -fno-finite-math-only
PKG_CFLAGS := $(shell pkg-config --cflags ode liblo sndfile 2>/dev/null)
ENGINE_LIBS := -lode -lpthread -lm
DAEMON_LIBS := -llo
SYNTH_LIBS := -lsndfile -lm
# Standard MIDI Files are read by libsmf (server/doc/score-format.md, "MIDI
# files"), in the shell only: its GLib include path is given to midi_read.c.
SMF_CFLAGS := $(shell pkg-config --cflags smf 2>/dev/null)
SHELL_LIBS := $(or $(shell pkg-config --libs smf 2>/dev/null),-lsmf -lglib-2.0)
TP_DATADIR_FLAG := -DTP_DATADIR='"$(PREFIX)/share/timpanist"'

# ---------------------------------------------------------------------------
# The rooms (server/doc/architecture.md) and what each may include: the
# engine sees only itself and the shared error type; the daemon the engine;
# the synthesis library (pd-externals/synth) only itself and the error type;
# the shells, the tools and the tests everything.
COMMON_INC := -Iserver/common
ENGINE_INC := $(COMMON_INC) -Iserver/engine
DAEMON_INC := $(ENGINE_INC) -Iserver/daemon
SYNTH_INC := $(COMMON_INC) -Ipd-externals/synth
ALL_INC := $(DAEMON_INC) -Ipd-externals/synth -Iserver/shell

# includes_of SOURCE: the include path of the room SOURCE is in.
includes_of = $(strip \
  $(if $(filter server/common/%,$1),$(COMMON_INC), \
  $(if $(filter server/engine/%,$1),$(ENGINE_INC), \
  $(if $(filter server/daemon/%,$1),$(DAEMON_INC), \
  $(if $(filter pd-externals/synth/%,$1),$(SYNTH_INC), \
  $(ALL_INC))))) $(PKG_CFLAGS))
# numerics_of SOURCE: the synthesis library's flags for its sources.
numerics_of = $(if $(filter pd-externals/synth/%,$1),$(SYNTH_NUMERICS))

COMMON_SRC := $(wildcard server/common/*.c)
ENGINE_SRC := $(wildcard server/engine/*.c)
DAEMON_SRC := $(wildcard server/daemon/*.c)
SHELL_SRC := $(wildcard server/shell/*.c)
SYNTH_SRC := $(wildcard pd-externals/synth/*.c)
UNIT_SRC := $(wildcard tests/unit/*.cpp)

# objects_in DIR, SOURCES: their objects under DIR, by source path.
objects_in = $(patsubst %.cpp,$1/%.o,$(patsubst %.c,$1/%.o,$2))

OBJ := $(BUILD)/obj
ENGINE_LIB := $(BUILD)/lib/libtimpanist.a
DAEMON_LIB := $(BUILD)/lib/libtpdaemon.a
SYNTH_LIB := $(BUILD)/lib/libtpsynth.a
SYNTH_PIC_LIB := $(BUILD)/lib/libtpsynth-pic.a
DAEMON := server/timpanistd
UNIT_BIN := $(BUILD)/unit-tests

ENGINE_OBJ := $(call objects_in,$(OBJ),$(COMMON_SRC) $(ENGINE_SRC))
DAEMON_OBJ := $(call objects_in,$(OBJ),$(DAEMON_SRC))
SHELL_OBJ := $(call objects_in,$(OBJ),$(SHELL_SRC))
SYNTH_OBJ := $(call objects_in,$(OBJ),$(COMMON_SRC) $(SYNTH_SRC))
SYNTH_PIC_OBJ := $(call objects_in,$(BUILD)/pic,$(COMMON_SRC) $(SYNTH_SRC))
UNIT_OBJ := $(call objects_in,$(OBJ),$(UNIT_SRC))

.PHONY: all deps test test-unit check-asan demo run bench data figures samples clean \
	install externals screenshot format format-check test-programs
.DELETE_ON_ERROR:

all: $(DAEMON) externals

# ---------------------------------------------------------------------------
# Debian 12 packages: the contract's, and what the tests and tools use besides.
DEB_PACKAGES := libode-dev liblo-dev liblo-tools puredata-core puredata-dev \
	libsndfile1-dev catch2 pd-lib-builder gnuplot-nox fluidsynth fluid-soundfont-gm \
	libsmf-dev pkg-config xvfb xauth imagemagick clang libclang-rt-14-dev valgrind clang-format-14 gem \
	python3-venv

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

# A fresh machine's first build installs the packages once; later builds do
# not ask dpkg again (the stamp), and `make deps` always checks.
DEPS_STAMP := $(BUILD)/.deps
$(DEPS_STAMP):
	@$(MAKE) --no-print-directory deps
	@mkdir -p $(@D) && touch $@

# ---------------------------------------------------------------------------
# Objects. Every object waits for the packages (order-only), and carries
# its header dependencies in a .d file beside it.
$(OBJ)/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(call includes_of,$<) $(CPPFLAGS) $(C_DIALECT) $(WARN) $(CFLAGS) \
	  $(call numerics_of,$<) $(DEPFLAGS) -c $< -o $@

$(OBJ)/%.o: %.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(ALL_INC) $(PKG_CFLAGS) $(CPPFLAGS) $(CXX_DIALECT) $(WARN) $(CXXFLAGS) \
	  $(DEPFLAGS) -c $< -o $@

# The synthesis library again as position-independent code, for the externals.
$(BUILD)/pic/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CC) $(SYNTH_INC) $(PKG_CFLAGS) $(CPPFLAGS) $(C_DIALECT) $(WARN) $(CFLAGS) \
	  $(SYNTH_NUMERICS) -fPIC $(DEPFLAGS) -c $< -o $@

$(OBJ)/server/shell/main.o: CPPFLAGS += $(TP_DATADIR_FLAG)
$(OBJ)/server/shell/midi_read.o: CPPFLAGS += $(SMF_CFLAGS)
$(OBJ)/server/shell/usage.o: CPPFLAGS += $(TP_DATADIR_FLAG)

archive = @mkdir -p $(@D) && rm -f $@ && ar rcs $@ $^ && echo "ar $@"

$(ENGINE_LIB): $(ENGINE_OBJ)
	$(archive)
$(DAEMON_LIB): $(DAEMON_OBJ)
	$(archive)
$(SYNTH_LIB): $(SYNTH_OBJ)
	$(archive)
$(SYNTH_PIC_LIB): $(SYNTH_PIC_OBJ)
	$(archive)

$(DAEMON): $(SHELL_OBJ) $(DAEMON_LIB) $(ENGINE_LIB) $(SYNTH_LIB)
	$(CC) $(CFLAGS) -o $@ $(SHELL_OBJ) $(DAEMON_LIB) $(ENGINE_LIB) $(SYNTH_LIB) \
	  $(SHELL_LIBS) $(DAEMON_LIBS) $(ENGINE_LIBS) $(SYNTH_LIBS)

# The unit tests count the libraries' heap calls (tests/unit/allocation_count.cpp).
WRAP_HEAP := -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc

$(UNIT_BIN): $(UNIT_OBJ) $(DAEMON_LIB) $(ENGINE_LIB) $(SYNTH_LIB)
	$(CXX) $(CXXFLAGS) $(WRAP_HEAP) -o $@ $(UNIT_OBJ) $(DAEMON_LIB) $(ENGINE_LIB) $(SYNTH_LIB) \
	  $(DAEMON_LIBS) $(ENGINE_LIBS) $(SYNTH_LIBS)

# The Pd externals, with Debian's pd-lib-builder run in build/pd/ (its
# objects there), then copied next to their help patches. The three are
# rebuilt whole when any of their sources or headers changed (this rule's
# prerequisites: pd-lib-builder's own tracking would look for the sources in
# build/pd/).
PD_EXTERNALS := membrane~ strike~ sampler~
PD_BUILT := $(PD_EXTERNALS:%=$(BUILD)/pd/%.pd_linux)
externals: $(PD_EXTERNALS:%=pd-externals/%.pd_linux)

$(BUILD)/pd/.built: $(SYNTH_PIC_LIB) $(wildcard pd-externals/*.c pd-externals/*.h \
		pd-externals/synth/*.h server/common/*.h) pd-externals/Makefile
	@mkdir -p $(@D) && rm -f $(@D)/*.o
	$(MAKE) --no-print-directory -C $(@D) -f $(CURDIR)/pd-externals/Makefile \
	  SRC_DIR=$(CURDIR)/pd-externals SYNTH_LIB=$(CURDIR)/$(SYNTH_PIC_LIB) \
	  TP_C_DIALECT='$(C_DIALECT)' TP_INCLUDES='$(addprefix -I$(CURDIR)/,pd-externals/synth server/common)'
	@touch $@

pd-externals/%.pd_linux: $(BUILD)/pd/.built
	cp $(BUILD)/pd/$*.pd_linux $@

# ---------------------------------------------------------------------------
# Programs of one source file each, for the tests, benchmarks and data tools.
BIN := $(BUILD)/bin
TEST_PROGRAMS := $(BIN)/tp-osc-client $(BIN)/tp-osc-flood $(BIN)/bench-osc \
	$(BIN)/bench_physics $(BIN)/bench_membrane $(BIN)/bench_flood $(BIN)/stroke_levels \
	$(BIN)/audio_peaks $(BIN)/audio_partial $(BIN)/gen-gestures $(BIN)/make_stroke_midi $(BIN)/finish_stroke \
	$(BIN)/osc-seeds
test-programs: $(TEST_PROGRAMS)

$(BIN)/tp-osc-client $(BIN)/tp-osc-flood: $(BIN)/%: $(OBJ)/tests/integration/client/%.o
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $< $(DAEMON_LIBS) -lm
$(BIN)/bench-osc: $(OBJ)/tests/bench/osc/bench-osc.o
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $< $(DAEMON_LIBS) -lm
$(BIN)/osc-seeds: $(OBJ)/tests/fuzz/osc_seeds.o
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $< $(DAEMON_LIBS)
$(BIN)/bench_physics: $(OBJ)/tests/bench/physics/bench_physics.o $(ENGINE_LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $^ $(ENGINE_LIBS)
$(BIN)/gen-gestures: $(OBJ)/data/tools/gen-gestures.o $(ENGINE_LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $^ $(ENGINE_LIBS)
$(BIN)/bench_membrane $(BIN)/bench_flood $(BIN)/stroke_levels $(BIN)/audio_peaks \
		$(BIN)/audio_partial: $(BIN)/%: \
		$(OBJ)/tests/bench/synth/%.o $(SYNTH_LIB)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $^ $(SYNTH_LIBS)
$(BIN)/make_stroke_midi $(BIN)/finish_stroke: $(BIN)/%: $(OBJ)/data/samples/%.o
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -o $@ $^ $(SYNTH_LIBS)

# ---------------------------------------------------------------------------
# make test [T=SUITE]: every suite, or one (see tests/run-all).
test: all $(UNIT_BIN) test-programs
	@TEST_SUITES='$(T)' tests/run-all

test-unit: $(UNIT_BIN)
	@$(UNIT_BIN) --order decl $(UNIT_ARGS)

# ---------------------------------------------------------------------------
# make check-asan: the daemon, the libraries and the unit tests compiled
# again with ASan and UBSan into build/asan/ (the normal objects untouched),
# then tests/run-all's unit and integration suites against those binaries.
# Every sanitizer report goes to build/asan/reports/ (log_path); any file
# there, or a sanitizer line in a suite's log, fails the run. build/asan/data
# links to data/, so the daemon finds it beside itself as server/timpanistd does.
ASAN_DIR := $(BUILD)/asan
# clang (with libclang-rt-14-dev's runtimes) when it is there, else gcc; the
# C and C++ compilers are of one family, so that one sanitizer runtime links.
ASAN_CLANG := $(if $(shell command -v clang++),clang)
ASAN_CC ?= $(if $(ASAN_CLANG),clang,gcc)
ASAN_CXX ?= $(if $(ASAN_CLANG),clang++,g++)
SANITIZE := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
ASAN_FLAGS := -O1 -g $(SANITIZE)
# g++ 12 with -fsanitize=address warns falsely inside libstdc++'s <regex>,
# which Catch2 includes (GCC bug 105616).
ASAN_CXX_EXTRA := $(if $(ASAN_CLANG),,-Wno-maybe-uninitialized)
ASAN_OBJ := $(ASAN_DIR)/obj
ASAN_DAEMON := $(ASAN_DIR)/server/timpanistd
ASAN_UNIT_BIN := $(ASAN_DIR)/unit-tests
ASAN_REPORTS := $(ASAN_DIR)/reports
ASAN_LIBS_OBJ := $(call objects_in,$(ASAN_OBJ),$(COMMON_SRC) $(ENGINE_SRC) $(DAEMON_SRC) $(SYNTH_SRC))

$(ASAN_OBJ)/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(ASAN_CC) $(call includes_of,$<) $(CPPFLAGS) $(C_DIALECT) $(WARN) $(ASAN_FLAGS) \
	  $(filter-out -O3,$(call numerics_of,$<)) $(DEPFLAGS) -c $< -o $@

$(ASAN_OBJ)/%.o: %.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(ASAN_CXX) $(ALL_INC) $(PKG_CFLAGS) $(CPPFLAGS) $(CXX_DIALECT) $(WARN) $(ASAN_FLAGS) \
	  $(ASAN_CXX_EXTRA) $(DEPFLAGS) -c $< -o $@

$(ASAN_OBJ)/server/shell/main.o $(ASAN_OBJ)/server/shell/usage.o: CPPFLAGS += $(TP_DATADIR_FLAG)
$(ASAN_OBJ)/server/shell/midi_read.o: CPPFLAGS += $(SMF_CFLAGS)

$(ASAN_DAEMON): $(call objects_in,$(ASAN_OBJ),$(SHELL_SRC)) $(ASAN_LIBS_OBJ)
	@mkdir -p $(@D)
	$(ASAN_CC) $(ASAN_FLAGS) -o $@ $^ $(SHELL_LIBS) $(DAEMON_LIBS) $(ENGINE_LIBS) $(SYNTH_LIBS)

$(ASAN_UNIT_BIN): $(call objects_in,$(ASAN_OBJ),$(UNIT_SRC)) $(ASAN_LIBS_OBJ)
	$(ASAN_CXX) $(ASAN_FLAGS) $(WRAP_HEAP) -o $@ $^ $(DAEMON_LIBS) $(ENGINE_LIBS) $(SYNTH_LIBS)

check-asan: all test-programs $(ASAN_DAEMON) $(ASAN_UNIT_BIN)
	@rm -rf $(ASAN_REPORTS) && mkdir -p $(ASAN_REPORTS) && ln -sfn ../../data $(ASAN_DIR)/data
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1:log_path=$(CURDIR)/$(ASAN_REPORTS)/asan \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:log_path=$(CURDIR)/$(ASAN_REPORTS)/ubsan \
	  UNIT_TESTS=$(ASAN_UNIT_BIN) TIMPANISTD=$(ASAN_DAEMON) TEST_SUITES="unit integration" \
	  SANITIZER_REPORTS=$(ASAN_REPORTS) TP_SANITIZER=address,undefined tests/run-all

# ---------------------------------------------------------------------------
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
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_CC ?= clang-14
FUZZ_SECONDS ?=
FUZZ_RUNS ?=
FUZZ_FLAGS := -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_DEFINES := -DTP_FUZZ_DATA_DIR='"$(CURDIR)/data"' -DTP_FUZZ_WORK_DIR='"$(CURDIR)/$(FUZZ_DIR)/work"'
FUZZ_LIB_SRC := $(COMMON_SRC) $(ENGINE_SRC) $(DAEMON_SRC)
FUZZ_LIB_OBJ := $(call objects_in,$(FUZZ_DIR)/obj,$(FUZZ_LIB_SRC))
FUZZ_SUPPORT := tests/fuzz/fuzz_support.c
FUZZ_BINS := $(FUZZ_TARGETS:%=$(FUZZ_DIR)/fuzz-%)
FUZZ_REPLAYS := $(FUZZ_TARGETS:%=$(FUZZ_DIR)/replay-%) $(FUZZ_TARGETS:%=$(FUZZ_DIR)/replay-san-%)
FUZZ_HARNESS = tests/fuzz/fuzz_$*.c $(FUZZ_SUPPORT)

.PHONY: fuzz fuzz-build fuzz-replay fuzz-seeds
.SECONDARY: $(FUZZ_LIB_OBJ)

fuzz: fuzz-build
	@FUZZ_SECONDS='$(FUZZ_SECONDS)' FUZZ_RUNS='$(FUZZ_RUNS)' tests/fuzz/run-fuzz.sh $(FUZZ_TARGETS)

fuzz-build: $(FUZZ_BINS)

fuzz-replay: $(FUZZ_REPLAYS)

$(FUZZ_DIR)/obj/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(call includes_of,$<) $(C_DIALECT) $(WARN) $(FUZZ_FLAGS) \
	  -fsanitize=fuzzer-no-link $(DEPFLAGS) -c $< -o $@

$(FUZZ_DIR)/fuzz-%: tests/fuzz/fuzz_%.c $(FUZZ_SUPPORT) $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(ALL_INC) $(PKG_CFLAGS) $(C_DIALECT) $(WARN) $(FUZZ_FLAGS) $(FUZZ_DEFINES) \
	  -fsanitize=fuzzer -o $@ $(FUZZ_HARNESS) $(FUZZ_LIB_OBJ) $(DAEMON_LIBS) $(ENGINE_LIBS)

$(FUZZ_DIR)/replay-%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(FUZZ_SUPPORT) $(DAEMON_LIB) $(ENGINE_LIB)
	@mkdir -p $(@D)
	$(CC) $(ALL_INC) $(PKG_CFLAGS) $(C_DIALECT) $(WARN) $(CFLAGS) $(FUZZ_DEFINES) -o $@ \
	  $(FUZZ_HARNESS) tests/fuzz/replay.c $(DAEMON_LIB) $(ENGINE_LIB) $(DAEMON_LIBS) $(ENGINE_LIBS)

# The replay main with the fuzzers' sanitized objects, for the inputs that
# only a sanitizer tells apart (undefined behaviour, a leak, an overrun).
$(FUZZ_DIR)/replay-san-%: tests/fuzz/fuzz_%.c tests/fuzz/replay.c $(FUZZ_SUPPORT) $(FUZZ_LIB_OBJ)
	$(FUZZ_CC) $(ALL_INC) $(PKG_CFLAGS) $(C_DIALECT) $(WARN) $(FUZZ_FLAGS) $(FUZZ_DEFINES) -o $@ \
	  $(FUZZ_HARNESS) tests/fuzz/replay.c $(FUZZ_LIB_OBJ) $(DAEMON_LIBS) $(ENGINE_LIBS)

# Writes the OSC seeds (tests/fuzz/corpus/osc/) from the messages the
# daemon's integration tests send.
fuzz-seeds: $(BIN)/osc-seeds
	$(BIN)/osc-seeds tests/fuzz/corpus/osc

# ---------------------------------------------------------------------------
# The synthetic gesture database (data/tools/gen-gestures.c), byte-identical;
# DATA_OUT=DIR writes it elsewhere.
DATA_OUT ?= data/gestures
data: $(BIN)/gen-gestures
	@mkdir -p $(DATA_OUT)
	$(BIN)/gen-gestures $(DATA_OUT)

samples: $(BIN)/make_stroke_midi $(BIN)/finish_stroke
	@$(MAKE) --no-print-directory -C data/samples TOOLS_DIR=$(CURDIR)/$(BIN) \
	  WORK_DIR=$(CURDIR)/$(BUILD)/samples

# Each benchmark is a script in tests/bench/ that prints its figures.
bench: all $(UNIT_BIN) test-programs
	@tests/bench/run

# The demo piece and the paper's figures, rendered with the physics and
# plotted with gnuplot into out/.
demo: $(DAEMON)
	@data/tools/figures/render-figures.sh demo $(DAEMON) data out

figures: $(DAEMON) $(BIN)/bench-osc
	@BENCH_OSC=$(BIN)/bench-osc data/tools/figures/render-figures.sh figures $(DAEMON) data out

# The main Pd patch and its 3-D view (Gem, Mesa's software renderer) under
# Xvfb, captured with ImageMagick into out/timpanist.png and out/tp-gem-view.png.
screenshot: all
	@patches/screenshot.sh out/timpanist.png

# Every C and C++ source laid out by .clang-format; format-check lists the
# files that are not.
FORMATTED := $(shell git ls-files '*.c' '*.h' '*.cpp' '*.hpp' 2>/dev/null)
CLANG_FORMAT ?= clang-format-14
format: | $(DEPS_STAMP)
	$(CLANG_FORMAT) -i $(FORMATTED)
format-check: | $(DEPS_STAMP)
	@bad=$$(for f in $(FORMATTED); do $(CLANG_FORMAT) $$f | cmp -s - $$f || echo $$f; done); \
	  [ -z "$$bad" ] || { echo "not laid out by .clang-format (make format):" $$bad; exit 1; }

# The live setup: the daemon in the background, the main patch in Pd with
# audio; the daemon stops when Pd quits.
run: all
	@$(DAEMON) serve --data data & daemon=$$!; \
	  trap 'kill -TERM $$daemon 2>/dev/null; wait $$daemon' EXIT INT TERM; \
	  pd -nrt -path pd-externals -open patches/timpanist.pd

# make install [PREFIX=/usr/local] [DESTDIR=]: the daemon, its man page and
# systemd unit, the Pd externals with their help and meta patches, and
# PREFIX/share/timpanist: the data directory's contents (the daemon's default
# data directory, TP_DATADIR) with patches/ beside them.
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
	  install -m 644 "$$f" $(DESTDIR)$(PD_EXTERNALS_DIR)/; done
	cp -R patches $(DESTDIR)$(SHARE_DIR)/
	cp -R data/. $(DESTDIR)$(SHARE_DIR)/

clean:
	rm -rf $(BUILD) out tests/out $(DAEMON) pd-externals/*.pd_linux

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
