"""The ``ngslce`` command's user errors (one line, exit status 2, no traceback) and ``run --check``."""

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from ngslce.io import ResultsFile
from ngslce.scene import loads_scene

TINY = """
name = "tiny"
[mesh]
beam_elements_along = 4
[heat]
[light]
self_shadowing = false
[analysis]
end_time = 0.002
[solver]
threads = 1
[output]
png = false
"""


def ngslce(*args, cwd):
    """Run the command in a fresh process (its stderr is what a user sees)."""
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "ngslce.cli", "-q", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def assert_user_error(proc, *words):
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for word in words:
        assert word in lines[0], lines[0]


def fake_results(path, scene, **attrs):
    """A results file with a checkpoint of ``scene`` (no run needed: the refusals come first)."""
    results = ResultsFile(path, scene)
    results.attrs.update(attrs)
    for key in ("prev", "prev_rate", "prev_accel", "older_rate"):
        results.set("checkpoint", key, np.zeros(10))
    for key, value in (("time", 1.0), ("dt", 0.1), ("last_dt", 0.1)):
        results.set("checkpoint", key, value)
    results.flush()
    return path


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    return path


def test_missing_unreadable_and_invalid_scenes(tmp_path, scene_file):
    assert_user_error(ngslce("run", "nope.toml", cwd=tmp_path), "nope.toml", "no such file")
    assert_user_error(ngslce("run", tmp_path, cwd=tmp_path), "is a directory")
    (tmp_path / "latin1.toml").write_bytes(b"name = '\xe9'\n")
    assert_user_error(ngslce("run", "latin1.toml", cwd=tmp_path), "latin1.toml", "UTF-8")
    (tmp_path / "broken.toml").write_text("[mesh\n")
    assert_user_error(ngslce("run", "broken.toml", cwd=tmp_path), "not valid TOML")
    (tmp_path / "range.toml").write_text(TINY.replace("beam_elements_along = 4", "beam_elements_along = 0"))
    assert_user_error(ngslce("run", "range.toml", cwd=tmp_path), "mesh.beam_elements_along", ">= 1")
    assert_user_error(ngslce("plot", "none.h5", cwd=tmp_path), "none.h5", "no such file")
    assert not list(tmp_path.glob("*.h5"))


def test_output_folder_missing_or_not_writable(tmp_path, scene_file):
    assert_user_error(ngslce("run", scene_file, "-o", "missing/r.h5", cwd=tmp_path), "missing", "does not exist")
    assert_user_error(ngslce("run", scene_file, "-o", tmp_path, cwd=tmp_path), "is a directory")
    (tmp_path / "file").write_text("")
    assert_user_error(ngslce("run", scene_file, "-o", "file/r.h5", cwd=tmp_path), "is not a folder")
    # Linux's /sys: a folder that even root cannot write into (where os.access would say yes to root)
    if not Path("/sys").is_dir():
        return
    try:
        Path("/sys/.ngslce-probe").touch()
    except OSError:
        assert_user_error(ngslce("run", scene_file, "-o", "/sys/r.h5", cwd=tmp_path), "not writable")
    else:
        Path("/sys/.ngslce-probe").unlink()


def test_restart_file_errors_leave_it_untouched(tmp_path, scene_file):
    scene = loads_scene(TINY)
    assert_user_error(ngslce("run", scene_file, "--restart", "none.h5", cwd=tmp_path), "none.h5", "no such file")
    assert_user_error(ngslce("run", scene_file, "--restart", scene_file, cwd=tmp_path), "not an HDF5 file")
    other = fake_results(tmp_path / "other.h5", loads_scene(TINY.replace("= 4", "= 5")))
    version = fake_results(tmp_path / "version.h5", scene, format_version=99)
    before = {p: p.read_bytes() for p in (other, version)}
    assert_user_error(ngslce("run", scene_file, "--restart", other, cwd=tmp_path), "cannot restart",
                      "different scene")
    assert_user_error(ngslce("run", scene_file, "--restart", version, cwd=tmp_path), "format version 99")
    with h5py.File(tmp_path / "plain.h5", "w") as f:
        f["x"] = 1
    assert_user_error(ngslce("run", scene_file, "--restart", "plain.h5", cwd=tmp_path), "not an ngslce")
    assert {p: p.read_bytes() for p in (other, version)} == before


