title: "trackdeg: track design and energy dissipation"
author: trackdeg contributors
copyright: "2024"
only_build_toc_files: true

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath

# The repository's public URL: the one setting of the launch buttons (Binder, Colab, JupyterHub) and of
# the notebooks' install cells. Empty here: `make book` then takes the URL of the clone's `origin`
# remote (or REPOSITORY_URL=...); `tools/chapters.py set-repository URL` writes it here and into the cells.
repository:
  url: ""
  branch: main

html:
  home_page_in_navbar: false
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: "https://mybinder.org"
  jupyterhub_url: ""  # a JupyterHub with nbgitpuller (for example a university's), if there is one
  colab_url: "https://colab.research.google.com"
  deepnote_url: ""
  thebe: false

sphinx:
  # merge `config` below into what jupyter-book derives (launch buttons, repository), do not replace it
  recursive_update: true
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx.ext.autodoc
    - sphinx.ext.autosummary
    - sphinx.ext.napoleon
  config:
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx_design
      - sphinx_book_theme
      - sphinx_multitoc_numbering
      - sphinx-mathjax-offline
      - sphinx.ext.autodoc
      - sphinx.ext.autosummary
      - sphinx.ext.napoleon
    autosummary_generate: false
    autodoc_member_order: bysource
    napoleon_use_rtype: false
    nb_merge_streams: true
    nb_render_markdown_format: myst
    html_show_copyright: false
    html_static_path:
      - book/_static
    html_css_files:
      - reading.css
    html_theme_options:
      use_download_button: true
      use_fullscreen_button: true
      search_bar_text: "Search the book"
      show_prev_next: true
