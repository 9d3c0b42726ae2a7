"""MkDocs hooks: the reference pages' generated parts, made from the package at build time.

A page asks for a part with a line ``<!-- generated: NAME -->``; `on_page_markdown` replaces it
with the Markdown `PARTS[NAME]` makes. The parts come from the code they describe, so the pages
cannot fall behind it:

- ``cli``: every subcommand's ``--help``, from `mtc_mujoco.cli.main.build_parser`;
- ``summary-schema``: every `summary.json` key with its unit and meaning (`SUMMARY_SCHEMA`);
- ``timeseries-columns``: the time-series columns (`core.schema.COLUMN_SCHEMA`);
- ``sensitivity-columns``: `sensitivity.csv`'s columns per method;
- ``muscle-analysis``: how OpenSim's MuscleAnalysis outputs read against the time-series columns
  (`core.schema.MUSCLE_ANALYSIS_READINGS`);
- ``api-names``: the names of `mtc_mujoco.__all__`, each linked to its entry on the API page;
- ``presets``: every named parameter set's values, each with its source (`core.presets`);
- ``architecture``: every module of the package by layer, with the first sentence of its
  docstring (read from the source, nothing imported);
- ``extras``: the optional extras of `pyproject.toml`, each with what it adds
  (`[tool.mtc_mujoco.extras]`) and its packages;
- ``sample TITLE``: the section TITLE of the committed sample's `renders/report.md` or
  `renders/reproduction.md`, as `reproduce` wrote it (its figure links pointed at renders/).

`on_files` adds the committed sample's figures and clip (`renders/`) to the site, so the pages
show them by a relative link (``../renders/NAME.png``) without copies under docs/.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
MARKER = re.compile(r"^<!-- generated: ([a-z-]+)(?: (.+?))? -->$", re.M)
SAMPLE_SUFFIXES = (".png", ".svg", ".gif")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse keeps its subcommands here only
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def cli_reference() -> str:
    """Each subcommand's help text (what it does, then its --help) under its own heading."""
    from mtc_mujoco.cli.main import build_parser

    parser = build_parser()
    parser.formatter_class = _wide_formatter
    helps = {}
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
    parts = ["## mtc-mujoco", "", "```text", _help(parser), "```", ""]
    for name, sub in _subparsers(parser).items():
        sub.formatter_class = _wide_formatter
        parts += [f"## {name}", "", (helps.get(name) or "").rstrip(".") + ".", ""]
        parts += ["```text", _help(sub), "```", ""]
    return "\n".join(parts)


def _wide_formatter(prog: str) -> argparse.HelpFormatter:
    # A fixed width, so the page does not depend on the terminal the build ran in.
    return argparse.HelpFormatter(prog, width=100, max_help_position=32)


def _help(parser: argparse.ArgumentParser) -> str:
    return parser.format_help().rstrip()


def summary_schema() -> str:
    """A table of every summary key: name, unit, meaning, which runs report it."""
    from mtc_mujoco.core.schema import GROUPS, SUMMARY_SCHEMA

    lines = ["| key | unit | meaning | reported by |", "|---|---|---|---|"]
    for key in SUMMARY_SCHEMA:
        lines.append(f"| `{key.name}` | {key.unit or '–'} | {_cell(key.meaning)} | "
                     f"{GROUPS[key.group]} |")
    return "\n".join(lines)


def timeseries_columns() -> str:
    """A table of the time-series columns: name, unit, meaning, which runs write it."""
    from mtc_mujoco.core.schema import COLUMN_SCHEMA

    lines = ["| column | unit | meaning | written by |", "|---|---|---|---|"]
    for column in COLUMN_SCHEMA:
        lines.append(f"| `{column.name}` | {column.unit or '–'} | {_cell(column.meaning)} | "
                     f"{column.written_by} |")
    return "\n".join(lines)


def muscle_analysis() -> str:
    """How each output of OpenSim's MuscleAnalysis reads against the package's columns."""
    from mtc_mujoco.core.schema import MUSCLE_ANALYSIS_READINGS

    symbols = {"cos_alpha": "cos α", "l_opt_m": "l_opt", "v_max_m_per_s": "v_max l_opt"}
    lines = ["| MuscleAnalysis output | the package's column | reads as |", "|---|---|---|"]
    for reading in MUSCLE_ANALYSIS_READINGS:
        if reading.column:
            name = reading.factor.removeprefix("1/")
            factor = "" if name == "1" else f" {'/' if name != reading.factor else '·'} "
            factor += symbols.get(name, "")
            column = f"`{reading.column}` = `{reading.output}`{factor}"
        else:
            column = "–"
        lines.append(f"| `{reading.output}` | {column} | {_cell(reading.meaning)} |")
    return "\n".join(lines)


def sensitivity_columns() -> str:
    """`sensitivity.csv`'s columns for each method."""
    from mtc_mujoco.studies.sensitivity.analysis import COLUMNS

    lines = ["| method | columns |", "|---|---|"]
    for method, columns in COLUMNS.items():
        cells = ", ".join(f"`{c}`" for c in ("output", "parameter", *columns))
        lines.append(f"| `{method}` | {cells} |")
    return "\n".join(lines)


