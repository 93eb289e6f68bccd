# Table of contents (Jupyter Book 1). Chapters in reading order; the notation page first, for reference.
format: jb-book
root: book/index
chapters:
  - file: book/notation
  - file: book/embodiment
  - file: book/rooms
  - file: book/data
  - file: book/model
  - file: book/results
  - file: book/ablations
  - file: book/invisible
  - file: book/ladder
  - file: book/metrics
  - file: book/references
