"""When does a second stage pay? The book's chapters 1-4 side by side (top floor).

This package imports the chapter packages (``robot``, ``truck``, ``servo``, ``windup``)
through their public summaries and puts one measured answer per two-stage design in one
table; nothing imports it. Parts: :mod:`~twostage.synthesis.chapters` (each chapter's
summary, called), :mod:`~twostage.synthesis.table` (rows, verdicts, the decision guide)
and :mod:`~twostage.synthesis.figures` (drawing only; :func:`verdict_figure` is the
static explorer's ``weight -> Figure`` function).
"""

from .chapters import (
    RobotSummary,
    ServoSummary,
    TruckSummary,
    WindupSummary,
    robot_summary,
    servo_summary,
    truck_grid,
    truck_summary,
    windup_summary,
)
from .table import CATEGORIES, WEIGHTS, Phrase, Row, Synthesis, category, chapter_designs, synthesis

__all__ = ["RobotSummary", "ServoSummary", "TruckSummary", "WindupSummary", "robot_summary",
           "servo_summary", "truck_summary", "windup_summary", "truck_grid", "CATEGORIES",
           "WEIGHTS", "Phrase", "Row", "Synthesis", "category", "chapter_designs", "synthesis"]
