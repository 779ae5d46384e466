"""tsfuzzy: T-S fuzzy indirect adaptive control with actuator dead-zone.

The CLI's work from Python, as fast (the loop is the same Rust code): read
and change scenarios, check a design, run it into NumPy arrays, compare the
scheme with its ablations, sweep parameters (also as Dask tasks), and step
the shipped discrete controller for hardware-in-the-loop.

    >>> import tsfuzzy
    >>> result = tsfuzzy.run(tsfuzzy.Scenario.paper())
    >>> result.final_z_norm < 1e-3
    True
    >>> result["z1"][:3]
    array([0.62831853, ...])

Errors are :class:`TsfuzzyError` (a ``ValueError``) with the CLI's message,
which names the key: ``estimator.gamma_a[2]: must be >= 0, got -1``.
"""

from __future__ import annotations

import json
import numbers
import operator
import os
import shutil
import tempfile
import warnings
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _tsfuzzy
from ._tsfuzzy import Controller, Scenario, TsfuzzyError, __version__

__all__ = [
    "Scenario",
    "Controller",
    "TsfuzzyError",
    "CheckReport",
    "Result",
    "Table",
    "check",
    "run",
    "compare",
    "sweep",
    "merge",
    "__version__",
]

ScenarioLike = Union[Scenario, Mapping[str, Any], str, "os.PathLike[str]"]


def _scenario(s: ScenarioLike) -> Scenario:
    """A Scenario from a Scenario, a dict, a path or TOML text."""
    if isinstance(s, Scenario):
        return s
    if isinstance(s, Mapping):
        return Scenario.from_dict(dict(s))
    # a path object stays one: its name may hold `=` (`dir=1/s.toml`)
    return Scenario.from_toml(s if isinstance(s, os.PathLike) else os.fspath(s))


# ---------------------------------------------------------------- tables


def _column(cells: Sequence[str]) -> np.ndarray:
    """Numbers as float64 (empty cells as NaN), true/false as bool, else
    text."""
    if all(c in ("true", "false") for c in cells) and cells:
        return np.array([c == "true" for c in cells])
    try:
        return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
    except ValueError:
        return np.array(list(cells), dtype=object)


class Table(Mapping[str, np.ndarray]):
    """A table by column name (``table["iae_z1"]`` is a NumPy array): a
    sweep's in the column order of the ``sweep.csv`` the CLI writes, a
    comparison's as ``compare`` says; ``to_pandas()`` gives a DataFrame. A
    column of numbers with empty cells (an invalid run's row) holds NaN
    there, and a true/false column with empty cells is text."""

    def __init__(self, header: Sequence[str], columns: Sequence[np.ndarray]):
        self.columns: List[str] = list(header)
        self._data: Dict[str, np.ndarray] = dict(zip(self.columns, columns))

    @classmethod
    def _from_cells(cls, header: Sequence[str], rows: Sequence[Sequence[str]]) -> "Table":
        cols = [_column([r[j] if j < len(r) else "" for r in rows]) for j in range(len(header))]
        return cls(header, cols)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._data[name]
        except KeyError:
            raise KeyError(f"{name!r} is not a column of the table; its columns: {', '.join(self.columns)}") from None

    def __iter__(self):
        return iter(self.columns)

    def __len__(self) -> int:
        return len(self.columns)

    @property
    def rows(self) -> int:
        """The number of rows."""
        return len(next(iter(self._data.values()))) if self._data else 0

    def to_pandas(self):
        """The table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame({c: self._data[c] for c in self.columns})

    def __repr__(self) -> str:
        return f"Table({self.rows} rows: {', '.join(self.columns[:8])}{', ...' if len(self.columns) > 8 else ''})"


# ---------------------------------------------------------------- check


class CheckReport:
    """The design check (``tsfuzzy check``): ``valid``, ``errors`` and
    ``warnings`` (each ``{"key", "message"}``), ``eigenvalues`` of A_s
    (complex), ``P``, ``p1``, ``rules`` (each rule's centre and local
    model), and everything else of the JSON report in ``data``. Its repr is
    the CLI's text report."""

    def __init__(self, data: Dict[str, Any], text: str):
        self.data = data
        self.text = text
        self.valid: bool = data["valid"]
        self.name: Optional[str] = data.get("name")
        self.errors: List[Dict[str, str]] = data.get("errors", [])
        self.warnings: List[Dict[str, str]] = data.get("warnings", [])
        eig = data.get("a_s_eigenvalues") or []
        self.eigenvalues = np.array([complex(re, im) for re, im in eig])
        self.P = np.array(data["p"]) if data.get("p") is not None else None
        self.p1 = np.array(data["p1"]) if data.get("p1") is not None else None
        self.a_d = np.array(data["a_d"]) if data.get("a_d") is not None else None
        self.rules: List[Dict[str, Any]] = data.get("rules", [])

    def __repr__(self) -> str:
        return self.text

    def _repr_html_(self) -> str:
        import html

        return f"<pre>{html.escape(self.text)}</pre>"


