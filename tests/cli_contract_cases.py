"""The CLI contract corpus: bad inputs and unwritable outputs for every ``bcead`` command, each
generated from the embedded demo (``bcead simulate --demo`` and what the commands make of it).

Every case returns the command line to run and a text the one-line error must contain (the user's
file or the offending column or option). The contract (checked by ``test_cli_contract.py``): exit
status 2, ONE line ``bcead: error: ...`` on stderr, no traceback, and no file left in the output
folder (a command's outputs are all written or none).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

REGISTRY = Path(__file__).resolve().parents[1] / "config" / "datasets.tsv"

@dataclass(frozen=True)
class Demo:
    """Valid inputs of every command, made from the embedded demo."""

    obs: Path
    nav: Path
    reference: Path
    gtsam_ss: Path
    labels: Path
    table: Path
    trajectory: Path
    diagnostics: Path
    measurements: Path
    errors: Path
    summary: Path


@dataclass(frozen=True)
class Context:
    """What a case may use: the demo, a folder for its bad inputs, the output folder that must
    stay empty, and a folder nobody can write to (None where the machine cannot make one)."""

    demo: Demo
    inputs: Path
    out: Path
    readonly: Path | None


Case = Callable[[Context], tuple[list[str], str]]
CASES: dict[str, Case] = {}
NEEDS_READONLY: set[str] = set()


def case(fn: Case) -> Case:
    """Register a case under its function name."""
    CASES[fn.__name__] = fn
    return fn


def readonly_case(fn: Case) -> Case:
    """Register a case that writes into the read-only folder."""
    NEEDS_READONLY.add(fn.__name__)
    return case(fn)


# -- bad inputs, generated ----------------------------------------------------------------------

def binary_file(ctx: Context, name: str = "binary.bin") -> Path:
    """Deterministic random bytes (with NULs and invalid UTF-8)."""
    path = ctx.inputs / name
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    return path


def text_file(ctx: Context, name: str, text: str, encoding: str = "utf-8") -> Path:
    path = ctx.inputs / name
    path.write_text(text, encoding=encoding)
    return path


def edited_table(ctx: Context, name: str, edit: Callable[[dict], None]) -> Path:
    """The demo table with its columns edited, written by pyarrow directly (no validation)."""
    columns = pq.read_table(ctx.demo.table)
    data = {c: columns[c].to_numpy(zero_copy_only=False).copy() for c in columns.column_names}
    edit(data)
    path = ctx.inputs / name
    pq.write_table(pa.table(data).replace_schema_metadata(columns.schema.metadata), path)
    return path


def every(k: int, column: str, value: float) -> Callable[[dict], None]:
    def edit(data: dict) -> None:
        data[column][::k] = value
    return edit


def edited_lines(ctx: Context, source: Path, name: str, edit: Callable[[list[str]], None]) -> Path:
    lines = source.read_text(encoding="utf-8").splitlines()
    edit(lines)
    return text_file(ctx, name, "\n".join(lines) + "\n")


def rinex_with_bad_c1(ctx: Context, share: float, name: str) -> Path:
    """The demo RINEX with C1 = 9999999999.999 in ``share`` of the observation records."""
    lines = ctx.demo.obs.read_text(encoding="ascii").splitlines()
    body = lines.index(next(s for s in lines if "END OF HEADER" in s)) + 1
    records = [i for i in range(body, len(lines)) if lines[i][:16].strip().replace(".", "", 1)
               .isdigit() and len(lines[i]) > 60 and not lines[i].startswith(" 18 ")]
    step = max(1, round(1 / share))
    for i in records[::step]:
        lines[i] = f"{9999999999.999:14.3f}" + lines[i][14:]
    return text_file(ctx, name, "\n".join(lines) + "\n", encoding="ascii")


# -- observations -------------------------------------------------------------------------------

def observations(ctx: Context, *extra: str, obs: Path | None = None,
                 out: Path | None = None) -> list[str]:
    return ["observations", "--obs", str(obs or ctx.demo.obs), "--nav", str(ctx.demo.nav),
            "--out", str(out or ctx.out / "table.parquet"), *extra]


@readonly_case
def observations_out_in_readonly_folder(ctx):
    target = ctx.readonly / "table.parquet"
    return observations(ctx, out=target), str(target)


@case
def observations_out_under_proc(ctx):
    return observations(ctx, out=Path("/proc/bcead/table.parquet")), "/proc/bcead/table.parquet"


@case
def observations_out_below_a_file(ctx):
    parent = text_file(ctx, "a_file", "x\n")
    return observations(ctx, out=parent / "table.parquet"), str(parent / "table.parquet")


@case
def observations_out_is_a_folder(ctx):
    (ctx.out / "folder").mkdir()
    (ctx.out / "folder" / "keep").write_text("")
    return observations(ctx, out=ctx.out / "folder"), str(ctx.out / "folder")


@case
def observations_format_foo(ctx):
    return observations(ctx, "--format", "foo"), "--format: invalid choice 'foo'"


@case
def observations_tropo_foo(ctx):
    return observations(ctx, "--tropo", "foo"), "--tropo: invalid choice 'foo'"


@case
def observations_unknown_option(ctx):
    return observations(ctx, "--bogus"), "--bogus"


@case
def observations_without_out(ctx):
    return ["observations", "--obs", str(ctx.demo.obs)], "--out"


@case
def observations_missing_obs(ctx):
    return observations(ctx, obs=ctx.inputs / "nothing.19O"), str(ctx.inputs / "nothing.19O")


@case
def observations_obs_is_a_folder(ctx):
    return observations(ctx, obs=ctx.inputs), str(ctx.inputs)


@case
def observations_binary_obs(ctx):
    path = binary_file(ctx)
    return observations(ctx, obs=path), str(path)


@case
def observations_empty_obs(ctx):
    path = text_file(ctx, "empty.19O", "")
    return observations(ctx, obs=path), str(path)


@case
def observations_binary_nav(ctx):
    path = binary_file(ctx, "nav.18n")
    return ["observations", "--obs", str(ctx.demo.obs), "--nav", str(path),
            "--out", str(ctx.out / "t.parquet")], str(path)


@case
def observations_bad_nominal(ctx):
    return observations(ctx, "--nominal", "1,2"), "--nominal"


@case
def observations_every_c1_implausible(ctx):
    path = rinex_with_bad_c1(ctx, 1.0, "bad_c1.19O")
    return observations(ctx, obs=path), path.name  # the table records the file by its name


@case
def observations_truncated_gtsam(ctx):
    path = edited_lines(ctx, ctx.demo.gtsam_ss, "cut.gtsam",
                        lambda lines: lines.__setitem__(3, lines[3][:40]))
    return ["observations", "--obs", str(path), "--format", "gtsam",
            "--out", str(ctx.out / "t.parquet")], str(path)


# -- estimate -----------------------------------------------------------------------------------

def estimate(ctx: Context, table: Path | None = None, *extra: str, out: Path | None = None,
             estimator: str = "l2") -> list[str]:
    return ["estimate", str(table or ctx.demo.table), "--estimator", estimator,
            "--out", str(out or ctx.out / "traj.csv"), *extra]


@case
def estimate_sat_x_1e300_every_7th_row(ctx):
    return estimate(ctx, edited_table(ctx, "t.parquet", every(7, "sat_x", 1e300))), "sat_x"


@case
def estimate_pseudorange_of_1_m(ctx):
    return estimate(ctx, edited_table(ctx, "t.parquet", every(11, "pseudorange", 1.0))), \
        "pseudorange"


@case
def estimate_elevation_above_90(ctx):
    return estimate(ctx, edited_table(ctx, "t.parquet", every(5, "elevation", 120.0))), \
        "elevation"


@case
def estimate_negative_cn0(ctx):
    return estimate(ctx, edited_table(ctx, "t.parquet", every(3, "snr", -5.0))), "snr"


@case
def estimate_infinite_pseudorange(ctx):
    return estimate(ctx, edited_table(ctx, "t.parquet", every(9, "pseudorange", np.inf))), \
        "pseudorange"


@case
def estimate_table_without_a_column(ctx):
    return estimate(ctx, edited_table(ctx, "t.parquet", lambda d: d.pop("tropo"))), \
        "lacks the column(s) tropo"


@case
def estimate_table_is_a_folder(ctx):
    (ctx.inputs / "empty_folder").mkdir()
    return estimate(ctx, ctx.inputs / "empty_folder"), "is a folder"


@case
def estimate_binary_table(ctx):
    path = binary_file(ctx, "t.parquet")
    return estimate(ctx, path), str(path)


@case
def estimate_csv_as_table(ctx):
    return estimate(ctx, ctx.demo.trajectory), str(ctx.demo.trajectory)


@case
def estimate_missing_table(ctx):
    return estimate(ctx, ctx.inputs / "none.parquet"), str(ctx.inputs / "none.parquet")


@case
def estimate_estimator_foo(ctx):
    return estimate(ctx, estimator="foo"), "--estimator: invalid choice 'foo'"


@case
def estimate_without_estimator(ctx):
    return ["estimate", str(ctx.demo.table), "--out", str(ctx.out / "t.csv")], "--estimator"


@readonly_case
def estimate_out_in_readonly_folder(ctx):
    return estimate(ctx, out=ctx.readonly / "traj.csv"), str(ctx.readonly / "traj.csv")


@case
def estimate_diagnostics_under_proc(ctx):
    return estimate(ctx, None, "--diagnostics", "/proc/d.json",
                    out=ctx.out / "o" / "traj.csv"), "/proc/d.json"


@case
def estimate_measurements_below_a_file(ctx):
    parent = text_file(ctx, "a_file", "x\n")
    return estimate(ctx, None, "--measurements", str(parent / "m.parquet"),
                    "--diagnostics", str(ctx.out / "d.json")), str(parent / "m.parquet")


@case
def estimate_config_not_yaml(ctx):
    path = text_file(ctx, "settings.yaml", "noise: [1, 2\n")
    return estimate(ctx, None, "--config", str(path)), str(path)


@case
def estimate_config_unknown_key(ctx):
    path = text_file(ctx, "settings.yaml", "no_such_section: {a: 1}\n")
    return estimate(ctx, None, "--config", str(path)), "no_such_section"


@case
def estimate_preset_foo(ctx):
    return estimate(ctx, None, "--preset", "foo"), "foo"


@case
def estimate_seed_not_a_number(ctx):
    return estimate(ctx, None, "--seed", "x"), "--seed"


# -- spp ----------------------------------------------------------------------------------------

@case
def spp_sat_x_1e300_every_7th_row(ctx):
    table = edited_table(ctx, "t.parquet", every(7, "sat_x", 1e300))
    return ["spp", str(table), "--out", str(ctx.out / "spp.csv")], "sat_x"


@readonly_case
def spp_out_in_readonly_folder(ctx):
    return ["spp", str(ctx.demo.table), "--out", str(ctx.readonly / "spp.csv")], \
        str(ctx.readonly / "spp.csv")


@case
def spp_outlier_sigma_not_a_number(ctx):
    return ["spp", str(ctx.demo.table), "--outlier-sigma", "abc", "--out",
            str(ctx.out / "spp.csv")], "--outlier-sigma"


# -- evaluate -----------------------------------------------------------------------------------

def evaluate(ctx: Context, trajectory: Path | None = None, *extra: str,
             reference: Path | None = None, out: Path | None = None,
             summary: Path | None = None) -> list[str]:
    return ["evaluate", str(trajectory or ctx.demo.trajectory), "--reference",
            str(reference or ctx.demo.reference), "--out", str(out or ctx.out / "e.parquet"),
            "--summary", str(summary or ctx.out / "s.json"), *extra]


@case
def evaluate_binary_trajectory(ctx):
    path = binary_file(ctx, "traj.csv")
    return evaluate(ctx, path), "is a binary file"


@case
def evaluate_parquet_trajectory(ctx):
    return evaluate(ctx, ctx.demo.errors), "is a Parquet file"


@case
def evaluate_latin1_trajectory(ctx):
    text = ctx.demo.trajectory.read_text(encoding="utf-8").replace("\n", " \xe9\n", 3)
    path = text_file(ctx, "traj.csv", text, encoding="latin-1")
    return evaluate(ctx, path), "not UTF-8"


@case
def evaluate_trajectory_x_1e300(ctx):
    def edit(lines):
        fields = lines[5].split(",")
        lines[5] = ",".join([*fields[:2], "1e300", *fields[3:]])
    return evaluate(ctx, edited_lines(ctx, ctx.demo.trajectory, "traj.csv", edit)), \
        f"{ctx.inputs / 'traj.csv'}:6"


@case
def evaluate_trajectory_without_z(ctx):
    def edit(lines):
        lines[0] = lines[0].replace(",z,", ",height,")
    return evaluate(ctx, edited_lines(ctx, ctx.demo.trajectory, "traj.csv", edit)), "'z'"


@case
def evaluate_trajectory_is_a_folder(ctx):
    return evaluate(ctx, ctx.inputs), "is a folder"


@case
def evaluate_reference_nan_rows(ctx):
    def edit(lines):
        lines[10:20] = ["nan nan nan nan"] * 10
    path = edited_lines(ctx, ctx.demo.reference, "ref.xyz", edit)
    return evaluate(ctx, reference=path), f"{path}:11"


@case
def evaluate_reference_one_nan(ctx):
    def edit(lines):
        lines[10] = " ".join([*lines[10].split()[:3], "nan"])
    path = edited_lines(ctx, ctx.demo.reference, "ref.xyz", edit)
    return evaluate(ctx, reference=path), f"{path}:11"


def cut_last_line(ctx: Context, source: Path, name: str, keep: int) -> Path:
    """``source`` with its last line cut after ``keep`` characters (no line end after it)."""
    lines = source.read_text(encoding="utf-8").splitlines()
    return text_file(ctx, name, "\n".join([*lines[:-1], lines[-1][:keep]]))


@case
def evaluate_trajectory_last_line_cut_in_a_number(ctx):
    lines = ctx.demo.trajectory.read_text(encoding="utf-8").splitlines()
    path = cut_last_line(ctx, ctx.demo.trajectory, "traj.csv", len(lines[-1]) - 2)
    return evaluate(ctx, path), f"{path}:{len(lines)}"


@case
def evaluate_reference_last_line_cut_in_a_number(ctx):
    lines = ctx.demo.reference.read_text(encoding="utf-8").splitlines()
    path = cut_last_line(ctx, ctx.demo.reference, "ref.xyz", len(lines[-1]) - 3)
    return evaluate(ctx, reference=path), f"{path}:{len(lines)}"


@case
def evaluate_reference_last_line_cut_between_fields(ctx):
    lines = ctx.demo.reference.read_text(encoding="utf-8").splitlines()
    path = cut_last_line(ctx, ctx.demo.reference, "ref.xyz", lines[-1].rindex(" "))
    return evaluate(ctx, reference=path), f"{path}:{len(lines)}"


@case
def evaluate_binary_reference(ctx):
    path = binary_file(ctx, "ref.xyz")
    return evaluate(ctx, reference=path), str(path)


@case
def evaluate_reference_format_foo(ctx):
    return evaluate(ctx, None, "--reference-format", "foo"), \
        "--reference-format: invalid choice 'foo'"


@case
def evaluate_negative_tolerance(ctx):
    return evaluate(ctx, None, "--tolerance", "-1"), "--tolerance"


@case
def evaluate_summary_under_proc(ctx):
    return evaluate(ctx, summary=Path("/proc/s.json")), "/proc/s.json"


@readonly_case
def evaluate_out_in_readonly_folder(ctx):
    return evaluate(ctx, out=ctx.readonly / "e.parquet"), str(ctx.readonly / "e.parquet")


# -- report -------------------------------------------------------------------------------------

def stats(ctx: Context, summary: Path, stem: Path | None = None) -> list[str]:
    stem = stem or ctx.out / "stats"
    return ["report", "stats", "--summary", f"l2={summary}", "--title", "T",
            "--out-stem", str(stem), "--extra-stem", str(ctx.out / "extra")]


@case
def report_stats_summary_not_json(ctx):
    path = binary_file(ctx, "s.json")
    return stats(ctx, path), str(path)


@case
def report_stats_summary_is_a_trajectory(ctx):
    return stats(ctx, ctx.demo.trajectory), str(ctx.demo.trajectory)


@readonly_case
def report_stats_out_in_readonly_folder(ctx):
    return stats(ctx, ctx.demo.summary, ctx.readonly / "stats"), str(ctx.readonly / "stats.csv")


@case
def report_boxplot_bad_pair(ctx):
    return ["report", "boxplot", "--errors", "l2", "--title", "T", "--out-stem",
            str(ctx.out / "b")], "--errors"


@case
def report_boxplot_binary_errors(ctx):
    path = binary_file(ctx, "e.parquet")
    return ["report", "boxplot", "--errors", f"l2={path}", "--title", "T", "--out-stem",
            str(ctx.out / "b")], str(path)


@case
def report_trace_reference_format_foo(ctx):
    return ["report", "trace", "--reference", str(ctx.demo.reference), "--reference-format",
            "foo", "--title", "T", "--out-stem", str(ctx.out / "t")], \
        "--reference-format: invalid choice 'foo'"


@case
def report_error_time_binary_errors(ctx):
    path = binary_file(ctx, "e.parquet")
    return ["report", "error-time", "--errors", f"l2={path}", "--title", "T", "--out-stem",
            str(ctx.out / "t")], str(path)


@case
def report_error_time_measurements_are_errors(ctx):
    return ["report", "error-time", "--errors", f"l2={ctx.demo.errors}", "--measurements",
            f"l2={ctx.demo.errors}", "--title", "T", "--out-stem", str(ctx.out / "t")], \
        str(ctx.demo.errors)


@case
def report_error_cdf_errors_are_measurements(ctx):
    return ["report", "error-cdf", "--errors", f"l2={ctx.demo.measurements}", "--title", "T",
            "--out-stem", str(ctx.out / "c")], str(ctx.demo.measurements)


@case
def report_residuals_twice_the_same_estimator(ctx):
    return ["report", "residuals", "--measurements", f"l2={ctx.demo.measurements}",
            f"l2={ctx.demo.measurements}", "--title", "T", "--out-stem", str(ctx.out / "r")], \
        "'l2' is given twice"


@case
def report_what_foo(ctx):
    return ["report", "foo"], "invalid choice 'foo'"


@case
def report_errors_sat_x_1e300(ctx):
    table = edited_table(ctx, "t.parquet", every(7, "sat_x", 1e300))
    return ["report", "errors", "--observations", str(table), "--reference",
            str(ctx.demo.reference), "--title", "T", "--out-stem", str(ctx.out / "c")], "sat_x"


@case
def report_features_diagnostics_not_json(ctx):
    path = binary_file(ctx, "d.json")
    return ["report", "features", "--diagnostics", str(path), "--title", "T", "--out-stem",
            str(ctx.out / "f"), "--figure-stem", str(ctx.out / "g")], str(path)


@case
def report_partitions_binary_measurements(ctx):
    path = binary_file(ctx, "m.parquet")
    return ["report", "partitions", "--measurements", f"bce={path}", "--title", "T",
            "--out-stem", str(ctx.out / "p")], str(path)


@case
def report_faults_labels_missing(ctx):
    return ["report", "faults", "--labels", str(ctx.inputs / "none.parquet"), "--measurements",
            f"l2={ctx.demo.measurements}", "--title", "T", "--out-stem", str(ctx.out / "f")], \
        str(ctx.inputs / "none.parquet")


# -- simulate, fetch, compare, the command itself ------------------------------------------------

def simulate(ctx: Context, out: Path | None = None, *extra: str) -> list[str]:
    return ["simulate", "--demo", "--out", str(out or ctx.out / "demo.19O"),
            "--nav-out", str(ctx.out / "demo.18n"), "--reference-out", str(ctx.out / "demo.xyz"),
            *extra]


@readonly_case
def simulate_out_in_readonly_folder(ctx):
    return simulate(ctx, ctx.readonly / "demo.19O"), str(ctx.readonly / "demo.19O")


@case
def simulate_labels_under_proc(ctx):
    return simulate(ctx, None, "--labels", "/proc/labels.parquet"), "/proc/labels.parquet"


@case
def simulate_demo_without_nav_out(ctx):
    return ["simulate", "--demo", "--out", str(ctx.out / "d.19O")], "--nav-out"


@case
def simulate_variant_foo(ctx):
    return simulate(ctx, None, "--variant", "foo"), "--variant: invalid choice 'foo'"


@case
def simulate_missing_reference(ctx):
    return ["simulate", "--reference", str(ctx.inputs / "none.xyz"), "--nav", str(ctx.demo.nav),
            "--out", str(ctx.out / "r.19O")], str(ctx.inputs / "none.xyz")


@case
def fetch_missing_registry(ctx):
    return ["fetch", "--registry", str(ctx.inputs / "none.tsv"), "--repository", "r", "--path",
            "p", "--out", str(ctx.out / "f")], str(ctx.inputs / "none.tsv")


@case
def fetch_binary_registry(ctx):
    path = binary_file(ctx, "registry.tsv")
    return ["fetch", "--registry", str(path), "--repository", "r", "--path", "p",
            "--out", str(ctx.out / "f")], str(path)


@case
def fetch_unknown_entry(ctx):
    return ["fetch", "--registry", str(REGISTRY), "--repository", "wvu-gnssdata",
            "--path", "no/such.file", "--out", str(ctx.out / "f")], "no/such.file"


@case
def compare_missing_folder(ctx):
    return ["compare", str(ctx.inputs / "none"), str(ctx.out)], str(ctx.inputs / "none")


@case
def compare_file_not_folder(ctx):
    return ["compare", str(ctx.demo.trajectory), str(ctx.out)], str(ctx.demo.trajectory)


@case
def command_foo(ctx):
    return ["foo"], "invalid choice 'foo'"


@case
def no_command(ctx):
    return [], "COMMAND"


# -- further cases in the same spirit ------------------------------------------------------------

@case
def observations_missing_sp3(ctx):
    return observations(ctx, "--sp3", str(ctx.inputs / "none.sp3")), str(ctx.inputs / "none.sp3")


@case
def observations_binary_dcb(ctx):
    path = binary_file(ctx, "p1c1.DCB")
    return observations(ctx, "--dcb", str(path)), str(path)


@case
def observations_gzip_of_binary(ctx):
    import gzip

    path = ctx.inputs / "obs.19O.gz"
    path.write_bytes(gzip.compress(binary_file(ctx).read_bytes(), mtime=0))
    return observations(ctx, obs=path), "is a binary file"


@case
def estimate_missing_config(ctx):
    return estimate(ctx, None, "--config", str(ctx.inputs / "none.yaml")), \
        str(ctx.inputs / "none.yaml")


@case
def estimate_config_is_a_list(ctx):
    path = text_file(ctx, "settings.yaml", "- a\n- b\n")
    return estimate(ctx, None, "--config", str(path)), str(path)


@case
def evaluate_nan_tolerance(ctx):
    return evaluate(ctx, None, "--tolerance", "nan"), "--tolerance"


@case
def evaluate_trajectory_week_huge(ctx):
    def edit(lines):
        lines[3] = "1e300" + lines[3][lines[3].index(","):]
    return evaluate(ctx, edited_lines(ctx, ctx.demo.trajectory, "traj.csv", edit)), \
        f"{ctx.inputs / 'traj.csv'}:4"


@case
def spp_table_is_a_folder(ctx):
    return ["spp", str(ctx.inputs), "--out", str(ctx.out / "spp.csv")], "is a folder"


@case
def simulate_negative_seed(ctx):
    return simulate(ctx, None, "--seed", "-1"), "--seed"


@case
def report_summary_key_without_dataset(ctx):
    return ["report", "summary", "--summary", f"l2={ctx.demo.summary}", "--title", "T",
            "--out-stem", str(ctx.out / "s")], "DATASET/ESTIMATOR"


@case
def report_stats_same_estimator_twice(ctx):
    return ["report", "stats", "--summary", f"l2={ctx.demo.summary}", f"l2={ctx.demo.summary}",
            "--title", "T", "--out-stem", str(ctx.out / "s"), "--extra-stem",
            str(ctx.out / "x")], "twice"


@case
def compare_nothing_to_compare(ctx):
    (ctx.inputs / "a").mkdir()
    return ["compare", str(ctx.inputs / "a"), str(ctx.inputs / "a"), "--only", "none"], \
        "nothing to compare"
