"""The result of one flight: logs as numpy arrays (time along the first axis) and the metrics
the Rust core computed during the flight. ``to_pandas()``, ``plot()``, ``save()``/``load()``."""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import re
import zipfile
from pathlib import Path
from typing import Any, Iterator, Mapping

import numpy as np

from quadarc import _core, plotting, reference, ulog
from quadarc._files import atomic_write
from quadarc._json import from_json, to_json
from quadarc.scenario import Scenario
from quadarc.scenario_file import ScenarioFileError, scenario_from_dict, scenario_to_dict, upgrade_run_scenario

__all__ = ["STATE_NAMES", "FlightResult", "RunFileError", "run_file"]

#: Names of the plant state components, in order.
STATE_NAMES = ("x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r")

#: Log arrays and what they hold (shape after the time axis).
LOG_FIELDS = {
    "t": "time (s)",
    "state": "plant state (12,) [x, y, z, vx, vy, vz, phi, theta, psi, p, q, r]",
    "reference": "filtered reference (4, 4): rows x, y, z, psi; columns value, 1st, 2nd, 3rd derivative",
    "setpoint": "unfiltered setpoints (4,) [x, y, z, psi]",
    "w": "rotor commands (4,) held over [t, t + dt)",
    "theta_hat": "parameter estimates (4,) after the period's update",
    "theta_true": "the plant's true Θ (4,)",
    "errors": "error variables (8,) [e1, e2, e5, e6, e9, e10, e11, e12]",
    "desired_tilt": "desired roll and pitch (2,) from the outer loop (rad)",
    "u": "virtual inputs asked for (4,), w² units",
    "flags": "status flag bits",
    "payload_mass": "payload attached (kg): the rigid payload's and the cable load's",
    "measurement": "what the controller saw (12,), plant layout (the state itself with ideal sensing)",
    "w_applied": "mean rotor speeds the plant received (4,) (= w without rotor lag)",
    "load_position": "position of the load on the cable (3,) [x, y, z] (m; NaN without one)",
    "cable_tension": "the cable's tension (N; NaN without a load on a cable)",
    "swing_angle": "angle of the cable from straight down (rad; NaN without a load on a cable)",
    "hover_thrust": "the PX4 baseline's hover-thrust estimator (4,) [estimate, variance, test ratio, valid 1/0]; NaN for ARC and the PID",
    "hte_state": "what that estimator did, a code into quadarc._core.HTE_STATES (255 for ARC and the PID)",
}


