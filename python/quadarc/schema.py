"""The scenario-file format described by data: a JSON Schema (draft 2020-12) and the reference
tables of docs/scenario-files.md, both generated from the tables the parser reads
(quadarc.scenario_file: SCENARIO_KEYS, VEHICLE_KEYS, TRIGGERS, ACTIONS, CHANGES) and the
core's parameter tables (``quadarc._core.parameter_tables()``: name, unit, default, bounds and
doc line of every controller, sensing, rotor-lag, ground-effect, drag, outcome-limit and wind
parameter).

``quadarc schema`` writes the schema; the package ships it as quadarc/data/scenario.schema.json
(``SHIPPED``) for editors (a TOML editor with JSON Schema support, e.g. Taplo / Even Better
TOML, given the file or ``#:schema`` at the top of a scenario file); a test checks that the
shipped file is the generated one and that the doc's reference section is ``reference()``.
"""

from __future__ import annotations

import inspect
import json
import math
from pathlib import Path
from typing import Any, Mapping

from quadarc import _core, catalog
from quadarc._core import Vehicle
from quadarc.scenario import CONTROLLERS
from quadarc.scenario_file import (
    ACTIONS,
    BASE_KEYS,
    CHANGES,
    CHANNEL_KEYS,
    EVENT_KEYS,
    OLD_KINDS,
    OLD_SETPOINTS,
    REQUIRED,
    SCENARIO_KEYS,
    TRIGGERS,
    VEHICLE_KEYS,
    Key,
)

__all__ = ["SHIPPED", "json_schema", "reference", "schema_text"]

#: The schema shipped in the package.
SHIPPED = Path(__file__).parent / "data" / "scenario.schema.json"
#: The schema's $id: a name, not a place (the file is in the package, not on a server).
ID = "urn:quadarc:scenario-file"

_DEFAULTS = {"arc": _core.arc_defaults, "pid": _core.pid_defaults, "px4": _core.px4_defaults}


def _tables() -> Any:
    """The core's tables (quadarc._core.parameter_tables(); its layout in crates/arc-py/src/tables.rs)."""
    return _core.parameter_tables()
_VECTOR = {"type": "array", "items": {"type": "number"}}


def _vector(n: int, item: Mapping[str, Any] | None = None) -> dict[str, Any]:
    return {"type": "array", "items": dict(item or {"type": "number"}), "minItems": n, "maxItems": n}


def _unit(unit: str) -> str:
    return "" if unit in ("", "1") else f" ({unit})"


def _plain(v: Any) -> Any:
    """A default as JSON holds it (tuples as lists; non-finite numbers left out by the caller)."""
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _finite(v: Any) -> bool:
    if isinstance(v, float):
        return math.isfinite(v)
    if isinstance(v, list):
        return all(_finite(x) for x in v)
    return True


# The core's rows ------------------------------------------------------------------------------

def _row_number(row: Mapping[str, Any]) -> dict[str, Any]:
    s: dict[str, Any] = {"type": "number"}
    if row["min"] is not None:
        s["exclusiveMinimum" if row["exclusive_min"] else "minimum"] = row["min"]
    if row["max"] is not None:
        s["exclusiveMaximum" if row["exclusive_max"] else "maximum"] = row["max"]
    return s


def _row_schema(row: Mapping[str, Any]) -> dict[str, Any]:
    """A core table row as a schema: a number, N numbers, or one of its choices."""
    if row["choices"] is not None:
        s: dict[str, Any] = {"enum": list(row["choices"])}
    elif row["len"] == 1:
        s = _row_number(row)
    else:
        s = _vector(row["len"], _row_number(row))
    doc = row["doc"].rstrip(".")
    s["description"] = doc if f"({row['unit']})" in doc else doc + _unit(row["unit"])
    if _finite(row["default"]):
        s["default"] = row["default"]
    return s


def _by_value(v: Any) -> dict[str, Any]:
    """A schema for a key outside the core's tables, from the type of its default."""
    if isinstance(v, bool):
        return {"type": "boolean"}
    if isinstance(v, (int, float)):
        return {"type": "number"}
    if isinstance(v, str):
        return {"type": "string"}
    if isinstance(v, (list, tuple)) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
        return _vector(len(v))
    return {}


