"""The Kawakami protocol's options: the one place their defaults are written (the command's
options are built from these fields). Imports nothing heavy: --help reads it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from mtc_mujoco.core.options import Options, option

PROTOCOL_ENGINES = ("mujoco", "bondgraph")


@dataclass(frozen=True, kw_only=True)
class KawakamiOptions(Options):
    """Kawakami et al. (2002)'s protocol in the model: which presets and engine, the protocol's
    load and counter-movement, and the Monte Carlo of the model's band."""

    what: ClassVar[str] = "Kawakami protocol's options"

    presets: tuple[str, ...] = option(
        ("paper", "in-vivo"), "the named parameter sets the protocol runs (repeatable)",
        flag="--preset", metavar="NAME")
    engine: str = option("mujoco", "the engine of the protocol's table", choices=PROTOCOL_ENGINES)
    load_fraction: float = option(
        0.40, "the sledge's load, a fraction of the model's maximal isometric force at the foot "
        "(Kawakami et al. 2002: 40 % of maximal voluntary force)")
    cm_low_excitation: float = option(
        0.05, "CM: the excitation while the load dorsiflexes the foot, before the maximal "
        "effort (the model's choice; the abstract: 'little electromyographic activity')")
    cm_onset_s: float = option(
        0.08, "CM: the onset of the maximal effort in s (the model's choice: the load "
        "dorsiflexes the foot about 9 deg by then)", flag="--cm-onset")
    band: bool = option(True, "the model's band: the in-vivo sources' spreads drawn and run "
                        "through the protocol on MuJoCo")
    samples: int = option(
        256, "the band's Monte Carlo draws of the sources' spreads (3.5 +- 0.6 kN, 430 +- 200 "
        "N/mm), at least 2")
    seed: int = option(0, "the Monte Carlo's seed")
    threads: int | None = option(None, "worker processes of the band's runs (default: every "
                                 "core)")
    graph: bool = option(False, "also run the protocol on the bond graph, MuJoCo held "
                         "against it")
    graph_sample_s: float = option(1e-3, "the bond graph's output grid [s] (its solver picks "
                                   "its own steps)", cli=False)


# The report's study: both presets on MuJoCo, the bond graph beside, the default band
REPORT_OPTIONS = KawakamiOptions(graph=True)
