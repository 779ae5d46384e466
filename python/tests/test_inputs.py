"""What a notebook hands the package: NumPy values, NaN, None, wrong
lengths, pickling for multiprocessing, a sweep folder used twice. Each is
taken as it means or refused naming its key; nothing is silently changed."""

import copy
import math
import pickle

import numpy as np
import pytest

import tsfuzzy


def test_controller_refuses_bad_measurements_and_keeps_its_estimates():
    c = tsfuzzy.Controller(tsfuzzy.Scenario.paper(), dt=0.001)
    fresh = tsfuzzy.Controller(tsfuzzy.Scenario.paper(), dt=0.001)
    before = c.theta.copy()
    for z, words in [
        ([0.1, 0.1, 0.1], r"z: expected 4 values \(one per state\), got 3"),
        ([], "got 0"),
        ([0.1] * 5, "got 5"),
        ([math.nan, 0.0, 0.0, 0.0], r"z\[0\]: must be finite, got NaN"),
        ([0.0, 0.0, math.inf, 0.0], r"z\[2\]: must be finite"),
        # finite, but it makes the estimates (or u) overflow; a finite u is
        # named in the short number form, not in 300 digits
        (
            [1e300, 0.0, 0.0, 0.0],
            r"the step made (an estimate non-finite \(u was -?[0-9.]+e-?[0-9]+\)|u (-?inf|NaN));"
            r" the estimates are kept as before it",
        ),
    ]:
        with pytest.raises(tsfuzzy.TsfuzzyError, match=words):
            c.step(z)
        assert np.array_equal(c.theta, before), z
    # not numbers at all: a TypeError that names z, with nothing changed
    for z, words in [
        ("abcd", r"z: expected a sequence of 4 numbers \(one per state\), got str"),
        (None, "got NoneType"),
        (3.0, "got float"),
        ([0.1, "x", 0.0, 0.0], r"z\[1\]: expected a number, got str"),
        ([0.1, 0.0, 0.0, None], r"z\[3\]: expected a number, got NoneType"),
    ]:
        with pytest.raises(TypeError, match=words):
            c.step(z)
        assert np.array_equal(c.theta, before), z
    # an int too large for a float is Python's own OverflowError
    with pytest.raises(OverflowError):
        c.step([10**400, 0, 0, 0])
    assert np.array_equal(c.theta, before)
    # NumPy arrays and tuples are sequences of numbers
    a = tsfuzzy.Controller(tsfuzzy.Scenario.paper(), dt=0.001)
    b = tsfuzzy.Controller(tsfuzzy.Scenario.paper(), dt=0.001)
    assert a.step(np.array([0.3, -0.1, 0.2, 0.0])) == b.step((0.3, -0.1, 0.2, 0.0))
    # the refused steps left nothing behind: the next step is a fresh one's
    z = [0.3, -0.1, 0.2, 0.0]
    assert c.step(z) == fresh.step(z)
    assert np.array_equal(c.theta, fresh.theta)


def test_errors_and_scenarios_pickle():
    with pytest.raises(tsfuzzy.TsfuzzyError) as info:
        tsfuzzy.run(tsfuzzy.Scenario.paper().replace(**{"controller.poles": [1.0] * 4}))
    err = pickle.loads(pickle.dumps(info.value))
    assert type(err) is tsfuzzy.TsfuzzyError and str(err) == str(info.value)
    assert "controller.poles" in str(err)
    s = tsfuzzy.Scenario.paper().replace(**{"plant.params.k": 45.0, "simulation.duration": 0.5})
    for copied in [pickle.loads(pickle.dumps(s)), copy.deepcopy(s), copy.copy(s)]:
        assert copied == s and copied.name == s.name
    assert np.array_equal(tsfuzzy.run(pickle.loads(pickle.dumps(s))).data, tsfuzzy.run(s).data)


def _same_summary(a, b):
    """Equal summaries, NaN equal to NaN."""
    assert a.keys() == b.keys()
    for k in a:
        x, y = a[k], b[k]
        if k == "wall_time_s":
            continue
        assert np.array_equal(np.asarray(x, dtype=object if isinstance(x, str) else None),
                              np.asarray(y, dtype=object if isinstance(y, str) else None),
                              equal_nan=not isinstance(x, (str, type(None), bool))), k