class FlightResult:
    """Logs and metrics of one flight.

    Attributes: ``name`` (scenario name), ``metrics`` (dict), ``log`` (dict of arrays or None
    when the flight ran without logs), ``info`` (facts of the flight: the controller and its
    resolved configuration, ``dt``, the seed, ``log_every``, the quadarc version and git
    revision), ``scenario`` (the quadarc.Scenario flown, or None for a run saved before runs
    carried it): ``quadarc.simulate(r.scenario, record_every=r.info["log_every"])`` flies the
    same bits again (``quadarc run --replay``). ``flown_trajectory``: the (n, 4, 4) samples of
    the scenario's trajectory as the flight read them (``simulate`` keeps them, ``save`` stores
    them), or None.
    """

    def __init__(self, name: str, metrics: Mapping[str, Any], log: Mapping[str, np.ndarray] | None,
                 info: Mapping[str, Any] | None = None, scenario: Scenario | None = None, *,
                 flown_trajectory: np.ndarray | None = None):
        if not isinstance(name, str):
            raise TypeError(f"name must be a str, got {type(name).__name__}")
        if not isinstance(metrics, Mapping):
            raise TypeError(f"metrics must be a dict, got {type(metrics).__name__}")
        if log is not None:
            if not isinstance(log, Mapping):
                raise TypeError(f"log must be a dict of arrays or None, got {type(log).__name__}")
            for k, v in log.items():
                if not isinstance(k, str) or not isinstance(v, np.ndarray):
                    raise TypeError(f"log must map names to numpy arrays, got {k!r}: {type(v).__name__}")
        if info is not None and not isinstance(info, Mapping):
            raise TypeError(f"info must be a dict or None, got {type(info).__name__}")
        if scenario is not None and not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a quadarc.Scenario or None, got {type(scenario).__name__}")
        if flown_trajectory is not None:
            if not (isinstance(flown_trajectory, np.ndarray) and flown_trajectory.dtype == np.float64):
                raise TypeError(f"flown_trajectory must be a float64 array or None, got {type(flown_trajectory).__name__}")
            if flown_trajectory.ndim != 3 or flown_trajectory.shape[1:] != (4, 4):
                raise ValueError(f"flown_trajectory must have shape (n, 4, 4), got {flown_trajectory.shape}")
            if scenario is None or scenario.trajectory is None:
                raise ValueError("flown_trajectory needs a scenario with a trajectory")
        self.scenario = scenario
        #: The scenario's trajectory as the flight read it, (n, 4, 4) (simulate keeps it: save
        #: stores these samples, not ones taken from the scenario's object again, which may
        #: hold state); None without a trajectory, or where it was not kept.
        self.flown_trajectory = flown_trajectory
        self.name = name
        self.metrics = dict(metrics)
        self.log = dict(log) if log is not None else None
        self.info = dict(info or {})

    def _need_log(self) -> Mapping[str, np.ndarray]:
        if self.log is None:
            raise ValueError("this flight ran without logs (log=False); fly it again with log=True")
        return self.log

    def _field(self, name: str) -> np.ndarray:
        log = self._need_log()
        if name not in log:
            raise ValueError(f"this result's log has no {name!r} array (it holds {', '.join(log) or 'nothing'})")
        return log[name]

    def __getattr__(self, name: str) -> np.ndarray:
        # Log arrays as attributes: result.t, result.state, ...
        log = self.__dict__.get("log")
        if name in LOG_FIELDS and log is not None and name in log:
            return log[name]
        raise AttributeError(name)

    def series(self, name: str) -> np.ndarray:
        """One state component by name (e.g. ``"z"``), or ``"z_ref"``, ``"x_ref"``, ..."""
        if not isinstance(name, str):
            raise TypeError(f"name must be a str, got {type(name).__name__}")
        self._need_log()
        if name in STATE_NAMES:
            return self._field("state")[:, STATE_NAMES.index(name)]
        refs = {"x_ref": 0, "y_ref": 1, "z_ref": 2, "psi_ref": 3}
        if name in refs:
            return self._field("reference")[:, refs[name], 0]
        raise ValueError(f"unknown series {name!r}; expected a state name {STATE_NAMES} or x_ref, y_ref, z_ref, psi_ref")

    def to_pandas(self) -> Any:
        """Every logged signal as a pandas DataFrame indexed by time (needs pandas:
        ``pip install "quadarc[pandas]"``). Columns: the state (``x`` … ``r``; ``phi``, ``theta``,
        ``psi`` are roll, pitch, yaw), the measurement the controller saw (``meas_x`` …, NaN where
        the position was stale), each reference and its derivatives, the setpoints, the commands
        (``w1`` …) and those the rotors got (``w_applied1`` …), the estimates ``theta_hat1`` … of the
        design model's Θ (not the pitch angle) and the truth ``theta_true1`` …, the virtual
        inputs, the errors, the desired tilt, the payload mass, the load on the cable
        (``load_x``, ``load_y``, ``load_z``, ``cable_tension``, ``swing_angle``; NaN without
        one), the PX4 baseline's hover-thrust estimator (``hover_thrust``, ``hover_thrust_var``,
        ``hover_thrust_test_ratio``, ``hover_thrust_valid``, ``hte_state``; NaN, False and 255
        for ARC and the PID), the raw ``flags`` and one boolean column per flag
        (``flag_input_rejected`` …, from ``quadarc._core.FLAG_BITS``)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError('to_pandas() needs pandas: pip install "quadarc[pandas]"') from e
        log = self._need_log()
        for k in ("t", "state", "reference", "setpoint", "w", "theta_hat", "theta_true", "u", "errors",
                  "desired_tilt", "flags", "payload_mass"):
            self._field(k)
        cols: dict[str, np.ndarray] = {}
        for i, n in enumerate(STATE_NAMES):
            cols[n] = log["state"][:, i]
        if "measurement" in log:
            for i, n in enumerate(STATE_NAMES):
                cols[f"meas_{n}"] = log["measurement"][:, i]
        for i, ch in enumerate(("x", "y", "z", "psi")):
            for k, suffix in enumerate(("ref", "ref_d1", "ref_d2", "ref_d3")):
                cols[f"{ch}_{suffix}"] = log["reference"][:, i, k]
            cols[f"{ch}_setpoint"] = log["setpoint"][:, i]
        applied = log.get("w_applied")
        for i in range(4):
            cols[f"w{i + 1}"] = log["w"][:, i]
            if applied is not None:
                cols[f"w_applied{i + 1}"] = applied[:, i]
            cols[f"theta_hat{i + 1}"] = log["theta_hat"][:, i]
            cols[f"theta_true{i + 1}"] = log["theta_true"][:, i]
            cols[f"u{i + 1}"] = log["u"][:, i]
        for i, n in enumerate(("e1", "e2", "e5", "e6", "e9", "e10", "e11", "e12")):
            cols[n] = log["errors"][:, i]
        cols["phi_d"] = log["desired_tilt"][:, 0]
        cols["theta_d"] = log["desired_tilt"][:, 1]
        cols["payload_mass"] = log["payload_mass"]
        if "load_position" in log:
            for i, n in enumerate(("load_x", "load_y", "load_z")):
                cols[n] = log["load_position"][:, i]
        for k in ("cable_tension", "swing_angle"):
            if k in log:
                cols[k] = log[k]
        if "hover_thrust" in log:
            hte = log["hover_thrust"]
            for i, n in enumerate(("hover_thrust", "hover_thrust_var", "hover_thrust_test_ratio")):
                cols[n] = hte[:, i]
            cols["hover_thrust_valid"] = hte[:, 3] == 1.0
        if "hte_state" in log:
            cols["hte_state"] = log["hte_state"]
        flags = log["flags"]
        cols["flags"] = flags
        for name, bit in _core.FLAG_BITS.items():
            cols[f"flag_{name}"] = (flags & bit) != 0
        return pd.DataFrame(cols, index=pd.Index(log["t"], name="t"))

    def to_csv(self, path: str | Path) -> Path:
        """Every logged signal as CSV, the columns of ``to_pandas`` (needs pandas), written
        atomically. Returns the path."""
        frame = self.to_pandas()
        return atomic_write(Path(path), lambda fh: frame.to_csv(fh, float_format="%.17g"))

    def to_ulog(self, path: str | Path) -> Path:
        """The flight as a PX4 ULog file (quadarc.ulog: PX4's topics in NED and FRD, the motors
        in PX4's order when the scenario's vehicle fits its quad X, every log array as a
        quadarc_<name> topic, the metrics and events as info and logged messages),
        for pyulog, PlotJuggler and PX4 Flight Review; written atomically. Returns the path."""
        log = self._need_log()
        for k in ("t", "state", "reference", "w"):
            self._field(k)
        return ulog.write_ulog(path, log, info={**self.info, "version": _core.__version__}, metrics=self.metrics,
                               name=self.name, vehicle=None if self.scenario is None else self.scenario.vehicle)

    def decimated(self, every: int) -> "FlightResult":
        """The same flight with every ``every``-th logged sample (the first included): a smaller
        run file; the metrics, computed at the full rate during the flight, are kept."""
        if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
            raise ValueError(f"every must be an integer >= 1, got {every!r}")
        log = None if self.log is None else {k: v[:: int(every)] for k, v in self.log.items()}
        info = dict(self.info)
        if "log_every" in info:
            info["log_every"] = int(info["log_every"]) * int(every)
        return FlightResult(self.name, self.metrics, log, info, self.scenario, flown_trajectory=self.flown_trajectory)

    def plot(self, kind: str = "altitude", ax: Any = None) -> Any:
        """Plot with matplotlib (imported only now): ``kind`` is "altitude", "theta", "x" or
        "overview". Returns the figure."""
        if not isinstance(kind, str):
            raise TypeError(f"kind must be a str, got {type(kind).__name__}")
        if ax is not None and not (hasattr(ax, "plot") and hasattr(ax, "figure")):
            raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
        for k in ("t", "state", "reference", "w", "theta_hat", "theta_true"):
            self._field(k)
        return plotting.plot_result(self, kind=kind, ax=ax)

    def save(self, path: str | Path) -> Path:
        """Write the run to one file, ``path`` with ``.npz`` appended unless its name ends in
        ``.npz`` already (``run.v1`` -> ``run.v1.npz``; nothing is stripped). The file is a zip:
        ``run.json`` (name, metrics, info, the scenario, and each log array's key and SHA-256)
        and one ``log/<i>.npy`` per log array; a scenario's trajectory, which a scenario's tables
        cannot hold, goes beside them sampled on the control grid as it was flown (one
        ``trajectory/<i>.npy`` per array of quadarc.reference.flat_arrays), so that the loaded
        scenario flies the same bits. It is written to a temporary name beside it, fsynced and
        renamed over the old one: a save that fails or is interrupted leaves the earlier run
        as it was. Returns the file's path."""
        p = run_file(path)
        blob = _run_json(self)
        log = None if self.log is None else list(self.log.items())
        for k, v in log or ():
            if v.dtype.kind not in _LOG_KINDS or v.dtype.hasobject:
                raise TypeError(f"log[{k!r}] must be an array of booleans or numbers, got dtype {v.dtype}")
        trajectory = _sampled_trajectory(self.scenario, self.flown_trajectory)
        arrays = (log or []) + (trajectory or [])
        # What load will see declared: the data and each .npy header (numpy caps one at 10⁴ bytes).
        total = sum(v.nbytes + 10_000 for _, v in arrays)
        if total > MAX_LOG_BYTES or len(arrays) > MAX_LOG_ARRAYS:
            raise ValueError(f"{p}: the log ({len(arrays)} arrays, {total} bytes, the trajectory's included) exceeds "
                             f"what load reads back ({MAX_LOG_ARRAYS} arrays, {MAX_LOG_BYTES} bytes)")
        p.parent.mkdir(parents=True, exist_ok=True)

        def members(zf: zipfile.ZipFile, folder: str, items: list[tuple[str, np.ndarray]]) -> list[dict[str, str]]:
            entries = []
            for i, (k, v) in enumerate(items):
                member = f"{folder}/{i}.npy"
                with zf.open(member, "w", force_zip64=True) as m:
                    h = _Hashing(m)
                    np.lib.format.write_array(h, np.asanyarray(v), allow_pickle=False)
                entries.append({"key": k, "member": member, "sha256": h.digest()})
            return entries

        def fill(fh: Any) -> None:
            with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED) as zf:
                entries = members(zf, "log", log or [])
                meta = dict(blob, log=None if log is None else entries)
                if trajectory is not None:
                    meta.update(version=max(meta["version"], 3), trajectory=members(zf, "trajectory", trajectory))
                zf.writestr(RUN_MEMBER, json.dumps(meta, indent=2, sort_keys=True))

        return atomic_write(p, fill)

    @classmethod
    def load(cls, path: str | Path) -> "FlightResult":
        """Read what ``save`` wrote (``path`` as given to ``save``, or the file it returned).

        Runs saved before the one-file format (``stem.json`` with ``stem.npz``) load too. What
        is wrong inside a file raises RunFileError (a ValueError) naming it: not a zip, a corrupt
        member, JSON that is malformed or nested deeper than MAX_JSON_DEPTH, sizes declared
        beyond MAX_JSON_BYTES / MAX_LOG_BYTES / MAX_LOG_ARRAYS (checked from the headers before
        reading), arrays that do not match their checksums. No run at ``path``:
        FileNotFoundError."""
        p = _path(path)
        f = run_file(p)
        legacy_json = p.with_suffix(".json")
        if f.is_file():
            with _reading(f):
                with open(f, "rb") as fh, zipfile.ZipFile(fh) as zf:
                    if RUN_MEMBER in zf.namelist():
                        return cls._from_run_file(f, zf)
            if not legacy_json.is_file():
                raise RunFileError(f"{f}: not a quadarc run file (a zip without {RUN_MEMBER})")
        elif not legacy_json.is_file():
            raise FileNotFoundError(f"no saved run at {f}")
        return cls._from_legacy(legacy_json, p.with_suffix(".npz"))

    @classmethod
    def _from_run_file(cls, f: Path, zf: zipfile.ZipFile) -> "FlightResult":
        names = zf.namelist()
        if len(names) != len(set(names)):
            raise RunFileError(f"{f}: a member appears twice")
        meta = _parse_json(f, _read_member(f, zf, RUN_MEMBER, MAX_JSON_BYTES))
        if not isinstance(meta, dict) or meta.get("format") != FORMAT or not isinstance(meta.get("version"), int):
            raise RunFileError(f"{f}: {RUN_MEMBER} does not say it is a {FORMAT!r} run")
        if meta["version"] > VERSION:
            by = meta.get("quadarc_version")
            raise RunFileError(f"{f}: a run of format version {meta['version']}"
                               + (f", written by quadarc {by}," if isinstance(by, str) else "")
                               + f" newer than this quadarc {_core.__version__} reads (version {VERSION})")
        name, metrics, info = _checked_meta(f, meta)
        scenario = None
        if meta.get("scenario") is not None:
            try:
                d = meta["scenario"]
                if meta["version"] < 4 and isinstance(d, dict):
                    d = upgrade_run_scenario(d)
                scenario = scenario_from_dict(d)
            except (ScenarioFileError, TypeError, ValueError) as e:
                raise RunFileError(f"{f}: its scenario does not load: {e}") from None
        listed = {}
        for what in ("log", "trajectory"):
            entries = meta.get(what)
            if entries is not None and not (isinstance(entries, list) and all(
                    isinstance(e, dict) and isinstance(e.get("key"), str) and isinstance(e.get("member"), str)
                    and isinstance(e.get("sha256"), str) for e in entries)):
                raise RunFileError(f"{f}: {RUN_MEMBER}'s {what!r} must be null or a list of key, member and sha256")
            listed[what] = entries or []
        if listed["trajectory"] and scenario is None:
            raise RunFileError(f"{f}: {RUN_MEMBER} lists a trajectory but no scenario to fly it")
        members = [e["member"] for entries in listed.values() for e in entries]
        if sorted(members + [RUN_MEMBER]) != sorted(names) or any(
                len({e["key"] for e in entries}) != len(entries) for entries in listed.values()):
            raise RunFileError(f"{f}: its members ({', '.join(names)}) are not the log and trajectory {RUN_MEMBER} "
                               "lists")
        _check_declared(f, [zf.getinfo(m) for m in members])
        read: dict[str, dict[str, np.ndarray]] = {}
        for what, entries in listed.items():
            read[what] = {}
            for e in entries:
                arr, digest = _read_array(f, zf, e["member"])
                if digest != e["sha256"]:
                    raise RunFileError(f"{f}: {e['member']} ({what} {e['key']!r}) does not match its checksum: "
                                       "not this run's")
                read[what][e["key"]] = arr
        if read["trajectory"]:
            assert scenario is not None
            try:
                scenario = scenario.replace(trajectory=read["trajectory"])
                scenario.to_spec()
            except (TypeError, ValueError) as e:
                raise RunFileError(f"{f}: its trajectory does not fly: {e}") from None
        return cls(name, metrics, None if meta.get("log") is None else read["log"], info, scenario)

    @classmethod
    def _from_legacy(cls, js: Path, npz: Path) -> "FlightResult":
        # The format before one file per run: stem.json (metrics) beside stem.npz (logs).
        with _reading(js):
            if js.stat().st_size > MAX_JSON_BYTES:
                raise RunFileError(f"{js}: larger than {MAX_JSON_BYTES} bytes")
            meta = _parse_json(js, js.read_bytes())
            name, metrics, info = _checked_meta(js, meta)
        log = None
        if npz.is_file():
            with _reading(npz):
                with open(npz, "rb") as fh, zipfile.ZipFile(fh) as zf:
                    names = zf.namelist()
                    if RUN_MEMBER in names:
                        raise RunFileError(f"{js} predates the run format and {npz}, beside it, is a newer run: "
                                           f"load {npz}")
                    if len(names) != len(set(names)) or not all(n.endswith(".npy") for n in names):
                        raise RunFileError(f"{npz}: not the logs of {js} (members other than .npy arrays)")
                    infos = [zf.getinfo(n) for n in names]
                    _check_declared(npz, infos)
                    log = {n[:-4]: _read_array(npz, zf, n)[0] for n in names}
        return cls(name, metrics, log, info)

    def __repr__(self) -> str:
        n = 0 if self.log is None else len(self.log.get("t", ()))
        return f"FlightResult(name={self.name!r}, samples={n}, duration={self.metrics.get('duration')})"


