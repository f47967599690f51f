"""The ``stringnet`` command line.

    stringnet run [SCENARIO] [--out DIR] [--animate]   simulate (default: the bundled paper scenario)
    stringnet list                                     the bundled scenarios and campaigns
    stringnet params [SCENARIO]                        the plan's derived parameters and broken assumptions
    stringnet bench                                    steps per second and real-time factors
    stringnet sweep CAMPAIGN [--workers N] [--dask ADDRESS|local] [--out DIR]   a seeded Monte Carlo campaign
    stringnet attack SCENARIO-OR-CAMPAIGN --budget RUNS [--out DIR]   search for the attack that beats the defence
    stringnet bounds                                   Theorem 1's b_d and N_d^min for the default parameters

Bad input is one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
from pathlib import Path

import numpy as np

from . import __version__, StringNetParams, herding_overshoot, minimum_defenders, peak_tracking_error, tracking_error_bound
from .limits import check_run
from .outdir import prepare_output_dir, write_atomic
from . import _core
from .inputs import read_toml
from .scenario import (BUNDLED_SCENARIOS, ScenarioError, bundled_scenario, load_scenario, published_timeline,
                       scenario_argument, scenario_from_dict)

# Example geometry for `stringnet bounds`: the attackers' connectivity radius of
# REFERENCE_VALUES.md and a 300 m formation footprint.
DEFAULT_RHO_AC = 54.0
DEFAULT_RHO_SN_MAX = 300.0

# Options whose value is LAT,LON[,...]: a value starting with a minus sign (a southern
# latitude, as ArduPilot's default SITL home at -35.36) would read as an option to argparse.
COORDINATE_OPTIONS = ("--origin", "--home")
COORDINATES = re.compile(r"^-\d+(\.\d*)?(,-?\d+(\.\d*)?)+$")


def _number(rule: str, ok, cast=float):
    """An argparse type: a finite number (cast) for which ok(value) holds, else exit 2 with
    the option named, the rule and the value given."""
    def parse(text: str):
        try:
            value = cast(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {rule}, got {text!r}") from None
        if not (math.isfinite(value) and ok(value)):
            raise argparse.ArgumentTypeError(f"must be {rule}, got {text}")
        return value
    return parse


POSITIVE = _number("a positive finite number", lambda v: v > 0)
NON_NEGATIVE = _number("a finite number >= 0", lambda v: v >= 0)
SPEEDUP = _number("a speedup in (0, 1000]", lambda v: 0 < v <= 1000)
FRACTION = _number("a fraction in [0, 1)", lambda v: 0 <= v < 1)
COUNT = _number("an integer >= 1", lambda v: v >= 1, int)
COUNT_OR_ZERO = _number("an integer >= 0", lambda v: v >= 0, int)
SWARM_SIZE = _number("an integer in 1..1000000", lambda v: 1 <= v <= 1_000_000, int)
BRIDGE_VEHICLES = _number("an integer in 1..64", lambda v: 1 <= v <= 64, int)  # each an emulator process
SYSID = _number("a MAVLink system id in 1..255", lambda v: 1 <= v <= 255, int)


def _lat_lon(text: str) -> tuple[float, float]:
    """LAT,LON in degrees: finite, |LAT| <= 90, |LON| <= 180."""
    try:
        lat, lon = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be LAT,LON in degrees, got {text!r}") from None
    if not (math.isfinite(lat) and math.isfinite(lon) and abs(lat) <= 90 and abs(lon) <= 180):
        raise argparse.ArgumentTypeError(f"must be LAT,LON in degrees with |LAT| <= 90 and |LON| <= 180, got {text!r}")
    return lat, lon


def _join_coordinates(argv: list[str]) -> list[str]:
    """`--origin -35.36,149.16` as `--origin=-35.36,149.16`, so argparse takes it as the value."""
    out, k = [], 0
    while k < len(argv):
        if argv[k] in COORDINATE_OPTIONS and k + 1 < len(argv) and COORDINATES.match(argv[k + 1]):
            out.append(f"{argv[k]}={argv[k + 1]}")
            k += 2
        else:
            out.append(argv[k])
            k += 1
    return out


def _scenario_path(arg: str | None) -> Path:
    """SCENARIO: a file, or a bundled scenario's name (default: the paper's, cdc2019)."""
    return scenario_argument(arg) if arg else bundled_scenario("cdc2019")


def timeline_events(summary: dict) -> list[str]:
    """The supervisor's re-plans, the splitting adversary's split and the swarms' events, in
    time order (a re-plan first at a tie)."""
    events = [(e["t"], 0, f"replanned at t = {e['t']:.2f} s: {e['why']}: {e['what']}") for e in summary["replans"]]
    split = summary.get("attackers_split") or {}
    if split.get("t") is not None:
        events.append((split["t"], 1, f"the attackers split into {split['groups']} groups at t = {split['t']:.2f} s, "
                                      "each for its own aim point on P"))
    events += [(t, 2, line) for t, line in swarm_lines(summary["swarms"], timed=True)]
    return [line for _, _, line in sorted(events, key=lambda e: e[:2])]


def swarm_lines(swarms: dict, timed: bool = False) -> list:
    """The referee's sub-swarm events after the start, in words (the start's swarms are the
    world's); with `timed`, (t, line) pairs."""
    ids = lambda xs: ", ".join(str(x) for x in xs)  # noqa: E731
    words = {"split": lambda e: f"swarm {e['from'][0]} split into swarms {ids(e['into'])}",
             "merge": lambda e: f"swarms {ids(e['from'])} merged into swarm {e['into'][0]}",
             "formed": lambda e: f"swarm {e['into'][0]} formed of unclustered attackers",
             "dispersed": lambda e: f"swarm {e['from'][0]} dispersed (its attackers unclustered)",
             "regrouped": lambda e: f"swarm {e['into'][0]} together again"}
    lines = [(e["t"], f"{words[e['kind']](e)} at t = {e['t']:.2f} s") for e in swarms["events"] if e["t"] > 0]
    return lines if timed else [line for _, line in lines]


