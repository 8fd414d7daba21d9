#!/usr/bin/env bash
# OMSimulator 2.1.3 (OpenModelica's FMI 2.0 / SSP co-simulation tool) for the tests (issue 24).
#
#   tools/omsimulator.sh            install it if needed (`make omsimulator`); print its bin directory
#   tools/omsimulator.sh --find     only look (tests/python/test_omsimulator.py): print the bin
#                                   directory, or one line saying why there is none, and exit 1
#
# Where it looks, in order:
# - OMSIMULATOR (a user's own installation: the directory holding the OMSimulator executable, or
#   the executable itself): only checked, never installed into;
# - the cache, ${XDG_CACHE_HOME:-~/.cache}/waverider/omsimulator-2.1.3 (outside the work tree, so
#   `make clean` keeps it, every clone shares it and a second `make omsimulator` costs nothing).
# Installing: the prebuilt tree ../shared/tools/omsimulator/omsimulator-2.1.3-x86_64-linux.tar.xz
# is unpacked into the cache; where that build does not run (it wants Debian 12's libstdc++ and
# libicu72), ../shared/tools/omsimulator/build.sh builds the same release from its source tarball
# (offline, about 7 minutes on 2 cores, needs cmake). The tree is prepared beside the cache and
# renamed into place at the end, so an interrupted or concurrent run never leaves half a tree.
set -euo pipefail
VERSION=v2.1.3
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SHARED=${OMSIMULATOR_SHARED:-$ROOT/../shared/tools/omsimulator}
CACHE=${XDG_CACHE_HOME:-$HOME/.cache}/waverider/omsimulator-2.1.3
FIND=false
[ "${1:-}" = "--find" ] && FIND=true

runs() { # runs EXE: the executable answers --version with this release
    "$1" --version 2>/dev/null | grep -q "OMSimulator $VERSION"
}

if [ -n "${OMSIMULATOR:-}" ]; then
    exe=$OMSIMULATOR
    [ -d "$exe" ] && exe=$exe/OMSimulator
    if ! "$exe" --version >/dev/null 2>&1; then
        echo "OMSIMULATOR=$OMSIMULATOR: no runnable OMSimulator there (give the directory holding the OMSimulator executable)"
        exit 1
    fi
    runs "$exe" || echo "note: $exe is $("$exe" --version 2>&1 | head -1), not $VERSION, which the tests were written against" >&2
    dirname "$exe"
    exit 0
fi

if runs "$CACHE/bin/OMSimulator"; then
    echo "$CACHE/bin"
    exit 0
fi

if $FIND; then
    echo "OMSimulator $VERSION not found: run 'make omsimulator' (needs $SHARED) or set OMSIMULATOR=/path/to/bin"
    exit 1
fi
if [ ! -d "$SHARED" ]; then
    echo "no OMSimulator to install: $SHARED does not exist (set OMSIMULATOR=/path/to/bin for your own)" >&2
    exit 1
fi

mkdir -p "$(dirname "$CACHE")"
WORK=$(mktemp -d "$CACHE.tmp.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
tar -xJf "$SHARED/omsimulator-2.1.3-x86_64-linux.tar.xz" -C "$WORK"
tree=$WORK/omsimulator-2.1.3-x86_64-linux
if ! runs "$tree/bin/OMSimulator"; then
    echo "the prebuilt OMSimulator does not run here ($("$tree/bin/OMSimulator" --version 2>&1 | head -1)); building it from source" >&2
    rm -rf "$tree"
    bash "$SHARED/build.sh" "$tree" >&2
fi
runs "$tree/bin/OMSimulator" || { echo "OMSimulator $VERSION does not run after unpacking/building it" >&2; exit 1; }
rm -rf "$CACHE"
mv -T "$tree" "$CACHE" 2>/dev/null || runs "$CACHE/bin/OMSimulator" # a concurrent run may have won
echo "$CACHE/bin"