class RunFileError(ValueError):
    """A saved run that cannot be read; the message names the file and what is wrong."""


#: The member of a run file that holds its name, metrics, info and the list of its log arrays.
RUN_MEMBER = "run.json"
#: Format versions: 1 name, metrics, info and logs; 2 adds the scenario flown and the quadarc
#: version that wrote the run (a version-1 run loads with ``scenario`` None); 3 adds the
#: scenario's trajectory, sampled on the control grid (``trajectory``: one ``trajectory/<i>.npy``
#: per array of quadarc.reference.flat_arrays); 4: the scenario's vehicle gives its rotors'
#: radius and hub height (``rotor_radius``, ``rotor_height``, or each rotor's ``radius`` and
#: ``z``), which were ground effect's before (a run of an earlier version loads with them moved
#: there: ``scenario_file.upgrade_run_scenario``). A run with a scenario is written as version
#: 4 (its vehicle always gives its rotors' radius and height), one without as version 2, which
#: quadarc before version 3 reads.
FORMAT, VERSION = "quadarc-run", 4
#: What load reads, checked from the zip's headers before anything is read (save refuses more):
#: the run.json member's size, its nesting, the number of log arrays and their total size.
MAX_JSON_BYTES = 16 * 2**20
MAX_JSON_DEPTH = 64
MAX_LOG_ARRAYS = 1024
MAX_LOG_BYTES = 4 * 2**30
#: dtype kinds a log array may have: booleans, integers, unsigned, floats, complex.
_LOG_KINDS = "biufc"