def api_names() -> str:
    """Every public name, linked to its entry below (mkdocstrings' anchors)."""
    import mtc_mujoco

    names = sorted(mtc_mujoco.__all__, key=str.lower)
    return ", ".join(f"[`{n}`](#mtc_mujoco.{n})" for n in names)


def sample_section(title: str, depth: int) -> str:
    """The section headed ``## TITLE`` of renders/report.md or renders/reproduction.md, without
    its heading, links to the sample's files made relative to a page `depth` folders down."""
    for name in ("report.md", "reproduction.md"):
        text = (ROOT / "renders" / name).read_text()
        found = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
        if found:
            prefix = "../" * depth + "renders/"
            body = re.sub(r"\]\(([\w.-]+\.(?:png|svg|gif))\)", rf"]({prefix}\1)", found.group(1))
            return body.strip()
    raise KeyError(f"no section {title!r} in renders/report.md or renders/reproduction.md")


def preset_table() -> str:
    """Every preset's values (those it sets, and those it keeps on purpose), each with its
    source."""
    from mtc_mujoco.core.parameters import Parameters
    from mtc_mujoco.core.presets import presets

    lines = ["| preset | field | value | source |", "|---|---|---|---|"]
    for preset in presets(Parameters()).values():
        if not preset.values:
            lines.append(f"| `{preset.name}` | every field | the defaults | {preset.summary} |")
        for kind, values in (("", preset.values), (" (kept)", preset.kept)):
            for v in values:
                value = f"{v.value:.6g}" if isinstance(v.value, float) else v.value
                lines.append(f"| `{preset.name}` | `{v.field}`{kind} | {value} | "
                             f"{_cell(v.source)} |")
    return "\n".join(lines)


# The layers from the top down, as `pyproject.toml`'s import-linter contract orders them
LAYERS = ("cli", "outputs", "studies", "engines", "bondgraph", "core")


def _first_sentence(path: Path) -> str:
    """The first sentence of a module's docstring (its first paragraph up to a full stop)."""
    import ast

    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    paragraph = " ".join(doc.split("\n\n")[0].split())
    found = re.match(r"(.+?\.)(\s|$)", paragraph)
    return (found.group(1) if found else paragraph).rstrip(".")


def architecture() -> str:
    """Every module of the package, by layer (top down) and folder, with what it holds."""
    package = ROOT / "mtc_mujoco"
    lines = ["| layer | package | module | what it holds |", "|---|---|---|---|"]
    for layer in ("(package)", *LAYERS):
        base = package if layer == "(package)" else package / layer
        paths = sorted(base.glob("*.py")) if layer == "(package)" else sorted(
            base.rglob("*.py"), key=lambda p: (p.parent != base, p.parent, p.name))
        shown_layer = layer if layer == "(package)" else f"`{layer}/`"
        last = None
        for path in paths:
            folder = path.parent.relative_to(base).as_posix()
            cell = f"`{folder}/`" if folder != "." and folder != last else ""
            lines.append(f"| {shown_layer} | {cell} | `{path.name}` | "
                         f"{_cell(_first_sentence(path))} |")
            shown_layer, last = "", folder
    return "\n".join(lines)


def extras() -> str:
    """The optional extras: what each adds, and its packages (pyproject.toml)."""
    import tomllib

    pyproject = tomllib.loads((ROOT / "pyproject.toml").read_text())
    described = pyproject["tool"]["mtc_mujoco"]["extras"]
    lines = ["| extra | what it adds | packages |", "|---|---|---|"]
    for name, packages in pyproject["project"]["optional-dependencies"].items():
        cells = ", ".join(f"`{p}`" for p in packages)
        lines.append(f"| `{name}` | {_cell(described[name])} | {cells} |")
    return "\n".join(lines)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


PARTS = {
    "cli": cli_reference,
    "summary-schema": summary_schema,
    "timeseries-columns": timeseries_columns,
    "sensitivity-columns": sensitivity_columns,
    "muscle-analysis": muscle_analysis,
    "api-names": api_names,
    "presets": preset_table,
    "architecture": architecture,
    "extras": extras,
}


def on_page_markdown(markdown: str, page, config, files) -> str:
    """Replace each ``<!-- generated: NAME -->`` line by its part; an unknown NAME fails."""

    def part(match: re.Match) -> str:
        name, argument = match.groups()
        if name == "sample":
            return sample_section(argument, page.file.src_uri.count("/"))
        if name not in PARTS or argument:
            raise KeyError(f"{page.file.src_path}: no generated part {match.group(0)!r}")
        return PARTS[name]()

    return MARKER.sub(part, markdown)


def on_files(files, config):
    """The committed sample's figures and clip, served at renders/ beside the pages."""
    for path in sorted((ROOT / "renders").iterdir()):
        if path.suffix in SAMPLE_SUFFIXES:
            files.append(File(f"renders/{path.name}", str(ROOT), config["site_dir"],
                              config["use_directory_urls"]))
    return files
