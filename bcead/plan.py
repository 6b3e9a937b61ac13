"""The workflow's plan: datasets and targets of a configuration, and the files each one makes.

:class:`Plan` is everything the Snakefile needs to know beyond its rules: the validated
:class:`~bcead.datasets.Dataset` of every entry, the targets, where results and run files go,
which outputs a dataset gets (from its estimators and kind) and which files each rule reads. The
rules in ``workflow/rules/*.smk`` are thin calls into it.

Examples
--------
>>> config = {"estimators": ["paper"], "settings": {}, "targets": {"demo": ["demo_standard"]},
...           "datasets": {"demo_standard": {"kind": "demo", "seed": 7}}}
>>> plan = Plan.from_config(config)
>>> plan.summary_stem("demo"), plan.result_dir("demo_standard")
('summary_demo', 'results/demo/demo_standard')
>>> plan.run_files("demo_standard", "summary")["bce-ad"]
'resources/evaluation/demo_standard/bce-ad.summary.json'
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from bcead.datasets import Dataset
from bcead.errors import InputError
from bcead.protocols import Protocol, protocols_from_config

__all__ = ["OUTPUTS", "RUN_FILES", "Output", "Plan", "out_stem_keys", "report_files"]

SPEC_FILE = "resources/specs/{d}.yaml"
"""The resolved spec of dataset ``d`` (rule ``dataset_spec``)."""
TABLE_FILE = "resources/observations/{d}.parquet"
RUN_FILES = {
    "trajectory": "resources/estimates/{d}/{e}.csv",
    "diagnostics": "resources/estimates/{d}/{e}.diagnostics.json",
    "measurements": "resources/estimates/{d}/{e}.measurements.parquet",
    "timings": "resources/estimates/{d}/{e}.timings.json",
    "errors": "resources/evaluation/{d}/{e}.errors.parquet",
    "summary": "resources/evaluation/{d}/{e}.summary.json",
}
"""Per-estimator intermediate files of dataset ``d`` and estimator ``e``."""
BOOTSTRAP_STEM = "resources/evaluation/{d}/bootstrap"
"""Stem of a dataset's bootstrap files (``_ci.csv``, ``_diff.csv``, ``.json``; rule
``bootstrap``)."""
BOOTSTRAP_SUFFIXES = ("_ci.csv", "_diff.csv", ".json")
SUMMARY_SUFFIXES = (".csv", ".md", ".tex", "_ci.csv", "_diff.csv", "/intervals.png",
                    "/intervals.pdf", "/intervals.csv", "/minima.csv")
"""Files of a target's summary ``results/<stem><suffix>``: the table, the bootstrap tables, and
in the folder ``results/<stem>/`` the figure of the intervals (with its data) and the start
variants' minima."""


@dataclass(frozen=True)
class Output:
    """One result of a dataset: ``results/<group>/<name>/<stem>_<name>.<ext>``.

    ``needs``: estimators that must run for it; ``simulated_only``: replay and demo data only;
    ``caption``: its caption in the HTML report (``workflow/report/<caption>.rst``; default the
    stem), on the first of its files.
    """

    stem: str
    exts: tuple[str, ...]
    needs: tuple[str, ...] = ()
    simulated_only: bool = False
    caption: str = ""


TABLE, FIGURE = ("csv", "md", "tex"), ("png", "pdf", "csv")
OUTPUTS = (
    Output("stats", TABLE), Output("stats_extra", TABLE), Output("boxplot", FIGURE),
    Output("trace", FIGURE), Output("error_time", FIGURE), Output("error_cdf", FIGURE),
    Output("residuals", FIGURE), Output("features", TABLE, ("bce-ad",)),
    Output("features_grid", FIGURE, ("bce-ad",), caption="features"),
    Output("domains", FIGURE, ("bce-ad",)),
    Output("partitions", FIGURE, ("bce", "bce-ad")), Output("code_errors", TABLE),
    Output("faults", TABLE, simulated_only=True),
)
"""Every result a dataset can get, and when it gets it."""
DETAIL_ESTIMATORS = ("l2", "bce-ad")
"""Default ``report.detail_estimators``: the estimators of the error-over-time and residual
figures (the cumulative error distribution shows every estimator)."""
RESULT_FILE = "results/{{group}}/{{dataset}}/{stem}_{{dataset}}.{ext}"
"""An output pattern of the report rules (``group`` and ``dataset`` are their wildcards)."""