def run_file(path: Any) -> Path:
    """The file ``save(path)`` writes: ``path`` if its name ends in ``.npz``, else ``path`` with
    ``.npz`` appended (``run.v1`` -> ``run.v1.npz``)."""
    p = _path(path)
    return p if p.name.endswith(".npz") else p.with_name(p.name + ".npz")


class _Hashing:
    """A writable that passes bytes on and hashes them."""

    def __init__(self, fh: Any):
        self._fh, self._h = fh, hashlib.sha256()

    def write(self, b: Any) -> int:
        self._h.update(b)
        return self._fh.write(b)

    def digest(self) -> str:
        return self._h.hexdigest()


@contextlib.contextmanager
def _reading(f: Path) -> Iterator[None]:
    """Every failure to make sense of ``f`` becomes a RunFileError naming it; a file that is not
    there or cannot be opened stays the system's OSError, and MemoryError stays itself.

    Any Exception: hostile bytes make zipfile, zlib and numpy's .npy header parser raise an
    open-ended list of types (BadZipFile, zlib.error, EOFError, NotImplementedError for an
    unknown compression, RuntimeError for an "encrypted" member, SyntaxError and
    tokenize.TokenError from the header's literal, KeyError, struct.error, ...)."""
    try:
        yield
    except (RunFileError, FileNotFoundError, PermissionError, IsADirectoryError, MemoryError):
        raise
    except Exception as e:
        raise RunFileError(f"{f}: not a readable quadarc run ({type(e).__name__}: {e})") from None


