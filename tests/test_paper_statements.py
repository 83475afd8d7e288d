"""The section-4 statements checker on synthetic RunLogs whose answers are
known: one pair that holds every statement, and changes that break each
one it is meant to catch."""

import numpy as np
import pandas as pd

from sprayer_drake.analysis.paper_statements import (
    aggressive_statements,
    statements_table,
)

T = np.arange(0.0, 35.0, 0.01)


def log(stroke, roll, pitch, boom):
    return pd.DataFrame(
        {
            "time_s": T,
            "stroke_FR_mm": stroke,
            "chassis_roll_deg": roll,
            "chassis_pitch_deg": pitch,
            "chassis_roll_rate_deg_s": np.gradient(roll, T),
            "chassis_pitch_rate_deg_s": np.gradient(pitch, T),
            "boom_height_R_outer_mm": boom,
        }
    )


def bump(center, width):
    return np.exp(-(((T - center) / width) ** 2))


def pair():
    plateau = 120 * (bump(17.0, 0.3) + bump(28.0, 0.3))
    baseline = log(
        np.minimum(plateau, 101.6 + 0 * T) + 0.5,
        3.0 * bump(18.0, 0.8) + 0.5 * np.sin(T),
        1.0 * np.sin(0.7 * T),
        1270 + 600 * (bump(18.5, 0.6) + bump(28.5, 0.6)) + 80 * bump(15, 0.3),
    )
    optimized = log(
        150 * np.sin(T),
        1.0 * bump(18.0, 0.8) + 0.3 * np.sin(15 * T),
        0.3 * np.sin(0.7 * T) + 0.2 * np.sin(12 * T),
        1270 + 200 * (bump(18.5, 0.6) + bump(28.5, 0.6)) + 85 * bump(15, 0.3),
    )
    return baseline, optimized


def test_a_pair_that_holds_every_statement():
    baseline, optimized = pair()
    statements = aggressive_statements(baseline, optimized)
    assert len(statements) == 10
    assert all(s.held for s in statements), statements_table(statements)
    assert statements[0].ours.startswith("2 (17.0 s, 28.0 s)")


def test_each_statement_can_be_missed():
    baseline, optimized = pair()
    third = baseline.copy()
    third["stroke_FR_mm"] = np.maximum(
        third["stroke_FR_mm"], 110 * bump(31.5, 0.3)
    )
    assert not aggressive_statements(third, optimized)[0].held
    # the optimized boom no better at 18 s, and worse at 15 s
    worse = optimized.copy()
    worse["boom_height_R_outer_mm"] = (
        1270 + 700 * bump(18.5, 0.6) + 300 * bump(15, 0.3)
    )
    by_words = {s.words: s for s in aggressive_statements(baseline, worse)}
    assert not by_words[
        "at 18 s the optimized configuration reduces the boom's variability"
    ].held
    assert not by_words[
        "at 15 s the optimized configuration brings the boom no benefit"
    ].held
    # a baseline that rolls left over the first terrace
    left = baseline.copy()
    left["chassis_roll_deg"] = -left["chassis_roll_deg"] - 1.0
    last = aggressive_statements(left, optimized)[-1]
    assert not last.held and last.ours.startswith("-")
    assert "**missed**" in statements_table([last])