def test_a_controller_pickles_and_copies_mid_run():
    c = tsfuzzy.Controller(tsfuzzy.Scenario.paper(), dt=0.001)
    z = np.array([0.3, -0.1, 0.2, 0.0])
    for _ in range(50):
        c.step(z)
        z = z * 0.99
    for twin in [pickle.loads(pickle.dumps(c)), copy.deepcopy(c)]:
        assert twin.dt == c.dt and np.array_equal(twin.theta, c.theta)
    twin = pickle.loads(pickle.dumps(c))
    # the copy goes on as the original does, and apart from it
    for _ in range(20):
        assert twin.step(z) == c.step(z)
        z = z * 0.99
    assert np.array_equal(twin.theta, c.theta)
    before = twin.theta.copy()
    c.step(z)
    assert np.array_equal(twin.theta, before)
    with pytest.raises(tsfuzzy.TsfuzzyError, match="a pickled Controller: 3 estimates"):
        tsfuzzy._tsfuzzy._controller_from_state(tsfuzzy.Scenario.paper(), 0.001, [0.0] * 3, [0.0] * 9)


def test_equal_scenarios_hash_alike():
    paper = tsfuzzy.Scenario.paper()
    zero = paper.replace(**{"plant.z0[3]": -0.0})
    assert zero == paper and hash(zero) == hash(paper)
    other = paper.replace(**{"plant.params.k": 45.0})
    assert other != paper and hash(other) != hash(paper)
    cache = {paper: "paper", other: "k = 45"}
    assert cache[pickle.loads(pickle.dumps(paper))] == "paper" and cache[zero] == "paper"
    assert len({paper, zero, other, copy.deepcopy(other)}) == 2


def test_results_pickle_for_process_pools():
    short = tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 0.5})
    # a tracking run that diverges: its metrics are NaN or infinite, not absent
    wild = short.replace(
        **{
            "reference.kind": "sine",
            "reference.amplitude": 0.1,
            "reference.frequency": 1.0,
            "plant.params.k": 1e9,
            "simulation.divergence_limit": 1e300,
        }
    )
    for s in [short, wild]:
        r = tsfuzzy.run(s)
        back = pickle.loads(pickle.dumps(r))
        assert back.columns == r.columns and np.array_equal(back.data, r.data, equal_nan=True)
        assert not back.data.flags.writeable
        _same_summary(back.summary, r.summary)
        assert back.scenario == r.scenario
        # the run underneath as well: its own summary and its report
        assert back._out.summary_json() == r._out.summary_json()
        assert back.report_html() == r.report_html()
        assert back["z1"][-1] == r["z1"][-1] or math.isnan(r["z1"][-1])
    assert wild_diverged(r), r.summary
    # what a user writes: runs on a pool of processes (spawned, so each
    # result comes back through pickle) equal the same runs in-process
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing

    scenarios = [short.replace(**{"plant.params.k": k}) for k in (40.0, 50.0)]
    with ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = list(pool.map(tsfuzzy.run, scenarios))
    for got, s in zip(remote, scenarios):
        assert np.array_equal(got.data, tsfuzzy.run(s).data)


def wild_diverged(r):
    # ise_ey, left out of the metrics list, was None (JSON's null) for inf
    s = r.summary
    return s["diverged"] and s["ise_ey"] == math.inf and s["rms_ey"] == math.inf


def test_numpy_values_are_their_numbers_and_lists():
    paper = tsfuzzy.Scenario.paper()
    plain = paper.replace(**{"controller.poles": [-4.0] * 4, "plant.params.k": 45.0, "simulation.record_every": 5})
    from_numpy = paper.replace(
        **{
            "controller.poles": np.full(4, -4.0),
            "plant.params.k": np.float32(45.0),
            "simulation.record_every": np.int64(5),
        }
    )
    assert from_numpy == plain
    d = paper.to_dict()
    d["plant"]["z0"] = np.array(d["plant"]["z0"])
    d["estimator"]["adapt"] = np.bool_(True)
    assert tsfuzzy.Scenario.from_dict(d) == paper


def test_values_a_key_cannot_hold_are_refused_naming_the_key():
    paper = tsfuzzy.Scenario.paper()
    for changes, words in [
        # NaN reaches the scenario's own check, as from a TOML file
        ({"plant.params.k": math.nan}, "plant.params.k: must be a finite number, got NaN"),
        ({"plant.z0[1]": np.float64("nan")}, r"plant.z0\[1\]: must be a finite number"),
        # an integer key takes whole numbers only (2.5 was rounded to 3)
        ({"simulation.record_every": 2.5}, "simulation.record_every: invalid type: floating point `2.5`"),
        ({"simulation.record_every": 2**70}, "simulation.record_every: the integer 1180591620717411303424 is out of range"),
        ({"plant.params.k": None}, "plant.params.k: None has no TOML value; leave the key out"),
        ({"plant.z0[1]": None}, r"plant.z0\[1\]: None has no TOML value; a list's items must be values"),
        ({"plant.params.k": object()}, "plant.params.k: a object cannot be a scenario value"),
    ]:
        with pytest.raises(tsfuzzy.TsfuzzyError, match=words):
            tsfuzzy.run(paper.replace(**changes))
    assert paper.replace(**{"simulation.record_every": 2.0}).to_dict()["simulation"]["record_every"] == 2
    # a seed the scenario leaves out is an integer key too (its 2.0 was
    # refused), and a float key keeps a whole number's value
    noisy = paper.replace(**{"noise": {"std": 0.001}})
    assert noisy.replace(**{"noise.seed": 7.0}).to_dict()["noise"]["seed"] == 7
    assert paper.replace(**{"plant.params.k": 45}).to_dict()["plant"]["params"]["k"] == 45.0
    d = paper.to_dict()
    d["plant"]["z0"][2] = math.inf
    with pytest.raises(tsfuzzy.TsfuzzyError, match=r"plant.z0\[2\]: must be a finite number"):
        tsfuzzy.run(tsfuzzy.Scenario.from_dict(d))
    with pytest.raises(tsfuzzy.TsfuzzyError, match="missing field"):
        tsfuzzy.Scenario.from_toml("")