def _table_keys(rows: list[Mapping[str, Any]], defaults: Mapping[str, Any], extra: Mapping[str, dict[str, Any]]
                ) -> dict[str, dict[str, Any]]:
    """The keys of a parameter table: its rows, then the keys of ``defaults`` outside the rows
    (their schema from ``extra`` or from their default's type), in the defaults' order."""
    by_name = {r["name"]: r for r in rows}
    out: dict[str, dict[str, Any]] = {}
    for k, v in defaults.items():
        if k in by_name:
            out[k] = _row_schema(by_name[k])
            if v is not None and _finite(_plain(v)):
                out[k]["default"] = _plain(v)  # what quadarc.X_defaults() gives (the QBall2's)
        else:
            s = dict(extra.get(k) or _by_value(v))
            if _finite(_plain(v)) and v is not None and "default" not in s:
                s["default"] = _plain(v)
            out[k] = s
    return out


_CONTROLLER_EXTRA = {
    "theta_min": {**_vector(4), "description": "lower corner of Θ's box (Θ's units); default: from the model"},
    "theta_max": {**_vector(4), "description": "upper corner of Θ's box (Θ's units); default: from the model"},
    "theta0": {**_vector(4), "description": "Θ̂ at the start (Θ's units); default: the model's Θ"},
    "land_detector": {"type": "boolean", "description": "whether the land detector runs"},
    "mpc_thr_hover": {"type": "number", "exclusiveMinimum": 0, "maximum": 1,
                      "description": "initial hover thrust (normalised): MPC_THR_HOVER; default: m g / (4 cT) of the model"},
}


def _controller_keys() -> dict[str, dict[str, dict[str, Any]]]:
    tables = _tables()
    out = {}
    for c in CONTROLLERS:
        keys = _table_keys(tables[c], _DEFAULTS[c](), _CONTROLLER_EXTRA)
        for k in ("theta_min", "theta_max", "theta0", "mpc_thr_hover"):
            if k in keys:  # the defaults of these depend on the vehicle: not the QBall2's
                keys[k].pop("default", None)
        out[c] = keys
    return out


def _sensing() -> dict[str, Any]:
    tables = _tables()
    estimator = {"type": "object", "properties": _table_keys(tables["estimator"], _core.estimator_defaults(), {}),
                 "additionalProperties": False}
    extra: dict[str, dict[str, Any]] = {
        "dropouts": {"type": "array", "items": _vector(2), "description": "(start, end) pairs (s) with no frames"},
        "estimator": {"description": "'kalman' (the default), 'differentiator', or a table of the estimator's "
                                     "parameters", "anyOf": [{"enum": ["kalman", "differentiator"]}, estimator]},
    }
    props = _table_keys(tables["sensing"], _core.sensing_defaults(), extra)
    props["estimator"]["default"] = "kalman"
    return {"type": "object", "properties": props, "additionalProperties": False,
            "description": "QBall2-like sensing with these overrides (quadarc.sensing_defaults())"}


def _wind() -> dict[str, Any]:
    w = _tables()["wind"]

    def obj(rows: list[Mapping[str, Any]], required: bool) -> dict[str, Any]:
        s: dict[str, Any] = {"type": "object", "properties": {r["name"]: _row_schema(r) for r in rows},
                             "additionalProperties": False}
        if required:
            s["required"] = [r["name"] for r in rows]
        return s

    props = {r["name"]: _row_schema(r) for r in w["wind"]}
    props["dryden"] = {**obj(w["dryden"], True), "description": "MIL-F-8785C turbulence"}
    props["gusts"] = {"type": "array", "items": obj(w["gust"], True), "maxItems": w["max_gusts"],
                      "description": "1-cosine gusts"}
    return {"type": "object", "properties": props, "additionalProperties": False,
            "description": "mean wind, Dryden turbulence, gusts, drag"}


# The parser's keys ----------------------------------------------------------------------------

def _key_schema(k: Key) -> dict[str, Any]:
    t = k.type
    if t in ("number", "integer", "boolean", "string"):
        s: dict[str, Any] = {"type": t}
    elif t.startswith("vector"):
        s = _vector(int(t[len("vector"):]))
    elif t == "inertia":
        s = {"anyOf": [_vector(3), _vector(3, _vector(3))]}
    else:  # pragma: no cover - the other types are built by their callers
        raise AssertionError(t)
    bound = {"positive": {"exclusiveMinimum": 0}, "non_negative": {"minimum": 0},
             "unit": {"minimum": 0, "maximum": 1}, "": {}}[k.check]
    (s["items"] if "items" in s else s).update(bound)
    s["description"] = k.doc + _unit(k.unit) + (f"; default: {k.default_text}" if k.default_text else "")
    if k.default is not REQUIRED and k.default is not None:
        s["default"] = _plain(k.default)
    return s


