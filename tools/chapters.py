#!/usr/bin/env python3
"""Execute the notebook chapters of the book with papermill.

Usage::

    python tools/chapters.py list
    python tools/chapters.py run [--only NAME] [--params FILE.yaml] [--output DIR]

``run`` without ``--output`` copies the book sources (``_config.yml``,
``_toc.yml``, ``book/`` and bibliography files) into a staging folder and
executes every notebook listed in the table of contents there, with the
working directory set to the notebook's staged folder and the parameter
``results_dir`` pointing at the top-level ``results/`` folder. The sources
are never written to. With ``--output DIR`` the selected chapters are run
into ``DIR`` instead: the executed notebook and the chapter's results go
there and neither the staging folder nor ``results/`` is touched.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import re
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
PARAMETERS_TAG = "parameters"
RESULTS_PARAM = "results_dir"
KERNEL_NAME = "python3"


class DriverError(Exception):
    """Error that stops the driver with a message and a non-zero exit."""


@dataclass(frozen=True)
class Chapter:
    """A chapter listed in the table of contents.

    Parameters
    ----------
    name : str
        File stem, used with ``--only`` (e.g. ``"model"``).
    docname : str
        Path relative to the book root without suffix (e.g. ``"book/model"``).
    path : pathlib.Path
        Source file.
    """

    name: str
    docname: str
    path: Path

    @property
    def is_notebook(self) -> bool:
        """bool: Whether the chapter is a Jupyter notebook."""
        return self.path.suffix == ".ipynb"


def _float_loader() -> type:
    """Build a YAML loader that also reads ``1e6``-style numbers as floats.

    Returns
    -------
    type
        Subclass of :class:`yaml.SafeLoader`.
    """

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(
            r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
            |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
            |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
            |[-+]?\.(?:inf|Inf|INF)
            |\.(?:nan|NaN|NAN))$""",
            re.X,
        ),
        list("-+0123456789."),
    )
    return Loader


def load_params(path: str | os.PathLike | None) -> dict:
    """Read user parameters from a YAML mapping.

    Parameters
    ----------
    path : str or os.PathLike or None
        YAML file; ``None`` gives no parameters.

    Returns
    -------
    dict
        Parameter names and values; floats stay floats, including ``1e6``.

    Raises
    ------
    DriverError
        If the file is missing, is not valid YAML or is not a mapping with
        string keys.
    """
    if path is None:
        return {}
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise DriverError(f"cannot read parameter file {path}: {exc}") from exc
    try:
        data = yaml.load(text, Loader=_float_loader())
    except yaml.YAMLError as exc:
        raise DriverError(f"parameter file {path} is not valid YAML: {exc}") from exc
    if data is None:
        return {}
    if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
        raise DriverError(
            f"parameter file {path} must be a YAML mapping of names to values"
        )
    return data


def _toc_entries(node) -> list[str]:
    """Collect the ``file`` / ``root`` entries of a table of contents node.

    Parameters
    ----------
    node : dict or list
        Part of the parsed ``_toc.yml``.

    Returns
    -------
    list of str
        Document names in reading order.
    """
    found: list[str] = []
    if isinstance(node, list):
        for item in node:
            found.extend(_toc_entries(item))
    elif isinstance(node, dict):
        for key in ("root", "file"):
            if isinstance(node.get(key), str):
                found.append(node[key])
        for key in ("parts", "chapters", "sections"):
            if key in node:
                found.extend(_toc_entries(node[key]))
    return found


