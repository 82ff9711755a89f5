#!/usr/bin/env bash
# ./build.sh          install what is missing, build every FMU and the wheel build/dist/deasim-*.whl
# ./build.sh demo     ... then run the seed's work cycle and write figures to out/demo/
# ./build.sh test     ... then run every test (C unit tests, FMU tests, harness tests)
# ./build.sh test-fast ... then the C unit tests and the unit-level FMU tests (about 30 s)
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
# SUNDIALS is compiled from its source (below); DEA_SUNDIALS=debian links
# Debian's libsundials-dev instead (native only), the documented fallback
if [ "${DEA_SUNDIALS:-source}" = debian ]; then
    { [ -f /usr/include/cvode/cvode.h ] && compgen -G "/usr/lib/*/libsundials_cvode.a" >/dev/null; } || need_apt+=(libsundials-dev)
else
    command -v xz >/dev/null 2>&1 || need_apt+=(xz-utils)
    # every FMU file carries Windows x86_64 and (FMI 3) Linux aarch64 binaries
    command -v x86_64-w64-mingw32-gcc >/dev/null 2>&1 || need_apt+=(mingw-w64)
    command -v aarch64-linux-gnu-gcc >/dev/null 2>&1 || need_apt+=(gcc-aarch64-linux-gnu libc6-dev-arm64-cross)
fi
command -v python3 >/dev/null 2>&1 || need_apt+=(python3)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need_apt+=(python3-venv)
# the report page of `deasim paper` is checked in a real browser when tests run
if [ "${1:-build}" = test ]; then
    command -v chromium >/dev/null 2>&1 || need_apt+=(chromium)
fi
if [ "${1:-build}" = test ] || [ "${1:-build}" = test-fast ]; then
    # each platform's binary runs in a test: Windows under wine64, aarch64 under qemu
    if [ "${DEA_SUNDIALS:-source}" != debian ]; then
        command -v wine64 >/dev/null 2>&1 || [ -x /usr/lib/wine/wine64 ] || need_apt+=(wine64)
        command -v qemu-aarch64 >/dev/null 2>&1 || need_apt+=(qemu-user)
    fi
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

# -- SUNDIALS from its source, once per target ------------------------------------
# Debian's source package of SUNDIALS (deb-src), its tarball pinned by checksum;
# the CVODE subset compiled Release (-O2), static, position-independent, with
# floating-point contraction off (no FMA: the same results on every target),
# cached under build/sundials/TARGET and rebuilt only when the version or the
# flags change.
SUNDIALS_VERSION=6.4.1
SUNDIALS_TARBALL=sundials_6.4.1+dfsg1.orig.tar.xz
SUNDIALS_SHA256=c61157f1d4be06c704bea40cb131eb63ba2dada161989071604d0a0959cdf04a
SUNDIALS_FLAGS="-O2 -ffp-contract=off"
sundials_source() {
    local dir=build/sources tarball=build/sources/$SUNDIALS_TARBALL
    mkdir -p "$dir"
    if [ ! -f "$tarball" ]; then
        if ! grep -rqs "^Types:.*deb-src\|^deb-src " /etc/apt/sources.list /etc/apt/sources.list.d/; then
            [ "$(id -u)" -eq 0 ] || { say "run as root to add Debian's deb-src entry for SUNDIALS' source"; exit 1; }
            sed 's/^Types: deb$/Types: deb-src/' /etc/apt/sources.list.d/debian.sources >/etc/apt/sources.list.d/deasim-src.sources
        fi
        { apt-get update && (cd "$dir" && apt-get source --download-only sundials); } \
            >"$LOGS/sundials-source.log" 2>&1 || fail_with_log "apt-get source sundials (expected $SUNDIALS_TARBALL, sha256 $SUNDIALS_SHA256)" "$LOGS/sundials-source.log"
    fi
    if [ "$(sha256sum "$tarball" 2>/dev/null | cut -d' ' -f1)" != "$SUNDIALS_SHA256" ]; then
        say "FAILED: $tarball is missing or not the expected one: expected $SUNDIALS_TARBALL with sha256 $SUNDIALS_SHA256"
        exit 1
    fi
    if [ ! -f "$dir/sundials-$SUNDIALS_VERSION/.extracted" ]; then
        rm -rf "$dir/sundials-$SUNDIALS_VERSION"
        tar -xf "$tarball" -C "$dir" && touch "$dir/sundials-$SUNDIALS_VERSION/.extracted"
    fi
}
build_sundials() { # target [toolchain-file]
    local target=$1 toolchain=${2:-} dir=build/sundials/$1
    local want
    want=$(printf '%s %s %s %s' "$SUNDIALS_SHA256" "$SUNDIALS_FLAGS" "$toolchain" \
        "$( [ -n "$toolchain" ] && sha256sum "$toolchain")" | sha256sum | cut -d' ' -f1)
    [ "$(cat "$dir/.stamp" 2>/dev/null)" = "$want" ] && return 0
    say "building SUNDIALS $SUNDIALS_VERSION (CVODE) for $target"
    rm -rf "$dir"
    { cmake -S "build/sources/sundials-$SUNDIALS_VERSION" -B "$dir/build" ${toolchain:+-DCMAKE_TOOLCHAIN_FILE="$ROOT/$toolchain"} \
        -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_FLAGS_RELEASE="$SUNDIALS_FLAGS" -DBUILD_SHARED_LIBS=OFF \
        -DBUILD_STATIC_LIBS=ON -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DBUILD_CVODE=ON -DBUILD_ARKODE=OFF \
        -DBUILD_CVODES=OFF -DBUILD_IDA=OFF -DBUILD_IDAS=OFF -DBUILD_KINSOL=OFF -DEXAMPLES_ENABLE_C=OFF \
        -DEXAMPLES_INSTALL=OFF -DBUILD_TESTING=OFF -DCMAKE_INSTALL_PREFIX="$ROOT/$dir/install" \
        && cmake --build "$dir/build" -j "$(nproc)" && cmake --install "$dir/build"; } >"$LOGS/sundials-$target.log" 2>&1 \
        || fail_with_log "building SUNDIALS for $target" "$LOGS/sundials-$target.log"
    rm -rf "$dir/build"
    echo "$want" >"$dir/.stamp"
}
CROSS_TARGETS=()
if [ "${DEA_SUNDIALS:-source}" = debian ]; then
    NATIVE_SUNDIALS=()