def _tagged(table: Mapping[str, tuple[type, tuple[Key, ...]]], old: bool) -> dict[str, Any]:
    olds = {new: o for o, new in OLD_KINDS.items()} if old else {}
    forms = []
    for kind, (cls, keys) in table.items():
        kinds = [kind] + ([olds[kind]] if kind in olds else [])
        s: dict[str, Any] = {
            "type": "object",
            "title": cls.__name__,
            "description": (cls.__doc__ or "").split("\n\n")[0].replace("\n", " ").replace("``", "`").strip(),
            "properties": {"kind": {"const": kind} if len(kinds) == 1 else {"enum": kinds},
                           **{k.name: _key_schema(k) for k in keys}},
            "required": ["kind"] + [k.name for k in keys if k.default is REQUIRED],
            "additionalProperties": False,
        }
        forms.append(s)
    return {"oneOf": forms}


#: A rotor's hub height and radius (m): arc-core's airframe::ROTOR_SIZE_MAX bounds both; a
#: radius of 0 is "not known".
HEIGHT = {"type": "number", "exclusiveMinimum": -1e3, "exclusiveMaximum": 1e3}
RADIUS = {"type": "number", "minimum": 0, "maximum": 1e3}
PLANE = {"rotor_radius": RADIUS, "rotor_height": HEIGHT}


def _vehicle(doc: str) -> dict[str, Any]:
    qb = Vehicle.qball2()
    props = {}
    for k in VEHICLE_KEYS:
        if k.type == "layout":
            props[k.name] = {"enum": ["plus", "x"], "description": k.doc, "default": "plus"}
            continue
        if k.type == "rotors":
            num = {"type": "number"}
            pos = {"type": "number", "exclusiveMinimum": 0}
            rotor = {"type": "object", "additionalProperties": False,
                     "required": ["x", "y", "ccw", "ct", "cq"],
                     "properties": {"x": {**num, "description": "m, forward"},
                                    "y": {**num, "description": "m, left"},
                                    "ccw": {"type": "boolean", "description": "counter-clockwise seen from above"},
                                    "ct": {**pos, "description": "thrust at full command (N)"},
                                    "cq": {**pos, "description": "reaction torque at full command (N m)"},
                                    "z": {**HEIGHT, "description": "m, up: the hub's height above the centre of "
                                          "mass", "default": 0.0},
                                    "radius": {**RADIUS, "description": "m: the rotor's radius (ground effect "
                                               "needs it)"}}}
            props[k.name] = {"type": "array", "items": rotor, "minItems": 4, "maxItems": 4,
                             "description": k.doc}
            continue
        s = _key_schema(k)
        s["exclusiveMinimum"] = 0
        if k.name in PLANE:
            s = {**_key_schema(k), **PLANE[k.name], "default": getattr(qb, k.name)}
            props[k.name] = s
            continue
        if k.type == "inertia":
            s = {"anyOf": s["anyOf"], "description": s["description"], "default": qb.inertia.tolist()}
        else:
            s["default"] = getattr(qb, k.name)
            s.pop("exclusiveMinimum") if k.type != "number" else None
        props[k.name] = s
    return {"type": "object", "properties": props, "additionalProperties": False, "description": doc}


def _channel(doc: str) -> dict[str, Any]:
    init, changes = CHANNEL_KEYS
    return {"type": "object", "description": doc, "additionalProperties": False,
            "properties": {init.name: _key_schema(init),
                           changes.name: {"type": "array", "items": {"$ref": "#/$defs/change"},
                                          "description": changes.doc}}}