def test_check_prints_dofs_elements_and_memory_without_running(tmp_path, scene_file):
    proc = ngslce("run", "--check", scene_file, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    # Q3 quads, 3 across x 4 along: 20 vertices, 31 edges, 12 cells; H1 order k has 1, k-1 and (k-1)^2
    # dofs on each. d (vector, k = 3): 2 (20 + 2 * 31 + 4 * 12) = 260, p (k = 2): 63, T (k = 3): 130
    assert "dofs: 453 (d 260, p 63, T 130)" in out, out
    assert "elements: 12 (beam 12)" in out, out
    assert "memory: ~" in out and "kB" in out and "available" in out, out
    assert not list(tmp_path.glob("*.h5")) and not list(tmp_path.glob("*.png"))


def test_a_scene_beyond_the_memory_is_refused_before_anything_is_written(tmp_path, monkeypatch, caplog):
    from ngslce import cli, preflight

    monkeypatch.setattr(preflight, "available_memory", lambda: 10_000_000)
    monkeypatch.setattr(preflight, "_resident_bytes", lambda: 0)
    (tmp_path / "tiny.toml").write_text(TINY)
    status = cli.main(["-q", "run", str(tmp_path / "tiny.toml"), "-o", str(tmp_path / "r.h5")])
    assert status == 2
    errors = [r.getMessage() for r in caplog.records if r.levelname == "ERROR"]
    assert len(errors) == 1 and "estimated" in errors[0] and "available 10 MB" in errors[0], errors
    assert not (tmp_path / "r.h5").exists()
    assert cli.main(["-q", "run", "--check", str(tmp_path / "tiny.toml")]) == 2


def test_available_memory_falls_back_cleanly(monkeypatch):
    from ngslce import preflight

    with open("/proc/meminfo") as fh:  # Linux: the kernel's own estimate, kB
        kb = next(int(line.split()[1]) for line in fh if line.startswith("MemAvailable:"))
    assert abs(preflight.available_memory() - 1024 * kb) < 0.2 * 1024 * kb + 200e6
    real_open = open

    def no_proc(path, *args, **kwargs):
        if str(path).startswith("/proc/"):
            raise FileNotFoundError(path)
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr("builtins.open", no_proc)
    pages = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert preflight.available_memory() == pytest.approx(pages, rel=0.2)

    def no_sysconf(name):
        raise ValueError(name)

    monkeypatch.setattr(os, "sysconf", no_sysconf)
    assert preflight.available_memory() is None
    req = preflight.Requirements({"d": 1}, 1, {"beam": 1}, 1e30, None)
    assert req.fits and "available unknown" in req.memory_line()


def test_a_reader_that_leaves_early_is_no_error():
    """`ngslce info --scene | head -1` when head has gone before the command writes: no traceback."""
    proc = subprocess.Popen([sys.executable, "-m", "ngslce.cli", "info", "--scene"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()  # gone before the command has imported anything, let alone written
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 0 and "Traceback" not in err and "BrokenPipe" not in err


def test_kept_factorisations_count_in_the_estimate_and_the_refusal_names_them():
    from ngslce import preflight

    # the per-dof part (a factorisation and its matrix) once per kept factorisation; base once
    per_dof = preflight.estimate_bytes(1000) - preflight.BASE_BYTES
    assert preflight.estimate_bytes(1000, 12) - preflight.BASE_BYTES == pytest.approx(12 * per_dof)
    req = preflight.Requirements({"d": 1000}, 1000, {"beam": 1}, preflight.estimate_bytes(1000, 12), 1, 12)
    assert "x 12 factorisations kept" in req.memory_line()
    with pytest.raises(preflight.InsufficientMemory, match=r"solver\.factorizations = 12"):
        preflight.refuse_if_too_large(req)