def check(scenario: ScenarioLike) -> CheckReport:
    """Validates ``scenario`` and reports its design without running it.
    A scenario that parses but is invalid gives a report with ``valid =
    False`` and its ``errors``; one that does not parse raises
    ``TsfuzzyError``, a file that cannot be read ``OSError``."""
    sc = _scenario(scenario)
    js, text, _valid = _tsfuzzy.check(sc)
    return CheckReport(json.loads(js), text)


# ---------------------------------------------------------------- run


class Result:
    """One run: the trajectory by column name (``result["z1"]``,
    ``result.columns``, ``result.data`` rows x columns), the summary as
    attributes (``result.iae_z1``) and as a dict (``result.summary``),
    ``to_pandas()``, ``plot()``, and in Jupyter the report inline."""

    def __init__(self, out: "_tsfuzzy.RunOutput"):
        self._out = out
        self.columns: List[str] = list(out.columns)
        flat = out.values()
        self.data: np.ndarray = flat.reshape(-1, len(self.columns)) if self.columns else flat
        self.data.flags.writeable = False
        self.summary: Dict[str, Any] = json.loads(out.summary_json())
        self.scenario: Scenario = out.scenario
        self._index = {c: j for j, c in enumerate(self.columns)}
        self._html: Optional[str] = None

    def __reduce__(self):
        # pickled as the run underneath (columns, rows as bytes, summary
        # exactly, scenario), from which a process pool's or Dask's copy is
        # made as this one was: the same numbers, read-only data
        return (Result, (self._out,))

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(f"{name!r} is not a column (columns: {', '.join(self.columns)})") from None

    def __getattr__(self, name: str) -> Any:
        summary = self.__dict__.get("summary", {})
        if name in summary:
            return summary[name]
        raise AttributeError(f"Result has no attribute {name!r} (summary keys: {', '.join(summary)})")

    def __len__(self) -> int:
        return self.data.shape[0]

    def __repr__(self) -> str:
        s = self.summary
        status = f"diverged at t = {s.get('diverged_at')}" if s.get("diverged") else "completed"
        norm = s.get("final_z_norm")
        norm = "nan" if norm is None else f"{norm:.4g}"
        return f"Result({s.get('name')!r}: {status}, {len(self)} rows, final |z| = {norm})"

    def to_pandas(self):
        """The trajectory as a pandas DataFrame indexed by ``t``."""
        import pandas as pd

        return pd.DataFrame(self.data, columns=self.columns).set_index("t")

    def report_html(self) -> str:
        """The HTML report (``tsfuzzy report``'s): scenario, design check,
        metrics and every figure inline."""
        if self._html is None:
            self._html = self._out.report_html()
        return self._html

    def _repr_html_(self) -> str:
        return self.report_html()

    def plot(self, columns: Optional[Sequence[str]] = None):
        """Draws the paper's figures with matplotlib (Figs. 4 to 14: each
        component of a_hat over the rules, b_hat, the estimation error,
        the control input and z1..zn), or one panel per name in
        ``columns``. Returns the figure."""
        import matplotlib.pyplot as plt

        if isinstance(columns, str):
            columns = [columns]
        if columns is not None:
            columns = list(columns)
            # checked before a figure is made: a failed call leaves none
            if not columns:
                raise ValueError("columns: an empty list; give at least one column name (or None for the paper's figures)")
            unknown = [c for c in columns if c not in self.columns]
            if unknown:
                raise KeyError(f"columns: {', '.join(map(repr, unknown))} {'is' if len(unknown) == 1 else 'are'} "
                               f"not a column of the run (its columns: {', '.join(self.columns)})")
        t = self["t"]
        n = sum(1 for c in self.columns if c.startswith("z") and c[1:].isdigit())
        if columns is not None:
            panels = [(c, [c]) for c in columns]
        else:
            panels = []
            for j in range(1, n + 1):
                cols = [c for c in self.columns if c.startswith("a_hat_") and c.endswith(f"_{j}")]
                panels.append((f"a_hat (component {j})", cols))
            panels.append(("b_hat", [c for c in self.columns if c.startswith("b_hat_")]))
            panels.append(("estimation error e", [f"e{j}" for j in range(1, n + 1)]))
            panels.append(("control input u", ["u"]))
            panels += [(f"z{j}", [f"z{j}"]) for j in range(1, n + 1)]
        cols = 2 if len(panels) > 4 else 1
        rows = (len(panels) + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, sharex=True, figsize=(6 * cols, 1.9 * rows), squeeze=False)
        flat = axes.ravel()
        for ax, (title, names) in zip(flat, panels):
            for c in names:
                ax.plot(t, self[c], lw=0.9, label=c)
            ax.set_title(title, fontsize=9)
            ax.grid(alpha=0.3)
        for ax in flat[len(panels):]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("t [s]")
        fig.suptitle(self.summary.get("name", ""))
        fig.tight_layout()
        return fig


