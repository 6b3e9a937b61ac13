"""``bcead simulate``: replay a drive (or the embedded demo) as a degraded GPS L1 receiver
(``--dual-frequency``: L1 / L2).

``--spec`` takes the inputs, variant, seed and replay options from a replay or demo dataset spec
(``resources/specs/<dataset>.yaml`` of the workflow); flags given as well override it.

Examples
--------
    bcead simulate --reference truth/drive_1.xyz --nav brdc.18n --sp3 rapid.sp3 \\
        --dcb p1c1_12.DCB p1p2_12.DCB --variant lq --seed 1 --out replay_drive_1_lq.19O \\
        --labels replay_drive_1_lq_labels.parquet --gtsam replay_drive_1_lq.gtsam \\
        --gtsam-ss replay_drive_1_lq_w_ss.gtsam
    bcead simulate --demo --seed 0 --out demo_lq.19O --nav-out demo.18n \\
        --reference-out demo.xyz --labels demo_lq_labels.parquet --gtsam demo_lq.gtsam
    bcead simulate --spec resources/specs/replay_drive_1_lq_standard.yaml \
        --out replay.obs --labels labels.parquet
    bcead simulate --reference station.xyz --nav brdc.18n --dual-frequency \
        --signal-strength ssi --variant hq --out station.18O
"""

from __future__ import annotations

import argparse
import math

from bcead.errors import InputError
from bcead.fields import add_flag

