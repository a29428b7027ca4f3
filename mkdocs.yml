# The docs site: `python docs/build_site.py` generates docs/reference/ from the code and runs `mkdocs build --strict`.
site_name: marinetraffic
site_description: A multi-agent maritime traffic benchmark for autonomous ship navigation
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
not_in_nav: |
  /reference/scenarios/*.md
exclude_docs: |
  *.py
nav:
  - Home: index.md
  - Guide:
      - Writing scenarios: scenarios.md
      - Ships and the sea: ships.md
      - Scoring and COLREG judgement: scoring.md
      - Classical baselines (SB-MPC): baselines.md
      - The seed paper reproduced: paper_results.md
      - Training, RLlib and clusters: training.md
  - Reference:
      - Scenario library: reference/scenarios/index.md
      - Environments: reference/envs.md
      - Command line: reference/cli.md
      - Changelog: reference/changelog.md
