"""A chapter's parameters: read from the notebook (papermill) and a user's YAML, checked before any work.

Part of the chapter driver (``tools/chapters.py``): every refusal is a :class:`DriverError` with one line
that names the parameter and what it may be.
"""

import ast
import json
import math
import os
import re
import tempfile
from pathlib import Path

import yaml

RESULTS_PARAM, OVERRIDES_PARAM = "results_dir", "overrides"


class DriverError(Exception):
    """Error that stops the driver with a message and exit status 1."""


def _literal(text: str):
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return None


def normalised(path: Path):
    """The notebook at ``path`` as nbformat 4.5 with a unique id on every cell (a NotebookNode).

    The book's notebooks may lack cell ids (or, merged, repeat one); nbformat then warns, to the
    student's terminal, that this "will become a hard error". A missing or repeated id becomes
    ``<stem>-<cell number>``, stable from run to run.
    """
    import nbformat
    data = json.loads(Path(path).read_text(encoding="utf-8"))
    data["nbformat"], data["nbformat_minor"] = 4, max(5, data.get("nbformat_minor", 0))
    seen = set()
    for number, cell in enumerate(data.get("cells", [])):
        ident = cell.get("id")
        if not isinstance(ident, str) or not re.fullmatch(r"[A-Za-z0-9_-]{1,64}", ident) or ident in seen:
            ident = f"{Path(path).stem}-{number}"
        seen.add(ident)
        cell["id"] = ident
    return nbformat.from_dict(data)


def _inspect(path: Path) -> dict:
    import papermill
    try:
        with tempfile.TemporaryDirectory(prefix="trackdeg-inspect-") as tmp:  # its ids normalised: no warning
            copy = Path(tmp) / Path(path).name
            copy.write_text(json.dumps(normalised(path)), encoding="utf-8")
            return papermill.inspect_notebook(str(copy))
    except Exception as exc:
        raise DriverError(f"{path}: cannot read its parameters: {exc}") from exc


def parameter_defaults(path: Path) -> dict:
    """The parameters of a notebook's ``parameters`` cell and their defaults (papermill; no literal: None)."""
    defaults = {k: _literal(v["default"]) for k, v in _inspect(path).items()}
    if RESULTS_PARAM not in defaults:
        raise DriverError(f"{path}: its parameters cell does not define {RESULTS_PARAM!r}")
    return defaults


class _Loader(yaml.SafeLoader):
    """Safe YAML loader that reads ``1e6`` as a float and refuses a key given twice."""
    def construct_mapping(self, node, deep=False):
        keys = [self.construct_object(k, deep=deep) for k, _ in node.value]
        twice = sorted({str(k) for k in keys if keys.count(k) > 1})
        if twice:
            raise DriverError(f"parameter(s) given twice: {', '.join(twice)} (line {node.start_mark.line + 1})")
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver("tag:yaml.org,2002:float", re.compile(
    r"^[-+]?(?:[0-9][0-9_]*\.?[0-9_]*|\.[0-9_]+)[eE][-+]?[0-9]+$"), list("-+0123456789."))


def load_params(path: str | os.PathLike | None) -> dict:
    """Read user parameters from a YAML mapping (``None``: no parameters)."""
    if not path:
        return {}
    try:
        data = yaml.load(Path(path).read_text(), Loader=_Loader)
    except OSError as exc:
        raise DriverError(f"cannot read parameter file {path}: {exc}") from exc
    except yaml.YAMLError as exc:  # one line: the problem and where
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise DriverError(f"cannot read parameter file {path}: {getattr(exc, 'problem', None) or exc}{where}"
                          .replace("\n", " ")) from exc
    if not isinstance(data or {}, dict) or not all(isinstance(k, str) for k in data or {}):
        raise DriverError(f"parameter file {path} must be a YAML mapping of names to values")
    return data or {}


