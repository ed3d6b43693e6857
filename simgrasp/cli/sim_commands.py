"""The benchmark's commands: ``run``, ``objects``, ``calibrate`` and ``report``."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from simgrasp.analysis.regression import ALPHA as REGRESSION_ALPHA
from simgrasp.analysis.regression import FLIP_RATE as REGRESSION_FLIP_RATE
from simgrasp.cli.arguments import (
    fraction,
    positive_float,
    positive_int,
    run_seed,
    seconds,
    seed_list,
    trial_count,
    worker_count,
)
from simgrasp.cli.commands import command_help
from simgrasp.errors import UserError
from simgrasp.output_paths import writable_file, writable_folder, write_text_atomically
from simgrasp.policies.registry import (
    DEFAULT_CHECKPOINT,
    make_labelled_policies,
    policy_label,
    policy_source,
)

#: ``--policy`` when none is given: the shipped detector checkpoint (``policies/default.pt``).
DEFAULT_POLICY = str(DEFAULT_CHECKPOINT)
#: ``--arrangement``'s choices: :data:`simgrasp.sim.clutter.ARRANGEMENTS`, spelled out so that
#: building the parser does not import the simulator.
ARRANGEMENTS = ("pile", "packed")


def register(subparsers: argparse._SubParsersAction) -> None:

    run = subparsers.add_parser(
        "run",
        help=command_help("run"),
        description="Run grasp trials in simulation; writes runs/<run-id>/trials.jsonl, "
        "summary.json and table.md.",
    )
    _add_trial_arguments(run, default_trials=10)
    run.add_argument(
        "--policy",
        default=DEFAULT_POLICY,
        help="a policy spec: a name (oracle, pca, or one an installed package adds), NAME:ARG, "
        "a checkpoint file (dispatched by the model type it stores), or "
        "package.module:factory[:ARG] (default: the shipped checkpoint policies/default.pt)",
    )
    run.add_argument(
        "--seeds",
        type=seed_list,
        metavar="S,S,...",
        help="run once per seed, each into --out/seed-S, then print each seed's rates and "
        "their mean +- sd (instead of --seed)",
    )
    run.add_argument(
        "--save-media",
        action="store_true",
        help="save each trial's view with its grasps (PNG) and a side-camera video (MP4)",
    )
    run.set_defaults(func=run_command)

    compare = subparsers.add_parser(
        "compare",
        help=command_help("compare"),
        description="Each policy runs the same objects, poses and seeds; prints success rates "
        "with Wilson 95% intervals and an exact McNemar test for each pair.",
    )
    compare.add_argument(
        "policies", nargs="+", help="two or more policy specs (as run's --policy takes)"
    )
    _add_trial_arguments(compare, default_trials=10)
    compare.add_argument(
        "--save-media",
        action="store_true",
        help="save each trial's picture and video; the disagreeing trials link theirs",
    )
    compare.set_defaults(func=compare_command)

    regress = subparsers.add_parser(
        "regress",
        help=command_help("regress"),
        description="Runs the baseline's trial list with --policy, pairs every trial with the "
        "baseline's outcome and fails (exit 1) when a one-sided exact sign test on the trials "
        "that changed says the policy got worse; exit 0 when it did not, 2 for anything else. "
        "--update runs a trial list (the options below) and writes it, with every outcome, as "
        "the baseline at --baseline. --plan prints the trials per object a --drop needs.",
    )
    regress.add_argument("--policy", default=DEFAULT_POLICY, help="a policy spec (as run's)")
    regress.add_argument(
        "--baseline",
        type=Path,
        help="the baseline file (default: the shipped results/baselines/<label>.json; "
        "--update needs it given)",
    )
    regress.add_argument(
        "--update", action="store_true", help="run the trial list and write it as the baseline"
    )
    regress.add_argument("--json", type=Path, help="write the verdict as JSON here")
    regress.add_argument("--junit", type=Path, help="write the verdict as JUnit XML here")
    regress.add_argument(
        "--alpha",
        type=fraction,
        default=REGRESSION_ALPHA,
        help=f"one-sided significance level of the gate ({REGRESSION_ALPHA:g})",
    )
    regress.add_argument(
        "--flip-rate",
        type=fraction,
        default=REGRESSION_FLIP_RATE,
        help="how often two policies of equal quality disagree on a trial, each way, for the "
        f"detectable drop ({REGRESSION_FLIP_RATE:g})",
    )
    regress.add_argument(
        "--plan",
        action="store_true",
        help="print the trials per object that detect --drop with 80%% power, run nothing",
    )
    regress.add_argument(
        "--drop", type=fraction, default=0.05, help="with --plan: the drop to detect (0.05)"
    )
    regress.add_argument(
        "--objects", help="with --update or --plan: the objects (as run's; default all)"
    )
    regress.add_argument(
        "--trials", type=trial_count, help="with --update: trials per object (default 2)"
    )
    regress.add_argument("--seed", type=run_seed, help="with --update: run seed (default 0)")
    _add_policy_timeout(regress)
    regress.add_argument(
        "--protocol", help="with --update: paper (default), ideal or clutter (scenes)"
    )
    regress.add_argument(
        "--arrangement",
        choices=ARRANGEMENTS,
        help="with --update --protocol clutter: the scenes, pile (default) or packed",
    )
    regress.add_argument(
        "--calibrations",
        type=positive_int,
        help="with --update: calibration draws (default 1)",
    )
    regress.add_argument("--out", type=Path, help="run folder (default runs/<run-id>)")
    _add_progress_arguments(regress)
    _add_workers(regress)
    _add_folder_arguments(regress)
    regress.set_defaults(func=regress_command)

    endurance = subparsers.add_parser(
        "endurance",
        help=command_help("endurance"),
        description="Runs every library object x --trials with each policy in one process, "
        "one run folder per policy under --out, sampling resident memory after each trial; "
        "prints the error rows and the memory growth and writes endurance.json.",
    )
    endurance.add_argument(
        "--policies", nargs="+", default=["oracle", "pca", DEFAULT_POLICY], metavar="POLICY"
    )
    endurance.add_argument("--trials", type=trial_count, default=14, help="per object (14)")
    endurance.add_argument("--seed", type=run_seed, default=0)
    endurance.add_argument("--out", type=Path, required=True, help="output folder")
    endurance.set_defaults(func=endurance_command)

    objects = subparsers.add_parser("objects", help=command_help("objects"))
    objects.add_argument("--objects-dir", type=Path, help="list a folder of your own meshes")
    _add_decompose_timeout(objects)
    objects.set_defaults(func=objects_command)

    calibrate = subparsers.add_parser(
        "calibrate",
        help=command_help("calibrate"),
    )
    calibrate.add_argument(
        "--protocol", default="paper", help="paper (markers seen by the sensor) or ideal"
    )
    calibrate.add_argument("--seed", type=run_seed, default=0, help="the sensor noise's seed (0)")
    calibrate.set_defaults(func=calibrate_command)

    report = subparsers.add_parser("report", help=command_help("report"))
    report.add_argument(
        "run_dirs",
        type=Path,
        nargs="+",
        metavar="RUN_DIR",
        help="a folder written by 'simgrasp run'; several: runs that differ only in seed, "
        "summarised as each seed's success rate and mean ± sd",
    )
    report.add_argument(
        "--plot", action="store_true", help="also write rates.png, a bar chart per category"
    )
    report.add_argument(
        "--seeds-json", type=Path, metavar="PATH", help="write the seed table as JSON to PATH"
    )
    report.set_defaults(func=report_command)


def _add_progress_arguments(parser: argparse.ArgumentParser) -> None:
    """``--quiet`` and ``--verbose``: no progress, or a line per trial even on a terminal."""
    parser.add_argument("--quiet", action="store_true", help="no progress")
    parser.add_argument(
        "--verbose", action="store_true", help="a progress line per trial, even on a terminal"
    )


def _add_trial_arguments(parser: argparse.ArgumentParser, default_trials: int) -> None:
    """The options that define a trial list and where its results go."""
    from simgrasp.bench.protocol import DEFAULT_PROTOCOL, PROTOCOLS
    from simgrasp.sim.depth_sensor import DEPTH_SENSORS
    from simgrasp.sim.perturbation import PERTURBATION_KNOBS

    source = parser.add_mutually_exclusive_group()
    source.add_argument(
        "--objects",
        default="all",
        help="'familiar', 'unseen', 'all' (default), a category, or a comma list of names "
        "(see 'simgrasp objects')",
    )
    source.add_argument(
        "--objects-dir",
        type=Path,
        help="a folder of your own OBJ/STL meshes in metres; a sub-folder name is the category",
    )
    _add_decompose_timeout(parser)
    parser.add_argument(
        "--trials",
        type=trial_count,
        default=default_trials,
        help=f"trials per object ({default_trials}); under --protocol clutter, the number "
        "of scenes",
    )
    parser.add_argument("--seed", type=run_seed, default=0, help="run seed (0)")
    _add_policy_timeout(parser)
    parser.add_argument(
        "--calibrations",
        type=positive_int,
        metavar="K",
        help="camera calibration draws the trials are spread over (trial t of every object in "
        "draw t mod K, each draw's run folder RUN/draw-k/); default 5 under protocols that "
        "sense their calibration when --trials is 10 or more, else 1",
    )
    parser.add_argument(
        "--protocol",
        choices=list(PROTOCOLS),
        default=DEFAULT_PROTOCOL,
        help="sensing and selection preset: 'paper' (Kinect-like depth, calibration and table "
        "seen through it, only candidates scored above 0.5), 'ideal' (exact depth, exact "
        "calibration and table, top-1 fallback) or 'clutter' (paper's sensing on scenes of 3-6 "
        f"objects, grasped until clear or two failures in a row); default {DEFAULT_PROTOCOL}",
    )
    parser.add_argument(
        "--arrangement",
        choices=ARRANGEMENTS,
        help="the clutter scenes: 'pile' (dropped on each other, the default) or 'packed' "
        "(upright side by side); only with --protocol clutter",
    )
    parser.add_argument(
        "--depth-sensor",
        choices=list(DEPTH_SENSORS),
        help="override the protocol's depth model (a perturbation; recorded in every row)",
    )
    parser.add_argument(
        "--perturb",
        type=lambda text: [name for name in text.split(",") if name],
        default=[],
        metavar="KNOB,...",
        help="perturb every trial: "
        + "; ".join(f"'{name}' ({knob.describe()})" for name, knob in PERTURBATION_KNOBS.items())
        + "; recorded in every row",
    )
    parser.add_argument("--out", type=Path, help="output folder (default runs/<run-id>)")
    _add_progress_arguments(parser)
    _add_workers(parser)
    _add_folder_arguments(parser)


def _add_policy_timeout(parser: argparse.ArgumentParser) -> None:
    """``--policy-timeout`` (issue 29): the time limit of one call of an outside policy."""
    from simgrasp.policies.isolation import DEFAULT_CALL_TIMEOUT_S

    parser.add_argument(
        "--policy-timeout",
        type=seconds,
        default=DEFAULT_CALL_TIMEOUT_S,
        metavar="S",
        help="an outside policy (package.module:factory, another package's entry point) runs "
        "in a child process; a call longer than S seconds is killed and its trial recorded "
        f"as policy_timeout ({DEFAULT_CALL_TIMEOUT_S:g}; recorded in run.json)",
    )


def _policy_limits(args: argparse.Namespace):
    """The :class:`~simgrasp.policies.isolation.PolicyLimits` of ``--policy-timeout``."""
    from simgrasp.policies.isolation import PolicyLimits

    return PolicyLimits(call_timeout_s=args.policy_timeout)


def _add_workers(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--workers",
        type=worker_count,
        help="worker processes running trials (default 1; with --backend ray, one per CPU of "
        "the cluster): each builds the policy from its spec; the rows are the same as with one",
    )
    parser.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="'local': worker processes of this machine (default); 'ray': Ray actors, on a "
        'local Ray runtime or the cluster of --address (needs pip install -e ".[ray]")',
    )
    parser.add_argument(
        "--address",
        metavar="ADDR",
        help="with --backend ray: the cluster to join ('auto' for the one 'ray start' joined "
        "here, or HOST:PORT of its head); default: start a local Ray runtime",
    )


def _execution(args: argparse.Namespace, progress: bool = True):
    """How the run executes, from ``--workers``, ``--backend``, ``--address``, ``--resume``,
    ``--overwrite``, ``--quiet`` and ``--save-media`` (those the command has)."""
    from simgrasp.bench.ray_backend import RayBackend
    from simgrasp.bench.runs import Execution

    if args.backend != "ray" and args.address is not None:
        raise UserError("--address names a Ray cluster: use it with --backend ray")
    ray = args.backend == "ray"
    return Execution(
        mode=_folder_mode(args),
        workers=args.workers if ray else args.workers or 1,
        backend=RayBackend(args.address) if ray else None,
        progress=progress and not getattr(args, "quiet", False),
        verbose=getattr(args, "verbose", False),
        save_media=getattr(args, "save_media", False),
    )


def _add_decompose_timeout(parser: argparse.ArgumentParser) -> None:
    from simgrasp.objects.isolated import DEFAULT_TIMEOUT_S

    parser.add_argument(
        "--decompose-timeout",
        type=positive_float,
        default=DEFAULT_TIMEOUT_S,
        metavar="S",
        help="the CPU time [s] a mesh of --objects-dir may spend in preparation (stable "
        "poses, repair, the convex decomposition chain, over all its child processes); past "
        f"it the mesh is skipped with its reason ({DEFAULT_TIMEOUT_S:g})",
    )


def _add_folder_arguments(parser: argparse.ArgumentParser) -> None:
    """``--resume`` and ``--overwrite``: what to do with rows already in ``--out``."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument(
        "--resume",
        action="store_true",
        help="keep the trials already in --out (run with the same arguments) and run the rest",
    )
    group.add_argument(
        "--overwrite", action="store_true", help="replace the trials already in --out"
    )


