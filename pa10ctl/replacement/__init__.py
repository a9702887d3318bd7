"""Robot replacement: a taught program of one robot converted for another.

The data flow, one module each:

``program_csv`` (program files) → ``conversion`` (FK → pose → IK, point by point) →
``torques`` (both robots playing the program) → ``report`` (CSV, summary, Markdown) →
``pipeline`` (:func:`replace_program`: everything above, written all at once;
:func:`stream_program`: the same chunk by chunk, for programs of any length) → ``overlay``
(the HTML page of both robots).
"""

from pa10ctl.replacement.conversion import Conversion, Mode, convert, pose_mm_deg
from pa10ctl.replacement.pipeline import (
    Replacement,
    StreamedReplacement,
    TorqueOptions,
    replace_program,
    stream_program,
)
from pa10ctl.replacement.program_csv import (
    Program,
    iter_program,
    parse_program,
    read_program,
    write_program,
)
from pa10ctl.replacement.report import (
    ConversionSummary,
    conversion_csv,
    deviation_report,
    summarize,
)

__all__ = [
    "Conversion",
    "ConversionSummary",
    "Mode",
    "Program",
    "Replacement",
    "StreamedReplacement",
    "TorqueOptions",
    "conversion_csv",
    "convert",
    "deviation_report",
    "iter_program",
    "parse_program",
    "pose_mm_deg",
    "read_program",
    "replace_program",
    "stream_program",
    "summarize",
    "write_program",
]
