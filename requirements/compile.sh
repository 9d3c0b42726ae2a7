#!/usr/bin/env bash
# Regenerates the two lock files from pyproject.toml for Python 3.11 on Linux x86_64 (the CI
# image), every distribution pinned with its hashes:
#   main.lock  the main job's environment: the package's dependencies, the opensim and
#              optimal extras (`reproduce` regenerates the committed renders/ byte for byte under it);
#   test.lock  the test command's environment: the test extra (which includes every other extra),
#              with main.lock as constraints, so the versions both share are the same.
# Upgrade = run this, then regenerate the sample (`mtc-mujoco reproduce --out renders --force`
# under the new main.lock) and commit the locks and renders/ together.
# Needs uv (`pip install uv`). Extra arguments go to both compiles (e.g. --upgrade-package mujoco).
set -euo pipefail
cd "$(dirname "$0")/.."
common=(--python-version 3.11 --python-platform x86_64-manylinux_2_28 --generate-hashes
        --no-header --annotation-style line "$@")
header() {
  printf '# %s\n' \
    "Locked for Python 3.11 on Linux x86_64, with hashes: regenerate with requirements/compile.sh." \
    "Install: pip install --require-hashes -r requirements/$1 && pip install --no-deps -e ."
}
{ header main.lock; uv pip compile pyproject.toml --extra opensim --extra optimal "${common[@]}"; } \
  > requirements/main.lock.new
mv requirements/main.lock.new requirements/main.lock
{ header test.lock; uv pip compile pyproject.toml --extra test -c requirements/main.lock \
    "${common[@]}"; } > requirements/test.lock.new
mv requirements/test.lock.new requirements/test.lock
