# Jupyter Book 1 configuration (jupyter-book==1.0.4.post1; Jupyter Book 2 reads myst.yml
# and needs the internet to build). Build: jupyter-book build .
title: "Discovering space topology via sensory-motor prediction"
author: "The embodied-topology authors"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, .ci-venv, .venv, "**/.ipynb_checkpoints", results, runs, data, tests, src, README.md]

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

repository:
  url: https://github.com/embodied-topology/embodied-topology
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: classic
  binderhub_url: https://mybinder.org
  colab_url: https://colab.research.google.com

html:
  use_repository_button: true
  use_issues_button: true
  use_edit_page_button: false
  use_download_button: true

sphinx:
  config:
    bibtex_reference_style: author_year
    html_show_copyright: true
    suppress_warnings: ["mystnb.unknown_mime_type"]