def _flag(x) -> Optional[bool]:
    """`x` as True/False when it is a truth value (a bool, a NumPy bool,
    the integers 0 and 1), else None."""
    if isinstance(x, bool):
        return x
    dtype = getattr(x, "dtype", None)
    if getattr(dtype, "kind", None) == "b" and getattr(x, "ndim", None) == 0:
        return bool(x)
    if isinstance(x, int) and x in (0, 1):
        return bool(x)
    return None


def _progress_callback(progress) -> Optional[Callable[[int, int], None]]:
    if progress is None:
        return None
    if callable(progress):
        return progress
    flag = _flag(progress)
    if flag is None:
        raise TypeError(f"progress: expected None, True, False or a callable progress(done, total), got {progress!r}")
    if not flag:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    bar = {}

    def update(done: int, total: int) -> None:
        if "bar" not in bar:
            bar["bar"] = tqdm(total=total, unit="step", unit_scale=True)
        b = bar["bar"]
        b.update(done - b.n)
        if done >= total:
            b.close()

    return update


def run(scenario: ScenarioLike, progress: Union[None, bool, Callable[[int, int], None]] = None) -> Result:
    """Runs ``scenario`` (a Scenario, dict, path or TOML text) with the GIL
    released. ``progress`` is a callback ``progress(done, total)`` called
    every 4,096 steps, or ``True`` for a tqdm bar when tqdm is installed.
    Ctrl-C stops a long run within a fraction of a second
    (``KeyboardInterrupt``). A diverged run is a result with
    ``diverged = True``; an invalid scenario raises ``TsfuzzyError``."""
    return Result(_tsfuzzy.run(_scenario(scenario), _progress_callback(progress)))


# ---------------------------------------------------------------- compare


def compare(scenario: ScenarioLike) -> Table:
    """``tsfuzzy compare`` in memory: the scheme, its ablations and the
    conventional designs on the same world, one row per variant. The
    columns are ``compare.csv``'s, in its order (``variant``, ``diverged``,
    ``diverged_at``, ``final_z1``.., ``final_e1``.., the metrics, ``laws``),
    then the run summary's other numbers (``rows``, ``steps``, ``t_end``,
    ``wall_time_s``, ``diverged_component``, ``diverged_reason``, ...). A
    variant the scenario leaves out (the other law with ``b_hat0`` of mixed
    signs; the conventional designs with ``control = "discrete"``) has no
    row, and a ``UserWarning`` says which and why, as the CLI says under
    its table."""
    rows, left_out, header = _tsfuzzy.compare(_scenario(scenario))
    for name, why in left_out:
        warnings.warn(f"{name} is left out: {why}", UserWarning, stacklevel=2)
    summaries = [json.loads(s) for _, _, s in rows]

    def cell(r: Tuple[str, str, str], s: Dict[str, Any], key: str) -> Any:
        if key == "variant":
            return r[0]
        if key == "laws":
            return r[1]
        for vector in ("final_z", "final_e"):
            if key.startswith(vector) and key[len(vector):].isdigit():
                return s[vector][int(key[len(vector):]) - 1]
        return s.get(key)

    extra = [
        k
        for k, v in summaries[0].items()
        if not isinstance(v, (list, dict)) and k != "name" and k not in header
    ]
    cols = []
    for k in list(header) + extra:
        vals = [cell(r, s, k) for r, s in zip(rows, summaries)]
        if k in ("variant", "laws"):
            cols.append(np.array(vals, dtype=object))
        elif all(isinstance(v, bool) for v in vals):
            cols.append(np.array(vals))
        elif all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in vals):
            cols.append(np.array([np.nan if v is None else float(v) for v in vals]))
        else:
            cols.append(np.array(vals, dtype=object))
    return Table(list(header) + extra, cols)


