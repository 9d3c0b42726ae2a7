"""compare takes one run specification (or its fields) and its options; the choices it makes
itself (engine, pivot, window, Hill curves) are refused before any run, however given."""

from __future__ import annotations

import dataclasses

import pytest

from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.spec import RunSpec
from mtc_mujoco.studies.compare.engines import Comparison, compare
from mtc_mujoco.studies.compare.options import CompareOptions


@pytest.mark.parametrize("spec, fields, named", [
    (None, {"pivot": "ankle"}, "drop pivot"),
    (RunSpec(pivot="ankle"), {}, "drop pivot"),
    (None, {"duration_s": 0.1}, "drop duration_s"),
    (RunSpec(duration_s=0.1), {}, "drop duration_s"),
    (None, {"engine": "opensim"}, "drop engine"),
    (None, {"hill_curves": "degroote2016", "muscle_model": "hill"}, "drop hill_curves"),
    (RunSpec(overrides={"hill_curves": "degroote2016"}), {}, "drop hill_curves"),
])
def test_compares_own_choices_are_refused_however_given(spec, fields, named):
    with pytest.raises(ArgumentError, match=named):
        compare(spec, **fields)


def test_options_and_result_are_frozen():
    assert CompareOptions().opensim is None
    with pytest.raises(ArgumentError, match="unknown argument 'opensm'"):
        CompareOptions().replace(opensm=False)
    comparison = Comparison(rows=[], results={})
    rows, results = comparison  # unpacks as rows, results
    assert (rows, results, comparison.skipped) == ([], {}, None)
    with pytest.raises(dataclasses.FrozenInstanceError):
        comparison.skipped = "x"  # type: ignore[misc]
