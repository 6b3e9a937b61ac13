"""Datasets as library objects: one validated spec from a config entry to every command.

A dataset entry of ``config/config.yaml`` (``datasets.<name>``) becomes a :class:`Dataset` with
:meth:`Dataset.from_config`: its kind (:data:`KINDS`: required files, observation format,
results group), its files (:class:`FileRef`: a registry entry, a file embedded in the package or
a local path), how its observation table is built
(:class:`~bcead.model.settings.ObservationSettings`, key ``table``), how it is replayed
(:class:`~bcead.replay.options.ReplayKeys`, key ``replay``), its estimators (names and groups
of :mod:`bcead.estimators`) and its estimation :class:`~bcead.settings.Settings`. Every key is a
documented field (:mod:`bcead.fields`), so the checks, the JSON schema (``$defs/dataset`` of
``workflow/schemas/config.schema.yaml``) and the reference in ``config/README.md`` come from
these classes (``python -m bcead.docs.datasets --write``).

A resolved dataset is written as ``resources/specs/<name>.yaml`` (:meth:`Dataset.write`) and read
back by ``--spec`` (:func:`load_spec`); :func:`bcead.ingest.load_table` builds its table.

Examples
--------
>>> demo = Dataset.from_config("demo_standard", {"kind": "demo", "seed": 7})
>>> demo.title, demo.group, demo.format, demo.estimators[:2]
('Demo: demo standard', 'demo', 'rinex', ('l2', 'dcs'))
>>> demo.table_files()["obs"]
'resources/simulations/demo_standard/observations.obs'
>>> Dataset.from_config("x", {"kind": "wvu-rinex"})
Traceback (most recent call last):
...
bcead.errors.InputError: <input>: datasets.x.files.obs is required for kind 'wvu-rinex'
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bcead.errors import InputError
from bcead.estimators.names import estimator_names, expand_estimators
from bcead.fields import MISSING, Validated, build, merge, to_mapping
from bcead.fields import field_ as _f
from bcead.model.settings import ObservationSettings
from bcead.replay.options import ReplayKeys
from bcead.settings import Settings
from bcead.variants import SEPARATOR, Variants, split_run

__all__ = ["KINDS", "PEER_STATISTICS", "Dataset", "DatasetFiles", "FileRef", "Kind", "PeerResult",
           "load_spec", "register_kind"]

DATA_DIR = "data"
"""Where the workflow keeps the fetched registry files (``data/<repository>/<path>``)."""
SIMULATIONS_DIR = "resources/simulations"
"""Where the workflow writes the replay and demo simulations (``<dir>/<simulation>/``)."""
NAME_PATTERN = r"[A-Za-z][A-Za-z0-9_]*"
"""Dataset and simulation names (they become file names and rule wildcards)."""


@dataclass(frozen=True)
class FileRef:
    """One file of a dataset, as the configuration names it.

    ``{repository: R, path: P}`` is the registry entry R/P (``config/datasets.tsv``), fetched to
    ``data/R/P`` and checksummed; ``{embedded: NAME}`` a file shipped in the package
    (:func:`bcead.data.embedded.embedded_path`); a string a local path, used as it is.
    """

    path: str
    repository: str | None = None
    embedded: bool = False

    @classmethod
    def from_config(cls, value: Any, key: str, source: Any) -> FileRef:
        """Parse one of the three forms; InputError names ``key``."""
        if isinstance(value, str) and value:
            return cls(value)
        if isinstance(value, dict) and set(value) == {"repository", "path"} and \
                all(isinstance(v, str) and v for v in value.values()):
            return cls(value["path"], repository=value["repository"])
        if isinstance(value, dict) and set(value) == {"embedded"}:
            from bcead.data.embedded import embedded_names

            if value["embedded"] not in embedded_names():
                raise InputError(source, f"{key}: unknown embedded file {value['embedded']!r}, "
                                         f"expected one of {embedded_names()}")
            return cls(value["embedded"], embedded=True)
        raise InputError(source, f"{key} must be a path, {{repository: ..., path: ...}} or "
                                 f"{{embedded: ...}}, got {value!r}")

    def to_config(self) -> str | dict:
        """The configuration form (what :meth:`from_config` reads)."""
        if self.repository is not None:
            return {"repository": self.repository, "path": self.path}
        return {"embedded": self.path} if self.embedded else self.path

    @classmethod
    def json_schema(cls) -> dict:
        """The three forms as a JSON schema."""
        registry = {"type": "object", "additionalProperties": False,
                    "required": ["repository", "path"],
                    "properties": {"repository": {"type": "string", "minLength": 1,
                                                  "description": "registry repository, e.g. "
                                                                 "wvu-gnssdata"},
                                   "path": {"type": "string", "minLength": 1,
                                            "description": "path inside it, e.g. "
                                                           "truth/drive_1.xyz"}}}
        embedded = {"type": "object", "additionalProperties": False, "required": ["embedded"],
                    "properties": {"embedded": {"type": "string", "description": "name of a "
                                                "file embedded in the package (bcead.data."
                                                "embedded.embedded_names)"}}}
        return {"oneOf": [{"type": "string", "minLength": 1}, registry, embedded]}

    @property
    def registry_key(self) -> tuple[str, str] | None:
        """``(repository, path)`` of a registry file, else None."""
        return None if self.repository is None else (self.repository, self.path)

    def local_path(self, data_dir: str | os.PathLike | None = DATA_DIR) -> str:
        """Where the file is read from: ``<data_dir>/<repository>/<path>`` for a registry file
        (``data_dir`` None: the verified copy in the user cache, :func:`bcead.data.cache.
        obtain`), the package's copy of an embedded file, else the path itself."""
        if self.repository is not None:
            if data_dir is None:
                from bcead.data.cache import obtain

                return str(obtain(self.repository, self.path))
            return f"{Path(data_dir).as_posix()}/{self.repository}/{self.path}"
        if self.embedded:
            from bcead.data.embedded import embedded_path

            return str(embedded_path(self.path))
        return self.path


