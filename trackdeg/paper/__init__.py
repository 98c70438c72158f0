"""The paper layer: what is specific to Sadri & Steenbergen (2018) and to the book.

Not imported by ``import trackdeg``; the chapters do ``from trackdeg import paper``.

- :mod:`.measures`: select, interpolate, compare and rank the study Datasets;
- :mod:`.claims`: the paper's claims as data and the one assessment function;
- :mod:`.words`: the words of the prose (trends, ranges, lists), computed from the values;
- :mod:`.tables`: Table 1, Table 2 (the paper's beside ours), the symbols and the glossary;
- :mod:`.figures`: the book's figure style and figure helpers;
- :mod:`.studies`: the small studies the chapters run (convergence, histories, receptances).
"""

from . import claims, figures, measures, studies, tables, words

__all__ = ["claims", "figures", "measures", "studies", "tables", "words"]
