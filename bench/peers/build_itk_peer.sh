#!/usr/bin/env bash
# Builds the ITK detection peer (bench/peers/itk_segment.cpp, standalone CMake
# project bench/peers/CMakeLists.txt) and prints the path of the binary as the
# last line of stdout. The binary is cached: it is rebuilt only when the
# sources, the ITK version or the compiler change (a stamp of their checksums).
#
# usage: build_itk_peer.sh [DIR]
#   DIR: build folder; default $ITK_PEER_DIR, else $WORK/itk-peer, else
#        /tmp/tomodem-itk-peer. Set ITK_PEER_DIR to keep the cache across
#        `./tomodem bench` runs (each gets a fresh $WORK).
# Exits 3 with a clear message when ITK (Debian: libinsighttoolkit5-dev) is
# missing, 1 when the build fails. Compiles with -j${ITK_PEER_JOBS:-2}, -O2.
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
dir="${1:-${ITK_PEER_DIR:-${WORK:+$WORK/itk-peer}}}"
dir="${dir:-/tmp/tomodem-itk-peer}"
itk_config=""
for c in /usr/lib/cmake/ITK-*/ITKConfig.cmake /usr/lib/*/cmake/ITK-*/ITKConfig.cmake /usr/local/lib/cmake/ITK-*/ITKConfig.cmake; do
  [[ -f "$c" ]] && itk_config="$c" && break
done
if [[ -z "$itk_config" && -z "${ITK_DIR:-}" ]]; then
  echo "build_itk_peer: ITK not found (no ITKConfig.cmake); install it with: apt-get install libinsighttoolkit5-dev" >&2
  exit 3
fi
itk_dir="${ITK_DIR:-$(dirname "$itk_config")}"
command -v cmake >/dev/null || { echo "build_itk_peer: cmake not found" >&2; exit 3; }
mkdir -p "$dir"
bin="$dir/itk_segment"
stamp="$(cat "$src/itk_segment.cpp" "$src/CMakeLists.txt" | sha256sum | cut -c1-16) $itk_dir $(c++ --version 2>/dev/null | head -1)"
if [[ -x "$bin" && -f "$dir/stamp" && "$(cat "$dir/stamp")" == "$stamp" ]]; then
  echo "build_itk_peer: cached $bin" >&2
  echo "$bin"
  exit 0
fi
rm -f "$dir/stamp"
echo "build_itk_peer: building the ITK peer in $dir (ITK from $itk_dir; a few minutes) ..." >&2
start=$(date +%s)
if ! cmake -S "$src" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DITK_DIR="$itk_dir" >"$dir/configure.log" 2>&1; then
  tail -20 "$dir/configure.log" >&2
  echo "build_itk_peer: configure failed (log: $dir/configure.log)" >&2
  exit 1
fi
if ! nice cmake --build "$dir" -j"${ITK_PEER_JOBS:-2}" >"$dir/build.log" 2>&1; then
  tail -30 "$dir/build.log" >&2
  echo "build_itk_peer: build failed (log: $dir/build.log)" >&2
  exit 1
fi
echo "$stamp" >"$dir/stamp"
echo "build_itk_peer: built $bin in $(( $(date +%s) - start )) s" >&2
echo "$bin"