def report_files(groups: Iterable[tuple[str, str]]) -> dict[str, tuple[str, str | None]]:
    """The outputs of one report rule of ``workflow/rules/report.smk``: for each (key prefix,
    stem of :data:`OUTPUTS`), key ``<prefix><ext>`` -> (file pattern, the caption of the file
    the HTML report shows, the first of the stem's, or None).

    >>> report_files([("", "boxplot")])["png"]
    ('results/{group}/{dataset}/boxplot_{dataset}.png', 'boxplot')
    """
    stems = {o.stem: o for o in OUTPUTS}
    return {f"{prefix}{ext}": (RESULT_FILE.format(stem=stem, ext=ext),
                               (stems[stem].caption or stem) if i == 0 else None)
            for prefix, stem in groups for i, ext in enumerate(stems[stem].exts)}


def out_stem_keys(groups: Iterable[tuple[str, str]]) -> dict[str, str]:
    """The report rule's params ``<prefix>stem`` -> the output key whose path, without its
    extension, is that ``--out-stem``.

    >>> out_stem_keys([("", "stats"), ("extra_", "stats_extra")])
    {'stem': 'csv', 'extra_stem': 'extra_csv'}
    """
    stems = {o.stem: o for o in OUTPUTS}
    return {f"{prefix}stem": f"{prefix}{stems[stem].exts[0]}" for prefix, stem in groups}


