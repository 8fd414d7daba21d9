# The book (issue 25): `make docs` builds it offline into target/book (MkDocs, docs/tooling.md says why).
site_name: waverider
site_description: A flexible air-breathing hypersonic vehicle model as FMI 2.0/3.0 FMUs, a CLI and a Python package
docs_dir: docs
site_dir: target/book
use_directory_urls: false          # the site opens from file:// without a web server
strict: true
hooks:
  - tools/mkdocs_hooks.py
exclude_docs: |
  README.md
theme:
  name: readthedocs
  highlightjs: false               # the theme would fetch highlight.js from a CDN: offline, none
  navigation_depth: 3
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            show_source: false
            allow_inspection: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            docstring_style: numpy
            show_signature_annotations: true
            separate_signature: true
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
nav:
  - Getting started:
      - index.md
      - The command line: cli.md
  - The model:
      - model.md
      - The specification (MODEL.md): spec/MODEL.md
  - The FMUs:
      - fmus.md
      - Statuses, states, logging: fmi.md
      - Reference experiments (FMI-LS-REF): fmi-ls-ref.md
  - Co-simulation: cosim.md
  - Flying the envelope:
      - envelope.md
      - Actuators and input delay: actuators.md
  - The Python API:
      - python.md
      - Python reference: api/python.md
  - The Rust API: api/rust.md
  - Campaigns: campaigns.md
  - Performance: performance.md
  - Verification:
      - verification.md
      - Repository layout: layout.md
      - The documentation tooling: tooling.md
  - Changelog: changelog.md
