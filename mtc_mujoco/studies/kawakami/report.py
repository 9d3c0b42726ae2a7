"""The report's table of Kawakami et al. (2002)'s protocol in the model: the sledge's load at 40 %
of the model's maximal force at the foot, maximal effort, with (CM: the load dorsiflexes the foot
under a low excitation first) and without (NoCM) the counter-movement; the model's phase values
beside what the article reports (its abstract: the values of its tables were not reachable)."""

from __future__ import annotations

from mtc_mujoco.core.tasks import Task, run_here
from mtc_mujoco.studies.kawakami import protocol as kawakami

GRAPH_SAMPLE_S = 1e-3


def tasks() -> list[Task]:
    """MuJoCo's NoCM and CM under the protocol, and the bond graph's (NoCM; CM where it runs),
    as tasks of the main job; "hill.kawakami" gives their dict."""
    label = "Kawakami's protocol: the 40 % load"
    out = [Task(key="hill.kawakami.mujoco", call=kawakami.run_protocol, args=("mujoco",),
                label=f"{label}, MuJoCo", cost_s=2.0),
           # the graph on a 1 ms grid: its peak force beside MuJoCo's (its solver's steps are
           # its own)
           Task(key="hill.kawakami.bondgraph", call=kawakami.run_protocol,
                args=("bondgraph", GRAPH_SAMPLE_S, ("nocm",)),
                label=f"{label}, bond graph, NoCM", cost_s=5.0),
           Task(key="hill.kawakami.bondgraph_cm", call=_graph_cm,
                label=f"{label}, bond graph, CM", cost_s=5.0)]
    return [*out, Task(key="hill.kawakami", call=_protocol, needs=tuple(t.key for t in out),
                       here=True)]


def collect() -> dict:
    """`tasks`' dict, its runs made in this process."""
    return run_here(tasks())["hill.kawakami"]


def _graph_cm() -> dict | str:
    """The bond graph's CM under the protocol, or why it diverged (see `_closing`)."""
    from mtc_mujoco.core.errors import SimulationDiverged

    try:
        return kawakami.run_protocol("bondgraph", GRAPH_SAMPLE_S, ("cm",))
    except SimulationDiverged as error:  # the CM's low excitation: see `_closing`
        return str(error)


def _protocol(mujoco: dict, graph: dict, graph_cm: dict | str) -> dict:
    out = {"mujoco": mujoco, "bondgraph": graph}
    if isinstance(graph_cm, str):
        out["bondgraph_error"] = graph_cm
    else:
        out["bondgraph"] = graph | graph_cm
    return out


def _rows(nocm: dict, cm: dict, dorsi: dict) -> list[tuple[str, str, str, str, str]]:
    """(quantity, NoCM, CM, the article, reproduced?) rows from the phases."""
    greater = {key: cm[key] > nocm[key] for key in
               ("peak_achilles_force_N", "mtu_average_power_W", "mtu_work_J")}
    longer = nocm["fascicle_length_at_onset_mm"] > cm["fascicle_length_at_onset_mm"]
    low_up = dorsi["fascicle_change_low_excitation_mm"] > 0.0
    still = abs(dorsi["fascicle_change_onset_to_plantar_flexion_mm"]) < 0.25 * abs(
        dorsi["mtu_change_onset_to_plantar_flexion_mm"])
    yes = {True: "yes", False: "no"}
    statement = "abstract: significantly greater in CM (no values reachable)"
    return [
        ("peak Achilles tendon force in plantar flexion [N]",
         f"{nocm['peak_achilles_force_N']:.0f}", f"{cm['peak_achilles_force_N']:.0f}",
         statement, yes[greater["peak_achilles_force_N"]]),
        ("average power at the Achilles tendon, T x the MTU's shortening rate [W]",
         f"{nocm['mtu_average_power_W']:.0f}", f"{cm['mtu_average_power_W']:.0f}", statement,
         yes[greater["mtu_average_power_W"]]),
        ("work at the Achilles tendon in plantar flexion [J]", f"{nocm['mtu_work_J']:.1f}",
         f"{cm['mtu_work_J']:.1f}", statement, yes[greater["mtu_work_J"]]),
        ("fascicle length at the onset of plantar flexion [mm]",
         f"{nocm['fascicle_length_at_onset_mm']:.1f}", f"{cm['fascicle_length_at_onset_mm']:.1f}",
         "abstract: longer in NoCM than at the corresponding phase in CM", yes[longer]),
        ("CM, low excitation: fascicle / MTU length change [mm]", "-",
         f"{dorsi['fascicle_change_low_excitation_mm']:+.1f} / "
         f"{dorsi['mtu_change_low_excitation_mm']:+.1f}",
         "abstract: fascicle initially lengthens with little EMG", yes[low_up]),
        ("CM, onset to plantar flexion: fascicle / MTU length change [mm]", "-",
         f"{dorsi['fascicle_change_onset_to_plantar_flexion_mm']:+.1f} / "
         f"{dorsi['mtu_change_onset_to_plantar_flexion_mm']:+.1f}",
         "abstract: fascicle constant while the MTU lengthens", yes[still]),
        ("fascicle length change in plantar flexion [mm]",
         f"{nocm['fascicle_change_in_phase_mm']:+.1f}", f"{cm['fascicle_change_in_phase_mm']:+.1f}",
         "abstract: decreases (NoCM throughout)",
         yes[nocm["fascicle_change_in_phase_mm"] < 0 and cm["fascicle_change_in_phase_mm"] < 0]),
    ]


