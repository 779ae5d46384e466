"""The Python package against the CLI and the C API: the same numbers bit
for bit, the same error messages, the GIL released, Ctrl-C honoured."""

import ctypes
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import tsfuzzy


def test_run_equals_the_clis_trajectory_bit_for_bit(cli, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([str(cli), "run", "--out", str(out), "--quiet"], check=True)
    with open(out / "trajectory.csv") as f:
        header = f.readline().strip().split(",")
    csv = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    r = tsfuzzy.run(tsfuzzy.Scenario.paper())
    assert r.columns == header
    assert r.data.shape == csv.shape
    # shortest round-trip numbers read back to the same doubles
    assert np.array_equal(r.data, csv)
    assert r["z1"][0] == csv[0, 1]
    import json

    summary = json.loads((out / "summary.json").read_text())
    for key in ("iae_z1", "final_z_norm", "max_abs_u", "steps", "diverged"):
        assert getattr(r, key) == summary[key]
        assert r.summary[key] == summary[key]


def test_errors_name_the_key_exactly_as_the_cli(cli, tmp_path):
    bad = tsfuzzy.Scenario.paper().to_dict()
    bad["controller"]["poles"] = [1.0, -5.0, -5.0, -5.0]
    with pytest.raises(tsfuzzy.TsfuzzyError) as e:
        tsfuzzy.run(bad)
    assert isinstance(e.value, ValueError)
    path = tmp_path / "bad.toml"
    path.write_text(tsfuzzy.Scenario.from_dict(bad).to_toml())
    p = subprocess.run([str(cli), "run", str(path), "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip() == f"error: {e.value}"
    assert "controller.poles" in str(e.value)
    # unknown keys, with the suggestion
    with pytest.raises(tsfuzzy.TsfuzzyError, match="did you mean `record_every`"):
        tsfuzzy.Scenario.from_dict({**bad, "simulation": {**bad["simulation"], "recordevery": 3}})
    with pytest.raises(tsfuzzy.TsfuzzyError, match="estimator.gamma_a"):
        tsfuzzy.run(tsfuzzy.Scenario.paper().replace(**{"estimator.gamma_a": -1.0}))
    with pytest.raises(tsfuzzy.TsfuzzyError, match=r"plant.z0\[7\]|out of range"):
        tsfuzzy.Scenario.paper().replace(**{"plant.z0[7]": 1.0})


def test_scenarios_round_trip_and_replace_dotted_keys(tmp_path):
    s = tsfuzzy.Scenario.paper()
    assert tsfuzzy.Scenario.from_dict(s.to_dict()) == s
    assert tsfuzzy.Scenario.from_toml(s.to_toml()) == s
    f = tmp_path / "s.toml"
    f.write_text(s.to_toml())
    assert tsfuzzy.Scenario.from_toml(f) == s
    t = s.replace(**{"controller.poles": [-4.0] * 4, "plant.z0[0]": 0.5, "plant.params.k": 45.0})
    d = t.to_dict()
    assert d["plant"]["z0"][0] == 0.5 and d["plant"]["params"]["k"] == 45.0
    assert s.to_dict()["plant"]["z0"][0] != 0.5  # a copy
    r = tsfuzzy.run(t)
    assert r["z1"][0] == 0.5


def test_check_reports_the_design():
    c = tsfuzzy.check(tsfuzzy.Scenario.paper())
    assert c.valid and not c.errors
    assert np.all(c.eigenvalues.real < 0)
    assert c.P.shape == (4, 4) and np.allclose(c.P, c.P.T)
    assert np.allclose(c.p1, [8.0e-6, 1.6404e-3, 1.3024e-3, 3.1512e-4], atol=1e-8)
    assert len(c.rules) == 9
    assert "A_s eigenvalues" in repr(c)
    bad = tsfuzzy.check(tsfuzzy.Scenario.paper().replace(**{"estimator.b_min": 0.0}))
    assert not bad.valid and any("estimator.b_min" in e["key"] for e in bad.errors)


def test_two_runs_in_two_threads_overlap():
    long = tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 400.0, "simulation.record_every": 100000})
    calls = {0: [], 1: []}

    def go(k):
        tsfuzzy.run(long, progress=lambda done, total: calls[k].append(time.perf_counter()))

    threads = [threading.Thread(target=go, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    a, b = calls[0], calls[1]
    assert len(a) > 10 and len(b) > 10
    # with the GIL held, one run would end before the other began
    assert min(a) < max(b) and min(b) < max(a), "the runs did not overlap"


def test_ctrl_c_stops_a_long_run_within_a_second():
    long = tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 1e5, "simulation.record_every": 1000000})
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        tsfuzzy.run(long)
    # the run alone takes about a minute
    assert time.perf_counter() - start < 1.3 + 0.3


def test_progress_is_called_and_results_are_objects():
    seen = []
    r = tsfuzzy.run(tsfuzzy.Scenario.paper(), progress=lambda d, n: seen.append((d, n)))
    assert seen[-1] == (10000, 10000)
    assert len(r) == 1001 and r["t"][-1] == 10.0
    with pytest.raises(KeyError, match="not a column"):
        r["nope"]
    html = r._repr_html_()
    assert "<svg" in html and "iae" in html.lower()


def test_to_pandas_and_plot():
    pd = pytest.importorskip("pandas")
    r = tsfuzzy.run(tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 1.0}))
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "t"
    assert np.array_equal(df["z1"].to_numpy(), r["z1"])
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    fig = r.plot()
    # the paper's Figs. 4-14: a_hat by component (4), b_hat, e, u, z1..z4
    assert sum(ax.get_visible() for ax in fig.axes) == 11
    assert len(r.plot(["z1", "u"]).axes) == 2


