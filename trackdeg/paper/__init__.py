"""The paper layer: what is specific to Sadri & Steenbergen (2018) and to the book.

Not imported by ``import trackdeg``; the chapters do ``from trackdeg import paper``.

- :mod:`.measures`: select, interpolate, compare and rank the study Datasets;
- :mod:`.claims`: the paper's claims as data and the one assessment function;
- :mod:`.words`: the words of the prose (trends, ranges, lists), computed from the values;
- :mod:`.tables`: Table 1, Table 2 (the paper's beside ours) and the frames of the checks;
- :mod:`.symbols`: the symbols, meanings and display units, the labels and the glossary;
- :mod:`.formats`: numbers and tables as the page shows them (pipe tables, styled sentence tables);
- :mod:`.figures`: the book's figure style and figure helpers;
- :mod:`.studies`: the small studies the chapters run (convergence, histories, level effects);
- :mod:`.resonances`: the receptance studies (Appendix A, Fig 4) and the first resonances.
"""

from . import claims, figures, formats, measures, resonances, studies, symbols, tables, words

__all__ = ["claims", "figures", "formats", "measures", "resonances", "studies", "symbols", "tables", "words"]