else
    sundials_source
    build_sundials x86_64-linux
    build_sundials x86_64-windows cmake/toolchain-x86_64-w64-mingw32.cmake
    build_sundials aarch64-linux cmake/toolchain-aarch64-linux-gnu.cmake
    NATIVE_SUNDIALS=(-DSUNDIALS_ROOT="$ROOT/build/sundials/x86_64-linux/install"
                     -DDEA_SUNDIALS_LICENSE="$ROOT/build/sources/sundials-$SUNDIALS_VERSION/LICENSE"
                     -DDEA_SUNDIALS_SOURCE_DIR="$ROOT/build/sources/sundials-$SUNDIALS_VERSION")
    # build dir, toolchain, FMI 2 platform, FMI 3 platform, binary extension
    CROSS_TARGETS=("build-x86_64-windows cmake/toolchain-x86_64-w64-mingw32.cmake win64 x86_64-windows .dll"
                   "build-aarch64-linux cmake/toolchain-aarch64-linux-gnu.cmake - aarch64-linux .so")
fi

# -- the FMUs ---------------------------------------------------------------------
FMI_HEADERS=$("$PY" -c 'import fmu_manipulation_toolbox, pathlib; print(pathlib.Path(fmu_manipulation_toolbox.__file__).parent / "resources" / "fmi")')
configure() { # build-dir extra-cmake-args...
    local dir=$1; shift
    local args="$* -DFMI_HEADERS_DIR=$FMI_HEADERS"
    if [ "$(cat "$dir/.configured" 2>/dev/null)" != "$args" ]; then
        cmake -S . -B "$dir" -DFMI_HEADERS_DIR="$FMI_HEADERS" "$@" >"$LOGS/$(basename "$dir")-configure.log" 2>&1 \
            || fail_with_log "cmake configure ($dir)" "$LOGS/$(basename "$dir")-configure.log"
        echo "$args" >"$dir/.configured"
    fi
}
build_dir() { # build-dir [target]
    local dir=$1
    cmake --build "$dir" -j "$(nproc)" ${2:+--target "$2"} >"$LOGS/$(basename "$dir")-build.log" 2>&1 \
        || fail_with_log "cmake build ($dir)" "$LOGS/$(basename "$dir")-build.log"
}
configure_and_build() { # build-dir extra-cmake-args...
    local dir=$1; shift
    configure "$dir" "$@"
    build_dir "$dir"
}
before=$(stat -c %Y build/ConstantForceDEA.fmu 2>/dev/null || echo none)
EXTRA=""
for t in "${CROSS_TARGETS[@]}"; do
    read -r dir _ p2 p3 ext <<<"$t"
    EXTRA="$EXTRA;$ROOT/$dir;$p2;$p3;$ext"