def read_toc(toc: str | os.PathLike) -> list[Chapter]:
    """List the documents of a Jupyter Book table of contents.

    Parameters
    ----------
    toc : str or os.PathLike
        Path of ``_toc.yml``; documents are resolved relative to its folder.

    Returns
    -------
    list of Chapter
        Every document in reading order.

    Raises
    ------
    DriverError
        If the file cannot be read or a listed document does not exist.
    """
    toc = Path(toc)
    try:
        data = yaml.safe_load(toc.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise DriverError(f"cannot read table of contents {toc}: {exc}") from exc
    root = toc.parent
    chapters = []
    for docname in _toc_entries(data):
        candidates = [root / docname] if Path(docname).suffix else [
            root / f"{docname}{ext}" for ext in (".ipynb", ".md", ".rst")
        ]
        path = next((p for p in candidates if p.is_file()), None)
        if path is None:
            raise DriverError(f"{toc}: listed document {docname!r} not found")
        stem = str(Path(docname).with_suffix("")) if Path(docname).suffix else docname
        chapters.append(Chapter(name=path.stem, docname=stem, path=path))
    return chapters


def notebook_chapters(toc: str | os.PathLike, only: str | None = None) -> list[Chapter]:
    """Select the notebook chapters of a table of contents.

    Parameters
    ----------
    toc : str or os.PathLike
        Path of ``_toc.yml``.
    only : str, optional
        Chapter name (file stem) or document name to keep.

    Returns
    -------
    list of Chapter
        Notebook chapters in reading order.

    Raises
    ------
    DriverError
        If ``only`` names no notebook chapter.
    """
    chapters = [c for c in read_toc(toc) if c.is_notebook]
    if only is None:
        return chapters
    selected = [c for c in chapters if only in (c.name, c.docname)]
    if not selected:
        names = ", ".join(c.name for c in chapters) or "(none)"
        raise DriverError(f"no notebook chapter named {only!r}; chapters: {names}")
    return selected


def _parameters_cell(notebook: dict, path: Path) -> dict:
    """Return the cell tagged ``parameters`` of a notebook.

    Parameters
    ----------
    notebook : dict
        Notebook JSON.
    path : pathlib.Path
        Notebook path, for messages.

    Returns
    -------
    dict
        The tagged code cell.

    Raises
    ------
    DriverError
        If there is no such cell.
    """
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") == "code" and PARAMETERS_TAG in cell.get(
            "metadata", {}
        ).get("tags", []):
            return cell
    raise DriverError(f"{path}: no code cell tagged {PARAMETERS_TAG!r}")


def parameter_defaults(path: str | os.PathLike) -> dict:
    """Read the parameters a notebook accepts.

    The source of the cell tagged ``parameters`` is parsed with :mod:`ast`;
    each assignment target name is a parameter.

    Parameters
    ----------
    path : str or os.PathLike
        Notebook file.

    Returns
    -------
    dict
        Parameter name to default value (the literal, or ``None`` when the
        default is not a literal expression).

    Raises
    ------
    DriverError
        If the notebook has no parameters cell, the cell does not parse, or
        it does not define ``results_dir``.
    """
    path = Path(path)
    notebook = json.loads(path.read_text())
    cell = _parameters_cell(notebook, path)
    source = cell["source"]
    if isinstance(source, list):
        source = "".join(source)
    try:
        tree = ast.parse(source)
    except SyntaxError as exc:
        raise DriverError(f"{path}: parameters cell does not parse: {exc}") from exc
    defaults: dict = {}
    for stmt in tree.body:
        if isinstance(stmt, ast.Assign):
            targets, value = stmt.targets, stmt.value
        elif isinstance(stmt, ast.AnnAssign):
            targets, value = [stmt.target], stmt.value
        else:
            continue
        for target in targets:
            for node in ast.walk(target):
                if isinstance(node, ast.Name):
                    try:
                        defaults[node.id] = ast.literal_eval(value) if value else None
                    except ValueError:
                        defaults[node.id] = None
    if RESULTS_PARAM not in defaults:
        raise DriverError(f"{path}: parameters cell does not define {RESULTS_PARAM!r}")
    return defaults


def check_params(chapter: Chapter, params: dict) -> dict:
    """Validate user parameters against a chapter's parameters cell.

    Parameters
    ----------
    chapter : Chapter
        Notebook chapter.
    params : dict
        User parameters.

    Returns
    -------
    dict
        The parameters, with integers given for float defaults turned into
        floats.

    Raises
    ------
    DriverError
        If a name is not a parameter of the chapter (the message names it and
        lists the valid names) or if ``results_dir`` is given, which the
        driver sets itself.
    """
    defaults = parameter_defaults(chapter.path)
    valid = sorted(defaults)
    unknown = [name for name in params if name not in defaults]
    if unknown:
        raise DriverError(
            f"unknown parameter{'s' if len(unknown) > 1 else ''} "
            f"{', '.join(repr(u) for u in unknown)} for chapter {chapter.name}; "
            f"valid parameters: {', '.join(valid)}"
        )
    if RESULTS_PARAM in params:
        raise DriverError(
            f"{RESULTS_PARAM!r} is set by the driver; use --output DIR instead"
        )
    checked = {}
    for name, value in params.items():
        if (
            isinstance(defaults[name], float)
            and isinstance(value, int)
            and not isinstance(value, bool)
        ):
            value = float(value)
        checked[name] = value
    return checked