def _folder_mode(args: argparse.Namespace):
    from simgrasp.bench.run_folder import FolderMode

    if args.resume and args.out is None:
        raise UserError("--resume needs --out RUN_DIR, the run to continue")
    if args.resume:
        return FolderMode.RESUME
    return FolderMode.OVERWRITE if args.overwrite else FolderMode.NEW


def _resume_command(args: argparse.Namespace, out: Path) -> str:
    """The command line that continues this run: its own arguments, ``--resume``, ``--out``."""
    tokens = [t for t in args.argv if t not in ("--resume", "--overwrite")]
    if not any(t == "--out" or t.startswith("--out=") for t in tokens):
        tokens += ["--out", str(out)]
    return shlex.join(["simgrasp", *tokens, "--resume"])


def _origin(args: argparse.Namespace, spec: str, seed: int, out: Path):
    from simgrasp.bench.runner import RunOrigin

    return RunOrigin(
        seed=seed,
        policy_source=policy_source(spec),
        resume_hint=_resume_command(args, out),
        command=shlex.join(["simgrasp", *args.argv]),
    )


def _trial_config(args: argparse.Namespace):
    """The :class:`TrialConfig` of ``--protocol``, its depth model replaced by
    ``--depth-sensor`` when given, with the knobs of ``--perturb``."""
    from dataclasses import replace

    from simgrasp.bench.protocol import get_protocol
    from simgrasp.bench.trial import TrialConfig
    from simgrasp.sim.clutter import ClutterConfig
    from simgrasp.sim.perturbation import combined_perturbations

    protocol = get_protocol(args.protocol)
    if args.depth_sensor is not None:
        protocol = replace(protocol, depth_sensor=args.depth_sensor)
    if args.arrangement is not None and not protocol.clutter:
        raise UserError(f"--arrangement needs --protocol clutter (got {protocol.name})")
    clutter = ClutterConfig(arrangement=args.arrangement or "pile") if protocol.clutter else None
    return TrialConfig(
        protocol=protocol, perturbations=combined_perturbations(args.perturb), clutter=clutter
    )


def _default_run_dir(kind: str, seed: int | str) -> Path:
    """Where a run goes without ``--out``: ``runs/<time>-<kind>-s<seed>`` under the working
    directory (``results/`` is for committed records)."""
    return Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}-{kind}-s{seed}"


def _user_objects(args: argparse.Namespace) -> list:
    """The usable meshes of ``--objects-dir``, each decomposition in a child process with
    ``--decompose-timeout``; progress and warnings go to stderr."""
    from simgrasp.objects.user_meshes import MeshPreparation, load_objects_dir

    assets, warnings = load_objects_dir(
        args.objects_dir,
        preparation=MeshPreparation(decompose_timeout_s=args.decompose_timeout),
        progress=lambda line: print(f"simgrasp: {line}", file=sys.stderr, flush=True),
    )
    for warning in warnings:
        print(f"simgrasp: warning: {warning}", file=sys.stderr)
    return assets


def _select_objects(args: argparse.Namespace) -> list:
    from simgrasp.objects import load_library

    if args.objects_dir is not None:
        return _user_objects(args)
    return load_library().select(args.objects)


def run_command(args: argparse.Namespace) -> int:
    import json

    from simgrasp.analysis.draws import format_draws
    from simgrasp.analysis.report import format_report
    from simgrasp.analysis.seeds import format_seed_table, summarize_seeds
    from simgrasp.bench.runs import run_policy

    execution = _execution(args)
    config = _trial_config(args)
    calibrations = _calibrations(args, config)
    [(policy_name, _, policy)], _ = make_labelled_policies([args.policy], _policy_limits(args))
    seeds = args.seeds or [args.seed]
    kind_seed = args.seed if args.seeds is None else "s".join(map(str, args.seeds))
    out = writable_folder(args.out or _default_run_dir(policy_name, kind_seed), "--out")
    objects = _select_objects(args)
    if config.protocol.clutter and args.seeds is not None:
        raise UserError("--seeds summarises single-object runs; run clutter seeds one by one")
    summaries = []
    for seed in seeds:
        run_dir = out if args.seeds is None else out / f"seed-{seed}"
        draws = f", {calibrations} calibration draws" if calibrations > 1 else ""
        print(
            f"simgrasp run: {len(objects)} objects x {args.trials} "
            f"{'scenes' if config.protocol.clutter else 'trials'}, policy "
            f"{policy_name}, seed {seed}{draws}, protocol {config.protocol.name} (depth "
            f"{config.depth_sensor}) -> {run_dir}",
            file=sys.stderr,
        )
        summary = run_policy(
            objects, args.trials, config, policy_name, policy, run_dir, execution,
            _origin(args, args.policy, seed, run_dir), args.policy, calibrations=calibrations,
        )  # fmt: skip
        summaries.append(summary)
        print(format_report(summary), end="")
        if "calibration_draws" in summary:
            print("\n" + format_draws(summary["calibration_draws"]), end="")
        print(f"results: {run_dir}")
    if args.seeds is not None:
        spread = summarize_seeds(summaries, seeds)
        write_text_atomically(out / "seeds.json", json.dumps(spread, indent=2) + "\n")
        print(format_seed_table(spread), end="")
        print(f"seeds: {out / 'seeds.json'}")
    return 0


