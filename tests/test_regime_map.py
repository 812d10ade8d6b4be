"""ngslce.regime_map.grid_brackets: the onset as a map's grid brackets it (doc/data/thresholds.csv)."""

import csv

from ngslce.regime_map import THRESHOLD_COLUMNS, grid_brackets, merged_thresholds


def _row(length, intensity, verdict, gravity=False, law="paper-calibrated"):
    return {"law": law, "length_m": length, "intensity_w_m2": intensity, "gravity": gravity, "verdict": verdict}


def test_grid_brackets_from_a_map():
    rows = [_row(6e-3, j, v) for j, v in ((6e4, "static"), (8e4, "static"), (1e5, "undecided"),
                                          (1.2e5, "oscillating"), (1.4e5, "static"), (1.6e5, "complex"))]
    rows += [_row(8e-3, j, v) for j, v in ((6e4, "oscillating"), (8e4, "oscillating"))]  # onset below the grid
    rows += [_row(6e-3, j, v, gravity=True) for j, v in ((6e4, "static"), (8e4, "complex"))]
    rows += [_row(10e-3, j, v) for j, v in ((6e4, "static"), (8e4, "failed"))]  # nothing self-oscillates
    # as read back from the CSV: strings
    rows += [{k: str(v) for k, v in _row(15e-3, j, w).items()} for j, w in (("6e4", "static"), ("8e4", "complex"))]
    out = {(r["length_m"], r["gravity"]): r for r in grid_brackets(rows)}
    assert all(set(THRESHOLD_COLUMNS) <= set(r) for r in out.values())
    six = out[(6e-3, False)]
    # the undecided cell stays inside the bracket, the static cell above the onset is reported, not used
    assert (six["bracket_low"], six["bracket_high"], six["threshold_w_m2"]) == (8e4, 1.2e5, 1e5)
    assert six["between"] == "100000: undecided" and six["static_above"] == "140000"
    eight = out[(8e-3, False)]
    assert (eight["bracket_low"], eight["bracket_high"], eight["threshold_w_m2"]) == ("", 6e4, "")
    assert (out[(6e-3, True)]["bracket_low"], out[(6e-3, True)]["bracket_high"]) == (6e4, 8e4)
    ten = out[(10e-3, False)]
    assert (ten["bracket_low"], ten["bracket_high"], ten["between"]) == (6e4, "", "80000: failed")
    assert out[(15e-3, False)]["threshold_w_m2"] == 7e4


def test_thresholds_of_the_grid_and_of_a_bisection_share_the_file(tmp_path):
    """Each study replaces only its own rows of doc/data/thresholds.csv: (law, length, gravity, method)."""
    grid = grid_brackets([_row(6e-3, 8e4, "static"), _row(6e-3, 1e5, "oscillating"),
                          _row(8e-3, 8e4, "static"), _row(8e-3, 1.2e5, "oscillating")])
    path = tmp_path / "thresholds.csv"

    def write(rows):
        keys = list(dict.fromkeys(k for r in rows for k in r))
        with open(path, "w", newline="") as f:
            writer = csv.DictWriter(f, keys, restval="")
            writer.writeheader()
            writer.writerows(rows)

    write(merged_thresholds(path, grid))
    bisection = [{"law": "paper-calibrated", "length_m": 6e-3, "gravity": False, "threshold_w_m2": 8.875e4,
                  "bracket_low": 8.75e4, "bracket_high": 9e4, "method": "bisection"}]
    write(merged_thresholds(path, bisection))
    rows = merged_thresholds(path, [])
    assert sorted((float(r["length_m"]), r["method"]) for r in rows) == [
        (6e-3, "bisection"), (6e-3, "grid"), (8e-3, "grid")]
    # the map written again (6 mm only) replaces its own 6 mm row and keeps the rest
    write(merged_thresholds(path, grid_brackets([_row(6e-3, 8e4, "static"), _row(6e-3, 9e4, "complex")])))
    rows = {(float(r["length_m"]), r["method"]): r for r in merged_thresholds(path, [])}
    assert len(rows) == 3 and float(rows[(6e-3, "grid")]["bracket_high"]) == 9e4
    assert float(rows[(6e-3, "bisection")]["bracket_low"]) == 8.75e4


def test_markdown_tables_one_table_per_law_and_gravity():
    from ngslce.regime_map import markdown_tables

    rows = [{**_row(6e-3, 1e5, "oscillating"), "frequency_hz": 26.73, "mode": 2, "amplitude_mm": 0.162},
            {**_row(6e-3, 8e4, "static"), "frequency_hz": "", "mode": "", "amplitude_mm": ""},
            {**_row(8e-3, 8e4, "failed"), "frequency_hz": "", "mode": "", "amplitude_mm": ""},
            {**_row(6e-3, 8e4, "static", gravity="True"), "frequency_hz": "", "mode": "", "amplitude_mm": ""}]
    text = markdown_tables(rows)
    assert text.count("| L (mm) |") == 2 and "gravity on" in text and "gravity off" in text
    assert "| 6 | static | oscillating 26.7 Hz, mode 2, 0.16 mm |" in text
    assert "| 8 | failed | not run |" in text  # a cell without a run says so
    rows[0]["longest_regime"] = "23 cycles 0.079-3.931 s (5.9 Hz, 1.92 mm, 22 shadowed)"
    text = markdown_tables(rows)
    assert text.count("| L (mm) |") == 3 and "longest cycling regime" in text
    assert "| 6 | - | 23 cycles 0.079-3.931 s (5.9 Hz, 1.92 mm, 22 shadowed) |" in text
