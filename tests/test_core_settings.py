"""The one configuration of estimation: defaults, presets, mapping round trip, bad keys/values."""

from __future__ import annotations

import dataclasses

import pytest

from bcead.errors import InputError
from bcead.settings import (
    PRESETS,
    BCESettings,
    ModelSettings,
    NoiseSettings,
    Settings,
    load_settings,
    settings_table,
)


def test_defaults_are_the_authors_values() -> None:
    s = Settings()
    assert (s.noise.code_var_m2, s.noise.phase_var_m2) == (6.25, 0.00390625)
    assert s.noise.weighting == "inverse_sin"
    assert (s.prior.clock_var_m2, s.prior.tropo_var_m2, s.prior.ambiguity_var_m2) == \
        (3e6, 0.1, 3e6)
    # (0.5, 0.5, 0.5, 1e3, 1e-3) x 10 dt  ->  per second
    rw = s.random_walk
    assert (rw.position_m2_per_s, rw.clock_m2_per_s, rw.tropo_m2_per_s) == (5.0, 1e4, 1e-2)
    assert (s.dcs.c, s.mm.null_scale, s.bce.max_iterations) == (2.5, 1e-6, 100)
    assert (s.solver.relative_tol, s.solver.lambda_initial) == (1e-5, 1e-5)
    vdp = s.bce.vdp
    assert (vdp.alpha, vdp.beta0, vdp.nu0, vdp.w0_inv_scale, vdp.tol) == (1.0, 1.0, None, 1.0,
                                                                          1e-5)


def test_correct_behaviour_by_default_and_authors_preset_switches_every_quirk() -> None:
    s = Settings()
    assert (s.mm.null_hypothesis, s.bce.mean_sign, s.bce.stopping) == \
        ("correct", "correct", "consecutive")
    a = Settings.from_mapping({"preset": "authors"})
    assert a.model.mode == "paper" and a.model.paper_elevation == "authors"
    # the authors' gtsam LM: 100 linearisations, the cost test alone; by default re-weighted
    # solves also need the position to converge (and get more linearisations for it)
    assert (a.solver.max_iterations, a.solver.step_tol_m) == (100, None)
    assert (s.solver.max_iterations, s.solver.step_tol_m) == (300, 1e-3)
    assert (a.mm.null_hypothesis, a.mm.inlier, a.mm.warm_start) == ("authors", "unweighted",
                                                                    False)
    assert (a.bce.mean_sign, a.bce.stopping, a.bce.cost, a.bce.offsets) == \
        ("authors", "authors", "error", "mean")
    assert a.model.systems == ("G",)
    # the authors' BCE code: libcluster pass for pass; BCE-AD (no code): its paper's stopping rule
    assert (s.bce.vdp.cell_size, a.bce.vdp.cell_size) == (32, None)
    assert (s.bce.vdp.tol_mode, a.bce.vdp.tol_mode) == ("per_sample", "relative")
    assert (s.bce_ad.stopping, a.bce_ad.stopping) == (None, "consecutive")
    # the paper's truncation level M* for BCE-AD in both; BCE's VDP unbounded
    assert s.bce_ad.vdp.max_clusters == a.bce_ad.vdp.max_clusters == 20
    assert s.bce.vdp.max_clusters is None and a.bce_ad.vdp.cell_size == 32
    # user settings override the preset
    b = Settings.from_mapping({"preset": "authors", "bce": {"mean_sign": "correct"}})
    assert b.bce.mean_sign == "correct" and b.bce.stopping == "authors"
    assert set(PRESETS) == {"authors", "gtsam"}
    assert Settings.from_mapping({"preset": "gtsam"}).cauchy.c == 0.1  # gtsam Cauchy default


def test_round_trip_and_replace() -> None:
    s = Settings.from_mapping({"preset": "authors", "bce_ad": {"mcfs": {"n_clusters": 4}}})
    assert Settings.from_mapping(s.to_dict()) == s
    t = s.replace(dcs={"c": 1e9})
    assert t.dcs.c == 1e9 and t.bce_ad.mcfs.n_clusters == 4


@pytest.mark.parametrize(("mapping", "message"), [
    ({"bce": {"mean_signs": "x"}}, "unknown setting 'bce.mean_signs'"),
    ({"bce_ad": {"mcfs": {"k": 3}}}, "unknown setting 'bce_ad.mcfs.k'"),
    ({"solver": {"backend": "qr"}}, "setting 'solver.backend' must be one of"),
    ({"dcs": {"c": "wide"}}, "setting 'dcs.c' must be float"),
    ({"dcs": {"c": -1.0}}, "setting 'dcs.c' must lie in"),
    ({"bce": {"max_iterations": 2.5}}, "setting 'bce.max_iterations' must be int"),
    ({"model": {"use_phase": 1}}, "setting 'model.use_phase' must be bool"),
    ({"model": "paper"}, "setting 'model' must be a mapping"),
    ({"noise": {"code_var_m2": None}}, "may not be null"),
    ({"preset": "nobody"}, "preset: unknown 'nobody'"),
])
def test_bad_settings_name_the_key(mapping: dict, message: str) -> None:
    with pytest.raises(InputError, match=message):
        Settings.from_mapping(mapping)


def test_load_settings_yaml(tmp_path) -> None:
    good = tmp_path / "ok.yaml"
    good.write_text("preset: authors\nbce:\n  max_iterations: 3\nmodel:\n  systems: [G, R]\n")
    s = load_settings(good)
    assert s.bce.max_iterations == 3 and s.model.systems == ("G", "R")
    assert load_settings(_write(tmp_path / "empty.yaml", "")) == Settings()
    with pytest.raises(InputError, match=r"bad\.yaml.*unknown setting 'dcs.width'"):
        load_settings(_write(tmp_path / "bad.yaml", "dcs:\n  width: 3\n"))
    with pytest.raises(InputError, match=r"broken\.yaml:\d+: not valid YAML"):
        load_settings(_write(tmp_path / "broken.yaml", "dcs:\n  c: [1\n"))


def test_settings_table_documents_every_field() -> None:
    table = settings_table()

    def keys(cls, prefix=""):
        for f in dataclasses.fields(cls):
            if dataclasses.is_dataclass(f.type) or f.default is dataclasses.MISSING:
                yield from keys(type(getattr(cls(), f.name)), f"{prefix}{f.name}.")
            else:
                yield f"{prefix}{f.name}"

    for key in keys(Settings):
        assert f"`{key}`" in table


def _write(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize(("build", "message"), [
    (lambda: ModelSettings(mode="fancy"), "setting 'ModelSettings.mode' must be one of"),
    (lambda: NoiseSettings(code_var_m2=-1.0), "setting 'NoiseSettings.code_var_m2' must lie"),
    (lambda: BCESettings(max_iterations=2.5), "setting 'BCESettings.max_iterations' must be int"),
    (lambda: Settings(dcs="wide"), "setting 'Settings.dcs' must be a DCSSettings"),
])
def test_settings_built_directly_are_checked_too(build, message) -> None:
    with pytest.raises(InputError, match=message):
        build()


def test_settings_built_directly_are_normalised() -> None:
    s = ModelSettings(systems=["G", "R"], min_elevation_deg=5)
    assert s.systems == ("G", "R") and isinstance(s.min_elevation_deg, float)
    assert Settings(model=s).model is s