def _base_args() -> dict[str, Any]:
    """The builders' arguments, each with the type of its default and the builders that take
    it (its default is the builder's: see its docstring)."""
    props: dict[str, Any] = {}
    takers: dict[str, list[str]] = {}
    for name in catalog.names():
        fn = catalog.builder(name)
        for p in inspect.signature(fn).parameters.values():
            if p.kind is inspect.Parameter.VAR_KEYWORD:
                continue
            takers.setdefault(p.name, [])
            # A variant (paper-experiment-pid) takes its base builder's arguments: named by it.
            if getattr(catalog, fn.__name__, None) is fn and fn.__name__ not in takers[p.name]:
                takers[p.name].append(fn.__name__)
            if p.name not in props:
                props[p.name] = _by_value(p.default) if p.default is not inspect.Parameter.empty else {}
    for k, s in props.items():
        s["description"] = "an argument of " + ", ".join(f"quadarc.scenarios.{t}" for t in takers[k])
    return {"type": "object", "properties": props, "description": BASE_KEYS[1].doc + "; or controller parameters"}


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a scenario file, as a dict."""
    controllers = _controller_keys()
    all_params: dict[str, Any] = {}
    for c in CONTROLLERS:
        for name, sch in controllers[c].items():
            all_params.setdefault(name, sch)
    limits = _table_keys(_tables()["limits"], _core.outcome_limits(), {})
    props: dict[str, Any] = {}
    for k in SCENARIO_KEYS:
        doc = k.doc + _unit(k.unit) + (f"; default: {k.default_text}" if k.default_text else "")
        if k.type == "vehicle":
            props[k.name] = _vehicle(doc)
        elif k.type == "channel":
            props[k.name] = _channel(doc)
        elif k.type == "events":
            props[k.name] = {"type": "array", "items": {"$ref": "#/$defs/event"}, "description": doc}
        elif k.name == "controller":
            props[k.name] = {**_key_schema(k), "enum": list(CONTROLLERS)}
        elif k.name == "controller_params":
            props[k.name] = {"type": "object", "properties": all_params, "additionalProperties": False,
                             "description": doc}
        elif k.name == "sensing":
            props[k.name] = {**_sensing(), "description": doc + " (quadarc.sensing_defaults())"}
        elif k.name == "rotor_lag":
            rows = _tables()["rotor_lag"]
            props[k.name] = {"type": "object", "description": doc, "additionalProperties": False,
                             "properties": _table_keys(rows, _core.rotor_lag_defaults(), {})}
        elif k.name in ("ground_effect", "drag"):
            rows = _tables()[k.name]
            defaults = _core.ground_effect_defaults() if k.name == "ground_effect" else _core.drag_defaults()
            props[k.name] = {"type": "object", "description": doc, "additionalProperties": False,
                             "properties": _table_keys(rows, defaults, {})}
        elif k.name == "wind":
            props[k.name] = {**_wind(), "description": doc}
        elif k.name == "limits":
            props[k.name] = {"type": "object", "properties": limits, "additionalProperties": False, "description": doc}
        elif k.name == "seed":
            props[k.name] = {**_key_schema(k), "minimum": 0, "maximum": 2**64 - 1}
        elif k.name == "substeps":
            props[k.name] = {**_key_schema(k), "minimum": 1, "maximum": _core.MAX_SUBSTEPS}
        elif k.name in ("duration", "dt"):
            props[k.name] = {**_key_schema(k), "exclusiveMinimum": 0}
        else:
            props[k.name] = _key_schema(k)
    props["base"] = {"enum": catalog.names(), "description": BASE_KEYS[0].doc}
    props["base_args"] = _base_args()
    props[OLD_SETPOINTS] = {"type": "object", "description": "the old spelling of the setpoints: [setpoints.z] "
                                                             "is [z] (read, never written)",
                            "properties": {ch: {"$ref": f"#/properties/{ch}"} for ch in ("x", "y", "z", "psi")},
                            "additionalProperties": False}
    event = {"type": "object", "additionalProperties": False, "required": ["trigger", "action"],
             "properties": {"trigger": {"$ref": "#/$defs/trigger", "description": EVENT_KEYS[0].doc},
                            "action": {"$ref": "#/$defs/action", "description": EVENT_KEYS[1].doc},
                            "not_before": _key_schema(EVENT_KEYS[2])}}
    per_controller = [
        {"if": {"properties": {"controller": {"const": c}}, "required": ["controller"]},
         "then": {"properties": {"controller_params": {"propertyNames": {"enum": list(controllers[c])}}}}}
        for c in CONTROLLERS
    ]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": ID,
        "title": "quadarc scenario file",
        "description": "A flight of quadarc (quadarc.Scenario) as a TOML file: docs/scenario-files.md. "
                       "Generated by `quadarc schema` from the parser's and the core's tables.",
        "type": "object",
        "properties": props,
        "additionalProperties": False,
        "dependentRequired": {"base_args": ["base"]},
        "allOf": per_controller,
        "$defs": {"change": _tagged(CHANGES, old=False), "trigger": _tagged(TRIGGERS, old=True),
                  "action": _tagged(ACTIONS, old=True), "event": event},
    }


def schema_text() -> str:
    """The schema as the text of the shipped file (sorted keys are not used: the order of
    the tables is the order of the doc)."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"


