#!/usr/bin/env python3
"""Execute the book's notebook chapters with papermill, and rerun one with a user's parameters, rendered.

``rules`` (make rules, for the Makefile), ``stage`` and ``run NAME`` (the book's build), ``set-repository URL``,
``rerun NAME [--params FILE.yaml] [--output DIR]`` (or CHAPTER_NAME/CHAPTER_PARAMS/CHAPTER_OUT from ``make
chapter``, without a shell): the executed notebook, its NetCDF results, an HTML page and the figures as PNG
and SVG, or nothing if refused.
"""

import argparse
import base64
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the driver's own module of parameter checks
from chapter_params import (  # noqa: E402, F401 (the tests reach them through the driver)
    OVERRIDES_PARAM,
    RESULTS_PARAM,
    DriverError,
    banner,
    changes,
    check_params,
    load_params,
    normalised,
    parameter_defaults,
)

ROOT = Path(__file__).resolve().parent.parent
TOC, STAGE, RESULTS = ROOT / "_toc.yml", ROOT / "_build" / "executed", ROOT / "results"
KERNEL = "trackdeg"
PROTECTED = ("book", "trackdeg", "tests", "tools", "benchmarks", ".ci", ".git", ".venv", "results", "_build")
"""Folders of the project a rerun may not write into, hold or lie in (sources, results, the build)."""


@dataclasses.dataclass(frozen=True)
class Chapter:
    """A notebook chapter of the table of contents: ``name`` (file stem), ``docname``, ``path``."""
    name: str
    docname: str
    path: Path


def read_toc(toc: Path = TOC) -> list[Chapter]:
    """Every notebook of a Jupyter Book table of contents in reading order (read by sphinx-external-toc)."""
    from sphinx_external_toc.parsing import parse_toc_yaml
    try:
        site = parse_toc_yaml(Path(toc))
    except Exception as exc:  # its parser raises several types
        raise DriverError(f"cannot read table of contents {toc}: {exc}") from exc
    paths = {doc: Path(toc).parent / f"{doc}.ipynb" for doc in site}
    return [Chapter(Path(doc).name, doc, path) for doc, path in paths.items() if path.is_file()]


def find_chapter(name: str, toc: Path = TOC) -> Chapter:
    """The chapter called ``name`` (file stem or docname); any other name is refused, naming the chapters."""
    chapters = read_toc(toc)
    found = [c for c in chapters if name in (c.name, c.docname)]
    if found:
        return found[0]
    raise DriverError(f"no notebook chapter named {name!r}; chapters: {', '.join(c.name for c in chapters)}")


def execute(chapter: Chapter, output: Path, cwd: Path, parameters: dict, svg: bool = False,
            cell_timeout: int | None = None) -> float:
    """Execute ``chapter`` into ``output`` (else ``<name>.failed.ipynb``) over IPC, not TCP; seconds.

    ``cell_timeout`` [s] bounds each cell (default: none, a chapter's sweep may take minutes).
    """
    import papermill
    import traitlets
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from papermill.exceptions import PapermillExecutionError
    tmp = tempfile.TemporaryDirectory(prefix="trackdeg-kernel-")  # IPC sockets and a fresh IPython profile

    class IPCKernelManager(AsyncKernelManager):
        transport, ip = traitlets.Unicode("ipc"), traitlets.Unicode(os.path.join(tmp.name, "kernel"))

    (Path(tmp.name) / "profile_default").mkdir()
    (Path(tmp.name) / "profile_default/ipython_kernel_config.py").write_text(
        f"c.InlineBackend.figure_formats = {({'png', 'svg'} if svg else {'png'})!r}\n")
    kernel = KERNEL if KERNEL in KernelSpecManager().find_kernel_specs() else "python3"
    output.parent.mkdir(parents=True, exist_ok=True)
    partial, saved = output.with_suffix(".partial.ipynb"), os.environ.get("IPYTHONDIR")
    os.environ["IPYTHONDIR"] = tmp.name
    start = time.perf_counter()
    try:
        papermill.execute_notebook(normalised(chapter.path), str(partial), parameters=parameters, kernel_name=kernel,
                                   cwd=str(cwd), progress_bar=False, kernel_manager_class=IPCKernelManager,
                                   execution_timeout=cell_timeout)
    except PapermillExecutionError as exc:
        failed = output.with_name(f"{chapter.name}.failed.ipynb")
        os.replace(partial, failed)
        raise DriverError(f"chapter {chapter.name} failed: {exc.ename}: {exc.evalue} "
                          f"(cell {exc.exec_count}; executed notebook: {failed})") from exc
    finally:
        os.environ.pop("IPYTHONDIR") if saved is None else os.environ.update(IPYTHONDIR=saved)
        tmp.cleanup()
    nb = json.loads(partial.read_text())  # papermill's injected cell holds this machine's paths: not for the page
    nb["metadata"].get("papermill", {}).update(input_path=chapter.path.name, output_path=output.name)  # not the node
    for cell in nb["cells"]:
        tags = cell.get("metadata", {}).get("tags", [])
        tags += ["remove-cell"] if "injected-parameters" in tags else []
    partial.write_text(json.dumps(nb, indent=1))
    os.replace(partial, output)
    return time.perf_counter() - start


