# The user documentation: `mkdocs serve` to read it locally, `mkdocs build --strict` to check it
# (CI does). Install the tools with `pip install -e ".[docs]"`.
site_name: bahis
site_description: Belief-aware situated human-robot dialogue
docs_dir: docs
strict: true
exclude_docs: |
  /hooks/

theme:
  name: material
  font: false                    # no web fonts: the site works offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guides:
      - Scenario format: scenario-format.md
      - Ontology conventions: ontology.md
      - How beliefs are computed: beliefs.md
      - "Stores: in memory, on disk, shared": stores.md
      - KnowRob and SOMA: knowrob.md
      - Rules and subscriptions: rules.md
      - The experiment and report.md: experiment.md
      - Sweeps and clusters: cluster.md
      - Speech in and out: speech.md
      - Long runs and faults: operations.md
      - Serving the knowledge base: serve.md
  - Reference:
      - Command line: cli.md
      - Python API:
          - Overview: api/index.md
          - ontology: api/ontology.md
          - kb: api/kb.md
          - reasoner: api/reasoner.md
          - his: api/his.md
          - scenarios: api/scenarios.md
      - Architecture: architecture.md
      - Performance: performance.md

validation:
  links:
    anchors: warn                # a link to a missing heading fails the strict build

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      check_paths: true          # a missing included file fails the build

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]             # the packages live at the repository's root
          options:
            extensions:
              - docs/hooks/doctest_blocks.py:DoctestBlocks
            docstring_options:
              # some Args sections document two parameters on one line ("step, cause:"):
              # rendered as written, not reported as unknown parameters
              warn_unknown_params: false
              warn_missing_types: false
              # "Returns:" is one description here, continued on the next lines at the same
              # indentation, never "name: description" items
              returns_multiple_items: false
              returns_named_value: false
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            filters: ["!^_"]
            heading_level: 2