HELP = "replay a reference trajectory (or the embedded demo) as a degraded GPS L1 receiver"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``bcead simulate``."""
    from bcead.datasets import Dataset
    from bcead.replay.options import ReplayKeys

    parser.epilog = __doc__.split("Examples\n--------\n", 1)[1]
    parser.formatter_class = argparse.RawDescriptionHelpFormatter
    src = parser.add_argument_group("inputs (a drive) or --demo, or --spec")
    src.add_argument("--spec", help="replay or demo dataset spec (YAML): inputs, variant, seed, "
                                    "replay options")
    src.add_argument("--data-dir", default="data",
                     help="folder of the spec's registry files (default: %(default)s)")
    src.add_argument("--demo", action="store_true",
                     help="replay the embedded demo scenario (synthetic constellation and drive)")
    src.add_argument("--reference", help="reference trajectory 'sow X Y Z' (GPS s, ECEF m)")
    src.add_argument("--nav", help="RINEX navigation file of the day (broadcast ephemeris)")
    src.add_argument("--sp3", help="precise orbits/clocks: the satellites' truth")
    src.add_argument("--dcb", nargs="*", metavar="FILE",
                     help="CODE DCB files (P1-C1, P1-P2): true code biases and c1Del")
    opt = parser.add_argument_group("replay")
    add_flag(opt, Dataset, "variant", "--variant", default_text="the spec's, else lq")
    add_flag(opt, Dataset, "seed", "--seed", default_text="the spec's, else 0")
    for name, flag, metavar in (("fill_gaps_s", "--fill-gaps", "SECONDS"),
                                ("persistent_code_bias_m", "--persistent-code-bias", "METRES"),
                                ("persistent_code_bias_corr_s", "--persistent-code-bias-corr",
                                 "SECONDS")):
        shown = getattr(ReplayKeys(), name)
        add_flag(opt, ReplayKeys, name, flag, metavar=metavar,
                 default_text=f"the spec's, else {shown:g}")
    opt.add_argument("--dual-frequency", action="store_true", default=None,
                     help="also write P1, P2 and L2 (the ionosphere scaled by (f1/f2)^2; "
                          "bcead.replay.second_frequency), for the ionosphere-free combination")
    opt.add_argument("--signal-strength", choices=("s1", "ssi"),
                     help="C/N0 as an S1 observation (s1, default) or only as the RINEX "
                          "signal-strength digits (ssi), as many station files")
    out = parser.add_argument_group("outputs")
    out.add_argument("--out", required=True, help="RINEX 2.11 observation file to write")
    out.add_argument("--labels", help="Parquet file of per-measurement labels")
    out.add_argument("--gtsam", help="the same replay in the authors' .gtsam layout")
    out.add_argument("--gtsam-ss", help="... and in the _w_ss layout (with S1)")
    out.add_argument("--nav-out", help="with --demo: navigation file to write")
    out.add_argument("--reference-out", help="with --demo: truth trajectory file to write")


def run(args: argparse.Namespace) -> int:
    """Run the replay and write its outputs."""
    from bcead.replay.drive import replay_demo, replay_drive

    spec = _spec(args)
    variant = args.variant or (spec.variant if spec else "lq")
    seed = args.seed if args.seed is not None else (spec.seed if spec else 0)
    common = {"out": args.out, "labels": args.labels, "variant": variant, "seed": seed,
              "gtsam": args.gtsam, "gtsam_ss": args.gtsam_ss,
              "options": replay_options(args, spec.replay if spec else None)}
    inputs = _inputs(args, spec)
    if args.demo or (spec is not None and spec.kind_spec.simulator == "demo"):
        _check_demo(args, common["options"], inputs)
        replay_demo(nav_out=args.nav_out, reference_out=args.reference_out, **common)
        return 0
    if not (inputs.get("reference") and inputs.get("nav")):
        raise InputError(None, "give --reference and --nav (or --demo, or --spec)")
    if args.nav_out or args.reference_out:
        raise InputError(None, "--nav-out/--reference-out are for --demo only")
    replay_drive(reference=inputs["reference"], nav_path=inputs["nav"],
                 sp3_path=inputs.get("sp3"), dcb_paths=inputs.get("dcb", []), **common)
    return 0


def replay_options(args: argparse.Namespace, base=None):
    """The :class:`~bcead.replay.scenario.ReplayOptions` of the spec's ``replay:`` keys (or the
    defaults), flags over."""
    from bcead.replay.scenario import replay_options as options_of

    _check_flags(args)
    flags = {"fill_gaps_s": args.fill_gaps, "persistent_code_bias_m": args.persistent_code_bias,
             "persistent_code_bias_corr_s": args.persistent_code_bias_corr,
             "dual_frequency": args.dual_frequency, "signal_strength": args.signal_strength}
    return options_of(base, **{k: v for k, v in flags.items() if v is not None})


def _spec(args: argparse.Namespace):
    if not args.spec:
        return None
    from bcead.datasets import load_spec

    spec = load_spec(args.spec)
    if not spec.simulated:
        raise InputError(args.spec, f"dataset '{spec.name}' of kind '{spec.kind}' is not "
                                    "simulated (replay or demo)")
    return spec


def _inputs(args: argparse.Namespace, spec) -> dict:
    """Input files: the spec's, with the flags given over them."""
    files = dict(spec.simulation_inputs(args.data_dir)) if spec else {}
    given = {"reference": args.reference, "nav": args.nav, "sp3": args.sp3, "dcb": args.dcb}
    return {**files, **{k: v for k, v in given.items() if v is not None}}


def _check_flags(args: argparse.Namespace) -> None:
    """What the flags' own types do not check (their bounds are the fields')."""
    bias = args.persistent_code_bias
    if bias is not None and not math.isfinite(bias):
        raise InputError(None, f"--persistent-code-bias must be a finite number of metres, "
                               f"got {bias}")


def _check_demo(args: argparse.Namespace, options, inputs: dict) -> None:
    from bcead.replay.options import FILL_GAPS_S

    if options.fill_gaps_s != FILL_GAPS_S:
        raise InputError(None, "--fill-gaps is for drive replays (the demo has no gaps to fill)")
    if any(inputs.get(k) for k in ("reference", "nav", "sp3", "dcb")):
        raise InputError(None, "--demo needs no input file: drop --reference/--nav/--sp3/--dcb")
    if not (args.nav_out and args.reference_out):
        raise InputError(None, "--demo needs --nav-out and --reference-out (its nav and truth "
                               "files)")
