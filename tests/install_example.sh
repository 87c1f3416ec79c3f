#!/bin/bash
# The installed package builds the C++ example from an empty directory, and it runs: cmake
# --install BUILD into a temporary prefix, examples/cpp configured with find_package(fiberflow)
# only, built, run; its checksum equals the CLI's for the same 40 steps. Also: pkg-config.
set -euo pipefail
BUILD=$1
SRC=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$BUILD" --prefix "$T/prefix" >"$T/install.log"
cp -r "$SRC/examples/cpp" "$T/src"
cmake -S "$T/src" -B "$T/build" -DCMAKE_PREFIX_PATH="$T/prefix" -DCMAKE_BUILD_TYPE=Release >"$T/configure.log"
cmake --build "$T/build" -j2 >"$T/build.log"
(cd "$T" && "$T/build/torus_volumes") | tee "$T/run.log"
printf 'grid = 32\nsteps = 40\n' >"$T/torus.toml"
"$T/prefix/bin/fiberflow" run "$T/torus.toml" --quiet --out "$T/cli"
want=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['state_checksum'])" "$T/cli/summary.json")
grep -q "state checksum $want" "$T/run.log" || { echo "example's checksum is not the CLI's ($want)"; exit 1; }
# the same example through pkg-config alone (its prefix is where the .pc file is)
pc=$(PKG_CONFIG_PATH="$T/prefix/lib/pkgconfig" pkg-config --cflags --libs fiberflow)
g++ -std=c++17 -O2 "$SRC/examples/cpp/torus_volumes.cpp" -o "$T/pc_example" $pc
(cd "$T" && "$T/pc_example") | grep -q "state checksum $want" || { echo "pkg-config build differs"; exit 1; }
echo "installed package: example built (CMake and pkg-config) and ran, checksum $want as the CLI's"
