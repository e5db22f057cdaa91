#!/usr/bin/env bash
# The main job of `make demo`.  Edit the commands below; the Makefile only
# installs the package and runs this script with AMPT pointing at the venv.
set -euo pipefail
cd "$(dirname "$0")/.."
AMPT="${AMPT:-.venv/bin/ampt}"

run() { echo "\$ ampt $*"; "$AMPT" "$@"; echo; }

run --version
run --help
run config check configs/dextar.toml
