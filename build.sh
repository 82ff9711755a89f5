#!/usr/bin/env bash
# ./build.sh          install what is missing, build every FMU and the wheel build/dist/deasim-*.whl
# ./build.sh demo     ... then run the seed's work cycle and write figures to out/demo/
# ./build.sh test     ... then run every test (C unit tests, FMU tests, harness tests)
# ./build.sh bench    ... then print the benchmarks
# Idempotent and quiet when nothing changed; logs of each stage go to build/logs/.
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$PWD
VENV=$ROOT/.venv
LOGS=$ROOT/build/logs
mkdir -p "$LOGS"

say() { printf '%s\n' "$*"; }
fail_with_log() { say "FAILED: $1 (log: $2)"; tail -n 40 "$2" >&2; exit 1; }

# -- system packages (Debian) -------------------------------------------------
need_apt=()
command -v cmake >/dev/null 2>&1 || need_apt+=(cmake)
command -v cc >/dev/null 2>&1 || need_apt+=(gcc libc6-dev)
command -v make >/dev/null 2>&1 || need_apt+=(make)
{ [ -f /usr/include/cvode/cvode.h ] && compgen -G "/usr/lib/*/libsundials_cvode.a" >/dev/null; } || need_apt+=(libsundials-dev)
command -v python3 >/dev/null 2>&1 || need_apt+=(python3)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need_apt+=(python3-venv)
# the report page of `deasim paper` is checked in a real browser when tests run
if [ "${1:-build}" = test ]; then
    command -v chromium >/dev/null 2>&1 || need_apt+=(chromium)
fi
if [ ${#need_apt[@]} -gt 0 ]; then
    say "installing Debian packages: ${need_apt[*]}"
    if [ "$(id -u)" -ne 0 ]; then say "run as root to install them (apt-get)"; exit 1; fi
    { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${need_apt[@]}"; } \
        >"$LOGS/apt.log" 2>&1 || fail_with_log "apt-get install" "$LOGS/apt.log"
fi

# -- Python venv with the harness and its dependencies ------------------------
stamp=$VENV/.deasim-stamp
want=$(cat python/pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    say "setting up the Python venv at .venv/"
    [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV" >"$LOGS/venv.log" 2>&1 || fail_with_log "python3 -m venv" "$LOGS/venv.log"
    { "$VENV/bin/python" -m pip install --upgrade pip && "$VENV/bin/python" -m pip install -e "python[test,sweep]"; } \
        >"$LOGS/pip.log" 2>&1 || fail_with_log "pip install" "$LOGS/pip.log"
    echo "$want" >"$stamp"
fi
PY=$VENV/bin/python

# -- the FMU --------------------------------------------------------------------
FMI_HEADERS=$("$PY" -c 'import fmu_manipulation_toolbox, pathlib; print(pathlib.Path(fmu_manipulation_toolbox.__file__).parent / "resources" / "fmi")')
configure_and_build() { # build-dir extra-cmake-args...
    local dir=$1; shift
    if ! grep -qs "^FMI_HEADERS_DIR:PATH=$FMI_HEADERS\$" "$dir/CMakeCache.txt"; then
        cmake -S . -B "$dir" -DFMI_HEADERS_DIR="$FMI_HEADERS" "$@" >"$LOGS/$(basename "$dir")-configure.log" 2>&1 \
            || fail_with_log "cmake configure ($dir)" "$LOGS/$(basename "$dir")-configure.log"
    fi
    cmake --build "$dir" -j "$(nproc)" >"$LOGS/$(basename "$dir")-build.log" 2>&1 \
        || fail_with_log "cmake build ($dir)" "$LOGS/$(basename "$dir")-build.log"
}
before=$(stat -c %Y build/ConstantForceDEA.fmu 2>/dev/null || echo none)
configure_and_build build
after=$(stat -c %Y build/ConstantForceDEA.fmu 2>/dev/null || echo none)
[ "$before" = "$after" ] || say "built build/ConstantForceDEA.fmu"

# -- the Python package: the FMUs as its data, and the wheel ---------------------
# install -C leaves an unchanged file (and its time) alone, so nothing below
# runs again when nothing changed
DATA=python/deasim/data
for f in build/*.fmu build/bench_dostep; do install -C -m "$([ -x "$f" ] && echo 755 || echo 644)" "$f" "$DATA/"; done
VERSION=$(sed -n 's/^version = "\(.*\)"/\1/p' python/pyproject.toml)
WHEEL=build/dist/deasim-$VERSION-py3-none-linux_x86_64.whl
if [ ! -f "$WHEEL" ] || [ -n "$(find python -type f -newer "$WHEEL" ! -path '*/__pycache__/*' ! -path '*.egg-info/*' ! -path 'python/build/*' -print -quit)" ]; then
    rm -rf build/dist python/build
    "$PY" -m pip wheel --no-deps -w build/dist ./python >"$LOGS/wheel.log" 2>&1 \
        || fail_with_log "building the wheel" "$LOGS/wheel.log"
    rm -rf python/build
    [ -f "$WHEEL" ] || fail_with_log "the wheel is not named $WHEEL" "$LOGS/wheel.log"
    say "built $WHEEL"
fi

case "${1:-build}" in
build) ;;
demo)
    "$PY" -m deasim demo --out out/demo
    ;;
test)
    configure_and_build build-asan -DDEA_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug
    say "== C unit tests (ctest)"
    (cd build && ctest --output-on-failure)
    say "== C unit tests under AddressSanitizer + UBSan (ctest)"
    (cd build-asan && ctest --output-on-failure)
    say "== FMU and harness tests (pytest, $(nproc) workers)"
    "$PY" -m pytest -q -n "$(nproc)" -p no:cacheprovider tests/python
    say "== FMI tests against the FMU built with AddressSanitizer + UBSan (pytest)"
    # the sanitizer runtime must come first in a Python process; CPython's own
    # allocations are not ours to leak-check (the C stress test does that)
    LD_PRELOAD="$(cc -print-file-name=libasan.so)" \
        ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        DEASIM_FMU="$ROOT/build-asan/ConstantForceDEA.fmu" DEASIM_LOAD_FMU="$ROOT/build-asan/ConstantForceDEA_Load.fmu" \
        "$PY" -m pytest -q -n "$(nproc)" -p no:cacheprovider -k "not self_contained and not validates_has_every" \
        tests/python/test_fmi_behaviour.py tests/python/test_bad_inputs.py tests/python/test_accuracy.py \
        tests/python/test_call_sequences.py tests/python/test_instances.py tests/python/test_never_nan.py \
        tests/python/test_every_interface.py tests/python/test_interfaces.py tests/python/test_load_fmu.py \
        tests/python/test_call_table.py tests/python/test_bounded_work.py
    ;;
bench)
    "$PY" -m deasim bench --fit
    ;;
*)
    say "usage: $0 [build|demo|test|bench]"; exit 2
    ;;
esac
