site_name: graspfactory
site_description: CAD meshes to simulated 6-DoF parallel-jaw grasp datasets, reproducibly
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy, toc.follow]
  palette:
    - scheme: default
      primary: indigo
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Configuration: configuration.md
  - The dataset: dataset.md
  - The evaluation protocol: protocol.md
  - Grippers: grippers.md
  - Engines: engines.md
  - Looking at grasps: visualising.md
  - Benchmarking a generator: benchmark.md
  - Generated parts: parts.md
  - Validation: validation.md
  - Performance and scale: performance.md
  - Clusters: cluster.md
  - Benchmarks: benchmarks.md
  - Results and sources: results.md
  - Decisions: decisions.md
  - API reference: api.md
markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc: {permalink: true}
  - pymdownx.details
  - pymdownx.superfences
  # docs/parts.md shows config.benchmark.yaml as it is (its comments hold the time estimate)
  - pymdownx.snippets: {base_path: [.], check_paths: true}
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [workflow]
          options: {show_source: false, docstring_style: numpy, show_root_heading: true, heading_level: 2}
exclude_docs: |
  *.py
