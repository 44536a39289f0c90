# pd-externals/Makefile — builds [membrane~], [strike~] and [sampler~] as
# *.pd_linux next to their help patches, with Debian's pd-lib-builder. Each
# external is a thin wrapper linked with the host-independent synthesis
# library in synth/, compiled here a second time as position-independent
# code (synth/pic/) with the flags its numerics need.

lib.name = timpanist

class.sources = membrane~.c strike~.c sampler~.c
datafiles = membrane~-help.pd strike~-help.pd sampler~-help.pd timpanist-meta.pd

SYNTH_PIC := synth/pic/libtpsynth-pic.a
cflags = -Isynth -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE
ldlibs = $(SYNTH_PIC) -lsndfile -lm

PDLIBBUILDER_DIR ?= /usr/share/pd-lib-builder
include $(PDLIBBUILDER_DIR)/Makefile.pdlibbuilder

# pd-lib-builder compiles with -ffast-math, whose -ffinite-math-only lets the
# compiler assume no NaN: a NaN from a patch then compares equal to 0. The
# wrappers check their input, so they keep NaN semantics.
c.flags += -fno-finite-math-only

# The library: -ffast-math lets the compiler vectorise the modal sum, while
# -fno-finite-math-only keeps isnan()/isfinite() working for input checks.
SYNTH_SOURCES := $(wildcard synth/*.c)
SYNTH_PIC_OBJECTS := $(patsubst synth/%.c,synth/pic/%.o,$(SYNTH_SOURCES))
SYNTH_PIC_CFLAGS := -fPIC -std=c11 -Wall -Wextra -O3 -ffast-math -fno-finite-math-only \
	-D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE

synth/pic/%.o: synth/%.c $(wildcard synth/*.h)
	@mkdir -p synth/pic
	$(CC) $(SYNTH_PIC_CFLAGS) -c $< -o $@

$(SYNTH_PIC): $(SYNTH_PIC_OBJECTS)
	rm -f $@ && ar rcs $@ $^

$(addsuffix .$(extension),$(classes)): $(SYNTH_PIC)
$(addsuffix .o,$(classes)): tp_pd.h $(wildcard synth/*.h)

clean: clean-synth-pic
.PHONY: clean-synth-pic
clean-synth-pic:
	rm -rf synth/pic
