#!/usr/bin/env bash
# The project's one test command (also what CI runs, via .ci/run).
#
#   ./test.sh        from the repository root (it cd's there itself)
#
# Steps: system packages (only the missing ones) -> cargo fmt --check -> clippy
# -> cargo test --release -> pack the FMUs into fmu/ -> Python venv .venv from
# python/requirements.txt (reinstalled only when that file changes) -> pytest
# tests/python.  Any failing step fails the script.  Idempotent.
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")"
ROOT="$(pwd)"
T_START=$SECONDS

if [ -d "$HOME/.cargo/bin" ]; then
    export PATH="$HOME/.cargo/bin:$PATH"
fi
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
export MPLBACKEND=Agg
export PIP_DISABLE_PIP_VERSION_CHECK=1
export PYTHONDONTWRITEBYTECODE=1

section() {
    printf '\n==================== %s  [%ds] ====================\n' "$*" "$((SECONDS - T_START))"
}

on_exit() {
    local rc=$?
    if [ "$rc" -ne 0 ]; then
        printf '\n!!!!!!!!!!!!!!!!!!!! test.sh FAILED (exit %d) in: %s  [%ds] !!!!!!!!!!!!!!!!!!!!\n' \
            "$rc" "${CURRENT_STEP:-setup}" "$((SECONDS - T_START))"
    fi
}
trap on_exit EXIT

step() {
    CURRENT_STEP="$*"
    section "$*"
}

# ---------------------------------------------------------------------------- system packages
step "system packages"
# package -> a file or command that shows it is there
missing=()
ldconfig -p 2>/dev/null | grep -q 'libtbb\.so\.12' || missing+=(libtbb12)   # ecospy (libecosc.so)
command -v gcc >/dev/null 2>&1 || missing+=(gcc libc6-dev)                  # C header tests
command -v nm >/dev/null 2>&1 || missing+=(binutils)                         # exported-symbol test
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)                   # memcheck of the random-call driver
if [ "${#missing[@]}" -gt 0 ]; then
    echo "installing: ${missing[*]}"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
    echo "all present (libtbb12, gcc, binutils, valgrind)"
fi

# ---------------------------------------------------------------------------- Rust
step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy --all-targets -- -D warnings"
cargo clippy --all-targets -- -D warnings

step "cargo test --release"
cargo test --release

step "valgrind memcheck: the random-call driver on a short sequence"
# No invalid read or write through the C ABI and no definite leak (a short run: memcheck is ~50x
# slower). The driver loads every packed FMU (one copy of the library each) and unloads them at
# the end, so memory a library keeps past its last fmi2FreeInstance shows here as definitely lost.
# "Possibly lost" is the test harness's own thread bookkeeping and is not failed on.
CARGO_TARGET_X86_64_UNKNOWN_LINUX_GNU_RUNNER="valgrind --quiet --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite" \
    RANDOM_CALLS=400 RANDOM_CALLS_MODEL=CvsaDamper RANDOM_CALLS_SECONDS=600 \
    cargo test --release --test fmi_random_calls -- random_call_sequences_keep_every_invariant

step "cargo run --release -- pack"
cargo run --release -- pack
ls -l fmu/*.fmu

# ---------------------------------------------------------------------------- Python
step "python venv (.venv from python/requirements.txt)"
VENV="$ROOT/.venv"
STAMP="$VENV/.requirements.sha256"
PY_BASE="${PYTHON:-python3}"
want="$( (cat python/requirements.txt; "$PY_BASE" -c 'import sys; print(sys.version)') | sha256sum | cut -d' ' -f1)"
if ! "$VENV/bin/python" -c 'import sys' >/dev/null 2>&1; then
    echo "creating $VENV with $("$PY_BASE" --version)"
    rm -rf "$VENV"
    "$PY_BASE" -m venv "$VENV"
fi
if [ "$(cat "$STAMP" 2>/dev/null || true)" != "$want" ]; then
    echo "requirements changed (or new venv): installing"
    rm -f "$STAMP"
    "$VENV/bin/python" -m pip install --quiet --no-input -r python/requirements.txt
    echo "$want" > "$STAMP"
else
    echo "up to date (stamp $STAMP)"
fi

step "pytest tests/python"
mkdir -p results
"$VENV/bin/python" -m pytest tests/python

CURRENT_STEP=""
section "all steps passed in $((SECONDS - T_START)) s"
