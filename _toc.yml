format: jb-book
root: book/intro
chapters:
  - file: book/model
  - file: book/energy
  - file: book/stiffness
  - file: book/parametric
  - file: book/sensitivity
  - file: book/explorer
  - file: book/beyond_linear
  - file: book/verification
  - file: book/notes
  - file: book/glossary
  - file: book/api