def _describe(path: Path) -> str:
    """The `scenario:` line: a bundled scenario is named, and said to be the installed copy."""
    if path.parent.resolve() == BUNDLED_SCENARIOS.resolve():
        return f"{path.stem} (bundled: {path})"
    return str(path)


# A broken assumption that the scenario asks for by a value it gives, and what to change.
GIVEN_ON_PURPOSE = {
    "the tracking bound b_d =": ("strategy.tracking_bound",
                                 'the net is sized with the b_d this scenario gives in [strategy] tracking_bound '
                                 '({b_d:g} m), below the worst case of the formation\'s tracking error '
                                 '({b_d_peak:.1f} m); tracking_bound = "peak" sizes it for the worst case'),
    "the gathering formation that fits gives the defenders only": (
        "strategy.gathering_lead", "the gathering formation that fits gives the defenders less lead than the "
        "[strategy] gathering_lead this scenario asks ({lead:g} s); a smaller gathering_lead lets them gather farther out"),
}
# Broken inequalities that a rule stands in for: the run says the rule once ("given up:"),
# `stringnet params` and the summary's warnings keep the inequality.
SAID_BY_GIVEN_UP = ("no StringNet fits:", "rho_sn = ", "the safe area (radius")


def _split_warnings(scenario, summary: dict) -> tuple[list[str], list[str]]:
    """The summary's warnings as (notes, warnings): a broken assumption that follows from a
    value the scenario gives on purpose is a note that says what to change (`stringnet
    params` lists it with the others); everything else is a warning."""
    notes, warnings = [], []
    values = dict(summary["derived"], lead=scenario.strategy.gathering_lead)
    for warning in summary["warnings"]:
        if summary["given_up"] and warning.startswith(SAID_BY_GIVEN_UP):
            continue
        for start, (key, note) in GIVEN_ON_PURPOSE.items():
            section, name = key.split(".")
            given = getattr(getattr(scenario, section), name)
            default = getattr(getattr(_core, type(getattr(scenario, section)).__name__)(), name)
            if warning.startswith(start) and given is not None and given != default:
                notes.append(note.format(**values))
                break
        else:
            warnings.append(warning)
    return notes, warnings


def _fmt(t):
    return f"{'-':>8s}  " if t is None else f"{t:8.2f} s"


