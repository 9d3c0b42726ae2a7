"""The lock files satisfy pyproject.toml: every requirement pinned, inside its range, hashed.

`requirements/main.lock` locks the dependencies and the opensim and optimal extras (the main
job), `requirements/test.lock` the test extra, which includes every other extra. Both are
produced by `requirements/compile.sh`; this test fails when pyproject.toml changes without them.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
NAME = canonicalize_name(PROJECT["name"])
# The environment the locks are made for (compile.sh: Python 3.11, Linux x86_64); markers of
# requirements are evaluated in it, so a requirement for another platform is not asked for.
ENVIRONMENT = default_environment() | {
    "python_version": "3.11",
    "python_full_version": "3.11.0",
    "sys_platform": "linux",
    "platform_system": "Linux",
    "platform_machine": "x86_64",
    "os_name": "posix",
    "implementation_name": "cpython",
    "platform_python_implementation": "CPython",
}
LOCKS = {"main.lock": ["opensim", "optimal"], "test.lock": ["test"]}


def read_lock(path: Path) -> dict[str, tuple[Version, list[str]]]:
    """name -> (pinned version, its sha256 hashes), from a `--generate-hashes` lock."""
    text = path.read_text().replace("\\\n", " ")
    pins = {}
    for line in text.splitlines():
        line = line.split(" #")[0].strip()
        if not line or line.startswith("#"):
            continue
        spec, *options = line.split(" --hash=")
        name, sep, version = spec.strip().partition("==")
        assert sep, f"{path.name}: {line!r} is not pinned with =="
        hashes = [h.strip() for h in options]
        pins[canonicalize_name(name)] = (Version(version.strip()), hashes)
    return pins


def requirements(extras: list[str]) -> list[Requirement]:
    """The project's dependencies and the requirements of `extras`, self-references expanded
    (the test extra names `mtc_mujoco[docs,notebook]`)."""
    found, todo, seen = list(map(Requirement, PROJECT["dependencies"])), list(extras), set()
    optional = PROJECT["optional-dependencies"]
    while todo:
        extra = todo.pop()
        if extra in seen:
            continue
        seen.add(extra)
        for text in optional[extra]:
            req = Requirement(text)
            if canonicalize_name(req.name) == NAME:
                todo += sorted(req.extras)
            else:
                found.append(req)
    return found


def extra_requirements(req: Requirement) -> list[Requirement]:
    """What the extras of `req` add (from the installed distribution's metadata, which the test
    environment has: it is installed from test.lock)."""
    from importlib.metadata import distribution

    added = []
    if not req.extras:
        return added
    for text in distribution(req.name).requires or []:
        sub = Requirement(text)
        if sub.marker is None or sub.marker.evaluate(ENVIRONMENT | {"extra": ""}):
            continue  # not an extra's
        if any(sub.marker.evaluate(ENVIRONMENT | {"extra": extra}) for extra in req.extras):
            added.append(sub)
    return added


@pytest.mark.parametrize("lock, extras", LOCKS.items())
def test_lock_pins_every_requirement_inside_its_range(lock, extras):
    pins = read_lock(ROOT / "requirements" / lock)
    checked = 0
    for req in requirements(extras):
        if req.marker is not None and not req.marker.evaluate(ENVIRONMENT):
            continue
        name = canonicalize_name(req.name)
        assert name in pins, f"{lock} lacks {req}; run requirements/compile.sh"
        version, _ = pins[name]
        assert req.specifier.contains(version, prereleases=True), (
            f"{lock} pins {name}=={version}, outside pyproject.toml's {req}; "
            "run requirements/compile.sh"
        )
        for sub in extra_requirements(req):  # dask[distributed]: distributed is locked too
            sub_name = canonicalize_name(sub.name)
            assert sub_name in pins, f"{lock} lacks {sub} (from {req})"
            assert sub.specifier.contains(pins[sub_name][0], prereleases=True), (lock, sub)
        checked += 1
    assert checked >= len(PROJECT["dependencies"])


@pytest.mark.parametrize("lock", LOCKS)
def test_every_pin_has_sha256_hashes(lock):
    pins = read_lock(ROOT / "requirements" / lock)
    assert pins
    for name, (version, hashes) in pins.items():
        assert hashes, f"{lock}: {name}=={version} has no hash (pip --require-hashes refuses it)"
        assert all(re.fullmatch(r"sha256:[0-9a-f]{64}", h) for h in hashes), (name, hashes)


def test_every_extra_is_covered_by_a_lock():
    # Each extra's requirements are all pinned, inside their ranges, in one of the locks (the
    # test extra lists dask's and warp's packages itself, so test.lock covers those extras).
    locks = [read_lock(ROOT / "requirements" / name) for name in LOCKS]

    def satisfied(req: Requirement, pins) -> bool:
        pin = pins.get(canonicalize_name(req.name))
        return pin is not None and req.specifier.contains(pin[0], prereleases=True)

    for extra in PROJECT["optional-dependencies"]:
        reqs = [r for r in requirements([extra]) if r.marker is None
                or r.marker.evaluate(ENVIRONMENT)]
        assert any(all(satisfied(r, pins) for r in reqs) for pins in locks), extra


def test_shared_pins_are_the_same_in_both_locks():
    # test.lock is compiled with main.lock as constraints: the tests run the sample's versions.
    main, test = (read_lock(ROOT / "requirements" / name) for name in LOCKS)
    assert set(main) <= set(test)
    for name, (version, hashes) in main.items():
        assert test[name] == (version, hashes), name


def test_quick_start_installs_from_the_locks():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"^#+\s*quick\s*start.*?```[^\n]*\n(.*?)```", text, re.I | re.M | re.S)
    lines = [line for line in block.group(1).splitlines() if line.strip()]
    assert len(lines) == 2  # .ci/run runs the second
    for line, lock in zip(lines, LOCKS, strict=True):
        # the lock's install, hashes required (its bytecode compiled at install)
        assert re.search(rf"--require-hashes (--compile-bytecode )?-r requirements/{lock}",
                         line), line
        # The package itself from the checkout, its dependencies only from the lock above.
        assert re.search(r"install -q (--python \S+ )?--no-deps -e \.", line), line
