site_name: chainsat
site_description: Attitude dynamics of a chain of hinged rigid bodies in a circular orbit
docs_dir: docs
strict: true
nav:
  - Home: index.md
  - Building a model in Python: python.md
  - Model file: model-format.md
  - Simulation: simulation.md
  - Three dimensions: three-dimensional.md
  - Eccentric orbits: eccentric-orbits.md
  - Environment: environment.md
  - Control: control.md
  - Actuators and closed loops: actuators.md
  - Interactive report: view.md
  - Conventions: conventions.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Derivation: derivation.md
  - Errata: errata.md
  - API reference: api.md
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
            merge_init_into_class: true
validation:
  anchors: warn
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
