#!/usr/bin/env bash
# The Python package `tunnelvis` (crates/python, issue 27): build it once into a virtualenv and
# run its pytest suite (bit for bit against the CLI) and the example notebook. The crate is
# outside the cargo workspace, so `cargo test --workspace` never compiles PyO3; this script is
# the package's own command (CI: a step of .ci/run). It shares the workspace's target/.
#
#   tools/python_test.sh            build, lint, test, run the notebook
#   TUNNELVIS_PYTEST_ARGS="-k grid" tools/python_test.sh
#   TUNNELVIS_CLI=path/to/tunnelvis tools/python_test.sh   (compare with that binary)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
export CARGO_TARGET_DIR="$root/target"
venv="$CARGO_TARGET_DIR/python-venv"
started=$SECONDS

echo "== python: virtualenv $venv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  maturin pytest numpy pillow pandas nbclient nbformat ipykernel

echo "== python: lint the binding crate (outside the workspace's fmt and clippy)"
cargo fmt --manifest-path crates/python/Cargo.toml -- --check
cargo clippy --manifest-path crates/python/Cargo.toml --locked --all-targets -- -D warnings

echo "== python: the CLI the tests compare with"
# The test profile: in CI `cargo test --workspace` has just built it, so this costs nothing.
if [ -z "${TUNNELVIS_CLI:-}" ]; then
  cargo build --locked -p tunnelvis --profile test
  export TUNNELVIS_CLI="$CARGO_TARGET_DIR/debug/tunnelvis"
fi

echo "== python: build and install the package (maturin develop --release)"
(
  cd crates/python
  VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" maturin develop --release --locked --quiet
)

echo "== python: pytest"
# shellcheck disable=SC2086
"$venv/bin/python" -m pytest crates/python/tests -q ${TUNNELVIS_PYTEST_ARGS:-}

echo "== python: the example notebook (executed, so that it cannot rot)"
"$venv/bin/python" - <<'PY'
import nbclient
import nbformat

path = "examples/python_quickstart.ipynb"
notebook = nbformat.read(path, as_version=4)
nbclient.NotebookClient(
    notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": "examples"}}
).execute()
print(f"{path}: {len(notebook.cells)} cells executed")
PY

echo "== python: $((SECONDS - started)) s"
