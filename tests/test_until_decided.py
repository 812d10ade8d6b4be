"""analysis.until_decided: a run goes on in chunks while its verdict is "undecided", up to max_end_time."""

import dataclasses

import pytest

from ngslce.io import read_results
from ngslce.run import run_scene
from ngslce.scene import SceneError, loads_scene

# a dry lit beam that shadows itself within ~0.05 s: after 0.04 s it has not cycled long enough to be
# judged; a loose time tolerance keeps the test cheap (the verdict, not the accuracy, is tested)
SCENE = """
[mesh]
beam_elements_along = 8
[heat]
[light]
peak_intensity = 3.5e5
[analysis]
kind = "transient"
end_time = 0.04
until_decided = true
max_end_time = 0.08
[time]
tolerance = 5e-3
[solver]
threads = 1
[output]
png = false
"""


def test_an_undecided_run_is_extended_and_its_verdict_stored(tmp_path):
    res = read_results(run_scene(loads_scene(SCENE), tmp_path / "r.h5", progress=False))
    t = res["timeseries"]["time"]
    verdict = res["verdict"]["attrs"]
    # judged at the end of each chunk: undecided at 0.05 s, so the run went on past end_time
    assert verdict["at_0.0400s"] == "undecided"
    assert 0.04 < t[-1] <= 0.08 + 1e-12
    # the stored verdict is of the whole record, with its evidence
    assert verdict["end_time_s"] == pytest.approx(t[-1])
    assert verdict["verdict"] in ("static", "oscillating", "complex", "intermittent", "undecided")
    if verdict["verdict"] == "undecided":
        assert t[-1] == pytest.approx(0.08)  # it stops undecided only at max_end_time


def test_a_decided_run_is_not_extended(tmp_path):
    """Without light nothing moves: static at once, no chunk added (steps of at most 1 ms: enough
    samples to be judged)."""
    scene = loads_scene(SCENE.replace("[light]\npeak_intensity = 3.5e5\n", "").replace(
        "tolerance = 5e-3", "tolerance = 5e-3\ndt_max = 1e-3"))
    res = read_results(run_scene(scene, tmp_path / "r.h5", progress=False))
    assert res["timeseries"]["time"][-1] == pytest.approx(0.04)
    assert res["verdict"]["attrs"]["verdict"] == "static"


@pytest.mark.parametrize("text, field", [
    ("[analysis]\nkind = 'transient'\nend_time = 1.0\nuntil_decided = true\nmax_end_time = 0.5\n",
     "analysis.max_end_time"),
    ("[analysis]\nkind = 'transient'\nmax_end_time = 3.0\n", "analysis.max_end_time"),
    ("[analysis]\nkind = 'static'\nuntil_decided = true\n", "analysis.until_decided"),
])
def test_inconsistent_decision_settings_are_refused(text, field):
    with pytest.raises(SceneError, match=field):
        loads_scene(text)


def test_an_undecided_case_run_to_its_end_goes_on_when_asked_until_decided(tmp_path):
    """A sweep's case run to its end time without until_decided, undecided there, continues from its
    checkpoint once its scene asks until_decided (a restart may change how long to run), and a case so
    continued is then done."""
    from ngslce.sweep import case_state, run_or_resume

    plain = loads_scene(SCENE.replace("until_decided = true\nmax_end_time = 0.08\n", ""))
    deciding = loads_scene(SCENE)
    path = tmp_path / "case.h5"
    assert run_or_resume(plain, path) == ("new", "")
    first = read_results(path)
    assert first["timeseries"]["time"][-1] == pytest.approx(0.04)
    assert first["verdict"]["attrs"]["verdict"] == "undecided"  # too short to be judged (see above)
    assert case_state(path, plain) == "done"  # as it was asked
    assert case_state(path, deciding) == "resume"
    assert run_or_resume(deciding, path) == ("resume", "")
    t = read_results(path)["timeseries"]["time"]
    assert 0.04 < t[-1] <= 0.08 + 1e-12
    assert case_state(path, deciding) == "done"  # decided, or undecided at max_end_time
