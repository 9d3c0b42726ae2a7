#!/usr/bin/env bash
# Regenerates the lock files from pyproject.toml for Python 3.11 on Linux x86_64 (the CI image),
# every distribution pinned with its hashes:
#   main.lock  the main job's environment: the package's dependencies, the opensim and
#              optimal extras (`reproduce` regenerates the committed renders/ byte for byte under it);
#   test.lock  the test command's environment: the test extra (which includes every other extra),
#              with main.lock as constraints, so the versions both share are the same;
#   uv.lock    uv itself (requirements/uv.in), the installer the README's Quick start uses for
#              the two above.
# The pins already in a lock are kept where they still satisfy pyproject.toml (uv reads the
# output file's pins as preferences); --upgrade-package NAME moves one package, --upgrade all.
# Upgrade = run this, then regenerate the sample (`mtc-mujoco reproduce --out renders --force`
# under the new main.lock) and commit the locks and renders/ together.
# Needs uv (`pip install --require-hashes -r requirements/uv.lock`). Extra arguments go to the
# two package compiles.
set -euo pipefail
cd "$(dirname "$0")/.."
common=(--python-version 3.11 --python-platform x86_64-manylinux_2_28 --generate-hashes
        --no-header --annotation-style line --quiet)
header() {
  local install="pip install --require-hashes -r requirements/$1 && pip install --no-deps -e ."
  [ "$1" = uv.lock ] && install="python3 -m pip install --require-hashes -r requirements/uv.lock"
  printf '# %s\n' \
    "Locked for Python 3.11 on Linux x86_64, with hashes: regenerate with requirements/compile.sh." \
    "Install: $install"
}
compile() {  # compile NAME ARGS...: requirements/NAME from ARGS, its own pins as preferences
  local name=$1 work
  shift
  work=$(mktemp)
  grep -v '^#' "requirements/$name" > "$work" || true
  uv pip compile "$@" "${common[@]}" -o "$work"
  { header "$name"; cat "$work"; } > "requirements/$name"
  rm -f "$work"
}
compile main.lock pyproject.toml --extra opensim --extra optimal "$@"
compile test.lock pyproject.toml --extra test -c requirements/main.lock "$@"
compile uv.lock requirements/uv.in