def test_a_sweep_folder_is_resumed_or_replaced_only_when_asked(tmp_path, root):
    sweep = {
        "base": str(root / "scenarios" / "chen-yu.toml"),
        "axis": [{"key": "deadzone.br", "values": [0.5, 1.0]}, {"key": "simulation.duration", "values": [0.2]}],
    }
    first = tsfuzzy.sweep(sweep, out=tmp_path / "s")
    with pytest.raises(tsfuzzy.TsfuzzyError) as info:
        tsfuzzy.sweep(sweep, out=tmp_path / "s")
    message = str(info.value)
    assert "resume=True" in message and "force=True" in message and "--" not in message, message
    resumed = tsfuzzy.sweep(sweep, out=tmp_path / "s", resume=True)
    replaced = tsfuzzy.sweep(sweep, out=tmp_path / "s", force=True)
    for t in [resumed, replaced]:
        assert t.rows == first.rows and np.array_equal(t["iae_z1"], first["iae_z1"])
    with pytest.raises(tsfuzzy.TsfuzzyError, match="need out"):
        tsfuzzy.sweep(sweep, resume=True)
    # a NumPy grid in a sweep dict is its list, and a path its text
    sweep["axis"][0]["values"] = np.array([0.5, 1.0])
    sweep["base"] = root / "scenarios" / "chen-yu.toml"
    assert np.array_equal(tsfuzzy.sweep(sweep)["iae_z1"], first["iae_z1"])


def test_arguments_of_the_wrong_kind_are_refused():
    with pytest.raises(TypeError, match="progress"):
        tsfuzzy.run(tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 0.01}), progress=5)
    # truth values of other types are taken as True and False
    short = tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 0.01})
    for flag in [np.bool_(False), 0, np.bool_(True), 1]:
        assert tsfuzzy.run(short, progress=flag).data.shape == tsfuzzy.run(short).data.shape
    with pytest.raises(TypeError, match="a list of shard folders"):
        tsfuzzy.merge("sw/a", "out")


def test_a_run_too_big_for_memory_is_refused_before_it_starts():
    # 5e11 steps, every one recorded: 2e14 bytes, past any address space
    # (the interpreter aborted halfway through a run of 5e9 bytes)
    huge = tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 5e8, "simulation.record_every": 1})
    with pytest.raises(tsfuzzy.TsfuzzyError, match="simulation.record_every: the run records 500000000002 rows"):
        tsfuzzy.run(huge)


def test_the_controller_refuses_what_it_would_step_with_another_law(root):
    paper = tsfuzzy.Scenario.paper()
    for scenario, words in [
        # it stepped regulation for a tracking scenario (u off by up to 35)
        (tsfuzzy.Scenario.from_toml(root / "scenarios" / "inverted-pendulum.toml"), "reference: the Controller steps the regulation law"),
        (paper.replace(**{"controller.kind": "linear-feedback"}), "controller.kind: the Controller is the adaptive-fuzzy controller"),
        (paper.replace(**{"simulation.control": "discrete", "simulation.sample_period": 0.001, "simulation.controller_precision": "f32"}),
         "simulation.controller_precision: the Controller computes in f64"),
    ]:
        with pytest.raises(tsfuzzy.TsfuzzyError, match=words):
            tsfuzzy.Controller(scenario)


def test_a_path_object_is_a_path_whatever_its_name_holds(tmp_path, root):
    folder = tmp_path / "dir=1"
    folder.mkdir()
    path = folder / "s.toml"
    path.write_text((root / "scenarios" / "chen-yu.toml").read_text())
    for given in [path, str(path)]:
        assert tsfuzzy.Scenario.from_toml(given) == tsfuzzy.Scenario.paper()
    assert tsfuzzy.run(path.with_name("s.toml")).summary["steps"] == 10000