done
configure build "${NATIVE_SUNDIALS[@]}" -DDEA_EXTRA_BINARIES="${EXTRA#;}"
# the interface tokens first: each cross build compiles them into its binaries
build_dir build generated
for t in "${CROSS_TARGETS[@]}"; do
    read -r dir toolchain p2 p3 ext <<<"$t"
    target=${dir#build-}
    configure_and_build "$dir" -DCMAKE_TOOLCHAIN_FILE="$ROOT/$toolchain" -DDEA_CROSS=ON \
        -DDEA_GENERATED_DIR="$ROOT/build/generated" -DSUNDIALS_ROOT="$ROOT/build/sundials/$target/install"
done
build_dir build
after=$(stat -c %Y build/ConstantForceDEA.fmu 2>/dev/null || echo none)
[ "$before" = "$after" ] || say "built build/ConstantForceDEA.fmu and the other FMUs"

# -- the Python package: the FMUs as its data, and the wheel ---------------------
# install -C leaves an unchanged file (and its time) alone, so nothing below
# runs again when nothing changed
DATA=python/deasim/data
for f in build/*.fmu build/models.txt build/bench_dostep build/libdeafilm.so; do install -C -m "$([ -x "$f" ] && echo 755 || echo 644)" "$f" "$DATA/"; done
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
    configure_and_build build-asan "${NATIVE_SUNDIALS[@]}" -DDEA_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug
    tests_started=$SECONDS
    say "== C unit tests (ctest)"
    (cd build && ctest --output-on-failure)
    say "== C unit tests under AddressSanitizer + UBSan (ctest)"
    (cd build-asan && ctest --output-on-failure)
    say "== FMU and harness tests (pytest, $(nproc) workers)"
    "$PY" -m pytest -q -n "$(nproc)" --dist loadgroup -p no:cacheprovider --durations=15 tests/python
    say "== FMI tests against the FMU built with AddressSanitizer + UBSan (pytest)"
    # the sanitizer runtime must come first in a Python process; CPython's own
    # allocations are not ours to leak-check (the C stress test does that)
    LD_PRELOAD="$(cc -print-file-name=libasan.so)" \
        ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        DEASIM_FMU="$ROOT/build-asan/ConstantForceDEA.fmu" DEASIM_LOAD_FMU="$ROOT/build-asan/ConstantForceDEA_Load.fmu" \
        "$PY" -m pytest -q -n "$(nproc)" -p no:cacheprovider \
            -k "not self_contained and not validates_has_every and not tolerance_scale_of_tight_runs" \
        tests/python/test_fmi_behaviour.py tests/python/test_bad_inputs.py tests/python/test_accuracy.py \
        tests/python/test_instances.py tests/python/test_never_nan.py \
        tests/python/test_one_core_four_interfaces.py tests/python/test_load_fmu.py \
        tests/python/test_call_table.py tests/python/test_bounded_work.py tests/python/test_stepping_past_the_step_end.py
    say "== every test passed: $((SECONDS - tests_started)) s after set-up ($SECONDS s in all)"
    ;;
test-fast)
    # the edit loop: the C unit tests and the unit-level FMI tests (the standard's
    # call tables, the package, bad values, behaviour, accuracy, the platforms)
    say "== C unit tests (ctest)"
    (cd build && ctest --output-on-failure)
    say "== unit-level FMU tests (pytest, $(nproc) workers)"
    "$PY" -m pytest -q -n "$(nproc)" -p no:cacheprovider -k "not random_call_sequences and not self_contained" \
        tests/python/test_call_table.py tests/python/test_fmu_package.py tests/python/test_bad_inputs.py \
        tests/python/test_fmi_behaviour.py tests/python/test_profiles.py tests/python/test_seed_equations.py \
        tests/python/test_twin.py tests/python/test_accuracy.py \
        tests/python/test_platforms.py
    ;;
bench)
    command -v valgrind >/dev/null 2>&1 || { say "installing valgrind (callgrind counts the instructions)";
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends valgrind >"$LOGS/apt-valgrind.log" 2>&1 \
            || fail_with_log "apt-get install valgrind" "$LOGS/apt-valgrind.log"; }
    "$PY" -m deasim bench --fit
    say "== stock fmpy: Model Exchange against Co-Simulation over the ME test's matrix (FMI 2)"
    "$PY" bench/fmpy_model_exchange.py --fmi 2
    say "== stock fmpy: the global error per unit of tolerance, Model Exchange and Co-Simulation (FMI 2)"
    "$PY" bench/model_exchange_global_error.py
    ;;
*)
    say "usage: $0 [build|demo|test|test-fast|bench]"; exit 2
    ;;
esac
