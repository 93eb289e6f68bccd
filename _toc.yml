# Table of contents (Jupyter Book 1). Chapters in reading order; later chapters ('model',
# 'results', 'ablations', 'invisible', 'metrics') go after book/data.
format: jb-book
root: book/index
chapters:
  - file: book/embodiment
  - file: book/rooms
  - file: book/data
  - file: book/results
  - file: book/ablations