def test_sweep_arguments_are_checked_before_anything_runs(tmp_path, root):
    sweep = {"base": str(root / "scenarios" / "chen-yu.toml"), "axis": [{"key": "simulation.duration", "values": [0.01]}]}
    for kwargs, error, words in [
        ({"threads": 0}, ValueError, "threads: must be at least 1"),
        ({"threads": -1}, ValueError, "threads: must be at least 1"),
        ({"threads": True}, TypeError, "threads: expected None"),
        ({"threads": 2.0}, TypeError, "threads: expected None"),
        ({"threads": 10**6}, tsfuzzy.TsfuzzyError, "threads: must be between 1 and 1024"),
        ({"shard": 5}, TypeError, r"shard: expected a tuple \(k, n\)"),
        ({"shard": {0: 1, 1: 2}}, TypeError, "shard: expected a tuple"),
        ({"shard": (-1, 2)}, ValueError, "shard:"),
        ({"shard": (2, 2)}, ValueError, "shard:"),
        ({"out": tmp_path / "s", "resume": True, "force": True}, tsfuzzy.TsfuzzyError, "resume and force: give one"),
        ({"out": ""}, tsfuzzy.TsfuzzyError, "out: an empty path"),
    ]:
        with pytest.raises(error, match=words):
            tsfuzzy.sweep(sweep, **kwargs)
    assert not (tmp_path / "s").exists()
    # lists, arrays and NumPy integers are taken as the numbers they are
    assert tsfuzzy.sweep(sweep, shard=[0, 1], threads=np.int64(1)).rows == 1
    assert tsfuzzy.sweep(sweep, shard=np.array([0, 1]), threads=np.array(1)).rows == 1
    with pytest.raises(tsfuzzy.TsfuzzyError, match="no such file"):
        tsfuzzy.sweep(tmp_path / "dir=1" / "missing.toml")


def test_the_controllers_config_holds_the_robust_laws_and_affine_consequents():
    paper = tsfuzzy.Scenario.paper()
    plain = tsfuzzy.Controller(paper).config()
    assert (plain["modification"], plain["leakage"], plain["a_hat_max"]) == (0, 0.0, 0.0)
    assert plain["gamma_c"] is None and plain["c_hat0"] is None and plain["b_hat_max"] is None
    assert plain["shapes"] == ["triangle", "triangle"]
    robust = tsfuzzy.Controller(paper.replace(**{
        "estimator.modification": "sigma", "estimator.sigma": 0.1, "estimator.adapt_deadzone": 0.01,
        "estimator.consequents": "affine", "estimator.gamma_c": 2.0,
    })).config()
    assert (robust["modification"], robust["leakage"], robust["adapt_deadzone"]) == (1, 0.1, 0.01)
    assert robust["gamma_c"] == [2.0] * 9 and len(robust["c_hat0"]) == 9


def test_bad_plot_columns_and_table_keys_are_named_and_leave_no_figure():
    plt = pytest.importorskip("matplotlib.pyplot")
    r = tsfuzzy.run(tsfuzzy.Scenario.paper().replace(**{"simulation.duration": 0.05}))
    before = len(plt.get_fignums())
    for columns, error, words in [
        (["nope"], KeyError, "columns: 'nope' is not a column of the run"),
        (["z1", "x", "y"], KeyError, "columns: 'x', 'y' are not a column"),
        ([], ValueError, "columns: an empty list"),
    ]:
        with pytest.raises(error, match=words):
            r.plot(columns=columns)
    assert len(plt.get_fignums()) == before
    # a single name is one panel (it was split into letters: 'z' is not a column)
    fig = r.plot(columns="z1")
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 1
    plt.close(fig)
    t = tsfuzzy.sweep({"axis": [{"key": "deadzone.br", "values": [0.5]}, {"key": "simulation.duration", "values": [0.01]}]})
    with pytest.raises(KeyError, match="'nope' is not a column of the table; its columns: run, deadzone.br"):
        t["nope"]


def test_a_diverged_runs_numbers_that_are_not_finite_are_floats_not_none():
    # they were None (JSON's null), so `final_z_norm < 1e-3` raised
    blown = tsfuzzy.Scenario.paper().replace(**{
        "plant.z0[3]": 1e300, "simulation.divergence_limit": 1e308, "simulation.duration": 0.1,
    })
    r = tsfuzzy.run(blown)
    assert r.diverged
    assert isinstance(r.final_z_norm, float) and not math.isfinite(r.final_z_norm)
    assert not r.final_z_norm < 1e-3
    z = np.array(r.final_z)
    assert z.dtype == np.float64 and not np.isfinite(z).all()
    assert not math.isfinite(r.summary["final_z_norm"])
