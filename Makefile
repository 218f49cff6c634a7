# amcik - build, test, benchmark, install.
#
#   make            library build/libamcik.a and the binary ./amcik
#   make check      every test (unit, malformed-input corpus, CLI, real data)
#   make demo       the main job on the bundled sample, output in out/
#   make bench      the benchmark program's figures
#   make fuzz       the libFuzzer harnesses of tests/fuzz/, FUZZ_SECONDS each (clang)
#   make install    PREFIX=/usr/local DESTDIR=  (binary and man pages)
#   make clean
#
# SAN=1 builds everything with AddressSanitizer and UBSan under build-san/.
# Missing libyaml or cmocka are installed by tools/install-deps.sh.

CC      ?= cc
PREFIX  ?= /usr/local
DESTDIR ?=
SAN     ?= 0

ifeq ($(SAN),1)
BUILD   := build-san
OPT     := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
BIN     := $(BUILD)/amcik
else
BUILD   := build
OPT     := -O2 -g
BIN     := amcik
endif

DEPS_OK := $(BUILD)/.deps-ok
PKGS    := yaml-0.1 cmocka
# pkg-config is asked only once the dependency stamp exists (see below).
YAML_CFLAGS = $(shell pkg-config --cflags yaml-0.1 2>/dev/null)
YAML_LIBS   = $(shell pkg-config --libs yaml-0.1 2>/dev/null)
CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   = $(shell pkg-config --libs cmocka 2>/dev/null)

CPPFLAGS += -Iinclude -D_POSIX_C_SOURCE=200809L
CFLAGS   ?=
CFLAGS   += -std=c11 $(OPT) -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -pthread
LDLIBS   += -lm -pthread

LIB     := $(BUILD)/libamcik.a
# The library is src/*.c; the command line, src/cli/*.c, links against it.
CLI_SRC := $(wildcard src/cli/*.c)
LIB_SRC := $(wildcard src/*.c)
LIB_OBJ := $(LIB_SRC:src/%.c=$(BUILD)/obj/%.o)
CLI_OBJ := $(CLI_SRC:src/cli/%.c=$(BUILD)/obj/cli/%.o)
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
TEST_HELPER_OBJ := $(BUILD)/tests/helpers.o
BENCH_BIN := $(BUILD)/bench/amcik-bench
GEN_BIN := $(BUILD)/tools/gen-sample

.PHONY: all check unit-tests cli-tests real-tests demo bench install clean deps sample fuzz fuzz-build
all: $(BIN)

deps: $(DEPS_OK)
$(DEPS_OK):
	@mkdir -p $(BUILD)
	@pkg-config --exists $(PKGS) 2>/dev/null || sh tools/install-deps.sh
	@pkg-config --exists $(PKGS) || { echo "amcik: libyaml and cmocka are still missing (see above)"; exit 1; }
	@touch $@

$(BUILD)/obj/%.o: src/%.c $(wildcard include/amcik/*.h) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(HOT_CFLAGS) $(YAML_CFLAGS) -c $< -o $@

$(BUILD)/obj/cli/%.o: src/cli/%.c $(wildcard include/amcik/*.h src/cli/*.h) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

# The per-frame and per-iteration modules gain 15-25% at -O3 (FK measured
# with callgrind: 21% fewer instructions); the rest stays at -O2.
ifneq ($(SAN),1)
HOT := fk ik svd amc solve num
$(HOT:%=$(BUILD)/obj/%.o): HOT_CFLAGS := -O3
endif

$(LIB): $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BIN): $(CLI_OBJ) $(LIB)
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $(CLI_OBJ) $(LIB) $(YAML_LIBS) $(LDLIBS)

$(BUILD)/tests/helpers.o: tests/helpers.c tests/helpers.h $(wildcard include/amcik/*.h) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(CMOCKA_CFLAGS) -c $< -o $@

$(BUILD)/tests/%: tests/%.c tests/helpers.h $(TEST_HELPER_OBJ) $(LIB) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(CMOCKA_CFLAGS) -o $@ $< $(TEST_HELPER_OBJ) $(LIB) $(CMOCKA_LIBS) $(YAML_LIBS) $(LDLIBS)

$(BENCH_BIN): $(wildcard bench/*.c bench/*.h) $(LIB) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $(wildcard bench/*.c) $(LIB) $(YAML_LIBS) $(LDLIBS)

$(GEN_BIN): tools/gen-sample.c $(LIB) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LIB) $(YAML_LIBS) $(LDLIBS)

# Regenerates the bundled sample in motions/ (the files are committed).
sample: $(GEN_BIN)
	$(GEN_BIN) motions

unit-tests: $(TEST_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; AMCIK_TOP=$(CURDIR) $$t; done

# tests/cli.sh and every tests/cli-TOPIC.sh (they share tests/lib.sh).
cli-tests: $(BIN)
	@set -e; for t in tests/cli.sh $(sort $(wildcard tests/cli-*.sh)); do \
	    echo "== $$t"; AMCIK=$(CURDIR)/$(BIN) sh $$t; done

real-tests: $(BIN)
	AMCIK=$(CURDIR)/$(BIN) sh tests/real.sh

check: unit-tests cli-tests real-tests
	@echo "amcik: all tests passed ($(BUILD))"

# libFuzzer harnesses (tests/fuzz/fuzz_NAME.c, one file each): the library
# built again with clang's coverage instrumentation, ASan and UBSan.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_BUILD   := build-fuzz
FUZZ_FLAGS   := -std=c11 -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined \
                -fno-sanitize-recover=all -Wall -Wextra -pthread
FUZZ_SRC     := $(wildcard tests/fuzz/fuzz_*.c)
FUZZ_BIN     := $(FUZZ_SRC:tests/fuzz/%.c=$(FUZZ_BUILD)/%)
FUZZ_LIB_OBJ := $(LIB_SRC:src/%.c=$(FUZZ_BUILD)/obj/%.o)

$(FUZZ_BUILD)/obj/%.o: src/%.c $(wildcard include/amcik/*.h) | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link $(YAML_CFLAGS) -c $< -o $@

$(FUZZ_BUILD)/libamcik.a: $(FUZZ_LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FUZZ_BUILD)/libamcik.a
	$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_FLAGS) -fsanitize=fuzzer -o $@ $< $(FUZZ_BUILD)/libamcik.a \
	    $(YAML_LIBS) -lm

fuzz-build: $(FUZZ_BIN)

fuzz: fuzz-build
	sh tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

demo: $(BIN)
	sh tools/demo.sh ./$(BIN)

bench: $(BENCH_BIN) $(BIN)
	$(BENCH_BIN)

install: $(BIN)
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/man/man5
	install -m 755 $(BIN) $(DESTDIR)$(PREFIX)/bin/amcik
	install -m 644 man/amcik.1 $(DESTDIR)$(PREFIX)/share/man/man1/amcik.1
	install -m 644 man/amcik-script.5 $(DESTDIR)$(PREFIX)/share/man/man5/amcik-script.5

clean:
	rm -rf build build-san build-fuzz amcik out
