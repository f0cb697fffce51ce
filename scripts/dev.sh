#!/usr/bin/env bash
# Set up everything on a fresh machine and run the main job or the tests.
#   bash scripts/dev.sh main   # build, then the main job
#   bash scripts/dev.sh test   # build, then lints, cargo test and every pytest tier (what CI runs)
#   bash scripts/dev.sh check  # no setup: lints, cargo test and the unit tier (the inner loop)
#   bash scripts/dev.sh setup  # build only
# Idempotent: the virtual environment (.venv) and the Rust build are reused.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
VENV="$ROOT/.venv"
PY=${PYTHON:-python3}

setup() {
  if ! command -v cargo >/dev/null 2>&1; then
    echo "cargo not found: this project needs a Rust toolchain (rustup)" >&2
    exit 1
  fi
  if [ ! -x "$VENV/bin/python" ]; then
    "$PY" -m venv "$VENV"
  fi
  # Pinned tools and test dependencies; quiet unless something changes.
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r requirements-dev.txt
  # The diagnosis report is checked as a person sees it, in headless Chromium (Debian's package);
  # without it that one test skips and says so.
  if ! command -v chromium >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    (apt-get install -y -q chromium >/dev/null 2>&1 || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium >/dev/null 2>&1; }) ||
      echo "note: could not install chromium; tests/validation/test_diagnose_report_browser.py will skip" >&2
  fi
  # Release build of the extension, installed editable into the venv.
  VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" "$VENV/bin/maturin" develop --release --locked -q
}

main_job() {
  # Seed 001's comfort study of the reference scooter (Monte Carlo, both amplitude conventions).
  "$VENV/bin/escooter" study --out-dir out
}

lint() {
  # Habits first (fast, and a failure here is cheap to fix): formatting and lints.
  cargo fmt --all --check
  cargo clippy --locked --workspace --all-targets -q -- -D warnings
  # Python: ruff's formatter and linter (rules in pyproject.toml, numpy docstring convention).
  "$VENV/bin/ruff" format --check -q python tests benches scripts
  "$VENV/bin/ruff" check -q python tests benches scripts
}

pytest_run() {
  # pytest, where collecting no test (its exit status 5) is a failure like any other.
  local rc=0
  "$VENV/bin/python" -m pytest "$@" || rc=$?
  if [ "$rc" = 5 ]; then
    echo "pytest $*: no test was collected" >&2
  fi
  return "$rc"
}

extension_current() {
  # The inner loop tests the extension that is built: rebuild it (quick profile: thin LTO, parallel
  # code generation) when a Rust source or manifest is newer than it, so it never tests stale code.
  local so
  so=$(ls python/escooter_rs/_core*.so 2>/dev/null | head -n 1 || true)
  if [ -z "$so" ]; then
    echo "no built extension in python/escooter_rs: run 'bash scripts/dev.sh setup' once" >&2
    exit 1
  fi
  local newer
  newer=$(find rust Cargo.toml Cargo.lock -type f \( -name '*.rs' -o -name 'Cargo.*' \) -newer "$so" -print -quit)
  if [ -n "$newer" ]; then
    echo "check: $newer is newer than the extension; rebuilding it with the quick profile" >&2
    VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" "$VENV/bin/maturin" develop --profile quick --locked -q
  fi
}

check() {
  # The inner loop on what is built (no setup, no install): lints, the Rust tests, the unit tier.
  if [ ! -x "$VENV/bin/python" ]; then
    echo "no virtual environment in .venv: run 'bash scripts/dev.sh setup' once" >&2
    exit 1
  fi
  extension_current
  lint
  cargo test --locked --all-targets -q
  # Two pytest workers: most unit tests are single-threaded Python and numpy.
  pytest_run -q -n 2 -m unit --durations=15 tests/unit
}

tests() {
  lint
  cargo test --locked --all-targets -q
  cargo test --locked --doc -q
  # Every tier (unit, validation, benchmark) in one run; the summary has a line per tier.
  pytest_run -q --durations=30 tests
}

case "${1:-}" in
  setup) setup ;;
  main) setup; main_job ;;
  test) setup; tests ;;
  check) check ;;
  *) echo "usage: bash scripts/dev.sh main|test|check|setup" >&2; exit 2 ;;
esac
