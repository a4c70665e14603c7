# Jupyter Book 1.x configuration (Sphinx-based). Build with `jupyter-book build .`
title: "Two-stage control: a course companion"
author: "The twostage authors"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns:
  - "_build"
  - "src"
  - "tests"
  - "benchmarks"
  - ".ci"
  - "README.md"
  - "**.ipynb_checkpoints"
  - ".pytest_cache"
  - ".hypothesis"
  - "CONTRIBUTING.md"
  - "tools"
  - "_static"
  - "_ext"
  # environments and tool folders inside the clone are never pages (the README puts
  # the environment at .venv; _ext/twostage_exec.py also reads only the toc's pages)
  - ".*"
  - "venv"
  - "env"
  - "node_modules"

execute:
  # Local rebuilds reuse the execution cache; the book test overrides this
  # with `force` (see tests/test_book.py).
  execute_notebooks: cache
  # Per-cell limit (s): about 3x the slowest cell measured on a quiet machine (the
  # synthesis page's robot study, about 20 s quiet, took 143 s at load 20); a stall or
  # a real hang still fails the build, within five minutes.
  timeout: 300
  allow_errors: false
  stderr_output: show
  exclude_patterns: []

bibtex_bibfiles:
  - references.bib

html:
  use_issues_button: false
  use_repository_button: false
  use_download_button: true
  home_page_in_navbar: true

# The PDF edition: `jupyter-book build . --builder pdflatex` -> _build/latex/twostage.pdf
# (TeX from Debian: see the README). xelatex for the papers' Unicode names and symbols.
latex:
  latex_engine: xelatex
  use_jupyterbook_latex: true
  latex_documents:
    targetname: twostage.tex

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution
    - html_image

sphinx:
  local_extensions:
    twostage_book: _ext/
    # waits for kernel replies in 0.5 s slices: a reply the asyncio poller missed
    # is read within one slice instead of stalling the cell until the timeout
    twostage_exec: _ext/
  extra_extensions:
    - sphinx_exercise
    - sphinx_proof
    - sphinx_design
    - sphinx-mathjax-offline
  config:
    nb_execution_raise_on_error: true
    # _ext/twostage_book.py: warnings are errors even without -W, and these
    # pages must carry saved widget state (kernel-free explorers).
    twostage_strict: true
    # _ext/twostage_exec.py starts these pages first, in this order (the rest longest
    # source first); the downloads test runs the .ipynb downloads in the same order. They
    # are the longest runs (measured): the synthesis re-runs every part-one study, and the
    # chapter-1 page runs its study from a short source.
    twostage_execute_first:
      - book/synthesis
      - book/lb600
      - book/multistage
    # where the "needs a running notebook" marker sends the reader
    twostage_notebook_route: "{ref}`sec-notebook-route`"
    twostage_widget_pages:
      - book/multistage
      - book/truck
      - book/servo
      - book/windup
      - book/synthesis
      - book/lb600
      - book/cdm
      - book/sinewave
    # Widget JavaScript is vendored in _static (tools/vendor_widget_js.sh says
    # how to update it), so saved widget state renders with no CDN. Keys are
    # paths relative to _static.
    nb_ipywidgets_js:
      require.js: {}
      embed-amd.js:
        data-jupyter-widgets-cdn: "_static/"
    nb_execution_show_tb: true
    nb_merge_streams: true
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    suppress_warnings: []
    numfig: true
    numfig_secnum_depth: 1     # Fig. 6.1, (6.1), Exercise 6.1: per chapter
    math_eqref_format: "({number})"
    math_numfig: true
    mathjax_path: "mathjax/tex-chtml.js"
    html_show_copyright: false
    language: en
    # The edition (_ext/twostage_editions.py): "full" (with solutions) or "handout"
    # (every solution removed from pages, sources and downloads). The environment
    # variable TWOSTAGE_EDITION overrides it: TWOSTAGE_EDITION=handout jupyter-book build .
    twostage_edition: full
    # The intro's {repository} link (_ext/twostage_source.py). Empty: the HTML book
    # carries the repository as twostage-book-source.zip. Set the public address here
    # once the repository has one (then no archive is written).
    twostage_repository_url: ""
    # a printed page shows what the screen shows: closed solutions stay closed
    togglebutton_open_on_print: false
    latex_use_xindy: false     # the index needs no xindy (not in Debian's TeX set we install)
    # jupyterBook.cls requires bbm.sty (Debian: texlive-fonts-extra, 1.4 GB): a stand-in
    latex_additional_files:
      - _ext/latex/bbm.sty
    latex_elements:
      # A heading with \varphi (unicode-math's \mitvarphi) stops xelatex in hyperref's
      # PDF bookmarks ("Improper alphabetic constant"); bookmarks get the Unicode letters.
      preamble: |
        \AtBeginDocument{\pdfstringdefDisableCommands{%
          \def\varphi{φ}\def\mitvarphi{φ}\def\phi{ϕ}\def\mitphi{ϕ}}}