@dataclass(frozen=True)
class PeerResult:
    """A result another tool reported on the same recording (shown beside bcead's own figures
    in the target's summary, never highlighted): ``{name: ..., median: ..., rmse: ..., max: ...,
    source: ...}``; statistics in m (``variance`` m^2), any of :data:`PEER_STATISTICS`."""

    name: str
    values: tuple[tuple[str, float], ...]
    source: str = ""

    @classmethod
    def from_config(cls, value: Any, key: str, source: Any) -> PeerResult:
        """Parse the mapping form; InputError names ``key``."""
        if not isinstance(value, dict) or not isinstance(value.get("name"), str) or \
                not value["name"]:
            raise InputError(source, f"{key} must be a mapping with a 'name' and statistics "
                                     f"{list(PEER_STATISTICS)}, got {value!r}")
        unknown = sorted(set(value) - {"name", "source", *PEER_STATISTICS})
        if unknown:
            raise InputError(source, f"{key}: unknown keys {unknown}; expected name, source and "
                                     f"statistics {list(PEER_STATISTICS)}")
        stats = [(k, value[k]) for k in PEER_STATISTICS if value.get(k) is not None]
        bad = [k for k, v in stats if isinstance(v, bool) or not isinstance(v, int | float)
               or not v >= 0]
        if not stats or bad:
            raise InputError(source, f"{key}: needs non-negative numbers for at least one of "
                                     f"{list(PEER_STATISTICS)} (bad: {bad})")
        text = value.get("source") or ""
        if not isinstance(text, str):
            raise InputError(source, f"{key}.source must be text")
        return cls(value["name"], tuple((k, float(v)) for k, v in stats), text)

    def to_config(self) -> dict:
        """The configuration form (what :meth:`from_config` reads)."""
        return {"name": self.name, **dict(self.values),
                **({"source": self.source} if self.source else {})}

    @classmethod
    def json_schema(cls) -> dict:
        """The mapping form as a JSON schema."""
        stats = {k: {"type": ["number", "null"], "minimum": 0, "default": None,
                     "description": f"the peer's {k} (m{'^2' if k == 'variance' else ''}); "
                                    "null = not reported"} for k in PEER_STATISTICS}
        return {"type": "object", "additionalProperties": False, "required": ["name"],
                "properties": {"name": {"type": "string", "minLength": 1,
                                        "description": "the peer (tool, method, version)"},
                               "source": {"type": "string", "default": "",
                                          "description": "how the figures were measured"},
                               **stats}}