def _run(args: argparse.Namespace) -> int:
    from .sim import saturation_notes, simulate

    path = _scenario_path(args.scenario)
    data = read_toml(path, ScenarioError)
    scenario = scenario_from_dict(data, str(path))
    published = published_timeline(data, str(path))
    check_run(scenario, str(path), args.force)
    if args.out:
        prepare_output_dir(args.out)  # before the run, not after it
    try:
        result = simulate(scenario)
    except ValueError as exc:  # what the core refuses as the run starts (a recording over its budget): the file's
        raise ScenarioError(f"{path}: {exc}") from None
    s = result.summary
    print(f"scenario: {_describe(path)}")
    notes, warnings = _split_warnings(scenario, s)
    for note in notes:
        print(f"note: {note}")
    for warning in warnings:
        print(f"warning: {warning}")
    times = s["phase_times"]
    rows = [("attackers detected, gathering", "detected"), ("defenders in their slots", "in_place"),
            ("gathered, StringNet formation", "gathered"), ("net closed, herding", "net_closed"),
            ("contained in the safe area" if s["outcome"] == "contained" else "herded into the safe area", "herded")]
    print("phase timeline:" + (f"{'':19s}published ({published['source']})" if published else ""))
    for label, key in rows:
        theirs = f"   {_fmt(published.get(key))}" if published else ""
        print(f"  {label:30s} {_fmt(times[key])}{theirs}")
    for line in timeline_events(s):
        print(f"  {line}")
    for rule in s["given_up"]:
        print(f"given up: {rule}")
    ratios = ", ".join(f"{k} {v:.3f}" for k, v in s["max_ratios"].items())
    print(f"max critical ratios: {ratios}")
    contacts = s["contacts"]
    if contacts["closest_approach"] is not None:
        print(f"attacker-string contacts: {contacts['count']} (largest closing speed {contacts['max_normal_speed']:.2f} m/s); "
              f"closest approach {contacts['closest_approach']:.2f} m")
    margin = s["protected_margin"]
    if margin is not None:
        print(f"protected margin: {margin['distance']:.3f} m (the closest an attacker came to P's boundary: attacker "
              f"{margin['attacker']} at t = {margin['t']:.2f} s)")
    for note in saturation_notes(s):
        print(f"saturated: {note}")
    print(f"outcome: {s['outcome']} at t = {s['t_final']:.2f} s ({s['reason']}); "
          f"{s['steps']} steps in {s['wall_seconds']:.3f} s")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        text = json.dumps(dict(s, scenario=str(path)), indent=2) + "\n"
        from .plot import RunAnimation, mp4_available, plot_metrics, plot_overview, plot_paths

        # Each file whole or not at all (a full disk leaves no truncated summary), named if it fails.
        outputs = [("summary.json", lambda p: p.write_text(text)), ("trajectory.npz", result.save_npz)]
        outputs += [(f"{name}.{args.format}", lambda p, draw=draw: draw(result, scenario, p, dpi=args.dpi))
                    for name, draw in (("paths", plot_paths), ("overview", plot_overview), ("metrics", plot_metrics))]
        movie = RunAnimation(result, scenario) if args.animate else None
        if movie is not None:  # the GIF always; an MP4 too where ffmpeg is, from the same frames
            outputs += [(name, movie.save) for name in ["animation.gif"] + (["animation.mp4"] if mp4_available() else [])]
        try:
            for name, write in outputs:
                write_atomic(out / name, write)
        finally:
            if movie is not None:
                movie.close()
        print(f"wrote {', '.join(name for name, _ in outputs)} to {out}")
    return 0


# What `stringnet params` prints for each derived quantity: its unit and a few words (the
# rules are in cpp/include/stringnet/scenario.hpp). A test keeps it in step with Derived.
DERIVED_MEANING = {
    "v_ma": ("m/s", "attackers' top speed, u_ma / C_d"),
    "v_md": ("m/s", "defenders' top speed, u_md / C_d"),
    "rho_ac": ("m", "radius of the attackers' connectivity region"),
    "b_d": ("m", "the tracking bound in use (strategy.tracking_bound)"),
    "b_d_theorem": ("m", "Theorem 1's tracking bound"),
    "b_d_peak": ("m", "worst case of the formation's error dynamics"),
    "rho_sn": ("m", "radius of the StringNet formation"),
    "rho_sn_max": ("m", "widest net that passes from the gathering center to S"),
    "rho_df_s": ("m", "radius of the gathering semicircle"),
    "rho_df_g": ("m", "distance from P of the gathering center"),
    "d_ac_max": ("m", "farthest the swarm's center moves while the net closes"),
    "epsilon": ("m", "the swarm's center this close to the gathering center starts the formation"),
    "b_close": ("m", "a defender this close to its place counts as there (strings, phases)"),
    "u_md_h": ("m/s^2", "input bound of the herding virtual agent, u_md^h"),
    "rho_bar": ("m", "Theorem 2's overshoot of the virtual agent"),
    "herd_clearance": ("m", "clearance of the virtual agent's contours: rho_sn + rho_d + rho_bar + margin"),
    "n_d_min": ("", "fewest defenders whose net fits (from rho_ac, b_d and rho_sn_max above)"),
}
# Derived quantities a scenario may give under [strategy] instead (b_d: tracking_bound).
GIVEN_AS = {"rho_ac": "rho_ac", "b_d": "tracking_bound", "rho_sn": "rho_sn", "rho_sn_max": "rho_sn_max",
            "rho_df_s": "rho_df_s", "rho_df_g": "rho_df_g", "d_ac_max": "d_ac_max", "epsilon": "epsilon"}


def _params(args: argparse.Namespace) -> int:
    from . import _core

    path = _scenario_path(args.scenario)
    scenario = load_scenario(path)
    derived = _core.derive(scenario)
    print(f"scenario: {_describe(path)}")
    print("parameters of the plan for this scenario (given: set in its [strategy]; else derived by the rules "
          "of scenario.hpp):")
    for key, value in derived.as_dict().items():
        unit, meaning = DERIVED_MEANING[key]
        given = GIVEN_AS.get(key)
        source = "given" if given and getattr(scenario.strategy, given) is not None else ""
        number = f"{value:12.4f}" if isinstance(value, float) else f"{value:12d}"
        print(f"  {key:15s} {number} {unit:6s} {source:5s}  {meaning}")
    warnings = list(_core.broken_assumptions(scenario, derived))
    if not warnings:
        print("no broken assumptions: the scenario meets every assumption of the paper that is checked")
    for warning in warnings:
        print(f"warning: {warning}")
    for rule in _core.given_up(scenario, derived):
        print(f"given up: {rule}")
    return 0


