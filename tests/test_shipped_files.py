"""Every scenario, study and calibration file shipped with the package
loads, and a file written for 0.2.0 loads unchanged through the
documented migration (docs/migration.md): each moved key in its new
place, with one note saying which key moved where."""

import warnings
from pathlib import Path

import pytest

from sprayer_drake.calibration.spec import load_calibration
from sprayer_drake.core.errors import InputError
from sprayer_drake.scenario import load_scenario
from sprayer_drake.scenario.migrate import MOVED_KEYS, ScenarioMigration
from sprayer_drake.study.spec import load_study

ROOT = Path(__file__).resolve().parents[1]
LEGACY = Path(__file__).resolve().parent / "data" / "legacy_0_2_0"


def _shipped(folder: str) -> list[Path]:
    files = sorted((ROOT / folder).glob("*.yaml"))
    assert files, folder
    return files


@pytest.mark.parametrize("path", _shipped("scenarios"), ids=lambda p: p.name)
def test_shipped_scenario_loads_without_migrating(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioMigration)
        load_scenario(path)


@pytest.mark.parametrize("path", _shipped("studies"), ids=lambda p: p.name)
def test_shipped_study_or_calibration_loads_without_migrating(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioMigration)
        if path.name.startswith("calibrate_"):
            load_calibration(path)
        else:
            assert load_study(path).runs


def test_a_0_2_0_scenario_loads_with_one_note_per_moved_key():
    with pytest.warns(ScenarioMigration) as notes:
        s = load_scenario(LEGACY / "fidelity_reference.yaml")
    assert s.tire.resolution_hint_m == 0.05
    assert s.optimization.tire.resolution_hint_m == 0.01
    lines = sorted(str(n.message) for n in notes)
    assert len(lines) == 2
    for line in lines:
        assert "fidelity_reference.yaml" in line and "moved to" in line
        assert "\n" not in line
    assert any(
        "'resolution.tire_hint_m' moved to 'tire.resolution_hint_m'" in line
        for line in lines
    )


def test_a_0_2_0_study_loads_through_the_migration():
    with pytest.warns(ScenarioMigration):
        study = load_study(LEGACY / "fidelity_study.yaml")
    by_id = {r.id: r.scenario for r in study.runs}
    assert by_id["baseline_fine"].tire.resolution_hint_m == 0.05
    fine = by_id["optimized_fine"]
    assert fine.tire.resolution_hint_m == 0.05
    assert fine.optimization.tire.resolution_hint_m == 0.01


def test_a_key_set_under_both_names_is_refused():
    with pytest.raises(InputError) as err:
        load_scenario(
            None,
            {
                "resolution.tire_hint_m": 0.05,
                "tire.resolution_hint_m": 0.1,
            },
        )
    assert "tire.resolution_hint_m" in str(err.value)
    assert "resolution.tire_hint_m" in str(err.value)


def test_every_moved_key_is_documented():
    doc = (ROOT / "docs" / "migration.md").read_text()
    for old, new in MOVED_KEYS.items():
        assert f"`{'.'.join(old)}`" in doc and f"`{'.'.join(new)}`" in doc


def test_a_0_2_0_sweep_over_a_moved_key_loads():
    with pytest.warns(ScenarioMigration):
        study = load_study(LEGACY / "sweep_study.yaml")
    hints = sorted(r.scenario.tire.resolution_hint_m for r in study.runs)
    assert hints == [0.1, 0.2]