def repository_url(root: Path = ROOT) -> str:
    """The repository's public URL: ``REPOSITORY_URL``, else ``repository.url`` of _config.yml, else git's origin."""
    config = yaml.safe_load((root / "_config.yml").read_text()) or {}
    url = os.environ.get("REPOSITORY_URL") or (config.get("repository") or {}).get("url") or ""
    if not url:
        git = subprocess.run(["git", "-C", str(root), "remote", "get-url", "origin"], capture_output=True, text=True)
        url = re.sub(r"^git@([^:]+):", r"https://\1/", git.stdout.strip()) if git.returncode == 0 else ""
    return re.sub(r"\.git$", "", url) if url.startswith("https://") else ""


def set_repository(url: str, root: Path = ROOT) -> None:
    """Write the repository URL into _config.yml and into the install cell of every notebook of the book."""
    config = root / "_config.yml"
    config.write_text(re.sub(r"(?m)^(repository:\n  url: ).*$", rf"\g<1>{json.dumps(url)}", config.read_text()))
    for path in sorted((root / "book").glob("*.ipynb")):
        path.write_text(re.sub(r'(_repository = )\\"[^"\\]*\\"', rf'\1\\"{url}\\"', path.read_text()))


LAUNCH_HOSTS = ("https://github.com/", "https://gitlab.com/", "https://bitbucket.org/")
"""Hosts whose repositories the book theme can build launch buttons for."""


def book_config(root: Path = ROOT, launch: bool = True) -> dict:
    """The book's _config.yml with the repository URL; launch buttons only for a repository of LAUNCH_HOSTS.

    The theme cannot draw launch buttons without such a repository (it fails the build), so they are
    left out rather than drawn broken; a rerun's page (``launch=False``) shows the user's numbers,
    which no launch button would open.
    """
    config = yaml.safe_load((root / "_config.yml").read_text())
    config.setdefault("repository", {})["url"] = url = repository_url(root)
    if not (url.startswith(LAUNCH_HOSTS) and launch):
        config.pop("launch_buttons", None)
    return config


def stage(root: Path = ROOT, staging: Path = STAGE) -> None:
    """Copy the book's configuration (with the repository URL) and non-notebook pages into ``staging``."""
    pages = [p.relative_to(root) for p in (root / "book").rglob("*")
             if p.is_file() and p.suffix != ".ipynb" and ".ipynb_checkpoints" not in p.parts]
    for name in [Path("_toc.yml"), *pages]:
        (staging / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / name, staging / name)
    (staging / "_config.yml").write_text(yaml.safe_dump(book_config(root), sort_keys=False))


def run(name: str, toc: Path = TOC, staging: Path = STAGE, results: Path = RESULTS, log=print) -> float:
    """Execute one chapter of the book into the staging folder, its results into ``results``; seconds."""
    chapter = find_chapter(name, toc)
    executed = staging / chapter.path.relative_to(Path(toc).parent)
    log(f"chapter {chapter.name}: running")
    results.mkdir(parents=True, exist_ok=True)
    seconds = execute(chapter, executed, executed.parent, {RESULTS_PARAM: str(results.resolve())})
    log(f"chapter {chapter.name}: ok in {seconds:.1f} s -> {executed}")
    return seconds


def check_output(out: Path, root: Path = ROOT) -> Path:
    """Refuse an output folder that is, holds or lies in a source or results folder of the project."""
    out = out.resolve()
    for name in PROTECTED:
        folder = (root / name).resolve()
        if out == folder or folder in out.parents or out in folder.parents:
            raise DriverError(f"output folder {out} is or contains the project's {name}/ folder; "
                              f"choose another one (default runs/<chapter>)")
    if out.exists() and not out.is_dir():
        raise DriverError(f"output {out} exists and is not a folder")
    return out


