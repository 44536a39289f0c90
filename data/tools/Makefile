# data/tools — the generator of the synthetic gesture database.
#
#   make            build gen-gestures and regenerate ../gestures (byte-identical)
#   make OUT=DIR    regenerate into DIR instead
#
# gen-gestures links the engine library (server/libtimpanist.a), which the
# top-level Makefile builds first (`make data`).

ROOT := ../..
OUT ?= ../gestures
CC ?= cc
CFLAGS ?= -O2 -g
ENGINE_LIB := $(ROOT)/server/libtimpanist.a
LIBS := -lm

.PHONY: all clean

all: gen-gestures
	@mkdir -p $(OUT)
	./gen-gestures $(OUT)

gen-gestures: gen-gestures.c $(ENGINE_LIB) $(wildcard $(ROOT)/server/*.h)
	$(CC) -std=c11 -Wall -Wextra -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE $(CFLAGS) \
	  -I$(ROOT)/server -o $@ gen-gestures.c $(ENGINE_LIB) $(LIBS)

clean:
	rm -f gen-gestures
