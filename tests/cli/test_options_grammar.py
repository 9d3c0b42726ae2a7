"""Command-line options built from an options class (`cli.grammar`): one field, one option, so
a default and its help are the class's; and every study command's options are built that way."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import pytest

from mtc_mujoco.cli.grammar import add_options, comma_separated, options_from_args
from mtc_mujoco.cli.main import build_parser
from mtc_mujoco.cli.run_args import Parser
from mtc_mujoco.core.errors import ArgumentError
from mtc_mujoco.core.options import Options, option


@dataclass(frozen=True, kw_only=True)
class Example(Options):
    """Every kind of field the helper reads."""

    count: int = option(3, "how many")
    scale: float | None = option(None, "a scale")
    name: str = option("a", "a name", choices=("a", "b"))
    folder: Path = option(Path("out"), "a folder", flag="--dir")
    fast: bool = option(False, "go fast")
    tags: tuple[str, ...] = option(("x", "y"), "tags", metavar="TAG")
    steps: tuple[float, ...] = option((0.5, 0.25), "steps, comma-separated")
    hidden: int = option(7, "not on the command line", cli=False)


def _steps(text: str) -> tuple[float, ...]:
    if not text.strip():
        raise ArgumentError("<steps> is empty")
    return tuple(float(v) for v in text.split(","))


def _parser() -> argparse.ArgumentParser:
    parser = Parser(prog="example")
    add_options(parser, Example, parse={"steps": _steps})
    return parser


def _options(*argv: str) -> Example:
    return options_from_args(_parser().parse_args(list(argv)), Example)


def test_no_option_given_is_the_class_defaults():
    assert _options() == Example()


def test_each_kind_of_field_is_read():
    got = _options("--count", "5", "--scale", "2.5", "--name", "b", "--dir", "there", "--fast",
                   "--tags", "p", "q", "--tags", "r", "--steps", "1,2")
    assert got == Example(count=5, scale=2.5, name="b", folder=Path("there"), fast=True,
                          tags=("p", "q", "r"), steps=(1.0, 2.0))
    assert _options("--fast", "--no-fast").fast is False


def test_help_is_the_field_doc_and_the_default_is_the_fields():
    text = _parser().format_help()
    for doc in ("how many", "a scale", "go fast", "steps, comma-separated"):
        assert doc in text
    assert "not on the command line" not in text and "--hidden" not in text
    assert "(default: 3)" in text and "tags, repeatable (default: x y)" in text
    assert "(default: 0.5,0.25)" in text


def test_choices_flag_and_parse_errors():
    parser = _parser()
    with pytest.raises(SystemExit):
        parser.parse_args(["--name", "c"])  # a choice argparse refuses
    with pytest.raises(ArgumentError, match="^steps is empty"):
        options_from_args(parser.parse_args(["--steps", " "]), Example)
    assert "--dir" in parser.format_help() and "--folder" not in parser.format_help()


def test_only_some_fields_and_given_values():
    parser = Parser(prog="example")
    add_options(parser, Example, fields=("count",))
    args = parser.parse_args(["--count", "9"])
    assert options_from_args(args, Example, fast=True) == Example(count=9, fast=True)
    with pytest.raises(SystemExit):
        parser.parse_args(["--fast"])


def test_a_field_without_doc_or_type_is_refused_when_the_parser_is_built():
    @dataclass(frozen=True, kw_only=True)
    class Undocumented(Options):
        count: int = option(3)

    @dataclass(frozen=True, kw_only=True)
    class Untyped(Options):
        pair: tuple[int, int] | str = option("1x2", "a pair or text")

    with pytest.raises(TypeError, match="no doc"):
        add_options(Parser(prog="x"), Undocumented)
    with pytest.raises(TypeError, match="not an option's type"):
        add_options(Parser(prog="x"), Untyped)
    with pytest.raises(TypeError, match="no field 'nope'"):
        add_options(Parser(prog="x"), Example, fields=("nope",))


def test_comma_separated_drops_blanks():
    assert comma_separated(" a, b,,c ") == ("a", "b", "c")
    assert comma_separated(",") == ()


@pytest.fixture(scope="module")
def parser() -> argparse.ArgumentParser:
    return build_parser()


def _sub(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices[name]


@pytest.mark.parametrize("command, argv, options_class", [
    ("sweep", ["--out", "x"], "mtc_mujoco.studies.sweep.options:SweepOptions"),
    ("sensitivity", ["--out", "x"],
     "mtc_mujoco.studies.sensitivity.options:SensitivityOptions"),
    ("timestep-study", [], "mtc_mujoco.studies.steps.options:TimestepStudyOptions"),
    ("integrator-study", [], "mtc_mujoco.studies.steps.options:IntegratorStudyOptions"),
    ("hill-step-study", [], "mtc_mujoco.studies.steps.options:HillStepStudyOptions"),
    ("bench", [], "mtc_mujoco.studies.bench.options:BenchOptions"),
    ("render", [], "mtc_mujoco.outputs.clip_options:ClipOptions"),
    ("view", [], "mtc_mujoco.outputs.clip_options:ViewOptions"),
])
def test_a_study_commands_defaults_are_its_options_classs(parser, command, argv,
                                                          options_class):
    import importlib

    module, name = options_class.split(":")
    cls = getattr(importlib.import_module(module), name)
    args = parser.parse_args([command, *argv])
    assert options_from_args(args, cls) == cls()
    help_text = " ".join(_sub(parser, command).format_help().split())
    for field in cls.field_names():
        doc = cls.doc(field)
        if doc and cls.__dataclass_fields__[field].metadata.get("cli", True):
            assert " ".join(doc.split())[:40] in help_text, (command, field)


def test_every_command_has_one_handler(parser):
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in action.choices.items():
        assert callable(sub.get_default("handler")), name
