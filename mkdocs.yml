# The documentation site: `mkdocs build --strict` (warnings are errors) writes it to site/.
site_name: factored-skills
site_description: Learned factored skills — learn which state variables each option depends on, and transfer options to new layouts.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: readthedocs
  navigation_depth: 3
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - admonition
hooks:
  - docs/mkdocs_hooks.py
exclude_docs: |
  gen_cli.py
  mkdocs_hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Environments:
      - The grid suite: grid.md
      - The kitchen: kitchen.md
      - Kitchen tasks: kitchen-tasks.md
      - Layout files: layouts.md
  - The factoring core: factoring.md
  - Experiments:
      - Running experiments: experiments/index.md
      - Sweeps: experiments/sweeps.md
      - How results are judged: experiments/results.md
      - Kitchen transfer (§4.6): experiments/kitchen.md
      - Grid initial (§4.3): experiments/grid-initial.md
      - Grid grouping (§4.4.1): experiments/grid-grouping.md
      - Grid view size (App. B): experiments/grid-gridsize.md
      - Grid redundant and noisy (§4.5): experiments/grid-redundant-noisy.md
      - PPO baseline: experiments/ppo.md
  - Reference:
      - Command line: cli.md
      - Bad input: bad-input.md
      - Architecture: architecture.md
      - Benchmarks: benchmarks.md
      # conventions.md joins this section by itself once it exists (docs/mkdocs_hooks.py)