def _list(args: argparse.Namespace) -> int:
    from .campaign.spec import BUNDLED_CAMPAIGNS, load_campaign
    from .inputs import read_toml
    from .names import bundled_names

    print(f"bundled scenarios ({BUNDLED_SCENARIOS}): stringnet run NAME, stringnet params NAME")
    for name in bundled_names(BUNDLED_SCENARIOS):
        data = read_toml(BUNDLED_SCENARIOS / f"{name}.toml", ScenarioError)
        print(f"  {name:18s} {data.get('description', '')}")
    print(f"bundled campaigns ({BUNDLED_CAMPAIGNS}): stringnet sweep NAME")
    for name in bundled_names(BUNDLED_CAMPAIGNS):
        campaign = load_campaign(BUNDLED_CAMPAIGNS / f"{name}.toml")
        print(f"  {name:18s} {len(campaign.cells)} cells x {campaign.runs_per_cell} runs over "
              f"{', '.join(campaign.grid)}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    from .bench import compare, measure, print_comparison, print_figures, read_report, report
    from .outdir import write_atomic

    old = read_report(args.compare) if args.compare else None  # a bad record is said before the minutes of measuring
    figures = measure(seconds=args.seconds, sizes=args.sizes, campaign_runs=args.campaign_runs, repeat=args.repeat,
                      bridge_vehicles=args.bridge_vehicles)
    print_figures(figures)
    if old is not None:
        print_comparison(compare(figures, old), args.compare)
    if args.json:
        options = {"seconds": args.seconds, "sizes": args.sizes, "campaign_runs": args.campaign_runs, "repeat": args.repeat,
                   "bridge_vehicles": args.bridge_vehicles}
        text = json.dumps(report(figures, options), indent=1) + "\n"
        write_atomic(args.json, lambda tmp: Path(tmp).write_text(text), option="--json")
        print(f"wrote {args.json}")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from .campaign import bundled_campaign, claim_output, load_campaign, local_workers, run_campaign

    path = Path(args.campaign) if Path(args.campaign).suffix == ".toml" or Path(args.campaign).exists() else bundled_campaign(args.campaign)
    campaign = load_campaign(path, force=args.force)
    if args.dask and args.dask != "local":
        from .campaign import connect_dask

        client, _ = connect_dask(args.dask, args.workers)  # fail before any run if it does not answer
        client.close()
    out = prepare_output_dir(args.out or f"sweep-{campaign.name}")
    total = len(campaign.cells) * campaign.runs_per_cell
    done = claim_output(campaign, out)  # another campaign's directory is refused before anything is said
    workers = args.workers
    if not args.dask:  # no more workers than tasks left or cores, and said so
        workers, note = local_workers(args.workers, -(-(total - len(done)) // args.batch))
        if note:
            print(note, file=sys.stderr)
    where = f"Dask ({args.dask})" if args.dask else f"{workers} local worker(s)"
    print(f"campaign {campaign.name}: {len(campaign.cells)} cells x {campaign.runs_per_cell} runs = {total} runs on {where}; out: {out}", flush=True)
    try:
        res = run_campaign(campaign, out, workers=workers, dask=args.dask, batch=args.batch, threads=args.threads,
                           progress=not args.quiet, done=done)
    except KeyboardInterrupt:
        from .campaign import read_journal

        done = len(read_journal(campaign, out))
        print(f"interrupted: {done}/{total} runs are in {out / 'journal.jsonl'}; the same command resumes", file=sys.stderr)
        return 130
    ran, elapsed = res["ran"], res["elapsed"]
    if ran:
        workers = res["workers"]
        print(f"ran {ran} runs in {elapsed:.1f} s: {60 * ran / elapsed:.0f} runs/min; "
              f"core busy {res['busy']:.1f} s ({100 * res['busy'] / (elapsed * workers):.0f} % of {workers} worker(s))")
    else:
        print("nothing to run: every run is in the journal")
    for cell in res["cell_summaries"]:
        values = ", ".join(f"{k} = {cell[k]}" for k in campaign.grid)
        rate = "-" if cell["success_rate"] is None else f"{cell['success_rate']:.2f}"
        errors = f"; {cell['errors']} error(s), not counted" if cell["errors"] else ""
        contained = cell["outcomes"]["contained"]
        held = (f"; herded or contained {cell['held']}/{cell['judged']} = {cell['held_rate']:.2f} "
                f"[{cell['held_low']:.2f}, {cell['held_high']:.2f}]") if contained else ""
        print(f"  {values}: herded {cell['herded']}/{cell['judged']} = {rate} "
              f"[{cell['wilson_low']:.2f}, {cell['wilson_high']:.2f}]{held}{errors}")
    figures = ", ".join(path.name for path in res["figures"].values())
    print(f"wrote results.csv, cells.csv, summary.json, {figures} to {out}")
    return 0


def _attack(args: argparse.Namespace) -> int:
    from .attack import CHOICES, attack_target, run_attack
    from .campaign import local_workers
    from .limits import check_campaign_work, run_work

    target = attack_target(args.target, args.run_id)
    scenario = scenario_from_dict(target.world, target.source)
    runs = -(-args.budget // args.popsize) * args.popsize
    check_run(scenario, target.source, args.force)
    check_campaign_work(f"--budget {args.budget}", runs * run_work(scenario), run_work(scenario), args.force)
    out = prepare_output_dir(args.out or f"attack-{Path(args.target).stem}")
    workers, note = local_workers(args.workers, args.popsize)
    if note:
        print(note, file=sys.stderr)
    print(f"attack on {target.label}: {len(CHOICES)} choices of the attackers, CMA-ES of {args.popsize} a generation, "
          f"{runs} runs on {workers} local worker(s); out: {out}", flush=True)
    try:
        s = run_attack(target, out, args.budget, seed=args.seed, popsize=args.popsize, workers=workers,
                       progress=not args.quiet)
    except KeyboardInterrupt:
        print(f"interrupted: the runs done are in {out / 'journal.jsonl'}; the same command resumes", file=sys.stderr)
        return 130
    rate = f": {60 * s['ran'] / s['elapsed']:.0f} runs/min" if s["ran"] else " (every run was in the journal)"
    print(f"ran {s['ran']} of {s['runs']} runs in {s['elapsed']:.1f} s{rate}")
    given = s["given"]
    print(f"the target's own attack: margin {given['margin']:.3f} m ({given['outcome']})" if given["margin"] is not None
          else f"the target's own attack: {given['outcome']}")
    w = s["worst"]
    print(f"worst found: margin {w['margin']:.3f} m (attacker {w['attacker']} at t = {w['t']:.2f} s; {w['outcome']}: "
          f"{w['reason']}), run {w['run_id']}, after {w['after_runs']} runs")
    for c in CHOICES:
        v = w["choices"][c.name]
        print(f"  {c.name:15s} {v:>10.4g} {c.unit:7s} {c.meaning}" if isinstance(v, float)
              else f"  {c.name:15s} {v!s:>10} {c.unit:7s} {c.meaning}")
    counts = ", ".join(f"{k} {n}" for k, n in s["outcomes"].items() if n)
    breach = f"; the first breach after {s['first_breach_after']} runs" if s["first_breach_after"] else "; no breach"
    print(f"outcomes of the {s['runs']} attacks: {counts}{breach}")
    print(f"wrote worst.toml, summary.json, convergence.png to {out}; `stringnet run {out / 'worst.toml'}` replays it")
    return 0


def _sysid_list(text: str) -> list[int]:
    """--sysids ID,ID,...: MAVLink system ids in 1..255, none twice."""
    try:
        ids = [int(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be system ids in 1..255 separated by commas, got {text!r}") from None
    if not all(1 <= i <= 255 for i in ids):
        raise argparse.ArgumentTypeError(f"must be system ids in 1..255 separated by commas, got {text!r}")
    twice = sorted({i for i in ids if ids.count(i) > 1})
    if twice:
        raise argparse.ArgumentTypeError(f"system id {twice[0]} given twice in {text!r}")
    return ids


def _bridge(args: argparse.Namespace) -> int:
    from .bridge.runner import BridgeConfig, run_bridge

    origin = args.origin
    if not args.sim and not args.defenders:
        print("stringnet bridge: --defenders URL[,URL...] is required (or --sim)", file=sys.stderr)
        return 2
    cfg = BridgeConfig(scenario=_scenario_path(args.scenario), defenders=(args.defenders or "").split(",") if args.defenders else [],
                       attackers=[] if args.attackers == "virtual" else args.attackers.split(","),
                       origin=origin, altitude=args.altitude, rate=args.rate, tlog=Path(args.tlog) if args.tlog else None,
                       signing_key=Path(args.signing_key) if args.signing_key else None, setup_signing=args.setup_signing,
                       final_action=args.final_action, out=Path(args.out) if args.out else None, sim=args.sim,
                       speedup=args.speedup, telemetry_timeout=args.telemetry_timeout, arm_deadline=args.arm_deadline,
                       sim_faults=args.sim_fault or [], heartbeat_timeout=args.heartbeat_timeout,
                       preflight_timeout=args.preflight_timeout,
                       velocity_lag=args.velocity_lag, sim_response=args.sim_response, sysids=args.sysids)
    return run_bridge(cfg)


def _vehicle(args: argparse.Namespace) -> int:
    from .bridge.vehicle import main as vehicle_main

    return vehicle_main(args)


def _bounds(args: argparse.Namespace) -> int:
    params = StringNetParams()
    params.validate()
    formation = params.formation
    disturbance = formation.disturbance(params.attackers.max_accel)
    tb = tracking_error_bound(formation.k_sn_position, formation.k_sn_velocity, disturbance, formation.c0)
    print("Theorem 1 (StringNet formation, default parameters):")
    print(f"  gains k_sn_position = {formation.k_sn_position:g} 1/s^2, k_sn_velocity = {formation.k_sn_velocity:g} 1/s")
    print(f"  disturbance bound ||v_ac'|| <= 2 u_ma = {disturbance:g} m/s^2, c0 = {formation.c0:g}, Q = I")
    print(f"  P = {np.round(tb.P, 6).tolist()}")
    print(f"  c1 = {tb.c1:.6f}, c2 = {tb.c2:.6f}, c3 = {tb.c3:.6f}, c4 = {tb.c4:.6f}")
    print(f"  b_d = {tb.bound:.4f} m")
    peak = peak_tracking_error(formation.k_sn_position, formation.k_sn_velocity, disturbance)
    print(f"the error dynamics' worst case (tracking_bound = \"peak\", a scenario's default): b_d = {peak:.4f} m")
    b_d = tb.bound if args.b_d is None else args.b_d
    source = "Theorem 1" if args.b_d is None else "--b-d"
    n_min = minimum_defenders(args.rho_ac, b_d, args.rho_sn_max)
    print(f"N_d^min = {n_min} for rho_ac = {args.rho_ac:g} m, rho_sn_max = {args.rho_sn_max:g} m, b_d = {b_d:.4f} m ({source})")
    print("  (example geometry: --rho-ac and --rho-sn-max; `stringnet params SCENARIO` gives a scenario's own N_d^min)")
    u_md_h = params.herding.accel(params.attackers.max_accel)
    rho_bar = herding_overshoot(u_md_h, params.environment.drag)
    print(f"rho_bar = {rho_bar:.4f} m (Theorem 2, u_md^h = {u_md_h:g} m/s^2, C_d = {params.environment.drag:g} 1/s)")
    return 0


class _DefaultsFormatter(argparse.HelpFormatter):
    """--help gives each option's default, where it has one worth saying."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.option_strings and action.default not in (None, False, argparse.SUPPRESS) and "default" not in text:
            text += " (default: %(default)s)"
        return text


class _Parser(argparse.ArgumentParser):
    """Bad options: one line naming the option and the rule, exit status 2 (--help has the
    usage, with the defaults)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _DefaultsFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="stringnet", description="StringNet herding of an adversarial swarm.")
    parser.add_argument("--version", action="version", version=f"stringnet {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    scenario_help = "scenario TOML file, or a bundled scenario's name (default: cdc2019, the paper's)"
    run = sub.add_parser("run", help="simulate a scenario (default: the bundled paper scenario)")
    run.add_argument("scenario", nargs="?", help=scenario_help)
    run.add_argument("--out", help="write summary.json, trajectory.npz and the figures (paths, overview, metrics) here")
    run.add_argument("--format", default="png", choices=["png", "pdf", "svg"], help="the figures' file format")
    run.add_argument("--dpi", type=_number("an integer in 50..1200", lambda v: 50 <= v <= 1200, int), default=150,
                     help="the figures' resolution, for png (and for the images inside pdf and svg)")
    run.add_argument("--animate", action="store_true", help="also write animation.gif, and animation.mp4 where ffmpeg is found (needs --out)")
    run.add_argument("--force", action="store_true", help="start a run past the size limit (stringnet.limits)")
    run.set_defaults(run=_run)
    params = sub.add_parser("params", help="print the derived parameters and the paper's assumptions a scenario breaks")
    params.add_argument("scenario", nargs="?", help=scenario_help)
    params.set_defaults(run=_params)
    listing = sub.add_parser("list", help="list the bundled scenarios and campaigns")
    listing.set_defaults(run=_list)
    bench = sub.add_parser("bench", help="steps per second for the paper scenario and for large swarms")
    bench.add_argument("--seconds", type=POSITIVE, default=None,
                       help="simulated seconds of every case (default: the paper scenario to its end, 60 s of each swarm)")
    bench.add_argument("--sizes", type=SWARM_SIZE, nargs="*", default=[16, 64, 256, 1024], help="swarm sizes")
    bench.add_argument("--campaign-runs", type=COUNT_OR_ZERO, default=64, help="runs for the campaign throughput figure (0: skip)")
    bench.add_argument("--repeat", type=COUNT, default=1, help="time each case this many times: the median, and the spread")
    bench.add_argument("--bridge-vehicles", type=BRIDGE_VEHICLES, nargs="*", default=[4, 16], metavar="N",
                       help="the bridge loop's cost per control period on N emulated vehicles, each N (none: skip)")
    bench.add_argument("--json", default=None, metavar="FILE", help="also write the figures, the options and the machine here")
    bench.add_argument("--compare", default=None, metavar="OLD.json",
                       help="print each case's speed against a record written by --json")
    bench.set_defaults(run=_bench)
    sweep = sub.add_parser("sweep", help="run a seeded Monte Carlo campaign (resumes from its journal)")
    sweep.add_argument("campaign", help="campaign TOML file, or the name of a bundled campaign")
    sweep.add_argument("--workers", type=COUNT, default=None, help="local worker processes (default: every core; never more than the cores or the tasks left)")
    sweep.add_argument("--dask", default=None, metavar="ADDRESS|local", help="run on a Dask scheduler, or a LocalCluster")
    sweep.add_argument("--out", default=None, help="output directory (default: sweep-NAME)")
    sweep.add_argument("--batch", type=COUNT, default=1, help="runs per task")
    sweep.add_argument("--threads", type=COUNT, default=1, help="core threads per task (the GIL is released)")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.add_argument("--force", action="store_true", help="start a campaign past the soft size limits (stringnet.limits)")
    sweep.set_defaults(run=_sweep)
    attack = sub.add_parser("attack", help="search for the attack that beats the defence (resumes from its journal)")
    attack.add_argument("target", metavar="SCENARIO-OR-CAMPAIGN",
                        help="a scenario file or bundled scenario, or a campaign file or bundled campaign (--run picks its world)")
    attack.add_argument("--run", dest="run_id", default=None, metavar="RUN_ID", help="a campaign's run whose world is attacked (default: its first)")
    attack.add_argument("--budget", type=COUNT, default=2000, help="simulated runs, rounded up to whole generations")
    attack.add_argument("--popsize", type=_number("an integer >= 4", lambda v: v >= 4, int), default=16,
                        help="candidates a CMA-ES generation (run in parallel)")
    attack.add_argument("--seed", type=COUNT, default=1, help="the search's seed (the same seed replays the same search)")
    attack.add_argument("--out", default=None, help="output directory (default: attack-NAME)")
    attack.add_argument("--workers", type=COUNT, default=None, help="local worker processes (default: every core)")
    attack.add_argument("--quiet", action="store_true", help="no progress bar")
    attack.add_argument("--force", action="store_true", help="start a search past the size limits (stringnet.limits)")
    attack.set_defaults(run=_attack)
    bridge = sub.add_parser("bridge", help="fly the scenario's defenders on MAVLink vehicles (or emulators with --sim)")
    bridge.add_argument("scenario", nargs="?", help=scenario_help)
    bridge.add_argument("--defenders", help="pymavlink connection strings, one per defender in the scenario's order")
    bridge.add_argument("--attackers", default="virtual",
                        help="virtual (default: the core simulates them) or URL[,URL...]: attacker vehicles too")
    bridge.add_argument("--origin", type=_lat_lon, help="LAT,LON of the scenario's (0, 0) (default: the first defender)")
    bridge.add_argument("--altitude", type=POSITIVE, default=10.0, help="flight altitude above home [m]")
    bridge.add_argument("--rate", type=POSITIVE, default=10.0, help="control rate [Hz of vehicle time]")
    bridge.add_argument("--tlog", help="record all traffic to this tlog")
    bridge.add_argument("--signing-key", help="MAVLink 2 signing key file: 32 bytes, 64 hex characters or a passphrase")
    bridge.add_argument("--setup-signing", action="store_true", help="send SETUP_SIGNING to the vehicles first")
    bridge.add_argument("--final-action", default="loiter", choices=["loiter", "brake", "land", "rtl"],
                        help="the mode every vehicle still answering is put in when the mission ends, after a zero-velocity setpoint")
    bridge.add_argument("--out", help="write summary.json, trajectory.npz and the figures here")
    bridge.add_argument("--sim", action="store_true", help="start one emulated vehicle per defender on loopback")
    bridge.add_argument("--speedup", type=SPEEDUP, default=1.0, help="--sim: the emulators' speedup")
    bridge.add_argument("--telemetry-timeout", type=POSITIVE, default=1.0, help="stale telemetry failsafe [vehicle s]")
    bridge.add_argument("--arm-deadline", type=POSITIVE, default=90.0,
                        help="arming retries until [vehicle s]; within --preflight-timeout of wall time")
    bridge.add_argument("--velocity-lag", type=NON_NEGATIVE, default=None,
                        help="override: treat the vehicles as a first-order velocity lag of this time constant "
                             "and lead setpoints by it [vehicle s] (default: compensate the ArduCopter GUIDED "
                             "response modelled from each vehicle's parameters)")
    bridge.add_argument("--heartbeat-timeout", type=POSITIVE, default=10.0,
                        help="wait this long for each HEARTBEAT, and for a refused tcp: connection [wall s]")
    bridge.add_argument("--preflight-timeout", type=POSITIVE, default=300.0,
                        help="every pre-flight wait (HEARTBEATs, each command's ACK, the telemetry and parameters, "
                             "arming, the climb) ends within this many wall seconds of the first link's opening, "
                             "else exit 4 naming it; each has its own limit within that too: --heartbeat-timeout, "
                             "1.5 vehicle s per command attempt (30 wall s at most), 20 vehicle s for the telemetry "
                             "and parameters, --arm-deadline, 60 vehicle s for the climb")
    bridge.add_argument("--sysids", type=_sysid_list, default=None, metavar="ID,ID,...",
                        help="the system id of each connection, defenders then attackers; messages from any other "
                             "system are dropped (default: --sim's emulators' ids, else each link's first HEARTBEAT)")
    bridge.add_argument("--sim-response", default="arducopter", choices=["arducopter", "first-order"],
                        help="--sim: the emulators' response model (first-order: a 0.4 s lag)")
    bridge.add_argument("--sim-fault", action="append", help=argparse.SUPPRESS)
    bridge.set_defaults(run=_bridge)
    vehicle = sub.add_parser("vehicle", help="an emulated ArduCopter on a MAVLink connection")
    vehicle.add_argument("--listen", required=True, help="connection string, e.g. udpin:127.0.0.1:14550")
    vehicle.add_argument("--sysid", type=SYSID, required=True, help="its MAVLink system id")
    vehicle.add_argument("--home", required=True, help="LAT,LON[,ALT]")
    vehicle.add_argument("--speedup", type=SPEEDUP, default=1.0, help="vehicle seconds per wall second")
    vehicle.add_argument("--signing-key", help="accept only messages signed with this key, sign everything")
    vehicle.add_argument("--loss", type=FRACTION, default=0.0, help="fraction of packets dropped each way")
    vehicle.add_argument("--loss-seed", type=int, default=None,
                         help="seed of the dropped packets' pattern, one stream each way (default: the system id)")
    vehicle.add_argument("--latency", type=NON_NEGATIVE, default=0.0, help="outgoing delay [vehicle s]")
    vehicle.add_argument("--silent-at", type=NON_NEGATIVE, default=None, help="stop sending at this vehicle time [s]")
    vehicle.add_argument("--mode-at", default=None, help="T:MODE, e.g. 80:LOITER: a pilot's mode change")
    vehicle.add_argument("--reboot-at", type=NON_NEGATIVE, default=None, help="reboot at this vehicle time [s]")
    vehicle.add_argument("--response", default="arducopter", choices=["arducopter", "first-order"],
                         help="horizontal velocity response: ArduCopter's GUIDED (default) or a first-order lag")
    vehicle.add_argument("--lag", type=POSITIVE, default=0.4, help="--response first-order: its time constant [s]")
    vehicle.add_argument("--param", action="append", metavar="NAME=VALUE",
                         help="report this parameter value (repeatable; nan allowed: a faulty vehicle)")
    vehicle.add_argument("--param-at", default=None, metavar="T:NAME=VALUE",
                         help="at vehicle time T set the parameter and send its PARAM_VALUE")
    vehicle.add_argument("--warmup", type=NON_NEGATIVE, default=43.0,
                         help="arming is refused for this long after boot [vehicle s] (ArduCopter SITL: about 43)")
    vehicle.add_argument("--lockstep", action="store_true",
                         help="keep time as ArduCopter SITL does: wall time missed while starved of CPU is not made up")
    vehicle.add_argument("--parent", type=int, default=None, metavar="PID",
                         help="stop once process PID, its parent, is gone (bridge --sim passes its own: a bridge "
                              "killed outright leaves no emulator behind)")
    vehicle.add_argument("--record", default=None, metavar="FILE",
                         help="write one JSON line per setpoint or command taken (wall and vehicle time)")
    vehicle.set_defaults(run=_vehicle)
    bounds = sub.add_parser("bounds", help="print Theorem 1's b_d and N_d^min for the default parameters")
    bounds.add_argument("--rho-ac", type=float, default=DEFAULT_RHO_AC, help="attackers' connectivity radius [m]")
    bounds.add_argument("--rho-sn-max", type=float, default=DEFAULT_RHO_SN_MAX, help="largest formation footprint that passes [m]")
    bounds.add_argument("--b-d", type=float, default=None, help="use this tracking bound for N_d^min instead of Theorem 1's [m]")
    bounds.set_defaults(run=_bounds)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(_join_coordinates(sys.argv[1:] if argv is None else list(argv)))
    if getattr(args, "animate", False) and not args.out:
        parser.error("--animate needs --out DIR")
    try:
        return args.run(args)
    except (ValueError, OSError) as exc:  # ScenarioError, ParameterError, a file: one line, exit status 2
        # One line whatever the message quotes (a key or a file name may hold a newline).
        print(f"stringnet {args.command}: {str(exc).replace(chr(10), chr(92) + 'n')}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
