# The documentation site: `make docs` builds it into site/ with `mkdocs build --strict`, so that any
# warning fails the build; the validation settings below make a broken link, a missing anchor, a
# page left out of the nav or a nav entry without a page a warning.
site_name: qvm
site_description: Quarter-vehicle suspension model, paper reproduction and Sobol sensitivity
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
  palette:
    scheme: default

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

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            heading_level: 3
            members_order: source
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            merge_init_into_class: true

nav:
  - Home: index.md
  - User guide:
      - Studies and config: guide/studies.md
      - The command line: guide/command-line.md
      - Ride and roads: guide/ride-and-roads.md
      - Sensitivity methods: guide/sensitivity.md
      - Optimisation: guide/optimisation.md
      - Reading summary.md: guide/summary.md
      - Results reference: guide/results.md
      - Input checks and units: guide/inputs.md
      - Tracking runs and MLflow: guide/tracking.md
      - Provenance and repair: guide/integrity.md
      - Scaling out: guide/scaling.md
  - Design notes:
      - The model and the study: design.md
      - Ride, roads and roughness: ride.md
      - Optimisation: optimisation.md
  - API reference:
      - qvm.vehicle: reference/vehicle.md
      - qvm.road: reference/road.md
      - qvm.kernels: reference/kernels.md
      - qvm.schemas: reference/schemas.md
      - qvm.measures: reference/measures.md
      - qvm.solve: reference/solve.md
      - qvm.store: reference/store.md
      - qvm.sensitivity: reference/sensitivity.md
      - qvm.optimize: reference/optimize.md
      - qvm.study: reference/study.md
      - qvm.stages: reference/stages.md
      - qvm.runs: reference/runs.md
      - qvm.report: reference/report.md
      - qvm.plots: reference/plots.md
      - qvm.cli: reference/cli.md
