"""Tests of the Python module gvbox (common/python/gvbox) against the programs haff and md.

Run by ctest (tests/CMakeLists.txt) as
    GVBOX_BIN=BUILD/bin GVBOX_SRC=SOURCE PYTHONPATH=BUILD/python python3 -m pytest tests/python
The module must give what the command line gives for the same scene: the same numbers to
the last digit printed (both call the same library), numpy arrays of the right length, and the
library's messages as exceptions.
"""

import json
import math
import os
import subprocess

import numpy as np
import pytest

import gvbox

BIN = os.environ.get("GVBOX_BIN", "build/bin")
SRC = os.environ.get("GVBOX_SRC", ".")
RUN = os.path.join(SRC, "data", "md", "runs", "default", "md_default")
# a short md scene (seconds): 2 runs of 40 grains, short relaxation and windows
SHORT = {"N": 40, "runs": 2, "relax_steps": 4000, "relax_tol": 0, "transient_cycles": 2,
         "measure_cycles": 4, "seed": 7}


def cli(*args, check=True):
    r = subprocess.run(list(args), capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError("%s: exit %d: %s" % (" ".join(args), r.returncode, r.stderr))
    return r


def haff_json(*args):
    return json.loads(cli(os.path.join(BIN, "haff"), *args, "--json").stdout)


def close(a, b, rel=1e-12):
    return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.mark.parametrize("closure,keys", [("kinetic", {}), ("kinetic", {"x": 6.0}),
                                          ("qi", {"N": 80}), ("haff", {"f": 20})])
def test_solve_is_haff_solve(closure, keys):
    p = gvbox.solve(closure=closure, **keys)
    sets = [a for k, v in keys.items() for a in ("--set", "%s=%r" % (k, v))]
    j = haff_json("solve", "--closure", closure, *sets)
    assert p.closure == j["closure"] and p.method == j["method"]
    assert p.constants == j["constants"] and p.wall_plane == j["wall_plane"]
    for k in ("T_wall", "phi_wall", "s_wall", "rho_wall", "y_exp", "B2", "error_estimate", "x"):
        assert close(p.scalars[k], j[k] if j[k] is not None else math.nan), k
    assert bool(p.converged) == j["converged"] and bool(p.valid) == j["valid"]
    for k in ("y", "T", "lnT", "s", "rho", "phi", "p", "q"):
        a = p.columns[k]
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == (len(p),)
        b = np.array([math.nan if v is None else v for v in j["profile"][k]])
        assert np.allclose(a, b, rtol=1e-12, atol=0, equal_nan=True), k
    assert p.T_wall == p.T[0] and np.all(p.T > 0)
    assert p.warnings == j["warnings"]


def test_solve_uncertainty_band():
    p = gvbox.solve(closure="kinetic", uncertainty=True)
    j = haff_json("solve", "--closure", "kinetic", "--uncertainty")
    u = j["uncertainty"]
    for q in ("T_wall", "phi_wall", "y_exp"):
        assert close(p.scalars[q + "_var_lo"], u["spread"][q]["rel_lo"])
        assert close(p.scalars[q + "_var_hi"], u["spread"][q]["rel_hi"])
        assert p.scalars[q + "_var_lo"] <= 0 <= p.scalars[q + "_var_hi"]
    assert close(p.md_err_T_cell0, u["md_error"]["T_cell0"])


def test_scene_sources_in_order(tmp_path):
    f = tmp_path / "bed.scene"
    f.write_text("N = 80\nf = 30\n")
    p = gvbox.solve(scene=f, scene_text="f = 40\n", closure="kinetic", A=0.1)
    j = haff_json("solve", "--scene", str(f), "--set", "f=40", "--set", "A=0.1",
                  "--closure", "kinetic")
    assert close(p.x, 4.0) and close(p.x, j["x"]) and close(p.y_exp, j["y_exp"])
    q = gvbox.solve(scene={"N": 80, "f": 40, "A": 0.1}, closure="kinetic")
    assert q.y_exp == p.y_exp
    d = gvbox.scene_defaults()
    assert d["N"] == "50" and d["f"] == "50" and "closure" in d


def test_sweep_is_haff_sweep():
    t = gvbox.sweep(np.geomspace(1, 10, 5), closure="kinetic")
    j = haff_json("sweep", "--closure", "kinetic", "--x-from", "1", "--x-to", "10", "--n", "5")
    pts = j["points"]
    assert len(t) == 5 and len(pts) == 5
    for i, pt in enumerate(pts):
        assert close(t["x"][i], pt["x"], 1e-12)
        assert close(t["T_wall"][i], pt["T_wall"], 1e-9) and close(t["y_exp"][i], pt["y_exp"], 1e-9)
    assert np.all(np.diff(t["y_exp"]) > 0)  # the bed expands with the drive


def test_compare_is_haff_compare(tmp_path):
    t = gvbox.compare(RUN, closures=("kinetic", "qi"))
    out = tmp_path / "c.csv"
    cli(os.path.join(BIN, "haff"), "compare", "--md", RUN, "--closure", "kinetic,qi", "-o", str(out))
    lines = [l for l in out.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    rows = [dict(zip(head, l.split(","))) for l in lines[1:]]
    assert len(t) == len(rows) == 2
    for i, r in enumerate(rows):
        assert t["closure"][i] == r["closure"] and t["constants"][i] == r["constants"]
        for k in ("x", "md_phi_cell0", "md_phi_cell0_sem", "phi_cell0", "md_T_cell0",
                  "md_T_cell0_sem", "T_cell0", "md_y_exp", "md_y_exp_sem", "y_exp"):
            assert close(t[k][i], float(r[k]), 1e-9), k
    m = gvbox.read_md(RUN)
    assert t["md_T_cell0"][0] == m.T_cell0 and t["md_y_exp_sem"][0] == m.y_exp_sem


def test_read_md_is_summary_json():
    m = gvbox.read_md(RUN)
    s = json.load(open(os.path.join(RUN, "summary.json")))
    assert close(m.y_exp, s["y_exp"]["mean"]) and close(m.y_exp_sem, s["y_exp"]["sem"])
    assert close(m.plate_power, s["plate_power"]["mean"]) and m.plate_power > 0
    assert m.frame == "lab" and m.temperature == "pooled" and m.runs == s["runs"]
    assert m.identity.startswith("fnv1a64:")
    assert len(m) == len(m.y) == len(m.phi) and np.all(np.diff(m.y) > 0)
    pl = gvbox.read_md(RUN, frame="plate", temperature="internal")
    assert pl.frame == "plate" and pl.temperature == "internal" and pl.T_cell0 != m.T_cell0


def test_md_run_is_md_run(tmp_path):
    a = tmp_path / "api"
    r = gvbox.md_run(outdir=a, jobs=2, **SHORT)
    b = tmp_path / "cli"
    sets = [x for k, v in SHORT.items() for x in ("--set", "%s=%s" % (k, v))]
    cli(os.path.join(BIN, "md"), "run", *sets, "-o", str(b), "--quiet")
    for name in ("fields.csv", "fields_plate.csv", "phase.csv"):
        da = [l for l in (a / name).read_text().splitlines() if not l.startswith("#")]
        db = [l for l in (b / name).read_text().splitlines() if not l.startswith("#")]
        assert da == db and len(da) > 2, name
    assert r.dir == str(a) and r.runs == 2 and r.scalars["y_exp"] == gvbox.read_md(b).y_exp


def test_errors_raise_with_the_library_message(tmp_path):
    with pytest.raises(gvbox.InputError, match="N = -3 is out of range"):
        gvbox.solve(N=-3)
    with pytest.raises(gvbox.InputError, match="nonsense"):
        gvbox.solve(nonsense=1)
    with pytest.raises(gvbox.InputError, match="closure"):
        gvbox.solve(closure="magic")
    with pytest.raises(gvbox.InputError, match="closure 'magic'"):
        gvbox.compare(RUN, closures="kinetic,magic")
    with pytest.raises(gvbox.InputError):
        gvbox.solve(scene=tmp_path / "missing.scene")
    with pytest.raises(gvbox.InputError, match="fields.csv"):
        gvbox.read_md(tmp_path)
    with pytest.raises(gvbox.InputError):
        gvbox.sweep([1.0, -2.0])
    bad = tmp_path / "truncated"
    bad.mkdir()
    for name in os.listdir(RUN):
        text = open(os.path.join(RUN, name)).read()
        (bad / name).write_text(text[: len(text) // 2] if name == "fields.csv" else text)
    with pytest.raises(gvbox.InputError, match="fields.csv"):
        gvbox.read_md(bad)
    # an md run refused before any work leaves nothing behind
    f = tmp_path / "a_file"
    f.write_text("x")
    with pytest.raises(gvbox.InputError, match="not a directory"):
        gvbox.md_run(outdir=f, **SHORT)
    with pytest.raises(gvbox.InputError, match="dt"):
        gvbox.md_run(outdir=tmp_path / "never", dt=1e-3, **SHORT)
    assert not (tmp_path / "never").exists()
    e = None
    try:
        gvbox.solve(N=0)
    except gvbox.Error as err:
        e = err
    assert e is not None and e.code == -1 and e.status == "invalid input"
    assert isinstance(e, ValueError)


def test_version():
    v = gvbox.version()
    h = open(os.path.join(SRC, "common", "gvbox.h")).read()
    assert v.split()[0] in h and "GVBOX_VERSION_STRING \"%s\"" % v.split()[0] in h
