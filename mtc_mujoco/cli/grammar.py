"""Command-line options built from an options class (`core.options.Options`): one field, one
option, so a default and its meaning are written once, in the class.

`add_options(parser, SomeOptions)` adds an option per field: its flag (the field's ``flag``,
else ``--field-name``), its help (the field's doc and default), ``choices`` and
``metavar`` from the field, and its kind from the field's annotation:

- ``bool`` (or ``bool | None``): a ``--name/--no-name`` flag (`run_args.add_flag`);
- ``int``, ``float``, ``str``, ``Path`` (each maybe ``| None``): one value of that type;
- ``tuple[X, ...]`` (maybe ``| None``): one or more values, the option repeatable
  (``--plot a b``, ``--plot a --plot b``), given as a tuple;
- any of them listed in ``parse``: one text, handed to its function by `options_from_args`
  (e.g. comma-separated steps: ``parse={"timesteps": parse_timesteps}``), so that a bad text
  is refused by the study's own one-line message rather than by argparse.

Every option's parser default is None, so an option not given leaves its field to the class
(the one place its default is written); the help states that default. A field with no default
is a required option; a field declared with ``cli=False`` gets none.
Each option's ``dest`` is the field's name, so the API's ``<field>`` in a message is rendered
as the option (`main.option_names`). The handler then calls `options_from_args(args,
SomeOptions)` for the options object. This module imports nothing heavy: it runs when the
parser is built.
"""

from __future__ import annotations

import argparse
import dataclasses
import types
import typing
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from mtc_mujoco.cli.run_args import add_flag
from mtc_mujoco.core.options import Options

OptionsT = TypeVar("OptionsT", bound=Options)

_BINDINGS = "options_bindings"  # the namespace entry holding each class's `_Binding`
_SCALARS: dict[type, Callable[[str], Any]] = {int: int, float: float, str: str, Path: Path}


@dataclass(frozen=True)
class _Binding:
    """Which fields of one options class a parser offers, and the text parsers among them."""

    fields: tuple[str, ...]
    parse: Mapping[str, Callable[[str], Any]]


def _flag(name: str, metadata: Mapping[str, Any]) -> str:
    return metadata.get("flag") or "--" + name.replace("_", "-")


def _kind(annotation: Any) -> tuple[Any, bool]:
    """(the annotation without ``| None``, whether it is a tuple of values)."""
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        inner = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(inner) != 1:
            raise TypeError(f"{annotation} is not an option's type (one type, maybe | None)")
        annotation = inner[0]
    if typing.get_origin(annotation) is tuple:
        return typing.get_args(annotation)[0], True
    return annotation, False


def _as_text(value: Any) -> Any:
    """A sequence default as the comma-separated text its option takes."""
    if isinstance(value, tuple | list):
        return ",".join(str(v) for v in value)
    return value


def _default(field: dataclasses.Field) -> Any:
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return dataclasses.MISSING


def _shown(default: Any, kind: Any, flag: str, parsed: bool) -> str:
    """The default as the help states it: as typed (values of a tuple apart, a parsed
    sequence comma-separated, a flag as the option that gives it)."""
    if kind is bool and not parsed:
        return flag if default else "--no-" + flag[2:]
    if isinstance(default, tuple | list):
        return _as_text(default) if parsed else " ".join(str(v) for v in default)
    return str(default)


def _help(doc: str, default: Any, kind: Any, flag: str, many: bool, parsed: bool) -> str:
    """The field's doc, ``repeatable`` for a tuple's option, and the class's default unless
    the doc states it; escaped for argparse's %-formatting."""
    text = f"{doc}, repeatable" if many and not parsed else doc
    if default is not None and default is not dataclasses.MISSING and "default" not in doc:
        text += f" (default: {_shown(default, kind, flag, parsed)})"
    return text.replace("%", "%%")