def _depth(text: str) -> int:
    """How deep the JSON text's arrays and objects nest (strings skipped), without parsing it."""
    deepest = depth = 0
    for m in _JSON_TOKENS.finditer(text):
        t = m.group()
        if t in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif t in "]}":
            depth -= 1
    return deepest


_JSON_TOKENS = re.compile(r'"(?:[^"\\]|\\.)*"?|[\[\]{}]')


def _parse_json(f: Path, data: bytes) -> Any:
    try:
        text = data.decode("utf-8")
        if _depth(text) > MAX_JSON_DEPTH:
            raise RunFileError(f"{f}: JSON nested deeper than {MAX_JSON_DEPTH} levels")
        return from_json(json.loads(text))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as e:
        raise RunFileError(f"{f}: not a saved FlightResult (not JSON: {e})") from None


def _checked_meta(f: Path, meta: Any) -> tuple[str, dict, dict]:
    if not (isinstance(meta, dict) and isinstance(meta.get("name"), str) and isinstance(meta.get("metrics"), dict)
            and isinstance(meta.get("info", {}), dict)):
        raise RunFileError(f"{f}: not a saved FlightResult (needs 'name', 'metrics' and 'info')")
    return meta["name"], meta["metrics"], meta.get("info", {})


def _sampled_trajectory(sc: Scenario | None, flown: np.ndarray | None) -> list[tuple[str, np.ndarray]] | None:
    """A scenario's trajectory as flown, on the control grid as arrays: the samples the flight
    read if it kept them, else the scenario's trajectory sampled again (None without one)."""
    if sc is None or sc.trajectory is None:
        return None
    if flown is None:
        spec = sc.to_spec()  # every field checked, and the trajectory sampled as simulate does
        flown = np.asarray(spec["trajectory"]).reshape(-1, 4, 4)
    return list(reference.flat_arrays(flown, float(sc.dt)).items())


