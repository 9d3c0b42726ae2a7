site_name: mtc_mujoco
site_description: >-
  A bond-graph, closed-form, MuJoCo and OpenSim reproduction of a muscle-tendon complex jumping
  model
docs_dir: docs
# Built by the test suite (tests/test_docs.py) into a temporary folder; a broken link, a page
# missing from the nav or a warning from the API reference fails the build.
strict: true
exclude_docs: |
  hooks.py
hooks:
  - docs/hooks.py
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

theme:
  name: material
  # No web fonts: the site reads the same offline.
  font: false
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - toc.follow
  palette:
    - scheme: default
      toggle:
        icon: material/weather-night
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/weather-sunny
        name: Light mode

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            # The signatures carry the types; the docstrings give units and meanings.
            docstring_options:
              warn_missing_types: false
            show_root_heading: true
            show_source: false
            show_submodules: false
            members_order: alphabetical
            heading_level: 2
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_", "^__version__$"]

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Reproduce the paper: tutorials/reproduce.md
      - Your own data and a fit: tutorials/fit.md
      - Force-plate jumps: tutorials/jump-metrics.md
      - Table drives: tutorials/drive.md
      - Sweeps and sensitivity: tutorials/sweeps.md
      - The Hill muscle and Kawakami's protocol: tutorials/hill.md
      - The OpenSim round trip: tutorials/opensim.md
      - The optimal jump: tutorials/optimal.md
      - Beyond one machine: tutorials/beyond-one-machine.md
  - The model:
      - Reading the paper: model/index.md
      - Bond graphs and their equations: model/bond-graphs.md
      - The closed form and the tendon laws: model/closed-form.md
      - The free jump: model/free-jump.md
      - The Hill muscle: model/hill-muscle.md
      - The MuJoCo model: model/mujoco.md
      - The OpenSim model: model/opensim.md
      - How the engines agree: model/agreement.md
      - Calibrations and choices: model/choices.md
  - Reference:
      - Commands: reference/cli.md
      - Python API: reference/api.md
      - File formats: reference/formats.md
      - Errors and checks: reference/errors.md
  - Development:
      - Architecture: development/index.md
      - Benchmarks: development/benchmarks.md
      - Extending: development/extending.md
      - Environment and releases: development/environment.md
