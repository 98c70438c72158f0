"""The glossary page's table: complete rows, one row per symbol, references to equations the paper has."""

import re

from trackdeg.paper import tables

PAPER_EQUATIONS = 56
"""The paper numbers its equations (1)-(56) and Appendix A's (A.1)-(A.8)."""


def test_every_glossary_row_is_complete_and_each_symbol_appears_once():
    frame = tables.glossary()
    assert len(frame) >= 20
    for column in ("symbol", "meaning", "unit", "nominal value", "where defined"):
        assert frame[column].str.strip().ne("").all(), column
    assert not frame.symbol.duplicated().any(), frame.symbol[frame.symbol.duplicated()].tolist()


def test_glossary_equation_references_exist_in_the_paper():
    for where in tables.glossary()["where defined"]:
        for appendix, number in re.findall(r"\((A\.)?(\d+)\)", re.sub(r"\$[^$]*\$", "", where)):
            assert 1 <= int(number) <= (8 if appendix else PAPER_EQUATIONS), where


def test_the_reference_pattern_reads_ranges_and_appendix_numbers():
    assert re.findall(r"\((A\.)?(\d+)\)", "eqs (31)–(35), (A.8)") == [("", "31"), ("", "35"), ("A.", "8")]