def test_compare_and_sweep_tables(tmp_path, root):
    short = tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 1.0})
    t = tsfuzzy.compare(short)
    assert t["variant"][0] == "adaptive" and len(t["variant"]) >= 8
    assert t["iae_z1"].dtype == np.float64
    # compare.csv's columns, in its order, then the summary's other numbers
    cols = list(t.columns)
    assert cols[:3] == ["variant", "diverged", "diverged_at"]
    assert cols[3:11] == [f"final_z{j}" for j in range(1, 5)] + [f"final_e{j}" for j in range(1, 5)]
    assert cols.index("laws") < cols.index("wall_time_s")
    alone = tsfuzzy.run(short).summary
    assert t["final_z3"][0] == alone["final_z"][2] and t["final_e1"][0] == alone["final_e"][0]
    # a variant left out is named, with why
    mixed = short.replace(**{"estimator.b_hat0[0]": -1.9})
    with pytest.warns(UserWarning, match="certainty-equivalence is left out: .*mixed signs"):
        m = tsfuzzy.compare(mixed)
    assert "certainty-equivalence" not in list(m["variant"]) and len(m["variant"]) == len(t["variant"]) - 1
    sweep = {
        "base": str(root / "scenarios" / "chen-yu.toml"),
        "axis": [{"key": "deadzone.br", "values": [0.5, 1.0]}, {"key": "simulation.duration", "values": [0.5]}],
    }
    whole = tsfuzzy.sweep(sweep)
    assert whole.rows == 2 and list(whole["deadzone.br"]) == [0.5, 1.0]
    assert whole["diverged"].dtype == bool
    a = tsfuzzy.sweep(sweep, shard=(0, 2), out=tmp_path / "a")
    b = tsfuzzy.sweep(sweep, shard=(1, 2), out=tmp_path / "b")
    assert a.rows == 1 and b.rows == 1
    merged = tsfuzzy.merge([tmp_path / "a", tmp_path / "b"], tmp_path / "m")
    assert np.array_equal(merged["iae_z1"], whole["iae_z1"])
    with pytest.raises(tsfuzzy.TsfuzzyError, match="missing"):
        tsfuzzy.merge([tmp_path / "a"], tmp_path / "m2")


