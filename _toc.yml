# Table of contents (Jupyter Book 1). Two parts: the tutorial, read in order, and the research
# notes beside it (the investigation in full, the derivations, and reference pages).
# Both parts are numbered, so figures and tables are numbered per chapter ("Fig. 3.2"); the
# numbering runs on from one part to the next.
format: jb-book
root: book/index
parts:
  - caption: The tutorial
    numbered: true
    chapters:
      - file: book/embodiment
      - file: book/rooms
      - file: book/data
      - file: book/model
      - file: book/measures
      - file: book/results
      - file: book/ablations
      - file: book/wall
  - caption: Research notes
    numbered: true
    chapters:
      - file: book/invisible
      - file: book/ladder
      - file: book/metrics
      - file: book/glossary
      - file: book/settings
      - file: book/notation
      - file: book/package
      - file: book/references