def _run_json(r: FlightResult) -> dict:
    """The run's name, metrics and info as they go into run.json, checked as load checks them;
    a trajectory goes beside it, sampled (``save``)."""
    sc = r.scenario
    scenario = None if sc is None else to_json(scenario_to_dict(sc.replace(trajectory=None)))
    meta = {"format": FORMAT, "version": 2 if scenario is None else 4,
            "quadarc_version": _core.__version__, "name": r.name,
            "metrics": to_json(r.metrics), "info": to_json(r.info), "scenario": scenario}
    try:
        text = json.dumps(meta, sort_keys=True)
    except (TypeError, ValueError) as e:
        raise TypeError(f"metrics and info must hold numbers, strings, lists and dicts only: {e}") from None
    except RecursionError:
        raise ValueError(f"metrics and info nest deeper than {MAX_JSON_DEPTH} levels") from None
    if _depth(text) > MAX_JSON_DEPTH - 1 or len(text.encode("utf-8", "surrogatepass")) > MAX_JSON_BYTES // 2:
        raise ValueError(f"metrics and info must nest at most {MAX_JSON_DEPTH - 1} levels and hold at most "
                         f"{MAX_JSON_BYTES // 2} bytes of JSON")
    return meta


def _read_member(f: Path, zf: zipfile.ZipFile, member: str, limit: int) -> bytes:
    info = zf.getinfo(member)
    if info.file_size > limit:
        raise RunFileError(f"{f}: {member} declares {info.file_size} bytes, more than {limit}")
    return zf.read(info)


