"""ngslce.regime_map.grid_brackets: the onset as a map's grid brackets it (doc/data/thresholds.csv)."""

from ngslce.regime_map import THRESHOLD_COLUMNS, grid_brackets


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
