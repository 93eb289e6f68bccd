# Jupyter Book 1 configuration (jupyter-book==1.0.4.post1; Jupyter Book 2 reads myst.yml and
# needs the internet to build). Build: jupyter-book build .   (CI: jupyter-book build . -W --keep-going)
title: "Discovering space topology via sensory-motor prediction"
author: "The embodied-topology authors"
copyright: "2026"
logo: ""
only_build_toc_files: true   # book/STYLE.md and other notes stay out of the book
exclude_patterns: [_build, .ci, .ci-venv, .venv, .pytest_cache, "**/.pytest_cache", "**/.ipynb_checkpoints", results, runs, data, tests, src, README.md, book/_ext]

execute:
  execute_notebooks: force   # every build runs every chapter against the current src/
  timeout: 900               # per cell, in seconds (the default 30 is too short)
  raise_on_error: true       # a failing cell fails the build
  allow_errors: false
  stderr_output: remove      # progress bars go to stderr

parse:
  myst_enable_extensions: [amsmath, dollarmath, colon_fence, deflist]

bibtex_bibfiles:
  - book/references.bib

# The project's public repository: the ONE place its address is written. "" while there is
# none. Empty, the book has no launch buttons (Binder, Colab) and no repository or issues
# buttons (book/_ext/repository_switch.py switches them off: they would point nowhere). Set,
# they appear. The chapters' hidden first cell carries the address too (Colab has no
# _config.yml): after changing it run  python book/install_cell.py --write book/*.ipynb
repository:
  url: ""
  path_to_book: ""
  branch: main

launch_buttons:   # only while repository.url is set
  notebook_interface: classic
  binderhub_url: https://mybinder.org
  colab_url: https://colab.research.google.com

html:
  use_download_button: true   # offers each chapter's .ipynb (and a PDF print)
  # use_repository_button / use_issues_button: under sphinx.config.html_theme_options below,
  # because jupyter-book 1.0.4 refuses them here while repository.url is empty.

sphinx:
  # plotly.js is served once, offline, as _static/plotly.min.js copied from the installed
  # plotly package (see book/_ext/offline_assets.py and src/figures/interactive.py). Chapters show
  # plotly figures with src.figures.interactive.show(fig); a bare fig.show() emits only a MIME type
  # the book drops, and the build then warns (and fails with -W): that is on purpose.
  # The same extension serves MathJax from the django-static-mathjax package when it is
  # installed (else Sphinx's CDN default stays, and formulas need the internet).
  local_extensions:
    offline_assets: book/_ext
    repository_switch: book/_ext    # launch/repository buttons only when repository.url is set
    author_year_labels: book/_ext   # bibliography labels "Wolpert et al., 1995", as the citations
    one_script_each: book/_ext      # each inline script once a page (sphinx-thebe's const THEBE_JS_URL came twice: a console error)
    output_alt: book/_ext           # a figure's alt text from its output (src.figures.BookFigure.alt)
    key_column: book/_ext           # marks a table's key column (class key-col-<i>) for the phone
  # sphinx.config below is merged into what jupyter-book derives from this file (not put in
  # its place), so html_theme_options keeps the repository address and the launch buttons
  recursive_update: true
  config:
    html_theme_options:
      use_repository_button: true   # shown only while repository.url is set
      use_issues_button: true       # idem
      use_edit_page_button: false
      # pydata-sphinx-theme 0.17 puts a search field in the top header unless this is set
      # (sphinx-book-theme's own default, [], is not seen): one search box, the sidebar's
      navbar_persistent: []
    bibtex_reference_style: author_year   # citations in the text: Wolpert et al. (1995)
    bibtex_default_style: author_year     # the bibliography: alpha's formatting, author-year labels
    html_show_copyright: true
    html_context:
      default_mode: auto   # unset, the theme logs "Got invalid theme mode" (a console error) on a first visit
    html_favicon: book/_static/favicon.svg   # else the browser asks for /favicon.ico: a 404 in the console
    html_static_path: [book/_static]   # book/_static/book.css: captions at body contrast, tables that scroll in their own box
    html_css_files: [book.css]
    # each chapter ends with its own bibliography (":filter: docname in docnames") and
    # book/references.md lists everything: the same entry in two bibliographies is meant, and a
    # citation links to its own page's list first. myst.domains: jupyter-book's own default.
    suppress_warnings: [myst.domains, bibtex.duplicate_citation]
    nb_execution_show_tb: true   # a failing cell prints its traceback in the build log
    nb_render_markdown_format: myst   # a cell's Markdown output is MyST: src.figures.display.Box renders as an admonition
