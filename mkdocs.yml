site_name: awesopt
site_description: Viability assessment of rigid-wing pumping-mode airborne wind energy systems by periodic optimal control
docs_dir: docs
strict: true
theme:
  name: readthedocs
  navigation_depth: 3
exclude_docs: |
  generate.py
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Your own system: guide/own-system.md
      - Wind resources and sites: guide/wind-resources.md
      - Power curves and families of optima: guide/power-curves.md
      - Studies and clusters: guide/studies.md
      - Outputs: reference/outputs.md
      - The Python API: guide/python-api.md
      - When something goes wrong: guide/failures.md
  - Reference:
      - Command line: reference/cli.md
      - Configuration: reference/configuration.md
      - Python API: reference/api.md
  - Background:
      - The model: model.md
      - Results against the paper: results.md
      - Validation against a flight: validation.md
      - Performance and tuning: tuning.md
      - Architecture: architecture.md
      - References: references.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
