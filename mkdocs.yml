# The documentation site: `pip install -e '.[docs]' && mkdocs build --strict` (tests/test_docs_build.py
# builds it in CI). Pages are docs/site/*.md; the API reference is generated from the docstrings.
site_name: vastpath
site_description: Two-layer UAV route planning over vast airspace
docs_dir: docs/site
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Scenes and vehicles: scenes.md
  - Cost and weights: cost.md
  - Build on vastpath: library.md
  - Glossary: glossary.md
  - API reference:
      - vastpath.api: api/api.md
      - vastpath.pipeline: api/pipeline.md
      - vastpath.planfile: api/planfile.md
      - vastpath.scenario: api/scenario.md
      - vastpath.layer2.cost: api/cost.md
      - vastpath.layer2.objective: api/objective.md
      - vastpath.layer2.terms: api/terms.md
      - vastpath.layer2.constraints: api/constraints.md
      - vastpath.layer2.band: api/band.md
      - vastpath.layer2.kernels: api/kernels.md
      - vastpath.layer1.stage: api/stage.md
      - vastpath.layer1.planners: api/planners.md
      - vastpath.refine: api/refine.md
      - vastpath.finder: api/finder.md
      - vastpath.exports: api/exports.md
      - vastpath.optim: api/optim.md
      - vastpath.runs: api/runs.md
      - vastpath.compiled: api/compiled.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            heading_level: 1
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            extensions:
              - griffe_pydantic:
                  schema: false
