"""Settings: the seed's defaults, YAML round trips, and refusals that name the setting."""

import pytest
import yaml

from rotornav.config import ConfigError, LaserSettings, Settings, load_settings


def test_defaults_are_the_papers_setup():
    s = Settings()
    # Hokuyo UTM-30LX: 270 deg in 0.25 deg steps is 1080 steps, 1081 beams.
    assert s.laser.n_beams == 1081
    assert (s.laser.range_min_m, s.laser.range_max_m, s.laser.rate_hz, s.laser.range_noise) == (0.1, 30.0, 40.0, 0.015)
    assert s.grid.cell_m == 0.01
    assert s.vehicle.radius_m == pytest.approx(0.276)
    assert s.vehicle.mass_kg == 0.340


def test_full_turn_has_no_duplicate_beam():
    assert LaserSettings(fov_deg=360, increment_deg=1).n_beams == 360


def test_yaml_round_trip(tmp_path):
    s = Settings()
    s.laser.range_noise = 0.02
    s.world.kind = "maze"
    path = tmp_path / "s.yaml"
    path.write_text(s.to_yaml())
    assert load_settings(path) == s
    assert yaml.safe_load(s.to_yaml(comments=False)) == yaml.safe_load(s.to_yaml())


@pytest.mark.parametrize(
    "text, expect",
    [
        ("laser:\n  range_max_m: -3\n", ["laser.range_max_m", "-3", "greater than 0"]),
        ("grid:\n  cell_m: 5\n", ["grid.cell_m", "5", "less than or equal to 1"]),
        ("laser:\n  range_min_m: 40\n", ["range_min_m (40.0) must be below range_max_m (30.0)"]),
        ("world:\n  kind: castle\n", ["world.kind", "castle", "office"]),
        ("laser:\n  rang_max_m: 3\n", ["laser.rang_max_m", "Extra inputs are not permitted"]),
        # NaN and inf are never a setting: a NaN fault time used to mean the fault never happened.
        ("mission:\n  blackout_start_s: .nan\n", ["mission.blackout_start_s", "finite number"]),
        ("mission:\n  gust_burst_start_s: .inf\n", ["mission.gust_burst_start_s", "finite number"]),
    ],
)
def test_bad_values_name_setting_value_and_range(tmp_path, text, expect):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_settings(path)
    message = str(info.value)
    assert str(path) in message
    for part in expect:
        assert part in message


def test_a_binary_settings_file_is_refused(tmp_path):
    path = tmp_path / "ls.yaml"
    path.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ConfigError, match="ls.yaml: not a text file of YAML settings"):
        load_settings(path)


def test_broken_yaml_names_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("laser:\n  range_max_m: [1, 2\ngrid: {}\n")
    with pytest.raises(ConfigError, match=r"broken.yaml:\d+: not valid YAML"):
        load_settings(path)


def test_missing_file():
    with pytest.raises(ConfigError, match="cannot read settings file"):
        load_settings("/nonexistent/settings.yaml")


def _leaves(model, prefix=""):
    """(dotted name, field) of every setting below ``model``."""
    from pydantic import BaseModel

    for name, f in type(model).model_fields.items():
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            yield from _leaves(value, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", f


def test_every_setting_says_in_one_line_what_it_is():
    """Each description is one line of at most 120 characters (the evidence for a value lives
    in docs/settings_notes.md), and every setting that page names exists."""
    import re
    from pathlib import Path

    leaves = dict(_leaves(Settings()))
    bad = {k: len(f.description or "") for k, f in leaves.items()
           if not f.description or len(f.description) > 120 or "\n" in f.description}
    assert not bad, bad
    notes = Path(__file__).parents[1] / "docs" / "settings_notes.md"
    named = re.findall(r"^### `([\w.]+)`", notes.read_text(), flags=re.M)
    assert named and not set(named) - set(leaves), set(named) - set(leaves)


def test_the_core_takes_every_value_from_the_settings(monkeypatch):
    """One source for every setting: the C++ settings structs hold zeros, not defaults of
    their own, and the Python wrappers set every field of them from the pydantic settings.
    Each struct is swapped for a recorder of the fields set while the wrapper builds it; a
    C++ field left unset would read its zero, so it must be in the record (or be an input the
    caller sets per call: the match's prior, from the guess's covariance)."""
    from rotornav import _core
    from rotornav.config import MatcherSettings, PlannerSettings, VehicleSettings
    from rotornav.control.inverse_simulation import InverseSimulation
    from rotornav.planning.field import core_settings as field_settings
    from rotornav.slam.matcher import core_settings as match_settings
    from rotornav.vehicle.model import core_params

    def fields(cls) -> set[str]:
        return {k for k, v in vars(cls).items() if isinstance(v, property)}

    def recorded(name: str, build, vectors: tuple[str, ...] = ()) -> tuple[set[str], set[str]]:
        cls, seen = getattr(_core, name), set()
        # The struct as C++ makes it: all zeros, every field.
        assert all(getattr(cls(), k) == 0 for k in fields(cls)), name

        class Recorder:
            def __setattr__(self, key, value):
                assert key in fields(cls), f"{name} has no field {key}"
                seen.add(key)

            def set_vectors(self, *values):
                seen.update(vectors)

        monkeypatch.setattr(_core, name, Recorder)
        build()
        monkeypatch.setattr(_core, name, cls)
        return fields(cls) | set(vectors), seen

    per_call = {"prior_xx", "prior_xy", "prior_yy"}
    want, got = recorded("MatchSettings", lambda: match_settings(MatcherSettings(), 1, 30.0, (0.0, 0.015)))
    assert want - per_call == got, want - per_call - got
    want, got = recorded("FieldSettings", lambda: field_settings(PlannerSettings(), 1))
    assert want == got, want - got
    want, got = recorded("HeliParams", lambda: core_params(VehicleSettings()))  # the default stabiliser: hold
    assert want == got, want - got
    want, got = recorded("IsSettings", lambda: InverseSimulation(), ("weights_u", "weights_h", "c_min", "c_max"))
    assert want == got, want - got


def test_presets_are_named_files_that_load():
    """Every preset of rotornav/presets loads over the defaults and says in its first line
    what it is for; the recorded-log preset changes what it says it changes; a preset laid
    under a file lets the file win; an unknown name is refused naming the ones there are."""
    from rotornav.config import preset_names, preset_summary, read_preset

    names = preset_names()
    assert {"paper", "recorded-log", "utm30lx"} <= set(names)
    for name in names:
        assert load_settings(preset=name) != Settings() and preset_summary(name), name
    log = load_settings(preset="recorded-log")
    assert (log.grid.cell_m, log.slam.restart_after, log.grid.sided_hits) == (0.02, 1, False)
    assert read_preset("recorded-log")["slam"]["matcher"]["recasts"] == 2
    with pytest.raises(ConfigError, match="unknown preset 'nope'.*paper, recorded-log"):
        load_settings(preset="nope")


def test_a_file_over_a_preset_wins(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("grid:\n  cell_m: 0.05\n")
    s = load_settings(path, preset="recorded-log")
    assert s.grid.cell_m == 0.05 and s.slam.restart_after == 1