def _check_declared(f: Path, infos: list[zipfile.ZipInfo]) -> None:
    total = sum(i.file_size for i in infos)
    if len(infos) > MAX_LOG_ARRAYS or total > MAX_LOG_BYTES:
        raise RunFileError(f"{f}: declares {len(infos)} log arrays of {total} bytes in all, more than "
                           f"{MAX_LOG_ARRAYS} arrays or {MAX_LOG_BYTES} bytes")


class _HashingReader:
    def __init__(self, fh: Any):
        self._fh, self._h, self.count = fh, hashlib.sha256(), 0

    def read(self, n: int = -1) -> bytes:
        b = self._fh.read(n)
        self._h.update(b)
        self.count += len(b)
        return b


def _read_array(f: Path, zf: zipfile.ZipFile, member: str) -> tuple[np.ndarray, str]:
    """One .npy member, its header checked against the member's declared size before the
    array is allocated; the array and the SHA-256 of the member's bytes."""
    info = zf.getinfo(member)
    with zf.open(info) as raw:
        fh = _HashingReader(raw)
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
        elif version in ((2, 0), (3, 0)):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
        else:
            raise RunFileError(f"{f}: {member} is an .npy of unknown version {version}")
        if dtype.kind not in _LOG_KINDS or dtype.hasobject or dtype.itemsize == 0:
            raise RunFileError(f"{f}: {member} holds dtype {dtype}, not booleans or numbers")
        count = math.prod(shape)
        if count * dtype.itemsize != info.file_size - fh.count:
            raise RunFileError(f"{f}: {member} declares shape {shape} of {dtype} ({count * dtype.itemsize} bytes) "
                               f"but holds {info.file_size - fh.count} bytes")
        arr = np.empty(shape, dtype=dtype, order="F" if fortran else "C")
        flat = arr.reshape(-1, order="A").view(np.uint8)  # the array's own memory, byte by byte
        done = 0
        while done < flat.size:
            b = fh.read(min(1 << 20, flat.size - done))
            if not b:
                raise RunFileError(f"{f}: {member} ends early")
            flat[done:done + len(b)] = np.frombuffer(b, np.uint8)
            done += len(b)
        if fh.read(1):
            raise RunFileError(f"{f}: {member} holds more than its header declares")
        return arr, fh._h.hexdigest()


def _path(path: Any) -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or a path, got {type(path).__name__}")
    raw = os.fspath(path)
    if not isinstance(raw, str):
        raise TypeError(f"path must be a str or a path, got a bytes path {raw!r}")
    p = Path(raw)
    if os.path.basename(raw) in ("", ".", "..") or p.name in ("", ".", ".."):
        raise ValueError(f"path must name a file, got {raw!r}")
    return p
