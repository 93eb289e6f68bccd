# Table of contents (Jupyter Book 1)
format: jb-book
root: book/index
