# amcik - build, test, benchmark, install.
#
#   make            library build/libamcik.a and the binary ./amcik
#   make check      every test (unit, malformed-input corpus, CLI, real data)
#   make blender-tests  BVH against Blender's own importer/exporter (.ci/run runs it)
#   make demo       the main job on the bundled sample, output in out/
#   make docs       the README's pictures in docs/, drawn by amcik from the sample
#   make bench      the benchmark program's figures
#   make install    PREFIX=/usr/local DESTDIR=  (binary, man pages, libamcik.a,
#                   libamcik.so.$(VERSION), the headers and amcik.pc)
#   make install-check  the library as installed: examples/ built against a
#                   copy installed under build/, static and shared (part of check)
#   make fuzz       the libFuzzer harnesses of tests/fuzz/, FUZZ_SECONDS each (clang)
#   make tsan-tests the threaded tests under ThreadSanitizer (clang), build-tsan/
#   make clean
#
# SAN=1 builds everything with AddressSanitizer and UBSan under build-san/.
# Every object and program depends on this Makefile: a change of flags or
# libraries rebuilds what they went into.
# Missing libyaml, cmocka or cairo are installed by tools/install-deps.sh.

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
PKGS    := yaml-0.1 cmocka cairo
# pkg-config is asked only once the dependency stamp exists (see below).
YAML_CFLAGS = $(shell pkg-config --cflags yaml-0.1 2>/dev/null)
YAML_LIBS   = $(shell pkg-config --libs yaml-0.1 2>/dev/null)
CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   = $(shell pkg-config --libs cmocka 2>/dev/null)
CAIRO_CFLAGS = $(shell pkg-config --cflags cairo 2>/dev/null)

CPPFLAGS += -Iinclude -D_POSIX_C_SOURCE=200809L
CFLAGS   ?=
CFLAGS   += -std=c11 $(OPT) -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -pthread
LDLIBS   += -lm -pthread