def section(results: dict) -> str:
    """The markdown of the protocol's table and what it does and does not reproduce."""
    data = results["hill"]["kawakami"]
    runs = data["mujoco"]
    nocm, cm = (kawakami.plantar_flexion_phase(runs[k]) for k in ("nocm", "cm"))
    dorsi = kawakami.dorsiflexion_phases(runs["cm"])
    params = runs["nocm"].summary["parameters"]
    lines = ["| quantity | NoCM (model) | CM (model) | Kawakami et al. 2002 | reproduced |",
             "|---|---:|---:|---|---|"]
    lines += ["| " + " | ".join(row) + " |" for row in _rows(nocm, cm, dorsi)]
    graph = data["bondgraph"]["nocm"].summary
    return "\n".join([
        "**Kawakami's protocol, not ours.** Their subjects pushed with maximal effort against a "
        "sliding table loaded to 40 % of their maximal voluntary force. In the model: the "
        f"body's weight, {params['body_weight_N']:.0f} N ({params['body_mass_kg']:.0f} kg), is "
        f"{kawakami.LOAD_FRACTION:.0%} of its maximal isometric force at the foot "
        f"({kawakami.maximal_foot_force_N(runs['nocm'].plan.params):.0f} N: the fully active "
        "muscle at its start length, through the lever), the start force "
        f"{params['force_offset_N']:.0f} N holds it still; NoCM is the maximal effort from "
        f"there, CM first lowers the excitation to {kawakami.CM_LOW_EXCITATION:g} (the load "
        f"dorsiflexes the foot to {dorsi['lowest_foot_angle_deg']:.1f} deg) and from "
        f"{kawakami.CM_ONSET_S * 1e3:.0f} ms on is the maximal effort (MuJoCo; the level and "
        "the onset are the model's choices). The article's tables were not reachable: the "
        "comparison is with its abstract's statements.",
        "",
        "\n".join(lines),
        "",
        _closing(graph, nocm, data),
    ])


def _closing(graph: dict, nocm: dict, data: dict) -> str:
    """Why the rest is not reproduced, and what the bond graph ran."""
    text = (
        "What is not reproduced, and why: in CM the model's fascicle does not stay constant "
        "while the unit lengthens but shortens as soon as the effort starts, the tendon taking "
        "the unit's lengthening and more; the model is one lumped, soleus-dominated muscle "
        "(Rajagopal's soleus carries 57 % of its F_max) where the article measured the medial "
        "gastrocnemius by ultrasound, its pennation is rigid (a fascicle's rotation takes up "
        "length the model gives to the fibres), and its tendon is 4 to 8 times more compliant "
        "than OpenSim's curves, so it stores the stretch the fascicle would otherwise take; no "
        "number of the article's tables is compared. The bond graph gives the NoCM's peak "
        f"force as {graph['tendon_force_peak_N']:.0f} N (MuJoCo "
        f"{data['mujoco']['nocm'].summary['tendon_force_peak_N']:.0f} N)"
    )
    if "bondgraph_error" in data:
        text += (
            "; its CM does not run: under the low excitation the load asks more than fvmax "
            "times the muscle's isometric force, the fibres would lengthen without bound, and "
            "the graph's massless junction has no solution there (MuJoCo's bead moves freely)"
        )
    return text + "."
