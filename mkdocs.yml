site_name: uqcore
site_description: Uncertainty quantification for expensive nonlinear simulations with bifurcations
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
extra_javascript:
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [., plugins]
          options:
            docstring_style: numpy
            show_source: false
            members_order: source
not_in_nav: |
  dev/*
nav:
  - Home: index.md
  - Architecture: architecture.md
  - Using uqcore:
      - Studies: studies.md
      - Command line: cli.md
      - Plugins: plugins.md
      - Library API: api.md
  - The delta-wing model:
      - Overview: model.md
      - Structure: structure.md
      - Aerodynamics: aerodynamics.md
      - Coupled model: coupled.md
  - Validation:
      - Overview: validation.md
      - Structure: validation-structure.md
      - Aerodynamics: validation-aerodynamics.md
      - Coupled model: validation-coupled.md
  - Uncertainty quantification:
      - Samplers: samplers.md
      - Surrogates: surrogates.md
      - Adaptive designs: adaptive.md
      - Test models: testmodels.md
      - Reproduction of Attar & Dowell: reproduction.md
  - Performance:
      - Overview: performance.md
      - Aerodynamics: performance-aerodynamics.md
