site_name: chainsat
site_description: Attitude dynamics of hinged rigid bodies (chains and trees) in orbit, circular or eccentric
docs_dir: docs
strict: true
# The site opens from disk (out/site/index.html) without a server or a network: pages as
# files (python.html, not python/ and its index), code highlighted by Pygments at build time
# (no highlight.js from a CDN), its stylesheet shipped with the pages. No search plugin: its
# index is fetched by a web worker, which a browser refuses to a page opened from disk.
use_directory_urls: false
theme:
  name: mkdocs
  highlightjs: false
extra_css:
  - css/pygments.css
markdown_extensions:
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.superfences
nav:
  - Home: index.md
  - Building a model in Python: python.md
  - Model file: model-format.md
  - Simulation: simulation.md
  - Three dimensions: three-dimensional.md
  - Eccentric orbits: eccentric-orbits.md
  - Environment: environment.md
  - Control: control.md
  - Environment loads and budget: disturbances.md
  - Interactive report: view.md
  - Conventions: conventions.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Derivation: derivation.md
  - Errata: errata.md
  - API reference: api.md
plugins:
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