PEER_STATISTICS = ("median", "variance", "max", "rmse", "p95")
"""Statistics a :class:`PeerResult` may give (the rows of a target's summary)."""


@dataclass(frozen=True)
class Kind:
    """A dataset kind: what its entries need and how their observations are read.

    Attributes
    ----------
    name, description : str
    group : str
        Results sub-folder of its datasets (``results/<group>/<name>/``) unless they set one.
    format : str or None
        Observation format of ``files.obs`` (a format of :func:`bcead.ingest.load_table`); None for
        simulated kinds, whose datasets choose with ``observations``.
    required : tuple of str
        File roles every dataset of the kind must give.
    reference_format : str
        Default format of ``files.reference``.
    simulator : str or None
        ``replay`` or ``demo``: the observations are simulated by ``bcead simulate`` (names and
        titles of such datasets say so).
    notice : str or None
        Said in the title of every table and figure of its datasets (a licence condition).
    reference_label : str
        What its figures call the reference (``RTK reference`` for the WVU drives).
    """

    name: str
    description: str
    group: str
    format: str | None = None
    required: tuple[str, ...] = ()
    reference_format: str = "xyz"
    simulator: str | None = None
    notice: str | None = None
    reference_label: str = "reference"


KINDS: dict[str, Kind] = {}
"""Dataset kinds by name; :func:`register_kind` adds one."""


def register_kind(kind: Kind) -> Kind:
    """Add ``kind`` to :data:`KINDS` (the one place a kind is declared) and return it."""
    KINDS[kind.name] = kind
    return kind


for _kind in (
    Kind("rinex", "a user's RINEX observations + broadcast / precise ephemerides: static or "
         "kinematic, against any reference trajectory", "rinex", "rinex",
         ("obs", "nav", "reference")),
    Kind("wvu-rinex", "the WVU collects' RINEX observations + broadcast / precise ephemerides, "
         "RTK reference", "wvu", "rinex", ("obs", "nav", "reference"),
         reference_label="RTK reference"),
    Kind("wvu-gtsam", "the authors' preprocessed .gtsam / _w_ss.gtsam files", "wvu", "gtsam",
         ("obs", "reference"), reference_label="RTK reference"),
    Kind("smartloc", "libRSF smartLoc pseudoranges and ground truth (the receiver's "
         "corrections)", "smartloc", "smartloc", ("obs", "reference"),
         reference_format="smartloc"),
    Kind("smartloc-rtk", "libRSF smartLoc-RTKLIB: the smartLoc drives preprocessed by RTKLIB",
         "smartloc_rtk", "smartloc", ("obs", "reference"), reference_format="smartloc"),
    Kind("chemnitz", "libRSF Chemnitz City: GPS pseudoranges (range3 / pseudorange3 lines), no "
         "C/N0", "chemnitz", "smartloc", ("obs", "reference"), reference_format="smartloc"),
    Kind("urbannav", "libRSF UrbanNav (Hong Kong, Tokyo): one zip with an Input and a GT member",
         "urbannav", "smartloc", ("obs", "reference"), reference_format="smartloc",
         notice="UrbanNav, CC BY-NC-SA 4.0, non-commercial"),
    Kind("replay", "a real drive replayed by bcead simulate", "replay",
         required=("reference", "nav"), simulator="replay", reference_label="RTK reference"),
    Kind("demo", "the embedded scenario, no files", "demo", simulator="demo"),
):
    register_kind(_kind)


