"""Tests of the CDM standard form and loop analysis that a mutation run found unpinned (issue 15).

Each test asserts what `twostage.cdm._standard` or `twostage.cdm._analysis` promises (a
docstring rule, a paper equation, a defining property), not a snapshot of today's output.
"""
