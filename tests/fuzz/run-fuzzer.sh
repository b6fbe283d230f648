#!/usr/bin/env bash
# Fuzzes the scene parser (tests/fuzz/scene_fuzzer.cpp) with libFuzzer under AddressSanitizer and
# UndefinedBehaviorSanitizer, built by Debian's clang from the scene and geometry sources.
#
#   run-fuzzer.sh BUILD_DIR [SECONDS]    build (if a source changed) and fuzz for SECONDS (default 45)
#   run-fuzzer.sh BUILD_DIR --build-only
#
# BUILD_DIR keeps the objects and the binary (rebuilt only when a source is newer), the corpus (grown
# across runs, seeded from the repository's scene files), the sandbox folder the parser may read mesh
# files from, and the reproducers of findings. Exits non-zero on a finding and prints the reproducer;
# `BUILD_DIR/scene_fuzzer /absolute/path/REPRODUCER` runs it again (the fuzzer works in its sandbox
# folder, so give it absolute paths; add -minimize_crash=1 -exact_artifact_path=/absolute/OUT to shrink it).
# Needs the Debian packages clang and libclang-rt-14-dev (tools/install-deps installs them).
set -euo pipefail

if (($# < 1 || $# > 2)); then
  echo "usage: $0 BUILD_DIR [SECONDS | --build-only]" >&2
  exit 2
fi
build=$(mkdir -p "$1" && cd "$1" && pwd)
seconds=${2:-45}
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cxx=${SILODEM_FUZZ_CXX:-clang++}
jobs=${SILODEM_FUZZ_JOBS:-2}
if ! command -v "$cxx" >/dev/null; then
  echo "run-fuzzer: $cxx not found; install the Debian packages 'clang' and 'libclang-rt-14-dev' (tools/install-deps does)" >&2
  exit 2
fi

# --- build --------------------------------------------------------------------------------------
# toml++'s internal debug assertions are off, as in the Release build: "[" then a newline trips one
# (toml++ 3.3's parse_key) although toml++ goes on to report the syntax error properly.
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       "-DTOML_ASSERT(expr)=((void)0)" -I"$repo/include" -I/usr/include/eigen3)
sources=("$repo"/src/core/*.cpp "$repo"/src/scene/*.cpp "$repo"/src/geometry/*.cpp "$repo/tests/fuzz/scene_fuzzer.cpp")
headers=("$repo"/include/silodem/*/*.hpp "$repo"/src/scene/*.hpp "$0")
mkdir -p "$build/obj"
# Any header (or this script, which holds the flags) newer than an object rebuilds it.
newest_header=$(ls -t "${headers[@]}" | head -n 1)
stale=()
objects=()  # of today's sources only: objects of sources since removed are not linked
for src in "${sources[@]}"; do
  rel=${src#"$repo"/}
  obj="$build/obj/${rel//\//_}.o"
  objects+=("$obj")
  if [[ ! -e $obj || $src -nt $obj || $newest_header -nt $obj ]]; then stale+=("$src"); fi
done
if ((${#stale[@]})); then
  echo "run-fuzzer: compiling ${#stale[@]} source(s) with $cxx"
  export cxx repo build
  export flags_text="${flags[*]}"
  # Largest first (parse.cpp takes a third of the time), so that the jobs finish together.
  ls -S -- "${stale[@]}" | xargs -d '\n' -P "$jobs" -n 1 bash -c '
    rel=${1#"$repo"/}
    exec $cxx $flags_text -c "$1" -o "$build/obj/${rel//\//_}.o"' compile
fi
binary="$build/scene_fuzzer"
relink=0
[[ -e $binary ]] || relink=1
for obj in "${objects[@]}"; do [[ $obj -nt $binary ]] && relink=1; done
if ((relink)); then
  echo "run-fuzzer: linking $binary"
  $cxx "${flags[@]}" "${objects[@]}" -o "$binary"
fi
[[ $seconds == --build-only ]] && exit 0

# --- corpus, dictionary, sandbox ------------------------------------------------------------------
seeds="$build/seeds"
rm -rf "$seeds"
# The corpus grows with each run; past 4000 inputs it starts again from the seeds, so that a run's
# start-up (every input is run once) stays short.
if [[ -d $build/corpus ]] && (($(find "$build/corpus" -type f | wc -l) > 4000)); then rm -rf "$build/corpus"; fi
mkdir -p "$seeds" "$build/corpus" "$build/findings" "$build/sandbox"
n=0
while IFS= read -r -d '' scene; do
  cp "$scene" "$seeds/$(printf '%03d' $((n++)))-$(basename "$scene")"
done < <(find "$repo/jobs" "$repo/tests" -name '*.toml' -print0 | sort -z)
cp "$repo"/tests/data/*.stl "$build/sandbox/"
# Meshes: one from the sandbox, one carried by the input after "#STL" (fuzz.stl, see scene_fuzzer.cpp).
mesh_head='[simulation]
dt = 1e-6
domain = { min = [-1, -1, -1], max = [1, 1, 1] }
[[material]]
name = "steel"
density = 7800
youngs_modulus = 2.1e11
poisson_ratio = 0.3
[[contact]]
between = ["steel", "steel"]
normal = "hertz"
'
printf '%s[[mesh]]\nname = "floor"\nfile = "square_fan.stl"\nmaterial = "steel"\nscale = 2\n[[stage]]\ncreate = { particles = [ { position = [0, 0, 0.5], radius = 0.01, material = "steel" } ] }\n[[stage]]\nrun = 0.001\n' \
  "$mesh_head" >"$seeds/mesh-file.toml"
{
  printf '%s[[mesh]]\nname = "m"\nfile = "fuzz.stl"\nmaterial = "steel"\n#STL\n' "$mesh_head"
  cat "$repo/tests/data/square_split.stl"
} >"$seeds/mesh-inline.toml"
# The words the parser knows (keys, choices): quoted identifiers in its sources.
dict="$build/scene.dict"
grep -ohE '"[a-z_][a-z0-9_]{1,30}"' "$repo"/src/scene/*.cpp | sort -u >"$dict"
printf '"[[stage]]"\n"[[mesh]]"\n"[simulation]"\n"[[material]]"\n"[[contact]]"\n"[[wall]]"\n"[silo]"\n"[output]"\n"\\x0a#STL\\x0a"\n' >>"$dict"

# --- fuzz -----------------------------------------------------------------------------------------
started="$build/.started"
touch "$started"
echo "run-fuzzer: fuzzing for ${seconds} s (corpus $build/corpus, seeds $seeds)"
status=0
SILODEM_FUZZ_SANDBOX="$build/sandbox" "$binary" "$build/corpus" "$seeds" -dict="$dict" \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 \
  -artifact_prefix="$build/findings/" >"$build/fuzz.log" 2>&1 || status=$?
tail -n 30 "$build/fuzz.log"
if ((status != 0)); then
  echo "run-fuzzer: FINDING (libFuzzer exit status $status); full log: $build/fuzz.log" >&2
  found=0
  for f in "$build"/findings/*; do
    if [[ -f $f && $f -nt $started ]]; then
      echo "run-fuzzer: reproducer: $f  (run again: $binary $f)" >&2
      found=1
    fi
  done
  ((found)) || echo "run-fuzzer: no reproducer file was written; see the log" >&2
  exit 1
fi
echo "run-fuzzer: no finding"