@dataclass(frozen=True)
class DatasetFiles(Validated):
    """The dataset's files (replay: reference, nav, sp3 and dcb feed the simulator)."""

    obs: FileRef | None = _f(None, "observation file (RINEX, .gtsam / _w_ss.gtsam, smartLoc "
                             "input)")
    nav: FileRef | None = _f(None, "RINEX broadcast navigation file")
    sp3: FileRef | None = _f(None, "SP3 precise orbits and clocks (optional)")
    dcb: tuple[FileRef, ...] = _f((), "CODE DCB files (P1-C1, P1-P2): code biases with "
                                  "precise clocks (RINEX, replay)")
    reference: FileRef | None = _f(None, "the reference trajectory (not needed by demo "
                                   "datasets)")

    def refs(self) -> list[tuple[str, FileRef]]:
        """Every ``(role, file)`` given (``dcb`` once per file)."""
        out = [(r, getattr(self, r)) for r in ("obs", "nav", "sp3", "reference")]
        return [(r, f) for r, f in out if f is not None] + [("dcb", f) for f in self.dcb]


def _kind_names() -> tuple[str, ...]:
    return tuple(KINDS)


@dataclass(frozen=True)
class Dataset(Validated):
    """One dataset, fully resolved (see the module doc; keys in ``config/README.md``)."""

    kind: str = _f(MISSING, "dataset kind (bcead.datasets.KINDS)", choices=_kind_names)
    title: str | None = _f(None, "title of its tables and figures; null = from the name (replay "
                           "and demo titles always say so)")
    group: str | None = _f(None, "results sub-folder (results/<group>/<name>/); null = the "
                           "kind's", pattern=r"[a-z][a-z0-9_-]*")
    files: DatasetFiles = field(default_factory=DatasetFiles)
    reference_format: str | None = _f(None, "format of files.reference: xyz ('sow X Y Z', GPS "
                                      "seconds of week, ECEF m; WVU truth) or smartloc (libRSF "
                                      "ground truth); null = the kind's",
                                      choices=("xyz", "smartloc"))
    static_reference: tuple[float, float, float] | None = _f(
        None, "the known ECEF position X, Y, Z of a static receiver (a surveyed station): every "
        "epoch is scored against it (bcead evaluate --static-reference), instead of a "
        "files.reference trajectory; real data only", "m")
    nominal: tuple[float, float, float] | None = _f(None, "fixed nominal point of the paper "
                                                    "model, ECEF X, Y, Z; required with mode "
                                                    "paper unless the table is a .gtsam file",
                                                    "m", "[BCE] examples/rnx_2_gtsam.cpp")
    mode: str = _f("standard", "measurement model: paper (the authors' linear model at the "
                   "nominal point) or standard (physically correct, any dataset); written to "
                   "the settings as model.mode", choices=("paper", "standard"))
    observations: str = _f("rinex", "replay / demo: which simulated file the estimators read, "
                           "rinex (through the measurement model) or gtsam (the authors' _w_ss "
                           "layout)", choices=("rinex", "gtsam"))
    simulation: str | None = _f(None, "replay / demo: name of the simulation (resources/"
                                "simulations/<name>/), shared by datasets that give it the same "
                                "kind, variant, seed, replay and files; null = the dataset name",
                                pattern=NAME_PATTERN)
    variant: str = _f("lq", "replay / demo: lq (degraded tracking, as the paper's software "
                      "receiver) or hq", choices=("lq", "hq"))
    seed: int = _f(1, "replay / demo: random seed of the simulation", low=0)
    replay: ReplayKeys = field(default_factory=ReplayKeys)
    table: ObservationSettings = field(default_factory=ObservationSettings)
    estimators: tuple[str, ...] | None = _f(None, "runs on it: names and groups (paper, "
                                            "extended) of bcead.estimators, and ESTIMATOR@"
                                            "VARIANT or GROUP@VARIANT for an estimator under a "
                                            "variant (bcead.variants); in table order, each "
                                            "variant after its estimator; null = the top-level "
                                            "list")
    settings: Settings = _f(Settings(), "estimation settings merged over the top-level ones "
                            "(bcead.settings keys, e.g. {preset: authors})")
    variants: Variants = _f(Variants(), "named settings overlays its runs ESTIMATOR@VARIANT "
                            "use, merged over the top-level variants: {name: {settings: {...}, "
                            "description: ...}}; the resolved spec keeps the ones it runs")
    peers: tuple[PeerResult, ...] = _f((), "results other tools reported on the same recording, "
                                       "shown beside bcead's in the target's summary: a list of "
                                       "{name, median, rmse, max, variance, p95, source} "
                                       "(statistics in m, variance m^2; any subset)")
    name: str = field(default="", compare=True)

    # --- construction ---------------------------------------------------------------------

    @classmethod
    def from_config(cls, name: str, entry: Mapping, *, estimators: Iterable[str] = ("paper",),
                    settings: Mapping | None = None, variants: Mapping | None = None,
                    source: str | os.PathLike | None = None) -> Dataset:
        """The dataset ``name`` of a config entry, with the top-level ``estimators``,
        ``settings`` and ``variants`` under its own; every check names the key
        (``datasets.<name>...``)."""
        where = f"datasets.{name}."
        if not isinstance(entry, Mapping):
            raise InputError(source, f"{where[:-1]} must be a mapping")
        mapping = dict(entry)
        mapping["settings"] = merge(dict(settings or {}), dict(entry.get("settings") or {}))
        spec = build(cls, mapping, where, source, name=name)
        shared = Variants.from_config(variants, "variants", source)
        return spec._resolved(list(estimators), shared, source)

    def _resolved(self, default_estimators: list[str], shared: Variants, source: Any
                  ) -> Dataset:
        kind = self.kind_spec
        where = f"datasets.{self.name}"
        variants = self.variants.over(shared)
        names = _runs(self.estimators or default_estimators, variants, f"{where}.estimators",
                      source)
        spec = dataclasses.replace(
            self, title=self._title(), group=self.group or kind.group,
            reference_format=self.reference_format or kind.reference_format,
            simulation=(self.simulation or self.name) if kind.simulator else None,
            estimators=tuple(names), settings=dataclasses.replace(
                self.settings, model=dataclasses.replace(self.settings.model, mode=self.mode)),
            variants=variants.only(split_run(n)[1] for n in names))
        spec.check(where, source)
        for run in spec.estimators:
            spec.run_settings(run, source)
        return spec

    @property
    def plain_estimators(self) -> tuple[str, ...]:
        """The runs that are registry estimators at the dataset's own settings."""
        return tuple(r for r in self.estimators if split_run(r)[1] is None)

    def run_settings(self, run: str, source: Any = None) -> Settings:
        """The settings of run ``run``: the dataset's, with its variant's overlay merged over
        them (InputError naming the variant when the result is not valid settings)."""
        variant = split_run(run)[1]
        if variant is None:
            return self.settings
        if variant not in self.variants:
            raise InputError(source, f"datasets.{self.name}: run '{run}' names the variant "
                                     f"'{variant}', which is not defined; known: "
                                     f"{list(self.variants.names)}")
        overlay = self.variants[variant].overlay
        try:
            return Settings.from_mapping(merge(self.settings.to_dict(), overlay), source)
        except InputError as exc:
            raise InputError(source, f"datasets.{self.name}: variant '{variant}': "
                                     f"{exc.message}") from None

    def _title(self) -> str:
        title = self.title or self.name.replace("_", " ")
        word = self.kind_spec.simulator
        if word and (self.title is None or word not in title.lower()):
            title = f"{word.capitalize()}: {title}"
        notice = self.kind_spec.notice
        if notice and notice not in title:
            title = f"{title} ({notice})"
        return title

    def check(self, where: str, source: Any = None) -> None:
        """Cross-field checks of one dataset (names, required files, nominal point)."""
        import re

        kind = self.kind_spec
        if not re.fullmatch(NAME_PATTERN, self.name):
            raise InputError(source, f"{where}: dataset names must match {NAME_PATTERN}")
        self._check_static_reference(where, source)
        for role in kind.required:
            if role == "reference" and self.static_reference is not None:
                continue
            if getattr(self.files, role) in (None, ()):
                raise InputError(source, f"{where}.files.{role} is required for kind "
                                         f"'{kind.name}'")
        if kind.simulator and kind.simulator not in self.name:
            raise InputError(source, f"{where}: {kind.simulator} dataset names must contain "
                                     f"'{kind.simulator}' (e.g. '{kind.simulator}_{self.name}')")
        if self.mode == "paper" and self.nominal is None and self.format != "gtsam":
            raise InputError(source, f"{where}: mode 'paper' needs the nominal point (nominal: "
                                     "[X, Y, Z] ECEF m)")
        if kind.simulator == "demo" and self.replay.fill_gaps_s != 0.0:
            raise InputError(source, f"{where}.replay.fill_gaps_s: the demo has no reference "
                                     "gaps to fill")

    def _check_static_reference(self, where: str, source: Any) -> None:
        if self.static_reference is None:
            return
        from bcead.io.truth import static_reference

        if self.simulated:
            raise InputError(source, f"{where}.static_reference: {self.kind} datasets are scored "
                                     "against their simulated reference")
        if self.files.reference is not None:
            raise InputError(source, f"{where}: give files.reference or static_reference, not "
                                     "both")
        try:
            static_reference(self.static_reference, source=f"{where}.static_reference")
        except InputError as exc:
            raise InputError(source, exc.message) from None

    # --- what it is made of ----------------------------------------------------------------

    @property
    def kind_spec(self) -> Kind:
        """The :class:`Kind` of this dataset."""
        return KINDS[self.kind]

    @property
    def reference_label(self) -> str:
        """What its figures call the reference (the kind's)."""
        return self.kind_spec.reference_label

    @property
    def simulated(self) -> bool:
        """True for replay and demo datasets (observations made by ``bcead simulate``)."""
        return self.kind_spec.simulator is not None

    @property
    def format(self) -> str:
        """Format of the observation file its table is built from."""
        return self.kind_spec.format or self.observations

    def table_settings(self) -> ObservationSettings:
        """The ``table`` settings with the nominal point where the table needs it (``.gtsam``
        files are made about it; the paper model linearises at it)."""
        use = self.nominal is not None and (self.format == "gtsam" or self.mode == "paper")
        return dataclasses.replace(self.table, nominal=self.nominal if use else None)

    def simulated_file(self, stem: str) -> str:
        """A file of its simulation (``resources/simulations/<simulation>/<stem>``)."""
        return f"{SIMULATIONS_DIR}/{self.simulation}/{stem}"

    def table_files(self, data_dir: str | os.PathLike | None = DATA_DIR) -> dict:
        """Files of its observation table by role (``obs``, ``nav``, ``sp3``; ``dcb`` a list)."""
        if self.simulated and self.format == "gtsam":
            return {"obs": self.simulated_file("observations_w_ss.gtsam")}
        if self.kind_spec.simulator == "demo":
            return {"obs": self.simulated_file("observations.obs"),
                    "nav": self.simulated_file("nav.rnx")}
        obs = self.simulated_file("observations.obs") if self.simulated else \
            self.files.obs.local_path(data_dir)
        out = {"obs": obs, **self._ephemerides(data_dir)}
        if self.files.dcb and self.format == "rinex":
            out["dcb"] = [f.local_path(data_dir) for f in self.files.dcb]
        return out

    def simulation_inputs(self, data_dir: str | os.PathLike | None = DATA_DIR) -> dict:
        """Files ``bcead simulate`` replays (reference, nav, sp3, dcb; none for the demo)."""
        if self.kind_spec.simulator != "replay":
            return {}
        out = {"reference": self.files.reference.local_path(data_dir),
               **self._ephemerides(data_dir)}
        if self.files.dcb:
            out["dcb"] = [f.local_path(data_dir) for f in self.files.dcb]
        return out

    def reference_file(self, data_dir: str | os.PathLike | None = DATA_DIR) -> str | None:
        """The reference trajectory (the demo's is simulated; None for a static reference)."""
        if self.kind_spec.simulator == "demo":
            return self.simulated_file("reference.xyz")
        if self.static_reference is not None:
            return None
        return self.files.reference.local_path(data_dir)

    def reference_inputs(self, data_dir: str | os.PathLike | None = DATA_DIR) -> list[str]:
        """The reference file its evaluation reads, as a list (empty for a static reference)."""
        path = self.reference_file(data_dir)
        return [] if path is None else [path]

    def reference_options(self, data_dir: str | os.PathLike | None = DATA_DIR) -> str:
        """The options of ``bcead evaluate`` (and ``bcead report trace / errors``) naming its
        reference: ``--static-reference X,Y,Z``, else ``--reference FILE --reference-format
        FMT`` (the file quoted for a shell)."""
        import shlex

        if self.static_reference is not None:
            return "--static-reference " + ",".join(f"{v:.4f}" for v in self.static_reference)
        return (f"--reference {shlex.quote(str(self.reference_file(data_dir)))} "
                f"--reference-format {self.reference_format}")

    def _ephemerides(self, data_dir) -> dict:
        refs = {role: getattr(self.files, role) for role in ("nav", "sp3")}
        return {role: ref.local_path(data_dir) for role, ref in refs.items() if ref is not None}

    def simulation_key(self) -> tuple:
        """What datasets sharing a simulation must agree on."""
        return self.kind, self.variant, self.seed, self.replay, self.files

    # --- the spec file ----------------------------------------------------------------------

    def to_dict(self) -> dict:
        """The resolved spec as a plain mapping (``name`` first; :func:`load_spec` reads it)."""
        return {"name": self.name, **to_mapping(self)}

    def write(self, path: str | os.PathLike) -> None:
        """Write the resolved spec as YAML, atomically."""
        import yaml

        from bcead.files.atomic import write_text

        write_text(path, yaml.safe_dump(self.to_dict(), sort_keys=False,
                                        default_flow_style=None, width=100))


