# The documentation site: `make docs` builds it into site/ with `mkdocs build --strict` (CI runs it).
# Env pages, the CLI page and the API reference pages are generated at build time by docs/hooks/gen_pages.py.
site_name: navrl
site_description: Deep reinforcement learning for the navigation of mobile robots in unknown environments
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  envs/notes/
  hooks/
  scripts/
hooks:
  - docs/hooks/gen_pages.py
theme:
  name: material
  features: [navigation.sections, navigation.indexes, content.code.copy]
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: false
            members_order: source
            heading_level: 2
            extensions:
              - docs/hooks/griffe_roles.py:PlainRoles
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: guide/getting-started.md
  - Environments: []
  - Seeds:
      - seeds/index.md
      - seeds/000.md
      - seeds/001.md
      - seeds/002.md
      - seeds/003.md
      - seeds/004.md
  - Tutorials:
      - tutorials/index.md
      - tutorials/train-and-evaluate.md
      - tutorials/reproduce-a-table.md
      - tutorials/new-environment.md
      - tutorials/new-planner.md
      - tutorials/own-test-set.md
  - Guides:
      - guide/baselines.md
      - guide/training.md
      - guide/rainbow-lstm.md
      - guide/worlds.md
      - guide/benchmarks.md
      - guide/bad-input.md
      - guide/ecosystem.md
      - guide/architecture.md
  - Command line: cli.md
  - API reference:
      - api/index.md
