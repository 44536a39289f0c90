# data/samples/Makefile — renders the default sample set of [sampler~]: GM
# program 48 "Timpani" of Debian's fluid-soundfont-gm (FluidR3_GM.sf2),
# played by the fluidsynth command-line synthesiser at fixed settings (48 kHz,
# no reverb, no chorus, gain 1), one MIDI file per stroke written by
# make_stroke_midi, then made mono, cut at the onset, 2 s long, 16-bit FLAC
# by finish_stroke. `make` renders the missing files; `make rerender` all.
#
# File names: timpani-p<MIDI note>-v<MIDI velocity>.flac (see README.md).

SF2 ?= /usr/share/sounds/sf2/FluidR3_GM.sf2
FLUIDSYNTH ?= fluidsynth
CC ?= cc

PITCHES := 41 45 50
VELOCITIES := 030 060 090 120
# One gain for every stroke, so that the layers keep their recorded levels:
# the loudest (v120) peaks near 0.8 full scale.
GAIN := 2.5

BUILD := build
STROKES := $(foreach p,$(PITCHES),$(foreach v,$(VELOCITIES),timpani-p$(p)-v$(v).flac))
TOOLS := $(BUILD)/make_stroke_midi $(BUILD)/finish_stroke

.PHONY: all rerender clean
all: $(STROKES)
	@rm -rf $(BUILD)

$(BUILD)/make_stroke_midi: make_stroke_midi.c
	@mkdir -p $(BUILD)
	$(CC) -std=c11 -Wall -Wextra -O2 $< -o $@

$(BUILD)/finish_stroke: finish_stroke.c
	@mkdir -p $(BUILD)
	$(CC) -std=c11 -D_DEFAULT_SOURCE -Wall -Wextra -O2 $< -lsndfile -lm -o $@

# timpani-pNN-vVVV.flac: note NN, velocity VVV
timpani-%.flac: | $(TOOLS)
	$(BUILD)/make_stroke_midi $(BUILD)/$*.mid \
	  $(patsubst p%,%,$(word 1,$(subst -, ,$*))) $(patsubst v%,%,$(word 2,$(subst -, ,$*)))
	$(FLUIDSYNTH) -n -i -q -R 0 -C 0 -g 1.0 -r 48000 -O float -T wav \
	  -F $(BUILD)/$*.wav $(SF2) $(BUILD)/$*.mid
	$(BUILD)/finish_stroke $(BUILD)/$*.wav $@ $(GAIN)

rerender:
	rm -f $(STROKES)
	$(MAKE) all

clean:
	rm -rf $(BUILD)