# ---------------------------------------------------------------- sweep


def sweep(
    sweep: Union[Mapping[str, Any], str, "os.PathLike[str]"],
    shard: Optional[Tuple[int, int]] = None,
    threads: Optional[int] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    resume: bool = False,
    force: bool = False,
) -> Table:
    """Runs a sweep (a sweep file's path, its TOML text, or a dict) in
    parallel with the GIL released and returns its ``sweep.csv`` as a
    Table. ``shard = (k, n)`` runs every n-th run from k (as ``--shard
    k/n``); ``out`` keeps the sweep folder (for ``merge``), else a
    temporary one is removed. A folder that already holds this sweep is
    continued with ``resume=True`` (the rows it has are kept, the missing
    ones run) or replaced with ``force=True``, as ``--resume`` and
    ``--force`` do; without either it is refused. A dict's ``base`` is
    relative to the current folder, a file's to the file."""
    def whole(x) -> Optional[int]:
        # an integer of any kind (NumPy's, a 0-d integer array), not a bool
        if isinstance(x, (bool, np.bool_)):
            return None
        try:
            return operator.index(x)
        except TypeError:
            return None

    pair = None
    if shard is not None and not isinstance(shard, (str, bytes, Mapping)):
        try:
            pair = [whole(x) for x in shard]
        except TypeError:
            pair = None
    if shard is None:
        k, n = 0, 1
    elif pair is not None and len(pair) == 2 and None not in pair:
        k, n = pair
        if not (n >= 1 and 0 <= k < n):
            raise ValueError(f"shard: (k, n) needs n >= 1 and 0 <= k < n, got {tuple(shard)!r}")
    else:
        raise TypeError(f"shard: expected a tuple (k, n) of two integers, got {shard!r}")
    if threads is not None:
        if whole(threads) is None:
            raise TypeError(f"threads: expected None (all cores) or an integer >= 1, got {threads!r}")
        threads = whole(threads)
        if threads < 1:
            raise ValueError(f"threads: must be at least 1 (None for all cores), got {threads}")
    resume, force = _flag(resume), _flag(force)
    if resume is None or force is None:
        raise TypeError("resume and force: expected True or False")
    if resume and force:
        raise TsfuzzyError("resume and force: give one (resume continues the folder's sweep, force replaces it)")
    keep = out is not None
    if keep and os.fspath(out) == "":
        raise TsfuzzyError("out: an empty path; give the folder to keep the sweep in (or None for a temporary one)")
    if (resume or force) and not keep:
        raise TsfuzzyError("resume and force need out: the folder of the sweep to continue or replace")
    if isinstance(sweep, os.PathLike) and not os.path.exists(sweep):
        # a path object is a path, though its name may look like TOML text
        raise TsfuzzyError(f"cannot read sweep file {os.fspath(sweep)}: no such file")
    folder = os.fspath(out) if keep else tempfile.mkdtemp(prefix="tsfuzzy-sweep-")
    try:
        if isinstance(sweep, Mapping):
            header, rows = _tsfuzzy.sweep(dict(sweep), folder, os.getcwd(), False, (k, n), threads, resume, force)
        else:
            header, rows = _tsfuzzy.sweep(os.fspath(sweep), folder, os.getcwd(), False, (k, n), threads, resume, force)
    finally:
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)
    return Table._from_cells(header, rows)


def merge(dirs: Iterable[Union[str, "os.PathLike[str]"]], out: Union[str, "os.PathLike[str]"], force: bool = False) -> Table:
    """Merges sweep shard folders into ``out`` exactly as ``tsfuzzy sweep
    merge`` does (failing on a missing, repeated or mismatched shard) and
    returns the merged table."""
    if isinstance(dirs, (str, bytes, os.PathLike)):
        raise TypeError(f"dirs: expected a list of shard folders, got one path {os.fspath(dirs)!r}; pass [{os.fspath(dirs)!r}, ...]")
    paths = [os.fspath(d) for d in dirs]
    _tsfuzzy.merge(paths, os.fspath(out), force)
    header, rows = _tsfuzzy.read_table(os.path.join(os.fspath(out), "sweep.csv"))
    return Table._from_cells(header, rows)
