"""The paper's robot example: reach the route first, then follow it.

Leszczyński and Pułaczewski :cite:`leszczynski2two` motivate multi-stage
control with a robot that must cross contaminated ground to a goal. A single
controller that looks for the shortest path ignores the existing route and
may face an infeasible or very hard problem. A two-stage controller instead
*brings the robot onto the route* (stage 1) and then *follows the route* to
the goal (stage 2).

Parts: :mod:`~twostage.robot.model` (unicycle, route, contamination),
:mod:`~twostage.robot.controllers` (the two stages and the supervisor: the
method), :mod:`~twostage.robot.studies` (runs, 1a against 1b) and
:mod:`~twostage.robot.rivals` (the chapter on equal terms: every design a
candidate of :mod:`twostage.contest`, :func:`equal_terms`) and
:mod:`~twostage.robot.figures` (drawing only; :func:`blending_zone_figure` is the
static explorer's ``parameter -> Figure`` function). Import everything from here.
"""

from . import rivals
from .controllers import (
    FAR,
    NEAR,
    SUPERVISORS,
    ApproachController,
    DirectController,
    RouteFollower,
    make_structure,
    make_supervisor,
)
from .figures import (
    blending_zone_alt,
    blending_zone_figure,
    equal_terms_view,
    evaluation_table,
    flips_view,
    plot_evaluations,
    plot_follower_region,
    plot_pareto,
    plot_paths,
    plot_weights,
    step_time_text,
)
from .model import (
    START,
    T_FINAL,
    ContaminationField,
    RobotParameters,
    robot_plant,
    route_distance,
    unicycle_step,
)
from .rivals import equal_terms
from .studies import (
    FollowerRegion,
    RobotRun,
    compare_structures,
    follower_region,
    run_robot,
    time_structures,
)

__all__ = [
    "RobotParameters", "ContaminationField", "ApproachController", "RouteFollower",
    "robot_plant", "unicycle_step", "route_distance", "make_supervisor", "make_structure",
    "RobotRun", "run_robot", "SUPERVISORS", "compare_structures", "plot_paths", "plot_weights",
    "plot_evaluations", "blending_zone_figure", "time_structures", "DirectController",
    "FollowerRegion", "follower_region", "plot_follower_region", "blending_zone_alt",
    "evaluation_table", "rivals", "equal_terms", "plot_pareto", "flips_view",
    "equal_terms_view", "step_time_text", "NEAR", "FAR", "START", "T_FINAL",
]
