"""The hidden first cell of every chapter: installs trackdeg from the clone or the repository, or says why not.

A notebook downloaded from the book runs in a Jupyter where trackdeg may be missing. The cell is run here,
IPython-transformed, by a Python without trackdeg (``-S``: no site-packages), from a folder outside any clone.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from IPython.core.inputtransformer2 import TransformerManager

BOOK = Path(__file__).resolve().parents[1] / "book"
NOTEBOOKS = sorted(BOOK.glob("*.ipynb"))
FAKE_IPYTHON = """
import re
class _IPython:  # prints the magic with its {expressions} expanded, as IPython would run it
    def run_line_magic(self, name, line):
        print("MAGIC", name, re.sub(r"\\{(.*)\\}", lambda m: str(eval(m.group(1), globals())), line))
get_ipython = _IPython
"""


def install_cell(path: Path) -> str:
    cell = json.loads(path.read_text())["cells"][0]
    assert "install-trackdeg" in cell["metadata"].get("tags", []), f"{path.name}: first cell is not the install cell"
    return "".join(cell["source"])


def run_cell(source: str, cwd: Path, repository: str = "") -> subprocess.CompletedProcess:
    source = source.replace('_repository = ""', f'_repository = "{repository}"')
    code = FAKE_IPYTHON + TransformerManager().transform_cell(source)
    # -S: no site-packages, so no trackdeg (nor its editable-install finder), only the standard library
    return subprocess.run([sys.executable, "-I", "-S", "-c", code], cwd=cwd, capture_output=True, text=True)


def test_every_chapter_has_the_same_install_cell():
    assert len({install_cell(p) for p in NOTEBOOKS}) == 1


@pytest.fixture
def cell():
    return install_cell(NOTEBOOKS[0])


def test_without_clone_or_repository_it_says_where_to_get_the_code(cell, tmp_path):
    run = run_cell(cell, tmp_path)
    assert run.returncode != 0
    assert "ModuleNotFoundError" in run.stderr and "names no repository" in run.stderr and "MAGIC" not in run.stdout


def test_inside_a_clone_it_installs_the_clone(cell, tmp_path):
    (tmp_path / "trackdeg").mkdir()
    (tmp_path / "trackdeg" / "__init__.py").write_text("")
    (tmp_path / "book").mkdir()
    run = run_cell(cell, tmp_path / "book")
    assert run.returncode == 0, run.stderr
    assert f"MAGIC pip install --quiet {tmp_path}" in run.stdout


def test_with_a_repository_it_installs_from_it(cell, tmp_path):
    run = run_cell(cell, tmp_path, repository="https://github.com/example/trackdeg")
    assert run.returncode == 0, run.stderr
    assert "MAGIC pip install --quiet git+https://github.com/example/trackdeg" in run.stdout
