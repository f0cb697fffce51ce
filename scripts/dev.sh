#!/usr/bin/env bash
# Set up everything on a fresh machine and run the main job or the tests.
#   bash scripts/dev.sh main   # build, then the main job
#   bash scripts/dev.sh test   # build, then cargo test + pytest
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
      echo "note: could not install chromium; tests/test_diagnose_report_browser.py will skip" >&2
  fi
  # Release build of the extension, installed editable into the venv.
  VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" "$VENV/bin/maturin" develop --release --locked -q
}

main_job() {
  # Seed 001's comfort study of the reference scooter (Monte Carlo, both amplitude conventions).
  "$VENV/bin/escooter" study --out-dir out
}

tests() {
  # Habits first (fast, and a failure here is cheap to fix): formatting and lints.
  cargo fmt --all --check
  cargo clippy --locked --workspace --all-targets -q -- -D warnings
  # Python: ruff's formatter and linter (rules in pyproject.toml, numpy docstring convention).
  "$VENV/bin/ruff" format --check -q python tests benches scripts
  "$VENV/bin/ruff" check -q python tests benches scripts
  cargo test --locked --all-targets -q
  cargo test --locked --doc -q
  (cd "$ROOT" && "$VENV/bin/python" -m pytest -q tests)
}

case "${1:-}" in
  setup) setup ;;
  main) setup; main_job ;;
  test) setup; tests ;;
  *) echo "usage: bash scripts/dev.sh main|test|setup" >&2; exit 2 ;;
esac