class Config(ctypes.Structure):
    _fields_ = [
        ("n", ctypes.c_size_t),
        ("premise_count", ctypes.c_size_t),
        ("premises", ctypes.POINTER(ctypes.c_uint32)),
        ("counts", ctypes.POINTER(ctypes.c_uint32)),
        ("peaks", ctypes.POINTER(ctypes.c_double)),
        ("a_d", ctypes.POINTER(ctypes.c_double)),
        ("p1", ctypes.POINTER(ctypes.c_double)),
        ("deadzone_m", ctypes.c_double),
        ("deadzone_br", ctypes.c_double),
        ("deadzone_bl", ctypes.c_double),
        ("law", ctypes.c_uint32),
        ("smooth_width", ctypes.c_double),
        ("gamma_a", ctypes.POINTER(ctypes.c_double)),
        ("gamma_b", ctypes.POINTER(ctypes.c_double)),
        ("b_min", ctypes.POINTER(ctypes.c_double)),
        ("adapt", ctypes.c_uint32),
        ("zhat0", ctypes.POINTER(ctypes.c_double)),
        ("a_hat0", ctypes.POINTER(ctypes.c_double)),
        ("b_hat0", ctypes.POINTER(ctypes.c_double)),
        ("integrator", ctypes.c_uint32),
        ("modification", ctypes.c_uint32),
        ("leakage", ctypes.c_double),
        ("adapt_deadzone", ctypes.c_double),
        ("a_hat_max", ctypes.c_double),
        ("b_hat_max", ctypes.POINTER(ctypes.c_double)),
        ("gamma_c", ctypes.POINTER(ctypes.c_double)),
        ("c_hat0", ctypes.POINTER(ctypes.c_double)),
    ]


class Output(ctypes.Structure):
    _fields_ = [("u", ctypes.c_double), ("v", ctypes.c_double), ("s", ctypes.c_double), ("projected", ctypes.c_uint32)]


def test_controller_step_equals_the_c_apis(ffi_library):
    lib = ctypes.CDLL(str(ffi_library))
    ctl = tsfuzzy.Controller(tsfuzzy.Scenario.paper(), dt=0.001)
    c = ctl.config()
    keep = []

    def arr(values, ty=ctypes.c_double):
        a = (ty * len(values))(*values)
        keep.append(a)
        return ctypes.cast(a, ctypes.POINTER(ty))

    m, br, bl = c["deadzone"]
    cfg = Config(
        n=c["n"], premise_count=len(c["premises"]),
        premises=arr(c["premises"], ctypes.c_uint32), counts=arr(c["counts"], ctypes.c_uint32),
        peaks=arr(c["peaks"]), a_d=arr(c["a_d"]), p1=arr(c["p1"]),
        deadzone_m=m, deadzone_br=br, deadzone_bl=bl, law=c["law"], smooth_width=c["smooth_width"],
        gamma_a=arr(c["gamma_a"]), gamma_b=arr(c["gamma_b"]), b_min=arr(c["b_min"]), adapt=int(c["adapt"]),
        zhat0=arr(c["zhat0"]), a_hat0=arr(c["a_hat0"]), b_hat0=arr(c["b_hat0"]), integrator=c["integrator"],
    )
    need = ctypes.c_size_t()
    assert lib.tsfuzzy_storage_len(ctypes.byref(cfg), ctypes.byref(need)) == 0
    storage = (ctypes.c_double * need.value)()
    handle = (ctypes.c_uint64 * 64)()
    assert lib.tsfuzzy_init(handle, ctypes.byref(cfg), storage, need) == 0
    lib.tsfuzzy_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_double, ctypes.POINTER(Output)]
    rng = np.random.default_rng(3)
    for k in range(200):
        z = (0.6 * np.cos(0.01 * k) + 0.05 * rng.standard_normal(4)).tolist()
        out = Output()
        zc = (ctypes.c_double * 4)(*z)
        assert lib.tsfuzzy_step(handle, zc, 0.001, ctypes.byref(out)) == 0
        assert ctl.step(z) == out.u, f"step {k}"
    assert len(ctl.theta) == 4 + 9 * 4 + 9
