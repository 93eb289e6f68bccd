# Table of contents (Jupyter Book 1). Chapters in reading order.
format: jb-book
root: book/index
chapters:
  - file: book/embodiment
  - file: book/rooms
  - file: book/data
  - file: book/model
  - file: book/results
  - file: book/ablations
  - file: book/invisible
  - file: book/metrics