def _coerce(name: str, value, default):
    """``value`` checked against the type of ``default``; ints become floats where floats are meant."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if default is None or type(value) is type(default):
        return value
    if isinstance(default, float) and number:
        return float(value)
    if isinstance(default, int) and not isinstance(default, bool) and number and float(value).is_integer():
        return int(value)
    hint = " (quote it: YAML reads an unquoted 60E1 as the number 600.0)" if isinstance(default, str) else ""
    raise DriverError(f"{name} must be a {type(default).__name__} like {default!r}; got {value!r}{hint}")


def check_params(chapter, params: dict) -> dict:
    """Validate user parameters (Track/Wheel fields are folded into ``overrides``); a refusal names the valid ones."""
    import trackdeg as td
    defaults = parameter_defaults(chapter.path)
    if RESULTS_PARAM in params:
        raise DriverError(f"{RESULTS_PARAM!r} is set by the driver; give the output folder (OUT) instead")
    nominal = td.parameters_dict(td.NOMINAL_TRACK, td.NOMINAL_WHEEL)
    fields = sorted(nominal) if OVERRIDES_PARAM in defaults else []
    unknown = [k for k in params if k not in defaults and k not in fields]
    if unknown:
        raise DriverError(f"unknown parameter(s) {', '.join(map(repr, unknown))} for chapter {chapter.name}; "
                          f"valid parameters: {', '.join(sorted(set(defaults) - {RESULTS_PARAM}) + fields)}")
    checked = {k: _coerce(k, v, defaults[k]) for k, v in params.items() if k in defaults}
    folded = {k: v for k, v in params.items() if k not in defaults}
    if folded or OVERRIDES_PARAM in checked:
        given = checked.get(OVERRIDES_PARAM) or {}
        if set(given) & set(folded):
            raise DriverError(f"parameter(s) given twice (at top level and in {OVERRIDES_PARAM}): "
                              f"{', '.join(sorted(set(given) & set(folded)))}")
        overrides = {**defaults[OVERRIDES_PARAM], **given, **folded}
        bad = sorted(set(overrides) - set(fields))
        if bad:
            raise DriverError(f"unknown track/wheel field(s) {', '.join(map(repr, bad))}; valid: {', '.join(fields)}")
        try:  # the package's validation: numbers and numeric strings stored as float, by name and range
            checked[OVERRIDES_PARAM] = {k: td.check_parameter(k, v) for k, v in overrides.items()}
            td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **checked[OVERRIDES_PARAM])
        except (TypeError, ValueError) as exc:
            raise DriverError(f"chapter {chapter.name}: {exc}") from exc
    check_knobs(chapter, checked, defaults)
    return checked


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_knob(name: str, value, default, about: str):
    """One knob's value (a list's items one by one) against what every knob of the book is; returns it."""
    if isinstance(value, list):
        if isinstance(default, list) and default and not value:
            raise DriverError(f"{name} is an empty list; give at least one value like {default!r}{about}")
        like = default[0] if isinstance(default, list) and len({type(d) for d in default}) == 1 else None
        return [_check_knob(f"{name}[{i}]", v, like, about) for i, v in enumerate(value)]
    if _is_number(default) and not _is_number(value):
        raise DriverError(f"{name} must be a number like {default!r}; got {value!r}{about}")
    if isinstance(default, str) and not isinstance(value, str):
        raise DriverError(f"{name} must be a string like {default!r}; got {value!r}{about}")
    if name == "beam":
        import trackdeg.rail
        try:
            return trackdeg.rail.check_beam(value)
        except ValueError as exc:
            raise DriverError(f"{exc}{about}") from None
    if isinstance(default, str):
        _check_names(name, value, default, about)
    if not _is_number(value):
        return value
    if not math.isfinite(value):
        raise DriverError(f"{name} = {value!r} must be a finite number{about}")
    if isinstance(default, int) and "seed" not in name:
        low, bound = 1, ">= 1 (a count)"
    elif "step" in name or default is None:
        low, bound = math.ulp(0.0), "> 0"
    else:
        low, bound = 0, ">= 0"
    if value < low:
        raise DriverError(f"{name} = {value!r} is out of range: it must be {bound}{about}")
    return value


def _check_names(name: str, value: str, default: str, about: str) -> None:
    """A knob naming rail profiles or Track/Wheel fields (as its default does) names only valid ones."""
    import trackdeg as td
    for kind, valid in (("rail profile", td.RAIL_PROFILES), ("Track/Wheel field", td.PARAMETERS)):
        words = [default] if kind == "rail profile" else default.split()
        given = [value] if kind == "rail profile" else value.split()
        if words and all(w in valid for w in words):
            bad = [g for g in given if g not in valid]
            if bad:
                raise DriverError(f"{name}: {', '.join(map(repr, bad))} is not a {kind}; valid: "
                                  f"{', '.join(sorted(valid))}{about}")


def _grid_calls(path: Path) -> list[dict]:
    """The knobs (name -> argument) of every ``td.stepped_values`` call of a notebook whose arguments are
    names or literals: the grids a chapter builds, checked before it runs."""
    calls = []
    for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
        if cell["cell_type"] != "code":
            continue
        lines = "".join(cell["source"]).splitlines()
        try:
            tree = ast.parse("\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in lines))
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "stepped_values" and not node.args
                    and all(isinstance(k.value, (ast.Name, ast.Constant)) and k.arg for k in node.keywords)):
                calls.append({k.arg: k.value for k in node.keywords})
    return calls


def check_knobs(chapter, checked: dict, defaults: dict) -> None:
    """Refuse, before any work, a chapter knob the chapter cannot use, naming it and its valid range.

    Every number is finite; counts (integer knobs, but seeds) >= 1, other numbers >= 0, steps > 0;
    list items like the default's; ``beam`` a beam theory; and every grid the notebook builds with
    ``td.stepped_values`` from its knobs is built here first (a step of 0, a start above the stop).
    """
    import trackdeg as td
    helps = {k: v.get("help", "") for k, v in _inspect(chapter.path).items()}
    for name, value in checked.items():
        if name != OVERRIDES_PARAM:
            about = f" ({helps[name]})" if helps.get(name) else ""
            checked[name] = _check_knob(name, value, defaults[name], about)
    knobs = {**defaults, **checked}
    for low in (k for k in checked if "_min" in k):  # a range given by its ends: the lower end first
        high = low.replace("_min", "_max")
        if _is_number(knobs.get(low)) and _is_number(knobs.get(high)) and knobs[low] > knobs[high]:
            raise DriverError(f"{low} = {knobs[low]!r} is above {high} = {knobs[high]!r}: "
                              f"give {low} <= {high}")
    for call in _grid_calls(chapter.path):
        if not any(isinstance(v, ast.Name) and v.id in checked for v in call.values()):
            continue
        kwargs = {k: knobs.get(v.id) if isinstance(v, ast.Name) else v.value for k, v in call.items()}
        if any(isinstance(v, ast.Name) and v.id not in knobs for v in call.values()):
            continue
        try:
            td.stepped_values(**kwargs)
        except (TypeError, ValueError) as exc:
            raise DriverError(f"chapter {chapter.name}: {exc}") from None


def _shown(value, name: str | None = None) -> str:
    """A parameter's value as a reader reads it: a Track/Wheel field in its display unit, a knob as given."""
    import trackdeg as td
    if name in td.PARAMETERS and _is_number(value):
        info = td.PARAMETERS[name]
        unit = info.display_units or info.units
        return f"{info.display(value):.4g}" + ("" if unit in ("1", "–", "") else f" {unit}")
    if isinstance(value, float):
        return f"{value:g}"
    return "derived" if value is None else str(value)