def stage_book(book_root: Path, staging: Path) -> Path:
    """Copy the book sources into a staging folder.

    Parameters
    ----------
    book_root : pathlib.Path
        Folder holding ``_config.yml`` and ``_toc.yml``.
    staging : pathlib.Path
        Destination; emptied first.

    Returns
    -------
    pathlib.Path
        The staging folder.
    """
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    ignore = shutil.ignore_patterns("_build", ".ipynb_checkpoints", "__pycache__")
    for name in ("_config.yml", "_toc.yml"):
        if (book_root / name).is_file():
            shutil.copy2(book_root / name, staging / name)
    for name in ("book",):
        if (book_root / name).is_dir():
            shutil.copytree(book_root / name, staging / name, ignore=ignore)
    config_path = book_root / "_config.yml"
    config = yaml.safe_load(config_path.read_text()) if config_path.is_file() else {}
    for bib in (config or {}).get("bibtex_bibfiles", []) or []:
        src = book_root / bib
        if src.is_file() and not (staging / bib).exists():
            (staging / bib).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, staging / bib)
    for chapter in read_toc(book_root / "_toc.yml"):
        rel = chapter.path.relative_to(book_root)
        if not (staging / rel).exists():
            (staging / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(chapter.path, staging / rel)
    return staging


def _kernel_dir() -> tempfile.TemporaryDirectory:
    """Create a kernelspec ``python3`` that runs this interpreter.

    Returns
    -------
    tempfile.TemporaryDirectory
        Folder to prepend to ``JUPYTER_PATH``; it holds
        ``kernels/python3/kernel.json``.
    """
    tmp = tempfile.TemporaryDirectory(prefix="trackdeg-kernel-")
    spec_dir = Path(tmp.name) / "kernels" / KERNEL_NAME
    spec_dir.mkdir(parents=True)
    spec = {
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "Python 3 (trackdeg)",
        "language": "python",
    }
    (spec_dir / "kernel.json").write_text(json.dumps(spec))
    return tmp


def _hide_injected_cell(path: Path) -> None:
    """Tag the cell papermill injected so the book does not show it.

    Parameters
    ----------
    path : pathlib.Path
        Executed notebook.
    """
    notebook = json.loads(path.read_text())
    for cell in notebook.get("cells", []):
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        if "injected-parameters" in tags and "remove-cell" not in tags:
            tags.append("remove-cell")
    path.write_text(json.dumps(notebook, indent=1, ensure_ascii=False) + "\n")


def execute_chapter(
    chapter: Chapter,
    output_notebook: Path,
    cwd: Path,
    parameters: dict,
    timeout: int | None = None,
) -> float:
    """Execute one notebook chapter with papermill.

    Parameters
    ----------
    chapter : Chapter
        Chapter to run; its source file is only read.
    output_notebook : pathlib.Path
        Where the executed notebook is written.
    cwd : pathlib.Path
        Working directory of the kernel.
    parameters : dict
        Parameters injected after the ``parameters`` cell.
    timeout : int, optional
        Per-cell timeout in seconds.

    Returns
    -------
    float
        Run time in seconds.

    Raises
    ------
    DriverError
        If a cell raises; the message names the chapter.
    """
    import papermill
    from papermill.exceptions import PapermillExecutionError

    output_notebook.parent.mkdir(parents=True, exist_ok=True)
    cwd.mkdir(parents=True, exist_ok=True)
    kernels = _kernel_dir()
    old_path = os.environ.get("JUPYTER_PATH")
    os.environ["JUPYTER_PATH"] = os.pathsep.join(
        p for p in (kernels.name, old_path) if p
    )
    start = time.perf_counter()
    try:
        papermill.execute_notebook(
            str(chapter.path),
            str(output_notebook),
            parameters=parameters,
            kernel_name=KERNEL_NAME,
            cwd=str(cwd),
            progress_bar=False,
            log_output=False,
            execution_timeout=timeout,
        )
    except PapermillExecutionError as exc:
        raise DriverError(
            f"chapter {chapter.name} failed: {exc.ename}: {exc.evalue} "
            f"(cell {exc.exec_count}; executed notebook: {output_notebook})"
        ) from exc
    finally:
        if old_path is None:
            os.environ.pop("JUPYTER_PATH", None)
        else:
            os.environ["JUPYTER_PATH"] = old_path
        kernels.cleanup()
    return time.perf_counter() - start


def run(
    toc: str | os.PathLike = ROOT / "_toc.yml",
    only: str | None = None,
    params_file: str | os.PathLike | None = None,
    output: str | os.PathLike | None = None,
    staging: str | os.PathLike | None = None,
    results: str | os.PathLike | None = None,
    timeout: int | None = None,
    log=print,
) -> dict[str, float]:
    """Execute the notebook chapters of a book.

    Parameters
    ----------
    toc : str or os.PathLike
        Table of contents; its folder is the book root.
    only : str, optional
        Run just this chapter.
    params_file : str or os.PathLike, optional
        YAML mapping of parameters injected into every selected chapter.
    output : str or os.PathLike, optional
        Folder for a user run: executed notebooks and results go there and
        ``results_dir`` points to it.
    staging : str or os.PathLike, optional
        Staging copy of the book for the reference run; defaults to
        ``<root>/_build/executed``.
    results : str or os.PathLike, optional
        Reference results folder; defaults to ``<root>/results``.
    timeout : int, optional
        Per-cell timeout in seconds.
    log : callable
        Receives progress messages.

    Returns
    -------
    dict
        Chapter name to run time in seconds.

    Raises
    ------
    DriverError
        On unknown parameters (before anything runs) or a failing cell.
    """
    toc = Path(toc).resolve()
    book_root = toc.parent
    chapters = notebook_chapters(toc, only)
    user_params = load_params(params_file)
    checked = {c.name: check_params(c, user_params) for c in chapters}

    if output is not None:
        out_dir = Path(output).resolve()
        out_dir.mkdir(parents=True, exist_ok=True)
        jobs = [(c, out_dir / c.path.name, out_dir, out_dir) for c in chapters]
    else:
        stage = Path(staging or book_root / "_build" / "executed").resolve()
        results_dir = Path(results or book_root / "results").resolve()
        if only is None or not stage.exists():
            stage_book(book_root, stage)
        results_dir.mkdir(parents=True, exist_ok=True)
        jobs = []
        for c in chapters:
            rel = c.path.relative_to(book_root)
            jobs.append((c, stage / rel, (stage / rel).parent, results_dir))

    times: dict[str, float] = {}
    for chapter, out_nb, cwd, results_dir in jobs:
        params = dict(checked[chapter.name], **{RESULTS_PARAM: str(results_dir)})
        log(f"chapter {chapter.name}: running")
        times[chapter.name] = execute_chapter(chapter, out_nb, cwd, params, timeout)
        if output is None:
            _hide_injected_cell(out_nb)
        log(f"chapter {chapter.name}: ok in {times[chapter.name]:.1f} s -> {out_nb}")
    if times:
        log(f"{len(times)} chapter(s) in {sum(times.values()):.1f} s")
    return times


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point.

    Parameters
    ----------
    argv : list of str, optional
        Arguments; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, 1 on a driver error, 2 on bad usage.
    """
    parser = argparse.ArgumentParser(
        prog="chapters.py", description="Execute the book's notebook chapters."
    )
    parser.add_argument(
        "--toc", default=str(ROOT / "_toc.yml"), help="table of contents (_toc.yml)"
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list notebook chapters and their parameters")
    run_p = sub.add_parser("run", help="execute chapters with papermill")
    run_p.add_argument("--only", metavar="NAME", help="run only this chapter")
    run_p.add_argument(
        "--params", metavar="FILE.yaml", help="YAML mapping of chapter parameters"
    )
    run_p.add_argument(
        "--output",
        metavar="DIR",
        help="write the executed notebook and results here instead of the book",
    )
    run_p.add_argument("--staging", metavar="DIR", help=argparse.SUPPRESS)
    run_p.add_argument("--results", metavar="DIR", help=argparse.SUPPRESS)
    run_p.add_argument(
        "--timeout", type=int, default=None, help="per-cell timeout in seconds"
    )
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            for chapter in notebook_chapters(args.toc):
                names = ", ".join(sorted(parameter_defaults(chapter.path)))
                print(f"{chapter.name}: {names}")
            return 0
        run(
            toc=args.toc,
            only=args.only,
            params_file=args.params,
            output=args.output,
            staging=args.staging,
            results=args.results,
            timeout=args.timeout,
            log=lambda msg: print(msg, flush=True),
        )
    except DriverError as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