LIB     := $(BUILD)/libamcik.a
# The shared library: soname libamcik.so.$(SOMAJOR), file libamcik.so.$(VERSION)
# (the version is AMCIK_VERSION of src/cli/cli.h), from position-independent
# objects of their own (build/pic/).
VERSION := $(shell sed -n 's/^#define AMCIK_VERSION "\(.*\)"/\1/p' src/cli/cli.h)
SOMAJOR := 0
SHLIB   := $(BUILD)/libamcik.so.$(VERSION)
LIBDIR  ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
PKGCONFIGDIR ?= $(LIBDIR)/pkgconfig
# The library is src/*.c; the command line, src/cli/*.c, links against it.
CLI_SRC := $(wildcard src/cli/*.c)
LIB_SRC := $(wildcard src/*.c)
LIB_OBJ := $(LIB_SRC:src/%.c=$(BUILD)/obj/%.o) $(BUILD)/obj/report_assets.o
# The report's player script and style sheet, kept readable in src/report/
# and turned into C strings by tools/embed.c at build time.
REPORT_ASSETS := src/report/player.js src/report/report.css
EMBED_BIN := $(BUILD)/tools/embed
PIC_OBJ := $(LIB_SRC:src/%.c=$(BUILD)/pic/%.o) $(BUILD)/pic/report_assets.o
CLI_OBJ := $(CLI_SRC:src/cli/%.c=$(BUILD)/obj/cli/%.o)
TEST_SRC := $(wildcard tests/test_*.c)
TEST_BIN := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
TEST_HELPER_OBJ := $(BUILD)/tests/helpers.o
BENCH_BIN := $(BUILD)/bench/amcik-bench
GEN_BIN := $(BUILD)/tools/gen-sample

.PHONY: all check unit-tests cli-tests real-tests blender-tests demo docs bench install install-check \
        shared clean deps sample fuzz fuzz-build tsan-tests
all: $(BIN)

deps: $(DEPS_OK)
$(DEPS_OK):
	@mkdir -p $(BUILD)
	@pkg-config --exists $(PKGS) 2>/dev/null || sh tools/install-deps.sh
	@pkg-config --exists $(PKGS) || { echo "amcik: libyaml, cmocka or cairo is still missing (see above)"; exit 1; }
	@touch $@

$(BUILD)/obj/%.o: src/%.c $(wildcard include/amcik/*.h) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(HOT_CFLAGS) $(YAML_CFLAGS) $(CAIRO_CFLAGS) -c $< -o $@

$(EMBED_BIN): tools/embed.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $<

$(BUILD)/gen/report_assets.c: $(REPORT_ASSETS) $(EMBED_BIN)
	@mkdir -p $(dir $@)
	$(EMBED_BIN) $@ amcik_report_js src/report/player.js amcik_report_css src/report/report.css

$(BUILD)/obj/report_assets.o: $(BUILD)/gen/report_assets.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/pic/report_assets.o: $(BUILD)/gen/report_assets.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -fPIC -c $< -o $@

$(BUILD)/obj/cli/%.o: src/cli/%.c $(wildcard include/amcik/*.h src/cli/*.h) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

# The per-frame and per-iteration modules gain 15-25% at -O3 (FK measured
# with callgrind: 21% fewer instructions); the rest stays at -O2.
ifneq ($(SAN),1)
HOT := fk ik svd amc bvh solve num textout
$(HOT:%=$(BUILD)/obj/%.o) $(HOT:%=$(BUILD)/pic/%.o): HOT_CFLAGS := -O3
endif

$(LIB): $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/pic/%.o: src/%.c $(wildcard include/amcik/*.h) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(HOT_CFLAGS) $(YAML_CFLAGS) $(CAIRO_CFLAGS) -fPIC -c $< -o $@

shared: $(SHLIB)
$(SHLIB): $(PIC_OBJ) Makefile
	$(CC) $(CFLAGS) $(LDFLAGS) -shared -Wl,-soname,libamcik.so.$(SOMAJOR) -o $@ $(PIC_OBJ) \
	    $(YAML_LIBS) $(LDLIBS)

$(BIN): $(CLI_OBJ) $(LIB) Makefile
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $(CLI_OBJ) $(LIB) $(YAML_LIBS) $(LDLIBS)

$(BUILD)/tests/helpers.o: tests/helpers.c tests/helpers.h $(wildcard include/amcik/*.h) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(CMOCKA_CFLAGS) -c $< -o $@

$(BUILD)/tests/%: tests/%.c $(wildcard tests/*.h) $(TEST_HELPER_OBJ) $(LIB) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(CMOCKA_CFLAGS) $(CAIRO_CFLAGS) -o $@ $< $(TEST_HELPER_OBJ) $(LIB) $(CMOCKA_LIBS) $(YAML_LIBS) $(LDLIBS)

# The SVD bench's anchors, GSL's Golub-Reinsch and LAPACK's dgesvj, timed
# in the same run when they are installed (test-only: libgsl-dev and
# liblapack-dev; .ci/run installs them): GSL through pkg-config, LAPACK
# through its .pc file or, since Debian's may lack one, a link probe.  The
# bench says which are absent.  Asked only when the bench is built.
BENCH_GSL = $(shell pkg-config --exists gsl 2>/dev/null && echo 1)
BENCH_LAPACK_LIBS = $(shell pkg-config --libs lapack 2>/dev/null || \
    { printf 'void dgesvj_(void);\nint main(void) { dgesvj_(); return 0; }\n' | \
      $(CC) -x c - -o /dev/null -llapack >/dev/null 2>&1 && echo -llapack; })
BENCH_FLAGS = $(if $(BENCH_GSL),-DAMCIK_BENCH_GSL $(shell pkg-config --cflags gsl)) \
    $(if $(strip $(BENCH_LAPACK_LIBS)),-DAMCIK_BENCH_LAPACK)
BENCH_LIBS = $(if $(BENCH_GSL),$(shell pkg-config --libs gsl)) $(BENCH_LAPACK_LIBS)

$(BENCH_BIN): $(wildcard bench/*.c bench/*.h) $(LIB) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) $(BENCH_FLAGS) -o $@ $(wildcard bench/*.c) $(LIB) \
	    $(YAML_LIBS) $(BENCH_LIBS) $(LDLIBS)

$(GEN_BIN): tools/gen-sample.c $(LIB) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(CFLAGS) -o $@ $< $(LIB) $(YAML_LIBS) $(LDLIBS)

# Regenerates the bundled sample in motions/ (the files are committed).
sample: $(GEN_BIN)
	$(GEN_BIN) motions

# fontconfig's process-long caches are not amcik's leaks (tests/lsan.supp).
export LSAN_OPTIONS := suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0

unit-tests: $(TEST_BIN)
	@set -e; for t in $(TEST_BIN); do echo "== $$t"; AMCIK_TOP=$(CURDIR) $$t; done

# tests/cli.sh and every tests/cli-TOPIC.sh (they share tests/lib.sh).
cli-tests: $(BIN)
	@set -e; for t in tests/cli.sh $(sort $(wildcard tests/cli-*.sh)); do \
	    echo "== $$t"; AMCIK=$(CURDIR)/$(BIN) sh $$t; done

real-tests: $(BIN)
	AMCIK=$(CURDIR)/$(BIN) sh tests/real.sh

# amcik's BVH against Blender's importer and exporter (skips without Blender).
blender-tests: $(BIN)
	AMCIK=$(CURDIR)/$(BIN) sh tests/blender.sh

# The benchmark program is built (not run) by check, so it cannot rot.
check: unit-tests cli-tests real-tests install-check $(BENCH_BIN)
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
FUZZ_LIB_OBJ := $(LIB_SRC:src/%.c=$(FUZZ_BUILD)/obj/%.o) $(FUZZ_BUILD)/obj/report_assets.o

$(FUZZ_BUILD)/obj/%.o: src/%.c $(wildcard include/amcik/*.h) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link $(YAML_CFLAGS) $(CAIRO_CFLAGS) -c $< -o $@

$(FUZZ_BUILD)/obj/report_assets.o: $(BUILD)/gen/report_assets.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_FLAGS) -c $< -o $@

$(FUZZ_BUILD)/libamcik.a: $(FUZZ_LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $(FUZZ_BUILD)/libamcik.a
	$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_FLAGS) -fsanitize=fuzzer -o $@ $< $(FUZZ_BUILD)/libamcik.a \
	    $(YAML_LIBS) -lm

fuzz-build: $(FUZZ_BIN)

fuzz: fuzz-build
	sh tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

# ThreadSanitizer on the tests whose code runs on several threads (the
# pool, the whole-clip passes, the stream and the index in parts):
# the library built again with clang under build-tsan/.
TSAN_CC    ?= clang
TSAN_BUILD := build-tsan
TSAN_FLAGS := -std=c11 -g -O1 -fno-omit-frame-pointer -fsanitize=thread -Wall -Wextra -pthread
TSAN_TESTS := test_pool test_solve test_stream
TSAN_OBJ   := $(LIB_SRC:src/%.c=$(TSAN_BUILD)/obj/%.o) $(TSAN_BUILD)/obj/report_assets.o

$(TSAN_BUILD)/obj/%.o: src/%.c $(wildcard include/amcik/*.h) Makefile | $(DEPS_OK)
	@mkdir -p $(dir $@)
	$(TSAN_CC) $(CPPFLAGS) $(TSAN_FLAGS) $(YAML_CFLAGS) $(CAIRO_CFLAGS) -c $< -o $@

$(TSAN_BUILD)/obj/report_assets.o: $(BUILD)/gen/report_assets.c
	@mkdir -p $(dir $@)
	$(TSAN_CC) $(CPPFLAGS) $(TSAN_FLAGS) -c $< -o $@

$(TSAN_BUILD)/libamcik.a: $(TSAN_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(TSAN_BUILD)/%: tests/%.c tests/helpers.c $(wildcard tests/*.h) $(TSAN_BUILD)/libamcik.a
	$(TSAN_CC) $(CPPFLAGS) $(TSAN_FLAGS) $(CMOCKA_CFLAGS) $(CAIRO_CFLAGS) -o $@ $< tests/helpers.c \
	    $(TSAN_BUILD)/libamcik.a $(CMOCKA_LIBS) $(YAML_LIBS) $(LDLIBS)

tsan-tests: $(TSAN_TESTS:%=$(TSAN_BUILD)/%)
	@set -e; for t in $(TSAN_TESTS); do echo "== $(TSAN_BUILD)/$$t"; \
	    TSAN_OPTIONS="halt_on_error=1 exitcode=66" AMCIK_TOP=$(CURDIR) $(TSAN_BUILD)/$$t; done

demo: $(BIN)
	sh tools/demo.sh ./$(BIN)

# The README's pictures (committed): amcik plot on the demo's solve of the
# bundled walk.  tests/cli-report.sh checks that they are up to date.
docs: $(BIN)
	sh tools/docs.sh ./$(BIN) docs

bench: $(BENCH_BIN) $(BIN)
	$(BENCH_BIN)

# amcik.pc, pkg-config's description of the installed copy: written by
# install itself, since its paths are PREFIX's (DESTDIR only stages them).
install: $(BIN) $(LIB) $(SHLIB)
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/man/man5
	install -m 755 $(BIN) $(DESTDIR)$(PREFIX)/bin/amcik
	install -m 644 man/amcik.1 $(DESTDIR)$(PREFIX)/share/man/man1/amcik.1
	install -m 644 man/amcik-script.5 $(DESTDIR)$(PREFIX)/share/man/man5/amcik-script.5
	install -d $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCLUDEDIR)/amcik $(DESTDIR)$(PKGCONFIGDIR)
	install -m 644 $(LIB) $(DESTDIR)$(LIBDIR)/libamcik.a
	install -m 755 $(SHLIB) $(DESTDIR)$(LIBDIR)/libamcik.so.$(VERSION)
	ln -sf libamcik.so.$(VERSION) $(DESTDIR)$(LIBDIR)/libamcik.so.$(SOMAJOR)
	ln -sf libamcik.so.$(SOMAJOR) $(DESTDIR)$(LIBDIR)/libamcik.so
	install -m 644 include/amcik/*.h $(DESTDIR)$(INCLUDEDIR)/amcik/
	printf '%s\n' 'prefix=$(PREFIX)' 'libdir=$(LIBDIR)' 'includedir=$(INCLUDEDIR)' '' \
	    'Name: amcik' \
	    'Description: Acclaim ASF/AMC and BVH motion capture: readers, writers, FK, IK, editing' \
	    'Version: $(VERSION)' 'Requires.private: yaml-0.1' \
	    'Cflags: -I$${includedir}' 'Libs: -L$${libdir} -lamcik' 'Libs.private: -lm -pthread' \
	    >$(DESTDIR)$(PKGCONFIGDIR)/amcik.pc
	chmod 644 $(DESTDIR)$(PKGCONFIGDIR)/amcik.pc

# The library as a user gets it: installed under build/, examples/fk_print.c
# compiled with pkg-config against that copy only (not include/ or build/),
# linked statically and dynamically, and its output compared with amcik fk.
CHECK_PREFIX := $(CURDIR)/$(BUILD)/check-install
install-check: $(BIN)
	@rm -rf $(CHECK_PREFIX)
	@$(MAKE) --no-print-directory install PREFIX=$(CHECK_PREFIX) DESTDIR= >$(BUILD)/install-check.log
	@PKG_CONFIG_PATH=$(CHECK_PREFIX)/lib/pkgconfig sh tests/install-check.sh $(CHECK_PREFIX) \
	    $(BUILD)/examples "$(CC) $(OPT)" ./$(BIN)

clean:
	rm -rf build build-san build-fuzz build-tsan amcik out