def _add_one(parser: argparse.ArgumentParser, field: dataclasses.Field, annotation: Any,
             parsed: bool) -> None:
    """The option of one field (see the module doc)."""
    meta = field.metadata
    doc = meta.get("doc", "")
    if not doc:
        raise TypeError(f"{field.name} has no doc; an option's help is its field's doc")
    flag, default = _flag(field.name, meta), _default(field)
    kind, many = (str, False) if parsed else _kind(annotation)
    text = _help(doc, default, kind, flag, many, parsed)
    if kind is bool and not parsed:
        add_flag(parser, flag, text, default=None, dest=field.name)
        return
    # absent: None, and the class's default holds (`options_from_args`)
    kwargs: dict[str, Any] = {"dest": field.name, "help": text, "default": None}
    if default is dataclasses.MISSING:
        kwargs["required"] = True
    if not parsed:
        if kind not in _SCALARS:
            raise TypeError(f"{field.name}: {annotation} is not an option's type; give it a "
                            "parse function")
        kwargs["type"] = _SCALARS[kind]
        if many:  # --x a b and --x a --x b alike
            kwargs.update(nargs="+", action="extend")
    for key in ("choices", "metavar"):
        if meta.get(key) is not None:
            kwargs[key] = meta[key]
    parser.add_argument(flag, **kwargs)


def _hint(options: type[Options], name: str) -> Any:
    """The annotation of one field, evaluated in its class's module: only the fields offered
    are read, so a field typed by a name its module imports for type checkers alone (RunSpec's
    ``params``) is never evaluated."""
    klass = next(k for k in options.__mro__ if name in vars(k).get("__annotations__", {}))
    holder = type(klass.__name__, (), {"__annotations__": {name: klass.__annotations__[name]},
                                       "__module__": klass.__module__})
    return typing.get_type_hints(holder)[name]


def add_options(parser: argparse.ArgumentParser, options: type[Options], *,
                fields: Iterable[str] | None = None, exclude: Iterable[str] = (),
                parse: Mapping[str, Callable[[str], Any]] | None = None) -> None:
    """Add an option to ``parser`` for each command-line field of ``options`` (all those not
    declared ``cli=False``, or only ``fields``; less ``exclude``), as the module doc says;
    ``parse`` names the fields read as one text and the function that reads it."""
    parse = dict(parse or {})
    by_name = {f.name: f for f in dataclasses.fields(options)}  # type: ignore[arg-type]
    wanted = list(fields) if fields is not None else [
        name for name, f in by_name.items() if f.metadata.get("cli", True)]
    unknown = sorted((set(wanted) | set(parse)) - set(by_name))
    if unknown:
        raise TypeError(f"{options.__name__} has no field {unknown[0]!r}")
    chosen = tuple(name for name in wanted if name not in set(exclude))
    for name in chosen:
        _add_one(parser, by_name[name], _hint(options, name), name in parse)
    bindings = dict(parser.get_default(_BINDINGS) or {})
    bindings[options] = _Binding(chosen, {k: v for k, v in parse.items() if k in chosen})
    parser.set_defaults(**{_BINDINGS: bindings})


def comma_separated(text: str) -> tuple[str, ...]:
    """``a,b,c`` as its items, blanks dropped (a study refuses an empty list in its own words);
    a `parse` function of `add_options`."""
    return tuple(item.strip() for item in text.split(",") if item.strip())


def options_from_args(args: argparse.Namespace, options: type[OptionsT],
                      **given: Any) -> OptionsT:
    """The ``options`` object of the parsed ``args``: the fields `add_options` added for it
    (texts read by their parse functions, sequences as tuples; an option not given keeps the
    field's default), with ``given`` fields set by the handler itself;
    the other fields keep their defaults."""
    binding: _Binding = getattr(args, _BINDINGS, {}).get(options, _Binding((), {}))
    values: dict[str, Any] = {}
    for name in binding.fields:
        value = getattr(args, name)
        if value is None:  # not given: the field's default
            continue
        if name in binding.parse and isinstance(value, str):
            value = binding.parse[name](value)
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    return options.make(**{**values, **given})
