# msc build. Sources are found by directory, so adding a file needs no edit here:
#   core/*.c core/*/*.c,cpp -> build/libmsc.a     (the computation, a folder per stage;
#                                                  public headers in core/include/msc)
#   common/*.c           -> build/libmsccommon.a  (files, SHA-256: shared by client and daemon)
#   proto/*.c + msc.proto -> build/libmscproto.a  (schema, framing, the protocol's text rules)
#   client/*.c but cli.c -> build/libmscclient.a; client/cli.c -> build/msc-client
#   client/view/*        -> the viewer's page (HTML, CSS, JS), built into libmscclient
#   client/python/** + msc.proto -> build/python  (the Python package msc)
#   server/*/*.c but daemon/main.c -> build/libmscd.a; server/daemon/main.c -> build/mscd
#   tools/synth/*.c      -> build/libmsc_synth.a  (the synthetic generator: demo, tools and tests;
#                                                  mscd, msc-client and libmsc do not link it)
#   tools/NAME.c         -> build/NAME            (msc-synth, msc-eval, msc-run)
#   tests/support/*.c    -> build/libmsctest.a    (test helpers)
#   tests/test_*.c       -> build/tests/test_*    (run by make test, with tests/test_*.sh)
#   tests/bench_*.c      -> build/bench/bench_*   (run by make bench, with tests/bench_*.sh)
#   tests/fuzz/fuzz_*.c  -> build/fuzz/fuzz_*     (libFuzzer, clang-instrumented objects of
#                                                  their own in build/fuzz/obj; make fuzz)
# Each library is compiled with the include folders of what it may use
# (the *_INC below), so an include the wrong way across layers does not
# compile: libmsc sees only itself and common's header-only byte helpers;
# the daemon and the client see libmsc's public headers, not its folders.

DEPS_PKGS := openmesh libprotobuf-c sqlite3 libpq jansson nettle cmocka blas lapack
# The Python client needs protoc to build, and Debian's python3 with protobuf
# and numpy to import (find_spec: checked without importing them).
PY_DEPS_OK = command -v protoc >/dev/null && /usr/bin/python3 -c 'import importlib.util as u, sys; sys.exit(not (u.find_spec("google.protobuf") and u.find_spec("numpy")))' 2>/dev/null
DEPS_OK := $(shell pkg-config --exists $(DEPS_PKGS) 2>/dev/null && test -f /usr/include/suitesparse/cholmod.h && test -f /usr/include/lapack.h && test -x /usr/lib/postgresql/15/bin/initdb && command -v protoc-c >/dev/null && command -v chromium >/dev/null && command -v clang >/dev/null && command -v g++ >/dev/null && $(PY_DEPS_OK) && echo yes)
ifneq ($(DEPS_OK),yes)
  $(info msc: installing build dependencies (deploy/install-deps.sh))
  DEPS_RC := $(shell bash deploy/install-deps.sh >&2; echo $$?)
  ifneq ($(DEPS_RC),0)
    $(error deploy/install-deps.sh failed; run it by hand to see why)
  endif
endif

CC := gcc
CXX := g++
OPT ?= -O2
B := build
CPPFLAGS := -D_GNU_SOURCE
CORE_INC := -Icore/include -Icore -Icommon
COMMON_INC := -Icommon
PROTO_INC := -Iproto -Icommon -I$(B)/gen -Icore/include
CLIENT_INC := -Iclient $(PROTO_INC)
SERVER_INC := -Iserver $(PROTO_INC) $(shell pkg-config --cflags libpq)
SYNTH_INC := -Itools $(CORE_INC)
# tests, tools and fuzzers look inside everything
ALL_INC := -Itests/support -Itools -Iclient -Iserver -Icore $(PROTO_INC) $(shell pkg-config --cflags libpq)
CFLAGS := -std=c11 $(OPT) -g -Wall -Wextra -pthread -MMD -MP
CXXFLAGS := -std=c++17 $(OPT) -g -Wall -Wextra -pthread -MMD -MP $(shell pkg-config --cflags openmesh)
# What libmsc itself links against: also the Requires.private and
# Libs.private of the installed msc.pc, so both stay the same list.
CORE_PKGS := openmesh blas lapack
CORE_LIBS := -lcholmod -lstdc++ -lm -pthread
LDLIBS := $(shell pkg-config --libs libprotobuf-c sqlite3 libpq jansson nettle $(CORE_PKGS)) $(CORE_LIBS)
TEST_LDLIBS := $(shell pkg-config --libs cmocka)

