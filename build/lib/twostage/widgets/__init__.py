"""ipywidgets for the book's exercises, one module per method.

Widget code holds no numerics: every callback calls a package function. Each
builder returns a small object exposing its controls and the last result, so a
test can drive the widget by setting control values and reading the outcome.
"""
