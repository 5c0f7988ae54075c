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
nav:
  - Home: index.md
  - Getting started: tutorials/getting-started.md
  - Objects and units: objects.md
  - History and rebuild: history.md
  - Files: files.md
  - Preprocessing: preprocessing.md
  - Spectral estimation: spectral.md
  - Plotting: plotting.md
  - Models and filters: models_filters.md
  - State-space models: ssm.md
  - LISA Pathfinder models: lpf.md
  - Coming from LTPDA: ltpda.md
  - References: references.md
  - Repositories: repository.md
  - Method catalogue: catalogue.md
  - Design: design.md
