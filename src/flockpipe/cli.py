"""The ``flockpipe`` command: simulate one model, inspect an artifact, benchmark a model.

flockpipe simulate MODEL --n N --runs R --seed S --traj {static,eight} --out FILE
flockpipe simulate mma --n N --calibration results/calibration/motor.parquet --out FILE
flockpipe inspect FILE
flockpipe bench MODEL --n N

--config takes a partial YAML file merged over config/config.yaml (the paper's values).
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from flockpipe import __version__
from flockpipe.configcheck import (
    ConfigError,
    check_changed,
    check_config,
    check_value,
    load_schema,
    merge_config,
    validate_config,
)
from flockpipe.models.loader import model_stages
from flockpipe.registry import MODELS, MOTOR_MODELS
from flockpipe.scenario import MAIN_CASE, TRAJECTORIES, Controller, Robot, Scenario

if TYPE_CHECKING:  # the call's module reads tables (pandas); it is imported where one is made
    from flockpipe.calibration.inputs import ModelCall

# --set NAME -> the config key that Scenario.from_config reads into that scenario parameter. The
# key's schema entry gives the parameter's type and range; configcheck's rules about the key give
# what it must satisfy with the others. (The trajectory kind is --traj.)
SET_KEYS: dict[str, str] = {
    **{name: f"robot.{name}" for name in Robot.__dataclass_fields__},
    "range": "sensing.range",
    "control_period": "sensing.control_period",
    "board_range_noise": "sensing.board.range_noise",
    "board_bearing_noise": "sensing.board.bearing_noise",
    "board_loss_probability": "sensing.board.loss_probability",
    "board_max_missed": "sensing.board.max_missed",
    "range_noise": "sensing.aggregated.range_noise",
    "bearing_noise": "sensing.aggregated.bearing_noise",
    **{name: f"controller.{name}" for name in Controller.__dataclass_fields__},
    "amplitude": "trajectory.amplitude",
    "period": "trajectory.period",
    "n_steps": "experiment.n_steps",
    "k_start": "experiment.k_start",
    "eps": "metrics.eps",
    "ks": "metrics.k",
    "motor_gain": "mma.motor_gain",
}


# the --set names whose values a motor calibration sets (calibration.motor.PARAMETERS)
MOTOR_SET_NAMES = ("motor_gain", "range_noise", "bearing_noise")
# tables with at most this many rows are printed whole by ``flockpipe inspect`` (--max-rows)
INSPECT_MAX_ROWS = 40
# and of a larger one, its first rows
INSPECT_HEAD_ROWS = 10


class _HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keeps the description's line breaks and appends "(default: X)" to every option that has
    a default; an option without one (None) says in its own help what it falls back to."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None:
            return action.help
        return super()._get_help_string(action)


def _check_keys(over: dict[str, Any], path: str) -> None:
    """Raise ConfigError naming the first key of the overlay ``over`` the config schema lacks,
    with the keys its section has (a typo would otherwise merge in and fail less clearly)."""

    def walk(node: dict[str, Any], schema: dict[str, Any], prefix: str) -> None:
        props = schema.get("properties")
        if props is None:  # a free-form mapping: the schema's own validation judges it
            return
        for key, value in node.items():
            dotted = f"{prefix}{key}"
            if key not in props:
                where = f"section {prefix[:-1]!r}" if prefix else "the config"
                raise ConfigError(
                    f"{path}: unknown config key {dotted!r}; the keys of {where} are "
                    f"{', '.join(sorted(props))}"
                )
            if isinstance(value, dict):
                walk(value, props[key], f"{dotted}.")

    walk(over, load_schema(), "")


def _load_config(path: str) -> dict[str, Any]:
    """config/config.yaml with the --config file ``path`` merged over it (:func:`merge_config`),
    checked as the workflow checks its config: the overlay's keys, the schema, then the rules."""
    import yaml

    from flockpipe.configdoc import CONFIG

    with open(path) as fh:
        over = yaml.safe_load(fh)
    if over is None:
        over = {}
    if not isinstance(over, dict):
        raise ConfigError(f"{path}: a config overlay must be a mapping, got {type(over).__name__}")
    _check_keys(over, path)
    with open(CONFIG) as fh:
        config = merge_config(yaml.safe_load(fh), over)
    validate_config(config)
    check_config(config)
    return config


def _load_scenario(args: argparse.Namespace) -> Scenario:
    if args.config:
        scen = Scenario.from_config(_load_config(args.config), traj=args.traj)
    else:  # the same values as config/config.yaml (a test checks it)
        scen = Scenario().with_(kind=args.traj)
    overrides = dict(args.set or [])
    if args.k:
        overrides["ks"] = tuple(args.k)
    if args.steps:
        overrides["n_steps"] = args.steps
    scen = scen.with_(**overrides) if overrides else scen
    check_changed(_scenario_config(scen), {SET_KEYS[name] for name, _ in args.set or []})
    return scen


def scenario_param(scen: Scenario, name: str) -> Any:
    """The scenario parameter ``name``, found where Scenario.with_ sets it."""
    for obj in (scen, scen.robot, scen.sensing, scen.controller, scen.trajectory):
        if name in obj.__dataclass_fields__:
            return getattr(obj, name)
    raise KeyError(name)


def _scenario_config(scen: Scenario) -> dict[str, Any]:
    """The config keys of SET_KEYS with the scenario's values, nested as in the config."""
    config: dict[str, Any] = {}
    for name, key in SET_KEYS.items():
        *sections, leaf = key.split(".")
        node = config
        for section in sections:
            node = node.setdefault(section, {})
        value = scenario_param(scen, name)
        node[leaf] = list(value) if isinstance(value, tuple) else value
    return config


def _integer(text: str, minimum: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
    return value


def _count(text: str) -> int:
    """argparse type of N, runs, steps, k, repeat: an integer >= 1."""
    return _integer(text, 1)


def _seed(text: str) -> int:
    """argparse type of the root seed: an integer >= 0 (SeedSequence entropy)."""
    return _integer(text, 0)


# leading positional parameters of a model's stages, which no --option sets
_STAGE_ARGS = {"setup": 2, "run": 3}  # (scenario, n_robots); (setup, n_runs, seed)


def _check_options(model: str, stages: list[Any], options: dict[str, Any]) -> None:
    """Refuse a --option that none of the model's ``stages`` (its setup, and for simulate its
    run) takes (before any work is done). The run's progress callback is the CLI's own."""
    import inspect

    known: list[str] = []
    named = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    for stage in stages:
        params = inspect.signature(stage).parameters
        if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
            return
        fixed = set(getattr(stage, "keywords", {}) or {})
        lead = _STAGE_ARGS[getattr(stage, "func", stage).__name__]
        known += [
            n
            for n, p in list(params.items())[lead:]
            if n not in fixed and n != "progress" and p.kind in named
        ]
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise ValueError(
            f"model {model!r} has no option {', '.join(map(repr, unknown))}; "
            f"its options are {known}"
        )


def _parse_assignment(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def _set_assignment(text: str) -> tuple[str, Any]:
    """argparse type of --set: NAME=VALUE with a known NAME and a value its schema entry allows.

    A list comes back as a tuple, the type of the scenario's list parameters (``ks``): a
    scenario must stay hashable.
    """
    name, value = _parse_assignment(text)
    if name not in SET_KEYS:
        raise argparse.ArgumentTypeError(
            f"unknown parameter {name!r}; valid names: {', '.join(sorted(SET_KEYS))}"
        )
    try:
        check_value(SET_KEYS[name], value, label=name)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(f"{exc} (config key {SET_KEYS[name]})") from None
    return name, tuple(value) if isinstance(value, list) else value


def _model_options(args: argparse.Namespace) -> dict[str, Any]:
    return dict(_parse_assignment(a) for a in args.option or [])


def _model_call(args: argparse.Namespace, scen: Scenario, *stages: Any) -> ModelCall:
    """The call of the model (:func:`flockpipe.calibration.inputs.model_call`) that the
    arguments ask for: the --option values, with calibration tables (``transitions``,
    ``gamma``, ``gmm``, ``lattice`` = PATH) read into the numbers the model takes, and
    --calibration's motor table applied to the scenario. uM-R's lattice without a table is
    solved from ``--option d0=...`` (default 0.5 m). A table made with other parameters, or
    one the model does not read (its registry record), is refused. ``stages``: the model's
    setup, then the stages whose keywords an option may also be."""
    from flockpipe.calibration.inputs import model_call, split_inputs

    options, tables = split_inputs(_model_options(args))
    lattice_d0 = {"d0"} if args.model == "mmr-lattice" else set()
    _check_options(args.model, stages, {k: v for k, v in options.items() if k not in lattice_d0})
    _check_motor(args, scen)
    consumer = getattr(args, "out", None) or f"flockpipe {args.command}"
    return model_call(
        args.model, scen, args.n, options=options, tables=tables, motor=args.calibration,
        consumer=consumer,
    )  # fmt: skip


def _add_model_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", choices=sorted(MODELS), help="model to run")
    p.add_argument("--n", type=_count, required=True, help="number of robots N")
    p.add_argument(
        "--traj", choices=TRAJECTORIES, default=MAIN_CASE.traj, help="reference trajectory"
    )
    p.add_argument("--seed", type=_seed, default=2023, help="root seed, an integer >= 0")
    p.add_argument(
        "--config",
        metavar="YAML",
        help=(
            "config overlay: a partial YAML file whose keys are merged over config/config.yaml "
            "(mappings key by key, lists replaced), e.g. 'controller: {k_u: 0.4}'; a key the "
            "config schema lacks is an error (default: config/config.yaml as it is)"
        ),
    )
    p.add_argument(
        "--k",
        type=_count,
        nargs="+",
        help="metric neighbour counts k (default: the config's metrics.k, [3])",
    )
    p.add_argument(
        "--steps",
        type=_count,
        help="control steps per run (default: the config's experiment.n_steps, 2400)",
    )
    p.add_argument(
        "--set",
        action="append",
        type=_set_assignment,
        metavar="NAME=VALUE",
        help=(
            "override a scenario parameter, e.g. --set k_u=0.4 (repeatable); checked against the "
            "config schema's type and range and, with the values it meets, the cross-key rules "
            "of the config (k_start < n_steps, ...) (default: none)"
        ),
    )
    p.add_argument(
        "--option",
        action="append",
        metavar="KEY=VALUE",
        help=(
            "model option, e.g. --option transitions=results/calibration/transitions.parquet "
            "(default: none)"
        ),
    )
    p.add_argument(
        "--calibration",
        metavar="PARQUET",
        help=(
            f"the models that take it only ({', '.join(MOTOR_MODELS)}): the motor "
            "calibration table (results/calibration/motor.parquet) whose motor_gain and sensor "
            "sigmas the run uses, as the workflow's runs of these models do (default: none; "
            "they run uncalibrated, with the config's mma.motor_gain and nominal sigmas)"
        ),
    )


def _check_motor(args: argparse.Namespace, scen: Scenario) -> None:
    """Refuse --calibration with a --set of the values it sets; say on stderr when a model
    that takes the motor table runs without one (with the configured coefficient and nominal
    sigmas; its metadata then records ``motor_calibration: None``)."""
    if args.calibration is not None:
        clash = sorted({name for name, _ in args.set or []} & set(MOTOR_SET_NAMES))
        if clash:
            raise ValueError(
                f"--calibration sets {', '.join(MOTOR_SET_NAMES)}; do not --set {', '.join(clash)}"
            )
    elif args.model in MOTOR_MODELS:
        print(
            f"flockpipe {args.command}: note: {args.model} is uncalibrated (motor_gain = "
            f"{scen.motor_gain:g}, range_noise = {scen.sensing.range_noise:g}, bearing_noise = "
            f"{scen.sensing.bearing_noise:g}); --calibration results/calibration/motor.parquet "
            "runs it as the workflow does",
            file=sys.stderr,
        )


def _calibration_metadata(args: argparse.Namespace, call: ModelCall) -> dict[str, Any]:
    """The metadata that records a run's motor table: its path, or None for a model that
    takes one and ran without it; nothing for the other models."""
    if args.model in MOTOR_MODELS and args.calibration is None:
        return {"motor_calibration": None}
    return dict(call.metadata)


# seconds a simulate call runs before its progress bar appears, and between refreshes
PROGRESS_DELAY_S = 2.0
PROGRESS_REFRESH_S = 1.0


@contextmanager
def _run_progress(total: int, desc: str, enabled: bool) -> Iterator[Callable[[], None] | None]:
    """A progress bar of runs on stderr (runs done, elapsed, time left), as a callback for the
    model to call once per finished run; None when ``enabled`` is false.

    The bar appears only once the call has run PROGRESS_DELAY_S, so short calls print nothing,
    and a thread redraws it every PROGRESS_REFRESH_S so that the elapsed time moves between two
    runs. It only draws: the model's runs, seeds and numbers are the same with or without it.
    """
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="run", file=sys.stderr, delay=PROGRESS_DELAY_S)
    stop = threading.Event()

    def redraw() -> None:
        if stop.wait(PROGRESS_DELAY_S):
            return
        while True:
            bar.refresh()
            if stop.wait(PROGRESS_REFRESH_S):
                return

    thread = threading.Thread(target=redraw, daemon=True)
    thread.start()
    try:
        yield lambda: bar.update(1)
    finally:
        stop.set()
        thread.join()
        bar.close()


def _show_progress(args: argparse.Namespace) -> bool:
    """--progress / --no-progress, else whether stderr (where the bar is drawn) is a terminal."""
    if args.progress is not None:
        return args.progress
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


def cmd_simulate(args: argparse.Namespace) -> int:
    import inspect

    from flockpipe.io import write_table

    scen = _load_scenario(args)
    stages = model_stages(args.model)
    call = _model_call(args, scen, *stages)
    # models that run their runs one by one report each finished run (sub-uM); the others
    # (one batched kernel, or fast) get no bar
    reports = "progress" in inspect.signature(stages.run).parameters
    enabled = reports and _show_progress(args)
    t0 = time.perf_counter()
    with _run_progress(args.runs, f"{args.model} N={args.n}", enabled) as progress:
        extra = {"progress": progress} if progress is not None else {}
        res = call.simulate(args.runs, args.seed, **extra)
    wall = time.perf_counter() - t0
    calibration = _calibration_metadata(args, call)
    meta = {**res.metadata, **calibration, "k_start": scen.k_start, "wall_s": round(wall, 3)}
    write_table(res.metrics, args.out, "metrics", **meta)
    print(f"wrote {args.out}: {len(res.metrics)} rows in {wall:.2f} s")
    if args.traj_out and res.traj is not None:
        write_table(res.traj, args.traj_out, "traj", **meta)
        print(f"wrote {args.traj_out}: {len(res.traj)} rows")
    return 0


def inspect_k_start(meta: dict[str, Any], last_step: int) -> tuple[int, str]:
    """The first step of the eq. 5 means of a metrics artifact, and where it came from.

    The k_start its metadata stores (top level, as the workflow and ``flockpipe simulate``
    write it, or under ``params``) whatever the run's length; a file that stores none gets the
    default k_start when it has more steps than that, else step 0 (a short foreign run would
    otherwise have no step to average). A stored k_start past ``last_step`` is used too: the
    caller reports that no step is left rather than silently averaging other steps.
    """
    stored = meta.get("k_start", (meta.get("params") or {}).get("k_start"))
    if stored is not None:
        return int(stored), "the stored k_start"
    default = Scenario().k_start
    if last_step > default:
        return default, f"no k_start stored; the default {default}"
    return 0, f"no k_start stored and only {last_step} steps; from the first"


def _format_value(value: Any) -> str:
    """A table cell for ``flockpipe inspect``: floats to 4 significant digits."""
    return f"{value:.4g}"


def cmd_inspect(args: argparse.Namespace) -> int:
    import pyarrow.parquet as pq

    from flockpipe.io import ArtifactError, read_metadata
    from flockpipe.provenance import VERSIONS_KEY, version_label

    path = Path(args.file)
    try:
        meta = read_metadata(path)
        pf = pq.ParquetFile(path)
    except (ArtifactError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    n_rows = pf.metadata.num_rows
    print(f"file: {path}")
    print(f"rows: {n_rows}")
    print("schema:")
    for field in pf.schema_arrow:
        print(f"  {field.name}: {field.type}")
    print("metadata:")
    for key, value in meta.items():
        if key != VERSIONS_KEY:
            print(f"  {key}: {value}")
    versions = meta.get(VERSIONS_KEY)
    if versions is None:
        print("versions: not recorded (written before versions were recorded)")
    else:
        print("versions:")
        for name, version in versions.items():
            print(f"  {name}: {version_label(version)}")
    names = pf.schema_arrow.names
    if "mc" in names and "md" in names and "step" in names:
        from flockpipe.metrics import summary_over_runs, time_mean

        df = pf.read(
            columns=[c for c in ("run", "step", "k", "mc", "md") if c in names]
        ).to_pandas()
        last_step = int(df["step"].max())
        k_start, source = inspect_k_start(meta, last_step)
        if k_start > last_step:
            print(f"eq. 5 means: none, {source} ({k_start}) is past the last step {last_step}")
            return 0
        summ = summary_over_runs(time_mean(df, k_start))
        print(f"eq. 5 means over steps >= {k_start} ({source}; mean and std over runs):")
        print(summ.to_string(index=False, float_format=_format_value))
    elif n_rows <= args.max_rows:
        print("values:")
        print(pf.read().to_pandas().to_string(index=False, float_format=_format_value))
    elif n_rows:
        head = next(pf.iter_batches(batch_size=INSPECT_HEAD_ROWS)).to_pandas()
        print(f"values: the first {len(head)} of {n_rows} rows (--max-rows {n_rows} prints all):")
        print(head.to_string(index=False, float_format=_format_value))
    return 0


# ``flockpipe bench`` repeats runs until they took this long together (and at least --repeat).
BENCH_MIN_TIME_S = 1.0


def cmd_bench(args: argparse.Namespace) -> int:
    import numba

    from flockpipe.analysis.speedups import speedup, time_one_run

    numba.set_num_threads(1)
    stages = model_stages(args.model)
    call = _model_call(args, _load_scenario(args), stages.setup)
    scen = call.scenario
    # at least --repeat runs and at least one second of runs (microsecond models: thousands)
    warm, walls, _ = time_one_run(
        stages,
        scen,
        args.n,
        args.seed,
        repeat=args.repeat,
        min_time=BENCH_MIN_TIME_S,
        max_repeat=10_000,
        record_traj=False,
        **call.kwargs,
    )
    best = min(walls)
    print(f"model: {args.model}  N: {args.n}  steps: {scen.n_steps}  threads: 1")
    print(f"warm-up run (5 steps, includes JIT compilation): {warm:.3f} s")
    print(f"wall per run (best run, JIT excluded): {best:.6f} s")
    print(f"robot-steps per second: {args.n * scen.n_steps / best:,.0f}")
    print(f"speedup: {speedup(best, scen.n_steps, scen.dt):.1f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="flockpipe", description=__doc__, formatter_class=_HelpFormatter
    )
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "simulate",
        help="run one model and write its metrics as Parquet",
        description="Run one model and write its metrics (and trajectories) as Parquet.",
        formatter_class=_HelpFormatter,
    )
    _add_model_args(p)
    p.add_argument("--runs", type=_count, default=1, help="number of independent runs")
    p.add_argument("--out", required=True, help="metrics Parquet file to write")
    p.add_argument(
        "--traj-out", help="trajectory Parquet file to write (spatial models; default: none)"
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        help=(
            "progress bar of finished runs on stderr, for models that run their runs one by "
            f"one (sub-uM), after {PROGRESS_DELAY_S:g} s (default: when stderr is a terminal)"
        ),
    )
    p.set_defaults(func=cmd_simulate, subparser=p)
    p = sub.add_parser(
        "inspect",
        help="print schema, metadata, rows and a metric summary of a Parquet file",
        description=(
            "Print a Parquet artifact's schema, metadata and the Python and library versions it\n"
            "was made with, then: for a metrics table the eq. 5 means over the steps from the\n"
            "k_start its metadata stores; for any other small table (calibration, stats) its\n"
            "values, to 4 significant digits."
        ),
        formatter_class=_HelpFormatter,
    )
    p.add_argument("file", help="Parquet file")
    p.add_argument(
        "--max-rows",
        type=_count,
        default=INSPECT_MAX_ROWS,
        help=(
            "print every row of a table (other than metrics) of at most this many rows, "
            f"else its first {INSPECT_HEAD_ROWS}"
        ),
    )
    p.set_defaults(func=cmd_inspect, subparser=p)
    p = sub.add_parser(
        "bench",
        help="time one run after warm-up on one thread; last line 'speedup: X'",
        description="Time one run of a model after warm-up, on one thread.",
        formatter_class=_HelpFormatter,
    )
    _add_model_args(p)
    p.add_argument(
        "--repeat",
        type=_count,
        default=3,
        help="least number of timed runs (more until they took 1 s; the best is reported)",
    )
    p.set_defaults(func=cmd_bench, subparser=p)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command: bad arguments exit 2 with the subcommand's usage; bad files are named."""
    from flockpipe.io import ArtifactError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ArtifactError, NotImplementedError) as exc:
        print(f"flockpipe: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, KeyError, OSError, argparse.ArgumentTypeError) as exc:
        # A value that parses but is invalid (k >= N, unknown --set key, missing --config file).
        args.subparser.print_usage(sys.stderr)
        message = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"flockpipe {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
