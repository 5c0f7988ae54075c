site_name: pyltpda
site_description: Analysis of data from precision experiments, with replayable history
docs_dir: docs
theme:
  name: readthedocs
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