def compare_command(args: argparse.Namespace) -> int:
    from simgrasp.bench.runs import run_comparison

    execution = _execution(args)
    config = _trial_config(args)
    calibrations = _calibrations(args, config)
    out = writable_folder(args.out or _default_run_dir("compare", args.seed), "--out")
    objects = _select_objects(args)
    policies, notes = make_labelled_policies(args.policies, _policy_limits(args))  # fail early
    for note in notes:
        print(f"simgrasp compare: {note}", file=sys.stderr)
    run_comparison(
        policies,
        objects,
        args.trials,
        config,
        out,
        scope=args.objects_dir.name if args.objects_dir else f"{args.objects} objects",
        execution=execution,
        origin=lambda spec: _origin(args, spec, args.seed, out),
        announce=lambda line: print(f"simgrasp compare: {line}", file=sys.stderr),
        calibrations=calibrations,
    )
    print((out / "compare.md").read_text(), end="")
    print(f"results: {out}")
    return 0


def _calibrations(args: argparse.Namespace, config) -> int:
    """``--calibrations``, or the run's default draws (:func:`default_calibrations`)."""
    from simgrasp.bench.runs import default_calibrations

    return args.calibrations or default_calibrations(args.trials, config)


def regress_command(args: argparse.Namespace) -> int:
    from simgrasp.analysis.regression import (
        Baseline,
        RegressionSpec,
        baseline_path,
        plan_trials,
        read_baseline,
        write_junit,
    )
    from simgrasp.bench.runs import run_regression
    from simgrasp.objects import load_library
    from simgrasp.policies import make_policy

    list_options = ("objects", "trials", "seed", "protocol", "calibrations", "arrangement")
    if args.plan:
        objects = len(load_library().select(args.objects or "all"))
        needed = plan_trials(args.drop, objects, args.alpha, args.flip_rate)
        what = f"a drop of {100 * args.drop:g} points on {objects} objects"
        if needed is None:
            print(f"{what}: not detectable with up to 1024 trials per object")
        else:
            print(
                f"{what} needs {needed} trials per object ({needed * objects} trials) for "
                f"80% power at alpha {args.alpha:g}, if equal policies disagree on "
                f"{100 * args.flip_rate:g}% of trials each way: --update --trials {needed}"
            )
        return 0
    given = [f"--{o}" for o in list_options if getattr(args, o) is not None]
    if given and not args.update:
        raise UserError(
            f"{', '.join(given)} define a new trial list: use them with --update (a baseline "
            "fixes the list it is judged on)"
        )
    policy = make_policy(args.policy, _policy_limits(args))  # an unknown one is named first
    label = policy_label(args.policy)
    if args.update and args.baseline is None:
        raise UserError(
            f"--update writes a baseline: give --baseline PATH (the shipped one of this policy "
            f"is {baseline_path(label)})"
        )
    for option in ("json", "junit"):
        if getattr(args, option) is not None:
            writable_file(getattr(args, option), f"--{option}")
    path = args.baseline or baseline_path(label)
    update = None
    if args.update:
        defaults = RegressionSpec()
        update = RegressionSpec(
            **{
                o: getattr(args, o) if getattr(args, o) is not None else getattr(defaults, o)
                for o in list_options
            }  # fmt: skip
        )
    seed = update.seed if update is not None else read_baseline(path).spec.seed
    run_dir = writable_folder(args.out or _default_run_dir(f"regress-{label}", seed), "--out")
    result = run_regression(
        label, args.policy, policy, path, run_dir, update, _execution(args),
        origin=lambda seed: _origin(args, args.policy, seed, run_dir),
        alpha=args.alpha, flip_rate=args.flip_rate,
    )  # fmt: skip
    if isinstance(result, Baseline):
        print(f"baseline {path}: {result.summary()}")
        return 0
    print(result.line())
    if args.json is not None:
        record = {"policy": label, "spec": args.policy, "baseline": str(path), **result.to_dict()}
        write_text_atomically(args.json, json.dumps(record, indent=2) + "\n")
    if args.junit is not None:
        write_junit(args.junit, result, f"{label} against {path.name}")
    return 0 if result.passed else 1


def endurance_command(args: argparse.Namespace) -> int:
    from simgrasp.bench.endurance import run_endurance
    from simgrasp.objects import load_library

    out = writable_folder(args.out, "--out")
    objects = load_library().select("all")

    def log(line: str) -> None:
        print(f"simgrasp endurance: {line}", file=sys.stderr, flush=True)

    result = run_endurance(objects, args.trials, args.policies, out, args.seed, log)
    print(f"{result.trials} trials in {result.wall_s:.0f} s ({out / 'endurance.json'})")
    for label, (first_mb, last_mb) in result.memory_mb.items():
        print(
            f"  {label:<12} error rows {result.errors[label]}, successes "
            f"{result.successes[label]}, resident memory {first_mb:.0f} -> {last_mb:.0f} MB "
            f"({result.growth_mb_per_100_trials[label]:+.2f} MB per 100 trials)"
        )
    return 0 if not any(result.errors.values()) else 1


def objects_command(args: argparse.Namespace) -> int:
    from simgrasp.objects import load_library

    assets = _user_objects(args) if args.objects_dir is not None else load_library().select("all")
    print(
        f"{'name':<18} {'category':<11} {'split':<9} {'size (cm)':<18} {'mass (g)':>8}  "
        "material (friction)"
    )
    for asset in assets:
        size = " x ".join(f"{100 * s:.1f}" for s in asset.size_m)
        low, high = asset.friction_range
        print(
            f"{asset.name:<18} {asset.category:<11} {asset.split:<9} {size:<18} "
            f"{1000 * asset.mass_kg:>8.0f}  {asset.material} ({low:.2f}-{high:.2f})"
        )
    return 0


def calibrate_command(args: argparse.Namespace) -> int:
    import numpy as np

    from simgrasp.bench.protocol import get_protocol
    from simgrasp.bench.runner import protocol_calibration
    from simgrasp.bench.trial import TrialConfig

    calibration = protocol_calibration(TrialConfig(protocol=get_protocol(args.protocol)), args.seed)
    seen = f"seen through the {calibration.sensor} sensor" if calibration.sensor else "exact"
    print(
        "4-point calibration (markers at O, O+(L,0,0), O+(0,L,0), O+(L,L,L), L = 0.15 m), "
        f"protocol {args.protocol}, seed {args.seed}: markers {seen}"
    )
    print("T_robot_camera (optical camera frame -> robot frame):")
    print(np.array2string(calibration.T_robot_camera, precision=5, suppress_small=True))
    per_point = ", ".join(f"{1000 * r:.3f}" for r in calibration.point_residuals_m)
    print(f"residual: {1000 * calibration.residual_m:.3f} mm RMS (per point: {per_point} mm)")
    print(
        f"error: {1000 * calibration.error_m:.3f} mm RMS over a workspace grid, against the "
        "true camera pose"
    )
    return 0


def report_command(args: argparse.Namespace) -> int:
    import json

    from simgrasp.analysis.draws import draw_folders, read_run, write_pooled_report
    from simgrasp.analysis.report import format_report, read_trials, write_report
    from simgrasp.analysis.seeds import (
        check_same_runs,
        format_seed_table,
        run_seeds,
        summarize_seeds,
    )
    from simgrasp.output_paths import writable_file

    if args.seeds_json is not None:
        writable_file(args.seeds_json, "--seeds-json")
    seeds = run_seeds(args.run_dirs)
    runs = {run_dir: read_run(run_dir) for run_dir in args.run_dirs}
    check_same_runs({str(run_dir): rows for run_dir, rows in runs.items()})
    summaries = []
    for run_dir, rows in runs.items():
        draws = draw_folders(run_dir)
        for draw in draws:
            write_report(draw, read_trials(draw))
        summary = write_pooled_report(run_dir) if draws else write_report(run_dir, rows)
        summaries.append(summary)
        print(format_report(summary), end="")
        if args.plot:
            from simgrasp.analysis.plots import plot_summary

            print(f"plot: {plot_summary(summary, run_dir / 'rates.png')}")
    if len(runs) > 1 or args.seeds_json is not None:
        spread = summarize_seeds(summaries, seeds)
        print("\n" + format_seed_table(spread), end="")
        if args.seeds_json is not None:
            write_text_atomically(args.seeds_json, json.dumps(spread, indent=2) + "\n")
    return 0