# The doc's reference tables -------------------------------------------------------------------

def _md_default(s: Mapping[str, Any]) -> str:
    if s.get("required") is True:
        return "required"
    if "default" not in s:
        return ""
    v = s["default"]
    if isinstance(v, bool):
        return "`true`" if v else "`false`"
    if isinstance(v, str):
        return f'`"{v}"`'
    return f"`{json.dumps(v)}`"


def _md_type(s: Mapping[str, Any]) -> str:
    if "enum" in s:
        return "one of " + ", ".join(f'`"{x}"`' for x in s["enum"])
    if "const" in s:
        return f'`"{s["const"]}"`'
    t = s.get("type")
    if t == "array" and "$ref" in s.get("items", {}):
        return "array of " + s["items"]["$ref"].split("/")[-1] + " tables"
    if t == "array":
        n = s.get("minItems")
        if n is not None and n == s.get("maxItems") and s.get("items", {}).get("type") == "number":
            return f"{n} numbers"
        return "array"
    if t == "object":
        return "table"
    if t == "array" and "$ref" in s.get("items", {}):
        return "array of tables"
    if "anyOf" in s:
        return " or ".join(_md_type(x) for x in s["anyOf"])
    if "$ref" in s:
        return s["$ref"].split("/")[-1]
    return str(t or "any")


def _bounds(s: Mapping[str, Any]) -> str:
    s = s.get("items", s) if s.get("type") == "array" else s
    lo = ("> " + str(s["exclusiveMinimum"])) if "exclusiveMinimum" in s else (
        ("≥ " + str(s["minimum"])) if "minimum" in s else "")
    hi = ("< " + str(s["exclusiveMaximum"])) if "exclusiveMaximum" in s else (
        ("≤ " + str(s["maximum"])) if "maximum" in s else "")
    return ", ".join(x for x in (lo, hi) if x)


def _md_rows(props: Mapping[str, Any], prefix: str = "", required: Any = ()) -> list[str]:
    out = []
    for k, s in props.items():
        if k in required:
            s = {**s, "required": True}
        doc = s.get("description", "").replace("|", "\\|")
        b = _bounds(s)
        out.append(f"| `{prefix}{k}` | {_md_type(s)} | {doc}{f'; {b}' if b else ''} | {_md_default(s)} |")
    return out


def _md_table(title: str, props: Mapping[str, Any], prefix: str = "", intro: str = "", required: Any = ()
              ) -> list[str]:
    lines = [f"### {title}", ""]
    if intro:
        lines += [intro, ""]
    lines += ["| key | type | what (unit) | default |", "|---|---|---|---|"]
    return lines + _md_rows(props, prefix, required) + [""]


