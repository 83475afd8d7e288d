"""The section-4 statements checker on synthetic RunLogs whose answers are
known: one pair that holds every statement, and changes that break each
one it is meant to catch."""

import numpy as np
import pandas as pd

from sprayer_drake.analysis.paper_statements import (
    LIFTOFF_EPISODE_MAX_S,
    LIFTOFF_SHARE_MAX,
    aggressive_statements,
    statement_rows,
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


def with_liftoff(frame, episodes):
    """``frame`` with optimization-tire loads: 20 kN, but the RR tire
    off the terrain (0 N) over each (start, length) of ``episodes`` [s]."""
    out = frame.copy()
    for c in ("FL", "FR", "RL"):
        out[f"opt_tire_fz_{c}_N"] = 20e3 + 0 * T
    rr = 20e3 + 0 * T
    for start, length in episodes:
        # sample-centred edges so that each episode is length / 0.01 samples
        rr[(T >= start - 0.005) & (T < start + length - 0.005)] = 0.0
    out["opt_tire_fz_RR_N"] = rr
    return out


BRIEF = [(10.0, 0.4), (16.0, 0.4), (22.0, 0.4), (30.0, 0.4)]
"""Four 0.4 s lift-offs: 1.6 s, 5.3 % of the 30 s window from 5 s."""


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
    return baseline, with_liftoff(optimized, BRIEF)


def test_a_pair_that_holds_every_statement():
    baseline, optimized = pair()
    statements = aggressive_statements(baseline, optimized)
    assert len(statements) == 12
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
    last = by_words_of(aggressive_statements(left, optimized))[
        "crossing the first terrace, the baseline rolls to the right "
        "(positive roll), the optimized less"
    ]
    assert not last.held and last.ours.startswith("-")
    assert "**missed**" in statements_table([last])


def by_words_of(statements):
    return {s.words: s for s in statements}


SPIKES = {
    angle: f"... but a higher {angle} rate, in sharp high-frequency spikes"
    for angle in ("roll", "pitch")
}
BRIEF_WORDS = (
    "the optimization tires lose contact only occasionally and briefly"
)
OCCURS_WORDS = "the optimization tires do lose contact at times"


def sine(hz, amplitude):
    return amplitude * np.sin(2 * np.pi * hz * T)


def with_rates(frame, roll_rate, pitch_rate):
    out = frame.copy()
    out["chassis_roll_rate_deg_s"] = roll_rate
    out["chassis_pitch_rate_deg_s"] = pitch_rate
    return out


def rate_pair(optimized_rate):
    """A baseline whose rates are a 0.3 Hz swing of 20 deg/s with a small
    6 Hz ripple (1 deg/s), and an optimized run whose rates (roll and
    pitch alike) are ``optimized_rate``."""
    baseline, optimized = pair()
    rate = sine(0.3, 20.0) + sine(6.0, 1.0)
    return (
        with_rates(baseline, rate, rate),
        with_rates(optimized, optimized_rate, optimized_rate),
    )


def test_a_slow_large_swing_is_not_spikes():
    # a 0.5 Hz swing of 40 deg/s: twice the baseline's full-band peak,
    # but nothing above 2 Hz, so no spikes
    baseline, optimized = rate_pair(sine(0.5, 40.0))
    statements = by_words_of(aggressive_statements(baseline, optimized))
    for angle in ("roll", "pitch"):
        s = statements[SPIKES[angle]]
        assert s.numbers["optimized_peak_deg_s"] > (
            1.5 * s.numbers["baseline_peak_deg_s"]
        )
        assert not s.held and s.verdict == "missed", s
        assert s.numbers["optimized_hp_spike_deg_s"] < 0.1


def test_a_high_frequency_burst_is_spikes():
    # a 2 s burst at 5 Hz of 4 deg/s on a 0.3 Hz swing of 5 deg/s: its
    # full-band peak (about 9) under the baseline's (about 21), its
    # high-passed peak (about 4) over the baseline's ripple (1)
    burst = ((T >= 20.0) & (T < 22.0)) * sine(5.0, 4.0)
    baseline, optimized = rate_pair(sine(0.3, 5.0) + burst)
    statements = by_words_of(aggressive_statements(baseline, optimized))
    for angle in ("roll", "pitch"):
        s = statements[SPIKES[angle]]
        assert (
            s.numbers["optimized_peak_deg_s"]
            < (s.numbers["baseline_peak_deg_s"])
        )
        assert s.held, s
        assert 3.5 < s.numbers["optimized_hp_spike_deg_s"] < 4.5
        assert 0.9 < s.numbers["baseline_hp_spike_deg_s"] < 1.1
        assert "full band" in s.ours


def test_one_odd_sample_is_not_spikes():
    # one sample 20 deg/s off: the largest high-passed value jumps over
    # the baseline's, the percentile (the top 0.1 % set aside) does not
    rate = sine(0.3, 5.0)
    rate[2000] += 20.0
    baseline, optimized = rate_pair(rate)
    s = by_words_of(aggressive_statements(baseline, optimized))[SPIKES["roll"]]
    assert (
        s.numbers["optimized_hp_peak_deg_s"]
        > 10 * (s.numbers["baseline_hp_peak_deg_s"])
    )
    assert not s.held, s


def test_brief_occasional_liftoff_holds():
    baseline, optimized = pair()
    statements = by_words_of(aggressive_statements(baseline, optimized))
    brief, occurs = statements[BRIEF_WORDS], statements[OCCURS_WORDS]
    assert brief.held and occurs.held
    assert brief.numbers["liftoff_episodes"] == 4
    assert abs(brief.numbers["liftoff_longest_s"] - 0.4) < 0.011
    assert 0.04 < brief.numbers["liftoff_fraction"] < 0.06
    assert brief.ours.startswith("5.3 % / 0.40 s (4 episodes)")


def test_one_long_liftoff_misses():
    # 1.5 s in all (5 % of the window), but in one episode
    baseline, optimized = pair()
    long = with_liftoff(optimized, [(20.0, 1.5)])
    statements = by_words_of(aggressive_statements(baseline, long))
    brief = statements[BRIEF_WORDS]
    assert brief.numbers["liftoff_fraction"] < LIFTOFF_SHARE_MAX
    assert brief.numbers["liftoff_longest_s"] > LIFTOFF_EPISODE_MAX_S
    assert not brief.held and brief.verdict == "missed"
    assert statements[OCCURS_WORDS].held


def test_too_much_liftoff_misses():
    # nine 0.4 s episodes: each brief, 3.6 s in all, 12 % of the window
    baseline, optimized = pair()
    often = with_liftoff(optimized, [(6.0 + 3 * k, 0.4) for k in range(9)])
    statements = by_words_of(aggressive_statements(baseline, often))
    brief = statements[BRIEF_WORDS]
    assert abs(brief.numbers["liftoff_fraction"] - 0.12) < 0.005
    assert brief.numbers["liftoff_longest_s"] <= LIFTOFF_EPISODE_MAX_S
    assert not brief.held and brief.verdict == "missed"


def test_no_liftoff_is_not_seen():
    baseline, optimized = pair()
    never = with_liftoff(optimized, [])
    statements = by_words_of(aggressive_statements(baseline, never))
    occurs = statements[OCCURS_WORDS]
    assert not occurs.held and occurs.verdict == "not seen"
    assert occurs.ours == "0"
    assert "**not seen**" in statements_table([occurs])
    # lift-off before the window does not count
    early = with_liftoff(optimized, [(2.0, 0.4)])
    assert not by_words_of(aggressive_statements(baseline, early))[
        OCCURS_WORDS
    ].held
    # nor does a log without the optimization tires' loads pass
    bare = never.drop(columns=[f"opt_tire_fz_{c}_N" for c in "FL FR".split()])
    for words in (BRIEF_WORDS, OCCURS_WORDS):
        s = by_words_of(aggressive_statements(baseline, bare))[words]
        assert not s.held and s.verdict == "not seen"


def test_statement_rows():
    baseline, optimized = pair()
    statements = aggressive_statements(baseline, optimized)
    rows = statement_rows(statements)
    assert len(rows) == len(statements)
    assert set(rows[0]) == {"words", "measure", "ours", "verdict"}
    assert [r["verdict"] for r in rows] == ["held"] * len(rows)
    table = statements_table(statements).splitlines()
    assert len(table) == 2 + len(rows)
    assert all(r["ours"] in line for r, line in zip(rows, table[2:]))
    # four cells a line: no unescaped "|" in the text
    assert all(line.replace("\\|", "").count("|") == 5 for line in table), (
        table
    )