@dataclass(frozen=True)
class Plan:
    """Validated datasets and targets of one configuration (see the module doc)."""

    datasets: dict[str, Dataset]
    targets: dict[str, list[str]]
    registry: str = "config/datasets.tsv"
    mirror: str | None = None
    fetch: Mapping = field(default_factory=dict)
    """The ``fetch`` section: ``check_before_run``, ``probe_network`` (both default True)."""
    source: str | None = None
    detail: tuple[str, ...] = DETAIL_ESTIMATORS
    """``report.detail_estimators``: drawn in the per-epoch figures where a dataset runs them."""
    protocols: dict[str, Protocol] = field(default_factory=dict)
    """Dev/test protocols (:mod:`bcead.protocols`), each also a target of its datasets."""

    @classmethod
    def from_config(cls, config: Mapping, source: str | os.PathLike | None = None) -> Plan:
        """Every dataset of ``config`` (a workflow configuration, defaults filled or not)."""
        estimators = config.get("estimators") or ["paper"]
        settings = config.get("settings") or {}
        variants = config.get("variants") or {}
        datasets = {name: Dataset.from_config(name, entry, estimators=estimators,
                                              settings=settings, variants=variants,
                                              source=source)
                    for name, entry in (config.get("datasets") or {}).items()}
        targets = {t: list(n) for t, n in (config.get("targets") or {}).items()}
        protocols = protocols_from_config(config.get("protocols"), datasets, source)
        for name, protocol in protocols.items():
            if name in targets or name in datasets:
                raise InputError(source, f"protocols.{name}: the name is also a target's or a "
                                         "dataset's; rename one")
            targets[name] = protocol.datasets
        detail = _detail(config, source)
        plan = cls(datasets, targets, config.get("registry") or cls.registry,
                   config.get("mirror"), dict(config.get("fetch") or {}),
                   None if source is None else str(source), tuple(detail), protocols)
        plan.check_targets(source)
        plan.check_simulations(source)
        return plan

    # --- checks -------------------------------------------------------------------------------

    def check_targets(self, source=None) -> None:
        """Every target names known datasets, and no target is also a dataset."""
        for target, names in self.targets.items():
            unknown = [n for n in names if n not in self.datasets]
            if unknown:
                raise InputError(source, f"targets.{target}: unknown datasets {unknown}; "
                                         f"known: {sorted(self.datasets)}")
            if target in self.datasets:
                raise InputError(source, f"targets.{target}: the name is also a dataset's; "
                                         "rename one")

    def check_simulations(self, source=None) -> None:
        """Datasets that share a simulation agree on everything it is made from."""
        first: dict[str, Dataset] = {}
        for spec in self.datasets.values():
            if not spec.simulated:
                continue
            seen = first.setdefault(spec.simulation, spec)
            if seen.simulation_key() != spec.simulation_key():
                raise InputError(source, f"datasets.{spec.name} and datasets.{seen.name} share "
                                         f"simulation '{spec.simulation}' but differ in kind, "
                                         "variant, seed, replay or files")

    def check_names(self, rule_names: Iterable[str]) -> None:
        """No dataset or target is named like a rule (each becomes a rule of its own; call this
        before those rules are made)."""
        rules = set(rule_names)
        for name in [*self.datasets, *self.targets]:
            if name in rules:
                raise InputError(self.source, f"'{name}' is the name of a rule; rename the "
                                              "dataset or target")

    def check_files(self) -> None:
        """Every registry file a dataset names is in the registry."""
        from bcead.data.registry import load_registry

        registry = load_registry(self.registry)
        for spec in self.datasets.values():
            for role, ref in spec.files.refs():
                if ref.registry_key is not None:
                    try:
                        registry[ref.registry_key]
                    except InputError as exc:
                        raise InputError(self.source, f"datasets.{spec.name}.files.{role}: "
                                                      f"{exc.message}") from None

    def unobtainable(self, wanted: Iterable[Mapping]) -> str | None:
        """The stop message when registry files the run must fetch (``repository`` / ``path``
        of each scheduled download) cannot be obtained; None when they can, or when the
        ``fetch.check_before_run`` setting is off."""
        if not self.fetch.get("check_before_run", True):
            return None
        from bcead.data.availability import unobtainable_message

        return unobtainable_message(wanted, self.registry, self.mirror,
                                    probe_network=self.fetch.get("probe_network", True))

    # --- datasets and their files ---------------------------------------------------------

    def dataset(self, name: str) -> Dataset:
        """The dataset ``name`` (InputError listing the known ones)."""
        if name not in self.datasets:
            raise InputError(None, f"unknown dataset '{name}'; known: {sorted(self.datasets)}")
        return self.datasets[name]

    def spec_file(self, name: str) -> str:
        return SPEC_FILE.format(d=name)

    def table_file(self, name: str) -> str:
        return TABLE_FILE.format(d=name)

    def result_dir(self, name: str) -> str:
        return f"results/{self.dataset(name).group}/{name}"

    def labels_files(self, name: str) -> list[str]:
        """The injected-fault labels of a replay or demo dataset (none for real data)."""
        spec = self.dataset(name)
        return [spec.simulated_file("labels.parquet")] if spec.simulated else []

    def run_files(self, name: str, kind: str, estimators: Iterable[str] | None = None) -> dict:
        """Per-estimator intermediate files of a dataset, as ``{estimator: path}``."""
        ests = self.dataset(name).estimators if estimators is None else estimators
        return {e: RUN_FILES[kind].format(d=name, e=e) for e in ests}

    def detail_estimators(self, name: str) -> list[str]:
        """The estimators of ``name``'s per-epoch figures: those of ``report.
        detail_estimators`` it runs, in its table order, else its first."""
        ests = self.dataset(name).estimators
        return [e for e in ests if e in self.detail] or list(ests[:1])

    def run_pattern(self) -> str:
        """Regular expression of every run name (registry estimators and the datasets' variant
        runs): the ``estimator`` wildcard of the estimate and evaluate rules."""
        import re

        from bcead.estimators.names import estimator_names

        names = dict.fromkeys([*estimator_names(), *(r for d in self.datasets.values()
                                              for r in d.estimators)])
        return "|".join(re.escape(n) for n in names)

    def outputs_of(self, name: str) -> list[Output]:
        """The results dataset ``name`` gets (from its estimators and kind)."""
        spec = self.dataset(name)
        return [o for o in OUTPUTS if set(o.needs) <= set(spec.estimators)
                and (spec.simulated or not o.simulated_only)]

    def dataset_outputs(self, name: str) -> list[str]:
        """Every results file of a dataset and each estimator's run files (so that deleting one
        estimator's outputs reruns that estimator and exactly what depends on it)."""
        folder = self.result_dir(name)
        files = [f"{folder}/{o.stem}_{name}.{ext}" for o in self.outputs_of(name)
                 for ext in o.exts]
        return files + [f for kind in RUN_FILES for f in self.run_files(name, kind).values()]

    # --- targets and their summaries ------------------------------------------------------

    def summary_stem(self, target: str) -> str:
        """File stem of a target's summary, naming the replay / demo data it contains."""
        words = sorted({self.dataset(n).kind_spec.simulator for n in self.targets[target]}
                       - {None})
        return "_".join(["summary", target, *[w for w in words if w not in target]])

    def target_outputs(self, target: str) -> list[str]:
        """A target's files: its datasets' outputs and its summary; a protocol's: its table and
        the summary of its datasets (the runs only, not their figures)."""
        stem = self.summary_stem(target)
        summary = [f"results/{stem}{suffix}" for suffix in SUMMARY_SUFFIXES]
        if target in self.protocols:
            return self.protocol_tables(target) + summary
        files = [f for name in self.targets[target] for f in self.dataset_outputs(name)]
        return files + summary

    def protocol_tables(self, name: str) -> list[str]:
        """``results/<protocol>.{csv,md,tex}``."""
        return [f"results/{name}.{ext}" for ext in TABLE]

    def protocol_pattern(self) -> str:
        """Regular expression of the protocol names (one that matches nothing when there are
        none): the wildcard of the protocol rule."""
        return "|".join(self.protocols) or "(?!)"

    def protocol_splits(self, name: str) -> str:
        """``DEV:TEST DEV:TEST ...`` of protocol ``name`` (bcead report protocol --split)."""
        return " ".join(f"{s.dev}:{s.test}" for s in self.protocols[name].splits)

    def protocol_specs(self, name: str) -> list[str]:
        """Spec files of the protocol's datasets (their titles label the splits)."""
        return [self.spec_file(d) for d in self.protocols[name].datasets]

    def protocol_errors(self, name: str) -> dict[str, str]:
        """``{"<dataset>/<run>": errors file}`` of every candidate on every dataset of the
        protocol ``name``."""
        protocol = self.protocols[name]
        return {f"{d}/{run}": path for d in protocol.datasets
                for run, path in self.run_files(d, "errors", protocol.candidates).items()}

    def summary_stems(self) -> list[str]:
        """The summary stem of every target (the values of the summary rule's wildcard)."""
        return list(dict.fromkeys(self.summary_stem(t) for t in self.targets))

    def bootstrap_stem(self, name: str) -> str:
        """Stem of dataset ``name``'s bootstrap files."""
        return BOOTSTRAP_STEM.format(d=self.dataset(name).name)

    def bootstrap_files(self, name: str) -> list[str]:
        """Dataset ``name``'s bootstrap files (rule ``bootstrap``)."""
        return [self.bootstrap_stem(name) + x for x in BOOTSTRAP_SUFFIXES]

    def summary_bootstrap_stems(self, stem: str) -> list[str]:
        """Bootstrap stems of the datasets of ``stem``'s target."""
        target = next(t for t in self.targets if self.summary_stem(t) == stem)
        return [self.bootstrap_stem(n) for n in self.targets[target]]

    def summary_bootstrap(self, stem: str) -> list[str]:
        """Every bootstrap file the summary ``stem`` reads."""
        return [s + x for s in self.summary_bootstrap_stems(stem) for x in BOOTSTRAP_SUFFIXES]

    def bootstrap_options(self, section: Mapping | None) -> str:
        """Command-line options of ``bcead report bootstrap`` from the ``evaluation.bootstrap``
        section (:class:`bcead.evaluate.bootstrap.BootstrapSettings`; checked)."""
        from bcead.evaluate.bootstrap import BootstrapSettings
        from bcead.fields import build

        chosen = build(BootstrapSettings, dict(section or {}), "evaluation.bootstrap.",
                       self.source)
        words = [f"--resamples {chosen.resamples}", f"--level {chosen.level}",
                 f"--seed {chosen.seed}"]
        return " ".join(words + ([f"--block {chosen.block}"] if chosen.block else []))

    def summary_runs(self, stem: str) -> dict[str, str]:
        """``{"<dataset>/<estimator>": summary file}`` of the target whose summary is ``stem``."""
        target = next(t for t in self.targets if self.summary_stem(t) == stem)
        return {f"{name}/{est}": path for name in self.targets[target]
                for est, path in self.run_files(name, "summary").items()}

    def summary_specs(self, stem: str) -> list[str]:
        """Spec files of the datasets of ``stem``'s target that carry peers' results or run
        variants."""
        target = next(t for t in self.targets if self.summary_stem(t) == stem)
        return [self.spec_file(n) for n in self.targets[target]
                if self.dataset(n).peers or self.dataset(n).variants.items]

    def summary_diagnostics(self, stem: str) -> dict[str, str]:
        """``{"<dataset>/<run>": diagnostics}`` of every start variant of ``stem``'s target
        (an overlay of :data:`bcead.report.minima.START_KEYS` only) and of its plain run."""
        from bcead.variants import split_run

        target = next(t for t in self.targets if self.summary_stem(t) == stem)
        out = {}
        for name in self.targets[target]:
            spec = self.dataset(name)
            starts = {v.name for v in spec.variants.items if set(v.overlay) <= {"start"}}
            for run in spec.estimators:
                plain, variant = split_run(run)
                if variant in starts and plain in spec.estimators:
                    files = self.run_files(name, "diagnostics", [plain, run])
                    out.update({f"{name}/{r}": p for r, p in files.items()})
        return out

    # --- simulations ----------------------------------------------------------------------

    def simulations(self, simulator: str) -> list[str]:
        """Names of the simulations made by ``simulator`` (``replay`` or ``demo``)."""
        return sorted({s.simulation for s in self.datasets.values()
                       if s.kind_spec.simulator == simulator})

    def simulation_dataset(self, simulation: str) -> Dataset:
        """The first dataset of ``simulation`` (all of them share its parameters)."""
        for spec in self.datasets.values():
            if spec.simulated and spec.simulation == simulation:
                return spec
        raise InputError(None, f"no replay or demo dataset uses simulation '{simulation}'")


def _detail(config: Mapping, source) -> tuple[str, ...]:
    """``report.detail_estimators`` of ``config`` (groups expanded, any spelling), checked."""
    from bcead.estimators.names import expand_estimators

    names = (config.get("report") or {}).get("detail_estimators", DETAIL_ESTIMATORS)
    try:
        return tuple(expand_estimators(names, source))
    except InputError as exc:
        raise InputError(source, f"report.detail_estimators: {exc.message}") from None
