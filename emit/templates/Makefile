# Builds the mission program emitted by `mforge runtime emit` with nothing but a C++17 compiler:
#   make                              -> ./mission for this machine
#   make CXX=aarch64-linux-gnu-g++    -> ./mission for aarch64 (Debian: g++-aarch64-linux-gnu)
# Extra flags go in CXXFLAGS / LDFLAGS (e.g. LDFLAGS=-static). Changing the compiler or the flags
# rebuilds. -ffp-contract=off keeps aarch64 from fusing multiply-adds, so every platform computes
# the same commands bit for bit.
CXX ?= g++
CXXFLAGS ?=
LDFLAGS ?=
MISSION_FLAGS := -std=c++17 -O2 -fno-exceptions -fno-rtti -ffp-contract=off -Wall -Wextra
SOURCES := main.cpp mission_tables.cpp $(sort $(wildcard runtime/src/*.cpp))
HEADERS := mission_tables.hpp $(sort $(wildcard runtime/include/mforge/runtime/*.hpp runtime/src/*.hpp))
BUILD_LINE := $(CXX) $(MISSION_FLAGS) $(CXXFLAGS) -Iruntime/include -I. $(SOURCES) $(LDFLAGS) -o mission

mission: $(SOURCES) $(HEADERS) build.flags
	$(BUILD_LINE)

# Records the build line; rewritten (forcing a rebuild) only when it changes.
build.flags: FORCE
	@echo '$(BUILD_LINE)' | cmp -s - $@ || echo '$(BUILD_LINE)' > $@

clean:
	rm -f mission build.flags

.PHONY: clean FORCE
FORCE:
