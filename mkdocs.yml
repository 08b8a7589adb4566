site_name: uqcore
site_description: Uncertainty quantification for expensive nonlinear simulations with bifurcations
theme:
  name: material
  font: false                        # system fonts, none fetched from another site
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
hooks:
  - docs_hooks/mathml.py             # formulas to MathML at build time, no script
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
      - Reliability: reliability.md
  - The delta-wing model:
      - Overview: model.md
      - Structure: structure.md
      - Aerodynamics: aerodynamics.md
      - Reduced-order aerodynamics: rom.md
      - Coupled model: coupled.md
  - Validation:
      - Overview: validation.md
      - Structure: validation-structure.md
      - Aerodynamics: validation-aerodynamics.md
      - Coupled model: validation-coupled.md
      - The converged wing: converged.md
  - Uncertainty quantification:
      - Samplers: samplers.md
      - Surrogates: surrogates.md
      - Adaptive designs: adaptive.md
      - Test models: testmodels.md
      - Reproduction of Attar & Dowell: reproduction.md
  - Performance:
      - Overview: performance.md
      - Aerodynamics: performance-aerodynamics.md