def _slug(text: str, words: int = 6) -> str:
    """A file-name part from a heading: "Why the stiff subgrade has peaks" -> ``why-the-stiff-subgrade-has-peaks``."""
    text = re.sub(r"\$[^$]*\$|\{[^}]*\}`[^`]*`|[`*_]", " ", text)
    return "-".join(re.findall(r"[a-z0-9]+", text.lower())[:words]) or "figure"


def figure_names(cells: list[dict]) -> list[tuple[dict, str]]:
    """(output data, file name) of every figure of an executed notebook, named by what it shows.

    A figure titled with the paper's figure number ("Fig 3: nominal track", read from the text of
    its SVG) is ``paper-fig3-nominal-track``; any other takes the heading of the section it is in. A name already given
    gets ``-2``, ``-3``, ... in the order of the page.
    """
    heading, used, named = "figure", {}, []
    for cell in cells:
        source = "".join(cell.get("source", ""))
        if cell.get("cell_type") == "markdown":
            found = re.findall(r"(?m)^#{1,4}\s+(.+)$", re.sub(r"```.*?```", "", source, flags=re.S))
            heading = _slug(found[-1]) if found else heading
            continue
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            if not {"image/png", "image/svg+xml"} & set(data):
                continue
            svg = data.get("image/svg+xml", "")
            paper = re.search(r"<!-- \$?Figs? (\d+)[^>:]*: ([^>]*?) -->", svg if isinstance(svg, str) else "".join(svg))
            base = f"paper-fig{paper.group(1)}-{_slug(paper.group(2), 4)}" if paper else heading
            used[base] = used.get(base, 0) + 1
            named.append((data, base if used[base] == 1 else f"{base}-{used[base]}"))
    return named


def save_figures(notebook: Path, folder: Path, stem: str) -> None:
    """Write every figure of an executed notebook as ``<stem>-<name>.png`` and ``.svg`` (:func:`figure_names`)."""
    folder.mkdir(parents=True, exist_ok=True)
    for data, name in figure_names(json.loads(notebook.read_text(encoding="utf-8"))["cells"]):
        for mime, suffix in (("image/png", "png"), ("image/svg+xml", "svg")):
            text = data.get(mime, "") if isinstance(data.get(mime, ""), str) else "".join(data[mime])
            if text:
                path = folder / f"{stem}-{name}.{suffix}"
                path.write_bytes(base64.b64decode(text) if suffix == "png" else text.encode())


def add_banner(notebook: Path, text: str) -> None:
    """Put ``text`` (markdown) at the top of an executed notebook's page: under the title of its first cell."""
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    first = next((c for c in nb["cells"] if c["cell_type"] == "markdown"), None)
    source = "".join(first["source"]) if first else ""
    title = re.match(r"#[^\n]*\n", source)
    if title:
        first["source"] = source[:title.end()] + "\n" + text + "\n" + source[title.end():]
    else:
        nb["cells"].insert(0, {"cell_type": "markdown", "id": "rerun-banner", "metadata": {}, "source": text})
    notebook.write_text(json.dumps(nb, indent=1), encoding="utf-8")


def record_output_folder(folder: Path, out: Path) -> None:
    """In every results file of ``folder``, record ``out`` (not the staging folder) as ``param_results_dir``."""
    import netCDF4
    for path in sorted(folder.glob("*.nc")):
        with netCDF4.Dataset(path, "a") as ds:
            if f"param_{RESULTS_PARAM}" in ds.ncattrs():
                ds.setncattr(f"param_{RESULTS_PARAM}", str(out))


