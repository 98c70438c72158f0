format: jb-book
root: book/intro
chapters:
  - file: book/model
  - file: book/energy
  - file: book/stiffness
  - file: book/parametric
  - file: book/sensitivity
  - file: book/notes
  - file: book/glossary