def _runs(names: Iterable[str], variants: Variants, key: str, source: Any) -> list[str]:
    """Run names with groups expanded (``GROUP@VARIANT`` too), in table order: each estimator,
    then its variants in the order they are defined."""
    runs: list[str] = []
    for name in names:
        base, variant = split_run(str(name))
        if variant is not None and variant not in variants:
            raise InputError(source, f"{key}: '{name}' names the variant '{variant}', which is "
                                     f"not defined; known: {list(variants.names)}")
        members = expand_estimators([base], source=source)
        runs += [m if variant is None else f"{m}{SEPARATOR}{variant}" for m in members]
    order = {e: i for i, e in enumerate(estimator_names())}
    rank = {v: i + 1 for i, v in enumerate(variants.names)}

    def key_of(run: str) -> tuple[int, int]:
        base, variant = split_run(run)
        return order.get(base, len(order)), 0 if variant is None else rank[variant]

    return sorted(dict.fromkeys(runs), key=key_of)


def load_spec(path: str | os.PathLike) -> Dataset:
    """Read a spec written by :meth:`Dataset.write` (or any dataset entry with a ``name``)."""
    import yaml

    try:
        with open(path, encoding="utf-8") as handle:
            mapping = yaml.safe_load(handle)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        raise InputError(path, "not valid YAML", None if mark is None else mark.line + 1) \
            from None
    if not isinstance(mapping, dict) or not isinstance(mapping.get("name"), str):
        raise InputError(path, "a dataset spec is a mapping with a 'name' and the keys of a "
                               "dataset entry")
    mapping = dict(mapping)
    name = mapping.pop("name")
    return Dataset.from_config(name, mapping, source=path)