def render(notebook: Path, folder: Path, root: Path = ROOT, log=print) -> Path:
    """Build an HTML page of an executed notebook into ``folder``: a one-chapter book with the book's _config.yml."""
    log(f"chapter {notebook.stem}: rendering the page")
    with tempfile.TemporaryDirectory(prefix="trackdeg-page-") as tmp:
        config = book_config(root, launch=False)
        (Path(tmp) / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
        for static in (config.get("sphinx", {}).get("config", {}).get("html_static_path") or []):
            shutil.copytree(root / static, Path(tmp) / static)  # the book's stylesheet: the page reads as the book
        shutil.copy2(notebook, Path(tmp) / notebook.name)
        (Path(tmp) / "_toc.yml").write_text(f"format: jb-book\nroot: {notebook.stem}\n")
        proc = subprocess.run([str(Path(sys.executable).with_name("jupyter-book")), "build", tmp, "--builder",
                               "html", "--quiet"], capture_output=True, text=True)
        if proc.returncode != 0 or not (Path(tmp) / "_build/html" / f"{notebook.stem}.html").is_file():
            raise DriverError(f"rendering {notebook.name} failed:\n{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
        shutil.copytree(Path(tmp) / "_build" / "html", folder)
    return folder / f"{notebook.stem}.html"


def rerun(name: str, params_file=None, output=None, toc: Path = TOC, html=True, log=print) -> Path:
    """Rerun a chapter with the user's parameters into ``output`` (default ``runs/<name>``): all or nothing."""
    chapter = find_chapter(name, toc)
    params = check_params(chapter, load_params(params_file))
    out = check_output(Path(output) if output else ROOT / "runs" / chapter.name)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{out.name}-", dir=out.parent) as tmp:
        executed = Path(tmp) / f"{chapter.name}.ipynb"
        log(f"chapter {chapter.name}: running with {params or 'its defaults'}")
        try:
            seconds = execute(chapter, executed, Path(tmp), {**params, RESULTS_PARAM: tmp}, svg=True)
        except DriverError:
            out.mkdir(exist_ok=True)
            shutil.move(executed.with_name(f"{chapter.name}.failed.ipynb"), out / f"{chapter.name}.failed.ipynb")
            raise
        log(f"chapter {chapter.name}: ok in {seconds:.1f} s")
        executed.write_text(executed.read_text().replace(json.dumps(tmp)[1:-1], json.dumps(str(out))[1:-1]))
        add_banner(executed, banner(changes(chapter, params)))
        record_output_folder(Path(tmp), out)
        save_figures(executed, Path(tmp) / "figures", chapter.name)
        if html:
            render(executed, Path(tmp) / "html", log=log)
        out.mkdir(exist_ok=True)
        for item in Path(tmp).iterdir():
            if (out / item.name).is_dir():
                shutil.rmtree(out / item.name)
            os.replace(item, out / item.name)
        (out / f"{chapter.name}.failed.ipynb").unlink(missing_ok=True)
    log(f"chapter {chapter.name}: results in {out}" + (f"; open {out / 'html' / chapter.name}.html" if html else ""))
    return out


def rules(toc: Path = TOC) -> str:
    """Make rules: the executed notebooks, each after the chapters whose results file (``<name>.nc``) it names."""
    chapters = read_toc(toc)
    target = {c.name: f"$(STAGE)/{c.docname}.ipynb" for c in chapters}
    lines = [f"EXECUTED := {' '.join(target.values())}"]
    for chapter in chapters:
        source = chapter.path.read_text(encoding="utf-8")
        read = [target[c.name] for c in chapters if c != chapter and f"{c.name}.nc" in source]
        lines += [f"{target[chapter.name]}: {' '.join(read)}"] if read else []
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; exit status 0 on success, 1 on a refused or failed run."""
    env, log = os.environ.get, lambda msg: print(msg, flush=True)
    parser = argparse.ArgumentParser(prog="chapters.py", description="Execute and rerun the book's chapters.")
    parser.add_argument("command", choices=["rules", "stage", "run", "rerun", "set-repository"])
    parser.add_argument("name", nargs="?", default=env("CHAPTER_NAME"), help="chapter, or the URL of set-repository")
    parser.add_argument("--toc", type=Path, default=TOC, help="table of contents (_toc.yml)")
    parser.add_argument("--params", metavar="FILE.yaml", default=env("CHAPTER_PARAMS") or None)
    parser.add_argument("--output", metavar="DIR", default=env("CHAPTER_OUT") or None, help="folder of a rerun")
    parser.add_argument("--no-html", action="store_true", help="rerun without rendering the page")
    args = parser.parse_args(argv)
    try:
        if args.command == "rules":
            print(rules(args.toc), end="")
        elif args.command == "stage":
            stage(args.toc.parent)
        elif not args.name:
            raise DriverError(f"usage: make chapter NAME=<chapter> [PARAMS=params.yaml] [OUT=dir]; "
                              f"chapters: {', '.join(c.name for c in read_toc(args.toc))}")
        elif args.command == "set-repository":
            set_repository(args.name, args.toc.parent)
        elif args.command == "run":
            run(args.name, args.toc, log=log)
        else:
            rerun(args.name, args.params, args.output, args.toc, html=not args.no_html, log=log)
    except DriverError as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
