"""Options objects: the choices of a run or a study in one frozen dataclass, where they default.

A field is declared with `option(default, doc)`; its documentation is the help text of the
command-line option built from it (`cli.grammar`), so a default and what it means are written
once. `Options.split` sorts a call's keyword arguments between an options class and the rest,
which is how every entry takes one options object or its fields as keywords. This module
imports nothing heavy: building ``--help`` reads these classes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, ClassVar, TypeVar

from mtc_mujoco.core.errors import ArgumentError

T = TypeVar("T", bound="Options")


def option(default: Any = dataclasses.MISSING, doc: str = "", *, flag: str | None = None,
           metavar: str | None = None, choices: tuple[str, ...] | None = None,
           cli: bool = True, default_factory: Any = dataclasses.MISSING) -> Any:
    """A field of an options class: its default, what it means (``doc``, the --help text), and
    how the command line spells it (``flag``, default ``--field-name``; ``cli`` False: not an
    option of its own; ``choices``, ``metavar``)."""
    metadata = {"doc": doc, "flag": flag, "metavar": metavar, "choices": choices, "cli": cli}
    if default_factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


class Options:
    """The base of every options class (a frozen, keyword-only dataclass of `option` fields)."""

    # what the options are for, in refusals ("the fit's options")
    what: ClassVar[str] = "options"

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """The fields, in declaration order."""
        names = _FIELD_NAMES.get(cls)
        if names is None:  # a dataclass's fields are fixed once the class is made
            names = _FIELD_NAMES[cls] = tuple(
                f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]
        return names

    @classmethod
    def doc(cls, name: str) -> str:
        """The documentation of field ``name`` (its --help text)."""
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            if f.name == name:
                return str(f.metadata.get("doc", ""))
        raise KeyError(name)

    @classmethod
    def default(cls, name: str) -> Any:
        """The default of field ``name`` (the one place it is written)."""
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            if f.name == name:
                if f.default is not dataclasses.MISSING:
                    return f.default
                if f.default_factory is not dataclasses.MISSING:
                    return f.default_factory()
                raise KeyError(f"{name} has no default")
        raise KeyError(name)

    @classmethod
    def split(cls, fields: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        """``fields`` as (those of this class, the rest)."""
        names = set(cls.field_names())
        mine = {k: v for k, v in fields.items() if k in names}
        return mine, {k: v for k, v in fields.items() if k not in names}

    @classmethod
    def make(cls: type[T], given: T | None = None, **fields: Any) -> T:
        """``given`` (or the defaults) with ``fields`` changed; an unknown name is refused."""
        base = given if given is not None else cls()
        if not isinstance(base, cls):
            raise ArgumentError(f"<options> must be a {cls.__name__}, got {type(base).__name__}")
        return base.replace(**fields) if fields else base

    def replace(self: T, **changes: Any) -> T:
        """A copy with some fields changed; an unknown name is refused, naming the valid ones."""
        unknown = sorted(set(changes) - set(self.field_names()))
        if unknown:
            raise ArgumentError(
                f"unknown argument {unknown[0]!r} of the {self.what}; valid names: "
                f"{', '.join(self.field_names())}"
            )
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    def as_dict(self) -> dict[str, Any]:
        """Every field and its value, in declaration order (as files record them)."""
        return {name: getattr(self, name) for name in self.field_names()}
