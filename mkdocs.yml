site_name: pyltpda
site_description: Analysis of data from precision experiments, with replayable history
docs_dir: docs
theme:
  name: readthedocs
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            # the shared parameter texts (pyltpda._docs) are filled in at import, so the reference
            # reads the imported objects' docstrings rather than the source text
            force_inspection: true
            docstring_options:
              # classes document their constructor (__new__) parameters, which griffe does not
              # match to a signature; the registry-driven test checks every operation's parameters
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: false
            show_root_toc_entry: false
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false
            heading_level: 2
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
nav:
  - Home: index.md
  - Getting started: tutorials/getting-started.md
  - Training course:
      - 1 Spectra and noise of LPF data: tutorials/1-lpf-spectra-and-noise.md
      - 2 The LPF model from blocks: tutorials/2-lpf-model.md
      - 3 Displacement to acceleration: tutorials/3-displacement-to-acceleration.md
      - 4 System identification: tutorials/4-system-identification.md
      - 5 The operational exercise: tutorials/5-operational-exercise.md
  - Objects and units: objects.md
  - History and rebuild: history.md
  - Files: files.md
  - Preprocessing: preprocessing.md
  - Spectral estimation: spectral.md
  - Plotting: plotting.md
  - Models and filters: models_filters.md
  - State-space models: ssm.md
  - Fitting and parameter estimation: fitting.md
  - Noise generation and whitening: noise.md
  - LISA Pathfinder models: lpf.md
  - The operational exercise: exercise.md
  - Coming from LTPDA: ltpda.md
  - Repositories: repository.md
  - Security: security.md
  - Method catalogue: catalogue.md
  - References: references.md
  - API reference:
      - api/index.md
      - Objects: api/objects.md
      - History and rebuild: api/history.md
      - Files: api/io.md
      - Preprocessing: api/preprocessing.md
      - Spectral estimation: api/spectral.md
      - Transfer-function models: api/models.md
      - Digital filters: api/filters.md
      - Fitting and parameter estimation: api/fitting.md
      - State-space models: api/ssm.md
      - LISA Pathfinder: api/lpf.md
      - Operational exercise: api/exercise.md
      - Repositories: api/repository.md
      - Validation: api/validation.md
      - Errors and warnings: api/errors.md
      - Testing helpers: api/testing.md
      - Plotting: api/plot.md
  - Design: design.md
