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

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline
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