def changes(chapter, checked: dict) -> list[tuple[str, str, str]]:
    """(parameter, value of this run, value of the book) of every parameter a rerun changes.

    A Track/Wheel field is named by its symbol (MyST math) and shown in its display unit; the
    book's value is the notebook's override, else the nominal track's. A chapter knob is named as
    in the parameters cell.
    """
    import trackdeg as td
    defaults = parameter_defaults(chapter.path)
    nominal = td.parameters_dict(td.NOMINAL_TRACK, td.NOMINAL_WHEEL)
    book_fields = {**nominal, **(defaults.get(OVERRIDES_PARAM) or {})}
    rows = []
    for name, value in (checked.get(OVERRIDES_PARAM) or {}).items():
        if value != book_fields.get(name):
            rows.append((f"${td.PARAMETERS[name].symbol}$", _shown(value, name), _shown(book_fields.get(name), name)))
    for name, value in checked.items():
        if name not in (OVERRIDES_PARAM, RESULTS_PARAM) and value != defaults.get(name):
            rows.append((f"`{name}`", _shown(value), _shown(defaults.get(name))))
    return rows


def banner(rows: list[tuple[str, str, str]]) -> str:
    """The box at the top of a rerun's page: what this run changed against the book (MyST markdown)."""
    if rows:
        listed = "; ".join(f"{name} = {value} (book: {book})" for name, value, book in rows)
        text = (f"This page was run with: {listed}. Every number, figure and verdict below is computed "
                "with these values: where the page compares with the paper, it compares this track with "
                "the paper's, not the model with the paper.")
    else:
        text = "This page was rerun with the book's own parameters."
    return f"```{{admonition}} Not the book's page: a rerun\n:class: important\n{text}\n```\n"