def add_bench_trials_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``simgrasp bench trials``."""
    from simgrasp.bench.protocol import DEFAULT_PROTOCOL, PROTOCOLS

    parser.add_argument("--policy", default=DEFAULT_POLICY, help="a policy spec (as run's)")
    parser.add_argument("--objects", default="all", help="objects, as run's --objects (all)")
    parser.add_argument("--trials", type=trial_count, default=1, help="trials per object (1)")
    parser.add_argument("--seed", type=run_seed, default=0, help="run seed (0)")
    parser.add_argument(
        "--protocol",
        choices=[name for name, p in PROTOCOLS.items() if not p.clutter],
        default=DEFAULT_PROTOCOL,
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        nargs="+",
        default=[1, 2],
        metavar="N",
        help="worker counts to time whole runs at (1 2)",
    )
    parser.add_argument("--json", type=Path, help="write the report as JSON here")
    parser.set_defaults(func=bench_trials_command, objects_dir=None)


def bench_trials_command(args: argparse.Namespace) -> int:
    import json

    from simgrasp.bench.protocol import get_protocol
    from simgrasp.bench.runner import trial_list
    from simgrasp.bench.trial import TrialConfig
    from simgrasp.bench.trial_cost import (
        format_trial_cost,
        measure_throughput,
        measure_trial_cost,
        trial_cost_report,
    )
    from simgrasp.policies import make_policy
    from simgrasp.provenance import git_revision, machine_description

    json_path = writable_file(args.json, "--json") if args.json else None
    policy_name = policy_label(args.policy)
    policy = make_policy(args.policy)
    config = TrialConfig(protocol=get_protocol(args.protocol))
    specs = trial_list(_select_objects(args), args.trials, args.seed)
    print(f"simgrasp bench trials: {len(specs)} trials metered in this process", file=sys.stderr)
    cost = measure_trial_cost(specs, policy_name, policy, config, args.seed)
    print(f"timing whole runs at {args.workers} workers", file=sys.stderr)
    throughput = measure_throughput(
        specs, policy_name, policy, args.policy, config, args.workers, args.seed
    )
    about = {
        "policy": policy_name,
        "protocol": args.protocol,
        "objects": args.objects,
        "trials_per_object": args.trials,
        "seed": args.seed,
        "machine": machine_description(),
        "revision": git_revision(),
    }
    report = trial_cost_report(cost, throughput, about)
    print(format_trial_cost(report))
    if json_path is not None:
        write_text_atomically(json_path, json.dumps(report, indent=2) + "\n")
        print(f"wrote {json_path}")
    return 0
