"""Scene data as TOML text: the inverse of reading a scene file, for scenes built or changed in code.

A results file keeps the scene it ran as TOML (``/scene``); a scene changed by ``Scene.replace`` or a
sweep case no longer matches the file it was read from, so its text is written anew from its values
(:func:`scene_toml`). Only what scenes hold is supported: numbers, booleans, strings, lists of those,
tables, one level of sub-tables (``[solid.stretch_law]``) and of arrays of tables (``[[light.sources]]``).
"""

from __future__ import annotations

import dataclasses

from .resolution import RESOLUTION_LEVELS


def toml_value(value) -> str:
    """One value in TOML syntax."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML form for {value!r}")  # a scene holds only these (a programming error)


def _table_array(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def dict_toml(data: dict) -> str:
    """A scene dict (values, tables of values, one level of sub-tables or arrays of tables) as TOML text;
    None values are left out (a field not set)."""
    lines = [f"{k} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, dict) and v is not None]
    for table, content in data.items():
        if not isinstance(content, dict):
            continue
        lines += ["", f"[{table}]"] + [f"{k} = {toml_value(v)}" for k, v in content.items()
                                       if not isinstance(v, dict) and not _table_array(v) and v is not None]
        for sub, inner in content.items():
            for item in inner if _table_array(inner) else [inner] if isinstance(inner, dict) else []:
                header = f"[[{table}.{sub}]]" if _table_array(inner) else f"[{table}.{sub}]"
                lines += ["", header] + [f"{k} = {toml_value(v)}" for k, v in item.items() if v is not None]
    return "\n".join(lines) + "\n"


def scene_toml(scene) -> str:
    """The scene's own TOML text if it still describes the scene, else TOML written from its values
    (every field; a physics table only when that physics is on)."""
    from .scene import loads_scene

    if scene.source:
        try:
            if dataclasses.replace(loads_scene(scene.source), source="") == dataclasses.replace(scene, source=""):
                return scene.source
        except ValueError:  # a source that no longer reads (e.g. a newer field's rules): write it anew
            pass
    return dict_toml(_changed(scene))


def _changed(section) -> dict:
    """The fields of a scene (or a table of it) that differ from their defaults, tables as dicts; a
    physics table that is on is kept even when all its fields are defaults (it switches the physics
    on). Only changed fields: several fields may be given only together with others (a field not used
    by a law's kind, vtk_subdivision without vtk)."""
    out = {}
    # a [mesh] at a named level is written against that level's values: a field set back to its
    # default beside the level must be written, or reading the file would give the level's value
    level_values = RESOLUTION_LEVELS.get(getattr(section, "level", None), {})
    for f in dataclasses.fields(section):
        value = getattr(section, f.name)
        if f.name == "source":
            continue
        if dataclasses.is_dataclass(value):
            out[f.name] = _changed(value)
            continue
        if isinstance(value, tuple) and value and all(dataclasses.is_dataclass(v) for v in value):
            out[f.name] = [_changed(v) for v in value]  # an array of tables ([[light.sources]])
            continue
        default = (f.default if f.default is not dataclasses.MISSING
                   else f.default_factory() if f.default_factory is not dataclasses.MISSING else None)
        default = level_values.get(f.name, default)
        if value != default:
            out[f.name] = list(value) if isinstance(value, tuple) else value
    return out
