"""Coefficient Diagram Method (CDM): Manabe's polynomial design, as taught by Giernacki.

The design follows Giernacki :cite:`giernacki2cdm` (eqs. 1-21, Tab. 1, Fig. 2):
plant N(s)/D(s) -> controller degrees from the expected disturbance (Hamamci's
table) -> equivalent time constant tau from the settling time -> stability
indices gamma (Manabe's standard form) -> target polynomial P_T -> Diophantine
equation D A + N B = P_T -> prefilter F. The analysis tools draw the coefficient
diagram, check stability from it (the Lipatov-Sokolov sufficient conditions, cross-checked
with Routh-Hurwitz and the roots) and measure robustness.

Public API
----------
target_polynomial, stability_indices, stability_limits, standard_gamma,
tau_from_settling_time, equivalent_time_constant, stability_conditions, routh_hurwitz
controller_degrees, solve_diophantine, design, pade_model, tau_for_saturation (guarded by
rational_check or tau_check: M_s, right-half-plane controller zeros and poles)
coefficient_variation_range(s), plant_variations, tracking_response, step_response,
disturbance_response, loop_margins, closed_loop_rhp_roots (exact delay), pade_check,
delay_loop_comparison, DiscreteCDMController (for twostage.simulate.simulate_loop)
coefficient_diagram, plot_* (drawing only, :mod:`twostage.cdm.figures`)
explore (:mod:`twostage.cdm.studies`), exploration_figure, structure_figure
(params -> result or Figure)

Parts: :mod:`~twostage.cdm.model` (the paper's plant), the method in ``_standard``
(target polynomial, indices, stability conditions), ``_design`` (Diophantine design,
Padé, saturation loop) and ``_analysis`` (responses, margins, exact-delay checks),
:mod:`~twostage.cdm.studies` (the chapter's experiments) and
:mod:`~twostage.cdm.figures` (drawing only). Import everything from here.

Conventions
-----------
Polynomials are coefficient arrays, highest power first (numpy, python-control);
gamma vectors run gamma_1 .. gamma_{n-1}, lowest index first, as the paper's (5).
Giernacki's letters are used: plant N/D, controller B/A (A multiplies D). The
toolbox cdmtb (Manabe and Kim's book) swaps them: its plant is Bp/Ap and its
controller Bc/Ac, so our (N, D, B, A) are its (Bp, Ap, Bc, Ac); its gamma vector is
also gamma_1 first, and its `g2c` normalises Ac to a unit coefficient.
"""

# ruff: noqa: F401  (the names are re-exported through __all__, built from the parts)

from . import _analysis, _design, _standard, rivals
from . import figures as _figures
from . import model as _model
from . import studies as _studies
from ._analysis import (
    DelayLoopRun,
    DiscreteCDMController,
    LoopMargins,
    PadeCheck,
    PlantVariation,
    Response,
    closed_loop_rhp_roots,
    coefficient_variation_range,
    coefficient_variation_ranges,
    delay_loop_comparison,
    disturbance_response,
    loop_margins,
    pade_check,
    peak_sensitivity,
    plant_variations,
    square_wave,
    step_response,
    tau_check,
    tracking_response,
)
from ._design import (
    DISTURBANCES,
    MS_MAX,
    CDMDesign,
    ControllerDegrees,
    DelayModel,
    SaturationSearch,
    TauCheck,
    controller_degrees,
    design,
    pade_model,
    peak_control,
    plant_polynomials,
    rational_check,
    solve_diophantine,
    tau_for_saturation,
)
from ._standard import (
    LIPATOV_SOKOLOV,
    LIPATOV_SOKOLOV_MANABE,
    StabilityReport,
    equivalent_time_constant,
    routh_hurwitz,
    stability_conditions,
    stability_indices,
    stability_limits,
    standard_gamma,
    target_polynomial,
    tau_from_settling_time,
)
from .figures import (
    ComparisonTables,
    ExplorationLimits,
    coefficient_diagram,
    comparison_tables,
    equal_terms_view,
    exploration_alt,
    exploration_figure,
    exploration_limits,
    flips_view,
    pade_view,
    plot_delay_runs,
    plot_exploration,
    plot_response,
    plot_saturated_runs,
    plot_tracking,
    plot_variations,
    stability_cases_view,
    structure_figure,
    tau_rule_view,
)
from .model import PAPER_PLANT, paper_plant
from .studies import (
    GAMMA2_VALUES,
    PADE_TAUS,
    PAPER_DESIGN,
    SATURATION_LIMITS,
    STABILITY_CASES,
    Exploration,
    LB600Comparison,
    StabilityCensus,
    equal_terms_table,
    explore,
    flips_frame,
    format_polynomial,
    gamma_sweep,
    lb600_comparison,
    lipatov_sokolov_boundary,
    pade_table,
    paper_comparison,
    saturated_runs,
    saturation_table,
    stability_cases,
    stability_census,
    structure_table,
    tau_rule,
    variation_table,
)

__all__ = (list(_standard.__all__) + list(_design.__all__) + ["peak_control"]
           + list(_analysis.__all__) + list(_model.__all__) + list(_studies.__all__)
           + list(_figures.__all__) + ["rivals"])