obj = $(patsubst %.c,$(B)/obj/%.o,$(patsubst %.cpp,$(B)/obj/%.o,$(1)))

CORE_SRC := $(wildcard core/*.c core/*/*.c core/*/*.cpp)
COMMON_SRC := $(wildcard common/*.c)
PROTO_GEN := $(B)/gen/msc.pb-c.c
PROTO_SRC := $(wildcard proto/*.c) $(if $(wildcard proto/msc.proto),$(PROTO_GEN))
VIEW_PAGE := $(wildcard client/view/page_head.html client/view/page.css client/view/page_body.html client/view/page.js)
VIEW_GEN := $(if $(VIEW_PAGE),$(B)/gen/view_page.c)
CLIENT_SRC := $(filter-out client/cli.c,$(wildcard client/*.c)) $(VIEW_GEN)
SERVER_SRC := $(filter-out server/daemon/main.c,$(wildcard server/*/*.c))
SYNTH_SRC := $(wildcard tools/synth/*.c)
SUPPORT_SRC := $(wildcard tests/support/*.c)
TOOL_SRC := $(wildcard tools/*.c)
TEST_SRC := $(wildcard tests/test_*.c)
BENCH_SRC := $(wildcard tests/bench_*.c)

LIB_CORE := $(B)/libmsc.a
LIB_COMMON := $(if $(COMMON_SRC),$(B)/libmsccommon.a)
LIB_PROTO := $(if $(PROTO_SRC),$(B)/libmscproto.a)
LIB_CLIENT := $(if $(CLIENT_SRC),$(B)/libmscclient.a)
LIB_SERVER := $(if $(SERVER_SRC),$(B)/libmscd.a)
LIB_SYNTH := $(if $(SYNTH_SRC),$(B)/libmsc_synth.a)
LIB_SUPPORT := $(if $(SUPPORT_SRC),$(B)/libmsctest.a)
# Link order: users before what they use. The programs shipped link the
# product's libraries only; tools, tests and benchmarks all of them.
PRODUCT_LIBS := $(LIB_SERVER) $(LIB_CLIENT) $(LIB_PROTO) $(LIB_COMMON) $(LIB_CORE)
ALL_LIBS := $(LIB_SUPPORT) $(LIB_SYNTH) $(PRODUCT_LIBS)

MSCD := $(if $(wildcard server/daemon/main.c),$(B)/mscd)
CLIENT := $(if $(wildcard client/cli.c),$(B)/msc-client)
TOOLS := $(patsubst tools/%.c,$(B)/%,$(TOOL_SRC))
TESTS := $(patsubst tests/%.c,$(B)/tests/%,$(TEST_SRC))
BENCHES := $(patsubst tests/%.c,$(B)/bench/%,$(BENCH_SRC))
# The Python package: its sources copied to build/python, msc_pb2.py generated there.
PY_SRC := $(wildcard client/python/pyproject.toml client/python/msc/*.py)
PYTHON_PKG := $(if $(PY_SRC),$(patsubst client/python/%,$(B)/python/%,$(PY_SRC)) $(B)/python/msc/msc_pb2.py $(B)/python/msc/_version.py)
# The release number's one place is core/include/msc/msc_version.h.

.PHONY: all test test-asan bench demo fuzz clean install
.SECONDARY:

all: $(ALL_LIBS) $(MSCD) $(CLIENT) $(TOOLS) $(PYTHON_PKG)

$(B)/gen/msc.pb-c.c $(B)/gen/msc.pb-c.h: proto/msc.proto
	@mkdir -p $(B)/gen
	protoc-c --proto_path=proto --c_out=$(B)/gen proto/msc.proto

# The viewer's page, from its own files (client/view/embed.sh).
$(B)/gen/view_page.c: client/view/embed.sh $(VIEW_PAGE)
	@mkdir -p $(B)/gen
	sh client/view/embed.sh $(VIEW_PAGE) > $@.tmp && mv $@.tmp $@

$(B)/python/msc/msc_pb2.py: proto/msc.proto
	@mkdir -p $(dir $@)
	protoc --proto_path=proto --python_out=$(dir $@) proto/msc.proto

$(B)/python/msc/_version.py: core/include/msc/msc_version.h
	@mkdir -p $(dir $@)
	echo '"""Generated by make from core/include/msc/msc_version.h."""' > $@.tmp
	echo '__version__ = "$(MSC_VERSION_NUM)"' >> $@.tmp && mv $@.tmp $@

$(B)/python/pyproject.toml: client/python/pyproject.toml core/include/msc/msc_version.h
	@mkdir -p $(dir $@)
	sed 's|@VERSION@|$(MSC_VERSION_NUM)|' $< > $@

$(B)/python/%: client/python/%
	@mkdir -p $(dir $@)
	cp $< $@

# Everything may include the generated header, so generate it first.
GEN_HDR := $(if $(wildcard proto/msc.proto),$(B)/gen/msc.pb-c.h)

# Include folders per object: its library's, by default everything's.
INC = $(ALL_INC)
$(call obj,$(CORE_SRC)): INC = $(CORE_INC)
$(call obj,$(COMMON_SRC)): INC = $(COMMON_INC)
$(call obj,$(PROTO_SRC)): INC = $(PROTO_INC)
$(call obj,$(CLIENT_SRC) client/cli.c): INC = $(CLIENT_INC)
$(call obj,$(SERVER_SRC) server/daemon/main.c): INC = $(SERVER_INC)
$(call obj,$(SYNTH_SRC)): INC = $(SYNTH_INC)

$(B)/obj/%.o: %.c | $(GEN_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(INC) $(CFLAGS) -c $< -o $@

$(B)/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CPPFLAGS) $(INC) $(CXXFLAGS) -c $< -o $@

$(B)/obj/$(B)/gen/%.o: $(B)/gen/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CPPFLAGS) $(INC) $(CFLAGS) -Wno-unused-parameter -c $< -o $@

$(LIB_CORE): $(call obj,$(CORE_SRC))
$(B)/libmsccommon.a: $(call obj,$(COMMON_SRC))
$(B)/libmscproto.a: $(call obj,$(PROTO_SRC))
$(B)/libmscclient.a: $(call obj,$(CLIENT_SRC))
$(B)/libmscd.a: $(call obj,$(SERVER_SRC))
$(B)/libmsc_synth.a: $(call obj,$(SYNTH_SRC))
$(B)/libmsctest.a: $(call obj,$(SUPPORT_SRC))
$(B)/%.a:
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(B)/mscd: $(call obj,server/daemon/main.c) $(PRODUCT_LIBS)
	$(CC) $(CFLAGS) -o $@ $< $(PRODUCT_LIBS) $(LDLIBS)

$(B)/msc-client: $(call obj,client/cli.c) $(PRODUCT_LIBS)
	$(CC) $(CFLAGS) -o $@ $< $(PRODUCT_LIBS) $(LDLIBS)

$(B)/%: $(B)/obj/tools/%.o $(ALL_LIBS)
	$(CC) $(CFLAGS) -o $@ $< $(ALL_LIBS) $(LDLIBS)

$(B)/tests/%: $(B)/obj/tests/%.o $(ALL_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -o $@ $< $(ALL_LIBS) $(TEST_LDLIBS) $(LDLIBS)

# Fails one chosen allocation of libmsc's code at a time (see the test).
$(B)/tests/test_out_of_memory: TEST_LDLIBS += -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc

$(B)/bench/%: $(B)/obj/tests/%.o $(ALL_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -o $@ $< $(ALL_LIBS) $(TEST_LDLIBS) $(LDLIBS)

# Fuzzing: the library and daemon sources again, built by clang with
# libFuzzer's coverage and ASan/UBSan (any UB aborts), apart from the gcc
# objects the product is made of. Everything links with clang++ (OpenMesh).
FUZZ_CC := clang
FUZZ_CXX := clang++
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_CFLAGS := -std=c11 -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer-no-link -pthread -MMD -MP
FUZZ_CXXFLAGS := -std=c++17 -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer-no-link -pthread -MMD -MP \
  $(shell pkg-config --cflags openmesh)
FUZZ_SRC := $(wildcard tests/fuzz/fuzz_*.c)
FUZZ := $(patsubst tests/fuzz/%.c,$(B)/fuzz/%,$(FUZZ_SRC))
FUZZ_LIB := $(B)/fuzz/libmsc-fuzz.a
fuzzobj = $(patsubst %.c,$(B)/fuzz/obj/%.o,$(patsubst %.cpp,$(B)/fuzz/obj/%.o,$(1)))
FUZZ_SECONDS ?= 60

$(B)/fuzz/obj/%.o: %.c | $(GEN_HDR)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CPPFLAGS) $(ALL_INC) $(FUZZ_CFLAGS) -c $< -o $@

$(B)/fuzz/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	$(FUZZ_CXX) $(CPPFLAGS) $(ALL_INC) $(FUZZ_CXXFLAGS) -c $< -o $@

$(FUZZ_LIB): $(call fuzzobj,$(SERVER_SRC) $(PROTO_SRC) $(COMMON_SRC) $(CORE_SRC))
	rm -f $@ && ar rcs $@ $^

$(B)/fuzz/%: $(B)/fuzz/obj/tests/fuzz/%.o $(FUZZ_LIB)
	$(FUZZ_CXX) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $< $(FUZZ_LIB) $(LDLIBS)

# build/mscd: the handlers harness checks uploads with it, as mscd does.
fuzz: all $(FUZZ)
	@bash tests/fuzz/run.sh $(FUZZ_SECONDS) $(FUZZ)

test: all $(TESTS) $(FUZZ)
	@bash tests/run-tests.sh $(TESTS) $(wildcard tests/test_*.sh)

# The unit tests again, every object built apart in build/asan with
# AddressSanitizer and UndefinedBehaviorSanitizer (any report fails the
# test); CI runs them after make test.
ASAN_FLAGS := -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
test-asan:
	@$(MAKE) --no-print-directory B=$(B)/asan OPT="$(ASAN_FLAGS)" \
	  all $(patsubst $(B)/%,$(B)/asan/%,$(TESTS))
	@ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1 \
	  UBSAN_OPTIONS=print_stacktrace=1 \
	  bash tests/run-tests.sh $(patsubst $(B)/%,$(B)/asan/%,$(TESTS))

bench: all $(BENCHES)
	@set -e; for b in $(BENCHES) $(wildcard tests/bench_*.sh); do echo "== $$b"; \
	  case $$b in *.sh) bash $$b ;; *) $$b ;; esac; done

demo: all
	@bash tests/demo.sh

# make install PREFIX=/usr/local DESTDIR=: the two programs, libmsc.a, the
# public headers (core/include/msc/, all of which msc.h includes, so
# <msc/msc.h> works) and msc.pc, filled in from core/msc.pc.in with the
# prefix, the version of msc_version.h and what libmsc links against; and
# the Python package msc where Debian's python3 looks for it under PREFIX
# (lib/pythonX.Y/dist-packages: no pip, so PEP 668 does not stand in the way).
PREFIX ?= /usr/local
DESTDIR ?=
MSC_PUBLIC_HDR := $(wildcard core/include/msc/*.h)
msc_version_part = $(shell sed -n 's/^\#define MSC_VERSION_$(1) \([0-9]*\)$$/\1/p' core/include/msc/msc_version.h)
MSC_VERSION_NUM := $(call msc_version_part,MAJOR).$(call msc_version_part,MINOR).$(call msc_version_part,PATCH)

PY_SITE = $(PREFIX)/lib/python$(shell /usr/bin/python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])')/dist-packages

install: $(MSCD) $(CLIENT) $(LIB_CORE) $(PYTHON_PKG)
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/msc
	install -m 755 $(MSCD) $(CLIENT) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 $(LIB_CORE) $(DESTDIR)$(PREFIX)/lib/
	install -m 644 $(MSC_PUBLIC_HDR) $(DESTDIR)$(PREFIX)/include/msc/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|$(MSC_VERSION_NUM)|' \
	  -e 's|@REQUIRES@|$(CORE_PKGS)|' -e 's|@LIBS@|$(CORE_LIBS)|' \
	  core/msc.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/msc.pc
	install -d $(DESTDIR)$(PY_SITE)/msc
	install -m 644 $(B)/python/msc/*.py $(DESTDIR)$(PY_SITE)/msc/

clean:
	rm -rf $(B)

-include $(shell find $(B)/obj $(B)/fuzz/obj -name '*.d' 2>/dev/null)
