"""The paper's conclusions as measured tests: each claim of its Sections 4 and 5 a stated
criterion on a study's results, with ``holds``, ``fails`` or ``undecided``.

- :mod:`.evidence`: what the criteria read (regimes, amplitudes, VC content per speed; tables);
- :mod:`.measures`: the numbers they compare (stability shares, resonance peaks, routes);
- :mod:`.criteria`: one function per criterion, registered with the words that state it;
- :mod:`.verdicts`: settings, parts and findings; :mod:`.table`: the claims file and the table.

A leaf of the package (the workflow's conclusions job and the ensemble import it); NumPy and
xarray only.
"""
from .evidence import Evidence, FigureSpec, StudyEvidence, study_evidence
from .table import ROLES, Claims, evaluate, evidence_from_results, read_table_rows, write_conclusions
from .verdicts import VERDICTS, Finding, Part, Settings

__all__ = ["Claims", "Evidence", "FigureSpec", "Finding", "Part", "ROLES", "Settings", "StudyEvidence", "VERDICTS",
           "evaluate", "evidence_from_results", "read_table_rows", "study_evidence", "write_conclusions"]