def reference() -> str:
    """The reference section of docs/scenario-files.md: one table per table of the format, every
    key with its type, unit, bounds and default, generated from the same tables as the schema."""
    s = json_schema()
    p = s["properties"]
    top = {k: v for k, v in p.items() if k != OLD_SETPOINTS}
    lines = [BEGIN, ""]
    lines += _md_table("Top level", top, intro="Every field of `quadarc.Scenario`, by its name.")
    lines += _md_table("[vehicle] and [model]", p["vehicle"]["properties"],
                       intro="As `quadarc.Vehicle(...)`; defaults: the QBall2. `[model]` is the vehicle the "
                             "controller believes, each missing key the vehicle's.")
    lines += _md_table("[x], [y], [z], [psi]: setpoints", p["z"]["properties"],
                       intro="As `quadarc.Channel(initial, changes)`; m for x, y, z, rad for psi.")
    for name, table in (("change", CHANGES), ("trigger", TRIGGERS), ("action", ACTIONS)):
        for form in s["$defs"][name]["oneOf"]:
            kind = form["properties"]["kind"]
            kinds = [kind["const"]] if "const" in kind else kind["enum"]
            also = f" (also read: `{kinds[1]}`, the old spelling)" if len(kinds) > 1 else ""
            props = {k: v for k, v in form["properties"].items() if k != "kind"}
            req = set(form["required"]) - {"kind"}
            for k in req:
                props[k] = {**props[k], "required": True}
            title = f'{name} `kind = "{kinds[0]}"`: quadarc.{form["title"]}'
            lines += _md_table(title, props, intro=form["description"] + also
                               + (f" Required: {', '.join(f'`{k}`' for k in sorted(req))}." if req else ""))
    lines += _md_table("[[events]]", s["$defs"]["event"]["properties"], intro="As `quadarc.Event(trigger, action, "
                                                                              "not_before)`.",
                       required=s["$defs"]["event"]["required"])
    ctl = p["controller_params"]["properties"]
    controllers = _controller_keys()
    for c in CONTROLLERS:
        lines += _md_table(f"[controller_params] of controller = \"{c}\"", {k: ctl[k] for k in controllers[c]},
                           intro=f"Overrides of `quadarc.{c}_defaults()` (the core's tables).")
    sens = p["sensing"]["properties"]
    lines += _md_table("[sensing]", sens, intro="Present: QBall2-like sensing with these overrides "
                                                "(`quadarc.sensing_defaults()`); absent: ideal measurements.")
    lines += _md_table("[sensing.estimator]", sens["estimator"]["anyOf"][1]["properties"],
                       intro="The translational estimator's parameters (`quadarc.estimator_defaults()`).")
    lines += _md_table("[rotor_lag]", p["rotor_lag"]["properties"],
                       intro="Present: rotor dynamics with these overrides (`quadarc.rotor_lag_defaults()`).")
    lines += _md_table("[ground_effect]", p["ground_effect"]["properties"],
                       intro="Present: ground effect, T_IGE/T_OGE = 1/(1 − (R/4z)²) for each rotor at its own "
                             "hub's height z above the floor, R its radius (`[vehicle]` `rotor_radius` and "
                             "`rotor_height`, or each rotor's `radius` and `z`: a vehicle without rotor radii is "
                             "refused), with these overrides (`quadarc.ground_effect_defaults()`, "
                             "docs/derivation.md §20); absent: none. Before run files of version 4, `rotor_radius` "
                             "and `rotor_height` were keys of this table: a scenario file that gives them here is "
                             "refused, naming where they went.")
    lines += _md_table("[drag]", p["drag"]["properties"],
                       intro="Present: parasitic drag and rotor H-force in RotorPy's form, against the wind, with these "
                             "overrides (`quadarc.drag_defaults()`, docs/derivation.md §20); absent: none.")
    w = p["wind"]["properties"]
    lines += _md_table("[wind]", w, intro="Present: wind on the vehicle (with drag, also in still air when `mean` is "
                                          "zero); absent: none.")
    lines += _md_table("[wind.dryden]", w["dryden"]["properties"], intro="Present: MIL-F-8785C turbulence.",
                       required=w["dryden"]["required"])
    lines += _md_table("[[wind.gusts]]", w["gusts"]["items"]["properties"],
                       intro=f"1-cosine gusts, at most {w['gusts']['maxItems']}.", required=w["gusts"]["items"]["required"])
    lines += _md_table("[limits]", p["limits"]["properties"],
                       intro="Overrides of the outcome limits (`quadarc.outcome_limits()`, docs/metrics.md).")
    lines += _md_table("base_args", p["base_args"]["properties"],
                       intro="With `base`: the builder's arguments (and controller parameters).")
    return "\n".join(lines).rstrip() + "\n"


BEGIN = "<!-- generated by quadarc.schema.reference(); edit the tables, not this text -->"
END = "<!-- end of the generated reference -->"


def _write_all(doc: Path) -> None:  # pragma: no cover - a maintainer's command
    """Write the shipped schema and the doc's reference section (between BEGIN and END)."""
    SHIPPED.write_text(schema_text(), encoding="utf-8")
    text = doc.read_text(encoding="utf-8")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    doc.write_text(head + reference() + END + tail, encoding="utf-8")
    print(f"wrote: {SHIPPED}\nwrote: {doc}")


if __name__ == "__main__":  # pragma: no cover
    # python -m quadarc.schema [docs/scenario-files.md]: regenerate both after a table changed.
    import sys

    _write_all(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/scenario-files.md"))
